/* Scalar interval kernels shared by the C extensions (_accel.c, contract/_tape.c).
 *
 * Error-free transformations in round-to-nearest (the FPU mode is never touched), then
 * rounding to the neighbouring float only where the exact error points outward. Users
 * compile with -ffp-contract=off (TwoSum relies on separately rounded operations; the
 * fused multiply-add of TwoProduct is explicit) and may use -fno-trapping-math
 * -fno-math-errno (no FP flag or errno is read here).
 * Empty intervals are (+inf, -inf). docs/rounding.md has the maths.
 */
#ifndef BOUNDFIT_KERNELS_H
#define BOUNDFIT_KERNELS_H
#include <math.h>
#include <stdint.h>
#include <string.h>

/* the kernels are small and must be inlined into the loops for these to vectorize */
#if defined(__GNUC__)
#define KERNEL static inline __attribute__((always_inline))
#else
#define KERNEL static inline
#endif

#define TINY 0x1p-960
#define PRODUCT_MAX 0x1p1020
#define SPLIT 134217729.0 /* 2**27 + 1 */
#define MAXF 0x1.fffffffffffffp1023

/* Branch-free helpers: rounding directions depend on data signs, which are random, and a
 * mispredicted branch costs more than the whole computation. */
KERNEL uint64_t bits(double x) { uint64_t u; memcpy(&u, &x, 8); return u; }
KERNEL double from_bits(uint64_t u) { double x; memcpy(&x, &u, 8); return x; }

/* c ? a : b, written so that the compiler if-converts it (blend or cmov, no branch) */
KERNEL double pick(int c, double a, double b) { return c ? a : b; }

KERNEL double min2(double a, double b) { return pick(a < b, a, b); }
KERNEL double max2(double a, double b) { return pick(a > b, a, b); }

/* the least float above x: succ(+-0) = 2**-1074, succ(-inf) = -MAX, succ(inf) = inf */
KERNEL double succ(double x)
{
    double z = x + 0.0; /* -0 -> +0 */
    uint64_t u = bits(z);
    u += (z < 0) ? (uint64_t)-1 : (uint64_t)1;
    return (z == INFINITY) ? z : from_bits(u);
}

KERNEL double pred(double x) { return -succ(-x); }

/* round v + e up (down), e the exact error or NaN (unknown: widen) */
KERNEL double round_up(double v, double e) { return pick(e <= 0, v, succ(v)); }
KERNEL double round_down(double v, double e) { return pick(e >= 0, v, pred(v)); }

/* numpy's fmax(r, -MAX) / fmin(r, MAX): a rounded bound never passes the finite range */
KERNEL double floor_max(double r) { return pick(r < -MAXF, -MAXF, r); }
KERNEL double ceil_max(double r) { return pick(r > MAXF, MAXF, r); }

/* s = fl(a + b), e = a + b - s exactly; near overflow an intermediate can overflow while
 * s does not: then the halved operands (exact, they are huge) give e/2 */
KERNEL double two_sum(double a, double b, double *e)
{
    double s = a + b, bb = s - a, ha = a * 0.5, hb = b * 0.5, hs = ha + hb, hbb = hs - ha;
    double full = (a - (s - bb)) + (b - bb), half = ((ha - (hs - hbb)) + (hb - hbb)) * 2.0;
    *e = pick(full != full && fabs(s) <= MAXF, half, full);
    return s;
}

/* p = fl(a*b) and e = a*b - p exactly (one fused multiply-add) where TINY <= |p| <=
 * PRODUCT_MAX; 0 * anything is exactly 0; an underflow to 0 gives e = +-1 (the sign of the
 * exact product); elsewhere e is NaN (unknown). */
KERNEL double two_prod(double a, double b, double *e)
{
    double p = a * b, ap = fabs(p);
    /* the exact error by one fused multiply-add, NaN where Dekker's product (the numpy
     * path's) gives NaN: where Veltkamp's split of an operand overflows */
    double exact = __builtin_fma(a, b, -p);
    int split_ok = fabs(SPLIT * a) <= MAXF && fabs(SPLIT * b) <= MAXF;
    double t = pick(ap <= PRODUCT_MAX && split_ok, exact, NAN);
    t = pick(ap >= TINY, t, pick(p == 0, copysign(1.0, a) * copysign(1.0, b), NAN));
    t = pick(a == 0, 0.0, pick(b == 0, 0.0, t));
    *e = t;
    return pick(a == 0, 0.0, pick(b == 0, 0.0, p));
}

KERNEL double add_up(double a, double b)
{
    double e, s = two_sum(a, b, &e);
    return floor_max(round_up(s, e));
}

KERNEL double add_down(double a, double b)
{
    double e, s = two_sum(a, b, &e);
    return ceil_max(round_down(s, e));
}

KERNEL double mul_up(double a, double b)
{
    double e, p = two_prod(a, b, &e);
    return floor_max(round_up(p, e));
}

KERNEL double mul_down(double a, double b)
{
    double e, p = two_prod(a, b, &e);
    return ceil_max(round_down(p, e));
}

/* q = fl(a/b) and err with the sign of a/b - q: the remainder a - q*b is exact. */
KERNEL double div_rem(double a, double b, double *err)
{
    double q = a / b, e, p = two_prod(q, b, &e), r = (a - p) - e;
    *err = pick(a == 0 || fabs(b) == INFINITY, 0.0,
                  pick(fabs(q) <= MAXF, pick(b > 0, r, -r), NAN));
    return q;
}

KERNEL double div_up(double a, double b)
{
    double e, q = div_rem(a, b, &e);
    return floor_max(round_up(q, e));
}

KERNEL double div_down(double a, double b)
{
    double e, q = div_rem(a, b, &e);
    return ceil_max(round_down(q, e));
}

/* s = fl(sqrt(a)) and err with the sign of sqrt(a) - s; tiny or huge a scaled exactly */
KERNEL double sqrt_rem(double a, double *err)
{
    double scaled = a * pick(a < TINY, 0x1p200, pick(a > 0x1p1000, 0x1p-200, 1.0));
    double s = sqrt(scaled), e, p = two_prod(s, s, &e);
    *err = pick(a == 0, 0.0, pick(a == INFINITY, 0.0, (scaled - p) - e));
    return s * pick(a < TINY, 0x1p-100, pick(a > 0x1p1000, 0x1p100, 1.0));
}

/* ---- interval kernels (one element) ---------------------------------------------- */

KERNEL void k_add(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    *lo = add_down(al, bl);
    *hi = add_up(ah, bh);
}

KERNEL void k_sub(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    *lo = add_down(al, -bh);
    *hi = add_up(ah, -bl);
}

KERNEL void k_mul(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    int lo_nonneg = al >= 0, hi_nonneg = ah >= 0;
    *lo = min2(mul_down(al, pick(lo_nonneg, bl, bh)), mul_down(ah, pick(hi_nonneg, bl, bh)));
    *hi = max2(mul_up(al, pick(lo_nonneg, bh, bl)), mul_up(ah, pick(hi_nonneg, bh, bl)));
}

/* 0 not in the divisor: one quotient per bound (as in arithmetic._regular_div) */
KERNEL void k_div_regular(double al, double ah, double bl, double bh, double *lo,
                                 double *hi)
{
    int b_pos = bl > 0;
    double x_lo = pick(b_pos, al, ah), x_hi = pick(b_pos, ah, al);
    double y_lo = pick(x_lo >= 0, bh, bl), y_hi = pick(x_hi >= 0, bl, bh);
    *lo = div_down(x_lo, y_lo);
    *hi = div_up(x_hi, y_hi);
}

KERNEL void k_div(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    if (!(bl <= 0 && bh >= 0)) {
        k_div_regular(al, ah, bl, bh, lo, hi);
        return;
    }
    if (bl == 0 && bh == 0) { *lo = INFINITY; *hi = -INFINITY; return; }
    if (al == 0 && ah == 0) { *lo = 0.0; *hi = 0.0; return; }
    if (al < 0 && ah > 0) { *lo = -INFINITY; *hi = INFINITY; return; }
    {
        int a_pos = al >= 0;
        int has_left = a_pos ? bl < 0 : bh > 0;
        int has_right = a_pos ? bh > 0 : bl < 0;
        *lo = has_left ? -INFINITY : (a_pos ? div_down(al, bh) : div_down(ah, bl));
        *hi = has_right ? INFINITY : (a_pos ? div_up(al, bl) : div_up(ah, bh));
    }
}

KERNEL void k_intersect(double al, double ah, double bl, double bh, double *lo,
                               double *hi)
{
    double l = max2(al, bl), h = min2(ah, bh);
    *lo = pick(l > h, INFINITY, l);
    *hi = pick(l > h, -INFINITY, h);
}

KERNEL void k_sqr(double l, double h, double *lo, double *hi)
{
    double mig = pick(l <= 0 && h >= 0, 0.0, min2(fabs(l), fabs(h)));
    double mag = max2(fabs(l), fabs(h));
    *lo = max2(mul_down(mig, mig), 0.0);
    *hi = mul_up(mag, mag);
}

KERNEL void k_sqrt(double l, double h, double *lo, double *hi)
{
    double e, s = sqrt_rem(max2(l, 0.0), &e), low = max2(round_down(s, e), 0.0);
    s = sqrt_rem(max2(h, 0.0), &e);
    *lo = pick(h < 0, INFINITY, low); /* wholly outside the domain: empty */
    *hi = pick(h < 0, -INFINITY, round_up(s, e));
}

/* Vectorized clones of the hot loops for AVX-512 and AVX2 (with FMA), chosen at run time */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define VECTOR_CLONES __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define VECTOR_CLONES
#endif

#endif
