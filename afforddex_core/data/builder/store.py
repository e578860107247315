"""The release on disk: a manifest, one JSON file per object (its parameters and validated grasps), a
failure log. Object files are written atomically, so a killed build leaves only whole files and a
re-run skips them: resuming neither duplicates nor loses an object.

    DIR/manifest.json        the build plan (a re-run must match it)
    DIR/objects/NAME.json    {"object": {category, index, support, params}, "grasps": [...], "seconds": s}
    DIR/failures.jsonl       one line per object that failed: {"object", "reason"}
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from pathlib import Path

from afforddex_core.data.builder.plan import BuildError

MIN_FREE_BYTES = 50 * 2**20
_UMASK = os.umask(0o022)
os.umask(_UMASK)


class ReleaseStore:
    def __init__(self, root: Path) -> None:
        self.root = Path(root)
        self.objects_dir = self.root / "objects"

    # ----- set-up -----
    def open_for(self, plan_dict: dict) -> None:
        """Create or re-open DIR for this plan; refuse an unwritable or full disk, or another plan's DIR."""
        check_writable(self.root)
        self.objects_dir.mkdir(exist_ok=True)
        manifest = self.root / "manifest.json"
        if manifest.exists():
            old = json.loads(manifest.read_text())
            if {k: v for k, v in old.items() if k != "shards"} != plan_dict:
                raise BuildError(f"{self.root} holds a build with other settings (see its manifest.json); "
                                 "use another --out or the same settings to resume")
        else:
            self._atomic_write(manifest, json.dumps(plan_dict, indent=1))

    # ----- objects -----
    def object_path(self, name: str) -> Path:
        return self.objects_dir / f"{name}.json"

    def done(self) -> set[str]:
        return {p.stem for p in self.objects_dir.glob("*.json")} if self.objects_dir.exists() else set()

    def write_object(self, name: str, payload: dict) -> None:
        self._atomic_write(self.object_path(name), json.dumps(payload, separators=(",", ":")))

    def log_failure(self, name: str, reason: str) -> None:
        with open(self.root / "failures.jsonl", "a") as f:
            f.write(json.dumps({"object": name, "reason": reason}) + "\n")

    def failures(self) -> list[dict]:
        path = self.root / "failures.jsonl"
        return [json.loads(line) for line in path.read_text().splitlines() if line.strip()] if path.exists() else []

    def read_objects(self) -> list[dict]:
        return [json.loads(p.read_text()) for p in sorted(self.objects_dir.glob("*.json"))]

    def manifest(self) -> dict:
        path = self.root / "manifest.json"
        if not path.exists():
            raise BuildError(f"{self.root} is not a dataset build (no manifest.json)")
        return json.loads(path.read_text())

    # ----- helpers -----
    @staticmethod
    def _atomic_write(path: Path, text: str) -> None:
        atomic_write(path, text.encode())


def atomic_write(path: Path, data: bytes) -> None:
    """Write via a temp file, fsync and rename: a reader sees the old file or the whole new one."""
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        os.fchmod(fd, 0o666 & ~_UMASK)  # mkstemp makes 0600; give the file the usual permissions
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as exc:
        Path(tmp).unlink(missing_ok=True)
        if exc.errno == 28:  # ENOSPC
            raise BuildError(f"the disk under {path.parent} is full; {path.name} was not written "
                             "(free space and re-run: the build resumes)") from exc
        raise


def check_writable(root: Path) -> None:
    """Create `root`; refuse an unwritable directory or one with under 50 MiB free."""
    try:
        root.mkdir(parents=True, exist_ok=True)
        probe = root / ".write_test"
        probe.write_text("ok")
        probe.unlink()
    except OSError as exc:
        raise BuildError(f"output directory {root} is not writable: {exc.strerror or exc}") from exc
    free = shutil.disk_usage(root).free
    if free < MIN_FREE_BYTES:
        raise BuildError(f"only {free / 2**20:.0f} MiB free under {root}; the build needs at least "
                         f"{MIN_FREE_BYTES / 2**20:.0f} MiB")
