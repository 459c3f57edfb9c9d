# GENERATED FILE - do not edit. Written by shearband.derive.codegen (run `make derive`).
# Inputs: derive/codegen.py, sha256 59481c292cc112db779fc764121c5ea6ab7db44e62a09d08f3718657987e8c74
# SymPy 1.14.0
# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True, initializedcheck=False
"""Fused RK4-stage kernels of the hybrid TDGL equations (16)/(17) with the stencils of Eqs. (18)-(20).

Variants: cubic2d, quintic2d, cubic1d, quintic1d. Arrays are C-contiguous complex128 of shape (nx, nz), A[i, j] at
(xi, zeta) = (-1 + i h, -1 + j h), periodic in both directions; the 1D variants advance each row as an
independent zeta line (D1, D2 are ignored there). The four arrays of an RK4 call must be distinct.
See derive/codegen.py for the scheme.
"""

cdef extern from *:
    """
    typedef const double * __restrict__ sb_in;
    typedef double * __restrict__ sb_out;
    """
    ctypedef const double* sb_in
    ctypedef double* sb_out

VARIANTS = ('cubic2d', 'quintic2d', 'cubic1d', 'quintic1d')
SYMPY_VERSION = "1.14.0"
INPUT_DIGEST = "59481c292cc112db779fc764121c5ea6ab7db44e62a09d08f3718657987e8c74"
COUNTS = {'cubic2d': {'rhs': {'flops': 29, 'element_loads': 18, 'element_stores': 2, 'arrays_read': ['U'], 'arrays_written': ['O'], 'bytes': 32}, 'first': {'flops': 37, 'element_loads': 18, 'element_stores': 4, 'arrays_read': ['U'], 'arrays_written': ['C', 'N'], 'bytes': 48}, 'mid': {'flops': 37, 'element_loads': 22, 'element_stores': 4, 'arrays_read': ['A', 'C', 'U'], 'arrays_written': ['C', 'N'], 'bytes': 80}, 'last': {'flops': 33, 'element_loads': 20, 'element_stores': 2, 'arrays_read': ['C', 'U'], 'arrays_written': ['A'], 'bytes': 48}}, 'quintic2d': {'rhs': {'flops': 31, 'element_loads': 18, 'element_stores': 2, 'arrays_read': ['U'], 'arrays_written': ['O'], 'bytes': 32}, 'first': {'flops': 39, 'element_loads': 18, 'element_stores': 4, 'arrays_read': ['U'], 'arrays_written': ['C', 'N'], 'bytes': 48}, 'mid': {'flops': 39, 'element_loads': 22, 'element_stores': 4, 'arrays_read': ['A', 'C', 'U'], 'arrays_written': ['C', 'N'], 'bytes': 80}, 'last': {'flops': 35, 'element_loads': 20, 'element_stores': 2, 'arrays_read': ['C', 'U'], 'arrays_written': ['A'], 'bytes': 48}}, 'cubic1d': {'rhs': {'flops': 13, 'element_loads': 6, 'element_stores': 2, 'arrays_read': ['U'], 'arrays_written': ['O'], 'bytes': 32}, 'first': {'flops': 21, 'element_loads': 6, 'element_stores': 4, 'arrays_read': ['U'], 'arrays_written': ['C', 'N'], 'bytes': 48}, 'mid': {'flops': 21, 'element_loads': 10, 'element_stores': 4, 'arrays_read': ['A', 'C', 'U'], 'arrays_written': ['C', 'N'], 'bytes': 80}, 'last': {'flops': 17, 'element_loads': 8, 'element_stores': 2, 'arrays_read': ['C', 'U'], 'arrays_written': ['A'], 'bytes': 48}}, 'quintic1d': {'rhs': {'flops': 15, 'element_loads': 6, 'element_stores': 2, 'arrays_read': ['U'], 'arrays_written': ['O'], 'bytes': 32}, 'first': {'flops': 23, 'element_loads': 6, 'element_stores': 4, 'arrays_read': ['U'], 'arrays_written': ['C', 'N'], 'bytes': 48}, 'mid': {'flops': 23, 'element_loads': 10, 'element_stores': 4, 'arrays_read': ['A', 'C', 'U'], 'arrays_written': ['C', 'N'], 'bytes': 80}, 'last': {'flops': 19, 'element_loads': 8, 'element_stores': 2, 'arrays_read': ['C', 'U'], 'arrays_written': ['A'], 'bytes': 48}}}


cdef inline void _row_rhs_cubic2d(sb_in Um, sb_in U0, sb_in Up, sb_out O0, Py_ssize_t nz, double beta_bar, double k0, double k1, double k2, double k3) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, u_m0_im, u_m0_re, u_mm_im, u_mm_re, u_mp_im, u_mp_re, u_p0_im, u_p0_re, u_pm_im, u_pm_re, u_pp_im, u_pp_re, t0, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k3
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t0*u_00_im
        O0[2*j] = f_re
        O0[2*j + 1] = f_im
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k3
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t0*u_00_im
        O0[2*j] = f_re
        O0[2*j + 1] = f_im

cdef void _rhs_cubic2d(const double* U, double* O, Py_ssize_t nx, Py_ssize_t nz, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """rhs stage of cubic2d: O = F(U)."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2, k3
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = D1*p1
    k2 = (1.0/4.0)*D2*p1
    k3 = p1*(-2*D - 2*D1 + p0*sigma_c)
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        _row_rhs_cubic2d(U + 2*nz*im, U + 2*nz*i, U + 2*nz*ip, O + 2*nz*i, nz, beta_bar, k0, k1, k2, k3)


cdef inline void _row_first_cubic2d(sb_in Um, sb_in U0, sb_in Up, sb_out N0, sb_out C0, Py_ssize_t nz, double beta_bar, double c, double k0, double k1, double k2, double k3, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, u_m0_im, u_m0_re, u_mm_im, u_mm_re, u_mp_im, u_mp_re, u_p0_im, u_p0_re, u_pm_im, u_pm_re, u_pp_im, u_pp_re, t0, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k3
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t0*u_00_im
        N0[2*j] = c*f_re + u_00_re
        N0[2*j + 1] = c*f_im + u_00_im
        C0[2*j] = f_re*w + u_00_re
        C0[2*j + 1] = f_im*w + u_00_im
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k3
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t0*u_00_im
        N0[2*j] = c*f_re + u_00_re
        N0[2*j + 1] = c*f_im + u_00_im
        C0[2*j] = f_re*w + u_00_re
        C0[2*j + 1] = f_im*w + u_00_im

cdef void _first_cubic2d(const double* U, double* N, double* C, Py_ssize_t nx, Py_ssize_t nz, double c, double w, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """first stage of cubic2d: k = F(U) with U = A; N = U + c k; C = U + w k."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2, k3
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = D1*p1
    k2 = (1.0/4.0)*D2*p1
    k3 = p1*(-2*D - 2*D1 + p0*sigma_c)
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        _row_first_cubic2d(U + 2*nz*im, U + 2*nz*i, U + 2*nz*ip, N + 2*nz*i, C + 2*nz*i, nz, beta_bar, c, k0, k1, k2, k3, w)


cdef inline void _row_mid_cubic2d(sb_in Um, sb_in U0, sb_in Up, sb_in A0, sb_out N0, sb_out C0, Py_ssize_t nz, double beta_bar, double c, double k0, double k1, double k2, double k3, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, u_m0_im, u_m0_re, u_mm_im, u_mm_re, u_mp_im, u_mp_re, u_p0_im, u_p0_re, u_pm_im, u_pm_re, u_pp_im, u_pp_re, a_im, a_re, acc_im, acc_re, t0, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        a_im = A0[2*j + 1]
        a_re = A0[2*j]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k3
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t0*u_00_im
        N0[2*j] = a_re + c*f_re
        N0[2*j + 1] = a_im + c*f_im
        C0[2*j] = acc_re + f_re*w
        C0[2*j + 1] = acc_im + f_im*w
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        a_im = A0[2*j + 1]
        a_re = A0[2*j]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k3
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t0*u_00_im
        N0[2*j] = a_re + c*f_re
        N0[2*j + 1] = a_im + c*f_im
        C0[2*j] = acc_re + f_re*w
        C0[2*j + 1] = acc_im + f_im*w

cdef void _mid_cubic2d(const double* U, const double* A, double* N, double* C, Py_ssize_t nx, Py_ssize_t nz, double c, double w, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """mid stage of cubic2d: k = F(U); N = A + c k; C += w k."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2, k3
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = D1*p1
    k2 = (1.0/4.0)*D2*p1
    k3 = p1*(-2*D - 2*D1 + p0*sigma_c)
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        _row_mid_cubic2d(U + 2*nz*im, U + 2*nz*i, U + 2*nz*ip, A + 2*nz*i, N + 2*nz*i, C + 2*nz*i, nz, beta_bar, c, k0, k1, k2, k3, w)


cdef inline int _row_last_cubic2d(sb_in Um, sb_in U0, sb_in Up, sb_out A0, sb_in C0, Py_ssize_t nz, double beta_bar, double k0, double k1, double k2, double k3, double thr2, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, u_m0_im, u_m0_re, u_mm_im, u_mm_re, u_mp_im, u_mp_re, u_p0_im, u_p0_re, u_pm_im, u_pm_re, u_pp_im, u_pp_re, acc_im, acc_re, t0, f_re, f_im
    cdef int bad = 0
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k3
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t0*u_00_im
        A0[2*j] = acc_re + f_re*w
        A0[2*j + 1] = acc_im + f_im*w
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k3
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t0*u_00_im
        A0[2*j] = acc_re + f_re*w
        A0[2*j + 1] = acc_im + f_im*w
    for j in range(2 * nz):
        bad = bad | (not (A0[j]*A0[j] <= thr2))
    return bad

cdef int _last_cubic2d(const double* U, double* A, const double* C, Py_ssize_t nx, Py_ssize_t nz, double w, double thr2, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """last stage of cubic2d: k = F(U); A = C + w k; returns 1 if a new Re A or Im A is NaN, Inf or has square > thr2."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2, k3
    cdef int bad = 0
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = D1*p1
    k2 = (1.0/4.0)*D2*p1
    k3 = p1*(-2*D - 2*D1 + p0*sigma_c)
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        bad = bad | _row_last_cubic2d(U + 2*nz*im, U + 2*nz*i, U + 2*nz*ip, A + 2*nz*i, C + 2*nz*i, nz, beta_bar, k0, k1, k2, k3, thr2, w)
    return bad


cdef inline void _row_rhs_quintic2d(sb_in Um, sb_in U0, sb_in Up, sb_out O0, Py_ssize_t nz, double beta_bar, double k0, double k1, double k2, double k3, double k4) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, u_m0_im, u_m0_re, u_mm_im, u_mm_re, u_mp_im, u_mp_re, u_p0_im, u_p0_re, u_pm_im, u_pm_re, u_pp_im, u_pp_re, t0, t1, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k3 + t0*(beta_bar + k4*t0)
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t1*u_00_im
        O0[2*j] = f_re
        O0[2*j + 1] = f_im
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k3 + t0*(beta_bar + k4*t0)
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t1*u_00_im
        O0[2*j] = f_re
        O0[2*j + 1] = f_im

cdef void _rhs_quintic2d(const double* U, double* O, Py_ssize_t nx, Py_ssize_t nz, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """rhs stage of quintic2d: O = F(U)."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2, k3, k4
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = D1*p1
    k2 = (1.0/4.0)*D2*p1
    k3 = p1*(-2*D - 2*D1 + p0*sigma_c)
    k4 = eps*gamma_bar
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        _row_rhs_quintic2d(U + 2*nz*im, U + 2*nz*i, U + 2*nz*ip, O + 2*nz*i, nz, beta_bar, k0, k1, k2, k3, k4)


cdef inline void _row_first_quintic2d(sb_in Um, sb_in U0, sb_in Up, sb_out N0, sb_out C0, Py_ssize_t nz, double beta_bar, double c, double k0, double k1, double k2, double k3, double k4, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, u_m0_im, u_m0_re, u_mm_im, u_mm_re, u_mp_im, u_mp_re, u_p0_im, u_p0_re, u_pm_im, u_pm_re, u_pp_im, u_pp_re, t0, t1, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k3 + t0*(beta_bar + k4*t0)
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t1*u_00_im
        N0[2*j] = c*f_re + u_00_re
        N0[2*j + 1] = c*f_im + u_00_im
        C0[2*j] = f_re*w + u_00_re
        C0[2*j + 1] = f_im*w + u_00_im
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k3 + t0*(beta_bar + k4*t0)
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t1*u_00_im
        N0[2*j] = c*f_re + u_00_re
        N0[2*j + 1] = c*f_im + u_00_im
        C0[2*j] = f_re*w + u_00_re
        C0[2*j + 1] = f_im*w + u_00_im

cdef void _first_quintic2d(const double* U, double* N, double* C, Py_ssize_t nx, Py_ssize_t nz, double c, double w, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """first stage of quintic2d: k = F(U) with U = A; N = U + c k; C = U + w k."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2, k3, k4
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = D1*p1
    k2 = (1.0/4.0)*D2*p1
    k3 = p1*(-2*D - 2*D1 + p0*sigma_c)
    k4 = eps*gamma_bar
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        _row_first_quintic2d(U + 2*nz*im, U + 2*nz*i, U + 2*nz*ip, N + 2*nz*i, C + 2*nz*i, nz, beta_bar, c, k0, k1, k2, k3, k4, w)


cdef inline void _row_mid_quintic2d(sb_in Um, sb_in U0, sb_in Up, sb_in A0, sb_out N0, sb_out C0, Py_ssize_t nz, double beta_bar, double c, double k0, double k1, double k2, double k3, double k4, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, u_m0_im, u_m0_re, u_mm_im, u_mm_re, u_mp_im, u_mp_re, u_p0_im, u_p0_re, u_pm_im, u_pm_re, u_pp_im, u_pp_re, a_im, a_re, acc_im, acc_re, t0, t1, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        a_im = A0[2*j + 1]
        a_re = A0[2*j]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k3 + t0*(beta_bar + k4*t0)
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t1*u_00_im
        N0[2*j] = a_re + c*f_re
        N0[2*j + 1] = a_im + c*f_im
        C0[2*j] = acc_re + f_re*w
        C0[2*j + 1] = acc_im + f_im*w
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        a_im = A0[2*j + 1]
        a_re = A0[2*j]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k3 + t0*(beta_bar + k4*t0)
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t1*u_00_im
        N0[2*j] = a_re + c*f_re
        N0[2*j + 1] = a_im + c*f_im
        C0[2*j] = acc_re + f_re*w
        C0[2*j + 1] = acc_im + f_im*w

cdef void _mid_quintic2d(const double* U, const double* A, double* N, double* C, Py_ssize_t nx, Py_ssize_t nz, double c, double w, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """mid stage of quintic2d: k = F(U); N = A + c k; C += w k."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2, k3, k4
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = D1*p1
    k2 = (1.0/4.0)*D2*p1
    k3 = p1*(-2*D - 2*D1 + p0*sigma_c)
    k4 = eps*gamma_bar
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        _row_mid_quintic2d(U + 2*nz*im, U + 2*nz*i, U + 2*nz*ip, A + 2*nz*i, N + 2*nz*i, C + 2*nz*i, nz, beta_bar, c, k0, k1, k2, k3, k4, w)


cdef inline int _row_last_quintic2d(sb_in Um, sb_in U0, sb_in Up, sb_out A0, sb_in C0, Py_ssize_t nz, double beta_bar, double k0, double k1, double k2, double k3, double k4, double thr2, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, u_m0_im, u_m0_re, u_mm_im, u_mm_re, u_mp_im, u_mp_re, u_p0_im, u_p0_re, u_pm_im, u_pm_re, u_pp_im, u_pp_re, acc_im, acc_re, t0, t1, f_re, f_im
    cdef int bad = 0
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k3 + t0*(beta_bar + k4*t0)
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t1*u_00_im
        A0[2*j] = acc_re + f_re*w
        A0[2*j + 1] = acc_im + f_im*w
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        u_m0_im = Um[2*j + 1]
        u_m0_re = Um[2*j]
        u_mm_im = Um[2*jm + 1]
        u_mm_re = Um[2*jm]
        u_mp_im = Um[2*jp + 1]
        u_mp_re = Um[2*jp]
        u_p0_im = Up[2*j + 1]
        u_p0_re = Up[2*j]
        u_pm_im = Up[2*jm + 1]
        u_pm_re = Up[2*jm]
        u_pp_im = Up[2*jp + 1]
        u_pp_re = Up[2*jp]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k3 + t0*(beta_bar + k4*t0)
        f_re = k0*(u_0m_re + u_0p_re) + k1*(u_m0_re + u_p0_re) + k2*(u_mm_re - u_mp_re - u_pm_re + u_pp_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + k1*(u_m0_im + u_p0_im) + k2*(u_mm_im - u_mp_im - u_pm_im + u_pp_im) + t1*u_00_im
        A0[2*j] = acc_re + f_re*w
        A0[2*j + 1] = acc_im + f_im*w
    for j in range(2 * nz):
        bad = bad | (not (A0[j]*A0[j] <= thr2))
    return bad

cdef int _last_quintic2d(const double* U, double* A, const double* C, Py_ssize_t nx, Py_ssize_t nz, double w, double thr2, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """last stage of quintic2d: k = F(U); A = C + w k; returns 1 if a new Re A or Im A is NaN, Inf or has square > thr2."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2, k3, k4
    cdef int bad = 0
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = D1*p1
    k2 = (1.0/4.0)*D2*p1
    k3 = p1*(-2*D - 2*D1 + p0*sigma_c)
    k4 = eps*gamma_bar
    for i in range(nx):
        im = i - 1 if i > 0 else nx - 1
        ip = i + 1 if i < nx - 1 else 0
        bad = bad | _row_last_quintic2d(U + 2*nz*im, U + 2*nz*i, U + 2*nz*ip, A + 2*nz*i, C + 2*nz*i, nz, beta_bar, k0, k1, k2, k3, k4, thr2, w)
    return bad


cdef inline void _row_rhs_cubic1d(sb_in U0, sb_out O0, Py_ssize_t nz, double beta_bar, double k0, double k1) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, t0, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k1
        f_re = k0*(u_0m_re + u_0p_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t0*u_00_im
        O0[2*j] = f_re
        O0[2*j + 1] = f_im
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k1
        f_re = k0*(u_0m_re + u_0p_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t0*u_00_im
        O0[2*j] = f_re
        O0[2*j + 1] = f_im

cdef void _rhs_cubic1d(const double* U, double* O, Py_ssize_t nx, Py_ssize_t nz, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """rhs stage of cubic1d: O = F(U)."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = p1*(-2*D + p0*sigma_c)
    for i in range(nx):
        _row_rhs_cubic1d(U + 2*nz*i, O + 2*nz*i, nz, beta_bar, k0, k1)


cdef inline void _row_first_cubic1d(sb_in U0, sb_out N0, sb_out C0, Py_ssize_t nz, double beta_bar, double c, double k0, double k1, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, t0, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k1
        f_re = k0*(u_0m_re + u_0p_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t0*u_00_im
        N0[2*j] = c*f_re + u_00_re
        N0[2*j + 1] = c*f_im + u_00_im
        C0[2*j] = f_re*w + u_00_re
        C0[2*j + 1] = f_im*w + u_00_im
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k1
        f_re = k0*(u_0m_re + u_0p_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t0*u_00_im
        N0[2*j] = c*f_re + u_00_re
        N0[2*j + 1] = c*f_im + u_00_im
        C0[2*j] = f_re*w + u_00_re
        C0[2*j + 1] = f_im*w + u_00_im

cdef void _first_cubic1d(const double* U, double* N, double* C, Py_ssize_t nx, Py_ssize_t nz, double c, double w, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """first stage of cubic1d: k = F(U) with U = A; N = U + c k; C = U + w k."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = p1*(-2*D + p0*sigma_c)
    for i in range(nx):
        _row_first_cubic1d(U + 2*nz*i, N + 2*nz*i, C + 2*nz*i, nz, beta_bar, c, k0, k1, w)


cdef inline void _row_mid_cubic1d(sb_in U0, sb_in A0, sb_out N0, sb_out C0, Py_ssize_t nz, double beta_bar, double c, double k0, double k1, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, a_im, a_re, acc_im, acc_re, t0, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        a_im = A0[2*j + 1]
        a_re = A0[2*j]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k1
        f_re = k0*(u_0m_re + u_0p_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t0*u_00_im
        N0[2*j] = a_re + c*f_re
        N0[2*j + 1] = a_im + c*f_im
        C0[2*j] = acc_re + f_re*w
        C0[2*j + 1] = acc_im + f_im*w
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        a_im = A0[2*j + 1]
        a_re = A0[2*j]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k1
        f_re = k0*(u_0m_re + u_0p_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t0*u_00_im
        N0[2*j] = a_re + c*f_re
        N0[2*j + 1] = a_im + c*f_im
        C0[2*j] = acc_re + f_re*w
        C0[2*j + 1] = acc_im + f_im*w

cdef void _mid_cubic1d(const double* U, const double* A, double* N, double* C, Py_ssize_t nx, Py_ssize_t nz, double c, double w, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """mid stage of cubic1d: k = F(U); N = A + c k; C += w k."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = p1*(-2*D + p0*sigma_c)
    for i in range(nx):
        _row_mid_cubic1d(U + 2*nz*i, A + 2*nz*i, N + 2*nz*i, C + 2*nz*i, nz, beta_bar, c, k0, k1, w)


cdef inline int _row_last_cubic1d(sb_in U0, sb_out A0, sb_in C0, Py_ssize_t nz, double beta_bar, double k0, double k1, double thr2, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, acc_im, acc_re, t0, f_re, f_im
    cdef int bad = 0
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k1
        f_re = k0*(u_0m_re + u_0p_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t0*u_00_im
        A0[2*j] = acc_re + f_re*w
        A0[2*j + 1] = acc_im + f_im*w
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = beta_bar*(u_00_im*u_00_im + u_00_re*u_00_re) + k1
        f_re = k0*(u_0m_re + u_0p_re) + t0*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t0*u_00_im
        A0[2*j] = acc_re + f_re*w
        A0[2*j + 1] = acc_im + f_im*w
    for j in range(2 * nz):
        bad = bad | (not (A0[j]*A0[j] <= thr2))
    return bad

cdef int _last_cubic1d(const double* U, double* A, const double* C, Py_ssize_t nx, Py_ssize_t nz, double w, double thr2, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """last stage of cubic1d: k = F(U); A = C + w k; returns 1 if a new Re A or Im A is NaN, Inf or has square > thr2."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1
    cdef int bad = 0
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = p1*(-2*D + p0*sigma_c)
    for i in range(nx):
        bad = bad | _row_last_cubic1d(U + 2*nz*i, A + 2*nz*i, C + 2*nz*i, nz, beta_bar, k0, k1, thr2, w)
    return bad


cdef inline void _row_rhs_quintic1d(sb_in U0, sb_out O0, Py_ssize_t nz, double beta_bar, double k0, double k1, double k2) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, t0, t1, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k1 + t0*(beta_bar + k2*t0)
        f_re = k0*(u_0m_re + u_0p_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t1*u_00_im
        O0[2*j] = f_re
        O0[2*j + 1] = f_im
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k1 + t0*(beta_bar + k2*t0)
        f_re = k0*(u_0m_re + u_0p_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t1*u_00_im
        O0[2*j] = f_re
        O0[2*j + 1] = f_im

cdef void _rhs_quintic1d(const double* U, double* O, Py_ssize_t nx, Py_ssize_t nz, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """rhs stage of quintic1d: O = F(U)."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = p1*(-2*D + p0*sigma_c)
    k2 = eps*gamma_bar
    for i in range(nx):
        _row_rhs_quintic1d(U + 2*nz*i, O + 2*nz*i, nz, beta_bar, k0, k1, k2)


cdef inline void _row_first_quintic1d(sb_in U0, sb_out N0, sb_out C0, Py_ssize_t nz, double beta_bar, double c, double k0, double k1, double k2, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, t0, t1, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k1 + t0*(beta_bar + k2*t0)
        f_re = k0*(u_0m_re + u_0p_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t1*u_00_im
        N0[2*j] = c*f_re + u_00_re
        N0[2*j + 1] = c*f_im + u_00_im
        C0[2*j] = f_re*w + u_00_re
        C0[2*j + 1] = f_im*w + u_00_im
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k1 + t0*(beta_bar + k2*t0)
        f_re = k0*(u_0m_re + u_0p_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t1*u_00_im
        N0[2*j] = c*f_re + u_00_re
        N0[2*j + 1] = c*f_im + u_00_im
        C0[2*j] = f_re*w + u_00_re
        C0[2*j + 1] = f_im*w + u_00_im

cdef void _first_quintic1d(const double* U, double* N, double* C, Py_ssize_t nx, Py_ssize_t nz, double c, double w, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """first stage of quintic1d: k = F(U) with U = A; N = U + c k; C = U + w k."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = p1*(-2*D + p0*sigma_c)
    k2 = eps*gamma_bar
    for i in range(nx):
        _row_first_quintic1d(U + 2*nz*i, N + 2*nz*i, C + 2*nz*i, nz, beta_bar, c, k0, k1, k2, w)


cdef inline void _row_mid_quintic1d(sb_in U0, sb_in A0, sb_out N0, sb_out C0, Py_ssize_t nz, double beta_bar, double c, double k0, double k1, double k2, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, a_im, a_re, acc_im, acc_re, t0, t1, f_re, f_im
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        a_im = A0[2*j + 1]
        a_re = A0[2*j]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k1 + t0*(beta_bar + k2*t0)
        f_re = k0*(u_0m_re + u_0p_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t1*u_00_im
        N0[2*j] = a_re + c*f_re
        N0[2*j + 1] = a_im + c*f_im
        C0[2*j] = acc_re + f_re*w
        C0[2*j + 1] = acc_im + f_im*w
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        a_im = A0[2*j + 1]
        a_re = A0[2*j]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k1 + t0*(beta_bar + k2*t0)
        f_re = k0*(u_0m_re + u_0p_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t1*u_00_im
        N0[2*j] = a_re + c*f_re
        N0[2*j + 1] = a_im + c*f_im
        C0[2*j] = acc_re + f_re*w
        C0[2*j + 1] = acc_im + f_im*w

cdef void _mid_quintic1d(const double* U, const double* A, double* N, double* C, Py_ssize_t nx, Py_ssize_t nz, double c, double w, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """mid stage of quintic1d: k = F(U); N = A + c k; C += w k."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = p1*(-2*D + p0*sigma_c)
    k2 = eps*gamma_bar
    for i in range(nx):
        _row_mid_quintic1d(U + 2*nz*i, A + 2*nz*i, N + 2*nz*i, C + 2*nz*i, nz, beta_bar, c, k0, k1, k2, w)


cdef inline int _row_last_quintic1d(sb_in U0, sb_out A0, sb_in C0, Py_ssize_t nz, double beta_bar, double k0, double k1, double k2, double thr2, double w) noexcept nogil:
    cdef Py_ssize_t j, jj, jm, jp
    cdef double u_00_im, u_00_re, u_0m_im, u_0m_re, u_0p_im, u_0p_re, acc_im, acc_re, t0, t1, f_re, f_im
    cdef int bad = 0
    for jj in range(2):  # the two periodic edge columns
        j = jj * (nz - 1)
        jm = j - 1 if j > 0 else nz - 1
        jp = j + 1 if j < nz - 1 else 0
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k1 + t0*(beta_bar + k2*t0)
        f_re = k0*(u_0m_re + u_0p_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t1*u_00_im
        A0[2*j] = acc_re + f_re*w
        A0[2*j + 1] = acc_im + f_im*w
    for j in range(1, nz - 1):  # interior: no wrap
        jm = j - 1
        jp = j + 1
        u_00_im = U0[2*j + 1]
        u_00_re = U0[2*j]
        u_0m_im = U0[2*jm + 1]
        u_0m_re = U0[2*jm]
        u_0p_im = U0[2*jp + 1]
        u_0p_re = U0[2*jp]
        acc_im = C0[2*j + 1]
        acc_re = C0[2*j]
        t0 = u_00_im*u_00_im + u_00_re*u_00_re
        t1 = k1 + t0*(beta_bar + k2*t0)
        f_re = k0*(u_0m_re + u_0p_re) + t1*u_00_re
        f_im = k0*(u_0m_im + u_0p_im) + t1*u_00_im
        A0[2*j] = acc_re + f_re*w
        A0[2*j + 1] = acc_im + f_im*w
    for j in range(2 * nz):
        bad = bad | (not (A0[j]*A0[j] <= thr2))
    return bad

cdef int _last_quintic1d(const double* U, double* A, const double* C, Py_ssize_t nx, Py_ssize_t nz, double w, double thr2, double sigma_c, double D, double D1, double D2, double beta_bar, double gamma_bar, double eps, double h) noexcept nogil:
    """last stage of quintic1d: k = F(U); A = C + w k; returns 1 if a new Re A or Im A is NaN, Inf or has square > thr2."""
    cdef Py_ssize_t i, im, ip
    cdef double p0, p1, k0, k1, k2
    cdef int bad = 0
    p0 = h*h
    p1 = 1.0/p0
    k0 = D*p1
    k1 = p1*(-2*D + p0*sigma_c)
    k2 = eps*gamma_bar
    for i in range(nx):
        bad = bad | _row_last_quintic1d(U + 2*nz*i, A + 2*nz*i, C + 2*nz*i, nz, beta_bar, k0, k1, k2, thr2, w)
    return bad

def _check(A, U1, U2, ACC, d1, d2):
    if not (A.shape[0] == U1.shape[0] == U2.shape[0] == ACC.shape[0]
            and A.shape[1] == U1.shape[1] == U2.shape[1] == ACC.shape[1]):
        raise ValueError("A, U1, U2, ACC must have one shape")
    if A.shape[1] < 3:
        raise ValueError("need at least 3 points along zeta")
    if d1.shape[0] != d2.shape[0] or d1.shape[1] != 4 or d2.shape[1] != 4:
        raise ValueError("d1, d2 must have shape (nsteps, 4)")

def rk4_cubic2d(double complex[:, ::1] A, double complex[:, ::1] U1, double complex[:, ::1] U2,
        double complex[:, ::1] ACC, double dtau, double sigma_c, double D,
        const double[:, ::1] d1, const double[:, ::1] d2, double beta_bar, double gamma_bar,
        double eps, double h, double runaway):
    """Advance A in place by d1.shape[0] classic RK4 steps of cubic2d.

    d1[n, s], d2[n, s]: D1, D2 at stage s (times tau_n, +dtau/2, +dtau/2, +dtau) of step n.
    U1, U2, ACC: work arrays of A's shape, distinct from A and from each other. Returns
    (steps done, blown): blown is True when the last step done produced NaN, Inf, or |Re A| or |Im A|
    > runaway somewhere (A then holds that step's values).
    """
    cdef Py_ssize_t nx = A.shape[0], nz = A.shape[1], nsteps = d1.shape[0], n = 0, done = 0
    cdef double half = 0.5 * dtau, third = dtau / 3.0, sixth = dtau / 6.0, thr2 = runaway * runaway
    cdef int bad = 0
    _check(A, U1, U2, ACC, d1, d2)
    cdef double* pa = <double*> &A[0, 0]
    cdef double* p1 = <double*> &U1[0, 0]
    cdef double* p2 = <double*> &U2[0, 0]
    cdef double* pc = <double*> &ACC[0, 0]
    with nogil:
        for n in range(nsteps):
            _first_cubic2d(pa, p1, pc, nx, nz, half, sixth, sigma_c, D, d1[n, 0], d2[n, 0], beta_bar, gamma_bar, eps, h)
            _mid_cubic2d(p1, pa, p2, pc, nx, nz, half, third, sigma_c, D, d1[n, 1], d2[n, 1], beta_bar, gamma_bar, eps, h)
            _mid_cubic2d(p2, pa, p1, pc, nx, nz, dtau, third, sigma_c, D, d1[n, 2], d2[n, 2], beta_bar, gamma_bar, eps, h)
            bad = _last_cubic2d(p1, pa, pc, nx, nz, sixth, thr2, sigma_c, D, d1[n, 3], d2[n, 3], beta_bar, gamma_bar,
                            eps, h)
            done = n + 1
            if bad:
                break
    return done, bool(bad)


def rhs_cubic2d(double complex[:, ::1] A, double complex[:, ::1] out, double sigma_c, double D, double D1,
        double D2, double beta_bar, double gamma_bar, double eps, double h):
    """out = F(A) of cubic2d with D1, D2 given (out distinct from A)."""
    if A.shape[0] != out.shape[0] or A.shape[1] != out.shape[1]:
        raise ValueError("out must have A's shape")
    if A.shape[1] < 3:
        raise ValueError("need at least 3 points along zeta")
    with nogil:
        _rhs_cubic2d(<double*> &A[0, 0], <double*> &out[0, 0], A.shape[0], A.shape[1], sigma_c, D, D1, D2,
                 beta_bar, gamma_bar, eps, h)

def rk4_quintic2d(double complex[:, ::1] A, double complex[:, ::1] U1, double complex[:, ::1] U2,
        double complex[:, ::1] ACC, double dtau, double sigma_c, double D,
        const double[:, ::1] d1, const double[:, ::1] d2, double beta_bar, double gamma_bar,
        double eps, double h, double runaway):
    """Advance A in place by d1.shape[0] classic RK4 steps of quintic2d.

    d1[n, s], d2[n, s]: D1, D2 at stage s (times tau_n, +dtau/2, +dtau/2, +dtau) of step n.
    U1, U2, ACC: work arrays of A's shape, distinct from A and from each other. Returns
    (steps done, blown): blown is True when the last step done produced NaN, Inf, or |Re A| or |Im A|
    > runaway somewhere (A then holds that step's values).
    """
    cdef Py_ssize_t nx = A.shape[0], nz = A.shape[1], nsteps = d1.shape[0], n = 0, done = 0
    cdef double half = 0.5 * dtau, third = dtau / 3.0, sixth = dtau / 6.0, thr2 = runaway * runaway
    cdef int bad = 0
    _check(A, U1, U2, ACC, d1, d2)
    cdef double* pa = <double*> &A[0, 0]
    cdef double* p1 = <double*> &U1[0, 0]
    cdef double* p2 = <double*> &U2[0, 0]
    cdef double* pc = <double*> &ACC[0, 0]
    with nogil:
        for n in range(nsteps):
            _first_quintic2d(pa, p1, pc, nx, nz, half, sixth, sigma_c, D, d1[n, 0], d2[n, 0], beta_bar, gamma_bar, eps, h)
            _mid_quintic2d(p1, pa, p2, pc, nx, nz, half, third, sigma_c, D, d1[n, 1], d2[n, 1], beta_bar, gamma_bar, eps, h)
            _mid_quintic2d(p2, pa, p1, pc, nx, nz, dtau, third, sigma_c, D, d1[n, 2], d2[n, 2], beta_bar, gamma_bar, eps, h)
            bad = _last_quintic2d(p1, pa, pc, nx, nz, sixth, thr2, sigma_c, D, d1[n, 3], d2[n, 3], beta_bar, gamma_bar,
                            eps, h)
            done = n + 1
            if bad:
                break
    return done, bool(bad)


def rhs_quintic2d(double complex[:, ::1] A, double complex[:, ::1] out, double sigma_c, double D, double D1,
        double D2, double beta_bar, double gamma_bar, double eps, double h):
    """out = F(A) of quintic2d with D1, D2 given (out distinct from A)."""
    if A.shape[0] != out.shape[0] or A.shape[1] != out.shape[1]:
        raise ValueError("out must have A's shape")
    if A.shape[1] < 3:
        raise ValueError("need at least 3 points along zeta")
    with nogil:
        _rhs_quintic2d(<double*> &A[0, 0], <double*> &out[0, 0], A.shape[0], A.shape[1], sigma_c, D, D1, D2,
                 beta_bar, gamma_bar, eps, h)

def rk4_cubic1d(double complex[:, ::1] A, double complex[:, ::1] U1, double complex[:, ::1] U2,
        double complex[:, ::1] ACC, double dtau, double sigma_c, double D,
        const double[:, ::1] d1, const double[:, ::1] d2, double beta_bar, double gamma_bar,
        double eps, double h, double runaway):
    """Advance A in place by d1.shape[0] classic RK4 steps of cubic1d.

    d1[n, s], d2[n, s]: D1, D2 at stage s (times tau_n, +dtau/2, +dtau/2, +dtau) of step n.
    U1, U2, ACC: work arrays of A's shape, distinct from A and from each other. Returns
    (steps done, blown): blown is True when the last step done produced NaN, Inf, or |Re A| or |Im A|
    > runaway somewhere (A then holds that step's values).
    """
    cdef Py_ssize_t nx = A.shape[0], nz = A.shape[1], nsteps = d1.shape[0], n = 0, done = 0
    cdef double half = 0.5 * dtau, third = dtau / 3.0, sixth = dtau / 6.0, thr2 = runaway * runaway
    cdef int bad = 0
    _check(A, U1, U2, ACC, d1, d2)
    cdef double* pa = <double*> &A[0, 0]
    cdef double* p1 = <double*> &U1[0, 0]
    cdef double* p2 = <double*> &U2[0, 0]
    cdef double* pc = <double*> &ACC[0, 0]
    with nogil:
        for n in range(nsteps):
            _first_cubic1d(pa, p1, pc, nx, nz, half, sixth, sigma_c, D, d1[n, 0], d2[n, 0], beta_bar, gamma_bar, eps, h)
            _mid_cubic1d(p1, pa, p2, pc, nx, nz, half, third, sigma_c, D, d1[n, 1], d2[n, 1], beta_bar, gamma_bar, eps, h)
            _mid_cubic1d(p2, pa, p1, pc, nx, nz, dtau, third, sigma_c, D, d1[n, 2], d2[n, 2], beta_bar, gamma_bar, eps, h)
            bad = _last_cubic1d(p1, pa, pc, nx, nz, sixth, thr2, sigma_c, D, d1[n, 3], d2[n, 3], beta_bar, gamma_bar,
                            eps, h)
            done = n + 1
            if bad:
                break
    return done, bool(bad)


def rhs_cubic1d(double complex[:, ::1] A, double complex[:, ::1] out, double sigma_c, double D, double D1,
        double D2, double beta_bar, double gamma_bar, double eps, double h):
    """out = F(A) of cubic1d with D1, D2 given (out distinct from A)."""
    if A.shape[0] != out.shape[0] or A.shape[1] != out.shape[1]:
        raise ValueError("out must have A's shape")
    if A.shape[1] < 3:
        raise ValueError("need at least 3 points along zeta")
    with nogil:
        _rhs_cubic1d(<double*> &A[0, 0], <double*> &out[0, 0], A.shape[0], A.shape[1], sigma_c, D, D1, D2,
                 beta_bar, gamma_bar, eps, h)

def rk4_quintic1d(double complex[:, ::1] A, double complex[:, ::1] U1, double complex[:, ::1] U2,
        double complex[:, ::1] ACC, double dtau, double sigma_c, double D,
        const double[:, ::1] d1, const double[:, ::1] d2, double beta_bar, double gamma_bar,
        double eps, double h, double runaway):
    """Advance A in place by d1.shape[0] classic RK4 steps of quintic1d.

    d1[n, s], d2[n, s]: D1, D2 at stage s (times tau_n, +dtau/2, +dtau/2, +dtau) of step n.
    U1, U2, ACC: work arrays of A's shape, distinct from A and from each other. Returns
    (steps done, blown): blown is True when the last step done produced NaN, Inf, or |Re A| or |Im A|
    > runaway somewhere (A then holds that step's values).
    """
    cdef Py_ssize_t nx = A.shape[0], nz = A.shape[1], nsteps = d1.shape[0], n = 0, done = 0
    cdef double half = 0.5 * dtau, third = dtau / 3.0, sixth = dtau / 6.0, thr2 = runaway * runaway
    cdef int bad = 0
    _check(A, U1, U2, ACC, d1, d2)
    cdef double* pa = <double*> &A[0, 0]
    cdef double* p1 = <double*> &U1[0, 0]
    cdef double* p2 = <double*> &U2[0, 0]
    cdef double* pc = <double*> &ACC[0, 0]
    with nogil:
        for n in range(nsteps):
            _first_quintic1d(pa, p1, pc, nx, nz, half, sixth, sigma_c, D, d1[n, 0], d2[n, 0], beta_bar, gamma_bar, eps, h)
            _mid_quintic1d(p1, pa, p2, pc, nx, nz, half, third, sigma_c, D, d1[n, 1], d2[n, 1], beta_bar, gamma_bar, eps, h)
            _mid_quintic1d(p2, pa, p1, pc, nx, nz, dtau, third, sigma_c, D, d1[n, 2], d2[n, 2], beta_bar, gamma_bar, eps, h)
            bad = _last_quintic1d(p1, pa, pc, nx, nz, sixth, thr2, sigma_c, D, d1[n, 3], d2[n, 3], beta_bar, gamma_bar,
                            eps, h)
            done = n + 1
            if bad:
                break
    return done, bool(bad)


def rhs_quintic1d(double complex[:, ::1] A, double complex[:, ::1] out, double sigma_c, double D, double D1,
        double D2, double beta_bar, double gamma_bar, double eps, double h):
    """out = F(A) of quintic1d with D1, D2 given (out distinct from A)."""
    if A.shape[0] != out.shape[0] or A.shape[1] != out.shape[1]:
        raise ValueError("out must have A's shape")
    if A.shape[1] < 3:
        raise ValueError("need at least 3 points along zeta")
    with nogil:
        _rhs_quintic1d(<double*> &A[0, 0], <double*> &out[0, 0], A.shape[0], A.shape[1], sigma_c, D, D1, D2,
                 beta_bar, gamma_bar, eps, h)

RK4 = {"cubic2d": rk4_cubic2d, "quintic2d": rk4_quintic2d, "cubic1d": rk4_cubic1d, "quintic1d": rk4_quintic1d}
RHS = {"cubic2d": rhs_cubic2d, "quintic2d": rhs_quintic2d, "cubic1d": rhs_cubic1d, "quintic1d": rhs_quintic1d}
