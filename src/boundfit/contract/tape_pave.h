/* The SIVIA loop over the tape (the C twin of the loop of paving/sivia.py:sivia, step for
 * step, with the same boxes in the same order): a FIFO frontier of boxes, taken a chunk at
 * a time; each chunk separated (contracted against the constraints, what is cut away is
 * outside; what is left, against the complement, what is cut away is inside), the boxes no
 * wider than eps halved once more and separated to a fixpoint (boundary), the others
 * bisected back into the frontier; budgets checked before every step. Python keeps the
 * set-up and the results. The loop can start from many boxes and stop early (a work budget,
 * `Stop`), handing back what is left of its frontier: the tasks of the distributed paving
 * (paving/distributed.py); every box's boxes depend on that box alone, so the union of
 * the tasks' boxes is the serial run's. */
#ifndef BOUNDFIT_TAPE_PAVE_H
#define BOUNDFIT_TAPE_PAVE_H

#include <time.h>

/* A growable list of boxes: lo, hi (n doubles each) and each side's settled bits
 * (bf, bc bytes a box); `head`: the first box still in a FIFO. Allocated with
 * PyMem_RawRealloc (thread-safe, and seen by tracemalloc, which measures the memory model
 * in tests/test_feasible.py). */
typedef struct {
    double *lo, *hi;
    unsigned char *sf, *sc;
    Py_ssize_t len, cap, head;
    int n, bf, bc;
} Boxes;

static int boxes_reserve(Boxes *b, Py_ssize_t extra)
{
    Py_ssize_t cap = b->cap, need = b->len + extra;
    void *p;
    if (b->head && b->head * 2 >= b->len) {           /* a FIFO: drop what was taken */
        Py_ssize_t k = b->len - b->head;
        memmove(b->lo, b->lo + b->head * b->n, (size_t)(k * b->n) * sizeof(double));
        memmove(b->hi, b->hi + b->head * b->n, (size_t)(k * b->n) * sizeof(double));
        if (b->bf) memmove(b->sf, b->sf + b->head * b->bf, (size_t)(k * b->bf));
        if (b->bc) memmove(b->sc, b->sc + b->head * b->bc, (size_t)(k * b->bc));
        b->len = k;
        b->head = 0;
        need = k + extra;
    }
    if (need <= cap) return 0;
    while (cap < need) cap = cap ? cap * 2 : 64;
    if (!(p = PyMem_RawRealloc(b->lo, (size_t)(cap * b->n) * sizeof(double)))) return -1;
    b->lo = p;
    if (!(p = PyMem_RawRealloc(b->hi, (size_t)(cap * b->n) * sizeof(double)))) return -1;
    b->hi = p;
    if (!(p = PyMem_RawRealloc(b->sf, (size_t)(cap * b->bf) + 1))) return -1;
    b->sf = p;
    if (!(p = PyMem_RawRealloc(b->sc, (size_t)(cap * b->bc) + 1))) return -1;
    b->sc = p;
    b->cap = cap;
    return 0;
}

static void boxes_free(Boxes *b)
{
    PyMem_RawFree(b->lo);
    PyMem_RawFree(b->hi);
    PyMem_RawFree(b->sf);
    PyMem_RawFree(b->sc);
}

/* Appends box i of src (lo and hi rows given, bits from src's row i; src NULL: no bits) */
static void boxes_put(Boxes *b, const double *lo, const double *hi, const Boxes *src,
                      Py_ssize_t i)
{
    Py_ssize_t at = b->len++;
    memcpy(b->lo + at * b->n, lo, (size_t)b->n * sizeof(double));
    memcpy(b->hi + at * b->n, hi, (size_t)b->n * sizeof(double));
    if (b->bf) {
        if (src) memcpy(b->sf + at * b->bf, src->sf + i * b->bf, (size_t)b->bf);
        else memset(b->sf + at * b->bf, 0, (size_t)b->bf);
    }
    if (b->bc) {
        if (src) memcpy(b->sc + at * b->bc, src->sc + i * b->bc, (size_t)b->bc);
        else memset(b->sc + at * b->bc, 0, (size_t)b->bc);
    }
}

/* Appends box i of src, whole */
static void boxes_copy(Boxes *b, const Boxes *src, Py_ssize_t i)
{
    boxes_put(b, src->lo + i * src->n, src->hi + i * src->n, src, i);
}

/* Box i of b moved to row m (m <= i), its bits with it */
static void boxes_move(Boxes *b, Py_ssize_t m, Py_ssize_t i)
{
    if (m == i) return;
    memcpy(b->lo + m * b->n, b->lo + i * b->n, (size_t)b->n * sizeof(double));
    memcpy(b->hi + m * b->n, b->hi + i * b->n, (size_t)b->n * sizeof(double));
    if (b->bf) memcpy(b->sf + m * b->bf, b->sf + i * b->bf, (size_t)b->bf);
    if (b->bc) memcpy(b->sc + m * b->bc, b->sc + i * b->bc, (size_t)b->bc);
}

static int empty_row(const double *lo, const double *hi, int n)
{
    int j;
    for (j = 0; j < n; j++)
        if (lo[j] > hi[j]) return 1;
    return 0;
}

/* The paving's state */
typedef struct {
    Side *feasible, *complement;
    int n, sweeps;
    double ratio;
    const double *eps, *scale;
    Boxes frontier, inner, boundary, batch, work, halves, stuck;
    double *in_lo, *in_hi;          /* a batch contracted against the complement */
    Py_ssize_t in_cap;
} Pave;

/* The dimension to halve and its midpoint (as bisection.split_axis): the widest relative to
 * the initial box among the dimensions wider than eps whose midpoint is a double strictly
 * inside; -1 where there is none. eps NULL: 0 in every dimension. */
static int split_axis(const Pave *pv, const double *lo, const double *hi, const double *eps,
                      double *mid)
{
    int j, axis = -1;
    double best = -1.0;
    for (j = 0; j < pv->n; j++) {
        double w = hi[j] - lo[j], m = 0.5 * lo[j] + 0.5 * hi[j];
        int ok = w > (eps ? eps[j] : 0.0) && lo[j] < m && m < hi[j];
        double score = ok ? w / pv->scale[j] : -1.0;
        if (score > best) {
            best = score;
            axis = ok ? j : axis;
            *mid = m;
        }
    }
    return best >= 0 ? axis : -1;
}

/* Halves of the boxes of src (as bisection.bisect: every left half, then every right half,
 * each with its box's bits) into halves, and the boxes that cannot be halved into stuck */
static int bisect(Pave *pv, const Boxes *src, const double *eps, Boxes *halves, Boxes *stuck)
{
    Py_ssize_t i;
    int side, n = pv->n;
    if (boxes_reserve(halves, 2 * src->len) || boxes_reserve(stuck, src->len)) return -1;
    for (i = 0; i < src->len; i++) {
        double mid = 0.0;
        if (split_axis(pv, src->lo + i * n, src->hi + i * n, eps, &mid) < 0) boxes_copy(stuck, src, i);
    }
    for (side = 0; side < 2; side++)
        for (i = 0; i < src->len; i++) {
            double mid = 0.0, row[64];
            const double *lo = src->lo + i * n, *hi = src->hi + i * n;
            int axis = split_axis(pv, lo, hi, eps, &mid);
            if (axis < 0) continue;
            memcpy(row, side ? lo : hi, (size_t)n * sizeof(double));
            row[axis] = mid;
            boxes_put(halves, side ? row : lo, side ? hi : row, src, i);
        }
    return 0;
}

/* out minus in, for box i (out: b's row; in: (il, ih), inside it, nonempty), slabs of
 * dimension j (as sivia._difference: the slab below, then the one above) appended to
 * inner; cur: the box narrowed to in in the dimensions before j */
static void slab(Boxes *inner, const double *il, const double *ih, double *cl, double *ch,
                 int j, int above)
{
    double lo[64], hi[64];
    int n = inner->n;
    memcpy(lo, cl, (size_t)n * sizeof(double));
    memcpy(hi, ch, (size_t)n * sizeof(double));
    if (above) lo[j] = ih[j];
    else hi[j] = il[j];
    boxes_put(inner, lo, hi, NULL, 0);
}

/* Separates the boxes of b (as sivia._separate): the pieces proved inside go to inner (in
 * the order of sivia._difference), b keeps the undecided boxes with their bits. */
static void set_sweeps(Side *sd, int sweeps, double ratio)
{
    int i;
    for (i = 0; i < sd->threads; i++) {
        sd->w[i].t.sweeps = sweeps;
        sd->w[i].t.ratio = ratio;
    }
}

static int separate(Pave *pv, Boxes *b, int sweeps, double ratio)
{
    Py_ssize_t i, k, m, B = b->len;
    int n = pv->n, j, side;
    set_sweeps(pv->feasible, sweeps, ratio);
    set_sweeps(pv->complement, sweeps, ratio);
    Py_BEGIN_ALLOW_THREADS
    side_contract(pv->feasible, b->lo, b->hi, b->bf ? b->sf : NULL, B);
    Py_END_ALLOW_THREADS
    for (m = 0, i = 0; i < B; i++)          /* what is cut away is outside */
        if (!empty_row(b->lo + i * n, b->hi + i * n, n)) boxes_move(b, m++, i);
    b->len = B = m;
    if (B > pv->in_cap) {
        double *p = PyMem_RawRealloc(pv->in_lo, (size_t)(B * n) * sizeof(double)), *q;
        if (!p) return -1;
        pv->in_lo = p;
        if (!(q = PyMem_RawRealloc(pv->in_hi, (size_t)(B * n) * sizeof(double)))) return -1;
        pv->in_hi = q;
        pv->in_cap = B;
    }
    memcpy(pv->in_lo, b->lo, (size_t)(B * n) * sizeof(double));
    memcpy(pv->in_hi, b->hi, (size_t)(B * n) * sizeof(double));
    Py_BEGIN_ALLOW_THREADS
    side_contract(pv->complement, pv->in_lo, pv->in_hi, b->bc ? b->sc : NULL, B);
    Py_END_ALLOW_THREADS
    /* what is cut away is inside: the boxes whose complement is empty, whole, then the
       slabs of the others, dimension by dimension, below then above */
    if (boxes_reserve(&pv->inner, B * (2 * n + 1))) return -1;
    for (i = 0; i < B; i++)
        if (empty_row(pv->in_lo + i * n, pv->in_hi + i * n, n)) boxes_put(&pv->inner, b->lo + i * n, b->hi + i * n, NULL, 0);
    for (j = 0; j < n; j++)
        for (side = 0; side < 2; side++)
            for (i = 0; i < B; i++) {
                double cl[64], ch[64];
                const double *il = pv->in_lo + i * n, *ih = pv->in_hi + i * n;
                const double *ol = b->lo + i * n, *oh = b->hi + i * n;
                if (empty_row(il, ih, n)) continue;
                for (k = 0; k < n; k++) {   /* the box narrowed in the dimensions before j */
                    cl[k] = k < j ? il[k] : ol[k];
                    ch[k] = k < j ? ih[k] : oh[k];
                }
                if (side ? ih[j] < ch[j] : il[j] > cl[j]) slab(&pv->inner, il, ih, cl, ch, j, side);
            }
    for (m = 0, i = 0; i < B; i++)          /* the undecided boxes, with their bits */
        if (!empty_row(pv->in_lo + i * n, pv->in_hi + i * n, n)) {
            memcpy(b->lo + m * n, pv->in_lo + i * n, (size_t)n * sizeof(double));
            memcpy(b->hi + m * n, pv->in_hi + i * n, (size_t)n * sizeof(double));
            if (b->bf && m != i) memcpy(b->sf + m * b->bf, b->sf + i * b->bf, (size_t)b->bf);
            if (b->bc && m != i) memcpy(b->sc + m * b->bc, b->sc + i * b->bc, (size_t)b->bc);
            m++;
        }
    b->len = m;
    return 0;
}

static int no_wider(const double *lo, const double *hi, const double *w, double factor, int n)
{
    int j;
    for (j = 0; j < n; j++)
        if (hi[j] - lo[j] > w[j] * factor) return 0;
    return 1;
}

/* Budgets (as sivia._Budget.exceeded): 1 max_boxes, 2 max_memory, else 0 */
typedef struct {
    double max_boxes, max_memory, bytes_per_box, step_bytes;
} Budget;

static int exceeded(const Budget *bg, Py_ssize_t kept, Py_ssize_t pending)
{
    double held = (double)(kept + pending);
    if (held > bg->max_boxes) return 1;
    if (held * bg->bytes_per_box + bg->step_bytes > bg->max_memory) return 2;
    return 0;
}

/* One step on the boxes in pv->batch (as the body of sivia's loop). */
static int pave_step(Pave *pv, Py_ssize_t *pending, Py_ssize_t *unsplittable)
{
    Boxes *b = &pv->batch, *w = &pv->work;
    Py_ssize_t i;
    int n = pv->n;
    double half[64];
    if (separate(pv, b, pv->sweeps, pv->ratio)) return -1;
    for (i = 0; i < n; i++) half[i] = pv->eps[i] / 2;
    /* last chance for the boxes no wider than eps: halve once more (unless no wider than
       eps / 2), contract both halves to a fixpoint; what is left is boundary */
    w->len = pv->halves.len = pv->stuck.len = 0;
    if (boxes_reserve(w, b->len)) return -1;
    for (i = 0; i < b->len; i++)
        if (no_wider(b->lo + i * n, b->hi + i * n, pv->eps, 1.0, n) &&
            !no_wider(b->lo + i * n, b->hi + i * n, half, 1.0, n)) boxes_copy(w, b, i);
    if (bisect(pv, w, NULL, &pv->halves, &pv->stuck)) return -1;
    w->len = 0;
    if (boxes_reserve(w, b->len + pv->halves.len)) return -1;
    for (i = 0; i < b->len; i++)
        if (no_wider(b->lo + i * n, b->hi + i * n, pv->eps, 1.0, n) &&
            no_wider(b->lo + i * n, b->hi + i * n, half, 1.0, n)) boxes_copy(w, b, i);
    for (i = 0; i < pv->stuck.len; i++) boxes_copy(w, &pv->stuck, i);
    for (i = 0; i < pv->halves.len; i++) boxes_copy(w, &pv->halves, i);
    if (w->len) {
        if (separate(pv, w, 2 * pv->sweeps, pv->ratio / 10)) return -1;
        if (boxes_reserve(&pv->boundary, w->len)) return -1;
        for (i = 0; i < w->len; i++) boxes_copy(&pv->boundary, w, i);
    }
    /* the others are bisected into the frontier; those that cannot be are boundary */
    w->len = pv->halves.len = pv->stuck.len = 0;
    for (i = 0; i < b->len; i++)
        if (!no_wider(b->lo + i * n, b->hi + i * n, pv->eps, 1.0, n)) boxes_copy(w, b, i);
    if (w->len) {
        if (bisect(pv, w, pv->eps, &pv->halves, &pv->stuck)) return -1;
        if (boxes_reserve(&pv->frontier, pv->halves.len) ||
            boxes_reserve(&pv->boundary, pv->stuck.len)) return -1;
        for (i = 0; i < pv->halves.len; i++) boxes_copy(&pv->frontier, &pv->halves, i);
        for (i = 0; i < pv->stuck.len; i++) boxes_copy(&pv->boundary, &pv->stuck, i);
        *pending += pv->halves.len;
        *unsplittable += pv->stuck.len;
    }
    return 0;
}

/* A work budget: the loop stops before a step once it has processed max_boxes boxes or
 * run max_seconds (0: no limit), after one step at least, leaving the rest of the frontier
 * in pv->frontier (stopped set to 1). */
typedef struct {
    double max_boxes, max_seconds;
    int stopped;
} Stop;

static double seconds_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int stop_now(Stop *st, Py_ssize_t processed, double start)
{
    if (!processed) return 0;
    if (st->max_boxes > 0 && (double)processed >= st->max_boxes) st->stopped = 1;
    if (st->max_seconds > 0 && seconds_now() - start >= st->max_seconds) st->stopped = 1;
    return st->stopped;
}

/* The loop: returns 0, or -1 with a Python exception set (memory, a signal, the
 * callback's). limit: the budget that stopped it (0: none). */
static int pave_loop(Pave *pv, const Budget *bg, Py_ssize_t chunk, PyObject *callback,
                     Py_ssize_t *steps, Py_ssize_t *processed, Py_ssize_t *unsplittable,
                     int *limit, Stop *st)
{
    Py_ssize_t pending = pv->frontier.len - pv->frontier.head, i;
    double start = seconds_now();
    while (pending) {
        Py_ssize_t k;
        if (stop_now(st, *processed, start)) return 0;
        *limit = exceeded(bg, pv->inner.len + pv->boundary.len, pending);
        if (*limit) {                   /* the frontier becomes boundary */
            if (boxes_reserve(&pv->boundary, pending)) return PyErr_NoMemory(), -1;
            for (i = pv->frontier.head; i < pv->frontier.len; i++) boxes_copy(&pv->boundary, &pv->frontier, i);
            pv->frontier.head = pv->frontier.len;
            return 0;
        }
        k = pending < chunk ? pending : chunk;
        pv->batch.len = 0;
        if (boxes_reserve(&pv->batch, k)) return PyErr_NoMemory(), -1;
        for (i = 0; i < k; i++) boxes_copy(&pv->batch, &pv->frontier, pv->frontier.head + i);
        pv->frontier.head += k;
        pending -= k;
        *processed += k;
        ++*steps;
        if (pave_step(pv, &pending, unsplittable)) return PyErr_NoMemory(), -1;
        if (PyErr_CheckSignals()) return -1;
        if (callback != Py_None) {
            PyObject *r = PyObject_CallFunction(callback, "nnnnn", *steps, pv->inner.len,
                                                pv->boundary.len, pending, *processed);
            if (!r) return -1;
            Py_DECREF(r);
        }
    }
    return 0;
}

/* ---- the hull refinement (as paving/hull_refinement.py, step for step) ---------------- */

/* Bound b of box i as a minimum: its low in dimension b, or minus its high in b - n */
static inline double end_of(const Boxes *x, Py_ssize_t i, int b)
{
    int n = x->n;
    return b < n ? x->lo[i * n + b] : -x->hi[i * n + b - n];
}

/* Whether box i of x comes before box k in the canonical order (lexicographic on the lows,
 * then the highs): the hull refinement's tie-break, so that its result depends on the set
 * of boxes it is given and not on their order (a distributed paving gathers them in any
 * order). */
static int box_before(const Boxes *x, Py_ssize_t i, Py_ssize_t k)
{
    int j, n = x->n;
    for (j = 0; j < 2 * n; j++) {
        double a = j < n ? x->lo[i * n + j] : x->hi[i * n + j - n];
        double b = j < n ? x->lo[k * n + j] : x->hi[k * n + j - n];
        if (a != b) return a < b;
    }
    return 0;
}

/* The pool of boxes near the bounds (see hull_refinement._hull_pool): the boxes of src within
 * margin (the widest box's width) of some bound of their hull go to pool, the others to
 * rest (both in order); start: those bounds. */
static int hull_pool(const Boxes *src, Boxes *pool, Boxes *rest, double *start, double *margin)
{
    Py_ssize_t i;
    int b, j, n = src->n;
    *margin = 0.0;
    for (b = 0; b < 2 * n; b++) start[b] = INFINITY;
    for (i = 0; i < src->len; i++) {
        for (b = 0; b < 2 * n; b++) start[b] = min2(start[b], end_of(src, i, b));
        for (j = 0; j < n; j++) *margin = max2(*margin, src->hi[i * n + j] - src->lo[i * n + j]);
    }
    pool->len = rest->len = 0;
    if (boxes_reserve(pool, src->len) || boxes_reserve(rest, src->len)) return -1;
    for (i = 0; i < src->len; i++) {
        int near = 0;
        for (b = 0; b < 2 * n; b++) near |= end_of(src, i, b) <= start[b] + *margin;
        boxes_copy(near ? pool : rest, src, i);
    }
    return 0;
}

/* Refines the boundary boxes that carry a bound of the hull, to boxes no wider than tiny
 * (at most `rounds` rounds, no round started once `budget` boxes have been separated, and no
 * more boxes than max_boxes in all), contracting the
 * halves against the constraints only; the boundary is replaced by the refined boxes.
 * The halves inherit their box's settled bits (the numpy path has none: the boxes are the
 * same). Returns the boxes separated, or -1 without memory. */
static Py_ssize_t sharpen_hull(Pave *pv, const double *tiny, double max_boxes, int rounds,
                               double budget)
{
    Boxes *pool = &pv->work, *rest = &pv->stuck, *left = &pv->halves, *chosen = &pv->batch;
    Py_ssize_t separated = 0, i;
    int n = pv->n, b, j, round, have_reach = pv->inner.len > 0;
    double start[128], margin, reach[128], best[128];
    unsigned char settled[128] = {0};
    Py_ssize_t pick[128];
    for (b = 0; b < 2 * n; b++) {
        reach[b] = INFINITY;
        for (i = 0; i < pv->inner.len; i++) reach[b] = min2(reach[b], end_of(&pv->inner, i, b));
    }
    if (hull_pool(&pv->boundary, pool, rest, start, &margin)) return -1;
    for (round = 0; round < rounds; round++) {
        Py_ssize_t count = 0;
        int all_settled = 1;
        for (b = 0; b < 2 * n; b++) all_settled &= settled[b];
        if (!pool->len || all_settled || (double)separated >= budget) break;
        for (b = 0; b < 2 * n; b++) best[b] = INFINITY;
        for (i = 0; i < pool->len; i++)
            for (b = 0; b < 2 * n; b++) best[b] = min2(best[b], end_of(pool, i, b));
        for (b = 0; b < 2 * n && rest->len; b++)
            if (best[b] > start[b] + margin) {          /* a bound left the margin */
                pv->boundary.len = 0;
                if (boxes_reserve(&pv->boundary, pool->len + rest->len)) return -1;
                for (i = 0; i < pool->len; i++) boxes_copy(&pv->boundary, pool, i);
                for (i = 0; i < rest->len; i++) boxes_copy(&pv->boundary, rest, i);
                if (hull_pool(&pv->boundary, pool, rest, start, &margin)) return -1;
                for (b = 0; b < 2 * n; b++) best[b] = INFINITY;
                for (i = 0; i < pool->len; i++)
                    for (b = 0; b < 2 * n; b++) best[b] = min2(best[b], end_of(pool, i, b));
                break;
            }
        /* per open bound, the widest box attaining it that is wider than tiny and can be
           halved (of the widest, the first in the canonical order, box_before); a bound
           with none is settled */
        {
            double top[128];
            for (b = 0; b < 2 * n; b++) {
                top[b] = -1.0;
                pick[b] = -1;
            }
            for (i = 0; i < pool->len; i++) {
                const double *lo = pool->lo + i * n, *hi = pool->hi + i * n;
                double width = 0.0, mid;
                int wide = 0, attains = 0;
                for (j = 0; j < n; j++) {
                    width = max2(width, hi[j] - lo[j]);
                    wide |= hi[j] - lo[j] > tiny[j];
                }
                for (b = 0; b < 2 * n; b++) attains |= wide && end_of(pool, i, b) == best[b];
                if (!attains || split_axis(pv, lo, hi, NULL, &mid) < 0) continue;
                for (b = 0; b < 2 * n; b++)
                    if (end_of(pool, i, b) == best[b] &&
                        (width > top[b] || (width == top[b] && box_before(pool, i, pick[b])))) {
                        top[b] = width;
                        pick[b] = i;
                    }
            }
        }
        for (b = 0; b < 2 * n; b++) {
            settled[b] |= pick[b] < 0;
            if (have_reach) settled[b] |= reach[b] <= best[b];
        }
        chosen->len = 0;
        if (boxes_reserve(chosen, 2 * n)) return -1;
        for (i = 0; i < pool->len; i++) {
            int take = 0;
            for (b = 0; b < 2 * n; b++) take |= !settled[b] && pick[b] == i;
            if (take) {
                boxes_copy(chosen, pool, i);         /* with its settled bits */
                count++;
            }
        }
        if (!count || (double)(pv->inner.len + pool->len + rest->len + count) > max_boxes) break;
        left->len = 0;
        pv->frontier.len = pv->frontier.head = 0;      /* (no chosen box is stuck) */
        if (bisect(pv, chosen, NULL, left, &pv->frontier)) return -1;
        separated += left->len;
        set_sweeps(pv->feasible, pv->sweeps, pv->ratio);
        Py_BEGIN_ALLOW_THREADS
        side_contract(pv->feasible, left->lo, left->hi, left->bf ? left->sf : NULL, left->len);
        Py_END_ALLOW_THREADS
        /* the pool without the chosen boxes, then what is left of their halves */
        {
            Py_ssize_t m = 0;
            for (i = 0; i < pool->len; i++) {
                int take = 0;
                for (b = 0; b < 2 * n; b++) take |= !settled[b] && pick[b] == i;
                if (!take) boxes_move(pool, m++, i);
            }
            pool->len = m;
            if (boxes_reserve(pool, left->len)) return -1;
            for (i = 0; i < left->len; i++)
                if (!empty_row(left->lo + i * n, left->hi + i * n, n))
                    boxes_copy(pool, left, i);
        }
    }
    pv->boundary.len = 0;
    if (boxes_reserve(&pv->boundary, pool->len + rest->len)) return -1;
    for (i = 0; i < pool->len; i++) boxes_copy(&pv->boundary, pool, i);
    for (i = 0; i < rest->len; i++) boxes_copy(&pv->boundary, rest, i);
    return separated;
}

/* The preset inner and boundary boxes (buffers v[0..3]: inner lo, hi, boundary lo, hi) into
 * the paving, without settled bits; nothing when preset is None. -1 without memory. */
static int preset_boxes(Pave *pv, const Py_buffer *v, PyObject *preset)
{
    Boxes *to[2] = {&pv->inner, &pv->boundary};
    Py_ssize_t i, k;
    int n = pv->n, s;
    if (preset == Py_None) return 0;
    for (s = 0; s < 2; s++) {
        k = v[2 * s].len / 8 / n;
        if (boxes_reserve(to[s], k)) return -1;
        for (i = 0; i < k; i++)
            boxes_put(to[s], (const double *)v[2 * s].buf + i * n,
                      (const double *)v[2 * s + 1].buf + i * n, NULL, 0);
    }
    return 0;
}

/* The settled bits of the first F boxes of fr from bits[s] (None: left at 0), side s = 0
 * (feasible), 1 (complement); buffers into v[0..1]. -1 with an exception set. */
static int frontier_bits(Boxes *fr, Py_buffer *v, PyObject **bits, Py_ssize_t F)
{
    int s;
    for (s = 0; s < 2; s++) {
        int per = s ? fr->bc : fr->bf;
        unsigned char *to = s ? fr->sc : fr->sf;
        if (bits[s] == Py_None) continue;
        if (get(bits[s], &v[s], 0, "frontier bits", 1, F * per)) return -1;
        if (per) memcpy(to, v[s].buf, (size_t)(F * per));
    }
    return 0;
}

/* The settled bits of b's boxes (from head) as bytes: side 0 feasible, 1 complement */
static PyObject *bits_bytes(const Boxes *b, int side)
{
    int per = side ? b->bc : b->bf;
    const unsigned char *from = side ? b->sc : b->sf;
    return PyBytes_FromStringAndSize((const char *)(from + b->head * per),
                                     (Py_ssize_t)((b->len - b->head) * per));
}

/* The boxes of b as bytes: lo, then hi */
static PyObject *boxes_bytes(const Boxes *b, int hi)
{
    return PyBytes_FromStringAndSize((const char *)((hi ? b->hi : b->lo) + b->head * b->n),
                                     (Py_ssize_t)((b->len - b->head) * b->n * sizeof(double)));
}

/* pave(op, arg0, arg1, live, n_data, data_lo, data_hi, N, mv_width, n_params,
 *      f_target_lo, f_target_hi, f_T, f_required, f_pieces, f_settled,
 *      c_target_lo, c_target_hi, c_T, c_required, c_settled,
 *      box_lo, box_hi, eps, scale, sweeps, ratio, chunk,
 *      max_boxes, max_memory, bytes_per_box, step_bytes, threads, callback,
 *      tiny, hull_max_boxes, hull_rounds, hull_floor, hull_share, hull_prior, preset,
 *      stop_boxes, stop_seconds, bits_f, bits_c
 *      [, block, thread_work])
 * -> (inner_lo, inner_hi, boundary_lo, boundary_hi, steps, processed, unsplittable, limit,
 *     hull_separated, frontier_lo, frontier_hi, stopped, frontier_bits_f, frontier_bits_c):
 * boxes as bytes of n_params doubles per box, bits as bytes of each side's settled bytes
 * per box. box_lo, box_hi: the first frontier, F boxes (F >= 0); bits_f, bits_c: None
 * (no settled bits) or their settled bits (F times the side's bytes, as handed back).
 * f_settled, c_settled: whether each side keeps settled bits. preset: None, or
 * (inner_lo, inner_hi, boundary_lo, boundary_hi) boxes the run starts with. stop_boxes,
 * stop_seconds: the work budget (Stop; 0: none): a loop it stopped hands back its
 * frontier. Unless a budget or the work budget stopped the loop, or hull_rounds is 0, the
 * boundary boxes carrying the hull's bounds are then refined to tiny (sharpen_hull), with a
 * budget of hull_share times the boxes processed (hull_prior before this call, and this
 * call's), or hull_floor boxes if that is more (sivia.hull_budget). */
static PyObject *py_pave(PyObject *self, PyObject *args)
{
    PyObject *o[8], *o_ftl, *o_fth, *o_ctl, *o_cth, *o_bl, *o_bh, *o_eps, *o_scale, *callback;
    PyObject *o_tiny, *o_preset, *o_bits[2], *result = NULL;
    Py_buffer v[23];
    int n_data, f_T, f_req, f_pieces, f_st, c_T, c_req, c_st, threads, ok, limit = 0;
    int hull_rounds;
    Py_ssize_t i;
    double thread_work = THREAD_WORK, hull_max_boxes, hull_floor, hull_share, hull_prior;
    Py_ssize_t chunk, steps = 0, processed = 0, unsplittable = 0, separated = 0, n_boxes = 0;
    Budget bg;
    Stop st = {0.0, 0.0, 0};
    Tape t, tf, tc;
    Pave pv;
    (void)self;
    memset(&t, 0, sizeof t);
    memset(v, 0, sizeof v);
    memset(&pv, 0, sizeof pv);
    t.block = BLOCK;
    if (!PyArg_ParseTuple(args, "OOOOOiOOnOiOOiiiiOOiiiOOOOidnddddiOOdidddOddOO|nd", &o[0], &o[1],
                          &o[2], &o[3], &o[7], &n_data, &o[4], &o[5], &t.N, &o[6], &t.n_params, &o_ftl,
                          &o_fth, &f_T, &f_req, &f_pieces, &f_st, &o_ctl, &o_cth, &c_T, &c_req,
                          &c_st, &o_bl, &o_bh, &o_eps, &o_scale, &t.sweeps, &t.ratio, &chunk,
                          &bg.max_boxes, &bg.max_memory, &bg.bytes_per_box, &bg.step_bytes,
                          &threads, &callback, &o_tiny, &hull_max_boxes, &hull_rounds,
                          &hull_floor, &hull_share, &hull_prior, &o_preset, &st.max_boxes,
                          &st.max_seconds, &o_bits[0], &o_bits[1],
                          &t.block, &thread_work))
        return NULL;
    pv.feasible = calloc(1, sizeof(Side));
    pv.complement = calloc(1, sizeof(Side));
    ok = pv.feasible && pv.complement;
    if (!ok) PyErr_NoMemory();
    if (ok && (threads < 1 || !(thread_work >= 0) || chunk < 1)) {
        PyErr_SetString(PyExc_ValueError, "_tape.pave: bad thread counts or chunk");
        ok = 0;
    }
    ok = ok && !parse_model(&t, v, o, n_data);
    tf = tc = t;
    ok = ok && !parse_side(&tf, v + 8, o_ftl, o_fth, f_T, f_req, f_pieces, 0) &&
         !parse_side(&tc, v + 10, o_ctl, o_cth, c_T, c_req, f_pieces, 1) &&
         !get(o_bl, &v[12], 0, "box_lo", 8, -1) &&
         !get(o_bh, &v[13], 0, "box_hi", 8, v[12].len / 8) &&
         !get(o_eps, &v[14], 0, "eps", 8, t.n_params) &&
         !get(o_scale, &v[15], 0, "scale", 8, t.n_params) &&
         !get(o_tiny, &v[16], 0, "tiny", 8, t.n_params);
    if (ok && (v[12].len / 8) % t.n_params) {
        PyErr_SetString(PyExc_ValueError, "_tape.pave: box_lo is not a whole number of boxes");
        ok = 0;
    }
    if (ok && o_preset != Py_None) {
        if (!PyTuple_Check(o_preset) || PyTuple_GET_SIZE(o_preset) != 4) {
            PyErr_SetString(PyExc_ValueError, "_tape.pave: preset must be None or a 4-tuple");
            ok = 0;
        }
        for (i = 0; ok && i < 4; i++)
            ok = !get(PyTuple_GET_ITEM(o_preset, i), &v[17 + i], 0, "preset", 8, -1) &&
                 (v[17 + i].len / 8) % t.n_params == 0 && v[17 + i].len == v[17 + (i & 2)].len;
        if (!ok && !PyErr_Occurred())
            PyErr_SetString(PyExc_ValueError, "_tape.pave: preset boxes of the wrong size");
    }
    ok = ok && !side_setup(pv.feasible, &tf, threads, thread_work) &&
         !side_setup(pv.complement, &tc, threads, thread_work);
    if (ok) {
        Boxes *lists[] = {&pv.frontier, &pv.inner, &pv.boundary, &pv.batch, &pv.work,
                          &pv.halves, &pv.stuck};
        int bytes = (int)((t.N + 7) / 8);
        for (i = 0; i < 7; i++) {
            lists[i]->n = t.n_params;
            lists[i]->bf = f_st ? bytes : 0;
            lists[i]->bc = c_st ? bytes : 0;
        }
        pv.n = t.n_params;
        pv.sweeps = t.sweeps;
        pv.ratio = t.ratio;
        pv.eps = v[14].buf;
        pv.scale = v[15].buf;
        n_boxes = v[12].len / 8 / t.n_params;
        ok = !boxes_reserve(&pv.frontier, n_boxes) && !preset_boxes(&pv, v + 17, o_preset);
        if (!ok) PyErr_NoMemory();
        for (i = 0; ok && i < n_boxes; i++)
            boxes_put(&pv.frontier, (double *)v[12].buf + i * t.n_params,
                      (double *)v[13].buf + i * t.n_params, NULL, 0);
        ok = ok && !frontier_bits(&pv.frontier, v + 21, o_bits, n_boxes);
    }
    ok = ok && !pave_loop(&pv, &bg, chunk, callback, &steps, &processed, &unsplittable, &limit,
                          &st);
    if (ok && !limit && !st.stopped && hull_rounds > 0 && pv.boundary.len) {
        double budget = max2(hull_floor, hull_share * (hull_prior + (double)processed));
        separated = sharpen_hull(&pv, v[16].buf, hull_max_boxes, hull_rounds, budget);
        if (separated < 0) {
            PyErr_NoMemory();
            ok = 0;
        }
    }
    if (ok)
        result = Py_BuildValue("(NNNNnnninNNiNN)", boxes_bytes(&pv.inner, 0), boxes_bytes(&pv.inner, 1),
                               boxes_bytes(&pv.boundary, 0), boxes_bytes(&pv.boundary, 1), steps,
                               processed, unsplittable, limit, separated,
                               boxes_bytes(&pv.frontier, 0), boxes_bytes(&pv.frontier, 1),
                               st.stopped, bits_bytes(&pv.frontier, 0),
                               bits_bytes(&pv.frontier, 1));
    if (pv.feasible) side_teardown(pv.feasible);
    if (pv.complement) side_teardown(pv.complement);
    free(pv.feasible);
    free(pv.complement);
    boxes_free(&pv.frontier);
    boxes_free(&pv.inner);
    boxes_free(&pv.boundary);
    boxes_free(&pv.batch);
    boxes_free(&pv.work);
    boxes_free(&pv.halves);
    boxes_free(&pv.stuck);
    PyMem_RawFree(pv.in_lo);
    PyMem_RawFree(pv.in_hi);
    release(v, 23);
    return result;
}

#endif
