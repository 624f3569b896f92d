"""Session 23's attack on the coordinator's commits 810944d..80c66ea (an independent check).

* C trig kernels (libm_step's bit-pattern ulp steps, the overflow-free additions of
  sin_or_cos_of_r, min2/max2 for fmin/fmax, the cloned loops): sin, cos, their reverse rules,
  exp and log on hard arguments (doubles nearest k pi/2, 2**20..2**1023, subnormals, +-0,
  infinities, empty) give the numpy path's bits (signs of zeros included) and contain
  mpmath's values.
* mul_rev's split loop (the regular quotient everywhere, the full rule where 0 is in b):
  a row mixing straddling and one-sided divisors gives each element what it gives alone,
  and keeps every x' with some b' in b, b' x' in c (exact, with Fractions).
* The vectorized mean value step: the same boxes as the numpy path on vector models with
  parameters absent from some outputs, outliers, interval inputs; the same for 1 and 2
  threads, and for N over one block of measurements.
* The hull refinement budget: where it stops the refinement early (4-6 parameters), the
  hull and the boxes still hold every feasible point (decided exactly with Fractions at
  points on the feasible set's boundary), the C and numpy paths give the same boxes, and a
  Dask cluster the serial ones.
* predictions.csv's directed decimals (io/estimate_files.py:_bound_text): read as an exact
  Decimal each is still a bound, read as a float it is the double.
"""

from __future__ import annotations

import importlib
import math
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest

from boundfit import Data, cos, exp, feasible_set, model, sin
from boundfit import interval as iv
from boundfit.contract import tape as tape_module
from boundfit.io.estimate_files import _band_texts, _bound_text
from paths import needs_tape

mpmath = pytest.importorskip("mpmath")
sivia = importlib.import_module("boundfit.paving.sivia")


def _kernel(name, *operands):
    """The C element kernel ``name`` over (lo, hi) pairs of arrays; (lo, hi)."""
    bounds = []
    for lo, hi in operands:
        bounds += [np.ascontiguousarray(lo, dtype=float), np.ascontiguousarray(hi, dtype=float)]
    lo, hi = np.empty(bounds[0].size), np.empty(bounds[0].size)
    tape_module._tape.kernel(name, lo, hi, *bounds)
    return lo, hi


def _same_bits(a, b):
    return np.array_equal(np.asarray(a, dtype=float).view(np.uint64),
                          np.asarray(b, dtype=float).view(np.uint64))


def _hard_arguments() -> np.ndarray:
    """Doubles nearest k pi/2 (and their neighbours), huge, tiny, subnormal, signed zeros."""
    out = []
    with mpmath.workprec(2000):
        for k in list(range(-60, 61)) + [2**20 + 1, 2**30 + 3, 10**15 + 7, 2**52 - 1]:
            x = float(mpmath.mpf(k) * mpmath.pi / 2)
            out += [x, math.nextafter(x, math.inf), math.nextafter(x, -math.inf)]
    out += [6381956970095103 * 2.0**797, 5e-324, -5e-324, 2.2250738585072014e-308,
            2.2250738585072009e-308, 0.0, -0.0, 1e-300, 2.0**-1000, 2.0**-1001, 2.0**-999,
            2.0**1000, 2.0**1001, 2.0**999, 1.7976931348623157e308, 1e22, 2.0**20, 2.0**20 - 1,
            2.0**50, 2.0**52 + 1, 1e308, 0.7853981633974483, 0.7853981633974484, 2.0**-120]
    rng = np.random.default_rng(23)
    out += list(2.0 ** rng.uniform(20, 1023, 200) * rng.choice([-1, 1], 200))
    out += list(rng.uniform(-1e6, 1e6, 200))
    return np.array(out, dtype=float)


# --- sin, cos, exp, log and the reverse rules -------------------------------------------

@needs_tape
@pytest.mark.parametrize("name", ["sin", "cos"])
def test_sin_cos_of_hard_points_are_numpy_bits_and_contain_mpmath(name):
    x = _hard_arguments()
    lo, hi = _kernel(name, (x, x))
    want = getattr(iv, name)(iv.IntervalArray._make(x, x, True))
    assert _same_bits(lo, want.lo) and _same_bits(hi, want.hi)
    f = getattr(mpmath, name)
    with mpmath.workprec(2400):                  # cos(5e-324) < 1 needs ~2150 bits
        for k, v in enumerate(x):
            value = f(mpmath.mpf(v))
            assert lo[k] <= value <= hi[k], (v, lo[k], hi[k])


@needs_tape
@pytest.mark.parametrize("name", ["sin", "cos"])
def test_sin_cos_of_intervals_between_hard_points_are_numpy_bits(name):
    """Intervals with hard ends, plus half-lines, the entire line, points at +-0 and the
    empty interval: the numpy path's bits; each end's value (mpmath) inside."""
    x = _hard_arguments()
    rng = np.random.default_rng(5)
    a, b = rng.choice(x, 3000), rng.choice(x, 3000)
    lo_in, hi_in = np.minimum(a, b), np.maximum(a, b)
    special = np.array([(np.inf, -np.inf), (-np.inf, np.inf), (0.0, 0.0), (-0.0, -0.0),
                        (-0.0, 0.0), (1e308, np.inf), (-np.inf, -1e308), (0.0, np.inf),
                        (-np.inf, -0.0), (5e-324, 5e-324), (-5e-324, 5e-324)])
    lo_in = np.concatenate([lo_in, special[:, 0]])
    hi_in = np.concatenate([hi_in, special[:, 1]])
    lo, hi = _kernel(name, (lo_in, hi_in))
    want = getattr(iv, name)(iv.IntervalArray._make(lo_in, hi_in, True))
    assert _same_bits(lo, want.lo) and _same_bits(hi, want.hi)
    f = getattr(mpmath, name)
    with mpmath.workprec(400):
        for k in range(0, 3000, 7):
            for end in (lo_in[k], hi_in[k]):
                assert lo[k] <= f(mpmath.mpf(end)) <= hi[k]


EDGE_X = [(-1e6, 1e6), (0.0, 0.0), (-0.0, 0.0), (1.5707963267948966, 1.5707963267948966),
          (1.5707963267948966, 1.5707963267948968), (3.141592653589793, 3.141592653589793),
          (-np.inf, np.inf), (1e300, 1e300), (2.0**60, 2.0**60 + 2**10), (0.0, np.inf),
          (-np.inf, 0.0), (5e-324, 5e-324), (-3.1415926535897936, 3.1415926535897936),
          (2.0**1000, 2.0**1001), (np.inf, -np.inf)]
EDGE_C = [(1.0, 1.0), (-1.0, -1.0), (0.0, 0.0), (-0.0, 0.0), (-0.0, -0.0), (1.5, 2.0),
          (-2.0, -1.5), (-2.0, 2.0), (0.5, 0.5), (0.9999999999999999, 1.0),
          (-1.0, -0.9999999999999999), (1e-300, 1e-300), (-np.inf, np.inf), (np.inf, -np.inf),
          (-1.0, 1.0)]


@needs_tape
@pytest.mark.parametrize("name", ["sin_rev", "cos_rev"])
def test_sin_cos_reverse_on_edge_operands(name):
    """x & f^-1(c) on ends at k pi/2, +-0, subnormals, huge x, c at +-1, 0 and beyond
    [-1, 1]: the numpy path's bits and emptiness, and an end x' of x with f(x') in c
    (mpmath, with the precision cos of a subnormal needs) is kept."""
    pairs = [(c, x) for x in EDGE_X for c in EDGE_C]
    c = np.array([p[0] for p in pairs])
    x = np.array([p[1] for p in pairs])
    lo, hi = _kernel(name, (c[:, 0], c[:, 1]), (x[:, 0], x[:, 1]))
    want = getattr(iv, name)(iv.IntervalArray._make(c[:, 0], c[:, 1], True),
                             iv.IntervalArray._make(x[:, 0], x[:, 1], True))
    assert np.array_equal(lo > hi, want.lo > want.hi)
    both = lo <= hi
    assert _same_bits(lo[both], want.lo[both]) and _same_bits(hi[both], want.hi[both])
    f = mpmath.sin if name == "sin_rev" else mpmath.cos
    checked = 0
    with mpmath.workprec(2400):
        for k in range(len(pairs)):
            for end in {x[k, 0], x[k, 1]}:
                if not np.isfinite(end) or x[k, 0] > x[k, 1] or c[k, 0] > c[k, 1]:
                    continue
                if c[k, 0] <= f(mpmath.mpf(end)) <= c[k, 1]:
                    checked += 1
                    assert lo[k] <= end <= hi[k], (c[k], x[k], end, lo[k], hi[k])
    assert checked > 30


@needs_tape
def test_exp_log_of_hard_points_contain_mpmath_and_are_numpy_bits_for_log():
    xe = np.array([709.782712893384, 709.7827128933841, 709.78, -745.1332191019411,
                   -745.1332191019412, -708.39641853226408, -720.0, 1e-300, 5e-324, -5e-324,
                   0.0, -0.0, 1e-17, -1e-17, 2.0**-1000, -2.0**-1000, 2.0**-1001, 1.0, -1.0,
                   0.6931471805599453, 700.0, -1e300, 1e300, 2.2250738585072014e-308])
    xl = np.array([5e-324, 1e-320, 2.2250738585072014e-308, 2.0**-1000, 2.0**-1001, 1.0,
                   math.nextafter(1, 2), math.nextafter(1, 0), 2.0, 1e300,
                   1.7976931348623157e308, 0.5, 2.0**1000, 2.0**1001, 2.0**999])
    with mpmath.workprec(300):
        for name, x in (("exp", xe), ("log", xl)):
            lo, hi = _kernel(name, (x, x))
            f = getattr(mpmath, name)
            for k, v in enumerate(x):
                assert lo[k] <= f(mpmath.mpf(v)) <= hi[k], (name, v, lo[k], hi[k])
    lo, hi = _kernel("log", (xl, xl))
    want = iv.log(iv.IntervalArray._make(xl, xl, True))
    assert _same_bits(lo, want.lo) and _same_bits(hi, want.hi)


# --- mul_rev ---------------------------------------------------------------------------

_MUL_VALUES = [-np.inf, -3.0, -1.0, -0.0, 0.0, 5e-324, 1.0, 3.0, 1e308, np.inf]
_MUL_INTERVALS = ([(a, b) for a in _MUL_VALUES for b in _MUL_VALUES
                   if a <= b and not (a == b and np.isinf(a))]
                  + [(np.inf, -np.inf), (-5e-324, 0.0), (0.0, 5e-324), (-1e-320, 1e-320),
                     (0.1, 0.1), (-0.1, -0.1), (1e-300, 1e300)])
_MUL_X = [(-np.inf, np.inf), (-2.0, 2.0), (0.0, 0.0), (0.5, 4.0), (-4.0, -0.5),
          (np.inf, -np.inf), (-0.0, -0.0), (1e300, 1e308)]


def _mul_rows(step=1):
    rows = [(b, c, x) for b in _MUL_INTERVALS for c in _MUL_INTERVALS for x in _MUL_X][::step]
    return tuple(np.array([r[k] for r in rows]) for k in range(3))


def _sample(lo, hi):
    """Finite floats of [lo, hi]: its ends, its middle and some landmarks."""
    out = set()
    mid = lo / 2 + hi / 2 if np.isfinite(lo) and np.isfinite(hi) else 0.0
    for v in (lo, hi, mid, 1.0, -1.0, 0.0, 2.0, -2.0, 0.5, -0.5, 1e-300, 3.0, -3.0, 1e308,
              -1e308, 5e-324):
        if lo <= v <= hi and np.isfinite(v):
            out.add(float(v))
    return out


@needs_tape
def test_mul_rev_rows_mixing_straddling_divisors():
    """One row holding divisors that straddle 0 (bl <= 0 <= bh, [0, 0], [-0, 0], ends +-0)
    and one-sided ones, with empty and unbounded operands: each element's result is the one
    it gets in a row of its own and in the reversed row; every sampled x' of x with some
    sampled b' of b, b' x' in c (exact rationals) is kept."""
    b, c, x = _mul_rows()
    lo, hi = _kernel("mul_rev", (b[:, 0], b[:, 1]), (c[:, 0], c[:, 1]), (x[:, 0], x[:, 1]))
    r = slice(None, None, -1)
    rlo, rhi = _kernel("mul_rev", (b[r, 0], b[r, 1]), (c[r, 0], c[r, 1]), (x[r, 0], x[r, 1]))
    assert _same_bits(lo, rlo[r]) and _same_bits(hi, rhi[r])
    for k in range(0, len(b), 97):
        one = _kernel("mul_rev", (b[k:k + 1, 0], b[k:k + 1, 1]), (c[k:k + 1, 0], c[k:k + 1, 1]),
                      (x[k:k + 1, 0], x[k:k + 1, 1]))
        assert _same_bits(one[0], lo[k:k + 1]) and _same_bits(one[1], hi[k:k + 1])
    kept = 0
    for k in range(0, len(b), 3):
        if c[k, 0] > c[k, 1]:
            continue
        for xv in _sample(*x[k]):
            for bv in _sample(*b[k]):
                p = Fraction(xv) * Fraction(bv)
                if ((c[k, 0] == -np.inf or Fraction(c[k, 0]) <= p)
                        and (c[k, 1] == np.inf or p <= Fraction(c[k, 1]))):
                    kept += 1
                    assert lo[k] <= xv <= hi[k], (b[k], c[k], x[k], xv, bv, lo[k], hi[k])
                    break
    assert kept > 1000


@needs_tape
def test_mul_rev_is_the_numpy_rule_for_bounded_divisors():
    """Where b is bounded and x is not the point 0 (see the finding below) the C rule is
    the numpy one, bit for bit, for straddling and one-sided divisors alike."""
    b, c, x = _mul_rows()
    lo, hi = _kernel("mul_rev", (b[:, 0], b[:, 1]), (c[:, 0], c[:, 1]), (x[:, 0], x[:, 1]))
    want = iv.mul_rev(*(iv.IntervalArray._make(v[:, 0], v[:, 1], True) for v in (b, c, x)))
    pick = np.isfinite(b).all(axis=1) & ~((x[:, 0] == 0) & (x[:, 1] == 0))
    assert (pick & (b[:, 0] <= 0) & (b[:, 1] >= 0)).sum() > 3000
    assert np.array_equal((lo > hi)[pick], (want.lo > want.hi)[pick])
    both = pick & (lo <= hi)
    np.testing.assert_array_equal(lo[both], want.lo[both])
    np.testing.assert_array_equal(hi[both], want.hi[both])


@needs_tape
@pytest.mark.xfail(strict=True, reason="FINDING: C mul_rev keeps x = [0, 0] where 0 is in b or"
                   " b ends at +-0, b is bounded and 0 is not in c; the numpy path (and the"
                   " exact set) give the empty set: the paths disagree (pre-existing: the same"
                   " bits at 810944d)")
@pytest.mark.parametrize("b_lo, b_hi", [(-3.0, -0.0), (-3.0, 1.0), (-0.0, 3.0)])
def test_mul_rev_of_the_point_zero_is_empty_where_0_is_not_in_c(b_lo, b_hi):
    """{x' in [0, 0] : b' x' in [5e-324, 1] for some b' in b}: b' 0 = 0 is not in c, so
    the set is empty; numpy's mul_rev says so, the C kernel returns [0, -0] (the quotient
    c / b rounded outward reaches -0 or 0)."""
    one = np.array([1.0])
    operands = ((b_lo * one, b_hi * one), (5e-324 * one, one), (0 * one, 0 * one))
    lo, hi = _kernel("mul_rev", *operands)
    want = iv.mul_rev(*(iv.IntervalArray(*v) for v in operands))
    assert want.lo[0] > want.hi[0]              # the numpy path: empty (exact)
    assert lo[0] > hi[0], (lo[0], hi[0])        # the C kernel: [0, -0]


# --- pavings: the mean value step, threads, blocks; the C path against numpy -------------

@model(inputs=["t"], params=["a", "b", "c", "d"], outputs=["u", "v"])
def split_pair(t, a, b, c, d):
    """u depends on a, b only, v on c, d only (dep = 0 for half the pairs)."""
    return a * exp(-b * t), c * t + d * t**2


@model(inputs=["t"], params=["a", "b", "c"], outputs=["u", "v", "w"])
def triple(t, a, b, c):
    return a * t + b, b * cos(c * t), c + a * a


@model(inputs=["t"], params=["p1", "p2", "p3", "p4", "p5", "p6"])
def six_terms(t, p1, p2, p3, p4, p5, p6):
    return p1 * exp(-p2 * t) + p3 * exp(-p4 * t) + p5 * sin(p6 * t)


def _inputs(t, uncertain):
    return {"t": iv.IntervalArray(t - 1e-3, t + 1e-3)} if uncertain else {"t": t}


def _split_pair_problem(n, q, uncertain, seed=0, start=0.1):
    rng = np.random.default_rng(seed)
    t = np.linspace(start, 3, n)
    u, v = split_pair(t, 2.0, 0.7, 1.0, -0.3)
    y = {"u": u + rng.uniform(-.05, .05, n), "v": v + rng.uniform(-.05, .05, n)}
    y["u"][:q] += 5                                  # q outliers
    box = {"a": (0, 4), "b": (0, 2), "c": (-3, 3), "d": (-2, 2)}
    return split_pair, Data(_inputs(t, uncertain), y=y, error=0.1), box, 0.05


def _triple_problem(n, q, uncertain, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 2, n)
    y = {k: v + rng.uniform(-.05, .05, n) for k, v in zip("uvw", triple(t, 0.5, 1.2, 0.8))}
    y["v"][:q] += 4
    box = {"a": (-1, 2), "b": (0, 3), "c": (0, 2)}
    return triple, Data(_inputs(t, uncertain), y=y, error=0.1), box, 0.02


def _six_problem(n, q, uncertain, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.2, 6, n)
    y = six_terms(t, 2.0, 1.0, 1.0, 0.2, 0.5, 2.0) + rng.uniform(-.1, .1, n)
    y[:q] -= 9
    box = {"p1": (1, 3), "p2": (0.5, 1.5), "p3": (0.5, 1.5), "p4": (0, 0.5), "p5": (0, 1),
           "p6": (1.5, 2.5)}
    return six_terms, Data(_inputs(t, uncertain), y=y, error=0.15), box, 0.3


def _split_pair_from_zero(n, q, uncertain):
    """t from 0, with -0 and 0 both in it: derivatives [0, 0] and [-0, 0] (a J that
    straddles 0 as a point)."""
    rng = np.random.default_rng(1)
    t = np.concatenate([[0.0, -0.0], np.linspace(0.0, 3, n)])
    u, v = split_pair(t, 2.0, 0.7, 1.0, -0.3)
    y = {"u": u + rng.uniform(-.05, .05, t.size), "v": v + rng.uniform(-.05, .05, t.size)}
    y["u"][2:2 + q] += 5
    box = {"a": (0, 4), "b": (0, 2), "c": (-3, 3), "d": (-2, 2)}
    return split_pair, Data(_inputs(t, uncertain), y=y, error=0.1), box, 0.05


PROBLEMS = {"split_pair": _split_pair_problem, "triple": _triple_problem, "six": _six_problem,
            "split_pair_0": _split_pair_from_zero}
TRUTHS_ZERO = {"split_pair_0": (2.0, 0.7, 1.0, -0.3)}


def _pave(problem, numpy=False, monkeypatch=None, **kwargs):
    mdl, data, box, eps = problem
    if numpy:
        with pytest.MonkeyPatch.context() as mp:
            mp.setattr(sivia, "compile_tape", lambda *args, **kw: None)
            return feasible_set(mdl, data, box, eps=eps, **kwargs)
    return feasible_set(mdl, data, box, eps=eps, **kwargs)


def _assert_same(a, b):
    assert (a.status, a.meta["steps"], a.meta["boxes_processed"]) == \
        (b.status, b.meta["steps"], b.meta["boxes_processed"])
    np.testing.assert_array_equal(a.inner, b.inner)
    np.testing.assert_array_equal(a.boundary, b.boundary)


@needs_tape
@pytest.mark.parametrize("name, n, q, uncertain, max_boxes", [
    ("split_pair", 12, 1, False, 400), ("split_pair", 9, 0, True, 200),
    ("triple", 8, 1, True, 300), ("six", 15, 1, False, 300), ("six", 10, 0, True, 150),
    ("split_pair_0", 10, 1, False, 300)])
def test_mean_value_step_gives_the_numpy_boxes(name, n, q, uncertain, max_boxes):
    """Vector models with parameters absent from some outputs, outliers, interval inputs,
    3-6 parameters: the C paving (vectorized mean value step, split mul_rev) is the numpy
    path's, box for box, within and out of budget."""
    problem = PROBLEMS[name](n, q, uncertain)
    c = _pave(problem, outliers=q, max_boxes=max_boxes, threads=1)
    p = _pave(problem, numpy=True, outliers=q, max_boxes=max_boxes, threads=1)
    assert c.boundary.shape[0] > 50
    _assert_same(c, p)


@needs_tape
@pytest.mark.parametrize("name, n, q", [("split_pair", 16390, 1), ("triple", 16500, 0)])
def test_blocks_of_measurements_and_threads_change_no_box(name, n, q):
    """N over one block (16384 measurements): 1 and 2 threads give the same boxes, and the
    numpy path the same boxes too."""
    problem = PROBLEMS[name](n, q, False)
    one = _pave(problem, outliers=q, max_boxes=30, threads=1)
    two = _pave(problem, outliers=q, max_boxes=30, threads=2)
    _assert_same(one, two)
    _assert_same(one, _pave(problem, numpy=True, outliers=q, max_boxes=30, threads=1))


def _sides(problem, q, mv_width, compiled=True):
    mdl, data, box, _ = problem
    y_lo, y_hi, inner_lo, inner_hi = data.output_targets(mdl.outputs)
    targets = [iv.IntervalArray(lo.reshape(1, -1), hi.reshape(1, -1))
               for lo, hi in zip(y_lo, y_hi)]
    side = sivia._Constraints.make(mdl, data.inputs, targets, q, mv_width, compiled=compiled)
    assert (side.tape is not None) == compiled
    return side, side.complement(inner_lo, inner_hi)


TRUTHS = {"split_pair": (2.0, 0.7, 1.0, -0.3), "triple": (0.5, 1.2, 0.8),
          "six": (2.0, 1.0, 1.0, 0.2, 0.5, 2.0)}


@needs_tape
@pytest.mark.parametrize("name, n, q, uncertain, narrows", [
    ("split_pair", 12, 1, False, True), ("split_pair", 9, 0, True, True),
    ("triple", 8, 1, True, True), ("triple", 20, 0, False, False),
    ("six", 15, 2, False, True), ("six", 10, 0, True, True),
    ("split_pair", 16400, 1, False, True), ("split_pair_0", 10, 0, False, True),
    ("split_pair_0", 10, 1, True, True)])
def test_mean_value_contraction_is_the_numpy_one(name, n, q, uncertain, narrows):
    """The mean value contractor forced on (mv_width above every box's width) on random
    boxes around the truth: the C and numpy contractions agree bit for bit on both sides;
    and where ``narrows``, the mean value step did narrow some boxes (against mv_width -1:
    off; elsewhere HC4 alone gets as far on these boxes)."""
    problem = PROBLEMS[name](n, q, uncertain)
    centre = np.array({**TRUTHS, **TRUTHS_ZERO}[name])
    wide = np.full(centre.size, 1e300)
    pairs = list(zip(_sides(problem, q, wide), _sides(problem, q, wide, compiled=False)))
    plain = _sides(problem, q, np.full(centre.size, -1.0))
    rng = np.random.default_rng(n + q)
    mv_mattered = 0
    for _ in range(40):
        w = 10 ** rng.uniform(-4, -0.5, (1, centre.size))
        c = centre + rng.normal(0, 1, (1, centre.size)) * w / 2
        lo, hi = c - w, c + w
        for (compiled, numpy_side), no_mv in zip(pairs, plain):
            got = compiled.contract(lo, hi, 3, 0.1)
            want = numpy_side.contract(lo, hi, 3, 0.1)
            assert _same_bits(got[0], want[0]) and _same_bits(got[1], want[1])
            off = no_mv.contract(lo, hi, 3, 0.1)
            mv_mattered += not (np.array_equal(off[0], got[0]) and np.array_equal(off[1], got[1]))
    assert (mv_mattered > 0) == narrows


# --- the hull refinement budget ------------------------------------------------------------

@model(inputs=["t"], params=["a", "b", "c", "d", "e"])
def quartic(t, a, b, c, d, e):
    return a + b * t + c * t**2 + d * t**3 + e * t**4


QUARTIC_T = np.linspace(-1.0, 1.0, 9)
QUARTIC_Y = quartic(QUARTIC_T, 1.0, -0.5, 0.3, 0.2, -0.1) + \
    np.random.default_rng(3).uniform(-0.05, 0.05, 9)
QUARTIC = (quartic, Data({"t": QUARTIC_T}, y=QUARTIC_Y, error=0.1),
           {k: (-2.0, 2.0) for k in "abcde"}, 0.2)


def _exactly_feasible(p) -> bool:
    """|y_k - f(p, t_k)| <= 1/10 for every k, in exact rationals (the decimal 0.1, the
    smaller of its readings: such p is feasible however the error is read)."""
    coefficients = [Fraction(float(v)) for v in p]
    for tk, yk in zip(QUARTIC_T, QUARTIC_Y):
        tk = Fraction(float(tk))
        value = sum(c * tk**i for i, c in enumerate(coefficients))
        if abs(Fraction(float(yk)) - value) > Fraction(1, 10):
            return False
    return True


def _extreme_feasible_points():
    """For each parameter, the LP's least and greatest value over the feasible polytope,
    moved towards its Chebyshev centre just enough to be feasible in exact arithmetic:
    points within about 1e-9 of the hull's true bounds."""
    from scipy.optimize import linprog
    a = np.vander(QUARTIC_T, 5, increasing=True)
    rows, rhs = np.vstack([a, -a]), np.concatenate([QUARTIC_Y + 0.1, 0.1 - QUARTIC_Y])
    norms = np.linalg.norm(rows, axis=1)
    centre = linprog(np.r_[np.zeros(5), -1.0], A_ub=np.c_[rows, norms], b_ub=rhs,
                     bounds=[(None, None)] * 6).x[:5]
    assert _exactly_feasible(centre)
    points = []
    for j in range(5):
        for sign in (1.0, -1.0):
            best = linprog(sign * np.eye(5)[j], A_ub=rows, b_ub=rhs,
                           bounds=[(None, None)] * 5).x
            for step in 10.0 ** np.arange(-12, 0):
                p = best + step * (centre - best)
                if _exactly_feasible(p):
                    points.append(p)
                    break
    assert len(points) == 10
    return np.array(points)


def _in_some_box(boxes, p):
    return bool(((boxes[:, :, 0] <= p) & (p <= boxes[:, :, 1])).all(axis=1).any())


@needs_tape
@pytest.mark.parametrize("floor, share", [(None, None), (16, 0.01), (1, 0.0)])
def test_hull_cut_short_by_its_budget_still_holds_every_feasible_point(floor, share,
                                                                      monkeypatch):
    """A 5-parameter linear-in-p problem (its feasible set a polytope): with the default
    budget and with budgets that stop the refinement after a round or none, the hull and
    the boxes hold the polytope's extreme points (LP, made exactly feasible); a budget
    never gives a tighter hull than no budget, and the small ones do stop it early; under
    those the C and numpy paths give the same boxes."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sivia, "HULL_FLOOR", 1e300)
        mp.setattr(sivia, "HULL_SHARE", 1e300)
        full = _pave(QUARTIC, threads=1).hull()
    if floor is not None:
        monkeypatch.setattr(sivia, "HULL_FLOOR", floor)
        monkeypatch.setattr(sivia, "HULL_SHARE", share)
    c = _pave(QUARTIC, threads=1)
    assert c.status == "complete"
    hull = c.hull()
    boxes = np.concatenate([c.inner, c.boundary])
    for p in _extreme_feasible_points():
        for j, name in enumerate("abcde"):
            assert hull[name][0] <= p[j] <= hull[name][1], (name, p[j], hull[name])
        assert _in_some_box(boxes, p)
    for name in "abcde":
        assert hull[name][0] <= full[name][0] and full[name][1] <= hull[name][1]
    if floor is not None:
        assert hull != full                             # the budget did cut it short
        _assert_same(c, _pave(QUARTIC, numpy=True, threads=1))


# --- predictions.csv: directed shortest decimals ----------------------------------------

def _doubles_to_write():
    rng = np.random.default_rng(11)
    special = [5e-324, 1e-323, 2.2250738585072014e-308, 2.225073858507201e-308, 1e-310,
               1.7976931348623157e308, 1e308, 0.1, 0.2, 0.3, 1 / 3, 2 / 3, 1.0, 2.0, 10.0,
               100.0, 1e16, 1e22, 1e23, 9007199254740993.0, 2.0919657787570856,
               9.999999999999998, 9.999999999999999, 8.000000000000002, 123.0, 0.001, 5e-5,
               1.5e300, 4.35e-321, 9.88131291682493e-324]
    bits = rng.integers(0, 2**63 - 2**52, 4000, dtype=np.int64).view(np.float64)
    decimals = [float(f"{m}e{e}") for m, e in zip(rng.integers(1, 10**4, 1000),
                                                     rng.integers(-330, 305, 1000))]
    values = [v for v in list(bits) + special + decimals if math.isfinite(v) and v != 0]
    return [float(s * v) for v in values for s in (1.0, -1.0)]


def test_bound_text_is_a_directed_decimal_bound_and_reads_back_as_the_double():
    for x in _doubles_to_write():
        for up in (False, True):
            text = _bound_text(x, up)
            assert float(text) == x, (x, up, text)
            exact, written = Decimal(x), Decimal(text)
            assert (written >= exact) if up else (written <= exact), (x, up, text)
            assert len(written.as_tuple().digits) <= 20, (x, up, text)


@pytest.mark.parametrize("x", [0.0, -0.0, math.inf, -math.inf])
def test_bound_text_of_zeros_and_infinities_reads_back_bit_for_bit(x):
    for up in (False, True):
        assert _same_bits(float(_bound_text(x, up)), x)


def test_bound_text_keeps_the_shortest_repr_when_it_lies_on_the_right_side():
    """Where repr's decimal is already a bound in the wanted direction, no longer text."""
    for x in _doubles_to_write()[::5]:
        short = repr(x)
        up = Decimal(short) >= Decimal(x)
        text = _bound_text(x, up)
        assert Decimal(text) == Decimal(short), (x, short, text)


@model(inputs=["t"], params=["a", "b"])
def offset_quadratic(t, a, b):
    return 0.1 + a * t + b * t * t


def test_a_point_inner_band_is_written_as_a_nonempty_decimal_band():
    """At t = 0 every parameter gives 0.1: the inner band is the point [0.1, 0.1]. Its
    cells, as predictions_csv writes them (inner_lo rounded up, inner_hi down), read as
    exact decimals, must still be a band (lo <= hi) inside [0.1, 0.1]."""
    t = np.linspace(0.5, 2, 6)
    data = Data({"t": t}, y=0.1 + 1.0 * t + 0.5 * t * t, error=0.2)
    res = feasible_set(offset_quadratic, data, {"a": (0, 2), "b": (0, 1)}, eps=0.05)
    pred = res.predict({"t": np.array([0.0])})
    assert pred.inner_lo[0, 0] == pred.inner_hi[0, 0] == 0.1
    lo_text, hi_text = _band_texts(pred.inner_lo[0, 0], pred.inner_hi[0, 0], inner=True)
    inner_lo, inner_hi = Decimal(lo_text), Decimal(hi_text)
    assert Decimal(0.1) <= inner_lo <= inner_hi <= Decimal(0.1), (inner_lo, inner_hi)
    assert float(lo_text) == float(hi_text) == 0.1
    outer = _band_texts(pred.lo[0, 0], pred.hi[0, 0], inner=False)
    assert Decimal(outer[0]) <= Decimal(0.1) <= Decimal(outer[1])


# --- the hull budget on a Dask cluster ---------------------------------------------------

def _canonical(boxes):
    boxes = np.asarray(boxes, dtype=float)
    flat = boxes.reshape(boxes.shape[0], int(np.prod(boxes.shape[1:])))
    return flat[np.lexsort(flat.T[::-1])]


@needs_tape
@pytest.mark.parametrize("floor, share", [(None, None), (64, 0.05)])
def test_cluster_gives_the_serial_boxes_where_the_hull_budget_cuts(floor, share,
                                                                   monkeypatch):
    """The 6-parameter problem and the 5-parameter polytope on a 2-process LocalCluster cut
    into many tasks: the same boxes, hull and counters as the serial C run, with the default
    hull budget and with one that stops the refinement early (its prior: the boxes the
    cluster processed)."""
    distributed = pytest.importorskip("distributed")
    from boundfit.distributed import paving as dist_paving
    if floor is not None:
        monkeypatch.setattr(sivia, "HULL_FLOOR", floor)
        monkeypatch.setattr(sivia, "HULL_SHARE", share)
    problems = [QUARTIC, _six_problem(12, 0, False)]
    serial = [_pave(p, threads=1) for p in problems]
    monkeypatch.setattr(dist_paving, "LOCAL_SECONDS", 1e-4)
    monkeypatch.setattr(dist_paving, "TASK_SECONDS", 2e-3)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as local, \
            distributed.Client(local) as client:
        for problem, one in zip(problems, serial):
            other = _pave(problem, threads=1, client=client)
            assert other.meta["distributed"]["tasks"] >= 2
            assert other.status == one.status
            for key in ("boxes_processed", "unsplittable", "limit"):
                assert other.meta[key] == one.meta[key], key
            np.testing.assert_array_equal(_canonical(other.inner), _canonical(one.inner))
            np.testing.assert_array_equal(_canonical(other.boundary), _canonical(one.boundary))
            assert other.hull() == one.hull()


def _six_margin(problem, p):
    """min over k of error - |y_k - f(p, t_k)| at 200 bits (mpmath), the error read as
    the smaller of the double and the decimal 0.15: > 0 feasible, < 0 not."""
    _, data, _, _ = problem
    t, y = data.inputs["t"], SIX_Y
    error = min(Fraction(0.15), Fraction(15, 100))
    with mpmath.workprec(200):
        err = mpmath.mpf(error.numerator) / error.denominator
        p1, p2, p3, p4, p5, p6 = (mpmath.mpf(float(v)) for v in p)
        worst = mpmath.inf
        for tk, yk in zip(t, y):
            tk = mpmath.mpf(float(tk))
            f = p1 * mpmath.exp(-p2 * tk) + p3 * mpmath.exp(-p4 * tk) + p5 * mpmath.sin(p6 * tk)
            worst = min(worst, err - abs(mpmath.mpf(float(yk)) - f))
        return worst


SIX_Y = six_terms(np.linspace(0.2, 6, 15), 2.0, 1.0, 1.0, 0.2, 0.5, 2.0) + \
    np.random.default_rng(0).uniform(-.1, .1, 15)


@needs_tape
def test_six_parameter_hull_under_the_default_budget_holds_boundary_points():
    """The 6-parameter exp/sin problem, whose hull refinement the default budget stops
    (the hull is looser than with no budget): feasible points near the feasible set's
    boundary, found by bisection along random rays from the truth with feasibility
    decided at 200 bits (within the search box), lie in the hull and in the boxes."""
    problem = _six_problem(15, 0, False)
    res = _pave(problem, threads=1)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(sivia, "HULL_FLOOR", 1e300)
        uncapped = _pave(problem, threads=1).hull()
    hull = res.hull()
    assert hull != uncapped                              # the budget cut the refinement
    truth = np.array(TRUTHS["six"])
    assert _six_margin(problem, truth) > 0
    boxes = np.concatenate([res.inner, res.boundary])
    names = ["p1", "p2", "p3", "p4", "p5", "p6"]
    rng = np.random.default_rng(6)
    for _ in range(12):
        direction = rng.normal(0, 1, 6)
        lo = np.array([problem[2][k][0] for k in names], dtype=float)
        hi = np.array([problem[2][k][1] for k in names], dtype=float)
        exits = np.where(direction > 0, (hi - truth) / direction, (lo - truth) / direction)
        inside, outside = 0.0, float(exits.min())       # within the search box
        for _ in range(30):
            mid = (inside + outside) / 2
            if _six_margin(problem, truth + mid * direction) > 0:
                inside = mid
            else:
                outside = mid
        p = truth + inside * direction
        assert _six_margin(problem, p) > 0
        for j, name in enumerate(names):
            assert hull[name][0] <= p[j] <= hull[name][1], (name, p[j], hull[name])
        assert _in_some_box(boxes, p), p


def test_bound_text_does_not_depend_on_the_callers_decimal_context():
    import decimal
    with decimal.localcontext() as context:
        context.prec = 10
        text = _bound_text(0.1, True)
    assert float(text) == 0.1 and Decimal(text) >= Decimal(0.1)


@needs_tape
@pytest.mark.parametrize("name", ["sin", "cos"])
def test_sin_cos_of_ulp_wide_intervals_at_huge_multiples_of_half_pi(name):
    """Intervals a few ulps wide around the doubles nearest n pi/2 for |x| in
    2**20..2**1023: the range holds sin (cos) at both ends and every extremum n pi/2 in
    between (decided at 2400 bits); intervals spanning a period give [-1, 1]."""
    rng = np.random.default_rng(9)
    ends = []
    with mpmath.workprec(2400):
        quarter = mpmath.pi / 2
        for e in range(20, 1024, 29):
            x = float(mpmath.mpf(2) ** e * (1 + mpmath.mpf(rng.random())))
            n = mpmath.floor(mpmath.mpf(x) / quarter)
            for m in (n, n + 1):
                c = float(m * quarter)
                for k in (1, 2, 5):
                    lo = hi = c
                    for _ in range(k):
                        lo, hi = math.nextafter(lo, -math.inf), math.nextafter(hi, math.inf)
                    ends += [(lo, hi), (c, hi), (lo, c)]
        lo_in, hi_in = np.array(ends).T.copy()
        lo, hi = _kernel(name, (lo_in, hi_in))
        f = getattr(mpmath, name)
        peaks = {"sin": {1: 1, 3: -1}, "cos": {0: 1, 2: -1}}[name]
        for k in range(lo_in.size):
            a, b = mpmath.mpf(lo_in[k]), mpmath.mpf(hi_in[k])
            first, last = int(mpmath.floor(a / quarter)), int(mpmath.floor(b / quarter))
            if last - first >= 4:
                assert (lo[k], hi[k]) == (-1.0, 1.0)
                continue
            values = [f(a), f(b)] + [peaks.get(j % 4, 0) for j in range(first + 1, last + 1)]
            assert lo[k] <= min(values) and max(values) <= hi[k], (lo_in[k], hi_in[k])
    want = getattr(iv, name)(iv.IntervalArray._make(lo_in, hi_in, True))
    assert _same_bits(lo, want.lo) and _same_bits(hi, want.hi)
