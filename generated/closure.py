# GENERATED FILE - do not edit. Written by shearband.derive.closure (run `make derive`).
# Inputs: derive/closure.py derive/emit.py derive/homogeneous.py derive/hydrodynamics.py derive/linear.py derive/numeric_model.py derive/transport.py, sha256 eecbdfdbe5f893a85c43df863e75c0b9b672f00c5289e2cf3a0d359b67881d65
# SymPy 1.14.0
"""The adiabatic closure of Eqs. (16)-(17), assumptions A1-A3 of derive/closure.py; units of tau."""

from math import pi, sqrt  # noqa: F401

PART_POWERS = ((0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2))


def operator_parts(nu, e, theta_0, epsilon):
    """The parts P_p of L(k, eps) = sum_p k_x^a k_y^b P_p, (a, b) = PART_POWERS[p], stacked as 4 rows each (row 4 p + i, column j); units of t, sheared frame, theta_0 the steady temperature of (nu, e, eps)."""
    a0 = nu
    a1 = e
    a2 = theta_0
    a3 = epsilon
    x0 = 1 - a0
    x1 = x0**2
    x2 = 1/x1
    x3 = (7/16)*a0
    x4 = 1 - x3
    x5 = x2*x4
    x6 = a2**(3/2)
    x7 = a1**2
    x8 = 1 - x7
    x9 = sqrt(2)
    x10 = sqrt(pi)
    x11 = x9/x10
    x12 = x11*x6*x8
    x13 = (7/16)*x2
    x14 = x0**(-3)
    x15 = sqrt(a2)
    x16 = a3**2
    x17 = a0**2
    x18 = a1 + 1
    x19 = 3*a1
    x20 = x18*(x19 + 1)/(28 - 12*a1)
    x21 = 1/x4
    x22 = 1/(7 - x19)
    x23 = x21*x22
    x24 = 1/pi
    x25 = x18*(x19 - 1)/(56 - 24*a1) + x24
    x26 = x18*x2
    x27 = x26*x4
    x28 = x17*x27
    x29 = a0*x20 + x1*x23 + x25*x28
    x30 = x10*x9
    x31 = x29*x30
    x32 = (1/2)*x31
    x33 = 1/a0
    x34 = 2*a0
    x35 = x13*x17
    x36 = x18*x25
    x37 = x14*x4
    x38 = 2*x17*x37
    x39 = (7/16)*x1*x22/x4**2 + x20 + x23*(x34 - 2) + x25*x27*x34 - x35*x36 + x36*x38
    x40 = x5*x8
    x41 = x11*x15
    x42 = 1/x15
    x43 = 1j*a0
    x44 = -x43
    x45 = (1/2)*a0
    x46 = x27*x45
    x47 = 1j*x33
    x48 = -a2*x47*(x45*(x18*x34*x37 - x26*x3 + x27) + x46 + 1/2)
    x49 = 1j*(a0*x27 + 1)
    x50 = -1/2*x49
    x51 = a3*x15*x47
    x52 = (1/4)*x30*x39*x51
    x53 = (1/8)*a3*x31*x42*x47
    x54 = (3/4)*a2*x40*x43 - a2*x49
    x55 = x31*x51
    x56 = x15*x33
    x57 = -1/2*x56*(x11*x28 + x32)
    x58 = -1/4*x31*x56
    x59 = x1*x21
    x60 = x19 + 3
    x61 = x19*x30*x33*x6*(1 - a1)*(4*x33*x59 + x60)*(x34*x5 - x35 + x38)/(304 - 240*a1)
    x62 = -2*x30*x56*(a0*(x60 + 6*x7)/(152 - 120*a1) + x28*((1/4)*x24 + (2*a1 - 1)*(9*a1 + 9)/(608 - 480*a1)) + x59/(x18*(19 - 15*a1)))
    x63 = -x41*x46
    return [
        [0, 0, 0, 0],
        [0, 0, -a3, 0],
        [0, 0, 0, 0],
        [-a0*x12*(-x13 + 2*x14*x4) + (1/2)*x10*x15*x16*x33*x39*x9 - x12*x5 - x15*x16*x32/x17, 0, 0, -3/2*a0*x40*x41 + (1/4)*x10*x16*x29*x33*x42*x9],
        [0, x44, 0, 0],
        [x48, 0, 0, x50],
        [x52, 0, 0, x53],
        [0, x54, x55, 0],
        [0, 0, x44, 0],
        [x52, 0, 0, x53],
        [x48, 0, 0, x50],
        [0, x55, x54, 0],
        [0, 0, 0, 0],
        [0, x57, 0, 0],
        [0, 0, x58, 0],
        [x61, 0, 0, x62],
        [0, 0, 0, 0],
        [0, 0, x63, 0],
        [0, x63, 0, 0],
        [0, 0, 0, 0],
        [0, 0, 0, 0],
        [0, x58, 0, 0],
        [0, 0, x57, 0],
        [x61, 0, 0, x62],
    ]


def drift(q_c, eps, K_xi, K_zeta, tau):
    """q_zeta(tau) of the TDGL mode K (A1): the drifting lab wavevector is (K_xi, q_zeta(tau))."""
    return -K_xi*tau/eps + K_zeta + q_c


def layering_rate(sigma_c, D, K_zeta):
    """The TDGL's own rate of the mode (0, K_zeta), units of tau."""
    return -D*K_zeta**2 + sigma_c


def xi_rate(s, q_c, eps, K_xi, K_zeta, tau):
    """Lambda_K(tau) - (sigma_c - D K_zeta^2) (A3); s(q_xi, q_zeta) the least damped rate (A2)."""
    x0 = K_zeta + q_c
    return -s(0, x0) + s(K_xi, -K_xi*tau/eps + x0)


def xi_exponent(F, s, q_c, eps, K_xi, K_zeta, t0, t1):
    """int_t0^t1 xi_rate for K_xi != 0 (0 at K_xi = 0); F(q_xi, q) an antiderivative of s in q."""
    x0 = K_zeta + q_c
    x1 = K_xi/eps
    return -(-t0 + t1)*s(0, x0) + eps*(F(K_xi, -t0*x1 + x0) - F(K_xi, -t1*x1 + x0))/K_xi


def long_wave(tau, eps, s_x, s_z, s_xx, s_xz, s_zz):
    """D-bar_1, D-bar_2 of Eq. (16) and the first-derivative rate V K_xi (no place in Eq. (16)) of the long-wave expansion of xi_rate; s derivatives at (0, q_c)."""
    x0 = 1/eps
    return {
        'V': s_x - s_z*tau*x0,
        'D1': -1/2*s_xx + s_xz*tau*x0 - 1/2*s_zz*tau**2/eps**2,
        'D2': -s_xz + s_zz*tau*x0,
    }
