/*
 * The engine's own sin, cos, tan, asin, acos, atan, atan2, exp, expm1, log, tanh and hypot.
 *
 * The C library's are not the same everywhere: glibc picks its FMA code for sin, cos,
 * atan2 and asin on CPUs that have FMA and AVX2 and other code on those that do not
 * (about one result in 1,500 differs in its last bit), aarch64 and other systems have
 * libraries of their own. The engine turns a last bit into a different decision, so a
 * seed would not give the same bytes on every machine. These functions use only
 * IEEE-754 double arithmetic (+, -, *, /, sqrt, exact rounding to a whole number,
 * exact scaling by powers of two, fmod), whose results are the same wherever the code is
 * compiled without contraction into fused multiply-adds and without fast-math (setup.py's
 * flags). Header only: every extension module compiles its own copy with those flags.
 *
 * Method (the textbook one, written for this project):
 * - sin, cos, tan: x less the nearest multiple n of pi/2 (pi/2 in three 33-bit parts,
 *   each product with n exact for |n| < 2^20, the subtractions exact by two-sum), then
 *   the Taylor series of sin and cos on [-pi/4, pi/4] to the 17th and 18th powers (the
 *   next terms are below 1e-19 of the result) with the reduction's tail added to first
 *   order. Beyond |x| = 2^20 pi/2 the argument is first reduced by fmod (exact) modulo a
 *   33-bit 2 pi: still the same bits everywhere, but less accurate the larger |x|.
 * - atan: on [0, 1] from the nearest j/8 (j = 0..8) by atan(x) = atan(j/8) +
 *   atan((x - j/8) / (1 + x j/8)), |t| <= 1/16, the odd series to t^15; above 1 by
 *   pi/2 - atan(1/x). atan2 from atan of the smaller over the larger ratio, the quadrant
 *   from the signs, and C99's special values (signed zeros, infinities, NaN).
 * - asin(x) = atan2(x, sqrt((1 - x)(1 + x))), acos(x) = atan2(sqrt((1 - x)(1 + x)), x).
 * - exp: x = k ln 2 + r (ln 2 in a 32-bit and a rounded part), the Taylor series of
 *   exp(r) to r^14, scaled by 2^k (ldexp). log: x = 2^e m, m in [sqrt(1/2), sqrt(2)),
 *   log m = 2 atanh(s), s = (m - 1) / (m + 1), the series to s^23. expm1 by the
 *   same series near 0; tanh(x) = -e / (2 + e), e = expm1(-2|x|).
 * - hypot: sqrt(x^2 + y^2), scaled by a power of two far from 1.
 * Errors (tests/core/test_libm.py, against 60-digit decimal references): within one
 * unit in the last place for sin, cos, exp and hypot, two for tan, asin, acos, atan,
 * atan2 and log, 2.5 for tanh, on the ranges the engine uses.
 *
 * The constants come from packaging/make_pf_math_constants.py (exact arithmetic).
 */
#ifndef PF_MATH_H
#define PF_MATH_H

#include <math.h>

/* C99 inline; older MSVC C compilers spell it __inline */
#if defined(_MSC_VER) && !defined(__cplusplus)
#define PF_INLINE __inline
#else
#define PF_INLINE inline
#endif

/* BEGIN CONSTANTS (packaging/make_pf_math_constants.py) */
static const double PF_INV_PIO2 = 0.6366197723675814;  /* 2 / pi */
static const double PF_PIO2_1 = 1.5707963267341256;  /* pi / 2: its first 33 bits */
static const double PF_PIO2_2 = 6.077100506303966e-11;  /* the next 33 */
static const double PF_PIO2_3 = 2.0222662487111665e-21;  /* the next 33 */
static const double PF_PIO2_3T = 8.4784276603689e-32;  /* the rest, rounded */
static const double PF_PIO2_HI = 1.5707963267948966;  /* pi / 2, rounded */
static const double PF_PIO2_LO = 6.123233995736766e-17;  /* pi / 2 - PF_PIO2_HI */
static const double PF_PI_HI = 3.141592653589793;  /* pi, rounded */
static const double PF_PI_LO = 1.2246467991473532e-16;  /* pi - PF_PI_HI */
static const double PF_3PIO4 = 2.356194490192345;  /* 3 pi / 4, rounded */
static const double PF_LN2_HI = 0.6931471803691238;  /* ln 2: its first 32 bits */
static const double PF_LN2_LO = 1.9082149292705877e-10;  /* ln 2 - PF_LN2_HI, rounded */
static const double PF_INV_LN2 = 1.4426950408889634;  /* 1 / ln 2 */
static const double PF_ATAN_HI[9] = {0.0, 0.12435499454676144, 0.24497866312686414, 0.35877067027057225, 0.4636476090008061, 0.5585993153435624, 0.6435011087932844, 0.7188299996216245, 0.7853981633974483};  /* atan(j / 8), rounded */
static const double PF_ATAN_LO[9] = {0.0, -3.1253241424539383e-18, 1.0698755618734451e-17, -2.4623815582638635e-17, 2.2698777452961687e-17, -5.4556305485916264e-18, 1.5834785051444286e-17, -2.1478388444456983e-17, 3.061616997868383e-17};  /* atan(j / 8) - PF_ATAN_HI[j], rounded */
static const double PF_SIN_C[8] = {-0.16666666666666666, 0.008333333333333333, -0.0001984126984126984, 2.7557319223985893e-06, -2.505210838544172e-08, 1.6059043836821613e-10, -7.647163731819816e-13, 2.8114572543455206e-15};  /* (-1)^k / (2k + 1)!, k = 1..8 */
static const double PF_COS_C[8] = {0.041666666666666664, -0.001388888888888889, 2.48015873015873e-05, -2.755731922398589e-07, 2.08767569878681e-09, -1.1470745597729725e-11, 4.779477332387385e-14, -1.5619206968586225e-16};  /* (-1)^k / (2k)!, k = 2..9 */
static const double PF_ATAN_C[7] = {-0.3333333333333333, 0.2, -0.14285714285714285, 0.1111111111111111, -0.09090909090909091, 0.07692307692307693, -0.06666666666666667};  /* (-1)^k / (2k + 1), k = 1..7 */
static const double PF_ATANH_C[11] = {0.3333333333333333, 0.2, 0.14285714285714285, 0.1111111111111111, 0.09090909090909091, 0.07692307692307693, 0.06666666666666667, 0.058823529411764705, 0.05263157894736842, 0.047619047619047616, 0.043478260869565216};  /* 1 / (2k + 1), k = 1..11 */
static const double PF_EXP_C[13] = {0.5, 0.16666666666666666, 0.041666666666666664, 0.008333333333333333, 0.001388888888888889, 0.0001984126984126984, 2.48015873015873e-05, 2.7557319223985893e-06, 2.755731922398589e-07, 2.505210838544172e-08, 2.08767569878681e-09, 1.6059043836821613e-10, 1.1470745597729725e-11};  /* 1 / k!, k = 2..14 */
/* END CONSTANTS */

/* x less the nearest multiple n of pi/2, as y0 + y1 (|y1| tiny): returns n. */
static PF_INLINE int pf__reduce(double x, double *y0, double *y1)
{
    double ax = fabs(x), fn, r, w, s, e1, bb, w3, s2, e2, tail, y;
    if (ax <= 0.7853981633974483) {
        *y0 = x;
        *y1 = 0.0;
        return 0;
    }
    if (!(ax < 1647099.3291652855)) { /* 2^20 pi/2, or inf or nan */
        if (!isfinite(x)) {
            *y0 = x - x; /* nan */
            *y1 = 0.0;
            return 0;
        }
        x = fmod(x, 4.0 * PF_PIO2_1); /* exact */
    }
    fn = rint(x * PF_INV_PIO2);
    r = x - fn * PF_PIO2_1; /* exact: fn * PF_PIO2_1 is, and close to x */
    w = fn * PF_PIO2_2;     /* exact */
    s = r - w;              /* two-sum: s + e1 = r - w */
    bb = s - r;
    e1 = (r - (s - bb)) + (-w - bb);
    w3 = fn * PF_PIO2_3; /* exact */
    s2 = s - w3;
    bb = s2 - s;
    e2 = (s - (s2 - bb)) + (-w3 - bb);
    tail = (e1 + e2) - fn * PF_PIO2_3T;
    y = s2 + tail;
    *y0 = y;
    *y1 = tail - (y - s2);
    return (int)fn;
}

/* sin(y0 + y1) for |y0| <= pi/4 (a little more), |y1| tiny. */
static PF_INLINE double pf__ksin(double y0, double y1)
{
    double z = y0 * y0;
    double p = PF_SIN_C[1] + z * (PF_SIN_C[2] + z * (PF_SIN_C[3] + z * (PF_SIN_C[4]
               + z * (PF_SIN_C[5] + z * (PF_SIN_C[6] + z * PF_SIN_C[7])))));
    double s = z * y0;
    return y0 + (s * (PF_SIN_C[0] + z * p) + (y1 - 0.5 * z * y1));
}

/* cos(y0 + y1) for |y0| <= pi/4 (a little more), |y1| tiny. */
static PF_INLINE double pf__kcos(double y0, double y1)
{
    double z = y0 * y0;
    double q = PF_COS_C[0] + z * (PF_COS_C[1] + z * (PF_COS_C[2] + z * (PF_COS_C[3]
               + z * (PF_COS_C[4] + z * (PF_COS_C[5] + z * (PF_COS_C[6] + z * PF_COS_C[7]))))));
    double hz = 0.5 * z;
    double w = 1.0 - hz;
    return w + (((1.0 - w) - hz) + (z * z * q - y0 * y1));
}

static PF_INLINE double pf_sin(double x)
{
    double y0, y1;
    int n;
    if (fabs(x) < 7.450580596923828e-09) /* 2^-27: sin x rounds to x (and keeps -0) */
        return x;
    n = pf__reduce(x, &y0, &y1);
    switch (n & 3) {
    case 0: return pf__ksin(y0, y1);
    case 1: return pf__kcos(y0, y1);
    case 2: return -pf__ksin(y0, y1);
    default: return -pf__kcos(y0, y1);
    }
}

static PF_INLINE double pf_cos(double x)
{
    double y0, y1;
    int n;
    if (fabs(x) < 7.450580596923828e-09) /* 2^-27: cos x rounds to 1 */
        return 1.0;
    n = pf__reduce(x, &y0, &y1);
    switch (n & 3) {
    case 0: return pf__kcos(y0, y1);
    case 1: return -pf__ksin(y0, y1);
    case 2: return -pf__kcos(y0, y1);
    default: return pf__ksin(y0, y1);
    }
}

/* sin(x) and cos(x) from one reduction: the bits of pf_sin(x) and pf_cos(x). */
static PF_INLINE void pf_sincos(double x, double *sn, double *cs)
{
    double y0, y1, ks, kc;
    int n;
    if (fabs(x) < 7.450580596923828e-09) {
        *sn = x;
        *cs = 1.0;
        return;
    }
    n = pf__reduce(x, &y0, &y1);
    ks = pf__ksin(y0, y1);
    kc = pf__kcos(y0, y1);
    switch (n & 3) {
    case 0: *sn = ks; *cs = kc; break;
    case 1: *sn = kc; *cs = -ks; break;
    case 2: *sn = -ks; *cs = -kc; break;
    default: *sn = -kc; *cs = ks; break;
    }
}

static PF_INLINE double pf_tan(double x)
{
    double y0, y1;
    int n;
    if (fabs(x) < 7.450580596923828e-09)
        return x;
    n = pf__reduce(x, &y0, &y1);
    if (n & 1)
        return -pf__kcos(y0, y1) / pf__ksin(y0, y1);
    return pf__ksin(y0, y1) / pf__kcos(y0, y1);
}

/* atan(x) for 0 <= x <= 1. */
static PF_INLINE double pf__atan01(double x)
{
    int j = (int)rint(x * 8.0);
    double c = (double)j * 0.125;
    double t = j == 0 ? x : (x - c) / (1.0 + x * c);
    double z = t * t;
    double p = PF_ATAN_C[0] + z * (PF_ATAN_C[1] + z * (PF_ATAN_C[2] + z * (PF_ATAN_C[3]
               + z * (PF_ATAN_C[4] + z * (PF_ATAN_C[5] + z * PF_ATAN_C[6])))));
    return PF_ATAN_HI[j] + (PF_ATAN_LO[j] + (t + t * z * p));
}

static PF_INLINE double pf_atan(double x)
{
    double ax = fabs(x), a;
    if (isnan(x))
        return x + x;
    if (ax <= 1.0)
        a = pf__atan01(ax);
    else
        a = PF_PIO2_HI - (pf__atan01(1.0 / ax) - PF_PIO2_LO);
    return copysign(a, x);
}

static PF_INLINE double pf_atan2(double y, double x)
{
    double ax = fabs(x), ay = fabs(y), a;
    if (isnan(x) || isnan(y))
        return x + y;
    if (ay == 0.0)
        a = signbit(x) ? PF_PI_HI : 0.0;
    else if (ax == 0.0)
        a = PF_PIO2_HI;
    else if (isinf(ax))
        a = isinf(ay) ? (signbit(x) ? PF_3PIO4 : PF_ATAN_HI[8]) : (signbit(x) ? PF_PI_HI : 0.0);
    else if (isinf(ay))
        a = PF_PIO2_HI;
    else {
        if (ay <= ax)
            a = pf__atan01(ay / ax);
        else
            a = PF_PIO2_HI - (pf__atan01(ax / ay) - PF_PIO2_LO);
        if (signbit(x))
            a = PF_PI_HI - (a - PF_PI_LO);
    }
    return copysign(a, y);
}

static PF_INLINE double pf_asin(double x)
{
    double ax = fabs(x);
    if (isnan(x))
        return x + x;
    if (ax > 1.0)
        return (x - x) / (x - x); /* nan */
    if (ax < 7.450580596923828e-09)
        return x;
    return copysign(pf_atan2(ax, sqrt((1.0 - ax) * (1.0 + ax))), x);
}

static PF_INLINE double pf_acos(double x)
{
    if (isnan(x))
        return x + x;
    if (fabs(x) > 1.0)
        return (x - x) / (x - x); /* nan */
    return pf_atan2(sqrt((1.0 - x) * (1.0 + x)), x);
}

static PF_INLINE double pf_exp(double x)
{
    double k, r, q, y;
    if (isnan(x))
        return x + x;
    if (x > 709.782712893384)
        return INFINITY;
    if (x < -745.1332191019412)
        return 0.0;
    k = rint(x * PF_INV_LN2);
    r = (x - k * PF_LN2_HI) - k * PF_LN2_LO; /* the first subtraction is exact */
    q = r * r * (PF_EXP_C[0] + r * (PF_EXP_C[1] + r * (PF_EXP_C[2] + r * (PF_EXP_C[3]
        + r * (PF_EXP_C[4] + r * (PF_EXP_C[5] + r * (PF_EXP_C[6] + r * (PF_EXP_C[7]
        + r * (PF_EXP_C[8] + r * (PF_EXP_C[9] + r * (PF_EXP_C[10] + r * (PF_EXP_C[11]
        + r * PF_EXP_C[12]))))))))))));
    y = 1.0 + (r + q);
    return ldexp(y, (int)k);
}

/* exp(x) - 1, accurate also near 0. */
static PF_INLINE double pf_expm1(double x)
{
    double q;
    if (!(fabs(x) <= 0.34657359027997264)) /* ln 2 / 2, or nan */
        return isnan(x) ? x + x : pf_exp(x) - 1.0;
    if (fabs(x) < 7.450580596923828e-09)
        return x;
    q = x * x * (PF_EXP_C[0] + x * (PF_EXP_C[1] + x * (PF_EXP_C[2] + x * (PF_EXP_C[3]
        + x * (PF_EXP_C[4] + x * (PF_EXP_C[5] + x * (PF_EXP_C[6] + x * (PF_EXP_C[7]
        + x * (PF_EXP_C[8] + x * (PF_EXP_C[9] + x * (PF_EXP_C[10] + x * (PF_EXP_C[11]
        + x * PF_EXP_C[12]))))))))))));
    return x + q;
}

/* tanh(x) = -e / (2 + e), e = expm1(-2 |x|), with the sign of x. */
static PF_INLINE double pf_tanh(double x)
{
    double ax = fabs(x), e;
    if (isnan(x))
        return x + x;
    if (ax < 7.450580596923828e-09)
        return x;
    if (ax > 22.0)
        return copysign(1.0, x);
    e = pf_expm1(-2.0 * ax);
    return copysign(-e / (2.0 + e), x);
}

static PF_INLINE double pf_log(double x)
{
    double m, f, s, z, p, e;
    int ei;
    if (isnan(x))
        return x + x;
    if (x < 0.0)
        return (x - x) / (x - x); /* nan */
    if (x == 0.0)
        return -INFINITY;
    if (isinf(x))
        return x;
    m = frexp(x, &ei); /* exact: x = m 2^ei, m in [1/2, 1) */
    if (m < 0.7071067811865476) {
        m = 2.0 * m;
        ei -= 1;
    }
    e = (double)ei;
    f = m - 1.0; /* exact */
    s = f / (2.0 + f);
    z = s * s;
    p = z * (PF_ATANH_C[0] + z * (PF_ATANH_C[1] + z * (PF_ATANH_C[2] + z * (PF_ATANH_C[3]
        + z * (PF_ATANH_C[4] + z * (PF_ATANH_C[5] + z * (PF_ATANH_C[6] + z * (PF_ATANH_C[7]
        + z * (PF_ATANH_C[8] + z * (PF_ATANH_C[9] + z * PF_ATANH_C[10]))))))))));
    return e * PF_LN2_HI + (e * PF_LN2_LO + (2.0 * s + 2.0 * s * p));
}

static PF_INLINE double pf_hypot(double x, double y)
{
    double ax = fabs(x), ay = fabs(y), t;
    if (isinf(ax) || isinf(ay))
        return INFINITY;
    if (isnan(ax) || isnan(ay))
        return ax + ay;
    if (ax < ay) {
        t = ax;
        ax = ay;
        ay = t;
    }
    if (ax > 1e150) { /* x^2 would overflow: scale by 2^-600 and back, exactly */
        ax *= 2.409919865102884e-181;
        ay *= 2.409919865102884e-181;
        return sqrt(ax * ax + ay * ay) * 4.149515568880993e+180;
    }
    if (ax < 1e-150) { /* y^2 and maybe x^2 would underflow */
        ax *= 4.149515568880993e+180;
        ay *= 4.149515568880993e+180;
        return sqrt(ax * ax + ay * ay) * 2.409919865102884e-181;
    }
    return sqrt(ax * ax + ay * ay);
}

#endif
