# GENERATED FILE - do not edit. Written by shearband.derive.hybrid (run `make derive`).
# Inputs: derive/coefficients.py derive/emit.py derive/homogeneous.py derive/hybrid.py derive/hydrodynamics.py derive/linear.py derive/multiscale.py derive/numeric_model.py derive/transport.py, sha256 3fc8f9f65b6c4b6aed7055c6ef89d577187c211fdf80ec103fa45f638318b4bb
# SymPy 1.14.0
"""D-bar_1(tau), D-bar_2(tau) of Eq. (16) under assumptions H1-H3 (derive/hybrid.py); tau units."""

from numpy import exp


def log_weight(tau, eps, S0, sigma_c, D_T, q_c, q_xi):
    """ln a(tau), the weight of the oblique part with a(0) = 1 (floats or arrays)."""
    lin = S0 - sigma_c - D_T*(q_xi**2 + q_c**2)
    return lin*tau + D_T*q_c*q_xi*tau**2/eps - D_T*q_xi**2*tau**3/(3*eps**2)


def d12(tau, eps, S0, sigma_c, D_T, q_c, q_xi, D1_0, D2_0):
    """(D1, D2) = (D1_0, D2_0) a(tau)."""
    a = exp(log_weight(tau, eps, S0, sigma_c, D_T, q_c, q_xi))
    return D1_0 * a, D2_0 * a
