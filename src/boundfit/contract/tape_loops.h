/* Element kernels of the tape not in ../interval/kernels.h, and their loops over the
 * elements of a row (measurements, or boxes x measurements), vectorized. */
#ifndef BOUNDFIT_TAPE_LOOPS_H
#define BOUNDFIT_TAPE_LOOPS_H

KERNEL void k_neg(double l, double h, double *lo, double *hi)
{
    *lo = -h;
    *hi = -l;
}

KERNEL void k_hull(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    *lo = min2(al, bl);
    *hi = max2(ah, bh);
}

/* Hull of {x' in x : x' b' in c for some b' in b} (as reverse.mul_rev, but keeping the
 * point 0 where the quotient set only approaches it: a superset, still rigorous).
 * b away from 0: x meets c / b. b = [0, 0]: all of x if 0 is in c, else nothing. 0 in b
 * and in c: all of x (x' * 0 = 0). 0 in b, not in c: c / b is one or two half-lines,
 * (-inf, L] and [R, inf), met with x. */
KERNEL void k_mul_rev(double bl, double bh, double cl, double ch, double xl, double xh,
                      double *lo, double *hi)
{
    /* written with one comparison per selection (nested), so that the loop vectorizes */
    double v = pick(cl > 0, cl, ch), dl = pick(cl > 0, bl, bh), dr = pick(cl > 0, bh, bl);
    double left = div_up(v, dl), right = div_down(v, dr);
    double ll = pick(dl != 0, xl, INFINITY), lh = pick(dl != 0, min2(xh, left), -INFINITY);
    double rl = pick(dr != 0, max2(xl, right), INFINITY), rh = pick(dr != 0, xh, -INFINITY);
    double el = min2(pick(ll > lh, INFINITY, ll), pick(rl > rh, INFINITY, rl));
    double eh = max2(pick(ll > lh, -INFINITY, lh), pick(rl > rh, -INFINITY, rh));
    double ql, qh, fl, fh, ol, oh;
    /* 0 in b: with 0 in c all of x, else the half-lines (el, eh); else x & c / b */
    double safe_l = pick(bl <= 0, pick(bh >= 0, 1.0, bl), bl);
    double safe_h = pick(bl <= 0, pick(bh >= 0, 1.0, bh), bh);
    k_div_regular(cl, ch, safe_l, safe_h, &ql, &qh);
    k_intersect(xl, xh, ql, qh, &fl, &fh);
    ol = pick(cl <= 0, pick(ch >= 0, xl, el), el);
    oh = pick(cl <= 0, pick(ch >= 0, xh, eh), eh);
    ol = pick(bl <= 0, pick(bh >= 0, ol, fl), fl);
    oh = pick(bl <= 0, pick(bh >= 0, oh, fh), fh);
    /* any operand empty, or nothing left: empty */
    ol = pick(bl > bh, INFINITY, pick(cl > ch, INFINITY, pick(xl > xh, INFINITY, ol)));
    oh = pick(bl > bh, -INFINITY, pick(cl > ch, -INFINITY, pick(xl > xh, -INFINITY, oh)));
    *lo = pick(ol > oh, INFINITY, ol);
    *hi = pick(ol > oh, -INFINITY, oh);
}

/* Hull of {x' in x : x'^2 in c}: x meets -sqrt(c) or sqrt(c) (as reverse.sqr_rev) */
KERNEL void k_sqr_rev(double cl, double ch, double xl, double xh, double *lo, double *hi)
{
    double rl, rh, al, ah, bl, bh;
    k_sqrt(cl, ch, &rl, &rh);
    k_intersect(xl, xh, -rh, -rl, &al, &ah);
    k_intersect(xl, xh, rl, rh, &bl, &bh);
    k_hull(al, ah, bl, bh, lo, hi);
}

/* |x| = [mig x, mag x] */
KERNEL void k_abs(double l, double h, double *lo, double *hi)
{
    double mig = pick(l <= 0 && h >= 0, 0.0, min2(fabs(l), fabs(h)));
    *lo = pick(l > h, INFINITY, mig);
    *hi = pick(l > h, -INFINITY, max2(fabs(l), fabs(h)));
}

/* hull of {x' in x : |x'| in c}: x meets -c' or c', c' = c & [0, inf] (as
 * reverse._abs_rev_kernel) */
KERNEL void k_abs_rev(double cl, double ch, double xl, double xh, double *lo, double *hi)
{
    double c_lo = pick(ch < 0, INFINITY, max2(cl, 0.0)), al, ah, bl, bh;
    k_intersect(xl, xh, -ch, -c_lo, &al, &ah);
    k_intersect(xl, xh, c_lo, ch, &bl, &bh);
    k_hull(al, ah, bl, bh, lo, hi);
}

/* the sign of x as an interval: -1, 0 or 1 at each end */
KERNEL void k_sign(double l, double h, double *lo, double *hi)
{
    *lo = pick(l > 0, 1.0, pick(l == 0, 0.0, -1.0));
    *hi = pick(h < 0, -1.0, pick(h == 0, 0.0, 1.0));
}

/* x met with sqr(c & [0, inf]) (as reverse._sqrt_rev_kernel) */
KERNEL void k_sqrt_rev(double cl, double ch, double xl, double xh, double *lo, double *hi)
{
    double c_lo = max2(cl, 0.0);
    double l = max2(max2(mul_down(c_lo, c_lo), 0.0), xl), h = min2(mul_up(ch, ch), xh);
    int empty = ch < 0 || l > h;
    *lo = pick(empty, INFINITY, l);
    *hi = pick(empty, -INFINITY, h);
}

/* ---- loops over the N measurements -------------------------------------------------- */

/* Element k of an output depends on element k of the inputs only (some loops run in
 * place): no dependence between iterations, which GCC cannot prove with many pointers */
#if defined(__GNUC__) && !defined(__clang__)
#define ELEMENTWISE _Pragma("GCC ivdep")
#else
#define ELEMENTWISE
#endif

#define LOOP2(name)                                                                       \
    VECTOR_CLONES static void loop_##name(Py_ssize_t n, const double *al, const double *ah,\
                                          const double *bl, const double *bh, double *lo, \
                                          double *hi)                                     \
    {                                                                                     \
        Py_ssize_t k;                                                                     \
        ELEMENTWISE for (k = 0; k < n; k++) k_##name(al[k], ah[k], bl[k], bh[k], lo + k, hi + k);     \
    }
#define LOOP1(name)                                                                       \
    VECTOR_CLONES static void loop_##name(Py_ssize_t n, const double *al, const double *ah,\
                                          double *lo, double *hi)                         \
    {                                                                                     \
        Py_ssize_t k;                                                                     \
        ELEMENTWISE for (k = 0; k < n; k++) k_##name(al[k], ah[k], lo + k, hi + k);                   \
    }
LOOP2(mul)
LOOP2(div)
LOOP2(intersect)
LOOP2(sqr_rev)
LOOP2(sqrt_rev)
LOOP2(abs_rev)
LOOP1(neg)
LOOP1(sqr)
LOOP1(sqrt)
LOOP1(abs)
LOOP1(sign)

/* k_add, k_sub where every bound is finite with magnitude <= 2**1000 (moderate_row): with
 * add_up_moderate, add_down_moderate (trig.h), the same bits without the overflow guards */
KERNEL void k_add_moderate(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    *lo = add_down_moderate(al, bl);
    *hi = add_up_moderate(ah, bh);
}

KERNEL void k_sub_moderate(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    *lo = add_down_moderate(al, -bh);
    *hi = add_up_moderate(ah, -bl);
}

/* whether every bound of the operands of a row is finite with magnitude <= 2**1000 (the sum
 * of the four magnitudes carries infinities and NaN; an int mask, so that it vectorizes) */
VECTOR_CLONES static int moderate_row(Py_ssize_t n, const double *al, const double *ah,
                                      const double *bl, const double *bh)
{
    Py_ssize_t k;
    int ok = 1;
    ELEMENTWISE for (k = 0; k < n; k++)
        ok &= ((fabs(al[k]) + fabs(ah[k])) + (fabs(bl[k]) + fabs(bh[k]))) <= 0x1p1000;
    return ok;
}

/* a + b and a - b over a row (some run in place): the guard-free kernels where the whole
 * row is moderate, else k_add, k_sub */
#define SUM_LOOP(name)                                                                    \
    VECTOR_CLONES static void loop_##name(Py_ssize_t n, const double *al, const double *ah,\
                                          const double *bl, const double *bh, double *lo, \
                                          double *hi)                                     \
    {                                                                                     \
        Py_ssize_t k;                                                                     \
        if (moderate_row(n, al, ah, bl, bh)) {                                            \
            ELEMENTWISE for (k = 0; k < n; k++)                                           \
                k_##name##_moderate(al[k], ah[k], bl[k], bh[k], lo + k, hi + k);          \
        } else {                                                                          \
            ELEMENTWISE for (k = 0; k < n; k++)                                           \
                k_##name(al[k], ah[k], bl[k], bh[k], lo + k, hi + k);                     \
        }                                                                                 \
    }
SUM_LOOP(add)
SUM_LOOP(sub)

/* whether both a and b hold 0 inside or at their upper end (no one-sided product applies) */
KERNEL int both_straddle(double al, double ah, double bl, double bh)
{
    return (al < 0) & (ah >= 0) & (bl < 0) & (bh >= 0);
}

/* the magnitude of v, or 1 for 0 */
KERNEL double nonzero_magnitude(double v) { return pick(v == 0, 1.0, fabs(v)); }

/* whether every bound is 0 or of magnitude in [2**-400, 2**400] ("tame"): a product of two
 * such is 0 or normal and far from overflow, where two_prod's guards never apply (its error
 * is fma's, exactly). Infinite or NaN bounds (and so empty intervals) are not tame: the sum
 * of the magnitudes carries them. (Written with sums, max2 and min2 so that it vectorizes.) */
KERNEL int tame_pair(double al, double ah, double bl, double bh)
{
    double big = (fabs(al) + fabs(ah)) + (fabs(bl) + fabs(bh));
    double small = min2(min2(nonzero_magnitude(al), nonzero_magnitude(ah)),
                        min2(nonzero_magnitude(bl), nonzero_magnitude(bh)));
    return (big <= 0x1p400) & (small >= 0x1p-400);
}

/* mul_up (mul_down) of tame operands: the same bits without the guards (a zero factor gives
 * +0, as two_prod's does) */
KERNEL double mul_up_tame(double a, double b)
{
    double p = pick((a == 0) | (b == 0), 0.0, a * b);
    return round_up(p, __builtin_fma(a, b, -p));
}

KERNEL double mul_down_tame(double a, double b)
{
    double p = pick((a == 0) | (b == 0), 0.0, a * b);
    return round_down(p, __builtin_fma(a, b, -p));
}

/* k_mul where a or b lies on one side of 0 (al >= 0 or ah < 0, or b so) and every bound is
 * tame (tame_pair): x the operand on one side, y the other; k_mul's min and max pick one
 * product per bound there (rounding is monotone), so this gives its bits with half the
 * products, each without two_prod's guards:
 *   x >= 0: [(yl >= 0 ? xl : xh) yl, (yh >= 0 ? xh : xl) yh]
 *   x < 0:  [(yh >= 0 ? xl : xh) yh, (yl >= 0 ? xh : xl) yl] */
KERNEL void k_mul_one_side_tame(double al, double ah, double bl, double bh, double *lo,
                                double *hi)
{
    int a_side = al >= 0 || ah < 0, x_pos;
    double xl = pick(a_side, al, bl), xh = pick(a_side, ah, bh);
    double yl = pick(a_side, bl, al), yh = pick(a_side, bh, ah), ly, hy;
    x_pos = xl >= 0;
    ly = pick(x_pos, yl, yh);
    hy = pick(x_pos, yh, yl);
    *lo = mul_down_tame(pick(ly >= 0, xl, xh), ly);
    *hi = mul_up_tame(pick(hy >= 0, xh, xl), hy);
}

/* the elements k_mul_one_side_tame does not cover: both operands straddle 0, or one bound
 * is not tame (infinite, empty, huge, tiny) */
KERNEL int mul_redo(double al, double ah, double bl, double bh)
{
    return both_straddle(al, ah, bl, bh) | !tame_pair(al, ah, bl, bh);
}

/* x y over a row (as loop_mul, the same bits): k_mul_one_side_tame everywhere, then k_mul
 * where that does not apply (mul_redo: few elements); lo, hi are not any of the inputs. The
 * tape's products (forward, derivatives, the mean value terms, global_lsq's bounds) use
 * it. */
VECTOR_CLONES static void loop_mul_sided(Py_ssize_t n, const double *xl, const double *xh,
                                         const double *yl, const double *yh, double *lo,
                                         double *hi)
{
    Py_ssize_t k;
    int redo = 0;
    ELEMENTWISE for (k = 0; k < n; k++) {
        double l = xl[k], h = xh[k], bl = yl[k], bh = yh[k];
        redo |= mul_redo(l, h, bl, bh);
        k_mul_one_side_tame(l, h, bl, bh, lo + k, hi + k);
    }
    if (redo)
        for (k = 0; k < n; k++)
            if (mul_redo(xl[k], xh[k], yl[k], yh[k]))
                k_mul(xl[k], xh[k], yl[k], yh[k], lo + k, hi + k);
}

/* (lo, hi) + x y over a row, the product first (as k_add(acc, k_mul(x, y))); as
 * loop_mul_sided, the elements of mul_redo in a second pass */
VECTOR_CLONES static void loop_mul_add(Py_ssize_t n, const double *xl, const double *xh,
                                       const double *yl, const double *yh, double *lo,
                                       double *hi)
{
    Py_ssize_t k;
    int any = 0;
    ELEMENTWISE for (k = 0; k < n; k++) {
        double pl, ph, sl, sh;
        int two = mul_redo(xl[k], xh[k], yl[k], yh[k]);
        any |= two;
        k_mul_one_side_tame(xl[k], xh[k], yl[k], yh[k], &pl, &ph);
        k_add(lo[k], hi[k], pl, ph, &sl, &sh);
        lo[k] = pick(two, lo[k], sl);
        hi[k] = pick(two, hi[k], sh);
    }
    if (any)
        for (k = 0; k < n; k++)
            if (mul_redo(xl[k], xh[k], yl[k], yh[k])) {
                double pl, ph;
                k_mul(xl[k], xh[k], yl[k], yh[k], &pl, &ph);
                k_add(lo[k], hi[k], pl, ph, lo + k, hi + k);
            }
}

/* div_up (div_down) of tame operands (tame_pair), b not 0: the quotient is normal and far
 * from overflow, the product in Dekker's remainder exact (fma): the same bits without the
 * guards of div_rem and two_prod */
KERNEL double div_tame(double a, double b, int up)
{
    double q = a / b, p = q * b, e = __builtin_fma(q, b, -p), r = (a - p) - e;
    double err = pick(a == 0, 0.0, pick(b > 0, r, -r));
    return up ? round_up(q, err) : round_down(q, err);
}

/* k_mul_rev where 0 is not in b and c and b are tame (tame_pair), or an operand is empty
 * (then empty): x & c / b, one quotient per bound (as k_div_regular) */
KERNEL void k_mul_rev_tame(double bl, double bh, double cl, double ch, double xl, double xh,
                           double *lo, double *hi)
{
    double ol, oh, ql, qh;
    int b_pos = bl > 0;
    double x_lo = pick(b_pos, cl, ch), x_hi = pick(b_pos, ch, cl);
    double y_lo = pick(x_lo >= 0, bh, bl), y_hi = pick(x_hi >= 0, bl, bh);
    ql = div_tame(x_lo, y_lo, 0);
    qh = div_tame(x_hi, y_hi, 1);
    k_intersect(xl, xh, ql, qh, &ol, &oh);
    ol = pick(bl > bh, INFINITY, pick(cl > ch, INFINITY, pick(xl > xh, INFINITY, ol)));
    oh = pick(bl > bh, -INFINITY, pick(cl > ch, -INFINITY, pick(xl > xh, -INFINITY, oh)));
    *lo = pick(ol > oh, INFINITY, ol);
    *hi = pick(ol > oh, -INFINITY, oh);
}

/* the elements k_mul_rev_tame does not cover: 0 in b, or c or b not tame */
KERNEL int mul_rev_redo(double bl, double bh, double cl, double ch)
{
    return ((bl <= 0) & (bh >= 0)) | !tame_pair(bl, bh, cl, ch);
}

/* k_mul_rev over a row: k_mul_rev_tame everywhere (half the divisions, no guards), then
 * the full kernel where that does not apply (mul_rev_redo: few elements). The outputs lo,
 * hi are not any of the inputs. */
VECTOR_CLONES static void loop_mul_rev(Py_ssize_t n, const double *bl, const double *bh,
                                       const double *cl, const double *ch, const double *xl,
                                       const double *xh, double *lo, double *hi)
{
    Py_ssize_t k;
    int redo = 0;
    ELEMENTWISE for (k = 0; k < n; k++) {
        k_mul_rev_tame(bl[k], bh[k], cl[k], ch[k], xl[k], xh[k], lo + k, hi + k);
        redo |= mul_rev_redo(bl[k], bh[k], cl[k], ch[k]);
    }
    if (redo)
        for (k = 0; k < n; k++)
            if (mul_rev_redo(bl[k], bh[k], cl[k], ch[k]))
                k_mul_rev(bl[k], bh[k], cl[k], ch[k], xl[k], xh[k], lo + k, hi + k);
}

/* sin or cos (forward), and their reverse rules: x & sin^-1(z); empty stays empty. These
 * loops are cloned too (VECTOR_CLONES): their kernels are scalar, but compiled for the
 * wider instruction sets (rounding instructions, FMA for libm's two_prod: the same
 * results, since -ffp-contract=off) they cost a third less. */
VECTOR_CLONES
static void loop_sincos(Py_ssize_t n, int is_sin, const double *al, const double *ah,
                        double *lo, double *hi)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++) k_sincos(is_sin, al[k], ah[k], lo + k, hi + k);
}

/* sin and cos of the same row at once (one argument reduction per element) */
VECTOR_CLONES
static void loop_sincos_both(Py_ssize_t n, const double *al, const double *ah, double *sl,
                             double *sh, double *cl, double *ch)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++) k_sincos_both(al[k], ah[k], sl + k, sh + k, cl + k, ch + k);
}

/* exp, log over nonempty intervals; empty stays empty */
VECTOR_CLONES
static void loop_explog(Py_ssize_t n, int is_exp, const double *al, const double *ah,
                        double *lo, double *hi)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++) {
        if (al[k] > ah[k]) {
            lo[k] = INFINITY;
            hi[k] = -INFINITY;
        } else if (is_exp) {
            k_exp(al[k], ah[k], lo + k, hi + k);
        } else {
            k_log(al[k], ah[k], lo + k, hi + k);
        }
    }
}

/* the reverse rules of exp and log: x & log(z), x & exp(z) */
VECTOR_CLONES
static void loop_explog_rev(Py_ssize_t n, int is_exp, const double *zl, const double *zh,
                            const double *xl, const double *xh, double *lo, double *hi)
{
    Py_ssize_t k;
    loop_explog(n, !is_exp, zl, zh, lo, hi);
    for (k = 0; k < n; k++) k_intersect(xl[k], xh[k], lo[k], hi[k], lo + k, hi + k);
}

VECTOR_CLONES
static void loop_sincos_rev(Py_ssize_t n, int is_sin, const double *zl, const double *zh,
                            const double *fl, const double *fh, const double *xl,
                            const double *xh, double *lo, double *hi)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++) {
        if (zl[k] > zh[k] || xl[k] > xh[k]) {
            lo[k] = INFINITY;
            hi[k] = -INFINITY;
        } else if (fl && zl[k] <= fl[k] && zh[k] >= fh[k]) {
            /* z still holds the forward enclosure of sin (cos) over the forward x, which
             * the current x lies in: every point of x is a solution, and the reverse
             * operation would return x itself */
            lo[k] = xl[k];
            hi[k] = xh[k];
        } else {
            k_sincos_rev(is_sin, zl[k], zh[k], xl[k], xh[k], lo + k, hi + k);
        }
    }
}

/* atan2(y, x) (forward; empty stays empty) and its reverse rule, which narrows y into
 * (yl', yh') and x into (xl', xh') */
VECTOR_CLONES
static void loop_atan2(Py_ssize_t n, const double *yl, const double *yh, const double *xl,
                       const double *xh, double *lo, double *hi)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++) k_atan2(yl[k], yh[k], xl[k], xh[k], lo + k, hi + k);
}

VECTOR_CLONES
static void loop_atan2_rev(Py_ssize_t n, const double *zl, const double *zh, const double *yl,
                           const double *yh, const double *xl, const double *xh,
                           double *ryl, double *ryh, double *rxl, double *rxh)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++)
        k_atan2_rev(zl[k], zh[k], yl[k], yh[k], xl[k], xh[k], ryl + k, ryh + k, rxl + k,
                    rxh + k);
}

/* The partial of z = atan2(y, x) from those of y and x (either NULL where it does not
 * depend on the parameter): dy (x / s) + dx (-(y / s)), s = sqr(x) + sqr(y), the products
 * first, then their sum (as the numpy path's chain rule) */
VECTOR_CLONES static void loop_atan2_partial(Py_ssize_t n, const double *yl, const double *yh,
                               const double *xl, const double *xh, const double *dyl,
                               const double *dyh, const double *dxl, const double *dxh,
                               double *lo, double *hi)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++) {
        double ql, qh, pl, ph, sl, sh, fl, fh, al = 0, ah = 0, bl = 0, bh = 0;
        k_sqr(xl[k], xh[k], &ql, &qh);
        k_sqr(yl[k], yh[k], &pl, &ph);
        k_add(ql, qh, pl, ph, &sl, &sh);
        if (dyl) {
            k_div(xl[k], xh[k], sl, sh, &fl, &fh);
            k_mul(dyl[k], dyh[k], fl, fh, &al, &ah);
        }
        if (dxl) {
            k_div(yl[k], yh[k], sl, sh, &fl, &fh);
            k_mul(dxl[k], dxh[k], -fh, -fl, &bl, &bh);
        }
        if (dyl && dxl) k_add(al, ah, bl, bh, lo + k, hi + k);
        else if (dyl) lo[k] = al, hi[k] = ah;
        else lo[k] = bl, hi[k] = bh;
    }
}

/* x & (z op y) into (lo, hi), for the reverse rules of + - * and neg; `fast`: the kernel
 * for rows where z and y are moderate (moderate_row), or the same as `expr` */
#define MEET(name, expr, fast, check)                                                     \
    VECTOR_CLONES static void meet_##name(Py_ssize_t n, const double *zl, const double *zh, \
                                          const double *yl, const double *yh,             \
                                          const double *xl, const double *xh, double *lo, \
                                          double *hi)                                     \
    {                                                                                     \
        Py_ssize_t k;                                                                     \
        double tl, th;                                                                    \
        (void)yl;                                                                         \
        (void)yh;                                                                         \
        if (check && moderate_row(n, zl, zh, yl, yh)) {                                   \
            ELEMENTWISE for (k = 0; k < n; k++) {                                         \
                fast;                                                                     \
                k_intersect(xl[k], xh[k], tl, th, lo + k, hi + k);                        \
            }                                                                             \
            return;                                                                       \
        }                                                                                 \
        ELEMENTWISE for (k = 0; k < n; k++) {                                             \
            expr;                                                                         \
            k_intersect(xl[k], xh[k], tl, th, lo + k, hi + k);                            \
        }                                                                                 \
    }
MEET(add, k_add(zl[k], zh[k], yl[k], yh[k], &tl, &th),
     k_add_moderate(zl[k], zh[k], yl[k], yh[k], &tl, &th), 1)
MEET(sub, k_sub(zl[k], zh[k], yl[k], yh[k], &tl, &th),
     k_sub_moderate(zl[k], zh[k], yl[k], yh[k], &tl, &th), 1)
MEET(mul, k_mul(zl[k], zh[k], yl[k], yh[k], &tl, &th),
     k_mul(zl[k], zh[k], yl[k], yh[k], &tl, &th), 0)
MEET(neg, k_neg(zl[k], zh[k], &tl, &th), k_neg(zl[k], zh[k], &tl, &th), 0)

VECTOR_CLONES static void mark_empty(Py_ssize_t n, const double *lo, const double *hi,
                              unsigned char *dead)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++) dead[k] |= lo[k] > hi[k];
}

static inline void fill(Py_ssize_t n, double vl, double vh, double *lo, double *hi)
{
    Py_ssize_t k;
    for (k = 0; k < n; k++) {
        lo[k] = vl;
        hi[k] = vh;
    }
}

#endif
