"""Inclusion monotonicity: X a subset of Y implies f(X) a subset of f(Y), elementwise."""

import numpy as np
import pytest
from hypothesis import example, given, strategies as st

from boundfit import interval as iv
from strategies import BINARY, UNARY, batch, examples, intervals, subinterval, to_array

SETTINGS = examples(60)
SETOPS = {"hull": iv.hull, "intersect": iv.intersect}


@st.composite
def nested(draw):
    """(x, y) with the interval x contained in the interval y."""
    y = draw(intervals)
    return draw(subinterval(y)), y


def nested_lists(arity):
    return batch(st.tuples(*[nested()] * arity), max_size=30)


def split(items):
    """[( (x1, y1), (x2, y2) ), ...] -> ([X1, X2], [Y1, Y2]) as IntervalArrays."""
    arity = len(items[0])
    xs = [to_array([item[k][0] for item in items]) for k in range(arity)]
    ys = [to_array([item[k][1] for item in items]) for k in range(arity)]
    return xs, ys


def assert_monotone(name, fx, fy, xs, ys):
    bad = ~iv.subset(fx, fy)
    if bad.any():
        i = int(np.argmax(bad))
        args_x = ", ".join(str(x[i]) for x in xs)
        args_y = ", ".join(str(y[i]) for y in ys)
        raise AssertionError(f"{name}({args_x}) = {fx[i]} is not inside "
                             f"{name}({args_y}) = {fy[i]}")


# next to the points where a value is known exactly (0 and 1), a widened libm bound must
# not cross that value
EXACT_POINT_NEIGHBOURS = [((5e-324, 1.0), (0.0, 1.0)), ((-1.0, -5e-324), (-1.0, 0.0)),
                          ((1.0000000000000002, 2.0), (1.0, 2.0)),
                          ((0.5, 0.9999999999999999), (0.5, 1.0))]


@pytest.mark.parametrize("name", UNARY)
@SETTINGS
@example(items=[(pair,) for pair in EXACT_POINT_NEIGHBOURS])
@given(items=nested_lists(1))
def test_unary(name, items):
    xs, ys = split(items)
    f = UNARY[name]
    assert_monotone(name, f(*xs), f(*ys), xs, ys)


@SETTINGS
@given(items=nested_lists(1), n=st.integers(-6, 12) | st.sampled_from([31, 64, -31]))
def test_pown(items, n):
    xs, ys = split(items)
    assert_monotone(f"pown[n={n}]", iv.pown(*xs, n), iv.pown(*ys, n), xs, ys)


@pytest.mark.parametrize("name", list(BINARY) + list(SETOPS))
@SETTINGS
@example(items=[(((5.0, 5.0), (5.0, 5.0)), pair) for pair in EXACT_POINT_NEIGHBOURS])
@given(items=nested_lists(2))
def test_binary(name, items):
    xs, ys = split(items)
    f = {**BINARY, **SETOPS}[name]
    assert_monotone(name, f(*xs), f(*ys), xs, ys)


@SETTINGS
@given(items=nested_lists(2))
def test_div_extended(items):
    """Each piece for X lies in one of the two pieces for Y."""
    xs, ys = split(items)
    A, B = iv.div_extended(*ys)
    for piece in iv.div_extended(*xs):
        inside = iv.subset(piece, A) | iv.subset(piece, B)
        assert inside.all(), f"a piece of {xs} / {ys} lies in neither piece of {ys}"
