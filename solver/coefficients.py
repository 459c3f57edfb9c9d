"""The coefficients of one TDGL run, Eqs. (16)/(17) in the paper's rescaled amplitude, and where they come from.

    d_tau A = sigma_c A + D1(tau) d_xi^2 A + D2(tau) d_xi d_zeta A + D d_zeta^2 A + A G(|A|^2),
    G(R) = beta_bar R  (Eq. (16), "cubic"),   G(R) = beta_bar R + eps gamma_bar R^2  (Eq. (17), "quintic").

beta_bar = eps c3 and gamma_bar = eps c5, with c3, c5 the coefficients of the density amplitude of the
critical mode in units of tau (generated/coefficients.json): the paper's amplitude is A / eps^(1/2).
One :class:`Coefficients` object carries them to the steppers, the stability bound and the outputs.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from . import tables
from .closure import Closure, ConstantClosure, closure_for_scene
from .scene import MODELS, Scene, SceneError

EQUATION = {"cubic": "(16)", "quintic": "(17)"}


class ConvergenceError(ValueError):
    """An equation whose uniform amplitude cannot saturate from the given data; the message says what to change."""


@dataclass(frozen=True)
class Coefficients:
    """sigma_c, D, beta_bar, gamma_bar, eps of Eq. (16) or (17), the closure D1(tau), D2(tau), and their sources."""

    model: str
    dim: int
    sigma_c: float
    D: float
    beta_bar: float
    gamma_bar: float
    eps: float
    closure: Closure = field(default_factory=lambda: ConstantClosure(0.0, 0.0))
    sources: Mapping[str, str] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.model not in MODELS:
            raise ValueError(f"model must be cubic or quintic, not {self.model!r}")
        if self.dim not in (1, 2):
            raise ValueError(f"dim must be 1 or 2, not {self.dim}")

    @property
    def c3(self) -> float:
        """Cubic coefficient of the density amplitude (tau units): beta_bar / eps."""
        return self.beta_bar / self.eps

    @property
    def c5(self) -> float:
        """Quintic coefficient of the density amplitude (tau units): gamma_bar / eps."""
        return self.gamma_bar / self.eps

    @property
    def quintic(self) -> float:
        """The coefficient of A |A|^4 the equation integrates: eps gamma_bar in Eq. (17), 0 in Eq. (16)."""
        return self.eps * self.gamma_bar if self.model == "quintic" else 0.0

    @property
    def equation(self) -> str:
        return EQUATION[self.model]

    def gain(self, R: float) -> float:
        """G(R), R = |A|^2."""
        return self.beta_bar * R + self.quintic * R * R

    def uniform_rate(self, R: float) -> float:
        """d ln|A| / d tau of a uniform state of |A|^2 = R: sigma_c + G(R)."""
        return self.sigma_c + self.gain(R)

    def amplitude_rate(self, R: float) -> float:
        """Growth rate of an amplitude disturbance of the uniform steady state R: 2 R G'(R)."""
        return 2 * R * (self.beta_bar + 2 * self.quintic * R)

    def uniform_states(self) -> list[tuple[float, bool]]:
        """(R, stable) of every uniform steady state R = |A|^2 > 0, increasing in R."""
        b, g, s = self.beta_bar, self.quintic, self.sigma_c
        if g == 0.0:
            roots = [-s / b] if b != 0.0 else []
        else:
            disc = b * b - 4 * g * s
            roots = [] if disc < 0 else [(-b + sg * math.sqrt(disc)) / (2 * g) for sg in (1.0, -1.0)]
        return [(R, self.amplitude_rate(R) < 0) for R in sorted(r for r in roots if r > 0)]

    def threshold_amplitude(self) -> float | None:
        """|A| of the unstable uniform state that separates decay from growth when sigma_c < 0 (None otherwise)."""
        states = self.uniform_states()
        return math.sqrt(states[0][0]) if self.sigma_c < 0 and states else None

    def saturated_state(self) -> float | None:
        """R = |A|^2 of the largest stable uniform state (None: only A = 0, or unbounded growth)."""
        stable = [R for R, ok in self.uniform_states() if ok]
        return stable[-1] if stable else None

    def saturated_amplitude(self) -> float | None:
        """|A| of the largest stable uniform state."""
        R = self.saturated_state()
        return None if R is None else math.sqrt(R)

    def uniform_linear_rates(self) -> list[float]:
        """The rates the RK4 bound must cover on the uniform modes: sigma_c (about A = 0) and 2 R G'(R) about the
        stable uniform state, if there is one (its phase mode has rate 0)."""
        R = self.saturated_state()
        return [self.sigma_c] + ([min(0.0, self.amplitude_rate(R))] if R is not None else [])

    def convergence_note(self, amplitude: float) -> str:
        """'' if the equation saturates; else why it still converges from data with max|A(0)| <= amplitude
        (sigma_c < 0 and the data below half the threshold); ConvergenceError if neither holds."""
        problem = self._divergence()
        if not problem:
            return ""
        threshold = self.threshold_amplitude()
        if threshold is not None and amplitude <= threshold / 2:
            return (
                f"sigma_c = {self.sigma_c:.6g} < 0 and max|A(0)| <= {amplitude:g} is below half the unstable"
                f" uniform branch |A| = {threshold:.6g}: the run converges to A = 0 although the {self.model}"
                " equation diverges above it"
            )
        raise ConvergenceError(problem)

    def _divergence(self) -> str:
        """Why the uniform amplitude can grow without bound ('' if it cannot): Eq. (16) needs beta_bar < 0,
        Eq. (17) gamma_bar < 0 where beta_bar > 0 (the paper's regimes)."""
        b, g = self.beta_bar, self.quintic
        if self.model == "cubic" or g == 0.0:
            if b > 0:
                return (
                    f"the cubic equation (16) does not converge for beta_bar = {b:g} > 0 (subcritical: |A|^2 A"
                    " drives blow-up); use scene.model = 'quintic' (Eq. (17)), which needs gamma_bar < 0"
                )
            if b == 0 and self.sigma_c > 0:
                return f"beta_bar = 0 with sigma_c = {self.sigma_c:g} > 0: the cubic equation grows without bound"
            return ""
        if g > 0 and b > 0:
            return (
                f"neither equation converges: beta_bar = {b:g} > 0 and gamma_bar = {self.gamma_bar:g} > 0"
                " (the paper's dense regime nu0 > 0.275)"
            )
        if g > 0:
            return (
                f"the quintic equation (17) does not converge for gamma_bar = {self.gamma_bar:g} > 0 (eps gamma_bar"
                f" |A|^4 A drives blow-up); with beta_bar = {b:g} <= 0 use scene.model = 'cubic' (Eq. (16))"
            )
        return ""

    def with_dim(self, dim: int) -> Coefficients:
        return replace(self, dim=dim)

    def as_dict(self) -> dict:
        """The record of summary.json: both conventions of the nonlinear coefficients, the closure, the sources."""
        return {
            "model": self.model,
            "equation": self.equation,
            "sigma_c": self.sigma_c,
            "D": self.D,
            "beta_bar": self.beta_bar,
            "gamma_bar": self.gamma_bar if self.model == "quintic" else None,
            "c3": self.c3,
            "c5": self.c5 if self.model == "quintic" else None,
            "eps": self.eps,
            "convention": "beta_bar = eps c3, gamma_bar = eps c5; c3, c5 of the density amplitude (tau units),"
            " beta_bar, gamma_bar of the paper's amplitude A/eps^(1/2) that Eqs. (16)-(17) integrate",
            "D1_D2": self.closure.describe(),
            "sources": dict(self.sources),
        }


# --- where a scene's coefficients come from ---------------------------------------------------------------
@dataclass(frozen=True)
class Resolution:
    """The coefficients of a scene, and the run decisions they imply."""

    coefficients: Coefficients
    convergence: str = ""  # why a run that could diverge is allowed (sigma_c < 0, small initial data)
    forced: tuple[str, ...] = ()  # refusals run past with --force


def _derived_row(scene: Scene) -> tuple[dict, str]:
    """sigma_c, D, c3, c5 of the scene's (nu0, theta0, eps, L), and the label of their source: the derivation's
    30-digit table in the paper's box where it has the row, the run-time expansion (solver/landau.py) otherwise."""
    paper_box = scene.L is None or abs(scene.eps * scene.L - 2.0) <= 1e-12
    if paper_box:
        try:
            row = tables.coefficient_row(scene.nu0, scene.theta0)
            return row, f"generated/coefficients.json (nu0 = {row['nu0']:g}, theta0 = {row.get('theta0', 1.0):g})"
        except tables.TableError:
            pass
    from shearband.rundir.errors import ParameterError

    from . import landau

    try:
        row = landau.coefficients(scene.nu0, theta0=scene.theta0, eps=scene.eps, L=scene.box_height)
    except ParameterError as exc:
        raise SceneError(f"derived coefficients: {exc}") from None
    return row, (f"solver/landau.py at nu0 = {scene.nu0:g}, theta0 = {scene.theta0:g}, eps = {scene.eps:g},"
                 f" L = {scene.box_height:.6g} (mode m = {row['mode']}, q_c = {row['q_c']:.6g})")  # fmt: skip


def resolve(scene: Scene, closure: Closure | None = None, force: bool = False) -> Resolution:
    """The coefficients of a scene: the derived row with overrides, or the explicit numbers.

    beta_bar, gamma_bar may be given directly or as c3, c5 (converted with the scene's eps). A `closure`
    handed in replaces whatever the scene says about D1, D2. force=True turns the convergence refusal into
    a recorded warning: the run then shows what the equation does, and blow-up detection stops it.
    """
    vals = dict(scene.coeff_values)
    row, row_source = _derived_row(scene) if scene.coeff_source == "derived" else ({}, "")
    eps = scene.eps
    out: dict[str, float] = {}
    sources: dict[str, str] = {}

    def origin(key: str) -> str:
        return "override" if f"coefficients.{key}" in scene.overrides else "scene"

    for k, own in (("sigma_c", None), ("D", None), ("beta_bar", "c3"), ("gamma_bar", "c5")):
        needed = k != "gamma_bar" or scene.model == "quintic"
        if k in vals:
            out[k], sources[k] = float(vals[k]), origin(k)
        elif own and own in vals:
            out[k], sources[k] = eps * float(vals[own]), f"{origin(own)}: {own} = {float(vals[own]):g} times eps"
        elif row.get(own or k) is not None:
            # The table holds c3, c5 of the density amplitude; Eqs. (16)-(17) integrate the paper's amplitude
            # A / eps^(1/2), whose coefficients are beta_bar = eps c3, gamma_bar = eps c5.
            out[k] = (eps if own else 1.0) * float(row[own or k])
            sources[k] = row_source + (f", {own} times eps = {eps:g}" if own else "")
        elif needed:
            raise SceneError(
                f"{k} at nu0 = {scene.nu0:g} is not derived in generated/coefficients.json:"
                f" set it, e.g. --set coefficients.{k}=VALUE"
            )
    if out["D"] < 0:
        raise SceneError(f"D = {out['D']:g} < 0: backward diffusion, Eq. (16) is ill-posed")
    if closure is None:
        closure, sources["D1_D2"] = closure_for_scene(scene)
    else:
        sources["D1_D2"] = "hook"
    c = Coefficients(
        model=scene.model, dim=scene.dim, sigma_c=out["sigma_c"], D=out["D"], beta_bar=out["beta_bar"],
        gamma_bar=out.get("gamma_bar", 0.0), eps=eps, closure=closure, sources=sources,
    )  # fmt: skip
    try:
        return Resolution(c, convergence=c.convergence_note(scene.initial.amplitude))
    except ConvergenceError as exc:
        if not force:
            raise SceneError(f"{exc} (--force runs it anyway)") from None
        return Resolution(c, forced=(str(exc),))
