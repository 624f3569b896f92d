"""Inner boxes hold only feasible points: checked with exact rational arithmetic.

Random problems (few parameters, random y, error bounds such as 0.1 or 1/3 that are no
doubles, asymmetric errors, interval data, decimal text given as enclosures, interval
inputs, q outliers) are solved on both paths, the C contractor and the numpy one, and every
checked inner box is verified with ``fractions.Fraction`` against the EXACT data (the reals
the given numbers denote, not their float roundings): lo_k <= f(t_k, p) <= hi_k on both
sides of every bound.

The test models are monotone in each parameter and in the input for fixed values of the
others (on the boxes used), so the range of f over a box (times an input interval) is
attained at its corners: for q = 0 the corner check is a proof that every point of the box
is feasible. With q > 0 a point may fail a different measurement from its neighbours, so
the corners and random points of each box are checked, each for at least N - q
measurements. The outer side is checked too: where the exact data hold at the true
parameter (decided exactly), it lies in an outer box.
"""

from __future__ import annotations

import importlib
from contextlib import nullcontext
from decimal import Decimal
from fractions import Fraction
from itertools import product
from unittest import mock

import numpy as np
import pytest
from hypothesis import given, strategies as st

from boundfit import Data, feasible_set, model, sqrt
from boundfit import interval as iv
from paths import needs_tape
from strategies import examples

sivia = importlib.import_module("boundfit.paving.sivia")


# --- the models and their exact values ---------------------------------------------------
@model(inputs=["t"], params=["a", "b"])
def line(t, a, b):
    return a * t + b


@model(inputs=["t"], params=["a", "b"])
def bilinear(t, a, b):
    return a * b * t + a - b


@model(inputs=["t"], params=["a", "b"])
def homographic(t, a, b):
    return (a * t + 1) / (b - t)


@model(inputs=["t"], params=["a", "b"])
def root(t, a, b):
    return sqrt(a * t - b) + a


def _in_rational(value: Fraction, lo: Fraction, hi: Fraction) -> bool:
    return lo <= value <= hi


def _in_root(t: Fraction, a: Fraction, b: Fraction, lo: Fraction, hi: Fraction) -> bool:
    """lo <= sqrt(a t - b) + a <= hi exactly (and a t - b >= 0), by comparing squares."""
    u = a * t - b
    if u < 0:
        return False
    low, high = lo - a, hi - a        # sqrt(u) in [low, high]
    return high >= 0 and (low <= 0 or u >= low * low) and u <= high * high


CASES = {   # model, box, input range, exact membership test lo <= f(t, a, b) <= hi
    "line": (line, {"a": (-2.0, 3.0), "b": (-1.0, 4.0)}, (-2.0, 3.0),
             lambda t, a, b, lo, hi: _in_rational(a * t + b, lo, hi)),
    "bilinear": (bilinear, {"a": (0.0, 2.0), "b": (-1.0, 1.0)}, (0.5, 3.0),
                 lambda t, a, b, lo, hi: _in_rational(a * b * t + a - b, lo, hi)),
    "homographic": (homographic, {"a": (-1.0, 2.0), "b": (4.0, 8.0)}, (0.5, 3.0),
                    lambda t, a, b, lo, hi: _in_rational((a * t + 1) / (b - t), lo, hi)),
    "root": (root, {"a": (0.5, 3.0), "b": (-1.0, 1.0)}, (0.5, 3.0), _in_root),
}


def f_float(name: str, t: float, a: float, b: float) -> float:
    if name == "line":
        return a * t + b
    if name == "bilinear":
        return a * b * t + a - b
    if name == "homographic":
        return (a * t + 1) / (b - t)
    return float(np.sqrt(max(a * t - b, 0.0))) + a


# --- random problems ---------------------------------------------------------------------
ERRORS = [0.1, 1.0 / 3.0, 0.05, 0.3, 2.0 / 3.0, 1e-3, 0.25]


def _number(draw, value: float, form: str):
    """``value`` as the user may give it: the float, its decimal text (an enclosure), or a
    nearby Fraction; returns (what Data gets, its exact value)."""
    if form == "float":
        return value, Fraction(value)
    if form == "text":
        text = f"{value:.6g}"
        return iv.enclose([text]), Fraction(Decimal(text))
    frac = Fraction(value).limit_denominator(draw(st.sampled_from([3, 7, 1000, 10**9])))
    return frac, frac


def _column(draw, values, form):
    """A column of numbers: Data's argument and the exact values."""
    given_, exact = zip(*(_number(draw, v, form) for v in values))
    if form == "text":
        given_ = iv.concatenate(list(given_))
    else:
        given_ = list(given_)
    return given_, list(exact)


@st.composite
def problems(draw):
    name = draw(st.sampled_from(sorted(CASES)))
    mdl, box, (t_min, t_max), _ = CASES[name]
    n = draw(st.integers(1, 5))
    q = draw(st.integers(0, min(2, n - 1)))
    a = draw(st.floats(*box["a"]))
    b = draw(st.floats(*box["b"]))
    t = [draw(st.floats(t_min, t_max).map(lambda x: round(x, 3))) for _ in range(n)]
    t_form = draw(st.sampled_from(["float", "float", "text"]))
    t_given, t_exact = _column(draw, t, t_form)
    kind = draw(st.sampled_from(["symmetric", "per_measurement", "asymmetric", "interval"]))
    form = draw(st.sampled_from(["float", "text", "fraction"]))
    E = [draw(st.sampled_from(ERRORS)) for _ in range(n)]
    noise = [draw(st.floats(-1.2, 1.2)) * e for e in E]
    f = [f_float(name, tk, a, b) for tk in t]
    wrong = draw(st.sets(st.integers(0, n - 1), max_size=q))
    y = [fk + nk + (5.0 if k in wrong else 0.0) for k, (fk, nk) in enumerate(zip(f, noise))]
    if kind == "interval":
        lo_given, lo_exact = _column(draw, [yk - ek for yk, ek in zip(y, E)], form)
        if form == "fraction":          # coarse fractions of y - E and y + E may cross
            hi_given = hi_exact = [lo + Fraction(2 * ek) for lo, ek in zip(lo_exact, E)]
        else:
            hi_given, hi_exact = _column(draw, [yk + ek for yk, ek in zip(y, E)], form)
        data = Data(inputs={"t": t_given}, y_lo=lo_given, y_hi=hi_given)
        targets = list(zip(lo_exact, hi_exact))
    else:
        y_given, y_exact = _column(draw, y, form)
        if kind == "symmetric":
            e_given, e_exact = _column(draw, E[:1], form)
            data = Data(inputs={"t": t_given}, y=y_given, error=e_given[0] if form != "text"
                        else e_given)
            targets = [(yk - e_exact[0], yk + e_exact[0]) for yk in y_exact]
        elif kind == "per_measurement":
            e_given, e_exact = _column(draw, E, form)
            data = Data(inputs={"t": t_given}, y=y_given, error=e_given)
            targets = [(yk - ek, yk + ek) for yk, ek in zip(y_exact, e_exact)]
        else:
            lo_given, lo_exact = _column(draw, [-0.5 * e for e in E], form)
            hi_given, hi_exact = _column(draw, E, form)
            data = Data(inputs={"t": t_given}, y=y_given, error=(lo_given, hi_given))
            targets = [(yk - h, yk - lo) for yk, lo, h in zip(y_exact, lo_exact, hi_exact)]
    t_ranges = [(Fraction(lo), Fraction(hi)) for lo, hi in
                zip(*(np.broadcast_to(getattr(data.inputs["t"], side, data.inputs["t"]), (n,))
                      for side in ("lo", "hi")))]
    if t_form == "float":
        assert [lo for lo, _ in t_ranges] == t_exact
    width = max(hi - lo for lo, hi in box.values())
    eps = width * draw(st.sampled_from([0.04, 0.015]))
    return name, data, q, targets, t_ranges, (a, b), eps


# --- the exact checks ---------------------------------------------------------------------
def satisfied(name, point, targets, t_ranges) -> int:
    """How many measurements hold at ``point`` exactly, for every input in its range."""
    inside = CASES[name][3]
    a, b = (Fraction(float(v)) for v in point)
    return sum(all(inside(t, a, b, lo, hi) for t in set(t_range))
               for (lo, hi), t_range in zip(targets, t_ranges))


def boxes_to_check(res, rng, limit=40):
    """The inner boxes that touch a boundary box (where a rounding error would show), and
    a few others; at most ``limit``."""
    inner, boundary = res.inner, res.boundary
    if inner.shape[0] == 0:
        return inner
    if boundary.shape[0]:
        touch = np.all((inner[:, None, :, 0] <= boundary[None, :, :, 1])
                       & (boundary[None, :, :, 0] <= inner[:, None, :, 1]), axis=2).any(axis=1)
    else:
        touch = np.zeros(inner.shape[0], dtype=bool)
    near, far = np.flatnonzero(touch), np.flatnonzero(~touch)
    pick = np.concatenate([rng.permutation(near)[:limit - 8], rng.permutation(far)[:8]])
    return inner[pick]


def check_inner(name, res, q, targets, t_ranges, rng):
    n = len(targets)
    for box in boxes_to_check(res, rng):
        corners = list(product(*box))
        points = corners if q == 0 else corners + list(
            box[:, 0] + (box[:, 1] - box[:, 0]) * rng.random((6, 2)))
        for point in points:
            ok = satisfied(name, point, targets, t_ranges)
            assert ok >= n - q, (f"point {[float(v) for v in point]} of inner box "
                                 f"{box.tolist()} satisfies {ok} of {n} measurements (q={q})")


def check_truth_in_outer(name, res, q, targets, t_ranges, truth):
    """Where the true parameter fits at least N - q measurements exactly for some input of
    each range (an end of it), it is in an outer box."""
    inside = CASES[name][3]
    a, b = Fraction(float(truth[0])), Fraction(float(truth[1]))
    ok = sum(any(inside(t, a, b, lo, hi) for t in set(t_range))
             for (lo, hi), t_range in zip(targets, t_ranges))
    if ok >= len(targets) - q:
        outer = res.outer
        hit = np.all((outer[:, :, 0] <= truth) & (truth <= outer[:, :, 1]), axis=1)
        assert hit.any(), f"the true parameter {truth} is feasible but in no outer box"


def numpy_path(on: bool):
    return mock.patch.object(sivia, "compile_tape", lambda *a, **k: None) if on else nullcontext()


@pytest.mark.parametrize("compiled", [True, False])
@examples(40)
@given(problems(), st.integers(0, 2**32 - 1))
def test_inner_boxes_are_feasible_exactly(compiled, problem, seed):
    name, data, q, targets, t_ranges, truth, eps = problem
    mdl, box, _, _ = CASES[name]
    with numpy_path(not compiled):
        res = feasible_set(mdl, data, box=box, eps=eps, outliers=q)
    assert res.status == "complete"
    rng = np.random.default_rng(seed)
    check_inner(name, res, q, targets, t_ranges, rng)
    check_truth_in_outer(name, res, q, targets, t_ranges, np.array(truth))


@needs_tape
def test_the_c_contractor_runs_these_models():
    """The compiled path really is the C one for every test model."""
    data = Data(inputs={"t": [1.0, 2.0]}, y=[1.0, 2.0], error=0.1)
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    for mdl, _, _, _ in CASES.values():
        side = sivia._Constraints.make(mdl, data.inputs, targets, 0, np.ones(2))
        assert side.tape is not None, mdl.name


@pytest.mark.parametrize("compiled", [True, False])
def test_the_issue_example(compiled):
    """p * 1 within 0.1 of 1: the inner boxes start at 0.9 (the double above 1 - 0.1),
    not at 0.8999999999999999, which is more than 0.1 away from 1."""
    @model(inputs=["t"], params=["p"])
    def g(t, p):
        return p * t

    with numpy_path(not compiled):
        res = feasible_set(g, Data(inputs={"t": [1.0]}, y=[1.0], error=0.1),
                           box={"p": (0.5, 0.95)}, eps=1e-3)
    assert res.inner.shape[0] > 0
    for lo in res.inner[:, 0, 0]:
        assert abs(1 - Fraction(float(lo))) <= Fraction(0.1)
    assert res.inner[:, 0, 0].min() == 0.9
    lo, hi = res.hull()["p"]
    assert Fraction(lo) <= 1 - Fraction(0.1) and hi == 0.95


@pytest.mark.parametrize("compiled", [True, False])
def test_inner_target_empty_where_no_double_is_feasible(compiled):
    """y_lo = y_hi = 1/3: no double p has p = 1/3, so no inner box, and the outer hull
    holds 1/3."""
    @model(inputs=["t"], params=["p"])
    def level(t, p):
        return p + 0 * t

    data = Data(inputs={"t": [0.0, 1.0]}, y_lo=[Fraction(1, 3)] * 2, y_hi=[Fraction(1, 3)] * 2)
    with numpy_path(not compiled):
        res = feasible_set(level, data, box={"p": (0.0, 1.0)}, eps=1e-6)
    assert res.inner.shape[0] == 0
    lo, hi = res.hull()["p"]
    assert Fraction(lo) < Fraction(1, 3) < Fraction(hi)


@pytest.mark.parametrize("a_range", [("0.1", 1), (Fraction(1, 3), Fraction(2, 3)),
                                     (Fraction(1, 3), Fraction(1, 3)), (0.1, "0.7")])
def test_inner_boxes_lie_in_the_exact_search_box(a_range):
    """A decimal or rational search range is rounded outward for the outer side; inner
    boxes must still lie in the exact range (S is a subset of it), whatever the data
    allow: here every point of the box is consistent with the data."""
    @model(inputs=["t"], params=["a", "b"])
    def line(t, a, b):
        return a * t + b

    data = Data(inputs={"t": [1.0, 2.0]}, y=[1.0, 2.0], error=100)
    res = feasible_set(line, data, box={"a": a_range, "b": (0, 1)}, eps=0.25)
    lo, hi = (Fraction(str(v)) if isinstance(v, str) else Fraction(v) for v in a_range)
    assert all(lo <= Fraction(float(b[0, 0])) and Fraction(float(b[0, 1])) <= hi
               for b in res.inner)
    outer = res.outer
    assert Fraction(float(outer[:, 0, 0].min())) <= lo
    assert hi <= Fraction(float(outer[:, 0, 1].max()))
