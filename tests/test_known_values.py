"""Textbook values and the IEEE 1788 set-based corner cases, checked exactly."""

import math

import mpmath
import numpy as np
import pytest
from hypothesis import given, strategies as st
from mpmath import mpf

from boundfit import interval as iv
from boundfit.interval.rounding import LIBM_ULPS
from strategies import (BINARY, INF, MAX, UNARY, assert_valid, encloses, examples, round_down,
                        to_array, ulps, with_point)

I = iv.interval


def same(x, lo, hi) -> bool:
    return bool(np.all(x.lo == lo) and np.all(x.hi == hi))


def is_empty(x) -> bool:
    return bool(np.all(x.is_empty))


def test_product_of_intervals():
    assert same(I(1, 2) * I(-3, 4), -6, 8)


def test_sqr_is_not_self_multiplication():
    assert same(iv.sqr(I(-1, 1)), 0, 1)
    assert same(I(-1, 1) * I(-1, 1), -1, 1)


def test_sin_zero_to_four():
    s = iv.sin(I(0, 4))
    assert s.hi == 1
    with mpmath.workprec(200):
        exact = mpmath.sin(4)
    assert mpf(float(s.lo)) <= exact
    assert ulps(s.lo, round_down(exact)) <= LIBM_ULPS


@pytest.mark.parametrize("x, y, lo, hi", [
    ((1, 2), (-1, 1), -INF, INF),
    ((1, 2), (0, 1), 1, INF),
    ((1, 2), (-1, 0), -INF, -1),
    ((-2, -1), (0, 1), -INF, -1),
    ((-2, -1), (-1, 0), 1, INF),
    ((0, 0), (-1, 1), 0, 0),
    ((-1, 2), (0, 1), -INF, INF),
    ((0, 2), (0, 1), 0, INF),
    ((1, 2), (2, 4), 0.25, 1),
])
def test_division(x, y, lo, hi):
    assert same(I(*x) / I(*y), lo, hi)


@pytest.mark.parametrize("x", [(1, 2), (0, 0), (-1, 1), (-INF, INF)])
def test_division_by_zero_point_is_empty(x):
    assert is_empty(I(*x) / I(0, 0))


@pytest.mark.parametrize("x, y, first, second", [
    ((1, 2), (-1, 1), (-INF, -1), (1, INF)),
    ((-2, -1), (-1, 1), (-INF, -1), (1, INF)),
    ((1, 2), (2, 4), (0.25, 1), None),
    ((1, 2), (0, 1), (1, INF), None),         # one piece: it comes first
    ((-2, -1), (0, 1), (-INF, -1), None),
    ((-1, 1), (-1, 1), (-INF, INF), None),
    ((1, 2), (0, 0), None, None),
])
def test_div_extended(x, y, first, second):
    a, b = iv.div_extended(I(*x), I(*y))
    for piece, want in ((a, first), (b, second)):
        assert is_empty(piece) if want is None else same(piece, *want), (a, b)


@pytest.mark.parametrize("x, lo, hi", [((-1, 4), 0, 2), ((-1, 0), 0, 0), ((0, INF), 0, INF),
                                       ((4, 9), 2, 3), ((-INF, INF), 0, INF)])
def test_sqrt(x, lo, hi):
    assert same(iv.sqrt(I(*x)), lo, hi)


@pytest.mark.parametrize("f, x", [(iv.sqrt, (-2, -1)), (iv.log, (-2, -1)), (iv.log, (-2, 0)),
                                  (iv.log, (0, 0)), (iv.sqrt, (-INF, -5e-324))])
def test_outside_the_domain_is_empty(f, x):
    assert is_empty(f(I(*x)))


@pytest.mark.parametrize("f, x, lo, hi", [
    (iv.log, (0, 1), -INF, 0), (iv.log, (1, 1), 0, 0), (iv.log, (1, INF), 0, INF),
    (iv.log, (-1, INF), -INF, INF), (iv.exp, (0, 0), 1, 1), (iv.exp, (-INF, 0), 0, 1),
    (iv.exp, (-INF, INF), 0, INF), (iv.sin, (-INF, INF), -1, 1), (iv.cos, (-INF, INF), -1, 1),
    (iv.tan, (-INF, INF), -INF, INF), (iv.tan, (1, 2), -INF, INF), (iv.sin, (0, 0), 0, 0),
    (iv.cos, (0, 0), 1, 1), (iv.tan, (0, 0), 0, 0), (iv.atan, (0, 0), 0, 0),
    (iv.abs, (-INF, INF), 0, INF), (iv.abs, (-3, 2), 0, 3), (iv.sqr, (-INF, INF), 0, INF),
    (iv.sqr, (-2, 3), 0, 9), (iv.neg, (-INF, 2), -2, INF),
])
def test_elementary(f, x, lo, hi):
    assert same(f(I(*x)), lo, hi)


def test_atan_of_entire_is_the_open_half_pi_range_rounded_out():
    a = iv.atan(iv.entire())
    half_pi = mpmath.pi / 2
    assert -mpf(float(a.lo)) >= half_pi and mpf(float(a.hi)) >= half_pi
    assert a.hi == math.nextafter(math.pi / 2, INF) and a.lo == -a.hi


@pytest.mark.parametrize("x, n, lo, hi", [
    ((-2, -1), 2, 1, 4), ((-2, 1), 3, -8, 1), ((-2, 1), 0, 1, 1), ((0, 0), 0, 1, 1),
    ((-1, 1), -2, 1, INF), ((-1, 1), -1, -INF, INF), ((2, 4), -1, 0.25, 0.5),
    ((-INF, INF), 3, -INF, INF), ((2, 2), 10, 1024, 1024),
])
def test_pown(x, n, lo, hi):
    assert same(iv.pown(I(*x), n), lo, hi)
    assert same(I(*x) ** n, lo, hi)


def test_pown_of_zero_with_negative_exponent_is_empty():
    assert is_empty(iv.pown(I(0, 0), -1))
    assert is_empty(I(0, 0) ** -2)


@pytest.mark.parametrize("x, y, lo, hi", [
    ((0, 0), (1, 2), 0, 0), ((0, 1), (0, 0), 1, 1), ((1, 1), (-INF, INF), 1, 1),
    ((0, 4), (0.5, 0.5), 0, 2), ((-1, 4), (0.5, 0.5), 0, 2),
])
def test_pow(x, y, lo, hi):
    p = iv.pow(I(*x), I(*y))
    assert 0 <= ulps(p.lo, lo) <= 8 and 0 <= ulps(hi, p.hi) <= 8, p


@pytest.mark.parametrize("x, y", [((0, 0), (-1, 0)), ((-2, -1), (1, 2)), ((0, 0), (-INF, 0))])
def test_pow_outside_the_domain_is_empty(x, y):
    assert is_empty(iv.pow(I(*x), I(*y)))


@pytest.mark.parametrize("x, y, lo, hi", [
    ((0, 0), (-INF, INF), 0, 0), ((0, 1), (1, INF), 0, INF), ((0, 0), (2e300, 2e300), 0, 0),
    ((0, 0), (MAX, MAX), 0, 0), ((-INF, 0), (0, 0), 0, 0), ((-1, 0), (-INF, 0), 0, INF),
    ((MAX, MAX), (2, 2), MAX, INF), ((-MAX, -MAX), (2, 2), -INF, -MAX),
])
def test_multiplication_zero_times_infinity_is_zero(x, y, lo, hi):
    assert same(I(*x) * I(*y), lo, hi)
    assert same(I(*y) * I(*x), lo, hi)


def test_min_max_hull_intersect():
    a, b = I(1, 3), I(2, 4)
    assert same(iv.minimum(a, b), 1, 3) and same(iv.maximum(a, b), 2, 4)
    assert same(iv.hull(a, b), 1, 4) and same(iv.intersect(a, b), 2, 3)
    assert is_empty(iv.intersect(I(0, 1), I(2, 3)))
    assert same(iv.hull(iv.empty(), a), 1, 3) and same(iv.hull(a, iv.empty()), 1, 3)


def test_comparisons():
    e = iv.empty()
    assert iv.subset(e, I(1, 2)) and iv.subset(I(1, 2), iv.entire()) and iv.subset(e, e)
    assert not iv.subset(I(1, 3), I(1, 2))
    assert iv.interior(I(1, 2), I(0, 3)) and not iv.interior(I(0, 2), I(0, 3))
    assert iv.interior(iv.entire(), iv.entire()) and iv.interior(e, e)
    assert iv.disjoint(I(0, 1), I(2, 3)) and not iv.disjoint(I(0, 2), I(2, 3))
    assert iv.disjoint(e, e) and iv.equal(e, e) and not iv.equal(e, I(1, 2))


def test_numeric_properties():
    x = I(1, 3)
    assert (x.mid, x.mag, x.mig) == (2, 3, 1)
    assert I(-2, 1).mig == 0 and I(-2, 1).mag == 2
    assert iv.entire().mid == 0 and iv.interval(0, INF).mid == MAX
    assert np.isnan(iv.empty().mid) and iv.empty().is_empty
    assert x.contains(2) and x.contains(3) and not x.contains(3.5) and not iv.empty().contains(0)


@pytest.mark.parametrize("shape", [(), (3,)])
def test_width_and_radius(shape):
    x = iv.IntervalArray(np.ones(shape), np.full(shape, 3.0))
    assert np.all(x.wid == 2) and np.all(x.rad == 1)
    p = iv.IntervalArray(np.ones(shape))
    assert np.all(p.wid == 0) and np.all(p.rad == 0)
    assert np.all(np.isnan(iv.empty(shape).wid)) and np.all(np.isnan(iv.empty(shape).rad))


def test_str():      # the readable text (repr is evaluable: tests/test_array_protocol.py)
    assert str(I(1, 2)) == "[1, 2]"
    assert str(I(0.1, 2.5)) == "[0.1, 2.5]"
    assert str(iv.empty()) == "[empty]"
    assert str(iv.entire()) == "[-inf, inf]"


UNARY_AND_POWERS = {**UNARY, "pown3": lambda x: iv.pown(x, 3), "pown-2": lambda x: x ** -2,
                    "pow0.5": lambda x: x ** 0.5, "2**x": lambda x: 2.0 ** x}


@pytest.mark.parametrize("name", UNARY_AND_POWERS)
def test_empty_propagates_through_unary(name):
    f = UNARY_AND_POWERS[name]
    assert f(iv.stack([iv.empty(), I(1, 2), iv.empty()])).is_empty.tolist() == [True, False, True]
    assert is_empty(f(iv.empty()))


@pytest.mark.parametrize("name", list(BINARY) + ["intersect"])
@pytest.mark.parametrize("other", [(1, 2), (-INF, INF), (0, 0), (-1, 1)])
def test_empty_propagates_through_binary(name, other):
    f = {**BINARY, "intersect": iv.intersect}[name]
    e, x = iv.empty(), I(*other)
    assert is_empty(f(e, x)) and is_empty(f(x, e)) and is_empty(f(e, e))
    a, b = iv.div_extended(e, x)
    assert is_empty(a) and is_empty(b)


def test_empty_propagates_through_operators_and_matmul():
    e, x = iv.empty(), I(1, 2)
    for r in (e + 1, 1 - e, 2 * e, e / 3, -e, abs(e), e ** 2, 2.0 ** e, np.sin(e),
              np.add(e, x), iv.stack([e, x]) @ iv.stack([x, x])):
        assert is_empty(r)


@pytest.mark.parametrize("name, want", [
    ("add", (-INF, INF)), ("sub", (-INF, INF)), ("mul", (-INF, INF)), ("div", (-INF, INF)),
    ("minimum", (-INF, 2)), ("maximum", (1, INF)),
])
def test_entire(name, want):
    assert same(BINARY[name](iv.entire(), I(1, 2)), *want)


@examples(40)
@given(data=st.data(), m=st.integers(1, 4), k=st.integers(1, 4), n=st.integers(1, 4))
def test_matmul_contains_point_products(data, m, k, n):
    """A @ B contains A' @ B' for point matrices A' in A, B' in B; empty entries propagate."""
    def matrix(rows, cols):
        items = data.draw(st.lists(with_point(), min_size=rows * cols, max_size=rows * cols))
        points = [[items[r * cols + c][1] for c in range(cols)] for r in range(rows)]
        return to_array([x for x, _ in items]).reshape(rows, cols), points

    (A, pa), (B, pb) = matrix(m, k), matrix(k, n)
    C = A @ B
    assert_valid(C)
    assert C.shape == (m, n)
    for i in range(m):
        for j in range(n):
            row, col = pa[i], [pb[t][j] for t in range(k)]
            if None in row or None in col:
                assert C.is_empty[i, j], f"C[{i},{j}] = {C[i, j]}, expected empty"
                continue
            with mpmath.workprec(8000):   # a sum of k products of doubles, exactly
                exact = mpmath.fsum(mpf(x) * mpf(y) for x, y in zip(row, col))
            assert encloses(C.lo[i, j], C.hi[i, j], exact), f"C[{i},{j}] = {C[i, j]}"


def test_matmul_shapes():
    A = iv.IntervalArray([[1, 2], [3, 4]], [[1, 2], [3, 5]])
    v = iv.IntervalArray([1, 1])
    assert same(A @ v, [3, 7], [3, 8])
    assert same(v @ A, [4, 6], [4, 7])
    assert same(np.array([[1.0, 0.0], [0.0, 1.0]]) @ A, A.lo, A.hi)
    assert (A @ v).shape == (2,) and (v @ v).shape == ()


@pytest.mark.parametrize("name", list(BINARY) + ["hull", "intersect"])
def test_broadcasting_and_blocks_match_elementwise(name):
    """(150, 1) with (1, 100): 15000 elements, more than one kernel block, and empties."""
    f = {**BINARY, "hull": iv.hull, "intersect": iv.intersect}[name]
    rng = np.random.default_rng(1)

    def random_intervals(shape):
        lo = rng.standard_normal(shape) * 10.0 ** rng.integers(-3, 4, shape)
        return iv.IntervalArray(lo, lo + np.abs(rng.standard_normal(shape)))

    X = iv.concatenate([random_intervals((149, 1)), iv.empty((1, 1))])
    Y = random_intervals((1, 100))
    R = f(X, Y)
    assert R.shape == (150, 100)
    for i in range(0, 150, 7):
        for j in range(0, 100, 3):
            assert iv.equal(R[i, j], f(X[i, 0], Y[0, j])), (i, j)
    assert iv.equal(R[149], f(iv.empty(), Y[0])).all()
