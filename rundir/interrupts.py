"""SIGINT and SIGTERM as a request to stop cleanly: the run finishes its step, saves, and exits 130 / 143."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator

EXIT_STATUS = {signal.SIGINT: 130, signal.SIGTERM: 143}
"""The shell's convention, 128 + signal number."""


class StopRequest:
    """Set by the handlers; the run polls it between chunks of steps."""

    def __init__(self) -> None:
        self.signum: int | None = None

    @property
    def requested(self) -> bool:
        return self.signum is not None

    @property
    def name(self) -> str:
        return signal.Signals(self.signum).name if self.signum is not None else ""

    @property
    def exit_status(self) -> int:
        return EXIT_STATUS.get(self.signum, 1) if self.signum is not None else 0


@contextlib.contextmanager
def catching() -> Iterator[StopRequest]:
    """Install SIGINT/SIGTERM handlers that record the signal (a second one raises KeyboardInterrupt)."""
    stop = StopRequest()

    def handler(signum: int, frame: object) -> None:
        if stop.requested:
            raise KeyboardInterrupt
        stop.signum = signum

    previous = {s: signal.getsignal(s) for s in EXIT_STATUS}
    try:
        for s in EXIT_STATUS:
            signal.signal(s, handler)
    except ValueError:  # not the main thread: no handlers, nothing to catch
        previous = {}
    try:
        yield stop
    finally:
        for s, h in previous.items():
            signal.signal(s, h)
