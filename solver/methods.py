"""The time methods a scene can choose (time.method), behind one interface the run loop drives.

    paper     classic RK4 with the central differences of Eqs. (18)-(20): the generated Cython kernels
              (solver/stepper.py), fixed step dtau; a stop at tau is the nearest step, round(tau / dtau)
    spectral  the pseudo-spectral integrating-factor RK4 of solver/spectral.py with graded steps
              (dt = dtau min(1, max(0.01, tau / TAU_RAMP))), landing exactly on every stop

Both give the field on the scene's grid, F(A) for the steady test, the 2D -> 1D reduction, blow-up
detection (BlowUp) and a checkpoint state that restores them bit for bit.

The spectral method may compute on a grid coarser than the scene's (`grid`, chosen by time.method = "auto",
solver/work_precision.py): the initial field is projected onto the coarse grid's Fourier modes (exact for
data it resolves), and every field it hands out (snapshots, the series, the steady test, checkpoints) is
the trigonometric interpolant of the computed field sampled on the scene's grid (`resample`).
"""

from __future__ import annotations

import math

import numpy as np

from shearband.rundir.errors import BlowUp

from .coefficients import Coefficients
from .spectral import IFRK4
from .stepper import Stepper

TAU_RAMP = 1.0
"""Spectral method: the step grows linearly in tau up to dtau at tau = TAU_RAMP (bench/report.md: why)."""
MIN_RATIO = 0.01


def graded_step(tau: float, dt_max: float) -> float:
    """The spectral method's step at time tau before it is shortened to land on a stop."""
    return dt_max * min(1.0, max(MIN_RATIO, tau / TAU_RAMP))


def graded_steps(stops: list[float], dt_max: float, tau0: float = 0.0) -> int:
    """The number of steps the spectral method takes from tau0 through the increasing stops (exact: the same
    arithmetic as spectral.IFRK4.advance_graded, which it drives stop by stop)."""
    t, steps = float(tau0), 0
    for stop in stops:
        while t < stop * (1 - 1e-14):
            t += min(graded_step(t, dt_max), stop - t)
            steps += 1
        t = max(t, stop)
    return steps


def _resample_axis(c: np.ndarray, m: int, axis: int) -> np.ndarray:
    """Fourier coefficients (numpy fft order) of an N-point axis -> those of the m-point axis of the same
    trigonometric interpolant: zero padding (m > N; an even N's Nyquist coefficient split evenly between
    +-N/2) or truncation to the m-grid's modes (m < N; an even m's Nyquist coefficient set to 0)."""
    N = c.shape[axis]
    if m == N:
        return c
    c = np.moveaxis(c, axis, 0)
    out = np.zeros((m,) + c.shape[1:], dtype=np.complex128)
    if m > N:
        pos, neg = (N + 1) // 2, N // 2  # k = 0 .. pos - 1 and k = -neg .. -1
        out[:pos] = c[:pos]
        out[m - neg :] = c[N - neg :]
        if N % 2 == 0:
            out[N // 2] = out[m - N // 2] = 0.5 * c[N // 2]
    else:
        keep = (m - 1) // 2  # |k| <= keep on both sides; an even m's -m/2 stays 0
        out[: keep + 1] = c[: keep + 1]
        out[m - keep :] = c[N - keep :]
    return np.moveaxis(out, 0, axis)


def resample(A: np.ndarray, shape: tuple[int, int], axes: tuple[int, ...] = (0, 1)) -> np.ndarray:
    """A periodic grid field's trigonometric interpolant sampled on a grid of `shape` covering the same box
    (only the `axes` are resampled; exact for a field whose modes both grids resolve)."""
    A = np.asarray(A, dtype=np.complex128)
    if tuple(A.shape) == tuple(shape):
        return A
    c = np.fft.fftn(A, axes=axes)
    scale = 1.0
    for ax in axes:
        c = _resample_axis(c, shape[ax], ax)
        scale *= shape[ax] / A.shape[ax]
    return np.fft.ifftn(c * scale, axes=axes)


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

    @property
    def grid(self) -> tuple[int, int]:
        """The shape the method computes on (the scene's)."""
        return tuple(self.stepper.A.shape)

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
    """Integrating-factor RK4, graded steps; positions are tau values; `steps` counts the steps taken.

    `grid` (n) computes on an n x n grid (1 x n in 1D) of the same box and hands out every field on the grid
    of A (the scene's), by trigonometric interpolation."""

    name = "spectral"

    def __init__(self, A: np.ndarray, dtau: float, c: Coefficients, runaway: float, extent: float,
                 grid: int | None = None) -> None:  # fmt: skip
        A = np.asarray(A, dtype=np.complex128)
        self.out_shape: tuple[int, int] = tuple(A.shape)
        if grid is not None:
            shape = (A.shape[0] if c.dim == 1 else int(grid), int(grid))
            A = resample(A, shape, axes=(1,) if c.dim == 1 else (0, 1))
        self.ifrk4 = IFRK4(A, dtau, c, extent=extent)
        self.dtau, self.runaway, self.c, self.extent = dtau, runaway, c, extent
        self.steps = 0
        self._field: tuple[np.ndarray, np.ndarray] | None = None  # (the Ahat it was computed from, the field)

    @property
    def tau(self) -> float:
        return self.ifrk4.tau

    @property
    def dim(self) -> int:
        return self.ifrk4.dim

    @property
    def grid(self) -> tuple[int, int]:
        """The shape the method computes on."""
        return tuple(self.ifrk4.shape)

    @property
    def _axes(self) -> tuple[int, ...]:
        return (0, 1) if self.dim == 2 else (1,)

    def position(self, tau: float) -> float:
        return round(float(tau), 12)  # k * check_every and a requested time that agree to 1e-12 are one stop

    def advance_to(self, position: float) -> None:
        if position <= self.ifrk4.tau:
            return
        self.steps += self.ifrk4.advance_graded(position, self.dtau, tau_ramp=TAU_RAMP, min_ratio=MIN_RATIO)
        u = self.ifrk4.Ahat
        size = math.prod(u.shape[a] for a in self._axes)
        bound = float(np.abs(u).sum(axis=self._axes).max()) / size  # >= max|A|: the field only when it may be large
        if bound <= self.runaway:
            return
        peak = float(np.abs(self.ifrk4.A).max())
        if not peak <= self.runaway:
            raise BlowUp(
                f"blow-up by tau = {self.tau:.6g}: max|A| = {peak:.3g} above the runaway threshold {self.runaway:g};"
                " reduce time.dtau or check the coefficients",
                step=self.steps,
                time=self.tau,
            )

    def _out(self, A: np.ndarray) -> np.ndarray:
        shape = (1, self.out_shape[1]) if self.dim == 1 else self.out_shape
        return resample(A, shape, axes=self._axes)

    def field(self) -> np.ndarray:
        """The field on the scene's grid (computed once per state)."""
        u = self.ifrk4.Ahat
        if self._field is None or self._field[0] is not u:
            self._field = (u, self._out(self.ifrk4.A))
        return self._field[1]

    def rhs(self) -> np.ndarray:
        return self._out(self.ifrk4.rhs())

    def reduce_to_1d(self) -> None:
        f = self.ifrk4
        if f.dim == 1:
            return
        mean = np.ascontiguousarray(f.A.mean(axis=0, keepdims=True))
        tau0 = f.tau
        self.ifrk4 = IFRK4(mean, self.dtau, self.c.with_dim(1), tau0=tau0, extent=self.extent)
        self._field = None

    @property
    def kernel(self) -> dict[str, str]:
        variant = f"IFRK4 graded, {self.dim}D"
        if self.grid[1] != self.out_shape[1]:
            n = self.grid[1]
            variant += f", computed on {n if self.dim == 1 else f'{n} x {n}'}, fields interpolated to the scene's grid"
        return {"module": "shearband.solver.spectral", "variant": variant}

    def state(self) -> tuple[dict[str, np.ndarray], dict]:
        f = self.ifrk4
        return {"A": self.field(), "Ahat": f.Ahat}, {"tau0": f.tau0, "step": f.step, "steps": self.steps,
                                                     "dim": f.dim, "grid": list(f.shape)}  # fmt: skip

    def restore(self, arrays: dict[str, np.ndarray], state: dict) -> None:
        if state["dim"] == 1:
            self.reduce_to_1d()
        Ahat = np.array(arrays["Ahat"], dtype=np.complex128)
        if Ahat.shape != tuple(self.ifrk4.shape):
            raise ValueError(f"the checkpoint was computed on a {Ahat.shape[0]} x {Ahat.shape[1]} grid, this run"
                             f" computes on {self.grid[0]} x {self.grid[1]}")  # fmt: skip
        self.ifrk4.Ahat = Ahat
        self.ifrk4.tau0, self.ifrk4.step = float(state["tau0"]), int(state["step"])
        self.steps = int(state["steps"])
        self._field = None
