/* atan2(y, x) over boxes and its reverse rule: ports of interval/atan2.py (see there for
 * the corners, the branch cut and the roundings). The C library's atan2 is widened by
 * LIBM_ULPS ulps (measured in tests/test_libm_accuracy.py) and clamped to the closed
 * quadrants holding the corner. Needs kernels.h and trig.h (sin, cos, libm_up/down). */
#ifndef BOUNDFIT_ATAN2_H
#define BOUNDFIT_ATAN2_H

#define PI_LO 0x1.921fb54442d18p+1          /* fl(pi) < pi */
#define PI_HI 0x1.921fb54442d19p+1
#define HALF_PI_LO 0x1.921fb54442d18p+0     /* fl(pi/2) < pi/2 */
#define HALF_PI_HI 0x1.921fb54442d19p+0

/* the greatest lower and least upper bound of atan2 over the closed quadrants holding
 * (y, x) (the cut point (0, x < 0) belongs to the upper left one only) */
static inline double quadrant_floor(double y, double x)
{
    return y >= 0 ? (x <= 0 ? HALF_PI_LO : 0.0) : (x >= 0 ? -HALF_PI_HI : -PI_HI);
}

static inline double quadrant_ceiling(double y, double x)
{
    if (y < 0) return x <= 0 ? -HALF_PI_LO : 0.0;
    return y == 0 && x > 0 ? 0.0 : (x >= 0 ? HALF_PI_HI : PI_HI);
}

/* a corner at the origin moved to the far end of an edge leaving it */
static inline void off_origin(double *cy, double *cx, double yl, double xl, double xh)
{
    if (*cy != 0 || *cx != 0) return;
    if (xh > 0) {
        *cx = xh;
    } else {
        *cy = yl;
        *cx = xl;
    }
}

/* atan2([yl, yh], [xl, xh]); empty where an operand is empty or the box is the origin */
static void k_atan2(double yl, double yh, double xl, double xh, double *lo, double *hi)
{
    int upper, lower;
    double ly, lx, uy, ux;
    yl += 0.0, yh += 0.0, xl += 0.0, xh += 0.0;            /* -0 -> +0 */
    if (yl > yh || xl > xh || (yl == 0 && yh == 0 && xl == 0 && xh == 0)) {
        *lo = INFINITY;
        *hi = -INFINITY;
        return;
    }
    if (xl < 0 && yl < 0 && yh >= 0) {                       /* across the cut */
        *lo = -PI_HI;
        *hi = PI_HI;
        return;
    }
    upper = yl >= 0;
    lower = yh < 0;
    ly = upper ? (xh > 0 ? yl : yh) : (lower && xl < 0 ? yh : yl);
    lx = upper ? xh : xl;
    uy = upper ? (xl < 0 ? yl : yh) : (lower && xh < 0 ? yl : yh);
    ux = lower ? xh : xl;
    off_origin(&ly, &lx, yl, xl, xh);
    off_origin(&uy, &ux, yl, xl, xh);
    *lo = ly == 0 && lx < 0 ? PI_LO : fmax(libm_down(atan2(ly, lx)), quadrant_floor(ly, lx));
    *hi = fmin(libm_up(atan2(uy, ux)), quadrant_ceiling(uy, ux));
}

/* The backward rule of z = atan2(y, x) (as atan2.atan2_rev): with R = sqrt(x^2 + y^2) and
 * z met with atan2(y, x), y & R sin z and x & R cos z, then y & x (sin z / cos z) where
 * 0 is not in cos z and x & y (cos z / sin z) where 0 is not in sin z; both empty where
 * either is. */
static void k_atan2_rev(double zl, double zh, double yl, double yh, double xl, double xh,
                        double *ryl, double *ryh, double *rxl, double *rxh)
{
    double fl, fh, sl, sh, cl, ch, ql, qh, pl, ph, rl, rh, tl, th;
    *ryl = *rxl = INFINITY;                 /* empty until a nonempty pair is proved */
    *ryh = *rxh = -INFINITY;
    k_atan2(yl, yh, xl, xh, &fl, &fh);
    k_intersect(zl, zh, fl, fh, &zl, &zh);
    if (zl > zh) return;                    /* (empty y or x: atan2 is empty) */
    k_sincos_both(zl, zh, &sl, &sh, &cl, &ch);
    k_sqr(xl, xh, &ql, &qh);
    k_sqr(yl, yh, &pl, &ph);
    k_add(ql, qh, pl, ph, &tl, &th);
    k_sqrt(tl, th, &rl, &rh);
    k_mul(rl, rh, sl, sh, &tl, &th);
    k_intersect(yl, yh, tl, th, &yl, &yh);
    k_mul(rl, rh, cl, ch, &tl, &th);
    k_intersect(xl, xh, tl, th, &xl, &xh);
    if (yl > yh || xl > xh) return;
    if (cl > 0 || ch < 0) {                 /* y = x tan t */
        k_div(sl, sh, cl, ch, &ql, &qh);
        k_mul(xl, xh, ql, qh, &tl, &th);
        k_intersect(yl, yh, tl, th, &yl, &yh);
        if (yl > yh) return;
    }
    if (sl > 0 || sh < 0) {                 /* x = y cot t */
        k_div(cl, ch, sl, sh, &ql, &qh);
        k_mul(yl, yh, ql, qh, &tl, &th);
        k_intersect(xl, xh, tl, th, &xl, &xh);
        if (xl > xh) return;
    }
    *ryl = yl;
    *ryh = yh;
    *rxl = xl;
    *rxh = xh;
}

#endif
