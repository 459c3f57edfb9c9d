"""Build of the compiled kernels in generated/ (the rest of the metadata is in pyproject.toml).

generated/tdgl_kernels.pyx is committed (written by `make derive`); the .c and .so are build products.
Flags: -O3. No -ffast-math (blow-up detection relies on IEEE NaN/Inf comparisons, and the kernels
must agree with the numpy reference to round-off); no -march (the build must run anywhere).

On x86-64 the same kernels are built a second time, as shearband.generated.tdgl_kernels_avx2, with
-mavx2 -mfma; shearband.solver.kernels imports that module only when the CPU reports AVX2 and FMA, so
the baseline module is what runs anywhere else (set SHEARBAND_KERNELS=baseline to force it).
"""

import platform

import numpy as np
from Cython.Build import cythonize
from setuptools import Extension, setup


def _kernels(name: str, flags: list[str]) -> Extension:
    return Extension(
        f"shearband.generated.{name}",
        [f"generated/{name}.pyx"],
        include_dirs=[np.get_include()],
        extra_compile_args=["-O3", *flags],
        define_macros=[("NPY_NO_DEPRECATED_API", "NPY_1_7_API_VERSION")],
    )


extensions = [_kernels("tdgl_kernels", [])]
if platform.machine().lower() in ("x86_64", "amd64"):
    extensions.append(_kernels("tdgl_kernels_avx2", ["-mavx2", "-mfma"]))

setup(
    ext_modules=cythonize(
        extensions,
        compiler_directives={
            "language_level": 3,
            "boundscheck": False,
            "wraparound": False,
            "cdivision": True,
            "initializedcheck": False,
        },
    )
)
