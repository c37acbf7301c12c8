# The engine's own transcendental functions (pf_math.h): the same bits on every machine
# compiled without contraction and fast-math, where the C library's differ between CPUs
# and systems. Every compiled module cimports these instead of libc.math's.
cdef extern from "pf_math.h" nogil:
    double pf_sin(double x)
    double pf_cos(double x)
    void pf_sincos(double x, double* s, double* c)  # pf_sin's and pf_cos's bits
    double pf_tan(double x)
    double pf_asin(double x)
    double pf_acos(double x)
    double pf_atan(double x)
    double pf_atan2(double y, double x)
    double pf_exp(double x)
    double pf_expm1(double x)
    double pf_log(double x)
    double pf_tanh(double x)
    double pf_hypot(double x, double y)
