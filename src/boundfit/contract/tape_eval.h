/* Evaluating the tape over a row of elements: natural interval values (forward), one
 * backward (HC4-revise) sweep, and partial derivatives (for the mean value form). */
#ifndef BOUNDFIT_TAPE_EVAL_H
#define BOUNDFIT_TAPE_EVAL_H

/* the row of node i among rows (lo, hi) of a scratch pair, or its data row */
static inline const double *row_lo(const Tape *t, const double *base, int i)
{
    return t->op[i] == OP_DATA && !t->live[i] ? t->data_lo + (Py_ssize_t)t->arg0[i] * t->N
                                              : base + (Py_ssize_t)i * t->N;
}

static inline const double *row_hi(const Tape *t, const double *base, int i)
{
    return t->op[i] == OP_DATA && !t->live[i] ? t->data_hi + (Py_ssize_t)t->arg0[i] * t->N
                                              : base + (Py_ssize_t)i * t->N;
}

/* Natural interval values of the live nodes into rows (lo, hi), parameters in (pl, ph)
 * (or, where the view has them, per element in its parameter rows prow_lo, prow_hi);
 * dead[k] set where some value is empty (a data value too: f is undefined there for every
 * box, and the kernels would turn it into NaN), defined[k] cleared there and where f may
 * be undefined somewhere on the box (a square root of an interval reaching below 0, a
 * divisor containing 0). dead and defined may be NULL. */
static void forward(const Tape *t, const double *pl, const double *ph, double *lo, double *hi,
                    unsigned char *dead, unsigned char *defined)
{
    Py_ssize_t N = t->N, k;
    int i;
    if (dead) memset(dead, 0, (size_t)N);
    if (defined) memset(defined, 1, (size_t)N);
    for (i = 0; i < t->n_empty_rows; i++) {   /* an empty data value: f undefined there */
        const double *dl = t->data_lo + (Py_ssize_t)t->empty_rows[i] * N;
        const double *dh = t->data_hi + (Py_ssize_t)t->empty_rows[i] * N;
        for (k = 0; k < N; k++)
            if (dl[k] > dh[k]) {
                if (dead) dead[k] = 1;
                if (defined) defined[k] = 0;
            }
    }
    for (i = 0; i < t->n_nodes; i++) {
        double *vl = lo + i * N, *vh = hi + i * N;
        const double *al, *ah, *bl, *bh;
        if (!t->live[i]) continue;
        al = ah = bl = bh = NULL;
        if (t->op[i] > OP_DATA) {
            al = row_lo(t, lo, t->arg0[i]);
            ah = row_hi(t, hi, t->arg0[i]);
        }
        if (t->arg1[i] >= 0) {
            bl = row_lo(t, lo, t->arg1[i]);
            bh = row_hi(t, hi, t->arg1[i]);
        }
        switch (t->op[i]) {
        case OP_PARAM:
            if (t->prow_lo) {
                memcpy(vl, t->prow_lo + (Py_ssize_t)t->arg0[i] * N, (size_t)N * sizeof(double));
                memcpy(vh, t->prow_hi + (Py_ssize_t)t->arg0[i] * N, (size_t)N * sizeof(double));
            } else {
                fill(N, pl[t->arg0[i]], ph[t->arg0[i]], vl, vh);
            }
            break;
        case OP_DATA:
            memcpy(vl, t->data_lo + (Py_ssize_t)t->arg0[i] * N, (size_t)N * sizeof(double));
            memcpy(vh, t->data_hi + (Py_ssize_t)t->arg0[i] * N, (size_t)N * sizeof(double));
            break;
        case OP_ADD: loop_add(N, al, ah, bl, bh, vl, vh); break;
        case OP_SUB: loop_sub(N, al, ah, bl, bh, vl, vh); break;
        case OP_MUL: loop_mul_sided(N, al, ah, bl, bh, vl, vh); break;
        case OP_DIV:
            loop_div(N, al, ah, bl, bh, vl, vh);
            if (defined)
                for (k = 0; k < N; k++) defined[k] &= (bl[k] > 0) | (bh[k] < 0);
            break;
        case OP_NEG: loop_neg(N, al, ah, vl, vh); break;
        case OP_SQR: loop_sqr(N, al, ah, vl, vh); break;
        case OP_SQRT:
            loop_sqrt(N, al, ah, vl, vh);
            if (defined)
                for (k = 0; k < N; k++) defined[k] &= al[k] >= 0;
            break;
        case OP_SIN:
        case OP_COS:
            if (t->partner[i] > i) {         /* with its partner, later in the tape */
                int s_row = t->op[i] == OP_SIN ? i : t->partner[i];
                int c_row = t->op[i] == OP_SIN ? t->partner[i] : i;
                loop_sincos_both(N, al, ah, lo + (Py_ssize_t)s_row * N, hi + (Py_ssize_t)s_row * N,
                                 lo + (Py_ssize_t)c_row * N, hi + (Py_ssize_t)c_row * N);
            } else if (t->partner[i] < 0) {
                loop_sincos(N, t->op[i] == OP_SIN, al, ah, vl, vh);
            }                                /* else: computed with its partner already */
            break;
        case OP_EXP: loop_explog(N, 1, al, ah, vl, vh); break;
        case OP_LOG:
            loop_explog(N, 0, al, ah, vl, vh);
            if (defined)
                for (k = 0; k < N; k++) defined[k] &= al[k] > 0;
            break;
        case OP_ABS: loop_abs(N, al, ah, vl, vh); break;
        case OP_ATAN2:      /* atan2(y, x): arg0 is y, arg1 is x */
            loop_atan2(N, al, ah, bl, bh, vl, vh);
            if (defined)    /* away from the origin and the cut (also continuous there) */
                for (k = 0; k < N; k++) defined[k] &= (bl[k] > 0) | (al[k] > 0) | (ah[k] < 0);
            break;
        }
        if (dead) mark_empty(N, vl, vh, dead);
    }
}

/* Whether z still holds its forward enclosure at every element (z only shrinks from it). */
static int unnarrowed(Py_ssize_t N, const double *zl, const double *zh, const double *fl,
                      const double *fh)
{
    Py_ssize_t k;
    for (k = 0; k < N; k++)
        if (zl[k] > fl[k] || zh[k] < fh[k]) return 0;
    return 1;
}

/* The operations defined at every real argument. Where such a node's value is still its
 * forward enclosure, every point of its (current) arguments is a solution, so their
 * reverse operations would return the arguments as they are: the node is skipped. (sqrt,
 * log, / and atan2 are not: their reverse also removes the points outside the domain.) */
static const unsigned char OP_TOTAL[N_OPS] = {
    [OP_ADD] = 1, [OP_SUB] = 1, [OP_MUL] = 1, [OP_NEG] = 1, [OP_SQR] = 1, [OP_SIN] = 1,
    [OP_COS] = 1, [OP_EXP] = 1, [OP_ABS] = 1};

/* One backward sweep from the outputs, each met with its targets of set s, over the rows
 * (lo, hi) (a copy of the forward values); dead[k] set where a narrowed value is empty
 * (as hc4.hc4_revise with the operations' reverse rules). */
static void backward(const Tape *t, int s, double *lo, double *hi, unsigned char *dead)
{
    Py_ssize_t N = t->N;
    int i, j;
    for (j = 0; j < t->n_out; j++) {
        double *ol = lo + (Py_ssize_t)t->outs[j] * N, *oh = hi + (Py_ssize_t)t->outs[j] * N;
        loop_intersect(N, ol, oh, t->tgt_lo + tgt_row(t, s, j), t->tgt_hi + tgt_row(t, s, j),
                       ol, oh);
        mark_empty(N, ol, oh, dead);
    }
    for (i = t->n_nodes - 1; i >= 0; i--) {
        int a = t->arg0[i], b = t->arg1[i], op = t->op[i];
        const double *zl = lo + i * N, *zh = hi + i * N;
        const double *al, *ah, *bl = NULL, *bh = NULL;
        int has_y = 0;
        if (op == OP_PARAM || op == OP_DATA || !t->live[i]) continue;
        if (OP_TOTAL[op] && unnarrowed(N, zl, zh, t->flo + i * N, t->fhi + i * N)) continue;
        al = row_lo(t, lo, a);
        ah = row_hi(t, hi, a);
        if (b >= 0) {
            bl = row_lo(t, lo, b);
            bh = row_hi(t, hi, b);
        }
        switch (op) {
        case OP_ADD:        /* x & (z - y), y & (z - x) */
            meet_sub(N, zl, zh, bl, bh, al, ah, t->xlo, t->xhi);
            meet_sub(N, zl, zh, al, ah, bl, bh, t->ylo, t->yhi);
            has_y = 1;
            break;
        case OP_SUB:        /* x & (z + y), y & (x - z) */
            meet_add(N, zl, zh, bl, bh, al, ah, t->xlo, t->xhi);
            loop_sub(N, al, ah, zl, zh, t->ylo, t->yhi);
            loop_intersect(N, bl, bh, t->ylo, t->yhi, t->ylo, t->yhi);
            has_y = 1;
            break;
        case OP_MUL:        /* x = mul_rev(y, z, x), y = mul_rev(x, z, y) */
            loop_mul_rev(N, bl, bh, zl, zh, al, ah, t->xlo, t->xhi);
            loop_mul_rev(N, t->xlo, t->xhi, zl, zh, bl, bh, t->ylo, t->yhi);
            has_y = 1;
            break;
        case OP_DIV:        /* x = x & z y, y = mul_rev(z, x, y) */
            meet_mul(N, zl, zh, bl, bh, al, ah, t->xlo, t->xhi);
            loop_mul_rev(N, zl, zh, t->xlo, t->xhi, bl, bh, t->ylo, t->yhi);
            has_y = 1;
            break;
        case OP_NEG: meet_neg(N, zl, zh, zl, zh, al, ah, t->xlo, t->xhi); break;
        case OP_SQR: loop_sqr_rev(N, zl, zh, al, ah, t->xlo, t->xhi); break;
        case OP_SQRT: loop_sqrt_rev(N, zl, zh, al, ah, t->xlo, t->xhi); break;
        case OP_SIN:
        case OP_COS:
            loop_sincos_rev(N, op == OP_SIN, zl, zh, t->flo + i * N, t->fhi + i * N, al, ah,
                            t->xlo, t->xhi);
            break;
        case OP_EXP: loop_explog_rev(N, 1, zl, zh, al, ah, t->xlo, t->xhi); break;
        case OP_LOG: loop_explog_rev(N, 0, zl, zh, al, ah, t->xlo, t->xhi); break;
        case OP_ABS: loop_abs_rev(N, zl, zh, al, ah, t->xlo, t->xhi); break;
        case OP_ATAN2:      /* (y, x) = atan2_rev(z, y, x) */
            loop_atan2_rev(N, zl, zh, al, ah, bl, bh, t->xlo, t->xhi, t->ylo, t->yhi);
            has_y = 1;
            break;
        }
        if (t->live[a]) {
            memcpy(lo + a * N, t->xlo, (size_t)N * sizeof(double));
            memcpy(hi + a * N, t->xhi, (size_t)N * sizeof(double));
            mark_empty(N, t->xlo, t->xhi, dead);
        }
        if (has_y && t->live[b]) {
            memcpy(lo + b * N, t->ylo, (size_t)N * sizeof(double));
            memcpy(hi + b * N, t->yhi, (size_t)N * sizeof(double));
            mark_empty(N, t->ylo, t->yhi, dead);
        }
    }
}

/* Clears ok[k] where an operation with arguments a (and b) is not proved smooth (infinitely
 * differentiable) over element k: sqrt and log at or below 0, a divisor holding 0, abs at
 * its kink, atan2 at the origin or on its cut; the others are smooth everywhere. Both the
 * mean value theorem (derivatives) and the Hessian (tape_hessian.h) need it. */
static void clear_unsmooth(int op, Py_ssize_t N, const double *al, const double *ah,
                           const double *bl, const double *bh, unsigned char *ok)
{
    Py_ssize_t k;
    switch (op) {
    case OP_SQRT: case OP_LOG:
        for (k = 0; k < N; k++) ok[k] &= al[k] > 0;
        break;
    case OP_DIV:
        for (k = 0; k < N; k++) ok[k] &= bl[k] > 0 || bh[k] < 0;
        break;
    case OP_ABS:
        for (k = 0; k < N; k++) ok[k] &= al[k] > 0 || ah[k] < 0;
        break;
    case OP_ATAN2:
        for (k = 0; k < N; k++) ok[k] &= bl[k] > 0 || al[k] > 0 || ah[k] < 0;
        break;
    }
}

/* The slope of sin (cos a) or cos (-sin a) at node i over its argument a (rows of N): the
 * partner node's values where the tape has them (tape.h, partner), else computed */
static void sincos_slope(const Tape *t, int i, const double *al, const double *ah, double *dl,
                         double *dh)
{
    Py_ssize_t N = t->N;
    int p = t->partner[i];
    if (p >= 0) {
        memcpy(dl, row_lo(t, t->flo, p), (size_t)N * sizeof(double));
        memcpy(dh, row_hi(t, t->fhi, p), (size_t)N * sizeof(double));
    } else {
        loop_sincos(N, t->op[i] == OP_COS, al, ah, dl, dh);
    }
    if (t->op[i] == OP_COS) loop_neg(N, dl, dh, dl, dh);
}

/* Partial derivatives of every live node with respect to the parameters, over the box
 * whose natural values are in (flo, fhi) (as evaluate.gradient: rows of structurally
 * zero partials are skipped). Returns nothing; validity of the mean value theorem in
 * t->valid (as evaluate.mean_value). */
VECTOR_CLONES static void derivatives(const Tape *t)
{
    Py_ssize_t N = t->N, k;
    int i, j, n = t->n_params;
    double *tl = t->xlo, *th = t->xhi, *ul = t->ylo, *uh = t->yhi;
    memset(t->valid, 1, (size_t)N);
    for (i = 0; i < t->n_nodes; i++) {
        int a = t->arg0[i], b = t->arg1[i], op = t->op[i];
        const double *al, *ah, *bl = NULL, *bh = NULL, *vl, *vh;
        vl = row_lo(t, t->flo, i);
        vh = row_hi(t, t->fhi, i);
        for (k = 0; k < N; k++) t->valid[k] &= !(vl[k] > vh[k]);
        if (!t->live[i] || op == OP_DATA) continue;
        if (op == OP_PARAM) {
            for (j = 0; j < n; j++)
                if (t->dep[i * n + j]) fill(N, 1.0, 1.0, t->dlo + (i * n + j) * N,
                                            t->dhi + (i * n + j) * N);
            continue;
        }
        al = row_lo(t, t->flo, a);
        ah = row_hi(t, t->fhi, a);
        if (b >= 0) {
            bl = row_lo(t, t->flo, b);
            bh = row_hi(t, t->fhi, b);
        }
        clear_unsmooth(op, N, al, ah, bl, bh, t->valid);
        /* the factor of d(arg0) for the unary operations: sqr 2 a, sqrt 1 / (2 v),
         * sin cos a, cos -sin a, exp v, log 1 / a, abs sign a */
        if (op == OP_SQR) {
            for (k = 0; k < N; k++) k_mul(2.0, 2.0, al[k], ah[k], ul + k, uh + k);
        } else if (op == OP_SQRT) {
            for (k = 0; k < N; k++) {
                double two_l, two_h;
                k_mul(2.0, 2.0, vl[k], vh[k], &two_l, &two_h);
                k_div(1.0, 1.0, two_l, two_h, ul + k, uh + k);
            }
        } else if (op == OP_SIN || op == OP_COS) {
            sincos_slope(t, i, al, ah, ul, uh);
        } else if (op == OP_EXP) {
            memcpy(ul, vl, (size_t)N * sizeof(double));
            memcpy(uh, vh, (size_t)N * sizeof(double));
        } else if (op == OP_LOG) {
            for (k = 0; k < N; k++) k_div(1.0, 1.0, al[k], ah[k], ul + k, uh + k);
        } else if (op == OP_ABS) {
            loop_sign(N, al, ah, ul, uh);
        }
        for (j = 0; j < n; j++) {
            int da = a >= 0 && t->dep[a * n + j], db = b >= 0 && t->dep[b * n + j];
            double *dl = t->dlo + (i * n + j) * N, *dh = t->dhi + (i * n + j) * N;
            const double *xl = da ? t->dlo + (a * n + j) * N : NULL;
            const double *xh = da ? t->dhi + (a * n + j) * N : NULL;
            const double *yl = db ? t->dlo + (b * n + j) * N : NULL;
            const double *yh = db ? t->dhi + (b * n + j) * N : NULL;
            if (!t->dep[i * n + j]) continue;
            switch (op) {
            case OP_ADD:
                if (da && db) loop_add(N, xl, xh, yl, yh, dl, dh);
                else memcpy(dl, da ? xl : yl, (size_t)N * sizeof(double)),
                     memcpy(dh, da ? xh : yh, (size_t)N * sizeof(double));
                break;
            case OP_SUB:
                if (da && db) loop_sub(N, xl, xh, yl, yh, dl, dh);
                else if (da) memcpy(dl, xl, (size_t)N * sizeof(double)),
                             memcpy(dh, xh, (size_t)N * sizeof(double));
                else loop_neg(N, yl, yh, dl, dh);
                break;
            case OP_NEG: loop_neg(N, xl, xh, dl, dh); break;
            case OP_MUL:    /* da b + db a */
                if (da) loop_mul_sided(N, xl, xh, bl, bh, dl, dh);
                if (db) loop_mul_sided(N, yl, yh, al, ah, tl, th);
                if (da && db) loop_add(N, dl, dh, tl, th, dl, dh);
                else if (db) memcpy(dl, tl, (size_t)N * sizeof(double)),
                             memcpy(dh, th, (size_t)N * sizeof(double));
                break;
            case OP_DIV:    /* (da - db v) / b */
                if (db) loop_mul_sided(N, yl, yh, vl, vh, tl, th);
                if (da && db) loop_sub(N, xl, xh, tl, th, tl, th);
                else if (db) loop_neg(N, tl, th, tl, th);
                else memcpy(tl, xl, (size_t)N * sizeof(double)),
                     memcpy(th, xh, (size_t)N * sizeof(double));
                loop_div(N, tl, th, bl, bh, dl, dh);
                break;
            case OP_SQR:
            case OP_SQRT:
            case OP_SIN:
            case OP_COS:
            case OP_EXP:
            case OP_LOG:
            case OP_ABS: loop_mul_sided(N, xl, xh, ul, uh, dl, dh); break;
            case OP_ATAN2: loop_atan2_partial(N, al, ah, bl, bh, xl, xh, yl, yh, dl, dh); break;
            }
        }
    }
}

#endif
