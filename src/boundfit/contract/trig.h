/* sin, cos, exp and log over intervals, and the reverse operations of sin and cos, for the
 * C contractor.
 *
 * Ports of interval/trig.py (_sincos_kernel) and interval/reverse.py (_sincos_rev_kernel,
 * _periodic_hull, _compare, _half_pi_multiple_plus, _asin_parts), step for step; the
 * docstrings there have the maths. libm values are widened by LIBM_ULPS ulps each way, as
 * there: sin and cos here are the same glibc functions numpy calls (the same values), asin
 * and acos are glibc's (numpy has its own, so sin_rev and cos_rev may differ from the numpy
 * path's by an ulp or two; both are rigorous). tests/test_tape.py checks them.
 */
#ifndef BOUNDFIT_TRIG_H
#define BOUNDFIT_TRIG_H
#include "../interval/kernels.h"

#define LIBM_ULPS 2
#define TWO_OVER_PI (2.0 / 3.141592653589793)
#define QUADRANT_LIMIT 0x1p50
#define REDUCTION_LIMIT 0x1p20
#define REDUCTION_ERROR 0x1p-100
#define H1 0x1.921fb54442d18p+0       /* fl(pi/2) < pi/2 */
#define R_LO 0x1.1a62633145c06p-54    /* pi/2 - H1 lies in [R_LO, R_HI] */
#define R_HI 0x1.1a62633145c07p-54
#define PERIOD_LIMIT 0x1p50
#define SQRT_HALF 0.7071067811865476

static inline double libm_up(double v)
{
    int i;
    for (i = 0; i < LIBM_ULPS; i++) v = succ(v);
    return v;
}

static inline double libm_down(double v)
{
    int i;
    for (i = 0; i < LIBM_ULPS; i++) v = pred(v);
    return v;
}

/* numpy's float mod: the sign of the divisor */
static inline double mod4(double a)
{
    double m = fmod(a, 4.0);
    return (m != 0 && m < 0) ? m + 4.0 : m;
}

/* exact floor(x / (pi/2)), and whether it could not be proved */
static inline double quadrant(double x, double s, double c, int *unsure)
{
    double approx = floor(x * TWO_OVER_PI);
    double residue = c > 0 ? (s >= 0 ? 0.0 : 3.0) : (s > 0 ? 1.0 : 2.0);
    double shift = mod4(residue - approx);
    *unsure = shift == 2.0 || !(fabs(x) < QUADRANT_LIMIT);
    return approx + (shift == 3.0 ? -1.0 : shift);
}

/* is there j = residue (mod 4) with n_lo < j <= n_hi? */
static inline int between(double n_lo, double n_hi, double residue)
{
    return floor((n_hi - residue) / 4.0) > floor((n_lo - residue) / 4.0);
}

static inline double reduction_margin(double x, double value, int up)
{
    if (!(fabs(x) >= REDUCTION_LIMIT)) return value;
    return up ? add_up(value, REDUCTION_ERROR) : add_down(value, -REDUCTION_ERROR);
}

/* sin (is_sin) or cos of [lo, hi], nonempty */
static void k_sincos(int is_sin, double lo, double hi, double *rl, double *rh)
{
    double s_lo = sin(lo), c_lo = cos(lo), s_hi = sin(hi), c_hi = cos(hi);
    int u_lo, u_hi, full;
    double n_lo = quadrant(lo, s_lo, c_lo, &u_lo), n_hi = quadrant(hi, s_hi, c_hi, &u_hi);
    double f_lo = is_sin ? s_lo : c_lo, f_hi = is_sin ? s_hi : c_hi;
    double at_zero = is_sin ? 0.0 : 1.0, top = is_sin ? 1.0 : 0.0, bottom = is_sin ? 3.0 : 2.0;
    double d_lo = lo == 0 ? at_zero : libm_down(f_lo), d_hi = hi == 0 ? at_zero : libm_down(f_hi);
    double e_lo = lo == 0 ? at_zero : libm_up(f_lo), e_hi = hi == 0 ? at_zero : libm_up(f_hi);
    double low = fmin(reduction_margin(lo, d_lo, 0), reduction_margin(hi, d_hi, 0));
    double high = fmax(reduction_margin(lo, e_lo, 1), reduction_margin(hi, e_hi, 1));
    /* np.minimum / np.maximum propagate NaN (sin of an infinite bound): so do these */
    if (d_lo != d_lo || d_hi != d_hi) low = NAN;
    if (e_lo != e_lo || e_hi != e_hi) high = NAN;
    full = n_hi - n_lo >= 4.0 || ((u_lo || u_hi) && lo != hi) || !isfinite(lo) || !isfinite(hi);
    if (full || between(n_lo, n_hi, top)) high = 1.0;
    if (full || between(n_lo, n_hi, bottom)) low = -1.0;
    if (is_sin && !full) { /* sin >= 0 on [0, pi], <= 0 on [-pi, 0] */
        if (lo >= 0 && n_hi <= 1) low = fmax(low, 0.0);
        if (hi <= 0 && n_lo >= -2) high = fmin(high, 0.0);
    }
    *rl = fmax(low, -1.0);
    *rh = fmin(high, 1.0);
}

/* asin(v) = N pi/2 + T, |T| <= pi/4, v in [-1, 1]: N and a bound of T (upper when up) */
static void asin_parts(double v, int up, double *n, double *t)
{
    double a = fabs(v), as = asin(v), ac = acos(a), t_mid, t_pos, t_neg;
    if (up) {
        t_mid = libm_up(as);
        t_pos = fmin(-libm_down(ac), 0.0);
        t_neg = libm_up(ac);
    } else {
        t_mid = libm_down(as);
        t_pos = -libm_up(ac);
        t_neg = fmax(libm_down(ac), 0.0);
    }
    if (v == 0.0) t_mid = 0.0;
    if (a == 1.0) t_pos = t_neg = 0.0;
    *n = v > SQRT_HALF ? 1.0 : v < -SQRT_HALF ? -1.0 : 0.0;
    *t = v > SQRT_HALF ? t_pos : v < -SQRT_HALF ? t_neg : t_mid;
}

/* a lower (upper, when up) bound of the real n pi/2 + t, n integer-valued */
static double half_pi_multiple_plus(double n, double t, int up)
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
static int compare_branch(double n, double t, double x, int end)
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

/* hull of x met with the periodic union of two branches (see reverse._periodic_hull) */
static void periodic_hull(double xl, double xh, const Branch *br, double period, double offset,
                          double *lo, double *hi, int *unproved)
{
    double p_float = period * H1, sel_n = 0.0, sel_t = 0.0, j0, x_safe;
    int ok_lo = fabs(xl) < PERIOD_LIMIT, ok_hi = fabs(xh) < PERIOD_LIMIT, found = 0, d, b;
    static const double down[4] = {2, 1, 0, -1}, upward[4] = {-2, -1, 0, 1};
    x_safe = ok_lo ? xl : 0.0;
    j0 = floor((x_safe - offset * H1) / p_float);
    for (d = 0; d < 4; d++) {
        double base = (j0 + down[d]) * period;
        for (b = 1; b >= 0; b--)
            if (compare_branch(base + br[b].e_n, br[b].e_t, x_safe, 1)) {
                sel_n = base + br[b].s_n;
                sel_t = br[b].s_t;
                found = 1;
            }
    }
    *lo = (ok_lo && found) ? fmax(xl, half_pi_multiple_plus(sel_n, sel_t, 0)) : xl;
    sel_n = sel_t = 0.0;
    found = 0;
    x_safe = ok_hi ? xh : 0.0;
    j0 = floor((x_safe - offset * H1) / p_float);
    for (d = 0; d < 4; d++) {
        double base = (j0 + upward[d]) * period;
        for (b = 0; b < 2; b++)
            if (compare_branch(base + br[b].s_n, br[b].s_t, x_safe, 0)) {
                sel_n = base + br[b].e_n;
                sel_t = br[b].e_t;
                found = 1;
            }
    }
    *hi = (ok_hi && found) ? fmin(xh, half_pi_multiple_plus(sel_n, sel_t, 1)) : xh;
    *unproved = !(ok_lo && ok_hi);
}

/* hull of {x' in x : sin x' in c} (is_sin) or cos; operands nonempty */
static void k_sincos_rev(int is_sin, double cl, double ch, double xl, double xh, double *rl,
                         double *rh)
{
    double shift = is_sin ? 0.0 : -1.0, lo_c = fmax(cl, -1.0), hi_c = fmin(ch, 1.0);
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
static inline void k_exp(double lo, double hi, double *rl, double *rh)
{
    *rl = fmax(libm_down(exp(lo)), lo >= 0 ? 1.0 : 0.0);
    *rh = fmin(libm_up(exp(hi)), hi <= 0 ? 1.0 : INFINITY);
}

static inline void k_log(double lo, double hi, double *rl, double *rh)
{
    double low = lo <= 0 ? -INFINITY : libm_down(log(lo));
    double high = libm_up(log(fmax(hi, 0.0)));
    low = fmax(low, lo >= 1 ? 0.0 : -INFINITY);
    high = fmin(high, hi <= 1 ? 0.0 : INFINITY);
    *rl = hi <= 0 ? INFINITY : low;
    *rh = hi <= 0 ? -INFINITY : high;
}

#endif
