# GENERATED FILE - do not edit. Written by shearband.derive.codegen (run `make derive`).
# Inputs: derive/codegen.py, sha256 59481c292cc112db779fc764121c5ea6ab7db44e62a09d08f3718657987e8c74
# SymPy 1.14.0
# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# The same kernels, compiled with -mavx2 -mfma (setup.py); shearband.solver.kernels loads this module only
# on a CPU that has both.
include "tdgl_kernels.pyx"
