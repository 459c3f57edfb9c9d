# GENERATED FILE - do not edit. Written by shearband.derive.layering_code (run `make derive`).
# Inputs: derive/emit.py derive/hydrodynamics.py derive/layering_code.py derive/multiscale.py derive/transport.py, sha256 42938530466ac3b7b448cd786ec372fbc73829874ea38d59bcbe8d3db75823f1
# SymPy 1.14.0
"""Layering right-hand side of Eqs. (1)-(3), type-generic (+ - * / ** only): runs on floats,
complex numbers, numpy arrays or truncated power series.

The base state enters through the jets: nu = nu0, theta = theta0, u_y = eps, the rest 0 (the
field u itself multiplies only x-derivatives). Delta = 1 - e^2 is passed separately for precision."""

from math import pi  # noqa: F401

FIELDS = ('nu', 'u', 'w', 'theta')
JETS = (('nu', 0), ('nu', 1), ('nu', 2), ('u', 1), ('u', 2), ('w', 0), ('w', 1), ('w', 2), ('theta', 0), ('theta', 1), ('theta', 2))
"""(field, number of y-derivatives) of the arguments of rhs before e and Delta, in order."""


def rhs(nu, nu_y, nu_yy, u_y, u_yy, w, w_y, w_yy, theta, theta_y, theta_yy, e, Delta):
    """d(nu, u, w, theta)/dt of Eqs. (1)-(3) for y-dependent fields (units of t): jets, e, Delta = 1 - e^2."""
    x0 = nu*w_y
    x1 = theta ** 0.5
    x2 = e + 1
    x3 = 3*e
    x4 = x2*(x3 + 1)/(28 - 12*e)
    x5 = 1 - nu
    x6 = x5 ** 2
    x7 = (7/16)*nu
    x8 = 1 - x7
    x9 = x8 ** (-1)
    x10 = (7 - x3) ** (-1)
    x11 = x10*x9
    x12 = pi ** (-1)
    x13 = x12 + x2*(x3 - 1)/(56 - 24*e)
    x14 = nu ** 2
    x15 = x6 ** (-1)
    x16 = x15*x8
    x17 = x16*x2
    x18 = x14*x17
    x19 = nu*x4 + x11*x6 + x13*x18
    x20 = nu ** (-1)
    x21 = 2 ** 0.5
    x22 = pi ** 0.5
    x23 = x21*x22
    x24 = x20*x23
    x25 = x1*x19*x24
    x26 = (1/4)*x25
    x27 = x1 ** (-1)
    x28 = x24*x27
    x29 = (1/8)*theta_y*x19*x28
    x30 = nu_y*x20
    x31 = x1*x30
    x32 = x23*x31
    x33 = 2*nu
    x34 = x33 - 2
    x35 = x6/x8 ** 2
    x36 = (7/16)*x35
    x37 = x14*x15
    x38 = (7/16)*x37
    x39 = x2*x38
    x40 = x17*x33
    x41 = x5 ** (-3)
    x42 = x14*x41
    x43 = x42*x8
    x44 = 2*x43
    x45 = x2*x44
    x46 = (1/4)*x10*x36 + (1/4)*x11*x34 - 1/4*x13*x39 + (1/4)*x13*x40 + (1/4)*x13*x45 + (1/4)*x4
    x47 = nu*x17
    x48 = x47 + 1
    x49 = (1/2)*nu
    x50 = x17*x49
    x51 = x21/x22
    x52 = x41*x8
    x53 = x2*x51
    x54 = x47*x51
    x55 = w_y*x31
    x56 = Delta*x16
    x57 = theta ** 1.5
    x58 = w_y ** 2
    x59 = (1/2)*x25
    x60 = x16*x33 - x38 + x44
    x61 = (304 - 240*e) ** (-1)
    x62 = 1 - e
    x63 = x6*x9
    x64 = 4*x63
    x65 = x3 + 3
    x66 = x61*x62*(x20*x64 + x65)
    x67 = e*x66
    x68 = theta_y*x32
    x69 = (6*e ** 2 + x65)/(152 - 120*e)
    x70 = 1/(x2*(19 - 15*e))
    x71 = (1/4)*x12 + (2*e - 1)*(9*e + 9)/(608 - 480*e)
    x72 = nu*x69 + x18*x71 + x63*x70
    x73 = 2*x20
    x74 = x34*x9
    x75 = (3/2)*x23
    return (
        -nu_y*w - x0,
        -u_y*w + u_y*x29 + u_y*x32*x46 + u_yy*x26,
        -theta*x30*(x49*(-x15*x2*x7 + x17 + x2*x33*x52) + x50 + 1/2) + (1/4)*theta_y*x0*x17*x27*x51 - 1/2*theta_y*x48 - w*w_y + w_y*x29 + w_yy*x1*x50*x51 + w_yy*x26 + x23*x46*x55 + x55*(-7/32*x37*x53 + x43*x53 + x54),
        -nu*x51*x56*x57 + nu_y ** 2*x57*x73*(-e*x60*x61*x62*x75*((7/4)*x20*x35 + 4*x20*x74 - x64/x14) - x67*x75*(-7/4*nu*x15 + 8*nu*x52 + 6*x14*x8/x5 ** 4 + 2*x16 - 7/4*x42)) - nu_yy*x24*x3*x57*x60*x66 - theta*w_y*x48 + (3/4)*theta*x0*x56 + theta_y ** 2*x28*x72 - theta_y*w + theta_yy*x1*x23*x72*x73 + u_y ** 2*x59 + x1*x54*x58 + x58*x59 - 9/2*x60*x67*x68 + 2*x68*(x36*x70 - x39*x71 + x40*x71 + x45*x71 + x69 + x70*x74),
    )
