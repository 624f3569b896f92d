/* The forward-backward (HC4) and mean value contractors in C, over a compiled model: the
 * Python glue, and the threads.
 *
 * The same algorithms as hc4.py and sivia._Constraints.contract, step for step, with the
 * same scalar kernels as the numpy path (../interval/kernels.h), so both give the same
 * boxes (tests/test_tape.py compares them bit for bit). What changes is where the loops
 * are: one call contracts a whole batch of boxes, each box against all its constraints,
 * with every operation a vectorized loop over a row of elements, and no Python between the
 * operations.
 *
 * The model is a tape (tape.h): nodes in topological order, each an operation on earlier
 * nodes, a parameter, or a data row (N values: a measured input, a box-independent
 * sub-expression such as cos(theta_k), a constant). Nodes that depend on a parameter or on
 * an interval input are "live": they are evaluated per box and narrowed backwards. The
 * constraints are f(t_k, p) in target_{s,k} for T target sets s and N measurements k
 * (K = T N of them); a point must satisfy at least `required` of them (required = K: all;
 * 1: any, the complement of a feasible set; in between: the q-relaxed intersection), or of
 * their groups of `pieces` consecutive measurements (the pieces of a split interval input:
 * a group holds where one of its pieces does); a complement's T sets are the ways one row
 * fails, so there `required` counts rows. A vector model has several output nodes: a
 * target set then bounds each of them, and a row meets it where every output does.
 *
 * Files: tape_loops.h (element kernels and their loops; sin cos exp log in trig.h),
 * tape_eval.h (forward, backward, derivatives over a row), tape_contract.h (the passes,
 * settled measurements, groups of boxes, crews of threads, a box's fixpoint), this file
 * (the call: checks, scratch, threads); tape_lsq.h (global_lsq's bounds over boxes),
 * tape_hessian.h (its Krawczyk step's Hessian).
 *
 * What makes it fast, besides C: the forward evaluation over the box decides most
 * constraints outright (classify): where the enclosure of f misses the target the
 * constraint empties the box, where it lies inside (f defined on the whole box) it cannot
 * narrow it; only the others, near the boundary of the set a few of the N, are gathered
 * (make_view) and swept backward; measurements settled on a box are skipped on its
 * descendants; with few measurements, a group of boxes goes through each pass together.
 * The boxes of a call are shared among threads, or where there are fewer boxes than
 * threads, the blocks of measurements of each box.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdlib.h>
#ifndef _WIN32
#include <pthread.h>
#endif
#include "../interval/kernels.h"
#include "trig.h"
#include "atan2.h"
#include "tape.h"
#include "tape_loops.h"
#include "tape_eval.h"
#include "tape_contract.h"


/* ---- Python glue -------------------------------------------------------------------- */

/* A C-contiguous buffer of `count` items (count < 0: any whole number of items) */
static int get(PyObject *obj, Py_buffer *view, int writable, const char *what,
               Py_ssize_t itemsize, Py_ssize_t count)
{
    if (PyObject_GetBuffer(obj, view, (writable ? PyBUF_WRITABLE : 0) | PyBUF_C_CONTIGUOUS))
        return -1;
    if (count >= 0 ? view->len != itemsize * count : view->len % itemsize != 0) {
        if (count >= 0)
            PyErr_Format(PyExc_ValueError, "_tape.contract: %s has %zd bytes, expected %zd",
                         what, view->len, itemsize * count);
        else
            PyErr_Format(PyExc_ValueError, "_tape.contract: %s has %zd bytes, not a multiple "
                         "of %zd", what, view->len, itemsize);
        PyBuffer_Release(view);
        view->obj = NULL;
        return -1;
    }
    return 0;
}

/* Checks the nodes: operation codes, and arguments that come earlier in the tape */
static int check_tape(const Tape *t, int n_data)
{
    int i;
    for (i = 0; i < t->n_nodes; i++) {
        int op = t->op[i], a = t->arg0[i], b = t->arg1[i];
        int bad = op < OP_PARAM || op >= N_OPS, unary = !bad && OP_ARITY[op] == 1;
        bad |= op == OP_PARAM && (a < 0 || a >= t->n_params || !t->live[i]);
        bad |= op == OP_DATA && (a < 0 || a >= n_data);
        bad |= op <= OP_DATA && b != -1;
        bad |= op > OP_DATA && !t->live[i];
        bad |= op > OP_DATA && (a < 0 || a >= i || (unary ? b >= 0 : (b < 0 || b >= i)));
        if (bad) {
            PyErr_Format(PyExc_ValueError, "_tape.contract: bad node %d", i);
            return -1;
        }
    }
    if (t->pieces < 1 || t->N % t->pieces) {
        PyErr_SetString(PyExc_ValueError, "_tape.contract: pieces must divide N");
        return -1;
    }
    if (t->required < 1 || t->required > (t->complement ? t->N : t->K_all) / t->pieces) {
        PyErr_SetString(PyExc_ValueError, "_tape.contract: required must be in 1..T*N/pieces "
                        "(a complement: 1..N/pieces)");
        return -1;
    }
    return 0;
}

/* The boxes a group holds (contract_group): where the measurements are few (one block
 * and at most GROUP_ELEMS / 2), as many boxes as make GROUP_ELEMS elements; else 1. */
static int group_size(const Tape *t)
{
    Py_ssize_t g = t->N <= t->block && 2 * t->N <= GROUP_ELEMS ? GROUP_ELEMS / t->N : 1;
    return (int)(g < GROUP_MAX ? g : GROUP_MAX);
}

/* Scratch memory, and the parameter nodes and dependencies of the tape; 0 on success.
 * Rows hold E elements: one block's measurements, or a group's boxes x measurements
 * (the sizes Tape.scratch_bytes in tape.py adds up). */
static int setup(Tape *t)
{
    int i, j, n = t->n_params, G = group_size(t);
    Py_ssize_t N = t->N < t->block ? t->N : t->block;     /* one block */
    Py_ssize_t E = G * t->N > N ? G * t->N : N;
    Py_ssize_t rows = (Py_ssize_t)(t->n_nodes > n ? t->n_nodes : n) * E;
    Py_ssize_t gathered = (Py_ssize_t)(t->n_nodes + t->n_data + t->n_out) * E;
    Py_ssize_t block = (Py_ssize_t)(t->n_data + t->T * t->n_out) * N;
    Py_ssize_t grouped = (Py_ssize_t)(t->n_data + t->T * t->n_out + 2 * n) * E;
    size_t d = sizeof(double);
    int relaxed = combine_mode(t) == RELAXED;
    t->group = G;
    t->param_node = malloc(sizeof(int) * (size_t)n);
    t->partner = malloc(sizeof(int) * (size_t)t->n_nodes);
    t->dep = calloc((size_t)t->n_nodes * (size_t)n, 1);
    t->flo = malloc(d * (size_t)(rows * 6 + gathered * 2 + block * 2 + grouped * 2));
    t->dlo = malloc(d * (size_t)rows * (size_t)n * 2);
    t->xlo = malloc(d * (size_t)E * 4);
    t->mvlo = malloc(d * (size_t)E * (size_t)n * 4);
    t->dead_f = malloc((size_t)E * 5 + (size_t)G * (size_t)t->K_all);
    t->idx = malloc(sizeof(Py_ssize_t) * ((size_t)E * 3 + (size_t)G + 1));
    t->rlo = relaxed ? malloc(d * (size_t)G * (size_t)(t->K_all * n) * 2) : NULL;
    t->slots = malloc(sizeof(Slot) * (size_t)G);
    t->empty_rows = malloc(sizeof(int) * (size_t)(t->n_data + 1));
    if (!t->param_node || !t->partner || !t->dep || !t->flo || !t->dlo || !t->xlo || !t->mvlo ||
        !t->dead_f || !t->idx || !t->slots || !t->empty_rows || (relaxed && !t->rlo)) {
        PyErr_NoMemory();
        return -1;
    }
    t->fhi = t->flo + rows;
    t->wlo = t->flo + 2 * rows;
    t->whi = t->flo + 3 * rows;
    t->clo = t->flo + 4 * rows;
    t->chi = t->flo + 5 * rows;
    t->glo = t->flo + 6 * rows;
    t->ghi = t->glo + gathered;
    t->blo = t->ghi + gathered;
    t->bhi = t->blo + block;
    t->olo = t->bhi + block;
    t->ohi = t->olo + grouped;
    t->dhi = t->dlo + rows * n;
    t->xhi = t->xlo + E;
    t->ylo = t->xlo + 2 * E;
    t->yhi = t->xlo + 3 * E;
    t->dead_w = t->dead_f + E;
    t->valid = t->dead_f + 2 * E;
    t->defined = t->dead_f + 3 * E;
    t->kind_open = t->dead_f + 4 * E;
    t->kind = t->dead_f + 5 * E;
    t->oidx = t->idx + E;
    t->seg = t->idx + 2 * E;
    t->first = t->idx + 3 * E;
    t->rhi = relaxed ? t->rlo + (Py_ssize_t)G * t->K_all * n : NULL;
    t->n_empty_rows = 0;
    for (i = 0; i < t->n_data; i++) {
        Py_ssize_t k;
        for (k = 0; k < t->N; k++)
            if (t->data_lo[i * t->N + k] > t->data_hi[i * t->N + k]) break;
        if (k < t->N) t->empty_rows[t->n_empty_rows++] = i;
    }
    for (i = 0; i < t->n_nodes; i++) {            /* sin and cos of the same live node */
        int k;
        t->partner[i] = -1;
        if ((t->op[i] != OP_SIN && t->op[i] != OP_COS) || !t->live[i]) continue;
        for (k = 0; k < t->n_nodes; k++)
            if (k != i && t->live[k] && t->arg0[k] == t->arg0[i] &&
                t->op[k] == (t->op[i] == OP_SIN ? OP_COS : OP_SIN)) {
                t->partner[i] = k;
                break;
            }
    }
    for (j = 0; j < n; j++) t->param_node[j] = -1;
    for (i = 0; i < t->n_nodes; i++) {
        if (t->op[i] == OP_PARAM) {
            t->param_node[t->arg0[i]] = i;
            t->dep[i * n + t->arg0[i]] = 1;
        } else if (t->op[i] > OP_DATA) {
            for (j = 0; j < n; j++)
                t->dep[i * n + j] = t->dep[t->arg0[i] * n + j] ||
                                    (t->arg1[i] >= 0 && t->dep[t->arg1[i] * n + j]);
        }
    }
    return 0;
}

static void teardown(Tape *t)
{
    free(t->param_node);
    free(t->partner);
    free(t->dep);
    free(t->flo);
    free(t->dlo);
    free(t->xlo);
    free(t->mvlo);
    free(t->dead_f);
    free(t->idx);
    free(t->rlo);
    free(t->slots);
    free(t->empty_rows);
}

/* One thread's share of the work: the rows of (bl, bh) and of the settled bits (st,
 * `stride` bytes a box, or NULL) of the B boxes, taken a run of the tape's group size at a
 * time from the counter `next` that all threads share (so that a thread that finishes
 * early takes more; a box's result depends on that box alone, so the boxes do not depend
 * on who takes them), with its own copy of the tape and its scratch; its crew is that
 * tape alone, or (crew mode, one share) every share's tape. */
typedef struct {
    Tape t;
    double *bl, *bh;
    unsigned char *st;
    Py_ssize_t stride, B, *next;
    Crew crew;
} Share;

static Py_ssize_t take_boxes(Py_ssize_t *next, Py_ssize_t count)
{
#if defined(__GNUC__) || defined(__clang__)
    return __atomic_fetch_add(next, count, __ATOMIC_RELAXED);
#else
    Py_ssize_t b = *next;            /* no threads without pthreads (see contract_shares) */
    *next += count;
    return b;
#endif
}

static void *contract_share(void *arg)
{
    Share *w = arg;
    Py_ssize_t b, n = w->t.n_params;
    double *pl[GROUP_MAX], *ph[GROUP_MAX];
    unsigned char *st[GROUP_MAX];
    int g, G;
    while ((b = take_boxes(w->next, w->t.group)) < w->B) {
        G = w->B - b < w->t.group ? (int)(w->B - b) : w->t.group;
        for (g = 0; g < G; g++) {
            pl[g] = w->bl + (b + g) * n;
            ph[g] = w->bh + (b + g) * n;
            st[g] = w->st ? w->st + (b + g) * w->stride : NULL;
        }
        contract_group(&w->crew, G, pl, ph, st);
    }
    return NULL;
}

/* Contracts the boxes with `n_shares` threads (the calling thread is the first). Each
 * box's result depends on that box alone, so the boxes are the same whatever the number of
 * threads. Where a thread cannot be started, the others take its share of the work. */
static void contract_shares(Share *w, int n_shares)
{
    run_threads(contract_share, w, sizeof(Share), n_shares);
}

/* ---- per-box jobs over threads (global_lsq's bounds and its Hessian) ---------------- */

/* One thread of a per-box job: its copy of the tape with its scratch (and the job's own
 * scratch), boxes taken one at a time from the counter `next` that all threads share; a
 * box's result depends on that box alone, so the results do not depend on the threads. */
typedef struct BoxJob {
    Tape t;
    void *scratch;
    Py_ssize_t B, *next;
    void (*box)(struct BoxJob *w, Py_ssize_t b);
    const void *args;                /* what the job reads (buffers), shared */
} BoxJob;

static void *box_job_share(void *arg)
{
    BoxJob *w = arg;
    Py_ssize_t b;
    while ((b = take_boxes(w->next, 1)) < w->B) w->box(w, b);
    return NULL;
}

/* The threads a per-box job over B boxes pays for: one per THREAD_WORK box x measurement x
 * node evaluations, at least 1 and at most `threads`, B and MAX_THREADS. */
static int box_job_threads(const Tape *t, Py_ssize_t B, int threads)
{
    double work = (double)B * (double)(t->N + BOX_WORK) * (double)t->n_nodes;
    double pays = work / THREAD_WORK;
    int n = threads > MAX_THREADS ? MAX_THREADS : threads;
    if (pays < n) n = pays < 1 ? 1 : (int)pays;
    if (n > B) n = (int)B;
    return n < 1 ? 1 : n;
}

/* Runs box(w, b) for b in [0, B) over the threads box_job_threads allows, each with its
 * copy of `proto` set up (setup) and, where scratch_setup is given, `scratch_size` bytes of
 * the job's scratch set up by it (and freed by scratch_teardown); where the memory for a
 * thread's scratch cannot be had, the threads set up so far do the work. Without the GIL.
 * Returns -1 (a MemoryError set) where not even one thread's scratch can be had, else 0. */
static int run_box_job(const Tape *proto, Py_ssize_t B, int threads,
                       void (*box)(BoxJob *, Py_ssize_t), const void *args,
                       size_t scratch_size, int (*scratch_setup)(void *, const Tape *),
                       void (*scratch_teardown)(void *))
{
    int n = box_job_threads(proto, B, threads), ready = 0, i;
    Py_ssize_t next = 0;
    BoxJob *w = calloc((size_t)n, sizeof(BoxJob));
    char *scratch = scratch_size ? calloc((size_t)n, scratch_size) : NULL;
    if (w && (scratch || !scratch_size))
        for (; ready < n; ready++) {        /* until one cannot be set up */
            BoxJob *j = &w[ready];
            j->t = *proto;
            j->scratch = scratch ? scratch + (size_t)ready * scratch_size : NULL;
            j->B = B;
            j->next = &next;
            j->box = box;
            j->args = args;
            if (setup(&j->t) || (scratch_setup && scratch_setup(j->scratch, &j->t))) break;
        }
    if (ready) {
        PyErr_Clear();                      /* a thread that could not be set up, if any */
        Py_BEGIN_ALLOW_THREADS
        run_threads(box_job_share, w, sizeof(BoxJob), ready);
        Py_END_ALLOW_THREADS
    }
    for (i = 0; w && i < n; i++) {          /* every one, the half set up included */
        if (scratch_teardown && w[i].scratch) scratch_teardown(w[i].scratch);
        teardown(&w[i].t);
    }
    free(scratch);
    free(w);
    if (!ready) PyErr_NoMemory();
    return ready ? 0 : -1;
}

/* A side of the separator (the constraints, or their complement) ready to contract
 * batches of boxes: one tape and its scratch per thread, set up once. */
typedef struct {
    Share w[MAX_THREADS];
    int threads;
    double thread_work;
} Side;

static int side_setup(Side *sd, const Tape *proto, int threads, double thread_work)
{
    int i;
    sd->threads = threads > MAX_THREADS ? MAX_THREADS : threads;
    sd->thread_work = thread_work;
    for (i = 0; i < sd->threads; i++) {
        sd->w[i].t = *proto;
        if (setup(&sd->w[i].t)) return -1;
    }
    return 0;
}

static void side_teardown(Side *sd)
{
    int i;
    for (i = 0; i < MAX_THREADS; i++) teardown(&sd->w[i].t);
}

/* Contracts the B boxes (lo, hi: B x n_params, in place) with their settled bits (st,
 * ceil(N / 8) bytes a box, or NULL), over as many of the side's threads as the work pays
 * for (one per thread_work box x measurement x node evaluations); with fewer boxes than
 * threads and several blocks, the threads share each box's blocks (a crew). Runs without
 * the GIL. */
static void side_contract(Side *sd, double *lo, double *hi, unsigned char *st, Py_ssize_t B)
{
    const Tape *t = &sd->w[0].t;
    Py_ssize_t next = 0, nb = (t->N + t->block - 1) / t->block;
    double work = (double)B * (double)(t->N + BOX_WORK) * (double)t->n_nodes;
    int threads = sd->threads, i, n_shares, crew_mode;
    if (B <= 0) return;
    if (work < threads * sd->thread_work)
        threads = work < sd->thread_work ? 1 : (int)(work / sd->thread_work);
    if (threads > sd->threads) threads = sd->threads;
    crew_mode = threads > B && t->block % 8 == 0 && nb > 1;
    n_shares = crew_mode || threads < B ? threads : (int)B;
    for (i = 0; i < n_shares; i++) {
        Share *w = &sd->w[i];
        w->bl = lo;
        w->bh = hi;
        w->st = st;
        w->stride = (t->N + 7) / 8;
        w->B = B;
        w->next = &next;
        w->crew.t[0] = &w->t;
        w->crew.n = 1;
    }
    if (crew_mode) {                 /* one share, whose crew is every share's tape */
        for (i = 0; i < n_shares; i++) sd->w[0].crew.t[i] = &sd->w[i].t;
        sd->w[0].crew.n = n_shares;
        n_shares = 1;
    }
    contract_shares(sd->w, n_shares);
}

/* The model's arguments common to contract and pave, into t and the buffers v[0..7]:
 * op, arg0, arg1, live, data_lo, data_hi, mv_width, outs (the output nodes) */
static int parse_model(Tape *t, Py_buffer *v, PyObject *const *o, int n_data)
{
    int ok, j;
    if (t->N <= 0 || t->n_params <= 0 || t->n_params > 64 || n_data < 0 || t->block <= 0) {
        PyErr_SetString(PyExc_ValueError, "_tape: bad sizes");
        return -1;
    }
    ok = !get(o[0], &v[0], 0, "op", 4, -1);
    t->n_nodes = ok ? (int)(v[0].len / 4) : 0;
    ok = ok && t->n_nodes > 0 && !get(o[1], &v[1], 0, "arg0", 4, t->n_nodes) &&
         !get(o[2], &v[2], 0, "arg1", 4, t->n_nodes) &&
         !get(o[3], &v[3], 0, "live", 1, t->n_nodes) &&
         !get(o[4], &v[4], 0, "data_lo", 8, (Py_ssize_t)n_data * t->N) &&
         !get(o[5], &v[5], 0, "data_hi", 8, (Py_ssize_t)n_data * t->N) &&
         !get(o[6], &v[6], 0, "mv_width", 8, t->n_params) &&
         !get(o[7], &v[7], 0, "outs", 4, -1);
    if (!ok) return -1;
    t->n_out = (int)(v[7].len / 4);
    t->outs = v[7].buf;
    for (j = 0; j < t->n_out; j++)
        if (t->outs[j] < 0 || t->outs[j] >= t->n_nodes || !((const unsigned char *)v[3].buf)[t->outs[j]])
            t->n_out = 0;
    if (t->n_out <= 0) {
        PyErr_SetString(PyExc_ValueError, "_tape: the outputs must be live nodes of the tape");
        return -1;
    }
    t->N_all = t->N;
    t->k0 = 0;
    t->n_data = n_data;
    t->op = v[0].buf;
    t->arg0 = v[1].buf;
    t->arg1 = v[2].buf;
    t->live = v[3].buf;
    t->data_lo = v[4].buf;
    t->data_hi = v[5].buf;
    t->mv_width = v[6].buf;
    return 0;
}

/* A side's targets (T x n_out x N) and how its constraints combine, into t (a copy of the model) */
static int parse_side(Tape *t, Py_buffer *v, PyObject *o_lo, PyObject *o_hi, int T,
                      int required, int pieces, int complement)
{
    t->T = T;
    t->required = required;
    t->pieces = pieces;
    t->complement = complement;
    if (T <= 0) {
        PyErr_SetString(PyExc_ValueError, "_tape: bad number of target sets");
        return -1;
    }
    if (get(o_lo, &v[0], 0, "target_lo", 8, (Py_ssize_t)T * t->n_out * t->N) ||
        get(o_hi, &v[1], 0, "target_hi", 8, (Py_ssize_t)T * t->n_out * t->N))
        return -1;
    t->K_all = (Py_ssize_t)T * t->N;
    t->tgt_lo = v[0].buf;
    t->tgt_hi = v[1].buf;
    return check_tape(t, t->n_data);
}

static void release(Py_buffer *v, int n)
{
    int i;
    for (i = 0; i < n; i++)
        if (v[i].obj) PyBuffer_Release(&v[i]);
}

static PyObject *py_contract(PyObject *self, PyObject *args)
{
    PyObject *o[8], *o_tl, *o_th, *o_bl, *o_bh, *o_st;
    Py_buffer v[13];
    int n_data, ok, threads, T, required, pieces, complement;
    double thread_work = THREAD_WORK;
    Py_ssize_t B = 0;
    Tape t;
    Side *sd = calloc(1, sizeof(Side));
    (void)self;
    memset(&t, 0, sizeof t);
    memset(v, 0, sizeof v);
    t.block = BLOCK;
    if (!sd) return PyErr_NoMemory();
    if (!PyArg_ParseTuple(args, "OOOOOiOOnOOiiiiOiOOidOi|nd", &o[0], &o[1], &o[2], &o[3],
                          &o[7], &n_data, &o[4], &o[5], &t.N, &o_tl, &o_th, &T, &required, &pieces,
                          &complement, &o[6], &t.n_params, &o_bl, &o_bh, &t.sweeps, &t.ratio,
                          &o_st, &threads, &t.block, &thread_work)) {
        free(sd);
        return NULL;
    }
    ok = threads >= 1 && thread_work >= 0;
    if (!ok) PyErr_SetString(PyExc_ValueError, "_tape.contract: bad thread counts");
    ok = ok && !parse_model(&t, v, o, n_data) &&
         !parse_side(&t, v + 8, o_tl, o_th, T, required, pieces, complement) &&
         !get(o_bl, &v[10], 1, "box_lo", 8, -1) && !get(o_bh, &v[11], 1, "box_hi", 8, v[10].len / 8);
    if (ok && (v[10].len / 8) % t.n_params) {
        PyErr_SetString(PyExc_ValueError, "_tape.contract: box size is not a multiple of n_params");
        ok = 0;
    }
    B = ok ? v[10].len / 8 / t.n_params : 0;
    ok = ok && (o_st == Py_None || !get(o_st, &v[12], 1, "settled", 1, B * ((t.N + 7) / 8)));
    ok = ok && !side_setup(sd, &t, threads, thread_work);
    if (ok) {
        Py_BEGIN_ALLOW_THREADS
        side_contract(sd, v[10].buf, v[11].buf, o_st == Py_None ? NULL : v[12].buf, B);
        Py_END_ALLOW_THREADS
    }
    side_teardown(sd);
    free(sd);
    release(v, 13);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

#include "tape_pave.h"
#include "tape_lsq.h"
#include "tape_hessian.h"

/* kernel(name, out_lo, out_hi, a_lo, a_hi[, b_lo, b_hi[, c_lo, c_hi]]): one element
 * kernel of the tape over arrays of nonempty or empty intervals, for the tests (as the
 * tape calls it, empty operands give empty results) */
static PyObject *py_kernel(PyObject *self, PyObject *args)
{
    static const char *names[] = {"sin", "cos", "sqr_rev", "sqrt_rev", "sin_rev", "cos_rev",
                                  "mul_rev", "exp", "log", "exp_rev", "log_rev", "abs",
                                  "abs_rev", "atan2", "atan2_rev_y", "atan2_rev_x", "mul",
                                  "mul_sided", "add", "sub", NULL};
    static const int arity[] = {1, 1, 2, 2, 2, 2, 3, 1, 1, 2, 2, 1, 2, 2, 3, 3, 2, 2, 2, 2};
    const char *name;
    PyObject *objs[8] = {NULL};
    Py_buffer v[8];
    int which = -1, i, ok = 1, n_in;
    Py_ssize_t n = 0, k;
    (void)self;
    memset(v, 0, sizeof v);
    if (!PyArg_ParseTuple(args, "sOOOO|OOOO", &name, &objs[0], &objs[1], &objs[2], &objs[3],
                          &objs[4], &objs[5], &objs[6], &objs[7]))
        return NULL;
    for (i = 0; names[i]; i++)
        if (!strcmp(name, names[i])) which = i;
    if (which < 0) {
        PyErr_Format(PyExc_ValueError, "_tape.kernel: unknown kernel %s", name);
        return NULL;
    }
    n_in = 2 + 2 * arity[which];
    for (i = 0; i < 8 && ok; i++) {
        if ((i < n_in) != (objs[i] != NULL)) {
            PyErr_Format(PyExc_TypeError, "_tape.kernel: %s takes %d intervals", name,
                         arity[which]);
            ok = 0;
        } else if (objs[i]) {
            ok = !get(objs[i], &v[i], i < 2, "an operand", 8, i ? n : -1);
            if (!i) n = v[0].len / 8;
        }
    }
    if (ok) {
        double *lo = v[0].buf, *hi = v[1].buf;
        const double *a = v[2].buf, *b = v[3].buf;
        const double *c = n_in > 4 ? v[4].buf : NULL, *d = n_in > 4 ? v[5].buf : NULL;
        const double *e = n_in > 6 ? v[6].buf : NULL, *f = n_in > 6 ? v[7].buf : NULL;
        switch (which) {
        case 0: case 1:
            for (k = 0; k < n; k++) {
                if (a[k] > b[k]) lo[k] = INFINITY, hi[k] = -INFINITY;
                else k_sincos(which == 0, a[k], b[k], lo + k, hi + k);
            }
            break;
        case 2: loop_sqr_rev(n, a, b, c, d, lo, hi); break;
        case 3: loop_sqrt_rev(n, a, b, c, d, lo, hi); break;
        case 4: loop_sincos_rev(n, 1, a, b, NULL, NULL, c, d, lo, hi); break;
        case 5: loop_sincos_rev(n, 0, a, b, NULL, NULL, c, d, lo, hi); break;
        case 6: loop_mul_rev(n, a, b, c, d, e, f, lo, hi); break;
        case 7: case 8: loop_explog(n, which == 7, a, b, lo, hi); break;
        case 9: case 10: loop_explog_rev(n, which == 9, a, b, c, d, lo, hi); break;
        case 11: loop_abs(n, a, b, lo, hi); break;
        case 12: loop_abs_rev(n, a, b, c, d, lo, hi); break;
        case 13: loop_atan2(n, a, b, c, d, lo, hi); break;
        case 14: case 15:   /* atan2_rev(z, y, x): the narrowed y, or x */
            for (k = 0; k < n; k++) {
                double yl, yh, xl, xh;
                k_atan2_rev(a[k], b[k], c[k], d[k], e[k], f[k], &yl, &yh, &xl, &xh);
                lo[k] = which == 14 ? yl : xl;
                hi[k] = which == 14 ? yh : xh;
            }
            break;
        case 16: loop_mul(n, a, b, c, d, lo, hi); break;
        case 17: loop_mul_sided(n, a, b, c, d, lo, hi); break;
        case 18: loop_add(n, a, b, c, d, lo, hi); break;
        case 19: loop_sub(n, a, b, c, d, lo, hi); break;
        }
    }
    for (i = 0; i < 8; i++)
        if (v[i].obj) PyBuffer_Release(&v[i]);
    if (!ok) return NULL;
    Py_RETURN_NONE;
}

static PyMethodDef methods[] = {
    {"contract", py_contract, METH_VARARGS,
     "contract(op, arg0, arg1, live, outs, n_data, data_lo, data_hi, N, target_lo, target_hi, T, "
     "required, pieces, complement, mv_width, n_params, box_lo, box_hi, sweeps, ratio, settled, "
     "threads[, block[, thread_work]]): contract the boxes (B x n_params, C order) in place, "
     "over up to `threads` threads (one per thread_work box x measurement x node "
     "evaluations at most); empty rows become (+inf, -inf). settled: None, or B x "
     "ceil(N / 8) bytes, the bits of each box's settled measurements, read and updated"},
    {"pave", py_pave, METH_VARARGS,
     "pave(...): the SIVIA loop over the tape (see tape_pave.h): (inner_lo, inner_hi, "
     "boundary_lo, boundary_hi, steps, processed, unsplittable, limit)"},
    {"lsq", py_lsq, METH_VARARGS,
     "lsq(op, arg0, arg1, live, outs, n_data, data_lo, data_hi, N, mv_width, n_params, "
     "box_lo, box_hi, y_lo, y_hi, out[, threads]): global_lsq's bounds over boxes (see tape_lsq.h)"},
    {"lsq_hessian", py_lsq_hessian, METH_VARARGS,
     "lsq_hessian(op, arg0, arg1, live, outs, n_data, data_lo, data_hi, N, mv_width, n_params, "
     "box_lo, box_hi, centres, y_lo, y_hi, out[, threads]): the Krawczyk step's H(X), g(c), S(c) over "
     "boxes (see tape_hessian.h)"},
    {"kernel", py_kernel, METH_VARARGS,
     "kernel(name, out_lo, out_hi, *bounds): one element kernel (sin cos exp log abs atan2 "
     "sqr_rev sqrt_rev sin_rev cos_rev exp_rev log_rev abs_rev mul_rev atan2_rev_y "
     "atan2_rev_x mul mul_sided) over arrays, for "
     "the tests"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_tape", "HC4 and mean value contractors over a compiled model "
    "(see _tape.c).", -1, methods, NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__tape(void)
{
    init_reduction_table();
    return PyModule_Create(&module);
}
