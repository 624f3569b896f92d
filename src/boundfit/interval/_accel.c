/* One-pass kernels for the interval operations +, -, *, /, sqr, sqrt and intersection.
 *
 * The same algorithms as the numpy kernels (arithmetic.py, elementary.py, rounding.py),
 * element by element: error-free transformations in round-to-nearest (the FPU mode is
 * never touched), then rounding to the neighbouring float only where the exact error points
 * outward. Compiled with -ffp-contract=off so that no multiply-add is fused behind our back
 * (Dekker's product relies on separately rounded products); -fno-trapping-math and
 * -fno-math-errno only let the compiler evaluate both sides of a selection (no FP flag or
 * errno is ever read here), which is what makes the loops vectorize; neither changes a
 * value. docs/rounding.md has the maths.
 *
 * Each function takes input buffers of doubles (length n, or 1 to broadcast) and two
 * writable output buffers of length n. Empty results are written as (+inf, -inf).
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <math.h>
#include <stdint.h>
#include <string.h>

#define TINY 0x1p-960
#define PRODUCT_MAX 0x1p1020
#define SPLIT 134217729.0 /* 2**27 + 1 */
#define MAXF 0x1.fffffffffffffp1023

/* Branch-free helpers: rounding directions depend on data signs, which are random, and a
 * mispredicted branch costs more than the whole computation. */
static inline uint64_t bits(double x) { uint64_t u; memcpy(&u, &x, 8); return u; }
static inline double from_bits(uint64_t u) { double x; memcpy(&x, &u, 8); return x; }

/* c ? a : b, written so that the compiler if-converts it (blend or cmov, no branch) */
static inline double pick(int c, double a, double b) { return c ? a : b; }

static inline double min2(double a, double b) { return pick(a < b, a, b); }
static inline double max2(double a, double b) { return pick(a > b, a, b); }

/* the least float above x: succ(+-0) = 2**-1074, succ(-inf) = -MAX, succ(inf) = inf */
static inline double succ(double x)
{
    double z = x + 0.0; /* -0 -> +0 */
    uint64_t u = bits(z);
    u += (z < 0) ? (uint64_t)-1 : (uint64_t)1;
    return (z == INFINITY) ? z : from_bits(u);
}

static inline double pred(double x) { return -succ(-x); }

/* round v + e up (down), e the exact error or NaN (unknown: widen) */
static inline double round_up(double v, double e) { return pick(e <= 0, v, succ(v)); }
static inline double round_down(double v, double e) { return pick(e >= 0, v, pred(v)); }

/* numpy's fmax(r, -MAX) / fmin(r, MAX): a rounded bound never passes the finite range */
static inline double floor_max(double r) { return pick(r < -MAXF, -MAXF, r); }
static inline double ceil_max(double r) { return pick(r > MAXF, MAXF, r); }

/* s = fl(a + b), e = a + b - s exactly; near overflow an intermediate can overflow while
 * s does not: then the halved operands (exact, they are huge) give e/2 */
static inline double two_sum(double a, double b, double *e)
{
    double s = a + b, bb = s - a, ha = a * 0.5, hb = b * 0.5, hs = ha + hb, hbb = hs - ha;
    double full = (a - (s - bb)) + (b - bb), half = ((ha - (hs - hbb)) + (hb - hbb)) * 2.0;
    *e = pick(full != full && fabs(s) <= MAXF, half, full);
    return s;
}

/* p = fl(a*b) and e = a*b - p exactly (Dekker, Veltkamp split) where TINY <= |p| <=
 * PRODUCT_MAX; 0 * anything is exactly 0; an underflow to 0 gives e = +-1 (the sign of the
 * exact product); elsewhere e is NaN (unknown). */
static inline double two_prod(double a, double b, double *e)
{
    double p = a * b, ap = fabs(p);
    double c = SPLIT * a, ah = c - (c - a), al = a - ah;
    double d = SPLIT * b, bh = d - (d - b), bl = b - bh;
    double exact = ((ah * bh - p) + ah * bl + al * bh) + al * bl;
    double t = pick(ap <= PRODUCT_MAX, exact, NAN);
    t = pick(ap >= TINY, t, pick(p == 0, copysign(1.0, a) * copysign(1.0, b), NAN));
    t = pick(a == 0, 0.0, pick(b == 0, 0.0, t));
    *e = t;
    return pick(a == 0, 0.0, pick(b == 0, 0.0, p));
}

static inline double add_up(double a, double b)
{
    double e, s = two_sum(a, b, &e);
    return floor_max(round_up(s, e));
}

static inline double add_down(double a, double b)
{
    double e, s = two_sum(a, b, &e);
    return ceil_max(round_down(s, e));
}

static inline double mul_up(double a, double b)
{
    double e, p = two_prod(a, b, &e);
    return floor_max(round_up(p, e));
}

static inline double mul_down(double a, double b)
{
    double e, p = two_prod(a, b, &e);
    return ceil_max(round_down(p, e));
}

/* q = fl(a/b) and err with the sign of a/b - q: the remainder a - q*b is exact. */
static inline double div_rem(double a, double b, double *err)
{
    double q = a / b, e, p = two_prod(q, b, &e), r = (a - p) - e;
    *err = pick(a == 0 || fabs(b) == INFINITY, 0.0,
                  pick(fabs(q) <= MAXF, pick(b > 0, r, -r), NAN));
    return q;
}

static inline double div_up(double a, double b)
{
    double e, q = div_rem(a, b, &e);
    return floor_max(round_up(q, e));
}

static inline double div_down(double a, double b)
{
    double e, q = div_rem(a, b, &e);
    return ceil_max(round_down(q, e));
}

/* s = fl(sqrt(a)) and err with the sign of sqrt(a) - s; tiny or huge a scaled exactly */
static inline double sqrt_rem(double a, double *err)
{
    double scaled = a * pick(a < TINY, 0x1p200, pick(a > 0x1p1000, 0x1p-200, 1.0));
    double s = sqrt(scaled), e, p = two_prod(s, s, &e);
    *err = pick(a == 0, 0.0, pick(a == INFINITY, 0.0, (scaled - p) - e));
    return s * pick(a < TINY, 0x1p-100, pick(a > 0x1p1000, 0x1p100, 1.0));
}

/* ---- interval kernels (one element) ---------------------------------------------- */

static inline void k_add(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    *lo = add_down(al, bl);
    *hi = add_up(ah, bh);
}

static inline void k_sub(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    *lo = add_down(al, -bh);
    *hi = add_up(ah, -bl);
}

static inline void k_mul(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    int lo_nonneg = al >= 0, hi_nonneg = ah >= 0;
    *lo = min2(mul_down(al, pick(lo_nonneg, bl, bh)), mul_down(ah, pick(hi_nonneg, bl, bh)));
    *hi = max2(mul_up(al, pick(lo_nonneg, bh, bl)), mul_up(ah, pick(hi_nonneg, bh, bl)));
}

/* 0 not in the divisor: one quotient per bound (as in arithmetic._regular_div) */
static inline void k_div_regular(double al, double ah, double bl, double bh, double *lo,
                                 double *hi)
{
    int b_pos = bl > 0;
    double x_lo = pick(b_pos, al, ah), x_hi = pick(b_pos, ah, al);
    double y_lo = pick(x_lo >= 0, bh, bl), y_hi = pick(x_hi >= 0, bl, bh);
    *lo = div_down(x_lo, y_lo);
    *hi = div_up(x_hi, y_hi);
}

static inline void k_div(double al, double ah, double bl, double bh, double *lo, double *hi)
{
    if (!(bl <= 0 && bh >= 0)) {
        k_div_regular(al, ah, bl, bh, lo, hi);
        return;
    }
    if (bl == 0 && bh == 0) { *lo = INFINITY; *hi = -INFINITY; return; }
    if (al == 0 && ah == 0) { *lo = 0.0; *hi = 0.0; return; }
    if (al < 0 && ah > 0) { *lo = -INFINITY; *hi = INFINITY; return; }
    {
        int a_pos = al >= 0;
        int has_left = a_pos ? bl < 0 : bh > 0;
        int has_right = a_pos ? bh > 0 : bl < 0;
        *lo = has_left ? -INFINITY : (a_pos ? div_down(al, bh) : div_down(ah, bl));
        *hi = has_right ? INFINITY : (a_pos ? div_up(al, bl) : div_up(ah, bh));
    }
}

static inline void k_intersect(double al, double ah, double bl, double bh, double *lo,
                               double *hi)
{
    double l = max2(al, bl), h = min2(ah, bh);
    *lo = pick(l > h, INFINITY, l);
    *hi = pick(l > h, -INFINITY, h);
}

static inline void k_sqr(double l, double h, double *lo, double *hi)
{
    double mig = pick(l <= 0 && h >= 0, 0.0, min2(fabs(l), fabs(h)));
    double mag = max2(fabs(l), fabs(h));
    *lo = max2(mul_down(mig, mig), 0.0);
    *hi = mul_up(mag, mag);
}

static inline void k_sqrt(double l, double h, double *lo, double *hi)
{
    double e, s = sqrt_rem(max2(l, 0.0), &e), low = max2(round_down(s, e), 0.0);
    s = sqrt_rem(max2(h, 0.0), &e);
    *lo = pick(h < 0, INFINITY, low); /* wholly outside the domain: empty */
    *hi = pick(h < 0, -INFINITY, round_up(s, e));
}

/* ---- Python glue -------------------------------------------------------------------- */

static int check_len(Py_buffer *b, Py_ssize_t n, Py_ssize_t *step)
{
    Py_ssize_t m = b->len / (Py_ssize_t)sizeof(double);
    if (m != n && m != 1) {
        PyErr_SetString(PyExc_ValueError, "operand length differs from output length");
        return -1;
    }
    *step = (m == 1) ? 0 : 1;
    return 0;
}

/* Parse `n_in` input buffers and 2 output buffers; 0 on success (buffers held). */
static int get_buffers(PyObject *args, int n_in, Py_buffer *in, Py_buffer *out,
                       Py_ssize_t *n, Py_ssize_t *step)
{
    int k, ok;
    ok = (n_in == 4) ? PyArg_ParseTuple(args, "y*y*y*y*w*w*", &in[0], &in[1], &in[2], &in[3],
                                        &out[0], &out[1])
                     : PyArg_ParseTuple(args, "y*y*w*w*", &in[0], &in[1], &out[0], &out[1]);
    if (!ok) return -1;
    *n = out[0].len / (Py_ssize_t)sizeof(double);
    for (k = 0; k < n_in && ok; k++) ok = check_len(&in[k], *n, &step[k]) == 0;
    if (ok && out[1].len != out[0].len) {
        PyErr_SetString(PyExc_ValueError, "output lengths differ");
        ok = 0;
    }
    if (!ok) {
        for (k = 0; k < n_in; k++) PyBuffer_Release(&in[k]);
        PyBuffer_Release(&out[0]);
        PyBuffer_Release(&out[1]);
        return -1;
    }
    return 0;
}

static PyObject *release(int n_in, Py_buffer *in, Py_buffer *out)
{
    int k;
    for (k = 0; k < n_in; k++) PyBuffer_Release(&in[k]);
    PyBuffer_Release(&out[0]);
    PyBuffer_Release(&out[1]);
    Py_RETURN_NONE;
}

/* One loop per kernel, so that the kernel is inlined into it; the contiguous loops are
 * also compiled for AVX2 and AVX-512 (chosen at run time by the CPU), where they vectorize. */
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define VECTOR_CLONES __attribute__((target_clones("avx512f", "avx2", "default")))
#else
#define VECTOR_CLONES
#endif
#define LOOP4(name)                                                                       \
    VECTOR_CLONES static void loop4_##name(Py_ssize_t n, const double *restrict a,        \
                                           const double *restrict b, const double *restrict c, \
                                           const double *restrict d, double *restrict lo, \
                                           double *restrict hi)                           \
    {                                                                                     \
        Py_ssize_t i;                                                                     \
        for (i = 0; i < n; i++) k_##name(a[i], b[i], c[i], d[i], lo + i, hi + i);        \
    }
#define LOOP2(name)                                                                       \
    VECTOR_CLONES static void loop2_##name(Py_ssize_t n, const double *restrict a,        \
                                           const double *restrict b, double *restrict lo, \
                                           double *restrict hi)                           \
    {                                                                                     \
        Py_ssize_t i;                                                                     \
        for (i = 0; i < n; i++) k_##name(a[i], b[i], lo + i, hi + i);                     \
    }
LOOP4(add)
LOOP4(sub)
LOOP4(mul)
LOOP4(intersect)
VECTOR_CLONES static void loop4_div(Py_ssize_t n, const double *restrict a,
                                    const double *restrict b, const double *restrict c,
                                    const double *restrict d, double *restrict lo,
                                    double *restrict hi)
{
    Py_ssize_t i;
    for (i = 0; i < n; i++) k_div_regular(a[i], b[i], c[i], d[i], lo + i, hi + i);
    for (i = 0; i < n; i++) /* divisors containing 0: rare, scalar */
        if (c[i] <= 0 && d[i] >= 0) k_div(a[i], b[i], c[i], d[i], lo + i, hi + i);
}
LOOP2(sqr)
LOOP2(sqrt)

#define BINARY(name)                                                                      \
    static PyObject *py_##name(PyObject *self, PyObject *args)                            \
    {                                                                                     \
        Py_buffer in[4], out[2];                                                          \
        Py_ssize_t n, st[4], i;                                                           \
        (void)self;                                                                       \
        if (get_buffers(args, 4, in, out, &n, st)) return NULL;                           \
        {                                                                                 \
            const double *a = in[0].buf, *b = in[1].buf, *c = in[2].buf, *d = in[3].buf;  \
            double *lo = out[0].buf, *hi = out[1].buf;                                    \
            Py_BEGIN_ALLOW_THREADS                                                        \
            if (st[0] & st[1] & st[2] & st[3])                                            \
                loop4_##name(n, a, b, c, d, lo, hi);                                      \
            else                                                                          \
                for (i = 0; i < n; i++)                                                   \
                    k_##name(a[i * st[0]], b[i * st[1]], c[i * st[2]], d[i * st[3]],      \
                             lo + i, hi + i);                                             \
            Py_END_ALLOW_THREADS                                                          \
        }                                                                                 \
        return release(4, in, out);                                                       \
    }
#define UNARY(name)                                                                       \
    static PyObject *py_##name(PyObject *self, PyObject *args)                            \
    {                                                                                     \
        Py_buffer in[2], out[2];                                                          \
        Py_ssize_t n, st[2], i;                                                           \
        (void)self;                                                                       \
        if (get_buffers(args, 2, in, out, &n, st)) return NULL;                           \
        {                                                                                 \
            const double *a = in[0].buf, *b = in[1].buf;                                  \
            double *lo = out[0].buf, *hi = out[1].buf;                                    \
            Py_BEGIN_ALLOW_THREADS                                                        \
            if (st[0] & st[1])                                                            \
                loop2_##name(n, a, b, lo, hi);                                            \
            else                                                                          \
                for (i = 0; i < n; i++) k_##name(a[i * st[0]], b[i * st[1]], lo + i, hi + i); \
            Py_END_ALLOW_THREADS                                                          \
        }                                                                                 \
        return release(2, in, out);                                                       \
    }
BINARY(add)
BINARY(sub)
BINARY(mul)
BINARY(div)
BINARY(intersect)
UNARY(sqr)
UNARY(sqrt)

/* succ_n(x, n, out) / pred_n(x, n, out): the n-th neighbouring float, one pass */
VECTOR_CLONES static void loop_succ_n(Py_ssize_t m, const double *restrict x, int n,
                                      double *restrict out)
{
    Py_ssize_t i;
    int k;
    for (i = 0; i < m; i++) {
        double v = x[i];
        for (k = 0; k < n; k++) v = succ(v);
        out[i] = v;
    }
}

static PyObject *neighbour(PyObject *args, int up)
{
    Py_buffer in, out;
    int n;
    Py_ssize_t m, i;
    if (!PyArg_ParseTuple(args, "y*iw*", &in, &n, &out)) return NULL;
    m = out.len / (Py_ssize_t)sizeof(double);
    if (in.len != out.len || n < 0) {
        PyBuffer_Release(&in);
        PyBuffer_Release(&out);
        PyErr_SetString(PyExc_ValueError, "succ_n/pred_n: lengths differ or n < 0");
        return NULL;
    }
    {
        const double *x = in.buf;
        double *o = out.buf;
        Py_BEGIN_ALLOW_THREADS
        if (up) {
            loop_succ_n(m, x, n, o);
        } else {            /* pred(x) = -succ(-x) */
            for (i = 0; i < m; i++) o[i] = -x[i];
            loop_succ_n(m, o, n, o);
            for (i = 0; i < m; i++) o[i] = -o[i];
        }
        Py_END_ALLOW_THREADS
    }
    PyBuffer_Release(&in);
    PyBuffer_Release(&out);
    Py_RETURN_NONE;
}

static PyObject *py_succ_n(PyObject *self, PyObject *args) { (void)self; return neighbour(args, 1); }
static PyObject *py_pred_n(PyObject *self, PyObject *args) { (void)self; return neighbour(args, 0); }

static PyMethodDef methods[] = {
    {"succ_n", py_succ_n, METH_VARARGS, "succ_n(x, n, out): the n-th float above x"},
    {"pred_n", py_pred_n, METH_VARARGS, "pred_n(x, n, out): the n-th float below x"},
    {"add", py_add, METH_VARARGS, "add(al, ah, bl, bh, lo, hi): interval sum"},
    {"sub", py_sub, METH_VARARGS, "sub(al, ah, bl, bh, lo, hi): interval difference"},
    {"mul", py_mul, METH_VARARGS, "mul(al, ah, bl, bh, lo, hi): interval product"},
    {"div", py_div, METH_VARARGS, "div(al, ah, bl, bh, lo, hi): hull of the quotient set"},
    {"intersect", py_intersect, METH_VARARGS, "intersect(al, ah, bl, bh, lo, hi): A and B"},
    {"sqr", py_sqr, METH_VARARGS, "sqr(xl, xh, lo, hi): interval square"},
    {"sqrt", py_sqrt, METH_VARARGS, "sqrt(xl, xh, lo, hi): interval square root"},
    {NULL, NULL, 0, NULL},
};

static struct PyModuleDef module = {
    PyModuleDef_HEAD_INIT, "_accel", "One-pass interval kernels (see _accel.c).", -1, methods,
    NULL, NULL, NULL, NULL};

PyMODINIT_FUNC PyInit__accel(void) { return PyModule_Create(&module); }
