# GENERATED FILE - do not edit. Written by shearband.derive.numeric_model (run `make derive`).
# Inputs: derive/emit.py derive/homogeneous.py derive/hydrodynamics.py derive/linear.py derive/numeric_model.py derive/transport.py, sha256 f6ea4ed8964bc4bccec476a7893e34b0831a5ab145bf41b3087cdd4e51e552d5
# SymPy 1.14.0
"""Numeric model of the linear theory."""

from math import pi, sqrt  # noqa: F401


def table1(nu, e):
    """Table 1 and Eq. (7) at (nu, e)."""
    a0 = nu
    a1 = e
    x0 = 1 - 7/16*a0
    x1 = 1 - a0
    x2 = x1**2
    x3 = 1/x2
    x4 = x0*x3
    x5 = a1 + 1
    x6 = a0*x5
    x7 = sqrt(2)
    x8 = sqrt(pi)
    x9 = a0**2
    x10 = x4*x5*x9
    x11 = 3*a1
    x12 = x2/x0
    x13 = 1/pi
    x14 = x7*x8
    x15 = x11 + 3
    return {
        'g': x4,
        'p': (1/2)*a0*(x4*x6 + 1),
        'xi': (1/2)*x10*x7/x8,
        'eta': (1/2)*x14*(x10*(x13 + x5*(x11 - 1)/(56 - 24*a1)) + x12/(7 - x11) + x6*(x11 + 1)/(28 - 12*a1)),
        'kappa': x14*(a0*(6*a1**2 + x15)/(152 - 120*a1) + x10*((1/4)*x13 + (2*a1 - 1)*(9*a1 + 9)/(608 - 480*a1)) + x12/(x5*(19 - 15*a1))),
        'lambda': -3/2*a1*x14*(1 - a1)*(x15 + 4*x12/a0)*(2*a0*x4 + 2*x0*x9/x1**3 - 7/16*x3*x9)/(304 - 240*a1),
    }


def operator(nu, e, theta_0, epsilon, k_x, k_y):
    """L(k, eps) on (nu, u, w, theta), units of t, sheared frame, wavevector (kx, ky). theta0 must be the steady temperature of (nu, e, eps)."""
    a0 = nu
    a1 = e
    a2 = theta_0
    a3 = epsilon
    a4 = k_x
    a5 = k_y
    x0 = 1j*a0
    x1 = a4*x0
    x2 = a5*x0
    x3 = 1/a0
    x4 = 1j*x3
    x5 = a4*x4
    x6 = (7/16)*a0
    x7 = 1 - x6
    x8 = 1 - a0
    x9 = x8**2
    x10 = 1/x9
    x11 = a1 + 1
    x12 = x10*x11
    x13 = x12*x7
    x14 = (1/2)*a0
    x15 = x13*x14
    x16 = 2*a0
    x17 = x8**(-3)
    x18 = x17*x7
    x19 = a2*(x14*(x11*x16*x18 - x12*x6 + x13) + x15 + 1/2)
    x20 = a5*x4
    x21 = sqrt(a2)
    x22 = 3*a1
    x23 = x11*(x22 + 1)/(28 - 12*a1)
    x24 = 1/x7
    x25 = 1/(7 - x22)
    x26 = x24*x25
    x27 = a0**2
    x28 = (7/16)*x10
    x29 = x27*x28
    x30 = 1/pi
    x31 = x11*(x22 - 1)/(56 - 24*a1) + x30
    x32 = x11*x31
    x33 = 2*x18*x27
    x34 = x13*x16*x31 + x23 + (7/16)*x25*x9/x7**2 + x26*(x16 - 2) - x29*x32 + x32*x33
    x35 = sqrt(2)
    x36 = sqrt(pi)
    x37 = x35*x36
    x38 = (1/4)*x21*x34*x37
    x39 = x35/x36
    x40 = a4**2
    x41 = x21*x40
    x42 = x3*x41
    x43 = x13*x27
    x44 = a0*x23 + x26*x9 + x31*x43
    x45 = x35*x36*x44
    x46 = (1/4)*x45
    x47 = a5**2
    x48 = x21*x3*x47
    x49 = x42*x46 + x46*x48
    x50 = x21*x39
    x51 = x15*x50
    x52 = a4*a5*x51
    x53 = 1j*(a0*x13 + 1)
    x54 = (1/2)*x53
    x55 = 1/x21
    x56 = x10*x7
    x57 = a2**(3/2)
    x58 = a1**2
    x59 = 1 - x58
    x60 = x39*x57*x59
    x61 = a3**2
    x62 = x21*x45
    x63 = 1 - a1
    x64 = 1/(304 - 240*a1)
    x65 = x24*x9
    x66 = x22 + 3
    x67 = 4*x3*x65 + x66
    x68 = x16*x56 - x29 + x33
    x69 = a2*x53
    x70 = x56*x59
    x71 = (3/4)*a2*x70
    x72 = a3*x62
    x73 = 2*x37*(a0*(6*x58 + x66)/(152 - 120*a1) + x43*((1/4)*x30 + (2*a1 - 1)*(9*a1 + 9)/(608 - 480*a1)) + x65/(x11*(19 - 15*a1)))
    return [
        [0, -x1, -x2, 0],
        [a3*x20*x38 - x19*x5, -x15*x39*x41 - x49, -a3 - x52, (1/8)*1j*a3*a5*x3*x35*x36*x44*x55 - a4*x54],
        [a3*x38*x5 - x19*x20, -x52, -x47*x51 - x49, (1/8)*1j*a3*a4*x3*x35*x36*x44*x55 - a5*x54],
        [-a0*x60*(2*x17*x7 - x28) + 3*a1*x3*x35*x36*x40*x57*x63*x64*x67*x68 + 3*a1*x3*x35*x36*x47*x57*x63*x64*x67*x68 + (1/2)*x21*x3*x34*x35*x36*x61 - x56*x60 - 1/2*x61*x62/x27, -a4*x69 + x1*x71 + x20*x72, -a5*x69 + x2*x71 + x5*x72, -3/2*a0*x50*x70 + (1/4)*x3*x35*x36*x44*x55*x61 - x42*x73 - x48*x73],
    ]


def reduced_layering(nu, theta_0, q_zeta):
    """M(q_zeta): slow 2x2 dynamics of layering modes at O(eps^2), units of tau, e -> 1."""
    a0 = nu
    a1 = theta_0
    a2 = q_zeta
    x0 = a0**2
    x1 = 2*a0
    x2 = 1 - 7/16*a0
    x3 = 1 - a0
    x4 = x3**2
    x5 = 1/x4
    x6 = x2*x5
    x7 = x1*x6
    x8 = x7 + 1
    x9 = x0*x8
    x10 = x3**(-3)
    x11 = x10*x2
    x12 = (1/2)*a0
    x13 = a0*x6 + x12*(4*a0*x11 - 7/8*a0*x5 + 2*x6) + 1/2
    x14 = x0*x13 + (1/2)*x0*x8**2
    x15 = a2**2
    x16 = a1*x15
    x17 = (1/4)/a0
    x18 = sqrt(2)
    x19 = 1/x2
    x20 = x19*x4
    x21 = 1/pi
    x22 = 2*x21 + 1/4
    x23 = x0*x6
    x24 = x12 + (1/4)*x20 + x22*x23
    x25 = sqrt(pi)
    x26 = 1/(sqrt(a1)*x14)
    x27 = x18*x24*x25*x26
    x28 = pi*x18
    x29 = x24*x28
    x30 = 4*x16*x28*((3/8)*a0 + (1/8)*x20 + x23*((1/2)*x21 + 9/32)) + x29
    x31 = (7/16)*x5
    x32 = x0*x22
    x33 = 2*x11*x32 + (1/4)*x19*(x1 - 2) + x22*x7 - x31*x32 + 1/2 + (7/64)*x4/x2**2
    x34 = (1/2)*x29
    x35 = -x12*x28*x33 + x20*x34*(a0*(2*x10*x2 - x31) + x6) + x34
    x36 = a0*x8
    x37 = x26/x25
    return [
        [x17*x27*(-x14*x16 - 2*x9), 1j*x17*x37*(x13*((1/2)*pi*a1*x14*x15*x18*x24 - x30*x9) - x36*((1/2)*pi*a1*x14*x15*x18*x33 - x35*x36))/a2],
        [1j*a0*a2*x27, x37*(-x12*x13*x30 + x12*x35*x8)],
    ]


def slow_rate(nu, theta_0, q_zeta):
    """sigma(q_zeta) of the top slow layering branch (units of tau) and its q-derivatives."""
    a0 = nu
    a1 = theta_0
    a2 = q_zeta
    x0 = 2*a0
    x1 = 1 - 7/16*a0
    x2 = a0 - 1
    x3 = -x2
    x4 = x3**2
    x5 = 1/x4
    x6 = x1*x5
    x7 = x0*x6
    x8 = x7 + 1
    x9 = a0**2
    x10 = 2*x9
    x11 = (1/2)*x9
    x12 = a0*x5
    x13 = x3**(-3)
    x14 = x1*x13
    x15 = (1/2)*a0
    x16 = a0*x6 + x15*(4*a0*x14 - 7/8*x12 + 2*x6) + 1/2
    x17 = x16*x9
    x18 = x11*x8**2 + x17
    x19 = a2**2
    x20 = a1*x19
    x21 = 1/x1
    x22 = (1/4)*x21
    x23 = 1/pi
    x24 = 2*x23 + 1/4
    x25 = x24*x9
    x26 = x15 + x22*x4 + x25*x6
    x27 = sqrt(2)
    x28 = pi*x27
    x29 = x26*x28
    x30 = (1/2)*x29
    x31 = x21*x4
    x32 = (3/8)*a0 + (1/8)*x31 + x6*x9*((1/2)*x23 + 9/32)
    x33 = x28*x32
    x34 = (7/16)*x5
    x35 = 2*x1*x13 - x34
    x36 = x28*(2*x14*x25 + x22*(x0 - 2) + x24*x7 - x25*x34 + 1/2 + (7/64)*x4/x1**2)
    x37 = a0*x8
    x38 = a0*(-a0*x16*(4*x20*x33 + x29) + x37*(-x15*x36 + x30*x31*(a0*x35 + x6) + x30)) - x30*(x10*x8 + x18*x20)
    x39 = sqrt(pi)
    x40 = sqrt(a1)
    x41 = 1/a0
    x42 = 1/x18
    x43 = x41*x42
    x44 = (1/4)*x43/(x39*x40)
    x45 = x11*x8
    x46 = (1/8)*x26*x27*x43*(4*pi*a0*a1*x16*x19*x27*x32 + 2*pi*a0*x16*x26*x27 - x29*x31*x35*x45 - x29*x37 - x36*x45)
    x47 = 1/x9
    x48 = 1/a1
    x49 = x18**(-2)
    x50 = sqrt(-x19*x46 + (1/16)*x23*x38**2*x47*x48*x49)
    x51 = a1*a2
    x52 = x17*x33*x51
    x53 = x18*x29*x51
    x54 = x2**2
    x55 = 1/x54
    x56 = 7*a0
    x57 = x56 - 16
    x58 = x55*x57
    x59 = a0*x58
    x60 = 8*x59
    x61 = x59 - 8
    x62 = x57/x2
    x63 = -x56
    x64 = x63 + 8
    x65 = a0*x62 + x64
    x66 = -x55*x65
    x67 = 16*a0
    x68 = -x60 + x61**2 - x66*x67 + 64
    x69 = 1/x68
    x70 = 192*a0
    x71 = 1/x57
    x72 = x54*x71
    x73 = 16*x23 + 9
    x74 = x58*x9
    x75 = -x70 + 1024*x72 + x73*x74
    x76 = x0*x66 + x61
    x77 = -x76
    x78 = 8*x77
    x79 = 32*a0
    x80 = 8*x23 + 1
    x81 = 256*x72 + x74*x80 - x79
    x82 = x68*x81 + x75*x78
    x83 = -x57
    x84 = x12*x83
    x85 = x84 + 8
    x86 = 1/x3
    x87 = a0*x83*x86 + x64
    x88 = 16*x12*x87 + 8*x84 + x85**2 + 64
    x89 = 1/x88
    x90 = 1/x83
    x91 = x4*x90
    x92 = x5*x83
    x93 = x9*x92
    x94 = x79 + x80*x93 + 256*x91
    x95 = -2*x83*x86 + 7
    x96 = -x95
    x97 = x90*x94
    x98 = x0*x85
    x99 = x0*x5
    x100 = x85 + x87*x99
    x101 = x70 + x73*x93 + 1024*x91
    x102 = 512*x2
    x103 = 7*x80*x9
    x104 = x80*x92
    x105 = x10*x80
    x106 = x0*x104 + x102*x90 - x103*x5 + x105*x13*x83 + 1792*x4/x83**2 + 32
    x107 = 64*a0
    x108 = x89*(-32*x19*x94*(a1*x100*x101*x19 + 4*x100*x94 - x106*x98 - 4*x85*x94 - x96*x97*x98) + x48*x89*(-8*x100*(x10*x104 + x101*x20 + x107 + 512*x91) + 16*x85*(-a0*x106 + x94 + x97*(a0*x96 + x63 + 16)) - x94*(x20*x88 + x79*x92 + 256))**2)
    x109 = x55*x65
    x110 = x0*x109 - x59 + 8
    x111 = -x110*x75
    x112 = -x81
    x113 = -x61
    x114 = 8*x111 + x112*(x109*x67 + x113**2 - x60 + 64)
    x115 = 2*x69
    x116 = x20*x75
    x117 = x116*x77
    x118 = 4*x112
    x119 = -x0*x58*x80 - x102*x71 - x103*x55 + 1792*x54/x57**2 + 32 + 2*x57*x80*x9/x2**3
    x120 = x0*x119
    x121 = 16*x81
    x122 = x20*x68 - x58*x79 + 256
    x123 = x105*x58 - x107 + x116 + 512*x72
    x124 = x72*(x12*x95 + x58)
    x125 = a0*x119 + x81
    x126 = x114*x69*(x122*x81 + x123*x78 + 16*x61*(-x112*x124 + x125)) + x121*(-x110*x118 - x111*x20 + x112*x113*x72*x95*x99 + x113*x118 + x113*x120)
    x127 = 4*x81
    return {
        'sigma': x38*x44 + x50,
        'dsigma': x44*(-8*x52 - x53) + (-pi*a1*a2**3*x16*x26*x32*x42 - a2*x46 + (1/32)*x23*x38*x47*x48*x49*(-16*x52 - 2*x53))/x50,
        'd2sigma': (1/256)*x27*x39*x41*x69*(x40*x82 - (-x114**2*x115*x20 + 80*x117*x81 + x126)/sqrt(x108) - x115*x19*(x117*x121 + x126)*(-x116*x121*x76 - x69*x82*(x122*x81 - 8*x123*x76 + 16*x61*(x124*x81 + x125)) + 16*x81*(x0*x61*x71*x81*(7 - 2*x62) + x117 - x120*x61 + x127*x61 + x127*x77))/x108**(3/2)),
    }


def neutral_oblique_rate(nu, theta_0, q_xi, q_zeta):
    """O(eps^2) rate (units of tau) of the one neutral mode of L1 when q_xi != 0."""
    a0 = nu
    a1 = theta_0
    a2 = q_xi
    a3 = q_zeta
    x0 = a0**2
    x1 = 2*a0
    x2 = 1 - 7/16*a0
    x3 = 1 - a0
    x4 = x3**2
    x5 = 1/x4
    x6 = x2*x5
    x7 = x1*x6
    x8 = x7 + 1
    x9 = x3**(-3)
    x10 = x2*x9
    x11 = 4*a0
    x12 = (1/2)*a0
    x13 = a0*x6 + x12*(-7/8*a0*x5 + x10*x11 + 2*x6) + 1/2
    x14 = 1/x2
    x15 = (1/4)*x14
    x16 = 1/pi
    x17 = 2*x16 + 1/4
    x18 = x0*x17
    x19 = x12 + x15*x4 + x18*x6
    x20 = sqrt(2)
    x21 = pi**(3/2)*x13*x20
    x22 = x14*x4
    x23 = (1/2)*x16
    x24 = pi*x20
    x25 = (1/2)*x19*x24
    x26 = (7/16)*x5
    return {
        'sigma': x23*(-a0*x19*x21 + sqrt(pi)*a0*x8*(-x12*x24*(2*x10*x18 + x15*(x1 - 2) + x17*x7 - x18*x26 + 1/2 + (7/64)*x4/x2**2) + x22*x25*(a0*(2*x2*x9 - x26) + x6) + x25) - a1*x11*x21*(a2**2 + a3**2)*((3/8)*a0 + x0*x6*(x23 + 9/32) + (1/8)*x22))/(sqrt(a1)*(x0*x13 + (1/2)*x0*x8**2)),
    }
