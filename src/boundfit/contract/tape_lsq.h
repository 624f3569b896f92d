/* Least-squares bounds over boxes for global_lsq (estimate/global_lsq.py, _Objective.boxes),
 * over the tape of a one-output model: per box [p], with the centre c (as IntervalArray.mid),
 *
 *   r_k  = y_k - (F_k & (f_k(c) + sum_j J_kj ([p_j] - c_j)))    (the centred form where the
 *                                                                 mean value theorem holds)
 *   S   in sum_k sqr(r_k),         S(c) in sum_k sqr(y_k - f_k(c)),
 *   dS/dp_j / (-2) in sum_k r_k J_kj,
 *
 * F_k the natural enclosure, J the interval Jacobian over the box, f(c) evaluated with c as
 * point intervals, y_k the enclosures of the exact measurements; every sum a pairwise tree of
 * outward-rounded additions in the order of boundfit.interval.sum, so both paths compute the
 * same bounds (up to the ulp of sin, cos, exp, log where C's and numpy's may differ). */
#ifndef BOUNDFIT_TAPE_LSQ_H
#define BOUNDFIT_TAPE_LSQ_H

/* The tape's targets as one set (y_lo, y_hi: a row of N), every measurement required: the
 * residual-bound contraction and the bounds of lsq and lsq_hessian */
static void one_target_set(Tape *t, const double *y_lo, const double *y_hi)
{
    t->T = 1;
    t->required = (int)(t->N < INT_MAX ? t->N : INT_MAX);
    t->pieces = 1;
    t->K_all = t->N;
    t->tgt_lo = y_lo;
    t->tgt_hi = y_hi;
}

/* The pairwise sum of (lo, hi)[0..n) in place, in the order of boundfit.interval.sum
 * (interval/summation.py: while more than one term is left, the first half is added to the
 * second half and an odd last term waits for the next round); returns it in (*sl, *sh). */
VECTOR_CLONES static void tree_sum(double *lo, double *hi, Py_ssize_t n, double *sl, double *sh)
{
    Py_ssize_t i;
    if (n == 0) {
        *sl = *sh = 0.0;
        return;
    }
    while (n > 1) {
        Py_ssize_t half = n / 2;
        for (i = 0; i < half; i++)
            k_add(lo[i], hi[i], lo[half + i], hi[half + i], lo + i, hi + i);
        if (n % 2) {
            lo[half] = lo[n - 1];
            hi[half] = hi[n - 1];
        }
        n = half + n % 2;
    }
    *sl = lo[0];
    *sh = hi[0];
}

/* One box: out = lb, ub, defined, valid, then g_lo[n], g_hi[n] (see the file's comment;
 * lb = inf where some f_k is empty, ub = inf where f is not proved defined at c for every
 * k, g = [-inf, inf] where the mean value theorem does not hold for every k). */
VECTOR_CLONES static void lsq_box(Tape *t, const double *pl, const double *ph, const double *y_lo,
                    const double *y_hi, double *out)
{
    Py_ssize_t N = t->N, k;
    int n = t->n_params, o = t->outs[0], j, dead = 0, valid = 1, at_c = 1;
    double c[64], ol[64], oh[64], sl, sh;
    double *rl = t->xlo, *rh = t->xhi, *ql = t->ylo, *qh = t->yhi;
    const double *fl, *fh, *cl, *ch;
    forward(t, pl, ph, t->flo, t->fhi, t->dead_f, t->defined);
    derivatives(t);
    centre_of(n, pl, ph, c, ol, oh);
    forward(t, c, c, t->clo, t->chi, t->dead_w, t->defined);   /* f defined at c? */
    fl = row_lo(t, t->flo, o);
    fh = row_hi(t, t->fhi, o);
    cl = row_lo(t, t->clo, o);
    ch = row_hi(t, t->chi, o);
    /* the centred form f(c) + sum_j J_j ([p_j] - c_j), row by row (the same additions in
     * the same order as element by element), into (rl, rh); (ql, qh) hold [p_j] - c_j */
    memcpy(rl, cl, (size_t)N * sizeof(double));
    memcpy(rh, ch, (size_t)N * sizeof(double));
    for (j = 0; j < n; j++)
        if (t->dep[o * n + j]) {
            fill(N, ol[j], oh[j], ql, qh);
            loop_mul_add(N, t->dlo + (o * n + j) * N, t->dhi + (o * n + j) * N, ql, qh, rl, rh);
        }
    for (k = 0; k < N; k++) {
        double zl = fl[k], zh = fh[k];
        if (t->valid[k]) k_intersect(zl, zh, rl[k], rh[k], &zl, &zh);
        dead |= t->dead_f[k] || !(zl <= zh);   /* the kernels do not carry emptiness on */
        valid &= t->valid[k];
        at_c &= !t->dead_w[k] && t->defined[k];
        k_sub(y_lo[k], y_hi[k], zl, zh, rl + k, rh + k);     /* the residual enclosure */
        k_sub(y_lo[k], y_hi[k], cl[k], ch[k], ql + k, qh + k);  /* the residual at c */
    }
    valid &= !dead;
    for (j = 0; j < n; j++) {         /* the gradient: rows of wlo/whi before r is squared */
        double *gl = t->wlo + (Py_ssize_t)j * N, *gh = t->whi + (Py_ssize_t)j * N;
        if (!t->dep[o * n + j]) {
            out[4 + j] = out[4 + n + j] = 0.0;
            continue;
        }
        for (k = 0; k < N; k++)
            k_mul(rl[k], rh[k], t->dlo[(o * n + j) * N + k], t->dhi[(o * n + j) * N + k],
                  gl + k, gh + k);
        tree_sum(gl, gh, N, &sl, &sh);
        out[4 + j] = valid && sl <= sh ? sl : -INFINITY;
        out[4 + n + j] = valid && sl <= sh ? sh : INFINITY;
    }
    for (k = 0; k < N; k++) {
        k_sqr(rl[k], rh[k], rl + k, rh + k);
        k_sqr(ql[k], qh[k], ql + k, qh + k);
    }
    tree_sum(rl, rh, N, &sl, &sh);
    out[0] = dead || !(sl <= sh) ? INFINITY : sl;
    out[2] = !dead && sl <= sh;
    tree_sum(ql, qh, N, &sl, &sh);
    out[1] = at_c && sl <= sh && isfinite(sh) ? sh : INFINITY;
    out[3] = valid;
}

/* The buffers of a call of lsq or lsq_hessian that its boxes read and write */
typedef struct {
    const double *bl, *bh, *c, *y_lo, *y_hi;
    double *out;
} LsqArgs;

static void lsq_job_box(BoxJob *w, Py_ssize_t b)
{
    const LsqArgs *a = w->args;
    int n = w->t.n_params;
    lsq_box(&w->t, a->bl + b * n, a->bh + b * n, a->y_lo, a->y_hi, a->out + b * (4 + 2 * n));
}

/* lsq(op, arg0, arg1, live, outs, n_data, data_lo, data_hi, N, mv_width, n_params, box_lo,
 * box_hi, y_lo, y_hi, out[, threads]): lsq_box for each of the B boxes (B x n_params, C
 * order) over up to `threads` threads (run_box_job); out is B x (4 + 2 n_params) doubles. */
static PyObject *py_lsq(PyObject *self, PyObject *args)
{
    PyObject *o[8], *o_bl, *o_bh, *o_yl, *o_yh, *o_out;
    Py_buffer v[13];
    int n_data, ok, threads = 1;
    Py_ssize_t B = 0;
    Tape t;
    (void)self;
    memset(&t, 0, sizeof t);
    memset(v, 0, sizeof v);
    if (!PyArg_ParseTuple(args, "OOOOOiOOnOiOOOOO|i", &o[0], &o[1], &o[2], &o[3], &o[7],
                          &n_data, &o[4], &o[5], &t.N, &o[6], &t.n_params, &o_bl, &o_bh,
                          &o_yl, &o_yh, &o_out, &threads))
        return NULL;
    t.block = t.N;
    ok = !parse_model(&t, v, o, n_data) &&
         !get(o_yl, &v[8], 0, "y_lo", 8, t.N) && !get(o_yh, &v[9], 0, "y_hi", 8, t.N) &&
         !get(o_bl, &v[10], 0, "box_lo", 8, -1) && !get(o_bh, &v[11], 0, "box_hi", 8, v[10].len / 8);
    if (ok && t.n_out != 1) {
        PyErr_SetString(PyExc_ValueError, "_tape.lsq: one output");
        ok = 0;
    }
    if (ok && (v[10].len / 8) % t.n_params) {
        PyErr_SetString(PyExc_ValueError, "_tape.lsq: box size is not a multiple of n_params");
        ok = 0;
    }
    if (ok && threads < 1) {
        PyErr_SetString(PyExc_ValueError, "_tape.lsq: threads must be >= 1");
        ok = 0;
    }
    B = ok ? v[10].len / 8 / t.n_params : 0;
    ok = ok && !get(o_out, &v[12], 1, "out", 8, B * (4 + 2 * t.n_params));
    if (ok) {
        one_target_set(&t, v[8].buf, v[9].buf);
        ok = !check_tape(&t, n_data);
    }
    if (ok && B) {
        LsqArgs a = {v[10].buf, v[11].buf, NULL, v[8].buf, v[9].buf, v[12].buf};
        ok = !run_box_job(&t, B, threads, lsq_job_box, &a, 0, NULL, NULL);
    }
    teardown(&t);
    release(v, 13);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

#endif
