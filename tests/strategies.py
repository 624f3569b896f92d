"""Hypothesis strategies for binary64 floats and intervals, and the mpmath oracle.

An interval is drawn as a pair of floats ``(lo, hi)``; ``EMPTY = (inf, -inf)`` is the empty
set, as boundfit stores it. ``to_array`` turns a list of pairs into one IntervalArray so
that every test exercises the vectorized code.

The oracle evaluates the exact real function at float points with mpmath *point* functions
(never ``mpmath.iv``) and returns an ``mpf`` that is compared with the bounds exactly
(``mpf(float)`` is exact; mpf comparisons are exact). It is never rounded to a float:
+, -, * are computed exactly, / and sqrt with 600 bits (a quotient or square root of
doubles that is not a double lies at least 2**-220 relatively away from every double),
transcendental functions with ``200 + exponent`` bits, so that the argument reduction of
sin(2**1000) keeps 200 correct bits. mpmath already raises its working precision for large
trig arguments (``test_oracle_trig_precision`` checks that both agree); the explicit
``workprec`` makes the margin independent of that detail.
"""

from __future__ import annotations

import math
import os
import sys

import mpmath
import numpy as np
from hypothesis import settings, strategies as st
from mpmath import mpf

from boundfit import interval as iv

MAX = sys.float_info.max
MIN_NORMAL = sys.float_info.min
INF = math.inf
EMPTY = (INF, -INF)
ENTIRE = (-INF, INF)


#: BOUNDFIT_EXAMPLES=20 runs every property test with 20 times its examples (bug hunting).
_SCALE = float(os.environ.get("BOUNDFIT_EXAMPLES", "1"))


def examples(n: int) -> settings:
    return settings(max_examples=max(1, int(n * _SCALE)), deadline=None)


def steps(x: float, k: int) -> float:
    """The float k steps above (k < 0: below) x."""
    for _ in range(abs(k)):
        x = math.nextafter(x, INF if k > 0 else -INF)
    return x


def half_pi_multiple(k: int) -> float:
    """The double nearest to k*pi/2."""
    with mpmath.workprec(300):
        return float(mpmath.pi * k / 2)


_POSITIVE_SPECIALS = [
    5e-324, steps(5e-324, 1), steps(MIN_NORMAL, -1), MIN_NORMAL, 2.0**-960, 1e-300,
    steps(1.0, -1), 1.0, steps(1.0, 1), 2.0, 3.0, 0.5, 0.1, math.pi, math.e,
    709.782712893384, 745.1332191019411, 2.0**50, steps(2.0**50, -1), 2.0**53 + 2,
    2.0**995, 2.0**997, 1e300, math.sqrt(MAX), steps(MAX, -1), MAX,
    6381956970095103 * 2.0**797,  # the double closest to a multiple of pi/2
] + [half_pi_multiple(k) for k in (1, 2, 3, 4, 5, 1000)]
SPECIALS = [0.0, -0.0] + _POSITIVE_SPECIALS + [-x for x in _POSITIVE_SPECIALS]


@st.composite
def _near_half_pi_multiple(draw):
    k = draw(st.one_of(st.integers(-8, 8), st.integers(-2**60, 2**60)))
    return steps(half_pi_multiple(k), draw(st.integers(-2, 2)))


def _magnitude(lo: float, hi: float):
    return st.floats(lo, hi) | st.floats(-hi, -lo)


finite_floats = st.one_of(
    st.sampled_from([0.0, -0.0, 5e-324, -5e-324, 1.0, -1.0]),   # where exact values live
    st.sampled_from(SPECIALS),
    st.floats(allow_nan=False, allow_infinity=False),
    st.floats(-10.0, 10.0),
    _magnitude(1e300, MAX),                 # huge
    _magnitude(MAX * (1 - 2**-24), MAX),    # where x * (1 + 2**-26) overflows
    _magnitude(0.0, 1e-300),                # tiny
    _magnitude(0.0, MIN_NORMAL),            # subnormal
    _near_half_pi_multiple(),
)


def _ordered(pair):
    return (pair[1], pair[0]) if pair[0] > pair[1] else pair


bounded_intervals = st.tuples(finite_floats, finite_floats).map(_ordered)
point_intervals = finite_floats.map(lambda x: (x, x))
half_lines = finite_floats.map(lambda x: (-INF, x)) | finite_floats.map(lambda x: (x, INF))
nonempty_intervals = st.one_of(bounded_intervals, bounded_intervals, bounded_intervals,
                               point_intervals, half_lines, st.just(ENTIRE))
intervals = st.one_of(nonempty_intervals, nonempty_intervals, nonempty_intervals,
                      nonempty_intervals, st.just(EMPTY))


def is_empty(x) -> bool:
    return x[0] > x[1]


def point_in(x):
    """A finite float in the nonempty interval x, often an endpoint or next to one."""
    a, b = max(x[0], -MAX), min(x[1], MAX)
    if a == b:
        return st.just(a)
    edges = [a, b, steps(a, 1), steps(b, -1)]
    return st.sampled_from(edges) | st.floats(min_value=a, max_value=b)


@st.composite
def with_point(draw, interval_strategy=intervals):
    """(interval, point in it), the point None for the empty set."""
    x = draw(interval_strategy)
    return x, (None if is_empty(x) else draw(point_in(x)))


@st.composite
def subinterval(draw, y):
    """An interval contained in y: empty, y itself, or with ends drawn inside y."""
    if is_empty(y):
        return EMPTY
    kind = draw(st.sampled_from(["empty", "same", "inner", "left", "right"]))
    if kind == "empty":
        return EMPTY
    if kind == "same":
        return y
    p = draw(point_in(y))
    if kind == "left":
        return (y[0], p)
    if kind == "right":
        return (p, y[1])
    return _ordered((p, draw(point_in(y))))


@st.composite
def near_overflow_pair(draw):
    """Point pairs (x, y) with x*y, x/y or x+y within a relative 2**-24 of MAX."""
    x = draw(st.floats(1.0, MAX / 2) | st.floats(2.0**-1000, 1.0))
    target = MAX * (1 - draw(st.floats(0.0, 2.0**-24)))
    y = draw(st.sampled_from([v for v in (target / x, target * x, target - x) if v < INF]))
    sx, sy = draw(st.sampled_from([(1, 1), (1, -1), (-1, 1), (-1, -1)]))
    return ((sx * x, sx * x), sx * x), ((sy * y, sy * y), sy * y)


def batch(element, max_size=50):
    return st.lists(element, min_size=1, max_size=max_size)


def to_array(pairs) -> iv.IntervalArray:
    """One 1-d IntervalArray from a list of (lo, hi) pairs (EMPTY allowed)."""
    if not any(is_empty(p) for p in pairs):
        return iv.IntervalArray([p[0] for p in pairs], [p[1] for p in pairs])
    return iv.stack([iv.empty() if is_empty(p) else iv.interval(*p) for p in pairs])


# --- the oracle ---------------------------------------------------------------------------

EXACT_PREC = 2400    # any sum of two doubles (or of a double and an int < 2**300) is exact
QUOTIENT_PREC = 600


def _trig_prec(*args) -> int:
    return 200 + max(max(0, math.frexp(float(a))[1]) for a in args)


def _transcendental(f):
    def oracle(x):
        with mpmath.workprec(_trig_prec(x)):
            return f(mpf(x))
    return oracle


def _exact(f):
    def oracle(*args):
        with mpmath.workprec(EXACT_PREC):
            return f(*(mpf(a) for a in args))
    return oracle


def _div(x, y):
    if y == 0:
        return None
    with mpmath.workprec(QUOTIENT_PREC):
        return mpf(x) / mpf(y)


def _sqrt(x):
    if x < 0:
        return None
    with mpmath.workprec(QUOTIENT_PREC):
        return mpmath.sqrt(mpf(x))


def _log(x):
    return None if x <= 0 else _transcendental(mpmath.log)(x)


def pown_oracle(x, n: int):
    if x == 0 and n < 0:
        return None
    with mpmath.workprec(60 * abs(n) + QUOTIENT_PREC):
        return mpf(x) ** n


def _beyond_the_doubles(t: float):
    """exp(t) where |t| > 1000, as a stand-in that compares with every double and +-inf as
    exp(t) does (far above MAX or far below the least subnormal), without computing a
    number with a 10**300-digit exponent."""
    return mpf(2) ** (2000 if t > 0 else -2000)


def _exp(x):
    return _beyond_the_doubles(x) if abs(x) > 1000 else _transcendental(mpmath.exp)(x)


def pow_oracle(x, y):
    """x**y on the IEEE 1788 domain x >= 0 (0**y only for y > 0)."""
    if x < 0 or (x == 0 and y <= 0):
        return None
    if x == 0:
        return mpf(0)
    t = float(y) * math.log(x)
    if abs(t) > 1000:
        return _beyond_the_doubles(t)
    with mpmath.workprec(_trig_prec(y) + 20):
        return mpmath.power(mpf(x), mpf(y))


#: name -> exact real function of float points (None outside the domain)
ORACLE = {
    "neg": _exact(lambda x: -x),
    "abs": _exact(abs),
    "sqr": _exact(lambda x: x * x),
    "sqrt": _sqrt,
    "exp": _exp,
    "log": _log,
    "sin": _transcendental(mpmath.sin),
    "cos": _transcendental(mpmath.cos),
    "tan": _transcendental(mpmath.tan),
    "atan": _transcendental(mpmath.atan),
    "recip": lambda x: _div(1.0, x),
    "add": _exact(lambda x, y: x + y),
    "sub": _exact(lambda x, y: x - y),
    "mul": _exact(lambda x, y: x * y),
    "div": _div,
    "pow": pow_oracle,
    "minimum": _exact(min),
    "maximum": _exact(max),
}

UNARY = {
    "neg": iv.neg, "abs": iv.abs, "sqr": iv.sqr, "sqrt": iv.sqrt, "exp": iv.exp,
    "log": iv.log, "sin": iv.sin, "cos": iv.cos, "tan": iv.tan, "atan": iv.atan,
    "recip": iv.recip,
}
BINARY = {
    "add": iv.add, "sub": iv.sub, "mul": iv.mul, "div": iv.div, "pow": iv.pow,
    "minimum": iv.minimum, "maximum": iv.maximum,
}
UFUNC = {
    "neg": np.negative, "abs": np.absolute, "sqr": np.square, "sqrt": np.sqrt,
    "exp": np.exp, "log": np.log, "sin": np.sin, "cos": np.cos, "tan": np.tan,
    "atan": np.arctan, "recip": np.reciprocal, "add": np.add, "sub": np.subtract,
    "mul": np.multiply, "div": np.true_divide, "pow": np.power, "minimum": np.minimum,
    "maximum": np.maximum,
}


def ordinal(x: float) -> int:
    """Position of x in the ordered set of floats (-0 and +0 share 0; inf follows MAX)."""
    bits = int(np.array(x, dtype=np.float64).view(np.int64))
    return bits if bits >= 0 else -(bits & 0x7FFFFFFFFFFFFFFF)


def ulps(a: float, b: float) -> int:
    """How many float steps b lies above a."""
    return ordinal(b) - ordinal(a)


def round_down(v) -> float:
    """The greatest float <= the mpf v (MAX for v > MAX)."""
    f = float(v)                  # nearest, +-inf beyond the range
    return math.nextafter(f, -INF) if mpf(f) > v else f


def round_up(v) -> float:
    f = float(v)
    return math.nextafter(f, INF) if mpf(f) < v else f


def encloses(lo: float, hi: float, value) -> bool:
    """Does [lo, hi] contain the exact mpf value (bounds converted exactly)?"""
    return mpf(float(lo)) <= value <= mpf(float(hi))


def assert_valid(result: iv.IntervalArray) -> None:
    """No NaN, and every element is [lo, hi] with lo <= hi or the canonical empty set."""
    lo, hi = result.lo, result.hi
    assert not np.isnan(lo).any() and not np.isnan(hi).any(), f"NaN bound in {result}"
    empty = lo > hi
    assert np.all(~empty | ((lo == INF) & (hi == -INF))), f"non-canonical empty in {result}"
    assert np.all(empty | ((lo < INF) & (hi > -INF))), f"bound at the wrong infinity: {result}"


def show(value) -> str:
    return mpmath.nstr(value, 25) if value is not None else "undefined"
