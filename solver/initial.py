"""Initial data: the paper's seeded superposition of sines, a uniform state, or a saved field.

random-sines (the paper's "superpositions of the sine functions sin(i K_xi dxi + j K_zeta dzeta) with
random wave numbers"): on the box of side l = eps L, xi_i = -l/2 + i h, zeta_j = -l/2 + j h, h = l / n,

    A(xi, zeta, 0) = amplitude * sum_n w_n sin(K_xi,n xi + K_zeta,n zeta) / sum_n w_n,

K = 2 pi m / l with integers |m| <= max_wavenumber (the periodic modes of the box; K = pi m for the paper's
l = 2), (m_xi, m_zeta) != (0, 0), weights w_n uniform in (0, 1]. The draws depend on the seed only, not
on the grid, so the same seed gives the same continuous function sampled on any n (and max |A| <=
amplitude). In 1D, m_xi = 0.

uniform: A = amplitude everywhere. file: the field A of a snapshot or checkpoint file (solver/output.py),
interpolated spectrally when its grid differs.
"""

from __future__ import annotations

import numpy as np

from .scene import InitialSpec, SceneError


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


def grid_coordinates(n: int, extent: float = 2.0) -> np.ndarray:
    """xi_i = zeta_i = -l/2 + i h, h = l/n (the box [-l/2, l/2), l = eps L; [-1, 1) for the paper's)."""
    return -0.5 * extent + extent * np.arange(n) / n


def initial_field(spec: InitialSpec, n: int, dim: int, extent: float = 2.0) -> np.ndarray:
    """A(., ., 0) as a C-contiguous complex128 array of shape (n, n), or (1, n) in 1D."""
    shape = (n, n) if dim == 2 else (1, n)
    if spec.kind == "uniform":
        return np.full(shape, spec.amplitude, dtype=np.complex128)
    if spec.kind == "file":
        return from_file(spec.path, shape)
    if spec.kind != "random-sines":
        raise ValueError(f"unknown initial kind {spec.kind!r}")
    z = grid_coordinates(n, extent)
    xi = z[:, None] if dim == 2 else np.zeros((1, 1))
    zeta = z[None, :]
    k = 2 * np.pi / extent  # pi for the paper's box
    modes = draw_modes(spec, dim)
    total = sum(w for _, _, w in modes)
    A = np.zeros(shape, dtype=np.float64)
    for mx, mz, w in modes:
        A += w * np.sin(k * mx * xi + k * mz * zeta)
    return np.ascontiguousarray(spec.amplitude * A / total, dtype=np.complex128)


def from_file(path: str, shape: tuple[int, int]) -> np.ndarray:
    """The field A of a snapshot or checkpoint file, on `shape` (spectral interpolation if it differs)."""
    from .output import read_field
    from .spectral import evaluate_on_grid

    try:
        A = read_field(path)
    except (OSError, KeyError) as exc:
        raise SceneError(f"initial.path = {path!r}: not a readable field file ({exc})") from None
    if shape[0] == 1 and A.shape[0] > 1:
        A = A.mean(axis=0, keepdims=True)  # a 1D run starts from the xi-mean
    if A.shape != shape:
        A = evaluate_on_grid(np.fft.fft2(A), *shape)
    return np.ascontiguousarray(A, dtype=np.complex128)
