"""SIGINT and SIGTERM as an exception in the main thread, for commands that must clean up and report when stopped
(the demo's nodes and report, a recorder's bag). rclpy's own handlers would instead shut its context down under the
running code, which then fails in a traceback or waits for ever; so such a command initialises rclpy with
`rclpy_init_without_signals` and runs inside `signals_raise_stopped` (or `stop_signals` with a flag of its own, where
an exception could land in the middle of a write)."""

from __future__ import annotations

import signal
from collections.abc import Callable, Iterator
from contextlib import AbstractContextManager, contextmanager

import rclpy
from rclpy.signals import SignalHandlerOptions

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class Stopped(BaseException):
    """A stop signal came; `exit_code` is the shell's for it (130 for SIGINT, 143 for SIGTERM). A BaseException, as
    KeyboardInterrupt is, so that the `except Exception` of whatever code it interrupts does not take it for that
    code's own failure."""

    def __init__(self, signum: int) -> None:
        super().__init__(f"stopped by {signal.Signals(signum).name}")
        self.signum = signum

    @property
    def exit_code(self) -> int:
        return 128 + self.signum


def rclpy_init_without_signals(args: list[str] | None = None) -> None:
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)


@contextmanager
def stop_signals(on_stop: Callable[[int], None]) -> Iterator[None]:
    """Within: SIGINT and SIGTERM call `on_stop(signum)` (in the main thread); the handlers before are put back
    after."""
    previous = {sig: signal.signal(sig, lambda signum, _frame: on_stop(signum)) for sig in SIGNALS}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


def signals_raise_stopped() -> AbstractContextManager[None]:
    """Within: the first SIGINT or SIGTERM raises Stopped in the main thread; later ones are ignored, so the
    cleanup it leads to (bounded by its own timeouts) is not cut short."""

    def raise_stopped(signum: int) -> None:
        ignore_stop_signals()
        raise Stopped(signum)

    return stop_signals(raise_stopped)


def ignore_stop_signals() -> None:
    """SIGINT and SIGTERM are ignored until the surrounding `stop_signals` context ends: the first line of a cleanup
    that must finish, so that a stop coming while it runs does not cut it short."""
    for sig in SIGNALS:
        signal.signal(sig, signal.SIG_IGN)
