# cython: language_level=3, boundscheck=False, wraparound=False, cdivision=True
"""numpy-like elementwise sin, cos, arctan2, arcsin, hypot …, and math-like scalar ones,
computed by the engine's own portable code (``pf_math.h``).

numpy brings vectorised versions of these functions of its own (AVX-512 on CPUs that
have it) whose last bits differ from the C library's, and the C library's differ in
turn between CPUs (glibc's FMA code) and between systems; the engine amplifies a last
bit into a different decision, so a seed would not give the same bytes on every
machine. Every engine module calls these instead of ``np.sin``, ``math.sin`` and the
like: scalars in, a float out; arrays in (broadcast as numpy does), a new float64 array
out, the same shape. ``math.hypot`` is Python's own, the same everywhere, and stays.
"""

import numpy as np

cimport numpy as cnp

from polyform_gui.core._pfmath cimport (
    pf_acos, pf_asin, pf_atan, pf_atan2, pf_cos, pf_exp, pf_hypot, pf_log, pf_sin, pf_tan,
    pf_tanh,
)

cnp.import_array()

ctypedef double (*unary_f)(double) noexcept nogil
ctypedef double (*binary_f)(double, double) noexcept nogil


cdef inline object _unary(object x, unary_f f):
    cdef cnp.ndarray[cnp.float64_t, ndim=1] a, out
    cdef Py_ssize_t i, n
    if isinstance(x, float) or isinstance(x, int):
        return np.float64(f(<double>x))
    arr = np.asarray(x, dtype=np.float64)
    a = np.ascontiguousarray(arr).ravel()
    n = a.shape[0]
    out = np.empty(n, dtype=np.float64)
    with nogil:
        for i in range(n):
            out[i] = f(a[i])
    if arr.ndim == 0:
        return np.float64(out[0])
    return out.reshape(arr.shape)


cdef inline object _binary(object y, object x, binary_f f):
    cdef cnp.ndarray[cnp.float64_t, ndim=1] a, b, out
    cdef Py_ssize_t i, n
    if (isinstance(y, float) or isinstance(y, int)) and (isinstance(x, float) or isinstance(x, int)):
        return np.float64(f(<double>y, <double>x))
    ya, xa = np.broadcast_arrays(np.asarray(y, dtype=np.float64), np.asarray(x, dtype=np.float64))
    shape = ya.shape
    a = np.ascontiguousarray(ya).ravel()
    b = np.ascontiguousarray(xa).ravel()
    n = a.shape[0]
    out = np.empty(n, dtype=np.float64)
    with nogil:
        for i in range(n):
            out[i] = f(a[i], b[i])
    if len(shape) == 0:
        return np.float64(out[0])
    return out.reshape(shape)


cdef double _sin(double x) noexcept nogil:
    return pf_sin(x)
cdef double _cos(double x) noexcept nogil:
    return pf_cos(x)
cdef double _tan(double x) noexcept nogil:
    return pf_tan(x)
cdef double _asin(double x) noexcept nogil:
    return pf_asin(x)
cdef double _acos(double x) noexcept nogil:
    return pf_acos(x)
cdef double _atan(double x) noexcept nogil:
    return pf_atan(x)
cdef double _exp(double x) noexcept nogil:
    return pf_exp(x)
cdef double _log(double x) noexcept nogil:
    return pf_log(x)
cdef double _tanh(double x) noexcept nogil:
    return pf_tanh(x)
cdef double _atan2(double y, double x) noexcept nogil:
    return pf_atan2(y, x)
cdef double _hypot(double x, double y) noexcept nogil:
    return pf_hypot(x, y)


def sin(x):
    """sin(x), elementwise, by pf_math.h."""
    return _unary(x, _sin)


def cos(x):
    """cos(x), elementwise, by pf_math.h."""
    return _unary(x, _cos)


def tan(x):
    """tan(x), elementwise, by pf_math.h."""
    return _unary(x, _tan)


def arcsin(x):
    """asin(x), elementwise, by pf_math.h."""
    return _unary(x, _asin)


def arccos(x):
    """acos(x), elementwise, by pf_math.h."""
    return _unary(x, _acos)


def arctan(x):
    """atan(x), elementwise, by pf_math.h."""
    return _unary(x, _atan)


def exp(x):
    """exp(x), elementwise, by pf_math.h."""
    return _unary(x, _exp)


def log(x):
    """log(x), elementwise, by pf_math.h."""
    return _unary(x, _log)


def tanh(x):
    """tanh(x), elementwise, by pf_math.h."""
    return _unary(x, _tanh)


def arctan2(y, x):
    """atan2(y, x), elementwise (broadcast), by pf_math.h."""
    return _binary(y, x, _atan2)


def hypot(x, y):
    """hypot(x, y), elementwise (broadcast), by pf_math.h."""
    return _binary(x, y, _hypot)


# --------------------------------------------------------------- scalars, as math's


def fsin(double x):
    """sin(x) as a Python float (where the engine would call math.sin)."""
    return pf_sin(x)


def fcos(double x):
    """cos(x) as a Python float (where the engine would call math.cos)."""
    return pf_cos(x)


def fatan2(double y, double x):
    """atan2(y, x) as a Python float (where the engine would call math.atan2)."""
    return pf_atan2(y, x)


def fasin(double x):
    """asin(x) as a Python float; ValueError outside [-1, 1], as math.asin (nan in, nan
    out)."""
    if x > 1.0 or x < -1.0:
        raise ValueError("math domain error")
    return pf_asin(x)


def flog(double x):
    """log(x) as a Python float; ValueError for x <= 0, as math.log (nan in, nan out)."""
    if x <= 0.0:
        raise ValueError("math domain error")
    return pf_log(x)


def ftanh(double x):
    """tanh(x) as a Python float (where the engine would call math.tanh)."""
    return pf_tanh(x)
