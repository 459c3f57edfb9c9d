"""The project's two run-time failures, shared by every layer that runs something."""

from __future__ import annotations


class ParameterError(ValueError):
    """A parameter outside its valid range; the message is one line naming it and the range."""


class BlowUp(RuntimeError):
    """A run left its valid domain (NaN, Inf, a runaway value, an unphysical field).

    ``step`` and ``time`` say where (``time`` in the run's own unit: tau for the TDGL, t for the
    hydrodynamics); ``partial`` may carry what was computed up to the last good output.
    """

    def __init__(self, message: str, step: int | None = None, time: float | None = None, partial: object = None):
        super().__init__(message)
        self.step, self.time, self.partial = step, time, partial
