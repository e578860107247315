"""Start the nodes of a launch description as child processes and supervise them.

Each child runs in its own session (so a terminal's Ctrl-C reaches only the
launcher, which forwards it), dies with the launcher (PR_SET_PDEATHSIG), and
has its output prefixed with its node name. Stopping sends SIGINT to every
child's process group, then SIGTERM, then SIGKILL, each after a grace period.
"""

from __future__ import annotations

import ctypes
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TextIO

import yaml

from afforddex_core.launch.description import LaunchDescription, NodeSpec

_PR_SET_PDEATHSIG = 1


def _die_with_parent() -> None:
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(_PR_SET_PDEATHSIG, signal.SIGTERM)
    except OSError:
        pass  # not Linux: the launcher's own cleanup still applies


@dataclass
class _Child:
    spec: NodeSpec
    process: subprocess.Popen | None = None
    respawns: int = 0
    next_start: float = 0.0
    reader: threading.Thread | None = None
    exit_codes: list[int] = field(default_factory=list)


class _NoAliases(yaml.SafeDumper):
    """rcl's parameter-file parser refuses YAML aliases, which safe_dump writes for a list used twice."""

    def ignore_aliases(self, data) -> bool:
        return True


class Launcher:
    """Runs a LaunchDescription. Use `start()`, then `wait()` or `stop()`; or `with Launcher(...)`."""

    def __init__(
        self,
        description: LaunchDescription,
        *,
        output: TextIO | None = None,
        grace_s: float = 5.0,
        env: dict[str, str] | None = None,
        on_event: Callable[[str], None] | None = None,
    ) -> None:
        self.description = description
        self.output = output or sys.stdout
        self.grace_s = grace_s
        self.env = dict(os.environ if env is None else env)
        self._children = [_Child(spec) for spec in description.nodes]
        self._lock = threading.Lock()
        self._print_lock = threading.Lock()
        self._stop_requested = threading.Event()
        self._done = threading.Event()
        self._monitor: threading.Thread | None = None
        self._tmp = tempfile.TemporaryDirectory(prefix="afforddex_launch_")
        self._on_event = on_event
        self.exit_code: int | None = None
        self.reason = ""

    # ----- public API -----
    def start(self) -> Launcher:
        started = threading.Event()
        self._monitor = threading.Thread(target=self._run, args=(started,), name="afforddex-launcher", daemon=True)
        self._monitor.start()
        started.wait()
        return self

    def request_stop(self, reason: str = "stop requested") -> None:
        if not self._stop_requested.is_set():
            self.reason = self.reason or reason
            self._stop_requested.set()

    def wait(self, timeout: float | None = None) -> int | None:
        """Block until the launch has ended; its exit code (None on timeout)."""
        if not self._done.wait(timeout):
            return None
        return self.exit_code

    def stop(self) -> int:
        self.request_stop()
        self._done.wait()
        return int(self.exit_code or 0)

    def pids(self) -> dict[str, int]:
        with self._lock:
            return {c.spec.name: c.process.pid for c in self._children if c.process and c.process.poll() is None}

    def alive(self) -> bool:
        return not self._done.is_set()

    def __enter__(self) -> Launcher:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # ----- internals -----
    def log(self, message: str) -> None:
        self._emit("launch", message)
        if self._on_event:
            self._on_event(message)

    def _emit(self, name: str, line: str) -> None:
        with self._print_lock:
            self.output.write(f"[{name}] {line.rstrip()}\n")
            self.output.flush()

    def _command(self, spec: NodeSpec) -> list[str]:
        cmd = [sys.executable, "-m", "afforddex_core.launch.entry", spec.executable, *spec.args, "--ros-args"]
        cmd += ["-r", f"__node:={spec.name}"]
        if spec.namespace:
            cmd += ["-r", f"__ns:={spec.namespace if spec.namespace.startswith('/') else '/' + spec.namespace}"]
        for path in spec.parameter_files:
            cmd += ["--params-file", str(path)]
        if spec.inline_parameters:
            path = Path(self._tmp.name) / f"{spec.name}_inline.yaml"
            path.write_text(yaml.dump({"/**": {"ros__parameters": spec.inline_parameters}}, Dumper=_NoAliases))
            cmd += ["--params-file", str(path)]
        for src, dst in spec.remappings:
            cmd += ["-r", f"{src}:={dst}"]
        return cmd

    def _spawn(self, child: _Child) -> None:
        env = {**self.env, **child.spec.env, "PYTHONUNBUFFERED": "1"}
        proc = subprocess.Popen(
            self._command(child.spec),
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            env=env,
            start_new_session=True,
            preexec_fn=_die_with_parent,
            text=True,
            errors="replace",
            bufsize=1,
        )
        child.process = proc
        child.reader = threading.Thread(target=self._pump, args=(child.spec.name, proc), daemon=True)
        child.reader.start()
        self.log(f"started {child.spec.name} (pid {proc.pid})")

    def _pump(self, name: str, proc: subprocess.Popen) -> None:
        assert proc.stdout is not None
        for line in proc.stdout:
            self._emit(name, line)

    def _run(self, started: threading.Event) -> None:
        try:
            with self._lock:
                for child in self._children:
                    for warning in child.spec.warnings:
                        self.log(f"warning: {child.spec.name}: {warning}")
                    self._spawn(child)
            started.set()
            while not self._stop_requested.wait(0.05):
                self._supervise()
        except Exception as exc:  # a spawn failure must not leave children behind
            self.reason = f"launcher error: {exc}"
            self.exit_code = 1
            started.set()
        finally:
            self._terminate_all()
            if self.exit_code is None:
                self.exit_code = 0
            self.log(f"all nodes stopped ({self.reason or 'done'}), exit code {self.exit_code}")
            self._tmp.cleanup()
            self._done.set()

    def _supervise(self) -> None:
        now = time.monotonic()
        with self._lock:
            for child in self._children:
                proc = child.process
                if proc is None:
                    if now >= child.next_start:
                        self._spawn(child)
                    continue
                code = proc.poll()
                if code is None:
                    continue
                if child.reader:
                    child.reader.join(timeout=1.0)
                child.exit_codes.append(code)
                child.process = None
                spec = child.spec
                if spec.exit_ends_launch:
                    self.exit_code = code
                    self.request_stop(f"{spec.name} exited with status {code}")
                    return
                limit_hit = spec.max_respawns and child.respawns >= spec.max_respawns
                if spec.respawn and not limit_hit:
                    child.respawns += 1
                    child.next_start = now + spec.respawn_delay_s
                    self.log(f"{spec.name} died (status {code}); respawn {child.respawns} in {spec.respawn_delay_s:.1f} s")
                    continue
                self.exit_code = code if code not in (0, None) else 1
                self.request_stop(f"{spec.name} died unexpectedly with status {code}")
                return

    def _terminate_all(self) -> None:
        with self._lock:
            live = [c for c in self._children if c.process and c.process.poll() is None]
            for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
                if not live:
                    break
                for c in live:
                    try:
                        os.killpg(c.process.pid, sig)
                    except ProcessLookupError:
                        pass
                deadline = time.monotonic() + self.grace_s
                while live and time.monotonic() < deadline:
                    live = [c for c in live if c.process.poll() is None]
                    time.sleep(0.02)
                if live and sig != signal.SIGKILL:
                    self.log(f"{[c.spec.name for c in live]} still running after {signal.Signals(sig).name}; escalating")
            for c in self._children:
                if c.process is not None:
                    c.process.wait()
                    if c.reader:
                        c.reader.join(timeout=1.0)
