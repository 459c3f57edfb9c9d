"""Exact steady states of the discrete 1D hydrodynamics of hydro/hydro1d.py, Eqs. (1)-(6), by Newton's method.

The unknowns are the box-centre Fourier coefficients c_m (m = 0..M, the 2/3-rule band of hydro1d) of
(nu, u', w, theta), packed as reals: per field c_0 (real), Re c_1..c_M, Im c_1..c_M. The equations are
hydro1d's right-hand side ``Hydro1D.rhs`` = 0 on the same band, so a solution is a fixed point of the
time integration itself (ETDRK4 keeps steady states exactly; the time-stepped run converges to it).

Freedoms of the discrete steady equations and how they are fixed:

* modes above M: hydro1d keeps them at zero and zeroes their derivative, so they would be neutral
  (zero rows and columns of the Jacobian); they are pinned at zero by leaving them out (this includes
  the Nyquist mode);
* mass: the k = 0 density equation is identically zero (Eq. (1) is a divergence): the mean density is
  held at its initial value (``mean_nu``, default the guess's);
* the mean streamwise velocity: u' enters only through d_y u', so u' -> u' + U is exact; ``mean_u``
  (default 0) fixes it;
* translation y -> y + s: fixed by the phase Im c_mode(nu) = 0 (the guess is first rotated to it).
  Its Jacobian partner, the Galilean boost in y (a drifting state, not a steady family), makes the
  translation a 2 x 2 nilpotent block; it is not a freedom of the steady equations, so mean w is solved for.

The three constraints are appended to the n equations and every Newton step solves the (consistent)
(n + 3) x n system by equilibrated least squares (QR with column pivoting). The Jacobian is the central
finite difference, Richardson-extrapolated (error ~ step^4, steps 1e-4 of the field scales), of the packed
right-hand side.

:func:`march` integrates the same equations in time implicitly (BDF2, Newton per step) with steps far above
the stability limit of hydro1d's ETDRK4 about large-amplitude bands.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.linalg

from shearband.rundir.errors import ParameterError

from .hydro1d import Hydro1D, _Unphysical

__all__ = ["Steady", "box", "branch", "jacobian", "march", "newton", "pack", "residual", "rotate", "stability",
           "unpack"]

REL_STEP = 1e-4
"""Finite-difference step relative to the field scales (nu0, theta0^(1/2), theta0^(1/2), theta0)."""


def _block(model: Hydro1D) -> int:
    return 2 * model.M + 1


def pack(model: Hydro1D, S: np.ndarray) -> np.ndarray:
    """hydro1d state (internal rfft array) -> real vector of the band coefficients, length 4 (2M + 1)."""
    c = model.to_coeffs(S)
    return np.concatenate([np.concatenate([[c[f, 0].real], c[f, 1:].real, c[f, 1:].imag]) for f in range(4)])


def unpack(model: Hydro1D, x: np.ndarray) -> np.ndarray:
    """Inverse of :func:`pack`: the internal state, zero above the band."""
    M, n = model.M, _block(model)
    c = np.zeros((4, M + 1), complex)
    for f in range(4):
        y = x[f * n : (f + 1) * n]
        c[f, 0] = y[0]
        c[f, 1:] = y[1 : M + 1] + 1j * y[M + 1 :]
    return model.from_coeffs(c)


def residual(model: Hydro1D, x: np.ndarray) -> np.ndarray:
    """The packed right-hand side of Eqs. (1)-(3) (hydro1d's rhs, units of 1/t) at the packed state x."""
    return pack(model, model.rhs(unpack(model, x)))


def _scales(model: Hydro1D) -> np.ndarray:
    s = math.sqrt(model.theta0)
    return np.repeat([model.nu0, s, s, model.theta0], _block(model))


def jacobian(model: Hydro1D, x: np.ndarray, rel_step: float = REL_STEP) -> np.ndarray:
    """d residual / d x, n x n: central differences at steps h and 2h per column, Richardson-combined."""
    n = x.size
    J = np.empty((n, n))
    for j, hj in enumerate(rel_step * _scales(model)):
        e = np.zeros(n)
        e[j] = hj
        d1 = (residual(model, x + e) - residual(model, x - e)) / (2 * hj)
        d2 = (residual(model, x + 2 * e) - residual(model, x - 2 * e)) / (4 * hj)
        J[:, j] = (4 * d1 - d2) / 3
    return J


@dataclass
class Steady:
    """A steady state of the discrete equations and how it was found.

    model      the Hydro1D of the box the state lives in (its L is an unknown in amplitude mode)
    x          packed band coefficients (see :func:`pack`); state: the same as a hydro1d internal array
    coeffs     box-centre coefficients c_m of (nu, u', w, theta), shape (4, M + 1)
    residual   max |rhs| at x (units of 1/t); converged: the Newton update fell below tol
    iterations Newton steps taken; history: (max scaled update, max |rhs|, step length) per step
    """

    model: Hydro1D
    x: np.ndarray
    state: np.ndarray
    coeffs: np.ndarray
    residual: float
    iterations: int
    converged: bool
    mode: int
    history: list[tuple[float, float, float]] = field(default_factory=list)

    @property
    def L(self) -> float:
        return self.model.L

    @property
    def amplitude(self) -> complex:
        """The density coefficient c_mode(nu) (real and >= 0 by the phase condition)."""
        return complex(self.coeffs[0, self.mode])


def rotate(model: Hydro1D, S: np.ndarray, mode: int = 1) -> np.ndarray:
    """Translate a state so that c_mode(nu) is real and positive (c_m -> c_m e^{-i m phi / mode})."""
    c = model.to_coeffs(S)
    a = c[0, mode]
    if a == 0:
        raise ParameterError(f"the guess has no density component at mode {mode}: nothing fixes the translation")
    m = np.arange(model.M + 1)
    return model.from_coeffs(c * np.exp(-1j * m * np.angle(a) / mode)[None, :])


def box(model: Hydro1D, L: float) -> Hydro1D:
    """The same model in a box of height L."""
    return Hydro1D(replace(model.params, L=float(L), initial=None))


def newton(model: Hydro1D, guess: np.ndarray, mode: int = 1, mean_nu: float | None = None, mean_u: float = 0.0,
           amplitude: float | None = None, tol: float = 1e-13, max_iter: int = 40) -> Steady:
    """A steady state of hydro1d's equations near ``guess`` (internal state array), by damped Newton.

    Constraints: c_0(nu) = mean_nu (mass; default the guess's mean), c_0(u') = mean_u, Im c_mode(nu) = 0.
    With ``amplitude`` the box height is an unknown too (as ln L, starting from model.L) and
    Re c_mode(nu) = amplitude is imposed: the branch parametrised by its amplitude, which passes folds.
    The update is halved (up to 30 times) until the row-equilibrated residual norm decreases (Armijo); the
    iteration stops when the largest update relative to the field scales is below tol or at max_iter.
    """
    if not 1 <= mode <= model.M:
        raise ParameterError(f"mode={mode}: must be in [1, {model.M}]")
    free_L = amplitude is not None
    x = pack(model, rotate(model, np.asarray(guess, complex), mode))
    n, blk = x.size, _block(model)
    i_nu0, i_u0, i_phase, i_amp = 0, blk, model.M + mode, mode
    x[i_u0] = mean_u
    target = float(x[i_nu0] if mean_nu is None else mean_nu)
    x[i_nu0] = target
    if free_L:
        x[i_amp] = float(amplitude)
        x = np.append(x, math.log(model.L))
    scale = np.append(_scales(model), 1.0) if free_L else _scales(model)
    cons = [(i_nu0, target), (i_u0, mean_u), (i_phase, 0.0)] + ([(i_amp, float(amplitude))] if free_L else [])
    C = np.zeros((len(cons), x.size))
    for r, (i, _) in enumerate(cons):
        C[r, i] = 1.0
    models: dict[float, Hydro1D] = {model.L: model}

    def at(y: np.ndarray) -> tuple[Hydro1D, np.ndarray]:
        if not free_L:
            return model, y
        L = math.exp(y[-1])
        if L not in models:
            if len(models) > 16:
                models.clear()
            models[L] = box(model, L)
        return models[L], y[:-1]

    def constrained(y: np.ndarray, check: bool = False) -> np.ndarray:
        md, z = at(y)
        F = pack(md, md.rhs(unpack(md, z), check=check))
        return np.concatenate([F, [y[i] - v for i, v in cons]])

    def jac(y: np.ndarray) -> np.ndarray:
        md, z = at(y)
        J = jacobian(md, z)
        if free_L:
            h = 1e-5
            e = np.zeros(y.size)
            e[-1] = h
            d1 = (constrained(y + e)[:n] - constrained(y - e)[:n]) / (2 * h)
            d2 = (constrained(y + 2 * e)[:n] - constrained(y - 2 * e)[:n]) / (4 * h)
            J = np.hstack([J, ((4 * d1 - d2) / 3)[:, None]])
        return np.vstack([J, C])

    def merit(y: np.ndarray, row: np.ndarray) -> float:
        """The row-equilibrated residual norm (inf outside the physical domain)."""
        try:
            return float(np.linalg.norm(constrained(y, check=True) / row))
        except _Unphysical:  # left the physical domain (theta <= 0, nu outside (0, nu_limit))
            return math.inf

    if not math.isfinite(merit(x, np.ones(n + len(cons)))):
        raise ParameterError("the guess is outside the physical domain (theta <= 0 or nu outside (0, nu_limit))")
    history: list[tuple[float, float, float]] = []
    converged = False
    while len(history) < max_iter:
        G = constrained(x)
        A = jac(x)
        col = np.abs(A).max(axis=0)
        col[col == 0] = 1.0
        row = np.abs(A / col).max(axis=1)
        row[row == 0] = 1.0
        d = scipy.linalg.lstsq(A / col / row[:, None], -G / row, lapack_driver="gelsy")[0] / col
        m0, t = merit(x, row), 1.0
        for _ in range(30):  # Armijo backtracking on the equilibrated residual
            if merit(x + t * d, row) <= (1 - 1e-4 * t) * m0 or np.abs(t * d / scale).max() < tol:
                break
            t /= 2
        x = x + t * d
        step = float(np.abs(t * d / scale).max())
        history.append((step, float(np.abs(constrained(x)[:n]).max()), t))
        if step < tol:
            converged = True
            break
    md, z = at(x)
    if free_L:
        md = box(model, math.exp(x[-1]))
    S = unpack(md, z)
    return Steady(model=md, x=z, state=S, coeffs=md.to_coeffs(S), residual=float(np.abs(residual(md, z)).max()),
                  iterations=len(history), converged=converged, mode=mode, history=history)


def branch(model: Hydro1D, amplitudes: Iterable[float], guess: np.ndarray | None = None, mode: int = 1,
           tol: float = 1e-13) -> Iterator[Steady]:
    """Steady states along the branch at the given density amplitudes c_mode(nu), yielded one by one.

    Each solve has L free (:func:`newton` with ``amplitude``); the first starts from ``guess`` (default the
    slow eigenmode of ``model`` at the first amplitude), the second from the first scaled about phi_0, the
    others from the secant extrapolation of the last two (state and box). ParameterError where Newton fails
    or the predictor leaves the physical domain (the states before it have been yielded).
    """
    out: list[Steady] = []
    amplitudes = list(amplitudes)
    if guess is None:
        _, v, _ = model.slow_eigenmode(mode)
        guess = model.base_state() + model.mode_state(amplitudes[0] * v, mode)
    md, S = model, np.asarray(guess, complex)
    S0 = model.base_state()
    for j, a in enumerate(amplitudes):
        if j == 1:  # the first continuation step: scale the disturbance
            S = S0 + (a / amplitudes[0]) * (out[0].state - S0)
            md = out[0].model
        elif j > 1:  # secant predictor in the amplitude, for the state and for the box
            f = (a - amplitudes[j - 1]) / (amplitudes[j - 1] - amplitudes[j - 2])
            S = out[-1].state + f * (out[-1].state - out[-2].state)
            md = box(out[-1].model, out[-1].L + f * (out[-1].L - out[-2].L))
        st = newton(md, S, mode=mode, amplitude=a, tol=tol)
        if not st.converged:
            raise ParameterError(f"no steady state found at amplitude {a:g} (Newton did not converge in"
                                 f" {st.iterations} steps; last update {st.history[-1][0]:.2e})")
        out.append(st)
        out = out[-2:]
        yield st


def stability(steady: Steady, rel_step: float = REL_STEP) -> dict[str, object]:
    """Linear stability of a steady state: eigenvalues of the Jacobian (units of 1/t) without its neutral ones.

    The k = 0 density row (identically zero) and the k = 0 u' column (the exact shift symmetry) are removed,
    which removes exactly their two zero eigenvalues; of the rest, the two of smallest modulus are the
    translation and its boost partner (a nilpotent pair, split only by round-off) and are reported apart.
    ``amplitude_rate``: the eigenvalue whose eigenvector lies most along Re c_mode(nu) (the amplitude of
    the band), ``leading_rate``: the largest real part of all others.
    """
    model = steady.model
    J = jacobian(model, steady.x, rel_step)
    blk = _block(model)
    keep = np.array([i for i in range(J.shape[0]) if i not in (0, blk)])
    lam, V = np.linalg.eig(J[np.ix_(keep, keep)])
    neutral = np.argsort(np.abs(lam))[:2]
    rest = np.setdiff1d(np.arange(lam.size), neutral)
    amp_row = int(np.flatnonzero(keep == steady.mode)[0])  # Re c_mode(nu)
    weight = np.abs(V[amp_row, rest]) / np.linalg.norm(V[:, rest], axis=0)
    i_amp = rest[int(np.argmax(weight))]
    others = np.setdiff1d(rest, [i_amp])
    return {
        "amplitude_rate": complex(lam[i_amp]),
        "leading_rate": float(lam[others].real.max()) if others.size else -math.inf,
        "neutral": [complex(z) for z in lam[neutral]],
        "stable": bool(lam[i_amp].real < 0 and (not others.size or lam[others].real.max() < 0)),
    }



def march(model: Hydro1D, S: np.ndarray, t_end: float, dt: float, output_every: float | None = None,
          progress: Callable[[float, np.ndarray], None] | None = None, tol: float = 1e-12, max_newton: int = 10,
          first_step: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Implicit time integration of the same discrete equations: variable-step BDF2 (the first step backward
    Euler), each step solved by Newton's method with the Jacobian of :func:`jacobian` (reused while Newton
    converges within 4 iterations). The step starts at ``first_step`` (default dt / 1024), doubles after every
    accepted step up to dt, and is halved where Newton fails or leaves the physical domain. Returns (output times,
    box-centre coefficients (n_out, 4, M + 1)): the first state at or past every multiple of output_every.

    For the slow dynamics of long boxes: L-stable, so the sound and the other fast modes are damped in a step
    rather than resolved, and steps ~1e6 t (dt x slow rate ~ 1e-2) stay stable where hydro1d's explicit-nonlinear
    ETDRK4 is not (about bands with theta ~ 0.2 it needs dt ~ 25). Steady states are fixed points, so it ends on
    the Newton states of :func:`newton`. ``progress(t, coeffs)`` is called at every output (it may raise to stop).
    """
    x = pack(model, np.asarray(S, complex))
    x_prev, h_prev = None, None
    every = float(output_every) if output_every else dt
    scale = _scales(model)
    eye = np.eye(x.size)
    t, h = 0.0, float(first_step) if first_step else dt / 1024
    ts, cs = [0.0], [model.to_coeffs(unpack(model, x))]
    if progress is not None:
        progress(0.0, cs[-1])
    next_out = every
    J = None
    key = None
    while t < t_end * (1 - 1e-12):
        h = min(h, t_end - t)
        if x_prev is None:  # backward Euler: y - h F(y) = x
            a, rhs0, guess = h, x.copy(), x.copy()
        else:  # BDF2, step ratio w: (1 + 2w)/(1 + w) y - (1 + w) x + w^2/(1 + w) x_prev = h F(y)
            w = h / h_prev
            c0 = (1 + 2 * w) / (1 + w)
            a, rhs0 = h / c0, ((1 + w) * x - w * w / (1 + w) * x_prev) / c0
            guess = x + w * (x - x_prev)
        y, ok = guess, False
        for attempt in range(2):
            try:
                if J is None or attempt:
                    J, key = jacobian(model, y), None
                if key != a:
                    lu, key = scipy.linalg.lu_factor(eye - a * J), a
                used = 0
                while not ok and used < max_newton:
                    G = y - rhs0 - a * pack(model, model.rhs(unpack(model, y), check=True))
                    d = scipy.linalg.lu_solve(lu, -G)
                    y, used = y + d, used + 1
                    ok = bool(np.all(np.isfinite(d)) and np.abs(d / scale).max() < tol)
                if ok:
                    if used > 4:
                        J = None
                    break
            except (_Unphysical, ValueError):
                pass
            y = guess
        if not ok:
            if h < dt * 2.0**-30:
                raise ParameterError(f"march: Newton fails at t = {t:g} even with step {h:g}")
            h, J = h / 2, None
            continue
        x_prev, h_prev, x, t = x, h, y, t + h
        if t >= next_out * (1 - 1e-12) or t >= t_end * (1 - 1e-12):
            ts.append(t)
            cs.append(model.to_coeffs(unpack(model, x)))
            next_out = (math.floor(t / every + 1e-9) + 1) * every
            if progress is not None:
                progress(t, cs[-1])
        h = min(2 * h, dt)
    return np.array(ts), np.array(cs)
