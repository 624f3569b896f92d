"""global_lsq's joint lower bound of S over a box (estimate/joint_bound.py) and the NIST StRD
problems it lets global_lsq complete.

* The bound never exceeds S at any point of the box: S evaluated exactly (mpmath, 60 digits,
  the data's doubles as exact values) at the box's corners, its centre and random points, on
  random boxes of a sum of exponentials, the slider crank, a trigonometric model and a model
  with interval inputs.
* On a model linear in p the bound is the box-constrained minimum itself (to rounding): the
  optimality conditions of the box-constrained least squares.
* Where S is not proved twice differentiable on the box (sqrt's 0 inside) there is no bound.
* The NIST StRD problems of 4 to 6 parameters whose valleys the interval sum of squares
  cannot close (MGH09, MGH17, Lanczos3, Kirby2): global_lsq completes, its enclosure of the
  minimum is within 1e-8 relative and meets the certified value (+- half a unit of its last
  printed digit), its minimiser boxes hold the certified point (benchmarks/nist.py's boxes).
"""

from __future__ import annotations

import os
import sys
from decimal import Decimal

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boundfit import Data, cos, exp, global_lsq, model, sin, sqrt
from boundfit.estimate.global_lsq import _Objective
from boundfit.estimate.joint_bound import box_least_squares, joint_lower_bound

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
mpmath.mp.dps = 60


@model(inputs=["x"], params=["b1", "b2", "b3", "b4", "b5"])
def biexp(x, b1, b2, b3, b4, b5):
    return b1 + b2 * exp(-x * b4) + b3 * exp(-x * b5)


@model(inputs=["theta"], params=["L1", "L2", "e"])
def crank(theta, L1, L2, e):
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta) - e) ** 2)


@model(inputs=["t"], params=["a", "w", "c"])
def wave(t, a, w, c):
    return a * sin(w * t) + c * t


MP = {"biexp": lambda x, b1, b2, b3, b4, b5: b1 + b2 * mpmath.exp(-x * b4)
      + b3 * mpmath.exp(-x * b5),
      "crank": lambda th, L1, L2, e: L1 * mpmath.cos(th)
      + mpmath.sqrt(L2**2 - (L1 * mpmath.sin(th) - e) ** 2),
      "wave": lambda t, a, w, c: a * mpmath.sin(w * t) + c * t}
CASES = {
    "biexp": (biexp, np.linspace(0.0, 300.0, 20), (0.37, 1.9, -1.4, 0.013, 0.022),
              [(0, 1), (0, 3), (-3, 0), (0, 0.05), (0, 0.05)], 1e-3),
    "crank": (crank, np.linspace(0.0, 6.0, 15), (2.0, 6.0, 0.3),
              [(1, 3), (5, 7), (-1, 1)], 0.05),
    "wave": (wave, np.linspace(0.0, 4.0, 12), (1.5, 2.0, 0.2),
             [(0, 3), (1, 3), (-1, 1)], 0.05),
}


def objective(name: str):
    m, t, truth, box, noise = CASES[name]
    (column,) = m.inputs
    y = np.asarray(m.func(**{column: t}, **dict(zip(m.params, truth))), dtype=float)
    y = y + np.random.default_rng(0).uniform(-noise, noise, t.size)
    return _Objective(m, Data({column: t}, y=y)), t, y, np.array(box, dtype=float)


def exact_S(name: str, t, y, p) -> mpmath.mpf:
    f = MP[name]
    return sum((mpmath.mpf(float(yk)) - f(mpmath.mpf(float(tk)), *map(mpmath.mpf, p))) ** 2
               for tk, yk in zip(t, y))


def random_boxes(rng, box, count: int, width: float):
    span = box[:, 1] - box[:, 0]
    lo = box[:, 0] + rng.uniform(0, 1, (count, box.shape[0])) * span
    hi = np.minimum(lo + rng.uniform(0.2, 1.0, lo.shape) * width * span, box[:, 1])
    return lo, hi


def points_of(rng, lo, hi, n_random: int = 6):
    """The corners (up to 8), the centre and random points of a box."""
    n = lo.size
    corners = [np.where([(k >> j) & 1 for j in range(n)], hi, lo) for k in range(min(2**n, 8))]
    inside = [lo + rng.uniform(0, 1, n) * (hi - lo) for _ in range(n_random)]
    return corners + [0.5 * (lo + hi)] + [np.minimum(np.maximum(p, lo), hi) for p in inside]


@pytest.mark.parametrize("name", sorted(CASES))
@given(seed=st.integers(0, 2**32 - 1), width=st.sampled_from([1e-1, 1e-2, 1e-4, 1e-7]))
@settings(max_examples=12, deadline=None)
def test_the_bound_never_exceeds_S_at_a_point_of_the_box(name, seed, width):
    obj, t, y, box = objective(name)
    rng = np.random.default_rng(seed)
    lo, hi = random_boxes(rng, box, 6, width)
    lb = joint_lower_bound(obj, lo, hi)
    for b in range(lo.shape[0]):
        if not np.isfinite(lb[b]):
            continue
        for p in points_of(rng, lo[b], hi[b]):
            value = exact_S(name, t, y, p)
            assert mpmath.mpf(lb[b]) <= value, (name, lo[b], hi[b], p, lb[b], value)


def test_the_bound_is_positive_and_below_S_near_the_minimum_of_the_sum_of_exponentials():
    """Boxes around the least-squares point of the 5-parameter sum of exponentials, where
    the interval sum of squares is far below min S: the joint bound is positive, below S
    everywhere sampled, and within 1 % of S at the centre on the narrowest."""
    obj, t, y, box = objective("biexp")
    from scipy.optimize import least_squares
    fit = least_squares(lambda p: obj.residual(p), np.array(CASES["biexp"][2]), method="lm",
                        xtol=1e-15, ftol=1e-15, gtol=1e-15)
    rng = np.random.default_rng(5)
    for width in (1e-3, 1e-5, 1e-7):
        half = width * (box[:, 1] - box[:, 0])
        lo, hi = fit.x - half, fit.x + half
        lb = joint_lower_bound(obj, lo[None], hi[None])[0]
        natural = obj.boxes(lo[None], hi[None])["lb"][0]
        s_min = min(exact_S("biexp", t, y, p) for p in points_of(rng, lo, hi, 20))
        assert 0 < lb <= s_min
        if width == 1e-7:
            assert lb >= 0.99 * float(exact_S("biexp", t, y, 0.5 * (lo + hi)))
            assert lb > natural


@model(inputs=["t"], params=["a", "b", "c"])
def quadratic(t, a, b, c):
    return a + b * t + c * t * t


def test_on_a_linear_model_the_bound_is_the_box_constrained_minimum():
    """f linear in p: the bound equals min over the box of S (the minimiser on the box's
    faces, found by scipy's lsq_linear, S there exactly in Fractions), to 1e-9 relative,
    and never exceeds it."""
    from fractions import Fraction
    from scipy.optimize import lsq_linear
    t = np.linspace(0.0, 2.0, 9)
    y = 1.0 + 2.0 * t - 0.5 * t * t + np.random.default_rng(2).uniform(-0.1, 0.1, t.size)
    obj = _Objective(quadratic, Data({"t": t}, y=y))
    A = np.stack([np.ones_like(t), t, t * t], axis=1)
    for lo, hi in [((1.5, 2.5, -1.0), (3.0, 3.0, 0.0)), ((0.0, 0.0, 0.0), (0.5, 5.0, 5.0)),
                   ((-1.0, 1.9, -0.6), (1.2, 2.1, -0.4))]:
        p = lsq_linear(A, y, bounds=(lo, hi), tol=1e-15, lsmr_tol=1e-15).x
        p = np.clip(p, lo, hi)
        s_p = sum((Fraction(yk) - (Fraction(p[0]) + Fraction(p[1]) * Fraction(tk)
                                   + Fraction(p[2]) * Fraction(tk) ** 2)) ** 2
                  for tk, yk in zip(t, y))
        lb = joint_lower_bound(obj, np.array([lo], float), np.array([hi], float))[0]
        assert Fraction(lb) <= s_p
        assert lb >= float(s_p) * (1 - 1e-9), (lo, hi, lb, float(s_p))


def test_no_bound_where_S_is_not_twice_differentiable_on_the_box():
    """The crank's sqrt reaches 0 inside the box (L2 = L1 |sin theta| possible): -inf."""
    obj, *_ = objective("crank")
    lo, hi = np.array([[1.0, 0.5, -1.0]]), np.array([[3.0, 2.0, 1.0]])
    assert joint_lower_bound(obj, lo, hi)[0] == -np.inf


def test_interval_inputs_keep_the_bound_below_S():
    """Decimal inputs (interval leaves: the exact decimal inside) and Decimal data: the
    bound stays below S at the box's points, S taken at the exact decimals."""
    t_text = ["0.1", "0.7", "1.3", "1.9", "2.6", "3.3", "3.9"]
    y_text = ["1.72", "1.31", "0.93", "0.71", "0.52", "0.36", "0.29"]
    m = model(inputs=["t"], params=["a", "b", "c"])(lambda t, a, b, c: a * exp(-b * t) + c)
    obj = _Objective(m, Data({"t": [Decimal(v) for v in t_text]},
                             y=[Decimal(v) for v in y_text]))
    rng = np.random.default_rng(9)
    box = np.array([[0.0, 4.0], [0.0, 2.0], [-1.0, 1.0]])
    lo, hi = random_boxes(rng, box, 40, 1e-3)
    lb = joint_lower_bound(obj, lo, hi)
    assert np.isfinite(lb).any()
    for b in np.flatnonzero(np.isfinite(lb)):
        for p in points_of(rng, lo[b], hi[b], 3):
            a, k, c = map(mpmath.mpf, p)
            s = sum((mpmath.mpf(yk) - (a * mpmath.exp(-k * mpmath.mpf(tk)) + c)) ** 2
                    for tk, yk in zip(t_text, y_text))
            assert mpmath.mpf(lb[b]) <= s


def test_box_least_squares_finds_the_constrained_minimiser():
    """The active-set solver against scipy's lsq_linear on random batches (it only tunes
    the bound, but a wrong u would make the bound loose)."""
    from scipy.optimize import lsq_linear
    rng = np.random.default_rng(4)
    A = rng.normal(size=(30, 12, 4))
    b = rng.normal(size=(30, 12))
    u = box_least_squares(A, b, np.full((30, 4), -0.5), np.full((30, 4), 0.5))
    for k in range(30):
        want = lsq_linear(A[k], b[k], bounds=(-0.5, 0.5), tol=1e-14).x
        got_cost = np.sum((b[k] - A[k] @ u[k]) ** 2)
        want_cost = np.sum((b[k] - A[k] @ want) ** 2)
        assert got_cost <= want_cost * (1 + 1e-9) + 1e-12


# --- NIST StRD, certified values ------------------------------------------------------------
def nist():
    benchmarks = os.path.join(ROOT, "benchmarks")
    if benchmarks not in sys.path:
        sys.path.insert(0, benchmarks)
    import nist as module
    return module


@pytest.mark.parametrize("name", ["MGH09", "MGH17", "Lanczos3", "Kirby2"])
def test_nist_problems_complete_with_the_certified_minimum(name):
    module = nist()
    p = module.problem(name)
    res = global_lsq(p.model, p.data(), p.box, rtol=1e-8, xtol=1e-8, max_boxes=10**6)
    assert res.status == "complete"
    lo, hi = float(res.minimum.lo), float(res.minimum.hi)
    assert hi - lo <= 1e-8 * hi
    c_lo, c_hi = module.certified_rss_interval(p.rss)
    assert lo <= c_hi and c_lo <= hi                   # meets the certified value
    c, boxes = p.certified_point, res.minimizers          # certified to 10-11 digits
    slack = 1e-7 * np.abs(c) + 1e-15
    near = ((boxes[:, :, 0] - slack <= c) & (c <= boxes[:, :, 1] + slack)).all(axis=1)
    assert near.any(), (c, boxes)


def test_chunks_of_boxes_give_the_same_bounds(monkeypatch):
    """The boxes are bounded in chunks (CHUNK_ELEMENTS): one box per chunk gives the bits
    of one chunk for all."""
    from boundfit.estimate import joint_bound
    obj, _, _, box = objective("biexp")
    lo, hi = random_boxes(np.random.default_rng(1), box, 40, 1e-3)
    whole = joint_lower_bound(obj, lo, hi)
    monkeypatch.setattr(joint_bound, "CHUNK_ELEMENTS", 1)
    np.testing.assert_array_equal(joint_lower_bound(obj, lo, hi), whole)
    assert np.isfinite(whole).sum() > 30
    assert joint_lower_bound(obj, lo[:0], hi[:0]).shape == (0,)
