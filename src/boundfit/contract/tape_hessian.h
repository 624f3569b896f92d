/* The interval quantities of global_lsq's Krawczyk step (estimate/global_lsq.py, _krawczyk)
 * over the tape of a one-output model: per box X with centre c,
 *
 *   H(X) = sum_k (grad f_k grad f_k^T - r_k hess f_k),   r_k = y_k - f_k(X),
 *   g(c) = -sum_k r_k(c) grad f_k(c),                    S(c) = sum_k sqr(r_k(c)),
 *
 * and whether f is proved twice differentiable on X (expr/hessian.py's
 * twice_differentiable, for the live nodes; the caller adds the box-independent ones).
 *
 * grad f and hess f over X come from second-order forward-mode AD over the tape's nodes,
 * the rules of expr/hessian.py's module docstring in the same order, with None (a
 * structurally zero partial) kept as "absent" (the flags gd, hd), so that both paths
 * add and multiply the same intervals:
 *
 *   a +- b:  g = a' +- b',  h = a'' +- b''           neg: g = -a', h = -a''
 *   a * b:   g = b a' + a b',  h = (b a'' + a b'') + (a'_i b'_j + b'_i a'_j)
 *   a / b:   a * r with r = 1 / b, r' = d1 b', r'' = d1 b'' + d2 b'_i b'_j,
 *            d1 = -1 / sqr(b), d2 = 2 / (sqr(b) b)
 *   phi(a):  g = d1 a',  h = d1 a'' + d2 (a'_i a'_j), (d1, d2) = (phi', phi''):
 *            sqr (2 a, 2), sqrt (1 / (2 v), -d1 / (2 a)), exp (v, v), log (1 / a,
 *            -1 / sqr(a)), sin (cos a, -v), cos (-sin a, -v), abs (sign a, none)
 *   atan2(y, x), s = sqr(x) + sqr(y):  (fy, fx) = (x / s, -(y / s)),
 *            (fyy, fyx, fxx) = (-xy, sqr(y) - sqr(x), xy) / sqr(s), xy = 2 (x y);
 *            g = fy y' + fx x',  h = (fy y'' + fx x'') + ((fyy y'_i y'_j
 *            + fyx (y'_i x'_j + x'_i y'_j)) + fxx x'_i x'_j)
 *
 * every factor an outward-rounded interval kernel of ../interval/kernels.h (products by
 * loop_mul_sided, tape_lsq.h: the same bits as k_mul) over the node
 * values of the box (sin's cos a the value of its partner cos node where the tape holds
 * one), so every entry encloses the exact second derivative at every point of X where f is
 * twice differentiable. g(c) uses the first-order rules of tape_eval.h (derivatives) with
 * c as point intervals; the sums over k are pairwise trees (tree_sum, tape_lsq.h) in the
 * order of boundfit.interval.sum. */
#ifndef BOUNDFIT_TAPE_HESSIAN_H
#define BOUNDFIT_TAPE_HESSIAN_H

/* The second-order scratch of one call: per node n gradient rows and P = n (n + 1) / 2
 * Hessian rows (the upper triangle, (j, l) with j <= l at pair_index), N doubles each,
 * with their structural flags, and rows for the factors of one node. */
typedef struct {
    int n, P;
    double *gl, *gh;             /* (node * n + j) * N */
    double *hl, *hh;             /* (node * P + q) * N */
    unsigned char *gd, *hd;      /* node * n + j, node * P + q: not identically zero */
    double *fl, *fh;             /* 8 rows: factors (slopes, curvatures) of one node, sums */
    double *rgl, *rgh, *rhl, *rhh; /* the quotient's 1 / b: n gradient, P Hessian rows */
    unsigned char *rgd, *rhd;
} Second;

static inline int pair_index(int n, int j, int l)
{
    return j * n - j * (j - 1) / 2 + (l - j);
}

static int second_setup(Second *s, const Tape *t)
{
    size_t N = (size_t)t->N, nodes = (size_t)t->n_nodes, d = sizeof(double);
    s->n = t->n_params;
    s->P = s->n * (s->n + 1) / 2;
    s->gl = malloc(d * nodes * (size_t)(s->n + s->P) * N * 2);
    s->fl = malloc(d * N * (16 + 2 * (size_t)(s->n + s->P)));
    s->gd = calloc(nodes * (size_t)(s->n + s->P) + (size_t)(s->n + s->P), 1);
    if (!s->gl || !s->fl || !s->gd) {     /* none kept: second_teardown stays safe */
        free(s->gl);
        free(s->fl);
        free(s->gd);
        s->gl = s->fl = NULL;
        s->gd = NULL;
        PyErr_NoMemory();
        return -1;
    }
    s->gh = s->gl + nodes * (size_t)s->n * N;
    s->hl = s->gh + nodes * (size_t)s->n * N;
    s->hh = s->hl + nodes * (size_t)s->P * N;
    s->fh = s->fl + 8 * N;
    s->rgl = s->fl + 16 * N;
    s->rgh = s->rgl + (size_t)s->n * N;
    s->rhl = s->rgh + (size_t)s->n * N;
    s->rhh = s->rhl + (size_t)s->P * N;
    s->hd = s->gd + nodes * (size_t)s->n;
    s->rgd = s->hd + nodes * (size_t)s->P;
    s->rhd = s->rgd + s->n;
    return 0;
}

static void second_teardown(Second *s)
{
    free(s->gl);
    free(s->fl);
    free(s->gd);
}

/* rows of a node's derivatives */
#define G_LO(s, N, i, j) ((s)->gl + ((Py_ssize_t)(i) * (s)->n + (j)) * (N))
#define G_HI(s, N, i, j) ((s)->gh + ((Py_ssize_t)(i) * (s)->n + (j)) * (N))
#define H_LO(s, N, i, q) ((s)->hl + ((Py_ssize_t)(i) * (s)->P + (q)) * (N))
#define H_HI(s, N, i, q) ((s)->hh + ((Py_ssize_t)(i) * (s)->P + (q)) * (N))
#define F_LO(s, N, m) ((s)->fl + (Py_ssize_t)(m) * (N))
#define F_HI(s, N, m) ((s)->fh + (Py_ssize_t)(m) * (N))

/* acc (+)= x y over a row: x y where *has is 0 (a structurally zero term so far, None in
 * expr/hessian.py: plus(None, t) = t), else acc + x y (loop_mul_add, tape_lsq.h); then
 * *has = 1 */
static void acc_mul(Py_ssize_t n, int *has, const double *xl, const double *xh,
                    const double *yl, const double *yh, double *lo, double *hi)
{
    if (*has) loop_mul_add(n, xl, xh, yl, yh, lo, hi);
    else loop_mul_sided(n, xl, xh, yl, yh, lo, hi);
    *has = 1;
}

/* acc (+)= x over a row, as acc_mul */
static void acc_row(Py_ssize_t n, int *has, const double *xl, const double *xh, double *lo,
                    double *hi)
{
    if (*has) {
        loop_add(n, lo, hi, xl, xh, lo, hi);
    } else {
        memcpy(lo, xl, (size_t)n * sizeof(double));
        memcpy(hi, xh, (size_t)n * sizeof(double));
    }
    *has = 1;
}

/* The factors (d1, d2) of a unary operation into factor rows 0 and 1 (d2 absent for abs:
 * returns 0 then), for argument a, value v (rows of N); the partner's value for sin, cos */
VECTOR_CLONES static int unary_factors(const Tape *t, const Second *s, int i, const double *al,
                         const double *ah, const double *vl, const double *vh)
{
    Py_ssize_t N = t->N, k;
    double *d1l = F_LO(s, N, 0), *d1h = F_HI(s, N, 0), *d2l = F_LO(s, N, 1), *d2h = F_HI(s, N, 1);
    int op = t->op[i];
    for (k = 0; k < N; k++) {
        double xl, xh;
        switch (op) {
        case OP_SQR:
            k_mul(2.0, 2.0, al[k], ah[k], d1l + k, d1h + k);
            d2l[k] = d2h[k] = 2.0;
            break;
        case OP_SQRT:                                   /* 1 / (2 v), -d1 / (2 a) */
            k_mul(2.0, 2.0, vl[k], vh[k], &xl, &xh);
            k_div(1.0, 1.0, xl, xh, d1l + k, d1h + k);
            k_mul(2.0, 2.0, al[k], ah[k], &xl, &xh);
            k_div(-d1h[k], -d1l[k], xl, xh, d2l + k, d2h + k);
            break;
        case OP_EXP:
            d1l[k] = d2l[k] = vl[k];
            d1h[k] = d2h[k] = vh[k];
            break;
        case OP_LOG:                                    /* 1 / a, -1 / sqr(a) */
            k_div(1.0, 1.0, al[k], ah[k], d1l + k, d1h + k);
            k_sqr(al[k], ah[k], &xl, &xh);
            k_div(-1.0, -1.0, xl, xh, d2l + k, d2h + k);
            break;
        case OP_SIN:
        case OP_COS:                                    /* d2 = -v */
            d2l[k] = -vh[k];
            d2h[k] = -vl[k];
            break;
        case OP_ABS: k_sign(al[k], ah[k], d1l + k, d1h + k); break;
        }
    }
    if (op == OP_SIN || op == OP_COS) sincos_slope(t, i, al, ah, d1l, d1h);   /* cos a, -sin a */
    return op != OP_ABS;
}

/* g = d1 a', h = d1 a'' + d2 (a'_j a'_l) into the rows (go, ho) with flags (gdo, hdo),
 * from the argument's rows (ga, ha with flags gda, hda: node rows, or the quotient's) */
static void unary_rule(const Second *s, Py_ssize_t N, int has_d2, const double *gal,
                       const double *gah, const unsigned char *gda, const double *hal,
                       const double *hah, const unsigned char *hda, double *gol, double *goh,
                       unsigned char *gdo, double *hol, double *hoh, unsigned char *hdo)
{
    const double *d1l = F_LO(s, N, 0), *d1h = F_HI(s, N, 0);
    const double *d2l = F_LO(s, N, 1), *d2h = F_HI(s, N, 1);
    double *tl = F_LO(s, N, 7), *th = F_HI(s, N, 7);
    int n = s->n, j, l;
    for (j = 0; j < n; j++) {
        gdo[j] = gda[j];
        if (gda[j])
            loop_mul_sided(N, d1l, d1h, gal + j * N, gah + j * N, gol + j * N, goh + j * N);
    }
    for (j = 0; j < n; j++)
        for (l = j; l < n; l++) {
            int q = pair_index(n, j, l), has = 0;
            double *ol = hol + q * N, *oh = hoh + q * N;
            if (hda[q]) acc_mul(N, &has, d1l, d1h, hal + q * N, hah + q * N, ol, oh);
            if (has_d2 && gda[j] && gda[l]) {
                loop_mul_sided(N, gal + j * N, gah + j * N, gal + l * N, gah + l * N, tl, th);
                acc_mul(N, &has, d2l, d2h, tl, th, ol, oh);
            }
            hdo[q] = (unsigned char)has;
        }
}

/* The product rule for node i = a * b: g = b a' + a b', h = (b a'' + a b'') + (a'_j b'_l
 * + b'_j a'_l); b's derivatives from (gb, hb) (node rows or the quotient's scratch) */
static void product_rule(const Second *s, Py_ssize_t N, int i, const double *al,
                         const double *ah, const double *bl, const double *bh,
                         const double *gal, const double *gah, const unsigned char *gda,
                         const double *hal, const double *hah, const unsigned char *hda,
                         const double *gbl, const double *gbh, const unsigned char *gdb,
                         const double *hbl, const double *hbh, const unsigned char *hdb)
{
    int n = s->n, j, l;
    unsigned char *gdo = s->gd + (Py_ssize_t)i * n, *hdo = s->hd + (Py_ssize_t)i * s->P;
    double *ml = F_LO(s, N, 5), *mh = F_HI(s, N, 5);
    for (j = 0; j < n; j++) {
        double *ol = G_LO(s, N, i, j), *oh = G_HI(s, N, i, j);
        int has = 0;
        if (gda[j]) acc_mul(N, &has, bl, bh, gal + j * N, gah + j * N, ol, oh);
        if (gdb[j]) acc_mul(N, &has, al, ah, gbl + j * N, gbh + j * N, ol, oh);
        gdo[j] = (unsigned char)has;
    }
    for (j = 0; j < n; j++)
        for (l = j; l < n; l++) {
            int q = pair_index(n, j, l), has = 0, mixed = 0;
            double *ol = H_LO(s, N, i, q), *oh = H_HI(s, N, i, q);
            if (hda[q]) acc_mul(N, &has, bl, bh, hal + q * N, hah + q * N, ol, oh);
            if (hdb[q]) acc_mul(N, &has, al, ah, hbl + q * N, hbh + q * N, ol, oh);
            if (gda[j] && gdb[l])
                acc_mul(N, &mixed, gal + j * N, gah + j * N, gbl + l * N, gbh + l * N, ml, mh);
            if (gdb[j] && gda[l])
                acc_mul(N, &mixed, gbl + j * N, gbh + j * N, gal + l * N, gah + l * N, ml, mh);
            if (mixed) acc_row(N, &has, ml, mh, ol, oh);
            hdo[q] = (unsigned char)has;
        }
}

/* a +- b (sign +1 or -1; b < 0: neg a): g = a' + (+-b'), h = a'' + (+-b'') */
static void linear_rule(const Tape *t, const Second *s, int i, int a, int b, int sign)
{
    Py_ssize_t N = t->N, k;
    int n = s->n, P = s->P, m;
    for (m = 0; m < n + P; m++) {
        int grad = m < n, q = grad ? m : m - n;
        const unsigned char *da = grad ? s->gd + a * n : s->hd + a * P;
        const unsigned char *db = b < 0 ? NULL : grad ? s->gd + b * n : s->hd + b * P;
        unsigned char *dout = grad ? s->gd + i * n : s->hd + i * P;
        const double *xl = grad ? G_LO(s, N, a, q) : H_LO(s, N, a, q);
        const double *xh = grad ? G_HI(s, N, a, q) : H_HI(s, N, a, q);
        const double *yl = b < 0 ? NULL : grad ? G_LO(s, N, b, q) : H_LO(s, N, b, q);
        const double *yh = b < 0 ? NULL : grad ? G_HI(s, N, b, q) : H_HI(s, N, b, q);
        double *ol = grad ? G_LO(s, N, i, q) : H_LO(s, N, i, q);
        double *oh = grad ? G_HI(s, N, i, q) : H_HI(s, N, i, q);
        int has_a = da[q], has_b = db && db[q];
        dout[q] = has_a || has_b;
        if (b < 0) {                                       /* neg */
            if (has_a) loop_neg(N, xl, xh, ol, oh);
        } else if (has_a && has_b) {
            if (sign > 0) loop_add(N, xl, xh, yl, yh, ol, oh);
            else for (k = 0; k < N; k++) k_add(xl[k], xh[k], -yh[k], -yl[k], ol + k, oh + k);
        } else if (has_a) {
            memcpy(ol, xl, (size_t)N * sizeof(double));
            memcpy(oh, xh, (size_t)N * sizeof(double));
        } else if (has_b) {
            if (sign > 0) {
                memcpy(ol, yl, (size_t)N * sizeof(double));
                memcpy(oh, yh, (size_t)N * sizeof(double));
            } else {
                loop_neg(N, yl, yh, ol, oh);
            }
        }
    }
}

/* a / b = a * (1 / b): the quotient's r = 1 / b and its derivatives (the unary rule with
 * d1 = -1 / sqr(b), d2 = 2 / (sqr(b) b)) in the scratch, then the product rule */
VECTOR_CLONES static void quotient_rule(const Tape *t, const Second *s, int i, int a, int b)
{
    Py_ssize_t N = t->N, k;
    const double *al = row_lo(t, t->flo, a), *ah = row_hi(t, t->fhi, a);
    const double *bl = row_lo(t, t->flo, b), *bh = row_hi(t, t->fhi, b);
    double *rl = F_LO(s, N, 2), *rh = F_HI(s, N, 2);
    double *d1l = F_LO(s, N, 0), *d1h = F_HI(s, N, 0), *d2l = F_LO(s, N, 1), *d2h = F_HI(s, N, 1);
    for (k = 0; k < N; k++) {
        double ql, qh, cl, ch;
        k_div(1.0, 1.0, bl[k], bh[k], rl + k, rh + k);
        k_sqr(bl[k], bh[k], &ql, &qh);
        k_div(-1.0, -1.0, ql, qh, d1l + k, d1h + k);
        k_mul(ql, qh, bl[k], bh[k], &cl, &ch);
        k_div(2.0, 2.0, cl, ch, d2l + k, d2h + k);
    }
    unary_rule(s, N, 1, G_LO(s, N, b, 0), G_HI(s, N, b, 0), s->gd + b * s->n,
               H_LO(s, N, b, 0), H_HI(s, N, b, 0), s->hd + b * s->P, s->rgl, s->rgh, s->rgd,
               s->rhl, s->rhh, s->rhd);
    product_rule(s, N, i, al, ah, rl, rh, G_LO(s, N, a, 0), G_HI(s, N, a, 0), s->gd + a * s->n,
                 H_LO(s, N, a, 0), H_HI(s, N, a, 0), s->hd + a * s->P, s->rgl, s->rgh, s->rgd,
                 s->rhl, s->rhh, s->rhd);
}

/* atan2(y, x) (a = y, b = x): the factors in rows 0..4 (fy, fx, fyy, fyx, fxx), then the
 * binary rule */
VECTOR_CLONES static void atan2_rule(const Tape *t, const Second *s, int i, int a, int b)
{
    Py_ssize_t N = t->N, k;
    int n = s->n, j, l;
    const double *yl = row_lo(t, t->flo, a), *yh = row_hi(t, t->fhi, a);
    const double *xl = row_lo(t, t->flo, b), *xh = row_hi(t, t->fhi, b);
    const unsigned char *gda = s->gd + a * n, *gdb = s->gd + b * n;
    const unsigned char *hda = s->hd + a * s->P, *hdb = s->hd + b * s->P;
    unsigned char *gdo = s->gd + i * n, *hdo = s->hd + i * s->P;
    for (k = 0; k < N; k++) {
        double x2l, x2h, y2l, y2h, sl, sh, s2l, s2h, pl, ph, wl, wh, dl, dh;
        k_sqr(xl[k], xh[k], &x2l, &x2h);
        k_sqr(yl[k], yh[k], &y2l, &y2h);
        k_add(x2l, x2h, y2l, y2h, &sl, &sh);
        k_div(xl[k], xh[k], sl, sh, F_LO(s, N, 0) + k, F_HI(s, N, 0) + k);
        k_div(yl[k], yh[k], sl, sh, &dl, &dh);
        F_LO(s, N, 1)[k] = -dh;
        F_HI(s, N, 1)[k] = -dl;
        k_sqr(sl, sh, &s2l, &s2h);                          /* sqr(sqr(x) + sqr(y)) */
        k_mul(xl[k], xh[k], yl[k], yh[k], &pl, &ph);
        k_mul(2.0, 2.0, pl, ph, &wl, &wh);                  /* xy = 2 (x y) */
        k_div(-wh, -wl, s2l, s2h, F_LO(s, N, 2) + k, F_HI(s, N, 2) + k);
        k_sub(y2l, y2h, x2l, x2h, &dl, &dh);
        k_div(dl, dh, s2l, s2h, F_LO(s, N, 3) + k, F_HI(s, N, 3) + k);
        k_div(wl, wh, s2l, s2h, F_LO(s, N, 4) + k, F_HI(s, N, 4) + k);
    }
    for (j = 0; j < n; j++) {
        double *ol = G_LO(s, N, i, j), *oh = G_HI(s, N, i, j);
        int has = 0;
        if (gda[j]) acc_mul(N, &has, F_LO(s, N, 0), F_HI(s, N, 0), G_LO(s, N, a, j),
                            G_HI(s, N, a, j), ol, oh);
        if (gdb[j]) acc_mul(N, &has, F_LO(s, N, 1), F_HI(s, N, 1), G_LO(s, N, b, j),
                            G_HI(s, N, b, j), ol, oh);
        gdo[j] = (unsigned char)has;
    }
    for (j = 0; j < n; j++)
        for (l = j; l < n; l++) {
            int q = pair_index(n, j, l), has = 0, mixed = 0, second = 0;
            double *ol = H_LO(s, N, i, q), *oh = H_HI(s, N, i, q);
            double *ml = F_LO(s, N, 5), *mh = F_HI(s, N, 5), *sl = F_LO(s, N, 6);
            double *sh = F_HI(s, N, 6), *tl = F_LO(s, N, 7), *th = F_HI(s, N, 7);
            if (hda[q]) acc_mul(N, &has, F_LO(s, N, 0), F_HI(s, N, 0), H_LO(s, N, a, q),
                                H_HI(s, N, a, q), ol, oh);
            if (hdb[q]) acc_mul(N, &has, F_LO(s, N, 1), F_HI(s, N, 1), H_LO(s, N, b, q),
                                H_HI(s, N, b, q), ol, oh);
            if (gda[j] && gdb[l])
                acc_mul(N, &mixed, G_LO(s, N, a, j), G_HI(s, N, a, j), G_LO(s, N, b, l),
                        G_HI(s, N, b, l), ml, mh);
            if (gdb[j] && gda[l])
                acc_mul(N, &mixed, G_LO(s, N, b, j), G_HI(s, N, b, j), G_LO(s, N, a, l),
                        G_HI(s, N, a, l), ml, mh);
            if (gda[j] && gda[l]) {
                loop_mul_sided(N, G_LO(s, N, a, j), G_HI(s, N, a, j), G_LO(s, N, a, l),
                         G_HI(s, N, a, l), tl, th);
                acc_mul(N, &second, F_LO(s, N, 2), F_HI(s, N, 2), tl, th, sl, sh);
            }
            if (mixed) acc_mul(N, &second, F_LO(s, N, 3), F_HI(s, N, 3), ml, mh, sl, sh);
            if (gdb[j] && gdb[l]) {
                loop_mul_sided(N, G_LO(s, N, b, j), G_HI(s, N, b, j), G_LO(s, N, b, l),
                         G_HI(s, N, b, l), tl, th);
                acc_mul(N, &second, F_LO(s, N, 4), F_HI(s, N, 4), tl, th, sl, sh);
            }
            if (second) acc_row(N, &has, sl, sh, ol, oh);
            hdo[q] = (unsigned char)has;
        }
}

/* Second derivatives of every live node over the box whose natural values are in (flo,
 * fhi); ok[k] cleared where some live node is not proved twice differentiable (sqrt at or
 * below 0, abs at its kink, a divisor or log argument holding 0, atan2 at the origin or
 * its cut, an empty value: expr/hessian.py's twice_differentiable) */
VECTOR_CLONES static void second_derivatives(const Tape *t, Second *s, unsigned char *ok)
{
    Py_ssize_t N = t->N, k;
    int i, j, n = s->n, P = s->P;
    memset(ok, 1, (size_t)N);
    for (i = 0; i < t->n_nodes; i++) {
        int a = t->arg0[i], b = t->arg1[i], op = t->op[i], any = 0;
        const double *vl = row_lo(t, t->flo, i), *vh = row_hi(t, t->fhi, i), *al, *ah;
        const double *bl = NULL, *bh = NULL;
        for (k = 0; k < N; k++) ok[k] &= !(vl[k] > vh[k]);
        memset(s->gd + i * n, 0, (size_t)n);
        memset(s->hd + i * P, 0, (size_t)P);
        if (!t->live[i] || op == OP_DATA) continue;
        if (op == OP_PARAM) {
            s->gd[i * n + a] = 1;
            fill(N, 1.0, 1.0, G_LO(s, N, i, a), G_HI(s, N, i, a));
            continue;
        }
        al = row_lo(t, t->flo, a);
        ah = row_hi(t, t->fhi, a);
        if (b >= 0) {
            bl = row_lo(t, t->flo, b);
            bh = row_hi(t, t->fhi, b);
        }
        clear_unsmooth(op, N, al, ah, bl, bh, ok);
        for (j = 0; j < n; j++) any |= t->dep[i * n + j];
        if (!any) continue;                  /* no rule for a node free of parameters */
        switch (op) {
        case OP_ADD: linear_rule(t, s, i, a, b, 1); break;
        case OP_SUB: linear_rule(t, s, i, a, b, -1); break;
        case OP_NEG: linear_rule(t, s, i, a, -1, -1); break;
        case OP_MUL:
            product_rule(s, N, i, al, ah, bl, bh, G_LO(s, N, a, 0), G_HI(s, N, a, 0),
                         s->gd + a * n, H_LO(s, N, a, 0), H_HI(s, N, a, 0), s->hd + a * P,
                         G_LO(s, N, b, 0), G_HI(s, N, b, 0), s->gd + b * n, H_LO(s, N, b, 0),
                         H_HI(s, N, b, 0), s->hd + b * P);
            break;
        case OP_DIV: quotient_rule(t, s, i, a, b); break;
        case OP_ATAN2: atan2_rule(t, s, i, a, b); break;
        default: {
            int has_d2 = unary_factors(t, s, i, al, ah, vl, vh);
            unary_rule(s, N, has_d2, G_LO(s, N, a, 0), G_HI(s, N, a, 0), s->gd + a * n,
                       H_LO(s, N, a, 0), H_HI(s, N, a, 0), s->hd + a * P, G_LO(s, N, i, 0),
                       G_HI(s, N, i, 0), s->gd + i * n, H_LO(s, N, i, 0), H_HI(s, N, i, 0),
                       s->hd + i * P);
        }
        }
    }
}

/* One box: out = ok, S(c) lo, hi, g(c) lo[n], hi[n], H lo[n n], hi[n n] (row major; see
 * the file's comment; ok: twice differentiable on the box for every k; S(c), g(c) NaN
 * where some value at c is empty) */
VECTOR_CLONES static void hessian_box(Tape *t, Second *s, const double *pl, const double *ph,
                        const double *c, const double *y_lo, const double *y_hi, double *out)
{
    Py_ssize_t N = t->N, k;
    int n = s->n, o = t->outs[0], i, j, ok = 1, dead = 0;
    double *rl = t->xlo, *rh = t->xhi, *tl = t->ylo, *th = t->yhi, sl, sh;
    const double *fl, *fh;
    double *Hl = out + 3 + 2 * n, *Hh = Hl + n * n;
    forward(t, pl, ph, t->flo, t->fhi, NULL, NULL);
    second_derivatives(t, s, t->valid);
    for (k = 0; k < N; k++) ok &= t->valid[k];
    fl = row_lo(t, t->flo, o);
    fh = row_hi(t, t->fhi, o);
    for (k = 0; k < N; k++) k_sub(y_lo[k], y_hi[k], fl[k], fh[k], rl + k, rh + k);
    for (i = 0; i < n; i++)
        for (j = i; j < n; j++) {
            int q = pair_index(n, i, j), has_d = s->gd[o * n + i] && s->gd[o * n + j];
            int has_h = s->hd[o * s->P + q];
            const double *dil = G_LO(s, N, o, i), *dih = G_HI(s, N, o, i);
            const double *djl = G_LO(s, N, o, j), *djh = G_HI(s, N, o, j);
            const double *hl = H_LO(s, N, o, q), *hh = H_HI(s, N, o, q);
            sl = sh = 0.0;
            if (has_d) loop_mul_sided(N, dil, dih, djl, djh, tl, th);
            if (has_h) {                        /* d_i d_j - r h_ij, or -(r h_ij) */
                double *wl = F_LO(s, N, 7), *wh = F_HI(s, N, 7);
                loop_mul_sided(N, rl, rh, hl, hh, wl, wh);
                if (has_d) loop_sub(N, tl, th, wl, wh, tl, th);
                else loop_neg(N, wl, wh, tl, th);
            }
            if (has_d || has_h) tree_sum(tl, th, N, &sl, &sh);
            Hl[i * n + j] = Hl[j * n + i] = sl;
            Hh[i * n + j] = Hh[j * n + i] = sh;
        }
    out[0] = ok;
    forward(t, c, c, t->flo, t->fhi, t->dead_f, NULL);      /* the centre, as points */
    derivatives(t);
    for (k = 0; k < N; k++) dead |= t->dead_f[k];
    fl = row_lo(t, t->flo, o);
    fh = row_hi(t, t->fhi, o);
    for (k = 0; k < N; k++) k_sub(y_lo[k], y_hi[k], fl[k], fh[k], rl + k, rh + k);
    for (j = 0; j < n; j++) {                  /* g_j(c) = -sum_k r_k(c) df_k/dp_j(c) */
        sl = sh = 0.0;
        if (t->dep[o * n + j]) {
            const double *dl = t->dlo + ((Py_ssize_t)o * n + j) * N;
            const double *dh = t->dhi + ((Py_ssize_t)o * n + j) * N;
            for (k = 0; k < N; k++) k_mul(rl[k], rh[k], dl[k], dh[k], tl + k, th + k);
            tree_sum(tl, th, N, &sl, &sh);
            k_neg(sl, sh, &sl, &sh);
        }
        out[3 + j] = dead ? NAN : sl;
        out[3 + n + j] = dead ? NAN : sh;
    }
    for (k = 0; k < N; k++) k_sqr(rl[k], rh[k], rl + k, rh + k);
    tree_sum(rl, rh, N, &sl, &sh);
    out[1] = dead ? NAN : sl;
    out[2] = dead ? NAN : sh;
}

static int hessian_scratch_setup(void *s, const Tape *t)
{
    return second_setup(s, t);
}

static void hessian_scratch_teardown(void *s)
{
    second_teardown(s);
}

static void hessian_job_box(BoxJob *w, Py_ssize_t b)
{
    const LsqArgs *a = w->args;
    int n = w->t.n_params;
    hessian_box(&w->t, w->scratch, a->bl + b * n, a->bh + b * n, a->c + b * n, a->y_lo,
                a->y_hi, a->out + b * (3 + 2 * n + 2 * n * n));
}

/* lsq_hessian(op, arg0, arg1, live, outs, n_data, data_lo, data_hi, N, mv_width, n_params,
 * box_lo, box_hi, centres, y_lo, y_hi, out[, threads]): hessian_box for each of the B boxes
 * (B x n_params, C order, as the centres) over up to `threads` threads (run_box_job); out
 * is B x (3 + 2 n + 2 n n) doubles. */
static PyObject *py_lsq_hessian(PyObject *self, PyObject *args)
{
    PyObject *o[8], *o_bl, *o_bh, *o_c, *o_yl, *o_yh, *o_out;
    Py_buffer v[14];
    int n_data, ok, n, threads = 1;
    Py_ssize_t B = 0;
    Tape t;
    (void)self;
    memset(&t, 0, sizeof t);
    memset(v, 0, sizeof v);
    if (!PyArg_ParseTuple(args, "OOOOOiOOnOiOOOOOO|i", &o[0], &o[1], &o[2], &o[3], &o[7],
                          &n_data, &o[4], &o[5], &t.N, &o[6], &t.n_params, &o_bl, &o_bh, &o_c,
                          &o_yl, &o_yh, &o_out, &threads))
        return NULL;
    t.block = t.N;
    n = t.n_params;
    ok = !parse_model(&t, v, o, n_data) &&
         !get(o_yl, &v[8], 0, "y_lo", 8, t.N) && !get(o_yh, &v[9], 0, "y_hi", 8, t.N) &&
         !get(o_bl, &v[10], 0, "box_lo", 8, -1) &&
         !get(o_bh, &v[11], 0, "box_hi", 8, v[10].len / 8) &&
         !get(o_c, &v[12], 0, "centres", 8, v[10].len / 8);
    if (ok && t.n_out != 1) {
        PyErr_SetString(PyExc_ValueError, "_tape.lsq_hessian: one output");
        ok = 0;
    }
    if (ok && (v[10].len / 8) % n) {
        PyErr_SetString(PyExc_ValueError,
                        "_tape.lsq_hessian: box size is not a multiple of n_params");
        ok = 0;
    }
    if (ok && threads < 1) {
        PyErr_SetString(PyExc_ValueError, "_tape.lsq_hessian: threads must be >= 1");
        ok = 0;
    }
    B = ok ? v[10].len / 8 / n : 0;
    ok = ok && !get(o_out, &v[13], 1, "out", 8, B * (3 + 2 * n + 2 * n * n));
    if (ok) {
        one_target_set(&t, v[8].buf, v[9].buf);
        ok = !check_tape(&t, n_data);
    }
    if (ok && B) {
        LsqArgs a = {v[10].buf, v[11].buf, v[12].buf, v[8].buf, v[9].buf, v[13].buf};
        ok = !run_box_job(&t, B, threads, hessian_job_box, &a, sizeof(Second),
                          hessian_scratch_setup, hessian_scratch_teardown);
    }
    teardown(&t);
    release(v, 14);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

#endif
