"""Exact numbers enter rounded outward, and predicates compare them exactly.

Every exact type (Python ints beyond 2**53 of both signs and beyond the double range,
Fractions, Decimals, decimal text, long doubles, int64/uint64 arrays, nested lists, 0-d
arrays) is checked against its exact value as a Fraction: lo <= v <= hi, and tight (lo = hi
= v for a double, else lo and hi adjacent doubles, or [MAX, inf] / [-inf, -MAX] beyond the
double range). Operations take the same enclosure of such operands; subset, equal,
disjoint, interior and contains decide with the exact value. ``**`` means pown for
integral exponents, element by element.
"""

from __future__ import annotations

import math
import sys
from decimal import Decimal
from fractions import Fraction

import numpy as np
import pytest
from hypothesis import given, strategies as st

from boundfit import interval as iv
from boundfit.interval.convert import integers
from strategies import examples, intervals, to_array

MAX = sys.float_info.max
INF = math.inf
SOME = examples(60)
LONG_DOUBLE_IS_WIDER = np.finfo(np.longdouble).nmant > 52


def exact_value(v) -> Fraction:
    if isinstance(v, np.longdouble):
        return Fraction(*v.as_integer_ratio())
    if isinstance(v, str):
        return Fraction(Decimal(v))
    return Fraction(int(v)) if isinstance(v, np.integer) else Fraction(v)


def assert_tight_enclosure(lo: float, hi: float, v: Fraction) -> None:
    """lo <= v <= hi exactly, and no double lies strictly between lo and v or v and hi."""
    lo, hi = float(lo), float(hi)
    if v > Fraction(MAX):
        assert (lo, hi) == (MAX, INF), (lo, hi, v)
        return
    if v < -Fraction(MAX):
        assert (lo, hi) == (-INF, -MAX), (lo, hi, v)
        return
    assert Fraction(lo) <= v <= Fraction(hi), (lo, hi, v)
    if Fraction(lo) == v:
        assert hi == lo, (lo, hi, v)
    else:
        assert math.nextafter(lo, INF) == hi, (lo, hi, v)


def exact_in(lo: float, hi: float, v: Fraction) -> bool:
    """The real v is in [lo, hi] (empty: lo > hi), decided in exact arithmetic."""
    return lo <= hi and (lo == -INF or Fraction(lo) <= v) and (hi == INF or v <= Fraction(hi))


beyond_2_53 = st.integers(2**53 + 1, 2**1100) | st.integers(-2**1100, -2**53 - 1)
big_ints = beyond_2_53 | st.integers(-2**53, 2**53)
big_ints_below_2_60 = st.integers(2**53 + 1, 2**60) | st.integers(-2**60, -2**53 - 1)
fractions = st.fractions(max_denominator=10**30) | st.builds(
    Fraction, st.integers(-10**400, 10**400), st.integers(1, 10**400))
decimals = st.decimals(allow_nan=False, allow_infinity=False) | st.builds(
    lambda m, e: Decimal(m).scaleb(e), st.integers(-10**20, 10**20), st.integers(-400, 400))
decimal_text = decimals.map(str)
long_doubles = st.builds(lambda a, b: np.longdouble(a) / np.longdouble(b),
                         st.integers(-2**62, 2**62), st.integers(1, 2**62)) | st.builds(
    lambda m, e: np.longdouble(m) * np.longdouble(2) ** e,       # beyond the double range
    st.integers(-2**62, 2**62), st.integers(-1200, 1100))
exact_numbers = st.one_of(big_ints, fractions, decimals, long_doubles,
                          st.floats(allow_nan=False, allow_infinity=False))


@SOME
@given(v=exact_numbers)
def test_scalar_is_tightly_enclosed(v):
    x = iv.IntervalArray(v)
    assert x.shape == () and not x.lo.flags.writeable
    assert_tight_enclosure(x.lo, x.hi, exact_value(v))


@SOME
@given(values=st.lists(exact_numbers, min_size=1, max_size=8))
def test_lists_nested_lists_and_object_arrays(values):
    exact = [exact_value(v) for v in values]
    for x in (iv.IntervalArray(values), iv.IntervalArray([values, values])[1],
              iv.IntervalArray(np.array(values + [0.5], dtype=object))[:-1], iv.enclose(values)):
        for lo, hi, v in zip(x.lo, x.hi, exact):
            assert_tight_enclosure(lo, hi, v)


@SOME
@given(text=decimal_text)
def test_decimal_text_through_enclose(text):
    x = iv.enclose(text)
    assert_tight_enclosure(x.lo, x.hi, Fraction(Decimal(text)))
    with pytest.raises(TypeError, match="real numbers"):
        iv.IntervalArray(text)         # text only where it is meant as decimal text


@SOME
@given(ints=st.lists(st.integers(-2**63, 2**63 - 1), min_size=1, max_size=10),
       uints=st.lists(st.integers(0, 2**64 - 1), min_size=1, max_size=10))
def test_int64_and_uint64_arrays(ints, uints):
    for values, dtype in ((ints, np.int64), (uints, np.uint64)):
        x = iv.IntervalArray(np.array(values, dtype=dtype))
        for lo, hi, v in zip(x.lo, x.hi, values):
            assert_tight_enclosure(lo, hi, Fraction(v))


@pytest.mark.skipif(not LONG_DOUBLE_IS_WIDER, reason="long double is a double here")
@SOME
@given(values=st.lists(long_doubles, min_size=1, max_size=10))
def test_long_double_arrays(values):
    x = iv.IntervalArray(np.array(values, dtype=np.longdouble))
    for lo, hi, v in zip(x.lo, x.hi, values):
        assert_tight_enclosure(lo, hi, exact_value(v))


def test_issue_examples():
    assert iv.IntervalArray([0.5, 2**53 + 1]).hi[1] == 2.0**53 + 2
    assert iv.IntervalArray([0.5, 2**53 + 1]).lo[1] == 2.0**53
    x = iv.IntervalArray(np.array(Fraction(1, 3), dtype=object))     # 0-d object array
    assert_tight_enclosure(x.lo, x.hi, Fraction(1, 3))
    assert_tight_enclosure(*_pair(iv.IntervalArray(-10**400)), -Fraction(10**400))
    assert_tight_enclosure(*_pair(iv.IntervalArray(Decimal("1e400"))), Fraction(10**400))


def _pair(x):
    return x.lo, x.hi


# --- operations take the enclosure of exact operands ------------------------------------
OPERATIONS = {
    "X + list": lambda X, v: X + v, "list + X": lambda X, v: v + X,
    "X - list": lambda X, v: X - v, "X * list": lambda X, v: X * v,
    "np.add": lambda X, v: np.add(X, v), "np.multiply": lambda X, v: np.multiply(v, X),
    "np.subtract": lambda X, v: np.subtract(v, X), "iv.hull": lambda X, v: iv.hull(X, v),
}
EXACT = {"X + list": lambda x, v: x + v, "list + X": lambda x, v: v + x,
         "X - list": lambda x, v: x - v, "X * list": lambda x, v: x * v,
         "np.add": lambda x, v: x + v, "np.multiply": lambda x, v: v * x,
         "np.subtract": lambda x, v: v - x}


@pytest.mark.parametrize("name", OPERATIONS)
@examples(15)
@given(xs=st.lists(st.floats(-1e6, 1e6), min_size=1, max_size=6),
       data=st.data())
def test_operations_with_exact_operands(name, xs, data):
    values = data.draw(st.lists(st.one_of(st.integers(-2**1000, 2**1000), big_ints_below_2_60,
                                          st.fractions(max_denominator=10**20)),
                                min_size=len(xs), max_size=len(xs)))
    X = iv.IntervalArray(xs)
    result = OPERATIONS[name](X, values)
    # the same as operating with the enclosures
    enclosed = OPERATIONS[name](X, iv.IntervalArray(values))
    assert np.array_equal(result.lo, enclosed.lo) and np.array_equal(result.hi, enclosed.hi)
    if name in EXACT:
        for lo, hi, x, v in zip(result.lo, result.hi, xs, values):
            assert exact_in(lo, hi, EXACT[name](Fraction(x), Fraction(v)))


def test_scalar_exact_operands_of_every_type():
    X = iv.IntervalArray([1.0, -2.0])
    for v in (Fraction(1, 3), Decimal("0.1"), 2**60 + 1, -(2**60 + 1), np.longdouble(1) / 3,
              np.int64(2**62 + 1), np.uint64(2**64 - 1)):
        for result, exact in ((X * v, [Fraction(1) * exact_value(v), -2 * exact_value(v)]),
                              (v + X, [1 + exact_value(v), -2 + exact_value(v)])):
            for lo, hi, e in zip(result.lo, result.hi, exact):
                assert exact_in(lo, hi, e)


# --- predicates are exact ---------------------------------------------------------------
near_doubles = st.one_of(
    st.floats(-1e20, 1e20).map(Fraction),
    st.tuples(st.floats(-1e20, 1e20), st.fractions(-1, 1, max_denominator=10**6)).map(
        lambda t: Fraction(t[0]) + t[1] * Fraction(abs(t[0]) or 1) * Fraction(1, 2**53)),
    beyond_2_53.map(Fraction))


@SOME
@given(X=intervals, v=near_doubles, w=near_doubles)
def test_contains_subset_equal_are_exact(X, v, w):
    lo, hi = X
    A = to_array([X])
    inside = exact_in(lo, hi, v)
    assert A.contains([v])[0] == inside
    assert iv.subset([v], A)[0] == inside
    assert iv.disjoint([v], A)[0] == (not inside)
    point_v = lo == hi and Fraction(lo) == v
    assert iv.equal(A, [v])[0] == point_v
    assert iv.subset(A, [v])[0] == (lo > hi or point_v)
    assert iv.subset(v, w) == (v == w) and iv.equal(v, w) == (v == w)
    assert iv.disjoint(v, w) == (v != w)
    interior = lo <= hi and (lo == -INF or Fraction(lo) < v) and (hi == INF or v < Fraction(hi))
    assert iv.interior([v], A)[0] == interior


def test_contains_issue_cases():
    third = iv.interval(1 / 3)
    assert not third.contains(Fraction(1, 3))
    assert iv.enclose(Fraction(1, 3)).contains(Fraction(1, 3))
    big = iv.interval(2.0**53)
    assert not big.contains(2**53 + 1) and not big.contains(np.int64(2**53 + 1))
    assert not iv.subset(iv.interval(2.0**53), 2**53 + 1)
    assert iv.subset(2**53 + 1, iv.interval(2.0**53, 2.0**53 + 2))
    pair = iv.IntervalArray([2.0**53, 2.0**53 + 2])
    assert (pair == [2**53, 2**53 + 1]).tolist() == [True, False]
    entire = iv.entire()
    assert entire.contains([np.inf, -np.inf]).tolist() == [False, False]   # not reals
    assert entire.contains([10**400, -10**400, Decimal("-1e999")]).all()
    with pytest.raises(ValueError, match="NaN"):
        entire.contains(Decimal("NaN"))


# --- ** : integral exponents mean pown, element by element --------------------------------
small_ints = st.integers(-7, 7)
exponents = st.one_of(small_ints, small_ints.map(float), st.floats(-4, 4),
                      small_ints.map(lambda n: Fraction(n)), st.fractions(-4, 4, max_denominator=7))


@examples(40)
@given(X=intervals, ys=st.lists(exponents, min_size=1, max_size=6))
def test_power_of_arrays_matches_scalars(X, ys):
    A = to_array([X])
    as_float = [float(y) for y in ys]
    arrays = [np.array(as_float)] if not any(isinstance(y, Fraction) for y in ys) else []
    for exps in arrays + [np.array(ys, dtype=object)]:
        for result in (A ** exps, np.power(A, exps)):
            assert result.shape == (len(ys),)
            for i, y in enumerate(ys):
                one = A ** y
                assert (result.lo[i], result.hi[i]) == (one.lo[0], one.hi[0]) or (
                    result.is_empty[i] and one.is_empty[0]), (X, y, result[i], one)


@examples(30)
@given(X=intervals, n=small_ints)
def test_integral_exponent_is_pown_for_every_type(X, n):
    A = to_array([X])
    expected = iv.pown(A, n)
    for y in (n, float(n), np.int64(n), np.float64(n), Fraction(n), Decimal(n), np.array(n),
              np.array([n]), [n], np.array([float(n)])):
        for result in (A ** y, np.power(A, y)):
            assert np.array_equal(result.lo, expected.lo) and np.array_equal(
                result.hi, expected.hi), (X, y, result, expected)


def test_pown_and_pow_rule_examples():
    neg = iv.interval(-2.0, -1.0)
    assert str(neg ** 2) == "[1, 4]" and str(neg ** np.array(2)) == "[1, 4]"
    assert str(neg ** np.array([2])) == "IntervalArray([[1, 4]])"
    assert str(np.power(neg, np.array([3]))) == "IntervalArray([[-8, -1]])"
    mixed = neg ** np.array([2, 0.5, -1])
    assert str(mixed[0]) == "[1, 4]" and bool(mixed.is_empty[1]) and str(mixed[2]) == "[-1, -0.5]"
    # an IntervalArray exponent is a set of reals: pow, even for a point
    assert bool((neg ** iv.interval(2)).is_empty) and bool(iv.pow(neg, 2).is_empty)
    # big integral exponents are integers too
    assert np.array_equal((neg ** 2.0**40).lo, iv.pown(neg, 2**40).lo)
    assert np.array_equal((neg ** np.array([2**70, 3])).lo, iv.pown(neg, np.array([2**70, 3],
                                                                               dtype=object)).lo)


def test_pown_takes_integer_arrays():
    X = iv.IntervalArray([-2.0, -0.5, 0.0, 3.0], [1.0, 0.5, 0.0, 4.0])
    n = np.array([2, -3, -1, 0])
    result = iv.pown(X, n)
    for i in range(4):
        one = iv.pown(X[i], int(n[i]))
        assert (result.lo[i], result.hi[i]) == (one.lo, one.hi) or (
            result.is_empty[i] and one.is_empty)
    with pytest.raises(TypeError, match="pown exponent must be an integer"):
        iv.pown(X, np.array([2.0]))


def test_integers_helper():
    assert integers(Fraction(4, 2)) == (2, True) and integers(2.5) == (None, False)
    assert integers(True) == (None, False) and integers(np.nan) == (None, False)
    n, integral = integers([2**70, 1.5, Decimal("3.0"), np.inf])
    assert n.tolist() == [2**70, 0, 3, 0] and integral.tolist() == [True, False, True, False]


# --- constants in traced models ----------------------------------------------------------
def test_model_constants_are_enclosed():
    from boundfit import model

    constants = [Fraction(1, 3), Decimal("0.1"), 2**60 + 1, np.longdouble(1) / 3,
                 iv.interval(0.1, 0.2)]
    for c in constants:
        @model(inputs=["x"], params=["p"])
        def m(x, p):
            return p * c + x  # noqa: B023  (@model traces m at once, in this iteration)

        const = [n.attr for n in m.graph.nodes if n.op == "const"]
        assert len(const) == 1
        if isinstance(c, iv.IntervalArray):
            assert const[0] == c
        else:
            assert_tight_enclosure(const[0].lo, const[0].hi, exact_value(c))
        y = m.enclose(x=0.0, p=iv.interval(1.0))
        if not isinstance(c, iv.IntervalArray):
            assert exact_in(float(y.lo), float(y.hi), exact_value(c))


def test_model_functions_of_exact_constants_and_integral_fraction_exponents():
    from boundfit import model, sqrt

    @model(inputs=[], params=["p"])
    def m(p):
        return p * sqrt(Fraction(1, 3)) ** 2 + p ** Fraction(4, 2)

    ops = [n.op for n in m.graph.nodes]
    assert "sqr" in ops and "pow" not in ops          # Fraction(4, 2) is the integer 2
    const = [n.attr for n in m.graph.nodes if n.op == "const"]
    assert len(const) == 1 and not const[0].is_point   # an enclosure, not a rounded double
    assert const[0].contains(Fraction(1, 3))


def test_huge_model_constant_is_refused_clearly():
    from boundfit import TracingError, model
    with pytest.raises(TracingError, match="double range"):
        model(inputs=[], params=["p"])(lambda p: p * 10**400)


def test_interval_constants_combine_with_symbols_from_either_side():
    from boundfit import model

    band = iv.interval(0.1, 0.2)

    @model(inputs=[], params=["p"])
    def m(p):
        return band * p + np.multiply(band, p) + band ** p + p ** band

    ops = sorted(n.op for n in m.graph.nodes)
    assert ops.count("mul") == 1 and ops.count("pow") == 2     # band * p is shared
    y = m.enclose(p=iv.interval(1.0))
    assert iv.subset(iv.interval(1.3, 1.6), y)     # 2 [0.1, 0.2] + [0.1, 0.2] + 1


@pytest.mark.parametrize("number", [np.float32(0.1), np.float16(0.1), 0.1, 2**53 + 1])
def test_text_mixed_with_numbers_keeps_each_number_exact(number):
    """numpy would turn the numbers of ["0.1", float32(0.1)] into text, and float32 0.1
    (0.100000001490116...) would then be read as the decimal one tenth."""
    got = iv.enclose(["0.1", number])
    exact = Fraction(number) if isinstance(number, int) else Fraction(float(number))
    assert Fraction(float(got.lo[1])) <= exact <= Fraction(float(got.hi[1]))
    assert Fraction(float(got.lo[0])) < Fraction(1, 10) < Fraction(float(got.hi[0]))
