"""The time methods a scene can choose (time.method), behind one interface the run loop drives.

    paper     classic RK4 with the central differences of Eqs. (18)-(20): the generated Cython kernels
              (solver/stepper.py), fixed step dtau; a stop at tau is the nearest step, round(tau / dtau)
    spectral  the pseudo-spectral integrating-factor RK4 of solver/spectral.py with graded steps
              (dt = dtau min(1, max(0.01, tau / TAU_RAMP))), landing exactly on every stop

Both give the field on the scene's grid, F(A) for the steady test, the 2D -> 1D reduction, blow-up
detection (BlowUp) and a checkpoint state that restores them bit for bit.
"""

from __future__ import annotations

import numpy as np

from shearband.rundir.errors import BlowUp

from .coefficients import Coefficients
from .spectral import IFRK4
from .stepper import Stepper

TAU_RAMP = 1.0
"""Spectral method: the step grows linearly in tau up to dtau at tau = TAU_RAMP (bench/report.md: why)."""
MIN_RATIO = 0.01


class PaperMethod:
    """RK4 + Eqs. (18)-(20) with the generated kernels; positions are integer steps."""

    name = "paper"

    def __init__(self, A: np.ndarray, dtau: float, h: float, c: Coefficients, runaway: float,
                 which: str | None = None) -> None:  # fmt: skip
        self.stepper = Stepper(A, dtau, h, c, runaway=runaway, which=which)
        self.dtau = dtau

    @property
    def tau(self) -> float:
        return self.stepper.tau

    @property
    def dim(self) -> int:
        return self.stepper.dim

    @property
    def steps(self) -> int:
        return self.stepper.step

    def position(self, tau: float) -> int:
        return int(round(tau / self.dtau))

    def advance_to(self, position: int) -> None:
        self.stepper.advance(position - self.stepper.step)

    def field(self) -> np.ndarray:
        return self.stepper.A

    def rhs(self) -> np.ndarray:
        return self.stepper.rhs()

    def reduce_to_1d(self) -> None:
        self.stepper.reduce_to_1d()

    @property
    def kernel(self) -> dict[str, str]:
        return {"module": self.stepper.module.__name__, "variant": self.stepper.variant}

    def state(self) -> tuple[dict[str, np.ndarray], dict]:
        return {"A": self.stepper.A}, {"step": self.stepper.step, "dim": self.dim}

    def restore(self, arrays: dict[str, np.ndarray], state: dict) -> None:
        if state["dim"] == 1:
            self.stepper.reduce_to_1d()
        self.stepper.A[...] = arrays["A"]
        self.stepper.step = int(state["step"])


class SpectralMethod:
    """Integrating-factor RK4, graded steps; positions are tau values; `steps` counts the steps taken."""

    name = "spectral"

    def __init__(self, A: np.ndarray, dtau: float, c: Coefficients, runaway: float, extent: float) -> None:
        self.ifrk4 = IFRK4(A, dtau, c, extent=extent)
        self.dtau, self.runaway, self.c, self.extent = dtau, runaway, c, extent
        self.steps = 0

    @property
    def tau(self) -> float:
        return self.ifrk4.tau

    @property
    def dim(self) -> int:
        return self.ifrk4.dim

    def position(self, tau: float) -> float:
        return round(float(tau), 12)  # k * check_every and a requested time that agree to 1e-12 are one stop

    def advance_to(self, position: float) -> None:
        if position <= self.ifrk4.tau:
            return
        self.steps += self.ifrk4.advance_graded(position, self.dtau, tau_ramp=TAU_RAMP, min_ratio=MIN_RATIO)
        peak = float(np.abs(self.ifrk4.A).max())
        if not peak <= self.runaway:
            raise BlowUp(
                f"blow-up by tau = {self.tau:.6g}: max|A| = {peak:.3g} above the runaway threshold {self.runaway:g};"
                " reduce time.dtau or check the coefficients",
                step=self.steps,
                time=self.tau,
            )

    def field(self) -> np.ndarray:
        return self.ifrk4.A

    def rhs(self) -> np.ndarray:
        return self.ifrk4.rhs()

    def reduce_to_1d(self) -> None:
        f = self.ifrk4
        if f.dim == 1:
            return
        mean = np.ascontiguousarray(f.A.mean(axis=0, keepdims=True))
        tau0 = f.tau
        self.ifrk4 = IFRK4(mean, self.dtau, self.c.with_dim(1), tau0=tau0, extent=self.extent)

    @property
    def kernel(self) -> dict[str, str]:
        return {"module": "shearband.solver.spectral", "variant": f"IFRK4 graded, {self.dim}D"}

    def state(self) -> tuple[dict[str, np.ndarray], dict]:
        f = self.ifrk4
        return {"A": f.A, "Ahat": f.Ahat}, {"tau0": f.tau0, "step": f.step, "steps": self.steps, "dim": f.dim}

    def restore(self, arrays: dict[str, np.ndarray], state: dict) -> None:
        if state["dim"] == 1:
            self.reduce_to_1d()
        self.ifrk4.Ahat = np.array(arrays["Ahat"], dtype=np.complex128)
        self.ifrk4.tau0, self.ifrk4.step = float(state["tau0"]), int(state["step"])
        self.steps = int(state["steps"])
