/* The compiled model of the C contractor: operations, the Tape (model, data and the
 * scratch of one thread), and what a constraint does to a box (see _tape.c). */
#ifndef BOUNDFIT_TAPE_H
#define BOUNDFIT_TAPE_H

enum { OP_PARAM, OP_DATA, OP_ADD, OP_SUB, OP_MUL, OP_DIV, OP_NEG, OP_SQR, OP_SQRT, OP_SIN,
       OP_COS, OP_EXP, OP_LOG, OP_ABS, OP_ATAN2 };
#define N_OPS (OP_ATAN2 + 1)

/* arguments per operation: parameters and data rows take none (arg0 is their index) */
static const int OP_ARITY[N_OPS] = {0, 0, 2, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1, 2};

typedef struct {
    Py_ssize_t N;                    /* measurements (or elements) of this block or view
                                        (block_view, group_view, make_view): its rows of
                                        data are N long */
    Py_ssize_t k0, N_all, K_all;     /* its first measurement, all measurements, all
                                        constraints (T * N_all) */
    int n_nodes, n_params, n_data, T, required, sweeps, complement;
    int n_out;                       /* outputs of the model (a measurement row has one
                                        target per output in every target set) */
    const int *outs;                 /* their nodes */
    int pieces;                      /* constraints per group: consecutive measurements that
                                        are pieces of one (split interval inputs); a group
                                        holds where one of its pieces does */
    Py_ssize_t block;                /* measurements per block, at most */
    double ratio;
    const int *op, *arg0, *arg1;     /* per node; DATA: arg0 is its data row */
    const unsigned char *live;       /* per node */
    const double *data_lo, *data_hi; /* data rows, N values each */
    const double *tgt_lo, *tgt_hi;   /* T * n_out rows of N targets: set s, output j at
                                        row s * n_out + j (tgt_row) */
    const double *prow_lo, *prow_hi; /* NULL, or n_params rows of N: the parameters' bounds
                                        per element (a view over several boxes) */
    const double *mv_width;          /* per parameter */
    int *param_node;                 /* per parameter: its node, or -1 */
    int *partner;                    /* per node: for sin (cos) of a live node, the cos (sin)
                                        of the same node, or -1: computed together */
    unsigned char *dep;              /* n_nodes * n_params: node depends on parameter j */
    int group;                       /* boxes contracted together, at most (see setup) */
    int *empty_rows, n_empty_rows;   /* the data rows that are empty somewhere (f is
                                        undefined there, for every box) */
    /* scratch: rows of E doubles (E: the elements of a block or of a group's view) */
    double *flo, *fhi;               /* forward values, one row per node */
    double *wlo, *whi;               /* backward values, one row per node */
    double *xlo, *xhi, *ylo, *yhi;   /* narrowed arguments of one node */
    double *clo, *chi;               /* values at the box centre, one row per node */
    double *dlo, *dhi;               /* partial derivatives, n_params rows per node */
    double *glo, *ghi;               /* gathered rows of a view: forward values, data, target */
    double *blo, *bhi;               /* a block's data rows and targets */
    double *olo, *ohi;               /* a group's gathered data rows, targets, parameter and
                                        centre rows */
    double *mvlo;                    /* 4 n_params rows: the mean value step's offsets and
                                        terms (mean_value_output) */
    unsigned char *dead_f, *dead_w, *valid, *defined;
    unsigned char *kind;             /* group * T * N_all: NONE, ALL or ACTIVE (classify),
                                        one slot per box of a group */
    unsigned char *kind_open;        /* E: the kinds of one target set over a view */
    Py_ssize_t *idx, *oidx, *seg;    /* E each: a view's measurements; its elements'
                                        measurements and boxes */
    Py_ssize_t *first;               /* group + 1: each box's first element of a view */
    double *rlo, *rhi;               /* group * n_params * K_all narrowed bounds (relaxed) */
    void *slots;                     /* group Slot's (tape_contract.h) */
} Tape;

/* The targets of output j in target set s: a row of N */
static inline Py_ssize_t tgt_row(const Tape *t, int s, int j)
{
    return ((Py_ssize_t)s * t->n_out + j) * t->N;
}

/* How the constraints combine: all must hold, one must, or at least `required` of them
 * (of their groups, where pieces > 1: a group's narrowed box is the hull of its pieces').
 * A complement's T target sets are the ways in which one row can fail (below or above the
 * target of each output), and its pieces the parts of its split inputs: the T x pieces
 * constraints of a row are one group (the row fails where one of them holds), so that
 * `required` counts rows. */
enum { ALL_OF, ANY_OF, RELAXED };

static inline int combine_mode(const Tape *t)
{
    if (t->complement && (t->T > 1 || t->pieces > 1))
        return t->required == 1 ? ANY_OF : RELAXED;
    if (t->pieces > 1) return RELAXED;
    return t->required == t->K_all ? ALL_OF : t->required == 1 ? ANY_OF : RELAXED;
}

/* What one constraint does to a box, seen from the natural enclosure F of f over it */
enum { NONE, ALL, ACTIVE };          /* F misses the target / F inside it / else */

#endif
