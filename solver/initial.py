"""Initial data: the paper's seeded superposition of sines, or a uniform state.

random-sines (the paper's "superpositions of the sine functions sin(i K_xi dxi + j K_zeta dzeta) with
random wave numbers"): with xi_i = -1 + i h, zeta_j = -1 + j h,

    A(xi, zeta, 0) = amplitude * sum_n w_n sin(K_xi,n xi + K_zeta,n zeta) / sum_n w_n,

K = pi m with integers |m| <= max_wavenumber (the periodic modes of the box [-1, 1)), (m_xi, m_zeta) !=
(0, 0), weights w_n uniform in (0, 1]. The draws depend on the seed only, not on the grid, so the same
seed gives the same continuous function sampled on any n (and max |A| <= amplitude). In 1D, m_xi = 0.

uniform: A = amplitude everywhere.
"""

from __future__ import annotations

import numpy as np

from .scene import InitialSpec


def draw_modes(spec: InitialSpec, dim: int) -> list[tuple[int, int, float]]:
    """(m_xi, m_zeta, weight) of each sine, from the seed alone."""
    rng = np.random.default_rng(spec.seed)
    M = spec.max_wavenumber
    out: list[tuple[int, int, float]] = []
    while len(out) < spec.modes:
        mx = int(rng.integers(-M, M + 1)) if dim == 2 else 0
        mz = int(rng.integers(-M, M + 1))
        w = float(1.0 - rng.random())  # (0, 1]
        if (mx, mz) != (0, 0):
            out.append((mx, mz, w))
    return out


def grid_coordinates(n: int) -> np.ndarray:
    """xi_i = zeta_i = -1 + i h, h = 2/n (the box [-1, 1))."""
    return -1.0 + 2.0 * np.arange(n) / n


def initial_field(spec: InitialSpec, n: int, dim: int) -> np.ndarray:
    """A(., ., 0) as a C-contiguous complex128 array of shape (n, n), or (1, n) in 1D."""
    shape = (n, n) if dim == 2 else (1, n)
    if spec.kind == "uniform":
        return np.full(shape, spec.amplitude, dtype=np.complex128)
    if spec.kind != "random-sines":
        raise ValueError(f"unknown initial kind {spec.kind!r}")
    z = grid_coordinates(n)
    xi = z[:, None] if dim == 2 else np.zeros((1, 1))
    zeta = z[None, :]
    modes = draw_modes(spec, dim)
    total = sum(w for _, _, w in modes)
    A = np.zeros(shape, dtype=np.float64)
    for mx, mz, w in modes:
        A += w * np.sin(np.pi * mx * xi + np.pi * mz * zeta)
    return np.ascontiguousarray(spec.amplitude * A / total, dtype=np.complex128)
