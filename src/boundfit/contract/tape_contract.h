/* Contracting boxes over the tape: the HC4 and mean value passes, their combination over
 * the constraints, settled measurements, groups of boxes and crews of threads.
 *
 * Per box, per sweep: one HC4 pass over all K constraints, each narrowing the box; the K
 * narrowed boxes are combined (the `required`-relaxed intersection); boxes no wider than
 * mv_width then get a mean value pass, combined the same way; sweeps stop when no width
 * shrank by `ratio` (relative) or the box is empty (contract_group).
 *
 * Three ways of running the same computation, which give the same boxes:
 * - a group: where N is small, up to t->group boxes go through each pass together, their
 *   measurements side by side in one row of elements (group_view), so that each loop of
 *   the tape runs over boxes x measurements instead of a few measurements;
 * - blocks: where N is large, the measurements are taken BLOCK at a time (scratch memory
 *   stays bounded), one box at a time;
 * - a crew: where a call has fewer boxes than threads, the blocks of one box are shared
 *   among the threads (run_blocks).
 */
#ifndef BOUNDFIT_TAPE_CONTRACT_H
#define BOUNDFIT_TAPE_CONTRACT_H

#define BLOCK 16384                  /* measurements per block by default (py_contract) */
#define MAX_THREADS 64               /* threads of one call, at most */
#define THREAD_WORK 200000           /* box x measurement x node evaluations per thread, at
                                        least (below, starting a thread costs more than it
                                        saves) */
#define BOX_WORK 16                  /* what a box costs besides its measurements, counted
                                        as that many measurements more */
#define GROUP_ELEMS 512              /* a group's boxes x measurements, at most */
#define GROUP_MAX 64                 /* boxes of a group, at most */

/* ---- combining the K narrowed boxes ------------------------------------------------- */

/* The r-th smallest of a[0..n) (r >= 1), reordering a */
static double select_rth(double *a, Py_ssize_t n, Py_ssize_t r)
{
    Py_ssize_t lo = 0, hi = n - 1, want = r - 1;
    while (lo < hi) {
        double pivot = a[lo + (hi - lo) / 2];
        Py_ssize_t i = lo, j = hi;
        while (i <= j) {
            while (a[i] < pivot) i++;
            while (a[j] > pivot) j--;
            if (i <= j) {
                double tmp = a[i];
                a[i] = a[j];
                a[j] = tmp;
                i++;
                j--;
            }
        }
        if (want <= j) hi = j;
        else if (want >= i) lo = i;
        else break;
    }
    return a[want];
}

/* One box's accumulation of the K narrowed intervals of a pass, per parameter, and what
 * the box carries between passes. */
typedef struct {
    double *lo, *hi;          /* n_params: running max/min (all) or min/max (any) */
    double *rlo, *rhi;        /* relaxed: n_params * K_all per-constraint bounds, else NULL */
    unsigned char *kind;      /* K_all: its constraints' kinds in the last HC4 pass */
    unsigned char *settled;   /* its settled bits (over N_all), or NULL */
    int decided;              /* all: some constraint fails on the whole box (empty); any:
                                 some constraint holds on the whole box (no contraction) */
    int classified;           /* the last HC4 pass sorted every constraint (see classify) */
} Acc;

/* all: the narrowed boxes lie in the box (pl, ph), so meeting them starts from it (and
 * the constraints that leave the box whole need not be met); any: from nothing */
static void acc_start(const Tape *t, Acc *acc, const double *pl, const double *ph)
{
    int j;
    int all = combine_mode(t) == ALL_OF;
    acc->decided = 0;
    for (j = 0; j < t->n_params; j++) {
        acc->lo[j] = all ? pl[j] : INFINITY;
        acc->hi[j] = all ? ph[j] : -INFINITY;
    }
}

/* The constraints of target set s (of block t) that are not active contribute the whole
 * box (ALL) or nothing (NONE); returns 1 when that decides the pass (see Acc.decided). */
static int acc_inactive(const Tape *t, Acc *acc, int s, const unsigned char *kind,
                        const double *pl, const double *ph)
{
    Py_ssize_t k, N = t->N;
    int j, mode = combine_mode(t);
    if (mode != RELAXED) {
        int all = mode == ALL_OF;
        for (k = 0; k < N; k++)
            if ((all && kind[k] == NONE) || (!all && kind[k] == ALL)) {
                acc->decided = 1;
                return 1;
            }
        return 0;
    }
    for (j = 0; j < t->n_params; j++) {
        Py_ssize_t at = j * t->K_all + s * t->N_all + t->k0;
        double *rl = acc->rlo + at, *rh = acc->rhi + at;
        for (k = 0; k < N; k++) {
            rl[k] = kind[k] == ALL ? pl[j] : INFINITY;
            rh[k] = kind[k] == ALL ? ph[j] : -INFINITY;
        }
    }
    return 0;
}

/* Adds the m narrowed intervals (lo, hi) of parameter j for the measurements idx (of
 * block t) of target set s (empty where dead). */
static void acc_add(const Tape *t, Acc *acc, int j, int s, Py_ssize_t m, const Py_ssize_t *idx,
                    const double *lo, const double *hi, const unsigned char *dead)
{
    Py_ssize_t i;
    double a = acc->lo[j], b = acc->hi[j];
    int mode = combine_mode(t);
    if (mode == ALL_OF) {
        for (i = 0; i < m; i++) {
            a = max2(a, pick(dead[i], INFINITY, lo[i]));
            b = min2(b, pick(dead[i], -INFINITY, hi[i]));
        }
    } else if (mode == ANY_OF) {
        for (i = 0; i < m; i++) {
            a = min2(a, pick(dead[i], INFINITY, lo[i]));
            b = max2(b, pick(dead[i], -INFINITY, hi[i]));
        }
    } else {
        Py_ssize_t at = j * t->K_all + s * t->N_all + t->k0;
        double *rl = acc->rlo + at, *rh = acc->rhi + at;
        for (i = 0; i < m; i++) {
            rl[idx[i]] = pick(dead[i], INFINITY, lo[i]);
            rh[idx[i]] = pick(dead[i], -INFINITY, hi[i]);
        }
    }
    acc->lo[j] = a;
    acc->hi[j] = b;
}

/* Relaxed: the narrowed bounds of parameter j of each group (the hull of its pieces', or
 * for a complement of the T sets x pieces of its row), in place at the front of rl, rh;
 * returns the number of groups. */
static Py_ssize_t group_hulls(const Tape *t, double *rl, double *rh)
{
    Py_ssize_t i, p, m = t->pieces, groups = t->K_all / m;
    int s;
    if (t->complement) {        /* row i: s * N_all + i * m + p (writes trail the reads) */
        groups = t->N_all / m;
        for (i = 0; i < groups; i++) {
            double a = INFINITY, b = -INFINITY;
            for (s = 0; s < t->T; s++)
                for (p = 0; p < m; p++) {
                    a = min2(a, rl[s * t->N_all + i * m + p]);
                    b = max2(b, rh[s * t->N_all + i * m + p]);
                }
            rl[i] = a;
            rh[i] = b;
        }
        return groups;
    }
    if (m == 1) return groups;
    for (i = 0; i < groups; i++) {
        double a = INFINITY, b = -INFINITY;
        for (p = 0; p < m; p++) {
            a = min2(a, rl[i * m + p]);
            b = max2(b, rh[i * m + p]);
        }
        rl[i] = a;
        rh[i] = b;
    }
    return groups;
}

/* The combined box into (pl, ph); returns 1 if it is empty. A decided pass leaves the
 * box as it is (any) or empties it (all). */
static int acc_finish(const Tape *t, Acc *acc, double *pl, double *ph)
{
    int j, empty = 0, mode = combine_mode(t);
    if (acc->decided && mode != ALL_OF) return 0;
    for (j = 0; j < t->n_params; j++) {
        double a = acc->lo[j], b = acc->hi[j];
        if (acc->decided) {
            a = INFINITY;
            b = -INFINITY;
        } else if (t->param_node[j] < 0) {
            continue; /* no constraint on it: kept */
        } else if (mode == RELAXED) {
            double *rl = acc->rlo + j * t->K_all, *rh = acc->rhi + j * t->K_all;
            Py_ssize_t i, groups = group_hulls(t, rl, rh);
            a = select_rth(rl, groups, t->required);
            for (i = 0; i < groups; i++) rh[i] = -rh[i];
            b = -select_rth(rh, groups, t->required);
        }
        if (a > b) empty = 1;
        pl[j] = pick(a > b, INFINITY, a);
        ph[j] = pick(a > b, -INFINITY, b);
    }
    return empty;
}

/* ---- sorting the constraints; views ----------------------------------------------- */

/* Sorts the constraints of target set s by what they can do to the box whose forward
 * values are in (flo, fhi): NONE where F (the output's enclosure) is empty or misses the
 * target, ALL where F lies inside it and f is defined on the whole box (neither HC4 nor
 * the mean value form can then remove a point), ACTIVE elsewhere; the active ones are
 * listed in idx. Returns their number. */
static Py_ssize_t classify(const Tape *t, int s, unsigned char *kind, Py_ssize_t *idx)
{
    Py_ssize_t k, m = 0, N = t->N;
    int j;
    for (k = 0; k < N; k++) kind[k] = t->dead_f[k] ? NONE : t->defined[k] ? ALL : ACTIVE;
    for (j = 0; j < t->n_out; j++) {      /* a row: NONE if one output misses, ALL if all in */
        const double *fl = row_lo(t, t->flo, t->outs[j]), *fh = row_hi(t, t->fhi, t->outs[j]);
        const double *gl = t->tgt_lo + tgt_row(t, s, j), *gh = t->tgt_hi + tgt_row(t, s, j);
        for (k = 0; k < N; k++) {
            int none = fl[k] > gh[k] || fh[k] < gl[k];
            int inside = fl[k] >= gl[k] && fh[k] <= gh[k];
            kind[k] = none ? NONE : kind[k] == ALL && !inside ? ACTIVE : kind[k];
        }
    }
    for (k = 0; k < N; k++)
        if (kind[k] == ACTIVE) idx[m++] = k;
    return m;
}

/* v = t restricted to the m elements idx and to target set s: the data rows, the targets
 * and the forward values gathered into t's scratch (no copy when all are active), for a
 * backward sweep. */
static void make_view(const Tape *t, Tape *v, int s, Py_ssize_t m, const Py_ssize_t *idx)
{
    Py_ssize_t N = t->N, i;
    int r, rows = t->n_nodes + t->n_data + t->n_out;
    *v = *t;
    v->T = 1;
    v->N = m;
    v->tgt_lo = t->tgt_lo + tgt_row(t, s, 0);
    v->tgt_hi = t->tgt_hi + tgt_row(t, s, 0);
    if (m == N) return;
    v->prow_lo = v->prow_hi = NULL;  /* not gathered: the parameters' rows are forward rows */
    for (r = 0; r < rows; r++) {
        const double *src_l, *src_h;
        double *dl = t->glo + (Py_ssize_t)r * m, *dh = t->ghi + (Py_ssize_t)r * m;
        if (r < t->n_nodes) {
            if (!t->live[r]) continue;
            src_l = t->flo + (Py_ssize_t)r * N;
            src_h = t->fhi + (Py_ssize_t)r * N;
        } else if (r < t->n_nodes + t->n_data) {
            src_l = t->data_lo + (Py_ssize_t)(r - t->n_nodes) * N;
            src_h = t->data_hi + (Py_ssize_t)(r - t->n_nodes) * N;
        } else {
            src_l = v->tgt_lo + (Py_ssize_t)(r - t->n_nodes - t->n_data) * N;
            src_h = v->tgt_hi + (Py_ssize_t)(r - t->n_nodes - t->n_data) * N;
        }
        for (i = 0; i < m; i++) {
            dl[i] = src_l[idx[i]];
            dh[i] = src_h[idx[i]];
        }
    }
    v->flo = t->glo;
    v->fhi = t->ghi;
    v->data_lo = t->glo + (Py_ssize_t)t->n_nodes * m;
    v->data_hi = t->ghi + (Py_ssize_t)t->n_nodes * m;
    v->tgt_lo = t->glo + (Py_ssize_t)(t->n_nodes + t->n_data) * m;
    v->tgt_hi = t->ghi + (Py_ssize_t)(t->n_nodes + t->n_data) * m;
}

/* The measurements are processed in blocks of at most t->block (scratch memory is bounded
 * by it): b = t restricted to measurements [k0, k0 + n), its data rows and targets
 * gathered (no copy when there is one block). */
static void block_view(const Tape *t, Tape *b, Py_ssize_t k0, Py_ssize_t n)
{
    int r;
    *b = *t;
    if (n == t->N) return;
    b->N = n;
    b->k0 = k0;
    for (r = 0; r < t->n_data; r++) {
        memcpy(t->blo + r * n, t->data_lo + r * t->N + k0, (size_t)n * sizeof(double));
        memcpy(t->bhi + r * n, t->data_hi + r * t->N + k0, (size_t)n * sizeof(double));
    }
    for (r = 0; r < t->T * t->n_out; r++) {
        memcpy(t->blo + (t->n_data + r) * n, t->tgt_lo + r * t->N + k0, (size_t)n * sizeof(double));
        memcpy(t->bhi + (t->n_data + r) * n, t->tgt_hi + r * t->N + k0, (size_t)n * sizeof(double));
    }
    b->data_lo = t->blo;
    b->data_hi = t->bhi;
    b->tgt_lo = t->blo + (Py_ssize_t)t->n_data * n;
    b->tgt_hi = t->bhi + (Py_ssize_t)t->n_data * n;
}

/* ---- settled measurements ------------------------------------------------------------
 *
 * A measurement is settled on a box when its constraints are decided there in the way that
 * cannot change on any sub-box: for a feasible set, f(t_k, p) in target_k on the whole box
 * (kind ALL, with f defined); for a complement, every side of it impossible on the whole box
 * (kind NONE in every target set, f defined), since the enclosure F over a sub-box lies in
 * F over the box. Neither HC4 nor the mean value form can then narrow the box (every point
 * satisfies it / none does), so a settled measurement is neither evaluated nor swept again,
 * on the box or on its descendants (the caller passes the bits on to the halves): the
 * boxes are the same as without. */
#define SETTLED_KIND(t) ((t)->complement ? NONE : ALL)

static inline int is_settled(const unsigned char *bits, Py_ssize_t a)
{
    return bits && (bits[a >> 3] >> (a & 7)) & 1;
}

/* ---- a group of boxes over one block ------------------------------------------------- */

/* o = block t for the G boxes whose out[g] is 0, side by side: element e is measurement
 * oidx[e] of box seg[e], the open (not settled) measurements of each box in order (box g's
 * from first[g] to first[g + 1]); their data rows and targets are gathered into t->olo,
 * t->ohi, and for more than one box the parameters' bounds too (o's parameter rows).
 * o is t itself for one box with every measurement open. Returns the number of elements. */
static Py_ssize_t group_view(const Tape *t, int G, Acc *const *acc, double *const *pl,
                             double *const *ph, const int *out, Tape *o)
{
    Py_ssize_t N = t->N, M = 0, k, e;
    int g, r, rows = t->n_data + t->T * t->n_out;
    *o = *t;
    for (g = 0; g < G; g++) {
        t->first[g] = M;
        if (out[g]) continue;
        for (k = 0; k < N; k++)
            if (!is_settled(acc[g]->settled, t->k0 + k)) {
                t->oidx[M] = k;
                t->seg[M++] = g;
            }
    }
    t->first[G] = M;
    if (G == 1 && M == N) return M;
    for (r = 0; r < rows; r++) {
        const double *sl = r < t->n_data ? t->data_lo + (Py_ssize_t)r * N
                                         : t->tgt_lo + (Py_ssize_t)(r - t->n_data) * N;
        const double *sh = r < t->n_data ? t->data_hi + (Py_ssize_t)r * N
                                         : t->tgt_hi + (Py_ssize_t)(r - t->n_data) * N;
        double *dl = t->olo + (Py_ssize_t)r * M, *dh = t->ohi + (Py_ssize_t)r * M;
        for (e = 0; e < M; e++) {
            dl[e] = sl[t->oidx[e]];
            dh[e] = sh[t->oidx[e]];
        }
    }
    o->N = M;
    o->data_lo = t->olo;
    o->data_hi = t->ohi;
    o->tgt_lo = t->olo + (Py_ssize_t)t->n_data * M;
    o->tgt_hi = t->ohi + (Py_ssize_t)t->n_data * M;
    if (G > 1) {
        double *ql = t->olo + (Py_ssize_t)rows * M, *qh = t->ohi + (Py_ssize_t)rows * M;
        for (r = 0; r < t->n_params; r++)
            for (e = 0; e < M; e++) {
                ql[r * M + e] = pl[t->seg[e]][r];
                qh[r * M + e] = ph[t->seg[e]][r];
            }
        o->prow_lo = ql;
        o->prow_hi = qh;
    }
    return M;
}

/* The kinds of box g's constraints of target set s over the block, from those of its
 * open elements in view o (okind) and its settled measurements. */
static void spread_kinds(const Tape *t, const Tape *o, int g, const unsigned char *okind,
                         unsigned char *kind)
{
    Py_ssize_t k, e;
    if (o->N == t->N && !o->prow_lo) return;          /* one box, classified in place */
    for (k = 0; k < t->N; k++) kind[k] = SETTLED_KIND(t);
    for (e = t->first[g]; e < t->first[g + 1]; e++) kind[t->oidx[e]] = okind[e];
}

/* Marks the open measurements of the boxes still in the pass whose constraints all got
 * the settled kind. */
static void settle(const Tape *t, int G, Acc *const *acc, const int *out)
{
    Py_ssize_t e;
    int g, s;
    for (g = 0; g < G; g++) {
        if (out[g] || !acc[g]->settled) continue;
        for (e = t->first[g]; e < t->first[g + 1]; e++) {
            Py_ssize_t a = t->k0 + t->oidx[e];
            int done = 1;
            for (s = 0; s < t->T; s++) done &= acc[g]->kind[s * t->N_all + a] == SETTLED_KIND(t);
            if (done) acc[g]->settled[a >> 3] |= (unsigned char)(1u << (a & 7));
        }
    }
}

/* One HC4 pass over block t for G boxes, each accumulated into its acc; out[g] becomes 1
 * when box g's pass is decided (acc), -1 for a complement where f may be undefined on the
 * box. Only the open measurements are evaluated (group_view). */
static void hc4_group(const Tape *t, int G, Acc *const *acc, double *const *pl,
                      double *const *ph, int *out)
{
    Tape o;
    Py_ssize_t M = group_view(t, G, acc, pl, ph, out, &o), e;
    int s, j, g;
    int in_place = o.N == t->N && !o.prow_lo;
    forward(&o, pl[0], ph[0], t->flo, t->fhi, t->dead_f, t->defined);
    if (t->complement)              /* f may be undefined somewhere on the box */
        for (e = 0; e < M; e++)
            if (!t->defined[e] || t->dead_f[e]) out[in_place ? 0 : t->seg[e]] = -1;
    for (s = 0; s < t->T; s++) {
        Tape v;
        Py_ssize_t i, m_all, m = 0;
        unsigned char *okind = in_place ? acc[0]->kind + s * t->N_all + t->k0 : t->kind_open;
        m_all = classify(&o, s, okind, t->idx);
        for (g = 0; g < G; g++) {
            unsigned char *kind = acc[g]->kind + s * t->N_all + t->k0;
            if (out[g]) continue;
            spread_kinds(t, &o, g, okind, kind);
            if (acc_inactive(t, acc[g], s, kind, pl[g], ph[g])) out[g] = 1;
        }
        for (i = 0; i < m_all; i++)           /* the active elements of boxes still in */
            if (!out[in_place ? 0 : t->seg[t->idx[i]]]) t->idx[m++] = t->idx[i];
        if (!m) continue;
        make_view(&o, &v, s, m, t->idx);
        memcpy(t->wlo, v.flo, (size_t)(t->n_nodes * m) * sizeof(double));
        memcpy(t->whi, v.fhi, (size_t)(t->n_nodes * m) * sizeof(double));
        memset(t->dead_w, 0, (size_t)m);
        backward(&v, 0, t->wlo, t->whi, t->dead_w);
        for (i = 0; i < m; ) {                /* each box's run of elements */
            Py_ssize_t i1 = i, e0 = t->idx[i];
            g = in_place ? 0 : (int)t->seg[e0];
            while (i1 < m && (in_place || t->seg[t->idx[i1]] == g)) {
                if (!in_place) t->idx[i1] = t->oidx[t->idx[i1]];   /* its measurement */
                i1++;
            }
            for (j = 0; j < t->n_params; j++) {
                int p = t->param_node[j];
                if (p >= 0) acc_add(t, acc[g], j, s, i1 - i, t->idx + i, t->wlo + p * m + i,
                                    t->whi + p * m + i, t->dead_w + i);
            }
            i = i1;
        }
    }
    settle(t, G, acc, out);
}

/* p_j narrowed per element: c_j + mul_rev(J_j, target - R, p_j - c_j), met with the
 * narrowed bounds w (kept only where the element is valid). As loop_mul_rev: the tame
 * quotient everywhere, then the full rule where it does not apply (mul_rev_redo; those
 * elements' w kept until then). */
VECTOR_CLONES static void mv_narrow(Py_ssize_t M, const double *gl, const double *gh,
                                    const double *rl, const double *rh, const double *jl,
                                    const double *jh, const double *ol, const double *oh,
                                    const double *c, const unsigned char *valid, double *wl,
                                    double *wh)
{
    Py_ssize_t e;
    int straddle = 0;
    ELEMENTWISE for (e = 0; e < M; e++) {
        double zl, zh, sl, sh;
        int redo, keep;
        k_sub(gl[e], gh[e], rl[e], rh[e], &zl, &zh);
        redo = mul_rev_redo(jl[e], jh[e], zl, zh);
        keep = valid[e] & !redo;
        k_mul_rev_tame(jl[e], jh[e], zl, zh, ol[e], oh[e], &sl, &sh);
        k_add(sl, sh, c[e], c[e], &sl, &sh);
        k_intersect(wl[e], wh[e], sl, sh, &sl, &sh);
        wl[e] = pick(keep, sl, wl[e]);
        wh[e] = pick(keep, sh, wh[e]);
        straddle |= redo;
    }
    if (straddle)
        for (e = 0; e < M; e++) {
            double zl, zh, sl, sh;
            k_sub(gl[e], gh[e], rl[e], rh[e], &zl, &zh);
            if (!mul_rev_redo(jl[e], jh[e], zl, zh) || !valid[e]) continue;
            k_mul_rev(jl[e], jh[e], zl, zh, ol[e], oh[e], &sl, &sh);
            k_add(sl, sh, c[e], c[e], &sl, &sh);
            k_intersect(wl[e], wh[e], sl, sh, wl + e, wh + e);
        }
}

/* The mean value narrowing of every parameter for output node o (target q) over the view
 * v's M elements, as hc4.mean_value_revise: with T_i = J_i (p_i - c_i),
 * p_j in c_j + mul_rev(J_j, target - (f(c) + sum_{i != j} T_i), p_j - c_j), the sum taken
 * in the order of i. Row by row over the elements (vectorized), the sum for each j as
 * the prefix f(c) + T_0 + ... + T_{j-1}, kept from one j to the next, plus the T_i after
 * j: the same additions in the same order as element by element. c[g], ol[g], oh[g]: box
 * g's centre and its box minus the centre; cl: the view's centre rows. Scratch: t->mvlo
 * (the offsets and the T rows), t->xlo..yhi (the sums). */
static void mean_value_output(const Tape *t, const Tape *v, int o, int q, const double *cl,
                              double *const *ol, double *const *oh)
{
    Py_ssize_t e, M = v->N;
    int n = t->n_params, i, j;
    const unsigned char *dep = t->dep + (Py_ssize_t)o * n;
    const double *fl = row_lo(v, v->clo, o), *fh = row_hi(v, v->chi, o);
    const double *gl = v->tgt_lo + tgt_row(v, 0, q), *gh = v->tgt_hi + tgt_row(v, 0, q);
    double *offl = t->mvlo, *offh = offl + n * M, *tl = offh + n * M, *th = tl + n * M;
    double *pl = t->ylo, *ph = t->yhi, *rl = t->xlo, *rh = t->xhi;
    for (i = 0; i < n; i++) {
        if (!dep[i]) continue;
        for (e = 0; e < M; e++) {
            offl[i * M + e] = ol[t->seg[e]][i];
            offh[i * M + e] = oh[t->seg[e]][i];
        }
        loop_mul_sided(M, v->dlo + ((Py_ssize_t)o * n + i) * M,     /* T_i = J_i (p_i - c_i) */
                       v->dhi + ((Py_ssize_t)o * n + i) * M, offl + i * M, offh + i * M,
                       tl + i * M, th + i * M);
    }
    memcpy(pl, fl, (size_t)M * sizeof(double));
    memcpy(ph, fh, (size_t)M * sizeof(double));
    for (j = 0; j < n; j++) {
        if (!dep[j]) continue;
        memcpy(rl, pl, (size_t)M * sizeof(double));
        memcpy(rh, ph, (size_t)M * sizeof(double));
        for (i = j + 1; i < n; i++)
            if (dep[i]) loop_add(M, rl, rh, tl + i * M, th + i * M, rl, rh);
        mv_narrow(M, gl, gh, rl, rh, v->dlo + ((Py_ssize_t)o * n + j) * M,
                  v->dhi + ((Py_ssize_t)o * n + j) * M, offl + j * M, offh + j * M,
                  cl + j * M, v->valid, t->wlo + j * M, t->whi + j * M);
        loop_add(M, pl, ph, tl + j * M, th + j * M, pl, ph);
    }
}

/* The mean value contractor (as hc4.mean_value_revise) over block t for G boxes: with
 * f(p) in f(c) + sum_i J_i (p_i - c_i) and f(p) in target, p_j - c_j lies in
 * mul_rev(J_j, target - f(c) - sum_{i != j} J_i (p_i - c_i), p_j - c_j); empty where the
 * natural enclosure F misses the target. c[g], ol[g], oh[g]: box g's centre and its box
 * minus the centre. Runs right after an HC4 pass on the box it narrowed, and reuses its
 * sorting of the constraints: F over the narrower box lies in F over the wider one, so
 * what left the wider box whole leaves this one whole, and what emptied it empties this
 * one; only the active ones are evaluated. out[g] becomes 1 where a pass is decided. */
static void mean_value_group(const Tape *t, int G, Acc *const *acc, double *const *pl,
                             double *const *ph, double *const *c, double *const *ol,
                             double *const *oh, int *out)
{
    Py_ssize_t k, e;
    int n = t->n_params, s, j, g, r, q, rows = t->n_data + t->n_out;
    for (s = 0; s < t->T; s++) {
        Tape v = *t;
        Py_ssize_t M = 0;
        double *ql, *qh, *cl;
        for (g = 0; g < G; g++) {           /* the active elements of each box */
            const unsigned char *kind = acc[g]->kind + s * t->N_all + t->k0;
            t->first[g] = M;
            if (out[g]) continue;
            if (acc_inactive(t, acc[g], s, kind, pl[g], ph[g])) {
                out[g] = 1;
                continue;
            }
            for (k = 0; k < t->N; k++)
                if (kind[k] == ACTIVE) {
                    t->oidx[M] = k;
                    t->seg[M++] = g;
                }
        }
        t->first[G] = M;
        if (!M) continue;
        /* the view: data rows, targets of set s, parameter and centre rows, M elements */
        for (r = 0; r < rows; r++) {
            const double *sl = r < t->n_data ? t->data_lo + (Py_ssize_t)r * t->N
                                             : t->tgt_lo + tgt_row(t, s, r - t->n_data);
            const double *sh = r < t->n_data ? t->data_hi + (Py_ssize_t)r * t->N
                                             : t->tgt_hi + tgt_row(t, s, r - t->n_data);
            for (e = 0; e < M; e++) {
                t->olo[r * M + e] = sl[t->oidx[e]];
                t->ohi[r * M + e] = sh[t->oidx[e]];
            }
        }
        ql = t->olo + (Py_ssize_t)rows * M;
        qh = t->ohi + (Py_ssize_t)rows * M;
        cl = qh + (Py_ssize_t)n * M;        /* the centre rows, after the parameter rows */
        for (j = 0; j < n; j++)
            for (e = 0; e < M; e++) {
                ql[j * M + e] = pl[t->seg[e]][j];
                qh[j * M + e] = ph[t->seg[e]][j];
                cl[j * M + e] = c[t->seg[e]][j];
            }
        v.T = 1;
        v.N = M;
        v.data_lo = t->olo;
        v.data_hi = t->ohi;
        v.tgt_lo = t->olo + (Py_ssize_t)t->n_data * M;
        v.tgt_hi = t->ohi + (Py_ssize_t)t->n_data * M;
        v.prow_lo = ql;
        v.prow_hi = qh;
        forward(&v, NULL, NULL, v.flo, v.fhi, t->dead_w, NULL);
        for (q = 0; q < t->n_out; q++) {    /* F misses a target: nothing is left */
            const double *bl = row_lo(&v, v.flo, t->outs[q]), *bh = row_hi(&v, v.fhi, t->outs[q]);
            const double *gl = v.tgt_lo + tgt_row(&v, 0, q), *gh = v.tgt_hi + tgt_row(&v, 0, q);
            for (e = 0; e < M; e++) t->dead_w[e] |= bl[e] > gh[e] || bh[e] < gl[e];
        }
        derivatives(&v);
        v.prow_lo = v.prow_hi = cl;       /* f at the centres */
        forward(&v, NULL, NULL, v.clo, v.chi, NULL, NULL);
        /* narrowed bounds of each parameter per element: rows of wlo/whi */
        for (j = 0; j < n; j++)
            for (e = 0; e < M; e++) {
                t->wlo[j * M + e] = ql[j * M + e];
                t->whi[j * M + e] = qh[j * M + e];
            }
        for (q = 0; q < t->n_out; q++)      /* each output in turn (as hc4.mean_value_revise) */
            mean_value_output(t, &v, t->outs[q], q, cl, ol, oh);
        for (g = 0; g < G; g++) {
            Py_ssize_t e0 = t->first[g], m = t->first[g + 1] - e0;
            if (!m) continue;
            for (j = 0; j < n; j++)
                if (t->param_node[j] >= 0)
                    acc_add(t, acc[g], j, s, m, t->oidx + e0, t->wlo + j * M + e0,
                            t->whi + j * M + e0, t->dead_w + e0);
        }
    }
}

/* ---- one box over its blocks, by a crew of tapes ----------------------------------------
 *
 * A pass goes through the blocks of measurements in order, each block accumulated into the
 * pass's Acc, and stops at the first block that decides it. A crew of n tapes (the same
 * model, each with its own scratch; t[0] the caller's) shares the blocks of one box: member
 * i takes a contiguous run of them, in its own thread, with its own Acc, and stops at the
 * first block that decides its run; the runs are then combined in order, up to the first
 * one that stopped (the blocks after it are the ones the serial pass would not have
 * reached). The combination is exact (max, min, and the relaxed intersection's
 * per-constraint bounds copied), so the box is the same for every crew size, one
 * included. */
typedef struct {
    Tape *t[MAX_THREADS];
    int n;
} Crew;

/* Runs fn on items[0..n) (each `size` bytes): items 1.. in threads of their own, item 0
 * in the calling thread; an item whose thread cannot be started runs in the calling thread
 * afterwards. */
static void run_threads(void *(*fn)(void *), void *items, size_t size, int n)
{
    char *p = items;
    int i;
#ifndef _WIN32
    pthread_t tid[MAX_THREADS];
    int started[MAX_THREADS] = {0};
    for (i = 1; i < n; i++) started[i] = !pthread_create(&tid[i], NULL, fn, p + i * size);
    if (n > 0) fn(p);
    for (i = 1; i < n; i++) {
        if (started[i]) pthread_join(tid[i], NULL);
        else fn(p + i * size);
    }
#else
    for (i = 0; i < n; i++) fn(p + i * size);
#endif
}

typedef struct {
    const Tape *t;
    Acc acc;
    double mem[128];
    double *pl, *ph, *c, *ol, *oh;           /* the box; the mean value pass's centre */
    Py_ssize_t b0, b1;                       /* its blocks */
    int mean_value, outcome;
} Leg;

static void *run_leg(void *arg)
{
    Leg *g = arg;
    const Tape *t = g->t;
    Py_ssize_t blk;
    Acc *acc = &g->acc;
    acc_start(t, acc, g->pl, g->ph);
    g->outcome = 0;
    for (blk = g->b0; blk < g->b1 && !g->outcome; blk++) {
        Py_ssize_t k0 = blk * t->block;
        Tape b;
        block_view(t, &b, k0, t->N - k0 < t->block ? t->N - k0 : t->block);
        if (g->mean_value)
            mean_value_group(&b, 1, &acc, &g->pl, &g->ph, &g->c, &g->ol, &g->oh, &g->outcome);
        else
            hc4_group(&b, 1, &acc, &g->pl, &g->ph, &g->outcome);
    }
    return NULL;
}

/* Leg g's accumulator into acc (t: the crew's first tape); its relaxed bounds are those
 * of measurements [first, end) of its blocks. */
static void merge_leg(const Tape *t, Acc *acc, const Leg *g)
{
    int j, s, all = combine_mode(t) == ALL_OF, any = combine_mode(t) == ANY_OF;
    acc->decided |= g->acc.decided;
    for (j = 0; j < t->n_params; j++) {
        if (all) {
            acc->lo[j] = max2(acc->lo[j], g->acc.lo[j]);
            acc->hi[j] = min2(acc->hi[j], g->acc.hi[j]);
        } else if (any) {
            acc->lo[j] = min2(acc->lo[j], g->acc.lo[j]);
            acc->hi[j] = max2(acc->hi[j], g->acc.hi[j]);
        } else if (g->acc.rlo != acc->rlo) {
            Py_ssize_t first = g->b0 * t->block, end = g->b1 * t->block;
            if (end > t->N) end = t->N;
            for (s = 0; s < t->T; s++) {
                Py_ssize_t at = j * t->K_all + s * t->N_all + first;
                memcpy(acc->rlo + at, g->acc.rlo + at, (size_t)(end - first) * sizeof(double));
                memcpy(acc->rhi + at, g->acc.rhi + at, (size_t)(end - first) * sizeof(double));
            }
        }
    }
}

/* One pass of one box over all blocks by the crew, combined into acc: the outcome of the
 * first block that decided it (1 decided, -1 a complement where f may be undefined), else
 * 0. The first member works on the box's own kinds and relaxed bounds (acc's), the others
 * on their tape's first slot. */
static int run_blocks(Crew *crew, int mean_value, Acc *acc, double *pl, double *ph, double *c,
                      double *ol, double *oh)
{
    const Tape *t = crew->t[0];
    Py_ssize_t nb = (t->N + t->block - 1) / t->block;
    int n = crew->n < nb ? crew->n : (int)nb, i, outcome = 0;
    Leg g[MAX_THREADS];
    for (i = 0; i < n; i++) {
        const Tape *ti = crew->t[i];
        g[i].t = ti;
        g[i].acc = *acc;
        g[i].acc.lo = g[i].mem;
        g[i].acc.hi = g[i].mem + 64;
        if (i) {
            g[i].acc.kind = ti->kind;
            g[i].acc.rlo = ti->rlo;
            g[i].acc.rhi = ti->rhi;
        }
        g[i].pl = pl;
        g[i].ph = ph;
        g[i].c = c;
        g[i].ol = ol;
        g[i].oh = oh;
        g[i].b0 = nb * i / n;
        g[i].b1 = nb * (i + 1) / n;
        g[i].mean_value = mean_value;
    }
    run_threads(run_leg, g, sizeof(Leg), n);
    acc_start(t, acc, pl, ph);
    for (i = 0; i < n && !outcome; i++) {
        merge_leg(t, acc, &g[i]);
        outcome = g[i].outcome;
    }
    return outcome;
}

/* ---- contracting a group of boxes to their fixpoints -------------------------------- */

/* What a box of a group carries through its sweeps */
typedef struct {
    Acc acc;
    double lo[64], hi[64], old_w[64], c[64], ol[64], oh[64];
    double *pl, *ph;
    int live, sweep, out, dead;
} Slot;

_Static_assert(sizeof(Slot) <= 3200, "tape.py's SLOT_BYTES bounds a Slot");

/* One pass (HC4, or mean value) of the boxes listed in slots; out set in each. A single
 * box goes over its blocks by the crew; several (one block: see setup) together. */
static void group_pass(Crew *crew, int mean_value, Slot *const *slots, int G)
{
    const Tape *t = crew->t[0];
    Acc *acc[GROUP_MAX];
    double *pl[GROUP_MAX], *ph[GROUP_MAX], *c[GROUP_MAX], *ol[GROUP_MAX], *oh[GROUP_MAX];
    int out[GROUP_MAX], g;
    if (G == 1) {
        Slot *b = slots[0];
        b->out = run_blocks(crew, mean_value, &b->acc, b->pl, b->ph, b->c, b->ol, b->oh);
        return;
    }
    for (g = 0; g < G; g++) {
        Slot *b = slots[g];
        acc_start(t, &b->acc, b->pl, b->ph);
        acc[g] = &b->acc;
        pl[g] = b->pl;
        ph[g] = b->ph;
        c[g] = b->c;
        ol[g] = b->ol;
        oh[g] = b->oh;
        out[g] = 0;
    }
    if (mean_value) mean_value_group(t, G, acc, pl, ph, c, ol, oh, out);
    else hc4_group(t, G, acc, pl, ph, out);
    for (g = 0; g < G; g++) slots[g]->out = out[g];
}

/* The centre of a box (as IntervalArray.mid: in the box) and the box minus it */
static void centre_of(int n, const double *pl, const double *ph, double *c, double *ol,
                      double *oh)
{
    int j;
    for (j = 0; j < n; j++) {
        double m = (pl[j] + ph[j]) * 0.5;
        m = isfinite(m) ? m : pl[j] * 0.5 + ph[j] * 0.5;
        if (pl[j] == -INFINITY) m = ph[j] == INFINITY ? 0.0 : -MAXF;
        else if (ph[j] == INFINITY) m = MAXF;
        c[j] = isfinite(m) ? m : 0.0;
        k_sub(pl[j], ph[j], c[j], c[j], ol + j, oh + j);
    }
}

static void centre(const Tape *t, Slot *b)
{
    centre_of(t->n_params, b->pl, b->ph, b->c, b->ol, b->oh);
}

/* G boxes (pl[g], ph[g], settled bits st[g] or NULL) each to a fixpoint of the sweeps (as
 * paving/constraints.Constraints.contract, one row each): per box, per sweep, an HC4 pass, then a
 * mean value pass where the box is no wider than mv_width; the boxes still sweeping go
 * through each pass together. */
static void contract_group(Crew *crew, int G, double *const *pl, double *const *ph,
                           unsigned char *const *st)
{
    Tape *t = crew->t[0];
    Slot *slot = t->slots, *live[GROUP_MAX], *mv[GROUP_MAX];
    int n = t->n_params, g, j, L, V;
    for (g = 0; g < G; g++) {
        Slot *b = slot + g;
        b->pl = pl[g];
        b->ph = ph[g];
        b->acc.lo = b->lo;
        b->acc.hi = b->hi;
        b->acc.kind = t->kind + (Py_ssize_t)g * t->K_all;
        b->acc.rlo = t->rlo ? t->rlo + (Py_ssize_t)g * n * t->K_all : NULL;
        b->acc.rhi = t->rhi ? t->rhi + (Py_ssize_t)g * n * t->K_all : NULL;
        b->acc.settled = st[g];
        b->live = t->sweeps > 0;         /* no sweep: the box as it is (as the numpy path) */
        b->sweep = 0;
    }
    for (;;) {
        for (L = 0, g = 0; g < G; g++)
            if (slot[g].live) live[L++] = slot + g;
        if (!L) break;
        for (g = 0; g < L; g++) {
            Slot *b = live[g];
            for (j = 0; j < n; j++) b->old_w[j] = b->ph[j] - b->pl[j];
            b->acc.classified = 0;
        }
        group_pass(crew, 0, live, L);
        for (V = 0, g = 0; g < L; g++) {
            Slot *b = live[g];
            int narrow = 1;
            if (b->out < 0) b->dead = 0;                /* left as it is */
            else {
                b->acc.classified = b->out == 0;
                b->dead = acc_finish(t, &b->acc, b->pl, b->ph);
            }
            for (j = 0; j < n; j++) narrow &= (b->ph[j] - b->pl[j]) <= t->mv_width[j];
            if (!b->dead && narrow && b->acc.classified) {
                centre(t, b);
                mv[V++] = b;
            }
        }
        if (V) {
            group_pass(crew, 1, mv, V);
            for (g = 0; g < V; g++) mv[g]->dead = acc_finish(t, &mv[g]->acc, mv[g]->pl, mv[g]->ph);
        }
        for (g = 0; g < L; g++) {
            Slot *b = live[g];
            double shrink = 0.0;
            if (b->dead) {
                for (j = 0; j < n; j++) {
                    b->pl[j] = INFINITY;
                    b->ph[j] = -INFINITY;
                }
                b->live = 0;
                continue;
            }
            for (j = 0; j < n; j++) {
                double s = b->old_w[j] > 0 ? 1.0 - (b->ph[j] - b->pl[j]) / b->old_w[j] : 0.0;
                if (s > shrink) shrink = s;
            }
            b->live = shrink >= t->ratio && ++b->sweep < t->sweeps;
        }
    }
}

#endif
