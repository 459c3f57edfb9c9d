# GENERATED FILE - do not edit. Written by shearband.derive.codegen (run `make derive`).
# Inputs: derive/codegen.py, sha256 a6e270248682c7858fa7a2f667a622b7328dc438f70092333971a101bc81fba2
# SymPy 1.14.0
# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
# The same kernels, compiled with -mavx2 -mfma (setup.py); shearband.solver.kernels loads this module only
# on a CPU that has both.
include "tdgl_kernels.pyx"
