"""Bad input raises a clear ValueError or TypeError naming the problem, never a silent NaN."""

import datetime
from fractions import Fraction

import numpy as np
import pytest

from boundfit import interval as iv

NAN = float("nan")
X = iv.IntervalArray([1.0, 2.0], [3.0, 4.0])


@pytest.mark.parametrize("lo, hi", [(NAN, 1.0), (0.0, NAN), ([0.0, 1.0], [1.0, NAN]),
                                    (np.array([NAN]), None)])
def test_nan_bounds(lo, hi):
    with pytest.raises(ValueError, match="NaN"):
        iv.IntervalArray(lo, hi)


def test_lower_bound_above_upper_bound():
    with pytest.raises(ValueError, match=r"lo > hi at index \(1,\)"):
        iv.IntervalArray([0.0, 2.0], [1.0, 1.0])
    with pytest.raises(ValueError, match="lo > hi"):
        iv.interval(2, 1)


@pytest.mark.parametrize("lo, hi", [(np.inf, np.inf), (-np.inf, -np.inf), (np.inf, None)])
def test_infinite_point(lo, hi):
    with pytest.raises(ValueError, match=r"lower bound must be < \+inf"):
        iv.IntervalArray(lo, hi)


def test_mismatched_shapes():
    with pytest.raises(ValueError, match=r"shapes \(2,\) and \(3,\).*broadcast"):
        iv.IntervalArray([1, 2], [3, 4, 5])
    Y = iv.IntervalArray([1.0, 2.0, 3.0])
    for f in (iv.add, iv.mul, iv.div, iv.pow, iv.intersect, iv.minimum, iv.hull, iv.subset,
              iv.equal, iv.disjoint, iv.interior, iv.div_extended):
        with pytest.raises(ValueError, match="broadcast"):
            f(X, Y)
    with pytest.raises(ValueError, match="inner dimensions"):
        iv.IntervalArray(np.ones((2, 3))) @ iv.IntervalArray(np.ones((2, 3)))
    with pytest.raises(ValueError, match="at least 1-d"):
        iv.interval(1) @ iv.interval(2)
    with pytest.raises(ValueError, match="single interval"):
        iv.interval([1, 2])


@pytest.mark.parametrize("value, message", [
    ("1", "real numbers, got dtype <U1"),
    (["1", "2"], "real numbers"),
    ([1, "a"], "numeric, got str 'a'"),
    (np.array(["1"], dtype=object), "numeric, got str '1'"),
    (object(), "numeric, got object"),
    (None, "numeric, got NoneType"),
    (datetime.datetime(2020, 1, 1), "numeric, got datetime"),
    (1 + 2j, "complex128"),
    (np.array([1j]), "complex"),
    (True, "booleans"),
    (np.array([True, False]), "booleans"),
    (np.datetime64("2020-01-01"), "datetime64"),
    (np.timedelta64(1, "s"), "timedelta64"),
])
def test_unsupported_data(value, message):
    with pytest.raises(TypeError, match=message):
        iv.IntervalArray(value)
    with pytest.raises(TypeError, match=message):
        X + value
    with pytest.raises(TypeError, match=message):
        iv.sqrt(value)


def test_long_double_is_rounded_outward_or_refused():
    """A longdouble has more bits than a double: rounding it to nearest loses containment."""
    v = np.longdouble(1) / 3
    if np.finfo(np.longdouble).nmant <= 52:
        pytest.skip("longdouble is a double here")
    try:
        x = iv.IntervalArray(v)
    except TypeError as exc:
        assert "longdouble" in str(exc) or "float128" in str(exc)
        return
    exact = Fraction(*v.as_integer_ratio())
    assert Fraction(float(x.lo)) <= exact <= Fraction(float(x.hi)), f"{x} misses {v!r}"


OPERATIONS = {
    "X + nan": lambda: X + NAN, "nan + X": lambda: NAN + X, "X - nan": lambda: X - NAN,
    "nan - X": lambda: NAN - X, "X * nan": lambda: X * NAN, "nan * X": lambda: NAN * X,
    "X / nan": lambda: X / NAN, "nan / X": lambda: NAN / X, "X ** nan": lambda: X ** NAN,
    "nan ** X": lambda: NAN ** X, "np.add": lambda: np.add(X, NAN),
    "np.float64": lambda: np.float64(NAN) * X, "ndarray": lambda: np.array([1.0, NAN]) + X,
    "pow": lambda: iv.pow(X, NAN), "minimum": lambda: iv.minimum(X, NAN),
    "maximum": lambda: iv.maximum(NAN, X), "hull": lambda: iv.hull(X, NAN),
    "intersect": lambda: iv.intersect(X, NAN), "subset": lambda: iv.subset(NAN, X),
    "div_extended": lambda: iv.div_extended(X, NAN), "matmul": lambda: X @ np.array([1.0, NAN]),
    "contains": lambda: X.contains(NAN), "sin": lambda: iv.sin(NAN),
}


@pytest.mark.parametrize("name", OPERATIONS)
def test_nan_operand_raises(name):
    with pytest.raises(ValueError, match="NaN"):
        OPERATIONS[name]()


def test_non_integer_pown_exponent():
    for n in (2.0, NAN, True, "2"):
        with pytest.raises(TypeError, match="pown exponent must be an integer"):
            iv.pown(X, n)


def test_no_implicit_float_conversion():
    with pytest.raises(TypeError, match="no single float value"):
        np.asarray(X)
    with pytest.raises(TypeError, match="truth value"):
        bool(X)
    with pytest.raises(TypeError, match="cannot be used as an index"):
        X[X]
    with pytest.raises(TypeError, match="0-d"):
        len(iv.interval(1))


@pytest.mark.parametrize("ufunc", [np.arcsinh, np.cbrt, np.floor, np.log10, np.expm1])
def test_unsupported_ufunc(ufunc):
    with pytest.raises(TypeError, match=f"numpy.{ufunc.__name__} is not supported"):
        ufunc(X)


def test_unsupported_ufunc_methods_and_keywords():
    with pytest.raises(TypeError, match=r"numpy.add.reduce is not supported"):
        np.add.reduce(X)
    with pytest.raises(TypeError, match=r"numpy.multiply.outer"):
        np.multiply.outer(X, X)
    with pytest.raises(TypeError, match="keyword arguments.*out"):
        np.sin(X, out=np.empty(2))


def test_points_must_be_real():
    with pytest.raises(TypeError, match="real numbers"):
        X.contains("a")


def test_matmul_with_empty_inner_dimension_is_zero():
    """numpy's rule: an empty sum is 0 (not None)."""
    C = iv.IntervalArray(np.ones((2, 0))) @ iv.IntervalArray(np.ones((0, 3)))
    assert isinstance(C, iv.IntervalArray) and C.shape == (2, 3)
    assert np.all(C.lo == 0) and np.all(C.hi == 0)
