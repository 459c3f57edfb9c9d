"""A one-line progress report on a terminal (stderr); silent off a terminal and for short runs."""

from __future__ import annotations

import sys
import time


class Progress:
    """Shows `[#####     ] <label> x / total  12.3 s <note>` at most twice a second after `delay` seconds."""

    def __init__(self, total: float, label: str = "tau", enabled: bool | None = None, delay: float = 2.0) -> None:
        self.enabled = sys.stderr.isatty() if enabled is None else enabled
        self.total, self.label, self.delay = total, label, delay
        self.t0, self.last, self.shown = time.perf_counter(), -1.0, False

    def update(self, x: float, note: str = "") -> None:
        """Report position x of total (drawn only on a terminal, after the delay)."""
        if not self.enabled:
            return
        t = time.perf_counter() - self.t0
        if t < self.delay or t - self.last < 0.5:
            return
        self.last, self.shown = t, True
        frac = min(1.0, x / self.total) if self.total > 0 else 1.0
        bar = "#" * int(30 * frac)
        sys.stderr.write(f"\r[{bar:<30s}] {self.label} {x:9.4g} / {self.total:g}  {t:6.1f} s {note}\x1b[K")
        sys.stderr.flush()

    def close(self) -> None:
        """End the line if anything was drawn."""
        if self.enabled and self.shown:
            sys.stderr.write("\n")
            sys.stderr.flush()
