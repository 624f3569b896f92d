"""An independent rigour attack on global_lsq's joint lower bound (estimate/joint_bound.py)
and on the bounds each box inherits in the search (estimate/global_lsq.py, _Search.step).

A lower bound above min S over a box lets the search discard a global minimiser or report
a ``minimum`` that misses the true one, so every check compares against S computed exactly:
mpmath at 80 digits, the data's doubles (or the exact decimals) as exact values.

* The bound stays below S at the corners, the centre, random points and the box-constrained
  minimiser of boxes holding the minimiser, with it on a face or a corner, degenerate boxes
  (zero width, single points), magnitudes near 2**-1000 and near 1e150, the edges of
  sqrt/log/division/abs (-inf where S is not proved twice differentiable), NaN regions,
  perfect fits (no positive bound), collinear columns, N = 1, n = 1, vector models through
  stack_outputs, Decimal inputs and data.
* Any weight vector v is rigorous: ``_weights`` monkeypatched to random, signed, huge,
  subnormal, NaN and inf weights never lifts the bound above S.
* Whole searches where the global minimum is known in closed form (two symmetric minima, a
  minimum on the box's face, a flat valley of minimisers): ``minimum`` holds it and
  ``contains`` holds the minimisers.
* Inherited bounds: every box the search files (after the monotonicity test's face
  reduction, the residual contraction and the Krawczyk narrowing) carries a lower bound
  below S at its points.
"""

from __future__ import annotations

from decimal import Decimal

import importlib

import mpmath
import numpy as np
import pytest

from boundfit import (Data, atan, atan2, cosh, exp, global_lsq, log, model, pown, sin, sinh,
                      sqrt, tan, tanh)
from boundfit.estimate import joint_bound
from boundfit.estimate.global_lsq import _Objective, stack_outputs
from boundfit.estimate.joint_bound import box_least_squares, joint_lower_bound

glsq = importlib.import_module("boundfit.estimate.global_lsq")
mpmath.mp.dps = 80
MP = mpmath.mpf


# --- models and their exact counterparts ----------------------------------------------------
@model(inputs=["t"], params=["a", "b"])
def decay(t, a, b):
    return a * exp(-b * t)


@model(inputs=["t"], params=["a", "b"])
def root(t, a, b):
    return sqrt(a - t) + b


@model(inputs=["t"], params=["a", "b"])
def logm(t, a, b):
    return log(a * t) + b


@model(inputs=["t"], params=["a", "b"])
def pole(t, a, b):
    return b / (a - t)


@model(inputs=["t"], params=["a", "b"])
def kink(t, a, b):
    return abs(a - t) * b


@model(inputs=["t"], params=["a"])
def one(t, a):
    return sin(a * t)


@model(inputs=["t"], params=["a", "b", "c"])
def collinear(t, a, b, c):
    return (a + b) * t + c * exp(-t)


@model(inputs=["t"], params=["a", "b"])
def square_a(t, a, b):
    return a * a * t + b


@model(inputs=["t"], params=["a", "b"], outputs=["u", "v"])
def pair(t, a, b):
    return a * exp(-b * t), a * sin(b * t)


@model(inputs=["t"], params=["a", "b", "c"])
def mixture(t, a, b, c):
    return (atan2(b, a * t + 2) + tanh(a - t) * cosh(b) + tan(0.3 * a * t) / (1 + b * b)
            + sinh(c * t) * atan(a) + pown(c - t, -2) + log(2 + a * a) * sqrt(4 + c))


def mp_mixture(t, a, b, c):
    return (mpmath.atan2(b, a * t + 2) + mpmath.tanh(a - t) * mpmath.cosh(b)
            + mpmath.tan(MP(0.3) * a * t) / (1 + b * b) + mpmath.sinh(c * t) * mpmath.atan(a)
            + (c - t) ** -2 + mpmath.log(2 + a * a) * mpmath.sqrt(4 + c))


@model(inputs=["t"], params=["a", "b"])
def smoothed_kink(t, a, b):
    return a * t + sqrt(b * b + 1e-200) * t


MP_F = {
    "decay": lambda t, a, b: a * mpmath.exp(-b * t),
    "root": lambda t, a, b: mpmath.sqrt(a - t) + b,
    "logm": lambda t, a, b: mpmath.log(a * t) + b,
    "pole": lambda t, a, b: b / (a - t),
    "kink": lambda t, a, b: abs(a - t) * b,
    "one": lambda t, a: mpmath.sin(a * t),
    "collinear": lambda t, a, b, c: (a + b) * t + c * mpmath.exp(-t),
    "square_a": lambda t, a, b: a * a * t + b,
    "line": lambda t, a, b: a * t + b,
    "mixture": mp_mixture,
    "smoothed_kink": lambda t, a, b: a * t + mpmath.sqrt(b * b + MP(1e-200)) * t,
}
MODELS = {"decay": decay, "root": root, "logm": logm, "pole": pole, "kink": kink, "one": one,
          "collinear": collinear, "square_a": square_a}


def exact_S(f, t, y, p) -> mpmath.mpf:
    """S(p) in 80-digit arithmetic, t and y as exact values (doubles, Decimals or text)."""
    total = MP(0)
    for tk, yk in zip(t, y):
        tk = MP(str(tk)) if isinstance(tk, (Decimal, str)) else MP(float(tk))
        yk = MP(str(yk)) if isinstance(yk, (Decimal, str)) else MP(float(yk))
        total += (yk - f(tk, *[MP(float(x)) for x in p])) ** 2
    return total


def points_of(rng, lo, hi, n_random: int = 8):
    """Every corner (n <= 3), the centre, the face centres and random points of a box."""
    n = lo.size
    corners = [np.where([(k >> j) & 1 for j in range(n)], hi, lo) for k in range(2**n)]
    c = 0.5 * lo + 0.5 * hi
    faces = [np.where(np.arange(n) == j, side[j], c) for j in range(n) for side in (lo, hi)]
    inside = [np.clip(lo + rng.uniform(0, 1, n) * (hi - lo), lo, hi) for _ in range(n_random)]
    return corners + [c] + faces + inside


def assert_below_S(name, obj, t, y, lo, hi, lb, seed=0, extra=()):
    """lb[b] <= S exactly at the points of every box b with a finite bound; the number of
    boxes checked (callers assert it is positive where a bound is expected)."""
    rng = np.random.default_rng(seed)
    checked = 0
    for b in range(lo.shape[0]):
        if not np.isfinite(lb[b]):
            continue
        checked += 1
        inside = [q for q in extra if np.all((lo[b] <= q) & (q <= hi[b]))]
        for p in list(points_of(rng, lo[b], hi[b])) + inside:
            s = exact_S(MP_F[name], t, y, p)
            assert MP(float(lb[b])) <= s, (name, lo[b], hi[b], p, lb[b], s)
    return checked


def make(name, t, truth, noise=0.0, seed=0):
    m = MODELS[name]
    y = np.asarray(m.func(t=t, **dict(zip(m.params, truth))), dtype=float)
    y = y + np.random.default_rng(seed).uniform(-noise, noise, t.size)
    return _Objective(m, Data({"t": t}, y=y)), y


def constrained_minimiser(obj, lo, hi):
    """A box-constrained local minimiser of S from the centre (scipy's trf): a point where
    the minimum over the box may sit on a face or a corner."""
    from scipy.optimize import least_squares
    x0 = 0.5 * lo + 0.5 * hi
    if np.any(lo == hi):
        return x0
    sol = least_squares(obj.residual, x0, bounds=(lo, hi), method="trf", xtol=1e-15,
                        ftol=1e-15, gtol=1e-15)
    return np.clip(sol.x, lo, hi)


# --- the bound at points of a box -----------------------------------------------------------
def test_boxes_around_the_minimiser_and_with_it_on_a_face_or_corner():
    """decay with noise: boxes centred on the least-squares point, shifted so the minimiser
    lies on a face, on a corner, just outside; the bound is positive on the narrow ones and
    below S everywhere sampled, the box-constrained minimiser included."""
    t = np.linspace(0.0, 3.0, 11)
    obj, y = make("decay", t, (2.0, 0.7), noise=0.01)
    p_star = constrained_minimiser(obj, np.array([0.0, 0.0]), np.array([5.0, 5.0]))
    los, his = [], []
    for w in (1e-1, 1e-3, 1e-6):
        for shift in ((0, 0), (1, 0), (0, -1), (1, 1), (-1, 1), (2, 0)):
            centre = p_star + np.array(shift) * w
            los.append(centre - w)
            his.append(centre + w)
    lo, hi = np.array(los), np.array(his)
    lb = joint_lower_bound(obj, lo, hi)
    assert np.isfinite(lb).sum() >= 10
    assert (lb > 0).sum() >= 10
    for b in range(lo.shape[0]):
        q = constrained_minimiser(obj, lo[b], hi[b])
        s_q = exact_S(MP_F["decay"], t, y, q)
        if np.isfinite(lb[b]):
            assert MP(float(lb[b])) <= s_q, (lo[b], hi[b], lb[b], s_q)
    assert assert_below_S("decay", obj, t, y, lo, hi, lb) >= 10


def test_degenerate_boxes_zero_width_and_single_points():
    """Boxes of zero width in one or both dimensions (a single point: the bound is at most
    S there, and within rounding of it)."""
    t = np.linspace(0.0, 3.0, 9)
    obj, y = make("decay", t, (2.0, 0.7), noise=0.02, seed=3)
    rng = np.random.default_rng(1)
    pts = np.column_stack([rng.uniform(0.5, 4, 20), rng.uniform(0.0, 2, 20)])
    lb = joint_lower_bound(obj, pts, pts.copy())
    assert np.isfinite(lb).all() and (lb > 0).all()
    for p, b in zip(pts, lb):
        s = exact_S(MP_F["decay"], t, y, p)
        assert MP(float(b)) <= s
        assert float(b) >= float(s) * (1 - 1e-9)
    lo = np.column_stack([pts[:, 0], pts[:, 1] - 0.01])
    hi = np.column_stack([pts[:, 0], pts[:, 1] + 0.01])
    lb = joint_lower_bound(obj, lo, hi)
    assert assert_below_S("decay", obj, t, y, lo, hi, lb) >= 10
    lo = np.column_stack([pts[:, 0] - 1e-3, pts[:, 1]])
    hi = np.column_stack([pts[:, 0] + 1e-3, pts[:, 1]])
    lb = joint_lower_bound(obj, lo, hi)
    assert assert_below_S("decay", obj, t, y, lo, hi, lb) >= 10


@pytest.mark.parametrize("scale", [2.0**-1000, 2.0**-1060, 1e150, 1e-150])
def test_tiny_and_huge_magnitudes(scale):
    """a and y scaled by 2**-1000, a subnormal 2**-1060, 1e150 and 1e-150 (S below the
    doubles' range, near 1e300 or near 1e-300): the bound stays below S, positive where
    S is a normal double."""
    t = np.linspace(0.0, 2.0, 7)
    m = MODELS["decay"]
    y = np.asarray(m.func(t=t, a=2.0 * scale, b=0.5), dtype=float)
    y = y * (1 + np.random.default_rng(2).uniform(-1e-2, 1e-2, t.size))
    obj = _Objective(m, Data({"t": t}, y=y))
    rng = np.random.default_rng(3)
    a_lo = rng.uniform(1.0, 3.0, 30) * scale
    b_lo = rng.uniform(0.0, 1.0, 30)
    for w in (1e-1, 1e-4):
        lo = np.column_stack([a_lo, b_lo])
        hi = np.column_stack([a_lo * (1 + w), b_lo + w])
        lb = joint_lower_bound(obj, lo, hi)
        checked = assert_below_S("decay", obj, t, y, lo, hi, lb)
        assert not np.isnan(lb).any()
        if scale < 1e-300:      # S < 1e-600: no positive double is a lower bound
            assert not (lb > 0).any()
        else:
            assert checked == 30 and (lb > 0).all()


@pytest.mark.parametrize("name, a_lo, a_hi, t_max", [
    ("root", 3.0 + 1e-12, 3.5, 3.0),   # sqrt(a - t): a - t reaches 1e-12 (finite bound)
    ("root", 3.0, 3.5, 3.0),           # ... reaches 0: not twice differentiable
    ("root", 2.9, 3.5, 3.0),           # ... below 0: S undefined in part of the box
    ("logm", 1e-300, 1.0, 2.0),        # log(a t) near 0
    ("logm", -1e-300, 1.0, 2.0),       # ... the box reaches below 0
    ("pole", 3.0 + 1e-9, 3.1, 3.0),    # b / (a - t) next to its pole
    ("pole", 2.9, 3.1, 3.0),           # ... across it
    ("kink", 1.0 - 1e-9, 1.0 + 1e-9, 3.0),  # abs at its kink at a data point
    ("kink", 3.0, 3.5, 3.0),           # ... the kink on the box's face
])
def test_near_the_edges_of_smoothness(name, a_lo, a_hi, t_max):
    """Boxes reaching, crossing or touching where f is not twice differentiable: -inf,
    or a bound below S wherever S is defined in the box."""
    t = np.linspace(0.5, t_max, 6)
    if name == "kink":
        t = np.array([0.0, 1.0, 2.0, 3.0])
    m = MODELS[name]
    truth = {"root": (4.0, 0.5), "logm": (0.5, 1.0), "pole": (3.5, 1.0), "kink": (1.2, 1.0)}
    y = np.asarray(m.func(t=t, **dict(zip(m.params, truth[name]))), dtype=float) + 0.01
    obj = _Objective(m, Data({"t": t}, y=y))
    lo = np.array([[a_lo, 0.0], [a_lo, 0.9], [a_lo, -1.0]])
    hi = np.array([[a_hi, 2.0], [a_lo + (a_hi - a_lo) * 1e-3, 1.1], [a_hi, -0.5]])
    lb = joint_lower_bound(obj, lo, hi)
    assert not np.isnan(lb).any()
    rng = np.random.default_rng(4)
    for b in range(lo.shape[0]):
        a0, a1 = lo[b, 0], hi[b, 0]
        crosses = {"root": a0 <= t.max(), "logm": a0 <= 0,
                   "pole": bool(np.any((a0 <= t) & (t <= a1))),
                   "kink": bool(np.any((a0 <= t) & (t <= a1)))}[name]
        if crosses:
            assert lb[b] == -np.inf, (name, lo[b], hi[b], lb[b])
            continue
        for p in points_of(rng, lo[b], hi[b]):
            s = exact_S(MP_F[name], t, y, p)
            assert MP(float(lb[b])) <= s, (name, lo[b], hi[b], p, lb[b], s)


def test_every_curvature_rule_at_once():
    """atan2, tanh, cosh, tan, a quotient, sinh, atan, a negative pown, log and sqrt in one
    model (the Hessian records the bound's remainder relies on), boxes of several widths
    around noisy data's generating point and at random: below S exactly, positive on some."""
    t = np.linspace(0.1, 1.5, 10)
    y = np.asarray(mixture.func(t=t, a=0.8, b=0.4, c=-0.6), dtype=float)
    y = y + np.random.default_rng(15).uniform(-0.02, 0.02, t.size)
    obj = _Objective(mixture, Data({"t": t}, y=y))
    rng = np.random.default_rng(16)
    centres = np.vstack([np.array([0.8, 0.4, -0.6]) + rng.uniform(-0.05, 0.05, (20, 3)),
                         rng.uniform([-1, -1, -2], [2, 2, 0], (20, 3))])
    positive = 0
    for w in (1e-1, 1e-3, 1e-6):
        lo, hi = centres - w, centres + w
        lb = joint_lower_bound(obj, lo, hi)
        positive += int((lb > 0).sum())
        assert_below_S("mixture", obj, t, y, lo, hi, lb)
    assert positive >= 20


def test_a_smoothed_kink_whose_curvature_is_1e100():
    """sqrt(b^2 + 1e-200): twice differentiable everywhere, |b| to 1e-100, curvature
    1e100 at b = 0: boxes straddling, touching and near b = 0, at widths 1e-90 to 1."""
    t = np.linspace(0.5, 2.0, 5)
    y = 0.7 * t + 0.3 * np.array([1.0, -1.0, 1.0, -1.0, 1.0])
    obj = _Objective(smoothed_kink, Data({"t": t}, y=y))
    los, his = [], []
    for w in (1.0, 1e-3, 1e-50, 1e-90):
        for b0 in (-w, -w / 2, 0.0, w / 3, 2 * w):
            for a0 in (0.5, 0.7, 0.9):
                los.append([a0 - 0.01 * w, b0])
                his.append([a0 + 0.01 * w, b0 + w])
    lo, hi = np.array(los), np.array(his)
    lb = joint_lower_bound(obj, lo, hi)
    assert not np.isnan(lb).any()
    assert assert_below_S("smoothed_kink", obj, t, y, lo, hi, lb) >= 10


def test_a_perfect_fit_gets_no_positive_bound_on_boxes_holding_the_truth():
    """y = f(t, p*) exactly representable (a linear-in-b model at dyadic points): every box
    holding p* has S min = 0, so the bound must not be positive."""
    t = np.array([0.0, 0.5, 1.0, 2.0, 4.0])
    obj, y = make("square_a", t, (1.5, -0.25))
    assert exact_S(MP_F["square_a"], t, y, (1.5, -0.25)) == 0
    rng = np.random.default_rng(5)
    for w in (1.0, 1e-3, 1e-9, 0.0):
        off = rng.uniform(0, 1, (20, 2)) * w
        lo = np.array([1.5, -0.25]) - off
        hi = np.array([1.5, -0.25]) + rng.uniform(0, 1, (20, 2)) * w
        lb = joint_lower_bound(obj, lo, hi)
        assert not (lb > 0).any(), (w, lb.max())


@model(inputs=["t"], params=["a", "b"])
def line(t, a, b):
    return a * t + b


def test_a_perfect_fit_to_decimal_data_that_no_double_holds():
    """y = 0.1 t + 0.3 at decimal t, as Decimals (the exact line: S = 0 at a = 0.1, b = 0.3,
    which are not doubles): point boxes at the nearest doubles have S ~ 1e-33 > 0 and the
    bound must stay below it; boxes straddling (0.1, 0.3) must have no positive bound."""
    t_text = ["0.5", "1.5", "2.25", "3.1", "4.7"]
    y_text = [str(Decimal("0.1") * Decimal(v) + Decimal("0.3")) for v in t_text]
    obj = _Objective(line, Data({"t": [Decimal(v) for v in t_text]},
                                y=[Decimal(v) for v in y_text]))
    a0, b0 = 0.1, 0.3
    pts = np.array([[np.nextafter(a0, s_a), np.nextafter(b0, s_b)]
                     for s_a in (0, 1) for s_b in (0, 1)] + [[a0, b0]])
    lb = joint_lower_bound(obj, pts, pts.copy())
    for p, b in zip(pts, lb):
        s = exact_S(MP_F["line"], t_text, y_text, p)
        assert 0 < s < 1e-28
        assert MP(float(b)) <= s, (p, b, s)
    for w in (0.0, 1e-17, 1e-12, 1e-3):
        lo = np.array([[np.nextafter(a0, 0) - w, np.nextafter(b0, 0) - w]])
        hi = np.array([[np.nextafter(a0, 1) + w, np.nextafter(b0, 1) + w]])
        assert not joint_lower_bound(obj, lo, hi)[0] > 0, w


def test_collinear_columns_and_sign_changing_residuals():
    """(a + b) t + c e^-t: the columns of a and b are equal (A singular), the data chosen so
    the residuals change sign along t; the bound stays below S, and is positive away from
    the valley a + b = const."""
    t = np.linspace(-2.0, 2.0, 9)
    obj, y = make("collinear", t, (1.0, 0.5, 0.3))
    y = y + 0.05 * np.sign(np.sin(3 * t))
    obj = _Objective(collinear, Data({"t": t}, y=y))
    rng = np.random.default_rng(6)
    c0 = rng.uniform(-1, 2, (40, 3))
    for w in (1e-1, 1e-5):
        lo, hi = c0 - w, c0 + w
        lb = joint_lower_bound(obj, lo, hi)
        assert (lb > 0).sum() >= 20
        assert_below_S("collinear", obj, t, y, lo, hi, lb, extra=[c0[0]])
    # boxes along the valley: a + b = 1.5 exactly
    a = rng.uniform(-5, 5, 20)
    ctr = np.column_stack([a, 1.5 - a, np.full(20, 0.3)])
    lb = joint_lower_bound(obj, ctr - 1e-4, ctr + 1e-4)
    assert_below_S("collinear", obj, t, y, ctr - 1e-4, ctr + 1e-4, lb)


def test_one_measurement_and_one_parameter():
    """N = 1 (every box meeting a + ... is a zero of the single residual) and n = 1."""
    t = np.array([0.7])
    obj, y = make("decay", t, (2.0, 0.3))
    y = y + 0.125
    obj = _Objective(decay, Data({"t": t}, y=y))
    rng = np.random.default_rng(7)
    c0 = np.column_stack([rng.uniform(0, 4, 40), rng.uniform(0, 1, 40)])
    for w in (1.0, 1e-2, 1e-6):
        lo, hi = c0 - w, c0 + w
        lb = joint_lower_bound(obj, lo, hi)
        assert_below_S("decay", obj, t, y, lo, hi, lb)
    t = np.linspace(0.1, 3.0, 8)
    obj, y = make("one", t, (1.3,), noise=0.02)
    c0 = rng.uniform(-3, 3, (60, 1))
    for w in (1e-1, 1e-3, 1e-7):
        lo, hi = c0 - w, c0 + w
        lb = joint_lower_bound(obj, lo, hi)
        assert (lb > 0).sum() >= 30
        assert_below_S("one", obj, t, y, lo, hi, lb)


def test_nan_regions_give_no_bound():
    """sqrt(a - t) where a - t < 0 in all or part of the box, log(a t) with a <= 0
    throughout: -inf, never NaN."""
    t = np.linspace(0.5, 3.0, 6)
    obj, y = make("root", t, (4.0, 0.5))
    lb = joint_lower_bound(obj, np.array([[-5.0, 0.0], [0.0, 0.0]]),
                           np.array([[-4.0, 1.0], [3.2, 1.0]]))
    assert (lb == -np.inf).all()
    obj, y = make("logm", t, (0.5, 1.0))
    lb = joint_lower_bound(obj, np.array([[-2.0, 0.0], [-1.0, 0.0]]),
                           np.array([[-1.0, 1.0], [0.0, 1.0]]))
    assert (lb == -np.inf).all()


def test_vector_model_through_stack_outputs():
    """Two outputs stacked as N m rows: the bound below the exact sum over both outputs."""
    t = np.linspace(0.0, 2.0, 6)
    u, v = pair.func(t=t, a=1.5, b=0.8)
    rng = np.random.default_rng(8)
    Y = np.column_stack([u, v]) + rng.uniform(-0.01, 0.01, (6, 2))
    scalar, flat = stack_outputs(pair, Data({"t": t}, y={"u": Y[:, 0], "v": Y[:, 1]}))
    obj = _Objective(scalar, flat)
    c0 = np.column_stack([rng.uniform(0, 3, 30), rng.uniform(0, 2, 30)])
    for w in (1e-1, 1e-5):
        lo, hi = c0 - w, c0 + w
        lb = joint_lower_bound(obj, lo, hi)
        assert (lb > 0).sum() >= 15
        for b in np.flatnonzero(np.isfinite(lb)):
            for p in points_of(rng, lo[b], hi[b], 3):
                a, k = MP(float(p[0])), MP(float(p[1]))
                s = sum((MP(float(Y[i, 0])) - a * mpmath.exp(-k * MP(float(t[i])))) ** 2
                        + (MP(float(Y[i, 1])) - a * mpmath.sin(k * MP(float(t[i])))) ** 2
                        for i in range(6))
                assert MP(float(lb[b])) <= s


def test_decimal_inputs_and_data_that_are_not_doubles():
    """t and y as decimals that no double equals (interval leaves, enclosures of y): S at
    the exact decimals; boxes next to the pole of b / (a - t)."""
    t_text = ["0.1", "0.3", "0.7", "1.1", "1.3"]
    y_text = ["0.71", "0.83", "1.11", "1.67", "2.2"]
    obj = _Objective(pole, Data({"t": [Decimal(v) for v in t_text]},
                                y=[Decimal(v) for v in y_text]))
    rng = np.random.default_rng(9)
    a0 = rng.uniform(1.3 + 1e-6, 2.5, 40)
    b0 = rng.uniform(0.0, 2.0, 40)
    for w in (1e-2, 1e-6):
        lo = np.column_stack([a0, b0])
        hi = np.column_stack([a0 + w, b0 + w])
        lb = joint_lower_bound(obj, lo, hi)
        assert (lb > 0).sum() >= 10
        assert_below_S("pole", obj, t_text, y_text, lo, hi, lb)


@pytest.mark.parametrize("kind", ["random", "negated", "huge", "subnormal", "ones", "zero",
                                  "one_huge"])
def test_any_weight_vector_keeps_the_bound_rigorous(kind, monkeypatch):
    """_weights monkeypatched to deliberately bad v: the bound may loosen or vanish, never
    exceed S."""
    t = np.linspace(0.0, 3.0, 9)
    obj, y = make("decay", t, (2.0, 0.7), noise=0.05)
    good = joint_bound._weights

    def bad(a, grad_c, d, ok):
        v = good(a, grad_c, d, ok)
        rng = np.random.default_rng(11)
        if kind == "random":
            return rng.normal(size=v.shape)
        if kind == "negated":
            return -v
        if kind == "huge":
            return v * 1e300
        if kind == "subnormal":
            return v * 1e-315
        if kind == "ones":
            return np.ones_like(v)
        if kind == "zero":
            return np.zeros_like(v)
        v = v.copy()
        v[:, 0] = 1e307
        return v

    monkeypatch.setattr(joint_bound, "_weights", bad)
    rng = np.random.default_rng(12)
    c0 = np.column_stack([rng.uniform(0.5, 4, 40), rng.uniform(0, 2, 40)])
    for w in (1e-1, 1e-4):
        lo, hi = c0 - w, c0 + w
        lb = joint_lower_bound(obj, lo, hi)
        assert not np.isnan(lb).any()
        assert_below_S("decay", obj, t, y, lo, hi, lb)
        if kind == "zero":
            assert (lb == -np.inf).all()


@model(inputs=["t"], params=["a", "b"])
def growth(t, a, b):
    return a * exp(b * t)


GROWTH = (np.array([0.1, 0.1, 0.1]), np.array([1.0, 2.0, 3.0]))
GROWTH_BOX = {"a": (-100, 100), "b": (7060, 7070)}    # exp(b t) up to about 1e307: finite

def test_overflowing_linearisation_gives_no_bound_rather_than_an_error():
    """The joint bound of the box where A overflows (df/da = exp(b t) ~ 6.7e306 at the
    centre times a's width 200): -inf (or a bound below S = 2 at every point, S's minimum
    over the box). Was a FINDING: the weights came out NaN and iv.IntervalArray raised
    ValueError('interval bounds must not be NaN') on global_lsq's first box."""
    t, y = GROWTH
    obj = _Objective(growth, Data({"t": t}, y=y))
    lo = np.array([[GROWTH_BOX["a"][0], GROWTH_BOX["b"][0]]], dtype=float)
    hi = np.array([[GROWTH_BOX["a"][1], GROWTH_BOX["b"][1]]], dtype=float)
    lb = joint_lower_bound(obj, lo, hi)
    assert lb[0] == -np.inf or lb[0] <= 2.0


def test_search_whose_first_box_overflows_the_linearisation():
    """global_lsq on the same problem: min S = 2 exactly (three equal t, y = 1, 2, 3: the
    best constant is 2, reached at a = 2 exp(-b t)); the enclosure must hold it."""
    t, y = GROWTH
    res = global_lsq(growth, Data({"t": t}, y=y), GROWTH_BOX, max_boxes=2000)
    assert float(res.minimum.lo) <= 2.0 <= float(res.minimum.hi)



def test_search_on_a_box_wider_than_the_largest_double():
    """Straight line through (0, 0.1), (1, 1.2), (2, 1.9) on a in (-1e308, 1e308), whose
    width overflows: S* exactly from the normal equations in Fractions (the doubles exact),
    a = 0.9 and b = 1/6 to rounding. Was a FINDING: NaN weights (0 * inf) raised a
    ValueError on the first box."""
    from fractions import Fraction
    t = np.array([0.0, 1.0, 2.0])
    y = np.array([0.1, 1.2, 1.9])
    ty = [(Fraction(a), Fraction(b)) for a, b in zip(t, y)]
    s_t, s_tt = sum(a for a, _ in ty), sum(a * a for a, _ in ty)
    s_y, s_ty = sum(b for _, b in ty), sum(a * b for a, b in ty)
    det = 3 * s_tt - s_t**2
    a, b = (3 * s_ty - s_t * s_y) / det, (s_tt * s_y - s_t * s_ty) / det
    s_min = sum((yk - a * tk - b) ** 2 for tk, yk in ty)
    res = global_lsq(line, Data({"t": t}, y=y), {"a": (-1e308, 1e308), "b": (-1, 1)},
                     max_boxes=3000)
    assert Fraction(float(res.minimum.lo)) <= s_min <= Fraction(float(res.minimum.hi))


def test_box_least_squares_on_degenerate_batches():
    """A zero, rank one, with NaN rows, and u ranges of zero width: finite u inside the
    ranges wherever A and b are finite."""
    rng = np.random.default_rng(13)
    A = rng.normal(size=(4, 6, 3))
    A[0] = 0.0
    A[1] = np.outer(rng.normal(size=6), [1.0, 1.0, 1.0])
    A[2, 0, 0] = np.nan
    b = rng.normal(size=(4, 6))
    u_lo = np.full((4, 3), -0.5)
    u_hi = np.full((4, 3), 0.5)
    u_lo[3] = u_hi[3] = 0.25
    with np.errstate(all="ignore"):
        u = box_least_squares(A, b, u_lo, u_hi)
    for k in (0, 1, 3):
        assert np.isfinite(u[k]).all()
        assert (u_lo[k] <= u[k]).all() and (u[k] <= u_hi[k]).all()


# --- whole searches -------------------------------------------------------------------------
def test_search_with_two_symmetric_global_minima():
    """a^2 t + b: S depends on a^2 only, minima at +-sqrt(a2*) (closed form: linear least
    squares in (a^2, b)); minimum holds S*, both minimisers are contained."""
    t = np.array([0.0, 1.0, 2.0, 3.0, 4.0])
    y = np.array([0.3, 2.6, 4.4, 6.7, 8.5])
    A = np.column_stack([t, np.ones_like(t)])
    (a2, b), *_ = np.linalg.lstsq(A, y, rcond=None)
    from fractions import Fraction
    # exact least squares in Fractions
    F = [[Fraction(x) for x in row] for row in A]
    Y = [Fraction(v) for v in y]
    n = len(Y)
    s_t = sum(r[0] for r in F)
    s_tt = sum(r[0] ** 2 for r in F)
    s_y = sum(Y)
    s_ty = sum(r[0] * v for r, v in zip(F, Y))
    det = n * s_tt - s_t**2
    a2_exact = (n * s_ty - s_t * s_y) / det
    b_exact = (s_tt * s_y - s_t * s_ty) / det
    s_min = sum((v - a2_exact * r[0] - b_exact) ** 2 for r, v in zip(F, Y))
    res = global_lsq(square_a, Data({"t": t}, y=y), {"a": (-3, 3), "b": (-3, 3)},
                     max_boxes=20000)
    assert res.status == "complete"
    assert Fraction(float(res.minimum.lo)) <= s_min <= Fraction(float(res.minimum.hi))
    root_a = float(mpmath.sqrt(MP(a2_exact.numerator) / MP(a2_exact.denominator)))
    assert res.contains({"a": root_a, "b": float(b_exact)})
    assert res.contains({"a": -root_a, "b": float(b_exact)})


def search_with_a_face(box: dict, face: str):
    """global_lsq on decay data with the unconstrained minimiser at b = 0.7 and ``box``,
    whose face b = ``face`` (decimal text) holds the minimum: (result, a* and S* on that
    face, exact from the 1-d linear least squares there, mpmath)."""
    t = np.linspace(0.0, 3.0, 8)
    y = np.asarray(decay.func(t=t, a=2.0, b=0.7), dtype=float)
    res = global_lsq(decay, Data({"t": t}, y=y), box, max_boxes=20000)
    e = [mpmath.exp(-MP(face) * MP(float(tk))) for tk in t]
    a_star = sum(MP(float(v)) * ek for v, ek in zip(y, e)) / sum(ek * ek for ek in e)
    return res, a_star, sum((MP(float(v)) - a_star * ek) ** 2 for v, ek in zip(y, e))


def test_search_with_the_minimum_on_the_box_face():
    """decay whose unconstrained minimiser has b = 0.7, searched with b in [0, 0.5]: the
    minimum sits on the face b = 0.5, a from the 1-d linear least squares there (exact)."""
    res, a_star, s_face = search_with_a_face({"a": (0, 4), "b": (0, 0.5)}, "0.5")
    assert res.status == "complete"
    assert MP(float(res.minimum.lo)) <= s_face <= MP(float(res.minimum.hi))
    assert res.contains({"a": float(a_star), "b": 0.5})


def test_search_with_the_minimum_on_a_decimal_face_that_no_double_holds():
    """b in ["0.71", 2] (decimal text: the outward box starts below 0.71, the exact range at
    0.71) while the unconstrained minimiser has b = 0.7: the minimum over the exact range is
    on the face b = 0.71 exactly, where S is not stationary (a box holding that face must
    not be dropped by the Krawczyk test or by the joint bound)."""
    res, a_star, s_face = search_with_a_face({"a": (0, 4), "b": ("0.71", 2)}, "0.71")
    assert res.status == "complete"
    assert MP(float(res.minimum.lo)) <= s_face <= MP(float(res.minimum.hi))
    holds = [MP(float(a[0])) <= a_star <= MP(float(a[1]))
             and MP(float(b[0])) <= MP("0.71") <= MP(float(b[1])) for a, b in res.minimizers]
    assert any(holds)


def test_search_on_a_flat_valley_of_minimisers():
    """(a + b) t + c e^-t: S depends on a + b only, every point of a segment of the box is
    a global minimiser; linear least squares in (a + b, c) gives S* exactly (mpmath)."""
    t = np.linspace(0.0, 2.0, 6)
    y = np.array([0.5, 0.9, 1.1, 1.6, 1.9, 2.4])
    mt = [MP(float(v)) for v in t]
    my = [MP(float(v)) for v in y]
    A = mpmath.matrix([[tk, mpmath.exp(-tk)] for tk in mt])
    Y = mpmath.matrix(my)
    sol = mpmath.lu_solve(A.T * A, A.T * Y)
    s_min = sum((yk - sol[0] * tk - sol[1] * mpmath.exp(-tk)) ** 2 for tk, yk in zip(mt, my))
    res = global_lsq(collinear, Data({"t": t}, y=y),
                     {"a": (-1, 2), "b": (-1, 2), "c": (-2, 2)}, rtol=1e-6, xtol=1e-3,
                     max_boxes=60000)
    assert res.status in ("complete", "budget_exhausted")
    assert MP(float(res.minimum.lo)) <= s_min <= MP(float(res.minimum.hi))
    s = float(sol[0])
    for a in (-0.5, 0.25, s / 2, 1.5):
        if -1 <= a <= 2 and -1 <= s - a <= 2:
            assert res.contains({"a": a, "b": s - a, "c": float(sol[1])}), a


@model(inputs=["t"], params=["a", "b"], outputs=["u", "v"])
def two_lines(t, a, b):
    return a * t + b, a - b * t


def test_search_on_a_vector_model_with_a_closed_form_minimum():
    """Two outputs linear in (a, b), y given as decimals that are not doubles: S* from the
    normal equations in 80 digits (the decimals exact); minimum and contains hold it."""
    t_text = ["0.1", "0.4", "0.9", "1.3", "2.2"]
    u_text = ["0.41", "1.07", "1.93", "2.71", "4.42"]
    v_text = ["1.83", "1.41", "0.62", "0.11", "-1.29"]
    rows, rhs = [], []
    for tk, uk, vk in zip(t_text, u_text, v_text):
        rows += [[MP(tk), MP(1)], [MP(1), -MP(tk)]]
        rhs += [MP(uk), MP(vk)]
    A, Y = mpmath.matrix(rows), mpmath.matrix(rhs)
    sol = mpmath.lu_solve(A.T * A, A.T * Y)
    s_min = sum((Y[k] - (A[k, 0] * sol[0] + A[k, 1] * sol[1])) ** 2 for k in range(len(rhs)))
    data = Data({"t": [Decimal(v) for v in t_text]},
                y={"u": [Decimal(v) for v in u_text], "v": [Decimal(v) for v in v_text]})
    res = global_lsq(two_lines, data, {"a": (-5, 5), "b": (-5, 5)}, max_boxes=20000)
    assert res.status == "complete"
    assert MP(float(res.minimum.lo)) <= s_min <= MP(float(res.minimum.hi))
    assert res.contains({"a": float(sol[0]), "b": float(sol[1])})


def test_search_on_a_perfect_fit_and_on_one_measurement_one_parameter():
    """S* = 0 (y from a line at dyadic points): the enclosure starts at 0 and the search
    holds the truth; N = 1, n = 1: sin(a t) = y has the solutions a = asin(y)/t (+ 2 pi k /
    t) inside the box, S* = 0 at each."""
    t = np.array([0.0, 0.5, 1.0, 2.0, 4.0])
    y = 1.5 * t - 0.25
    res = global_lsq(line, Data({"t": t}, y=y), {"a": (-4, 4), "b": (-4, 4)}, tol=1e-20)
    assert res.status == "complete"
    assert float(res.minimum.lo) == 0.0
    assert res.contains({"a": 1.5, "b": -0.25})
    res = global_lsq(one, Data({"t": [2.0]}, y=[0.5]), {"a": (-4, 4)}, tol=1e-20,
                     max_boxes=20000)
    assert float(res.minimum.lo) == 0.0
    roots = [(mpmath.asin(MP("0.5")) + 2 * mpmath.pi * k) / 2 for k in range(-2, 3)]
    roots += [(mpmath.pi - mpmath.asin(MP("0.5")) + 2 * mpmath.pi * k) / 2
              for k in range(-2, 3)]
    inside = [float(r) for r in roots if -4 <= r <= 4]
    assert len(inside) == 5
    for r in inside:
        assert res.contains({"a": r}), r


@model(inputs=["t"], params=["a", "b"])
def unused_b(t, a, b):
    return a * t + (b - b)


def test_search_with_a_parameter_S_does_not_depend_on():
    """f = a t + (b - b) (a parameter that cancels: the interval b - b is not 0, its
    derivatives are): S* from the 1-d normal equation (Fractions), every b a
    minimiser."""
    from fractions import Fraction
    t = np.array([0.5, 1.0, 2.0, 3.0])
    y = np.array([0.6, 0.9, 2.2, 2.9])
    ft, fy = [Fraction(v) for v in t], [Fraction(v) for v in y]
    a = sum(p * q for p, q in zip(ft, fy)) / sum(p * p for p in ft)
    s_min = sum((q - a * p) ** 2 for p, q in zip(ft, fy))
    res = global_lsq(unused_b, Data({"t": t}, y=y), {"a": (-3, 3), "b": (-1, 1)},
                     xtol=1e-4, max_boxes=20000)
    assert Fraction(float(res.minimum.lo)) <= s_min <= Fraction(float(res.minimum.hi))
    for b in (-1.0, -0.3, 0.0, 0.77, 1.0):
        assert res.contains({"a": float(a), "b": b}), b


def test_search_with_the_minimum_next_to_the_domain_edge_of_sqrt():
    """sqrt(a - t) + b, data from a = 3 + 2**-20 with t up to 3 (at the minimiser sqrt's
    argument is 2**-20 at the last point, its curvature ~ 1e9) and the search range reaching
    a < 3 where S is undefined: minimum.lo stays below S at the generating point (exact),
    and the minimiser boxes hold the least-squares point."""
    t = np.linspace(0.5, 3.0, 6)
    a_true = 3.0 + 2.0**-20
    y = np.asarray(root.func(t=t, a=a_true, b=0.5), dtype=float)
    y = y + np.array([1e-4, -2e-4, 1e-4, 3e-4, -1e-4, 0.0])
    obj = _Objective(root, Data({"t": t}, y=y))
    p_loc = constrained_minimiser(obj, np.array([3.0 + 2.0**-30, 0.0]), np.array([4.0, 1.0]))
    res = global_lsq(root, Data({"t": t}, y=y), {"a": (2.5, 4), "b": (0, 1)},
                     max_boxes=40000)
    s_loc = exact_S(MP_F["root"], t, y, p_loc)
    assert res.status == "complete"
    assert MP(float(res.minimum.lo)) <= s_loc
    assert MP(float(res.minimum.lo)) <= exact_S(MP_F["root"], t, y, (a_true, 0.5))
    near = [np.all((box[:, 0] - 1e-6 <= p_loc) & (p_loc <= box[:, 1] + 1e-6))
            for box in res.minimizers]
    assert any(near)


def test_every_filed_box_carries_a_bound_below_S(monkeypatch):
    """Record (lo, hi, lb) of every box the search files after discarding, face reduction,
    residual contraction and Krawczyk narrowing (_Search._finish_or_halve's arguments: the
    halves inherit lb) on decay with its minimum on the face b = 0.5; lb <= S exactly at
    the points of a sample of them."""
    t = np.linspace(0.0, 3.0, 8)
    y = np.asarray(decay.func(t=t, a=2.0, b=0.7), dtype=float) + 0.01 * np.sin(7 * t)
    filed = []
    original = glsq._Search._finish_or_halve

    def record(self, lo, hi, lb):
        filed.append((lo.copy(), hi.copy(), lb.copy()))
        return original(self, lo, hi, lb)

    monkeypatch.setattr(glsq._Search, "_finish_or_halve", record)
    res = global_lsq(decay, Data({"t": t}, y=y), {"a": (0, 4), "b": (0, 0.5)},
                     max_boxes=20000, batch=64)
    assert res.status == "complete"
    lo = np.concatenate([f[0] for f in filed])
    hi = np.concatenate([f[1] for f in filed])
    lb = np.concatenate([f[2] for f in filed])
    finite = np.flatnonzero(np.isfinite(lb) & (lb > 0))
    assert finite.size >= 10
    on_face = np.flatnonzero(np.isfinite(lb) & (lo[:, 1] == 0.5) & (hi[:, 1] == 0.5))
    assert on_face.size >= 1          # the monotonicity test reduced boxes to the face
    pick = finite[np.linspace(0, finite.size - 1, min(finite.size, 60)).astype(int)]
    pick = np.concatenate([pick, on_face[:20]])
    rng = np.random.default_rng(14)
    for b in pick:
        for p in points_of(rng, lo[b], hi[b], 2):
            s = exact_S(MP_F["decay"], t, y, p)
            assert MP(float(lb[b])) <= s, (lo[b], hi[b], p, lb[b], s)
