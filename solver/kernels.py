"""The compiled TDGL kernels (generated/tdgl_kernels*.pyx), picked for this CPU and checked against their source.

Two builds of the same generated source exist on x86-64: `tdgl_kernels` (baseline flags, runs
anywhere) and `tdgl_kernels_avx2` (-mavx2 -mfma). The AVX2 build is used only when the CPU reports
both features; SHEARBAND_KERNELS=baseline (or =avx2) forces the choice. A compiled module whose
INPUT_DIGEST differs from the stamp of generated/tdgl_kernels.pyx was built from an older source and is
refused (rebuild with `make setup`).
"""

from __future__ import annotations

import importlib
import os
import re
from functools import cache
from pathlib import Path
from types import ModuleType

VARIANTS = ("cubic2d", "quintic2d", "cubic1d", "quintic1d")


class KernelError(RuntimeError):
    """The compiled kernels are missing or do not match the generated source."""


def _cpu_flags() -> set[str]:
    try:  # numpy's own runtime dispatch table
        from numpy._core._multiarray_umath import __cpu_features__  # type: ignore[attr-defined]

        return {k.lower() for k, v in __cpu_features__.items() if v}
    except Exception:  # pragma: no cover - depends on the numpy build
        pass
    try:  # pragma: no cover
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("flags"):
                return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()  # pragma: no cover


def cpu_has_avx2() -> bool:
    flags = _cpu_flags()
    return "avx2" in flags and ("fma3" in flags or "fma" in flags)


def source_digest() -> str:
    """The input digest stamped in generated/tdgl_kernels.pyx (the source the kernels must be built from)."""
    import shearband.generated as g

    pyx = Path(g.__file__).resolve().parent / "tdgl_kernels.pyx"
    match = re.search(r"^# Inputs: .*, sha256 ([0-9a-f]{64})$", pyx.read_text(), re.M)
    if match is None:
        raise KernelError("generated/tdgl_kernels.pyx carries no stamp: run `make derive`")
    return match[1]


def _import(name: str) -> ModuleType:
    try:
        mod = importlib.import_module(f"shearband.generated.{name}")
    except ImportError as exc:
        raise KernelError(f"compiled kernels shearband.generated.{name} not built ({exc}); run `make setup`") from exc
    if getattr(mod, "INPUT_DIGEST", None) != source_digest():
        raise KernelError(
            f"compiled kernels shearband.generated.{name} were built from another generated/tdgl_kernels.pyx"
            " (its stamp differs): run `make setup`"
        )
    return mod


def counts(variant: str) -> dict:
    """Per-point flop and byte counts of each stage of a variant, as derive/codegen.py printed them."""
    return module().COUNTS[variant]


@cache
def module(which: str | None = None) -> ModuleType:
    """The kernel module: which = "avx2", "baseline" or None (SHEARBAND_KERNELS, else the best this CPU runs)."""
    which = which or os.environ.get("SHEARBAND_KERNELS", "auto")
    if which not in ("auto", "avx2", "baseline"):
        raise KernelError(f"SHEARBAND_KERNELS must be auto, avx2 or baseline, not {which!r}")
    if which == "baseline" or (which == "auto" and not cpu_has_avx2()):
        return _import("tdgl_kernels")
    if which == "avx2" and not cpu_has_avx2():
        raise KernelError("SHEARBAND_KERNELS=avx2 but this CPU lacks AVX2/FMA")
    try:
        return _import("tdgl_kernels_avx2")
    except KernelError:
        if which == "avx2":
            raise
        return _import("tdgl_kernels")


def available() -> list[str]:
    """Names of the kernel builds that import and can run on this CPU."""
    out = []
    for which, name in (("baseline", "tdgl_kernels"), ("avx2", "tdgl_kernels_avx2")):
        if which == "avx2" and not cpu_has_avx2():
            continue
        try:
            _import(name)
        except KernelError:
            continue
        out.append(which)
    return out


def variant(model: str, dim: int) -> str:
    name = f"{model}{dim}d"
    if name not in VARIANTS:
        raise KernelError(f"no kernel for model {model!r} in {dim}D")
    return name
