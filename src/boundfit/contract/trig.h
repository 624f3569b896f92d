/* sin, cos, exp and log over intervals, and the reverse operations of sin and cos, for the
 * C contractor.
 *
 * Ports of interval/reduction.py (the proved argument reduction: Cody-Waite below 2**20,
 * Payne-Hanek with 2/pi to 1216 bits above; the same digits and the same float operations,
 * so the same results), interval/trig.py (_sincos_kernel) and interval/reverse.py
 * (_sincos_rev_kernel, _periodic_hull, _compare, _half_pi_multiple_plus, _asin_parts), step
 * for step; the docstrings there have the maths. init_reduction_table() must run once (at
 * module init) before any kernel. libm values are widened by LIBM_ULPS ulps each way, as
 * there: sin and cos here are the same glibc functions numpy calls (the same values), asin
 * and acos are glibc's (numpy has its own, so sin_rev and cos_rev may differ from the numpy
 * path's by an ulp or two; both are rigorous). tests/test_tape.py checks them.
 */
#ifndef BOUNDFIT_TRIG_H
#define BOUNDFIT_TRIG_H
#include "../interval/kernels.h"

/* The kernels are inlined into their loops, so that each loop's clone for a wider
 * instruction set (VECTOR_CLONES, tape_loops.h) compiles them for it; the rare
 * Payne-Hanek path stays out of line. */
#if defined(__GNUC__)
#define TRIG_KERNEL static inline __attribute__((always_inline))
#define TRIG_RARE static __attribute__((noinline))
#else
#define TRIG_KERNEL static inline
#define TRIG_RARE static
#endif

#define LIBM_ULPS 2
#define INV_HALF_PI 0.6366197723675814 /* fl(2/pi) */
#define INDEX_LIMIT 0x1p50
#define WIDE 8.0
#define SLOPE_PAD 0x1p-51
#define OUT (1.0 + 0x1p-50)
#define H1 0x1.921fb54442d18p+0       /* fl(pi/2) < pi/2 */
#define R_LO 0x1.1a62633145c06p-54    /* pi/2 - H1 lies in [R_LO, R_HI] */
#define R_HI 0x1.1a62633145c07p-54
#define PERIOD_LIMIT 0x1p50         /* float period index proved below this */
#define SQRT_HALF 0.7071067811865476

/* ---- argument reduction: a port of interval/reduction.py, step for step ------------- */

#define QUARTER_PI 0.7853981633974483 /* fl(pi/4) < pi/4 */
#define FAST_LIMIT 0x1p20
#define RED_P1 0x1.921fb54442d18p+0
#define RED_P2 0x1.1a62633145c07p-54
#define RED_C1 0x1.921fb54400000p+0
#define RED_C2 0x1.0b4611a600000p-34
#define RED_C3 0x1.3198a2e000000p-69
#define RED_C4 0x1.b839a252049c1p-104
#define ERR_RELATIVE 0x1p-99
#define ERR_ABSOLUTE 0x1p-130
#define RED_DIGIT 27
#define RED_DIGITS 8
#define RED_WIDTH (RED_DIGIT * RED_DIGITS)
#define RED_MIN_E (-53)
#define RED_ROWS 1025
#define RED_MASK ((UINT64_C(1) << RED_DIGIT) - 1)
#define RED_FRAC7 ((UINT64_C(1) << 25) - 1)

/* floor(2/pi * 2**1216), 32 bits a word (reduction.TWO_OVER_PI_HEX) */
static const uint32_t TWO_OVER_PI_WORDS[38] = {
    0xA2F9836E, 0x4E441529, 0xFC2757D1, 0xF534DDC0, 0xDB629599, 0x3C439041,
    0xFE5163AB, 0xDEBBC561, 0xB7246E3A, 0x424DD2E0, 0x06492EEA, 0x09D1921C,
    0xFE1DEB1C, 0xB129A73E, 0xE88235F5, 0x2EBB4484, 0xE99C7026, 0xB45F7E41,
    0x3991D639, 0x835339F4, 0x9C845F8B, 0xBDF9283B, 0x1FF897FF, 0xDE05980F,
    0xEF2F118B, 0x5A0A6D1F, 0x6D367ECF, 0x27CB09B7, 0x4F463F66, 0x9E5FEA2D,
    0x7527BAC7, 0xEBE5F17B, 0x3D0739F7, 0x8A5292EA, 0x6BFB5FB1, 0x1F8D5D08,
    0x56033046, 0xFC7B6BAB};

/* digit k of the window G of exponent E is RED_TABLE[k][E - RED_MIN_E] */
static uint64_t RED_TABLE[RED_DIGITS][RED_ROWS];

/* sum_{t < len} b_{s+t} 2**(len-1-t), b_i the i-th bit of 2/pi (0 for i <= 0) */
static uint64_t two_over_pi_bits(int s, int len)
{
    uint64_t v = 0;
    int t;
    for (t = 0; t < len; t++) {
        int i = s + t, bit = 0;
        if (i >= 1) bit = (TWO_OVER_PI_WORDS[(i - 1) >> 5] >> (31 - ((i - 1) & 31))) & 1;
        v = (v << 1) | (uint64_t)bit;
    }
    return v;
}

/* G = bits b_{E-1} ... b_{E+W-2}: digit k starts at bit E - 1 + W - 27 (k + 1) */
static void init_reduction_table(void)
{
    int row, k;
    for (row = 0; row < RED_ROWS; row++)
        for (k = 0; k < RED_DIGITS; k++)
            RED_TABLE[k][row] = two_over_pi_bits(row + RED_MIN_E - 1 + RED_WIDTH
                                                 - RED_DIGIT * (k + 1), RED_DIGIT);
}

TRIG_KERNEL double plain_two_sum(double a, double b, double *e)
{
    double s = a + b, bb = s - a;
    *e = (a - (s - bb)) + (b - bb);
    return s;
}

/* Cody-Waite for fl(pi/4) < |x| < 2**20 */
TRIG_KERNEL int reduce_moderate(double x, double *r_hi, double *r_lo)
{
    double n = rint(x * INV_HALF_PI), a = x - n * RED_C1, e, e2, s;
    s = plain_two_sum(a, -(n * RED_C2), &e);
    s = plain_two_sum(s, -(n * RED_C3), &e2);
    *r_hi = plain_two_sum(s, (e + e2) - n * RED_C4, r_lo);
    return (int)((int64_t)n & 3);
}

/* Payne-Hanek for 0.5 <= ax < inf: q and r of ax */
TRIG_RARE int reduce_magnitude(double ax, double *r_hi, double *r_lo)
{
    int e, c, q, up;
    double mant = frexp(ax, &e), t7, t6, t5, t4, t3, h, e1, e2, e3, sigma, fh, fl, p, ex, b2;
    uint64_t M = (uint64_t)(mant * 0x1p53), m0 = M & RED_MASK, m1 = M >> RED_DIGIT;
    uint64_t carry = 0, prev = 0, d[RED_DIGITS], flip;
    int row = e - 53 - RED_MIN_E;
    for (c = 0; c < RED_DIGITS; c++) {
        uint64_t g = RED_TABLE[c][row], column = m0 * g;
        if (c) column += m1 * prev + carry;
        prev = g;
        carry = column >> RED_DIGIT;
        d[c] = column & RED_MASK;
    }
    q = (int)(d[7] >> 25);
    up = (int)((d[7] >> 24) & 1);
    if (up) q = (q + 1) & 3;
    flip = up ? RED_MASK : 0;
    t7 = (double)((d[7] ^ flip) & RED_FRAC7) * 0x1p-25;
    t6 = (double)((d[6] ^ flip) & RED_MASK) * 0x1p-52;
    t5 = (double)((d[5] ^ flip) & RED_MASK) * 0x1p-79;
    t4 = (double)((d[4] ^ flip) & RED_MASK) * 0x1p-106;
    t3 = (double)((d[3] ^ flip) & RED_MASK) * 0x1p-133;
    h = t7 + t6;
    h = plain_two_sum(h, t5, &e1);
    h = plain_two_sum(h, t4, &e2);
    h = plain_two_sum(h, t3, &e3);
    sigma = (e1 + e2) + e3;
    fh = h + sigma;
    fl = sigma - (fh - h);
    p = fh * RED_P1;
    ex = __builtin_fma(fh, RED_P1, -p); /* exact, as Dekker's product in numpy */
    b2 = ex + (fh * RED_P2 + fl * RED_P1);
    *r_hi = p + b2;
    *r_lo = b2 - (*r_hi - p);
    if (up) {
        *r_hi = -*r_hi;
        *r_lo = -*r_lo;
    }
    return q;
}

/* x = n pi/2 + r: returns q = n mod 4, r = r_hi + d with d in [*d_lo, *d_hi] */
TRIG_KERNEL int reduce_half_pi(double x, double *r_hi, double *d_lo, double *d_hi)
{
    double ax = fabs(x), r_lo, err;
    int q;
    if (!(ax > QUARTER_PI) || !(ax < INFINITY)) {
        *r_hi = x;
        *d_lo = *d_hi = 0.0;
        return 0;
    }
    if (ax < FAST_LIMIT) {
        q = reduce_moderate(x, r_hi, &r_lo);
    } else {
        q = reduce_magnitude(ax, r_hi, &r_lo);
        if (x < 0) {
            q = (-q) & 3;
            *r_hi = -*r_hi;
            r_lo = -r_lo;
        }
    }
    err = fabs(*r_hi) * ERR_RELATIVE + ERR_ABSOLUTE;
    *d_lo = r_lo - 2.0 * err;
    *d_hi = r_lo + 2.0 * err;
    return q;
}

/* reduction.reduce_enclosed: q and r_dn <= r <= r_up */
TRIG_KERNEL int reduce_enclosed(double x, double *r_dn, double *r_up)
{
    double r, d_lo, d_hi;
    int q = reduce_half_pi(x, &r, &d_lo, &d_hi);
    *r_dn = add_down(r, d_lo);
    *r_up = add_up(r, d_hi);
    return q;
}

/* ---- sin and cos: ports of interval/trig.py ---------------------------------------- */

/* v moved LIBM_ULPS floats up (down): succ (pred) LIBM_ULPS times. Where every step stays
 * on one side of zero and below infinity (|v| in [2**-1000, 2**1000]) that is the bit
 * pattern moved by LIBM_ULPS (away from zero or towards it); elsewhere the steps one by
 * one. */
TRIG_KERNEL double libm_step(double v, int up)
{
    double z = v + 0.0, a = fabs(z);
    int i;
    if (a >= 0x1p-1000 && a <= 0x1p1000) {
        int away = (z > 0) == up;
        uint64_t u = bits(z);
        return from_bits(away ? u + LIBM_ULPS : u - LIBM_ULPS);
    }
    for (i = 0; i < LIBM_ULPS; i++) z = up ? succ(z) : pred(z);
    return z;
}

TRIG_KERNEL double libm_up(double v) { return libm_step(v, 1); }

TRIG_KERNEL double libm_down(double v) { return libm_step(v, 0); }

/* a + b rounded up (down) where no intermediate can overflow (|a|, |b| < 2**1000, or
 * either NaN): add_up (add_down) without its overflow guards, which never apply there */
TRIG_KERNEL double add_up_moderate(double a, double b)
{
    double e, s = plain_two_sum(a, b, &e);
    return round_up(s, e);
}

TRIG_KERNEL double add_down_moderate(double a, double b)
{
    double e, s = plain_two_sum(a, b, &e);
    return round_down(s, e);
}

/* numpy's float mod: the sign of the divisor */
TRIG_KERNEL double mod4(double a)
{
    double m = fmod(a, 4.0);
    return (m != 0 && m < 0) ? m + 4.0 : m;
}

/* is there j = residue (mod 4) with n_lo < j <= n_hi? */
TRIG_KERNEL int between(double n_lo, double n_hi, double residue)
{
    return floor((n_hi - residue) / 4.0) > floor((n_lo - residue) / 4.0);
}

/* x = n pi/2 + r (q = n mod 4, the error of r in [d_lo, d_hi]), with libm's sin r, cos r */
typedef struct { int q; double r, d_lo, d_hi, sin_r, cos_r; } Reduced;

/* floor(x / (pi/2)), exact for |x| < 2**50 */
TRIG_KERNEL double floor_index(double x, const Reduced *red)
{
    double t = rint(x * INV_HALF_PI);
    int64_t shift = ((int64_t)red->q - (int64_t)t) & 3;
    return t + (shift == 3 ? -1.0 : (double)shift) - (red->r < 0 ? 1.0 : 0.0);
}

/* trig._indices: floor indices exact up to a common multiple of 4; *full: holds a period */
TRIG_KERNEL void indices(double lo, double hi, const Reduced *a, const Reduced *b,
                           double *n_lo, double *n_hi, int *small, int *full)
{
    *small = fabs(lo) < INDEX_LIMIT && fabs(hi) < INDEX_LIMIT;
    *full = !isfinite(lo) || !isfinite(hi);
    if (*small) {
        *n_lo = floor_index(lo, a);
        *n_hi = floor_index(hi, b);
    } else {
        double width = hi - lo;
        double phi_lo = a->r * INV_HALF_PI + (a->r < 0 ? 1.0 : 0.0);
        double phi_hi = b->r * INV_HALF_PI + (b->r < 0 ? 1.0 : 0.0);
        double base = mod4((double)a->q - (a->r < 0 ? 1.0 : 0.0));
        *n_lo = base;
        *n_hi = base + rint(width * INV_HALF_PI + phi_lo - phi_hi);
        *full = *full || !(width < WIDE);
    }
}

/* bounds of sin r (even) or cos r (odd) at r + d, d in [d_lo, d_hi] (trig._sin_or_cos_of_r) */
TRIG_KERNEL void sin_or_cos_of_r(int odd, const Reduced *red, double x, double *lo,
                                   double *hi)
{
    double r = red->r, s = red->sin_r, c = red->cos_r;
    double up_part = max2(red->d_hi, 0.0), down_part = min2(red->d_lo, 0.0);
    int flip = odd && r > 0, tiny = odd && fabs(r) <= 0x1p-120;
    double u_lo = flip ? -up_part : down_part, u_hi = flip ? -down_part : up_part;
    double slope = (odd ? fabs(s) : c) + SLOPE_PAD, value = odd ? c : s;
    if (tiny) {
        u_lo = min2(-up_part, down_part);
        u_hi = max2(-down_part, up_part);
    }
    *lo = add_down_moderate(libm_down(value), u_lo * slope * OUT);   /* |value| <= 1, u tiny */
    *hi = add_up_moderate(libm_up(value), u_hi * slope * OUT);
    if (x == 0) *lo = *hi = odd ? 1.0 : 0.0;
}

/* sin x (shift 0) or cos x (shift 1) at an endpoint */
TRIG_KERNEL void sincos_endpoint(double x, const Reduced *red, int shift, double *lo,
                                   double *hi)
{
    int quadrant = (red->q + shift) & 3;
    double l, h;
    sin_or_cos_of_r(quadrant & 1, red, x, &l, &h);
    if (quadrant >= 2) {
        *lo = -h;
        *hi = -l;
    } else {
        *lo = l;
        *hi = h;
    }
}

/* [lo, hi] reduced for sin and cos alike: both ends, and the indices between them */
typedef struct {
    Reduced a, b;
    double n_lo, n_hi;
    int small, full;
} TrigArg;

TRIG_KERNEL void reduce_end(double x, Reduced *red)
{
    red->q = reduce_half_pi(x, &red->r, &red->d_lo, &red->d_hi);
    red->sin_r = sin(red->r);          /* once per end: sin and cos of the interval use both */
    red->cos_r = cos(red->r);
}

TRIG_KERNEL void trig_reduce(double lo, double hi, TrigArg *g)
{
    reduce_end(lo, &g->a);
    if (hi == lo) g->b = g->a;         /* a point: one reduction */
    else reduce_end(hi, &g->b);
    indices(lo, hi, &g->a, &g->b, &g->n_lo, &g->n_hi, &g->small, &g->full);
}

/* sin (is_sin) or cos of [lo, hi], nonempty, from its reduction */
TRIG_KERNEL void trig_finish(int is_sin, double lo, double hi, const TrigArg *g,
                               double *rl, double *rh)
{
    double ll, lh, hl, hh, low, high;
    double top = is_sin ? 1.0 : 0.0, bottom = is_sin ? 3.0 : 2.0;
    int shift = is_sin ? 0 : 1, full = g->full || g->n_hi - g->n_lo >= 4.0;
    sincos_endpoint(lo, &g->a, shift, &ll, &lh);
    sincos_endpoint(hi, &g->b, shift, &hl, &hh);
    low = ll < hl ? ll : hl;
    high = lh > hh ? lh : hh;
    if (full || between(g->n_lo, g->n_hi, top)) high = 1.0;
    if (full || between(g->n_lo, g->n_hi, bottom)) low = -1.0;
    if (is_sin && !full && g->small) { /* sin >= 0 on [0, pi], <= 0 on [-pi, 0] */
        if (lo >= 0 && g->n_hi <= 1) low = max2(low, 0.0);
        if (hi <= 0 && g->n_lo >= -2) high = min2(high, 0.0);
    }
    *rl = max2(low, -1.0);       /* max2 (min2): fmax (fmin) where the second is not NaN */
    *rh = min2(high, 1.0);
}

/* sin (is_sin) or cos of [lo, hi], nonempty */
TRIG_KERNEL void k_sincos(int is_sin, double lo, double hi, double *rl, double *rh)
{
    TrigArg g;
    trig_reduce(lo, hi, &g);
    trig_finish(is_sin, lo, hi, &g, rl, rh);
}

/* sin and cos of [lo, hi] with one reduction: the same bounds as two k_sincos calls */
TRIG_KERNEL void k_sincos_both(double lo, double hi, double *sl, double *sh, double *cl,
                               double *ch)
{
    TrigArg g;
    trig_reduce(lo, hi, &g);
    trig_finish(1, lo, hi, &g, sl, sh);
    trig_finish(0, lo, hi, &g, cl, ch);
}

/* asin(v) = N pi/2 + T, |T| <= pi/4, v in [-1, 1]: N and a bound of T (upper when up) */
TRIG_KERNEL void asin_parts(double v, int up, double *n, double *t)
{
    double a = fabs(v);
    if (v > SQRT_HALF || v < -SQRT_HALF) {   /* T from acos |v| (only: half the calls) */
        double ac = acos(a);
        *n = v > 0 ? 1.0 : -1.0;
        if (v > 0) *t = up ? min2(-libm_down(ac), 0.0) : -libm_up(ac);
        else *t = up ? libm_up(ac) : max2(libm_down(ac), 0.0);
        if (a == 1.0) *t = 0.0;
    } else {
        double as = asin(v);
        *n = 0.0;
        *t = v == 0.0 ? 0.0 : up ? libm_up(as) : libm_down(as);
    }
}

/* a lower (upper, when up) bound of the real n pi/2 + t, n integer-valued */
TRIG_KERNEL double half_pi_multiple_plus(double n, double t, int up)
{
    double e, e2, p = two_prod(n, H1, &e), s, r;
    if (up) {
        r = mul_up(n, n >= 0 ? R_HI : R_LO);
        s = two_sum(p, t, &e2);
        return add_up(s, add_up(add_up(e, e2), r));
    }
    r = mul_down(n, n >= 0 ? R_LO : R_HI);
    s = two_sum(p, t, &e2);
    return add_down(s, add_down(add_down(e, e2), r));
}

/* end: may the branch end n pi/2 + t reach x? else: may the start lie at or below x? */
TRIG_KERNEL int compare_branch(double n, double t, double x, int end)
{
    double v = n * H1 + t, diff = v - x;
    double margin = 0x1p-49 * (fabs(n) + fabs(v) + fabs(x));
    if (fabs(diff) <= margin) {
        double bound = half_pi_multiple_plus(n, t, end);
        return end ? bound >= x : bound <= x;
    }
    return end ? diff > margin : diff < -margin;
}

typedef struct { double s_n, s_t, e_n, e_t; } Branch;

/* reverse._local: an end of magnitude >= 2**50 is searched relative to its quadrant */
TRIG_KERNEL int local_end(double x, int *q, double *r_dn, double *r_up)
{
    int big = fabs(x) >= PERIOD_LIMIT && isfinite(x);
    *q = 0;
    *r_dn = *r_up = x;
    if (big) *q = reduce_enclosed(x, r_dn, r_up);
    return big;
}

/* reverse._first_start: lower bound of the start of the first branch reaching xl */
TRIG_KERNEL double first_start(double xl, const Branch *br, double period, double offset,
                               int *found)
{
    static const double down[4] = {2, 1, 0, -1};
    double r_dn, r_up, x_safe, j0, sel_n = 0.0, sel_t = 0.0, start;
    int q, big = local_end(xl, &q, &r_dn, &r_up), ok = isfinite(xl), d, b;
    x_safe = ok ? (big ? r_dn : xl) : 0.0;
    j0 = floor((x_safe - (offset - q) * H1) / (period * H1));
    *found = 0;
    for (d = 0; d < 4; d++) {
        double base = (j0 + down[d]) * period - q;
        for (b = 1; b >= 0; b--)
            if (compare_branch(base + br[b].e_n, br[b].e_t, x_safe, 1)) {
                sel_n = base + br[b].s_n;
                sel_t = br[b].s_t;
                *found = 1;
            }
    }
    start = half_pi_multiple_plus(sel_n, sel_t, 0);
    if (big) start = add_down(xl, add_down(start, -r_up));
    *found = *found && ok;
    return start;
}

/* reverse._last_end: upper bound of the end of the last branch starting at or below xh */
TRIG_KERNEL double last_end(double xh, const Branch *br, double period, double offset,
                            int *found)
{
    static const double upward[4] = {-2, -1, 0, 1};
    double r_dn, r_up, x_safe, j0, sel_n = 0.0, sel_t = 0.0, end;
    int q, big = local_end(xh, &q, &r_dn, &r_up), ok = isfinite(xh), d, b;
    x_safe = ok ? (big ? r_up : xh) : 0.0;
    j0 = floor((x_safe - (offset - q) * H1) / (period * H1));
    *found = 0;
    for (d = 0; d < 4; d++) {
        double base = (j0 + upward[d]) * period - q;
        for (b = 0; b < 2; b++)
            if (compare_branch(base + br[b].s_n, br[b].s_t, x_safe, 0)) {
                sel_n = base + br[b].e_n;
                sel_t = br[b].e_t;
                *found = 1;
            }
    }
    end = half_pi_multiple_plus(sel_n, sel_t, 1);
    if (big) end = add_up(xh, add_up(end, -r_dn));
    *found = *found && ok;
    return end;
}

/* hull of x met with the periodic union of two branches (see reverse._periodic_hull) */
TRIG_KERNEL void periodic_hull(double xl, double xh, const Branch *br, double period,
                               double offset, double *lo, double *hi, int *unproved)
{
    int found_lo, found_hi;
    double start = first_start(xl, br, period, offset, &found_lo);
    double end = last_end(xh, br, period, offset, &found_hi);
    *lo = found_lo ? max2(xl, start) : xl;     /* start, end: not NaN where found */
    *hi = found_hi ? min2(xh, end) : xh;
    /* infinite or huge ends: the caller also tests the forward image */
    *unproved = !(fabs(xl) < PERIOD_LIMIT && fabs(xh) < PERIOD_LIMIT);
}

/* hull of {x' in x : sin x' in c} (is_sin) or cos; operands nonempty */
TRIG_KERNEL void k_sincos_rev(int is_sin, double cl, double ch, double xl, double xh,
                              double *rl, double *rh)
{
    double shift = is_sin ? 0.0 : -1.0, lo_c = max2(cl, -1.0), hi_c = min2(ch, 1.0);
    double a_n, a_t, b_n, b_t, lo, hi;
    int no_c = lo_c > hi_c, unproved, empty;
    Branch br[2];
    if (no_c) lo_c = hi_c = 0.0;
    asin_parts(lo_c, 0, &a_n, &a_t);
    asin_parts(hi_c, 1, &b_n, &b_t);
    br[0].s_n = a_n + shift; br[0].s_t = a_t; br[0].e_n = b_n + shift; br[0].e_t = b_t;
    br[1].s_n = 2 - b_n + shift; br[1].s_t = -b_t; br[1].e_n = 2 - a_n + shift; br[1].e_t = -a_t;
    periodic_hull(xl, xh, br, 4.0, -1.0 + shift, &lo, &hi, &unproved);
    empty = no_c || lo > hi;
    if (unproved && !empty) { /* the forward image may still miss c */
        double fl, fh;
        k_sincos(is_sin, xl, xh, &fl, &fh);
        empty = fh < cl || fl > ch;
    }
    *rl = empty ? INFINITY : lo;
    *rh = empty ? -INFINITY : hi;
}

/* exp and log (as interval/elementary.py's kernels, with the C library's exp and log) */
TRIG_KERNEL void k_exp(double lo, double hi, double *rl, double *rh)
{
    *rl = max2(libm_down(exp(lo)), lo >= 0 ? 1.0 : 0.0);
    *rh = min2(libm_up(exp(hi)), hi <= 0 ? 1.0 : INFINITY);
}

TRIG_KERNEL void k_log(double lo, double hi, double *rl, double *rh)
{
    double low = lo <= 0 ? -INFINITY : libm_down(log(lo));
    double high = libm_up(log(max2(hi, 0.0)));
    low = max2(low, lo >= 1 ? 0.0 : -INFINITY);
    high = min2(high, hi <= 1 ? 0.0 : INFINITY);
    *rl = hi <= 0 ? INFINITY : low;
    *rh = hi <= 0 ? -INFINITY : high;
}

#endif
