"""Golden properties of the generated kernel source (generated/tdgl_kernels.pyx), read as text."""

import re
from pathlib import Path

import pytest

import shearband.generated as generated

VARIANTS = ("cubic2d", "quintic2d", "cubic1d", "quintic1d")
SOURCE = (Path(generated.__file__).resolve().parent / "tdgl_kernels.pyx").read_text()


@pytest.mark.parametrize("variant", VARIANTS)
def test_cubic_kernels_never_touch_quintic_terms(variant):
    """The cubic variants' point loops and loop invariants read neither gamma_bar nor eps (they take the
    argument only for a uniform signature); the quintic ones do."""
    src = SOURCE
    for kind in ("rhs", "first", "mid", "last"):
        row = re.search(
            rf"^cdef inline \w+ _row_{kind}_{variant}\((.*?)\) noexcept nogil:(.*?)^cdef ", src, re.M | re.S
        )
        grid = re.search(rf"^cdef \w+ _{kind}_{variant}\(.*?\"\"\"\n(.*?)^(?:cdef|def|\n\n)", src, re.M | re.S)
        assert row and grid
        used = row.group(1) + row.group(2) + grid.group(1)
        if variant.startswith("cubic"):
            assert "gamma_bar" not in used and not re.search(r"\beps\b", used), (variant, kind)
        else:
            assert re.search(r"gamma_bar\*eps|eps\*gamma_bar", grid.group(1)), (variant, kind)


