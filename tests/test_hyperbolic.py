"""sinh, cosh, tanh and their reverses (boundfit.interval.hyperbolic) against the ITF1788
vectors and mpmath.

* ITF1788: the sinh, cosh, tanh vectors of tests/data/itf1788_extra.json (made and checked
  against mpmath by tests/data/make_itf1788_extra.py); with BOUNDFIT_ITF1788_LGPL_EXTRA
  naming the file its ``--lgpl`` option writes, the fi_lib and mpfi ones too. Every result
  must contain the expected (tightest) one and be at most ALLOWED_ULPS wider per side.
  The coshRev vectors are run by tests/test_reverse.py (test_itf1788_cosh_rev).
* Forward properties (hypothesis): for intervals of every kind (empty, entire, half-lines,
  huge, subnormal, signed zeros, the overflow edge, tanh's plateau), the exact value at
  points of X (mpmath point functions) lies in f(X), and each bound is within ALLOWED_ULPS
  of the tightest bound of the exact hull.
* Reverse properties: every sampled point p of X with f(p) in C (decided with mpmath),
  endpoints included, and the ends of the exact preimage hull lie in f_rev(C, X); the result
  lies in X and in the hull of X meeting each piece of the preimage rounded out by
  2 LIBM_ULPS doubles (so a piece that misses X by less may show: cosh_rev([c, c], [1, 1])
  with c = fl(cosh 1) is [1, 1], while acosh c < 1).
* The constants OVERFLOW_EDGE and TANH_ONE, checked with mpmath.

ALLOWED_ULPS is the widening plus libm's own error (below LIBM_ULPS, measured by
tests/test_libm_accuracy.py): 2 LIBM_ULPS, for tanh TANH_ULPS + LIBM_ULPS. How far the
results are from tightest is printed with -s.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import mpmath
import numpy as np
import pytest
from hypothesis import given, strategies as st
from mpmath import mpf

from boundfit import interval as iv
from boundfit.interval import hyperbolic as hy
from boundfit.interval.rounding import LIBM_ULPS
from itf_records import bound_arrays, intervals
from strategies import (EMPTY, ENTIRE, INF, MAX, batch, examples, finite_floats, is_empty,
                        round_down, round_up,
                        point_in, steps, to_array)

DATA_FILE = Path(__file__).resolve().parent / "data" / "itf1788_extra.json"
LGPL_FILE = os.environ.get("BOUNDFIT_ITF1788_LGPL_EXTRA")
ALLOWED_ULPS = {"sinh": 2 * LIBM_ULPS, "cosh": 2 * LIBM_ULPS, "tanh": hy.TANH_ULPS + LIBM_ULPS}
FORWARD = {"sinh": hy.sinh, "cosh": hy.cosh, "tanh": hy.tanh}
REVERSE = {"sinh": hy.sinh_rev, "cosh": hy.cosh_rev, "tanh": hy.tanh_rev}
BELOW_ONE = 1.0 - 2.0**-53


# --- the oracle -------------------------------------------------------------------------------

def exact(name: str, x: float):
    """f(x) as an mpf that compares with every double (and +-inf) as the real f(x) does.

    Precision 200 bits plus what tanh needs to tell e**(-2|x|) from 0 (3|x| bits) and cosh
    to tell x**2 / 2 from 0 (twice the exponent of a small x); beyond |x| = 1000 a stand-in
    on the right side of every double: +-2**2000 for sinh and cosh (beyond MAX),
    +-(1 - 2**-1000) for tanh (strictly between 1 - 2**-53 and 1, as tanh x)."""
    if math.isinf(x):
        return {"sinh": mpf(x), "cosh": mpf(INF), "tanh": mpf(math.copysign(1, x))}[name]
    if abs(x) > 1000:
        sign = 1 if (x > 0 or name == "cosh") else -1
        with mpmath.workprec(1100):
            return sign * (mpf(2) ** 2000 if name != "tanh" else 1 - mpf(2) ** -1000)
    small = 2 * max(0, -math.frexp(x)[1]) if name == "cosh" else 0
    with mpmath.workprec(200 + int(3 * abs(x)) + small):
        return getattr(mpmath, name)(mpf(x))


def inverse(name: str, y: float):
    """asinh, acosh (y >= 1), atanh (|y| < 1) of a double, exactly comparable."""
    if math.isinf(y):
        return mpf(y)
    with mpmath.workprec(300):
        return {"sinh": mpmath.asinh, "cosh": mpmath.acosh, "tanh": mpmath.atanh}[name](mpf(y))


def ulps_beyond(got: float, tight: float, lower: bool) -> int:
    """How many doubles got lies outside tight (0 when got is tight or inside)."""
    a, b = (got, tight) if lower else (tight, got)
    return max(0, _ordinal(b) - _ordinal(a))


def _ordinal(x: float) -> int:
    bits = int(np.array(x, dtype=np.float64).view(np.int64))
    return -(bits & 0x7FFF_FFFF_FFFF_FFFF) if bits < 0 else bits


def exact_image(name: str, x):
    """The exact hull of f over the double interval x (mpf pair; None when empty)."""
    if is_empty(x):
        return None
    if name == "cosh":
        mig = 0.0 if x[0] <= 0 <= x[1] else min(abs(x[0]), abs(x[1]))
        return exact("cosh", mig), exact("cosh", max(abs(x[0]), abs(x[1])))
    return exact(name, x[0]), exact(name, x[1])


def exact_preimage(name: str, c, x, widen: int = 0):
    """The exact hull of {x' in x : f(x') in c} (mpf pair; None when empty); with widen > 0,
    the hull of x meeting each piece of the preimage rounded out by ``widen`` doubles."""
    if is_empty(c) or is_empty(x):
        return None
    if name == "sinh":
        pieces = [(inverse("sinh", c[0]), inverse("sinh", c[1]))]
    elif name == "tanh":
        if c[0] >= 1 or c[1] <= -1:
            return None
        pieces = [(mpf(-INF) if c[0] <= -1 else inverse("tanh", c[0]),
                   mpf(INF) if c[1] >= 1 else inverse("tanh", c[1]))]
    else:
        if c[1] < 1:
            return None
        r_lo, r_hi = inverse("cosh", max(c[0], 1.0)), inverse("cosh", c[1])
        pieces = [(-r_hi, -r_lo), (r_lo, r_hi)]
    if widen:
        pieces = [(mpf(steps(round_down(a), -widen)), mpf(steps(round_up(b), widen)))
                  for a, b in pieces]
    met = [(max(a, mpf(x[0])), min(b, mpf(x[1]))) for a, b in pieces]
    met = [(a, b) for a, b in met if a <= b]
    return (min(a for a, _ in met), max(b for _, b in met)) if met else None


def _pairs(result: iv.IntervalArray):
    return list(zip(np.ravel(result.lo).tolist(), np.ravel(result.hi).tolist()))


# --- ITF1788 ----------------------------------------------------------------------------------

def _records() -> list[dict]:
    records = json.loads(DATA_FILE.read_text())
    if LGPL_FILE:
        records += json.loads(Path(LGPL_FILE).read_text())
    return records


RECORDS = _records()


@pytest.mark.parametrize("name", sorted(FORWARD))
def test_itf1788_vectors(name):
    records = [r for r in RECORDS if r["op"] == name]
    assert len(records) >= 11, f"{name}: {len(records)} vectors in {DATA_FILE}"
    y = FORWARD[name](intervals([r["args_hex"][0] for r in records]))
    t_lo, t_hi = bound_arrays([r["expected_hex"] for r in records])
    beyond = []
    for k, r in enumerate(records):
        lo, hi = float(y.lo[k]), float(y.hi[k])
        if t_lo[k] > t_hi[k]:
            assert lo > hi, f"{r['source']}: {r['itl']} got [{lo!r}, {hi!r}]"
            beyond.append(0)
            continue
        assert lo <= t_lo[k] and hi >= t_hi[k], f"{r['source']}: {r['itl']} got [{lo!r}, {hi!r}]"
        beyond.append(max(ulps_beyond(lo, t_lo[k], True), ulps_beyond(hi, t_hi[k], False)))
    print(f"\nITF1788 {name}: {len(records)} vectors, {beyond.count(0)} tightest, "
          f"max {max(beyond)} ulps beyond", end="")
    assert max(beyond) <= ALLOWED_ULPS[name]


# --- constants and exact cases ----------------------------------------------------------------

def test_overflow_edge_is_the_last_double_below_max():
    above = math.nextafter(hy.OVERFLOW_EDGE, INF)
    with mpmath.workprec(300):
        for f in (mpmath.sinh, mpmath.cosh):
            assert f(mpf(hy.OVERFLOW_EDGE)) <= MAX < f(mpf(above))


def test_tanh_one_is_the_first_double_with_tanh_at_least_below_one():
    before = math.nextafter(hy.TANH_ONE, 0)
    with mpmath.workprec(300):
        assert mpmath.tanh(mpf(before)) < BELOW_ONE <= mpmath.tanh(mpf(hy.TANH_ONE))


def test_overflow_bounds():
    edge, above = hy.OVERFLOW_EDGE, math.nextafter(hy.OVERFLOW_EDGE, INF)
    s = hy.sinh(iv.IntervalArray([edge, above, -1e300, 711.0], [edge, 1e300, -above, INF]))
    assert s.hi[0] <= MAX and s.lo[0] <= s.hi[0]                 # finite up to the edge
    assert _pairs(s)[1:] == [(MAX, INF), (-INF, -MAX), (MAX, INF)]
    c = hy.cosh(iv.IntervalArray([edge, above, -INF], [edge, 1e300, -above]))
    assert c.hi[0] <= MAX and _pairs(c)[1:] == [(MAX, INF), (MAX, INF)]


@pytest.mark.parametrize("x, expected", [
    ((0.0, 0.0), {"sinh": (0, 0), "cosh": (1, 1), "tanh": (0, 0)}),
    ((-0.0, -0.0), {"sinh": (0, 0), "cosh": (1, 1), "tanh": (0, 0)}),
    (ENTIRE, {"sinh": ENTIRE, "cosh": (1, INF), "tanh": (-1, 1)}),
    ((0.0, INF), {"sinh": (0, INF), "cosh": (1, INF), "tanh": (0, 1)}),
    ((-INF, 0.0), {"sinh": (-INF, 0), "cosh": (1, INF), "tanh": (-1, 0)}),
    ((20.0, 30.0), {"tanh": (BELOW_ONE, 1.0)}),
    ((-30.0, -20.0), {"tanh": (-1.0, -BELOW_ONE)}),
    ((1e-10, 2e-10), {"sinh": (1e-10, steps(2e-10, 1)), "cosh": (1.0, steps(1.0, 1)),
                      "tanh": (steps(1e-10, -1), 2e-10)}),
    ((-2e-10, -1e-10), {"sinh": (steps(-2e-10, -1), -1e-10), "cosh": (1.0, steps(1.0, 1)),
                        "tanh": (-2e-10, steps(-1e-10, 1))}),
    ((5e-324, 5e-324), {"sinh": (5e-324, 1e-323), "tanh": (0.0, 5e-324)}),
])
def test_exact_facts_give_the_tightest_result(x, expected):
    for name, want in expected.items():
        assert _pairs(FORWARD[name](iv.interval(*x))) == [want], name


def test_empty_and_shapes():
    x = iv.stack([iv.interval(-1, 2), iv.empty(), iv.interval(3, 3)]).reshape(3, 1)
    for f in (*FORWARD.values(), *REVERSE.values()):
        y = f(x)
        assert y.shape == (3, 1) and bool(y.is_empty[1, 0]) and not y.is_empty[0, 0]
    assert hy.sinh(2.0).shape == ()


@pytest.mark.parametrize("name, c, x, expected", [
    ("tanh", (0.0, 1.0), ENTIRE, (0.0, INF)),
    ("tanh", (1.0, 1.0), ENTIRE, EMPTY),
    ("tanh", (-3.0, -1.0), ENTIRE, EMPTY),
    ("tanh", (-1.0, 1.0), (-5.0, 7.0), (-5.0, 7.0)),
    ("tanh", (0.0, 0.0), ENTIRE, (0.0, 0.0)),
    ("sinh", ENTIRE, ENTIRE, ENTIRE),
    ("sinh", (0.0, 0.0), ENTIRE, (0.0, 0.0)),
    ("sinh", (-INF, 0.0), (-2.0, 3.0), (-2.0, 0.0)),
    ("cosh", (0.0, 0.5), ENTIRE, EMPTY),
    ("cosh", (1.0, 1.0), ENTIRE, (0.0, 0.0)),
    ("cosh", (1.0, INF), (0.5, 3.0), (0.5, 3.0)),
    ("cosh", (-INF, INF), ENTIRE, ENTIRE),
    ("cosh", (2.0, 3.0), EMPTY, EMPTY),
])
def test_reverse_exact_cases(name, c, x, expected):
    assert _pairs(REVERSE[name](to_array([c]), to_array([x]))) == [expected]


def test_reverse_x_defaults_to_entire():
    c = iv.IntervalArray([1.5, 2.0], [3.0, 4.0])
    for f in REVERSE.values():
        assert _pairs(f(c)) == _pairs(f(c, iv.entire(2)))


# --- forward properties -----------------------------------------------------------------------

def _edges(v):
    return [v, steps(v, -1), steps(v, 1), -v, steps(-v, -1), steps(-v, 1)]


HYPERBOLIC_SPECIALS = st.sampled_from(
    _edges(hy.OVERFLOW_EDGE) + _edges(hy.TANH_ONE) + _edges(hy.SMALL) + _edges(2.0**-27)
    + [709.78, 710.0, 711.0, 19.06, 20.0, 1e-300, 5e-324, 0.0, -0.0])
floats = st.one_of(finite_floats, HYPERBOLIC_SPECIALS, st.floats(-40, 40),
                   st.floats(700, 720) | st.floats(-720, -700))


def _ordered(pair):
    return (min(pair), max(pair))


hyperbolic_intervals = st.one_of(
    st.tuples(floats, floats).map(_ordered), st.tuples(floats, floats).map(_ordered),
    floats.map(lambda v: (v, v)), floats.map(lambda v: (-INF, v)),
    floats.map(lambda v: (v, INF)), st.just(ENTIRE), st.just(EMPTY))


@st.composite
def interval_and_points(draw):
    x = draw(hyperbolic_intervals)
    points = [] if is_empty(x) else draw(st.lists(point_in(x), min_size=1, max_size=4))
    return x, points


FORWARD_BEYOND: dict[str, list[int]] = {name: [] for name in FORWARD}


@pytest.fixture(scope="module", autouse=True)
def _print_tightness():
    """How far the random forward results are from tightest (shown with -s)."""
    yield
    for name, beyond in FORWARD_BEYOND.items():
        if beyond:
            counts = np.bincount(beyond)
            print(f"\n{name}: {len(beyond)} random intervals, ulps beyond tightest: "
                  + ", ".join(f"{k}: {n}" for k, n in enumerate(counts) if n), end="")


@pytest.mark.parametrize("name", sorted(FORWARD))
@examples(150)
@given(cases=batch(interval_and_points(), max_size=30))
def test_forward_contains_the_exact_image(name, cases):
    y = FORWARD[name](to_array([x for x, _ in cases]))
    for (x, points), (lo, hi) in zip(cases, _pairs(y)):
        image = exact_image(name, x)
        if image is None:
            assert lo > hi, f"{name}{x} should be empty, got [{lo!r}, {hi!r}]"
            continue
        for p in points + [v for v in x if math.isfinite(v)]:
            v = exact(name, p)
            assert lo <= v <= hi, f"{name}({p!r}) = {v} not in {name}{x} = [{lo!r}, {hi!r}]"
        beyond = max(ulps_beyond(lo, round_down(image[0]), True),
                     ulps_beyond(hi, round_up(image[1]), False))
        assert beyond <= ALLOWED_ULPS[name], f"{name}{x} = [{lo!r}, {hi!r}]: {beyond} ulps beyond"
        FORWARD_BEYOND[name].append(beyond)


# --- reverse properties -----------------------------------------------------------------------

@st.composite
def reverse_case(draw, name):
    """(c, x, points of x): c often the image of a part of x, so the preimage is nonempty."""
    x, points = draw(interval_and_points())
    if draw(st.booleans()) and not is_empty(x):
        part = _ordered((draw(point_in(x)), draw(point_in(x))))
        image = exact_image(name, part)
        c = (round_down(image[0]), round_up(image[1]))
    else:
        c = draw(hyperbolic_intervals | st.tuples(st.floats(-1, 1), st.floats(-1, 1)).map(_ordered)
                 | st.tuples(st.floats(1, 3), st.floats(1, 1e10)).map(_ordered))
    return c, x, points


@pytest.mark.parametrize("name", sorted(REVERSE))
@examples(150)
@given(data=st.data())
def test_reverse_contains_the_preimage(name, data):
    cases = data.draw(batch(reverse_case(name), max_size=30))
    y = REVERSE[name](to_array([c for c, _, _ in cases]), to_array([x for _, x, _ in cases]))
    for (c, x, points), (lo, hi) in zip(cases, _pairs(y)):
        shown = f"{name}_rev({c}, {x}) = [{lo!r}, {hi!r}]"
        assert lo > hi or (x[0] <= lo and hi <= x[1]), shown + " leaves x"
        for p in points + [v for v in x if math.isfinite(v)]:
            v = exact(name, p)
            if c[0] <= v <= c[1]:
                assert lo <= p <= hi, f"{shown} misses {p!r} ({name} = {v})"
        hull = exact_preimage(name, c, x)
        if hull is not None:
            assert lo <= hull[0] and hull[1] <= hi, f"{shown} misses the exact hull {hull}"
        loose = exact_preimage(name, c, x, widen=2 * LIBM_ULPS)
        assert lo > hi or (loose is not None and loose[0] <= lo and hi <= loose[1]), (
            f"{shown}: more than {2 * LIBM_ULPS} ulps beyond x meeting the preimage's pieces")
