# GENERATED FILE - do not edit. Written by shearband.derive.codegen (run `make derive`).
# Inputs: derive/*.py, sha256 1b496dfb448d1938df4a6b9b33980f024d66310526bb6f4bbcaaba9ba79d5642
# SymPy 1.14.0
# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# The same kernels, compiled with -mavx2 -mfma (setup.py); shearband.solver.kernels loads this module only
# on a CPU that has both.
include "tdgl_kernels.pyx"
