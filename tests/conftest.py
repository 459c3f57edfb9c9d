"""Shared fixtures: coefficient sets, closures, seeded fields, the kernel builds, the repository's folders."""

from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import time
from pathlib import Path

import numpy as np
import pytest

from shearband.solver import kernels
from shearband.solver.closure import CallableClosure, ConstantClosure
from shearband.solver.coefficients import Coefficients

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
TDGL_SCENES = sorted(p for p in SCENES.glob("*.toml") if not p.name.startswith("dns-"))
"""The TDGL scene files (scenes/dns-*.toml describe direct simulations)."""
COEF = {"sigma_c": 1.3, "D": 0.07, "beta_bar": -0.8, "gamma_bar": -40.0, "eps": 0.01}
"""A generic coefficient set: every term non-zero, supercritical (beta_bar < 0), saturating quintic."""


def decaying_d12(tau: float) -> tuple[float, float]:
    """Time-dependent, non-zero D1, D2 (decaying, as the hybrid ones do)."""
    return 0.09 * math.exp(-tau / 0.3) + 0.02, 0.05 * math.cos(3.0 * tau) * math.exp(-tau)


def interrupting_d12(after: float) -> tuple[CallableClosure, list[float]]:
    """decaying_d12 that sends this process one SIGINT, once the run's handler is installed, past tau = after.

    The list records the tau at which it was sent.
    """
    sent: list[float] = []

    def d12(tau: float) -> tuple[float, float]:
        if tau > after and not sent and signal.getsignal(signal.SIGINT) is not signal.default_int_handler:
            sent.append(tau)
            os.kill(os.getpid(), signal.SIGINT)
        return decaying_d12(tau)

    return CallableClosure(d12, "d"), sent


TIME_DEPENDENT = CallableClosure(decaying_d12, "decaying test closure")
CONSTANT = ConstantClosure(0.1, 0.05)


def make_coefficients(model: str = "cubic", dim: int = 2, closure=TIME_DEPENDENT, **kw) -> Coefficients:
    """Coefficients of COEF with changes; gamma_bar is kept for the cubic model too (the kernel ignores it)."""
    return Coefficients(model=model, dim=dim, closure=closure, **{**COEF, **kw})


def random_field(shape: tuple[int, int], seed: int = 3, amp: float = 0.5) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return amp * (rng.standard_normal(shape) + 1j * rng.standard_normal(shape))


@pytest.fixture
def coefficients():
    """Factory: make_coefficients(model, dim, closure, **changes)."""
    return make_coefficients


@pytest.fixture
def field():
    """Factory: a seeded complex Gaussian field of a shape."""
    return random_field


@pytest.fixture(scope="session")
def builds() -> list[str]:
    """The kernel builds that import and run on this CPU."""
    return kernels.available()


def wait_for_checkpoint(out: Path, tau: float, proc: subprocess.Popen, timeout: float = 90.0) -> None:
    """Until the run writing `out` has its last checkpoint at or past tau (the run is mid-way)."""
    t0 = time.time()
    while time.time() - t0 < timeout:
        try:
            last = json.loads((out / "summary.json").read_text())["checkpoints"]["last_tau"] or 0.0
        except (OSError, ValueError, KeyError):
            last = 0.0
        if last >= tau:
            return
        if proc.poll() is not None:
            raise AssertionError(f"run ended before tau = {tau}: {proc.stderr.read()}")
        time.sleep(0.05)
    raise AssertionError("timed out waiting for the run")


def interrupt_mid_run(proc: subprocess.Popen, out: Path, tau: float, sig: int, timeout: float = 60.0) -> str:
    """Send sig to the run writing `out` once it has checkpointed past tau; its stderr after it exits."""
    wait_for_checkpoint(out, tau, proc)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=timeout)
    return err


def kill_mid_run(proc: subprocess.Popen, out: Path, tau: float) -> None:
    """SIGKILL the run writing `out` once it has checkpointed past tau (no chance to clean up), and reap it."""
    wait_for_checkpoint(out, tau, proc)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=30)
