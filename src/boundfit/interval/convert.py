"""Exact numbers to float bounds, rounded outward: the one place where values enter.

A double is exact. Every other number (a Python int beyond 2**53, a ``Fraction``, a
``Decimal``, a ``np.longdouble``, decimal text such as ``"0.1"`` read from a file) stands
for a real that a double may not hold, so it enters as the tightest enclosure: its lower
bound rounded down, its upper bound rounded up (one ulp apart where it is not a double).

``bounds(value, direction)`` converts array-likes for one side (-1: lower bounds rounded
down, +1: upper bounds rounded up), ``outward(value)`` both sides in one conversion of each
exact value; ``enclose(values)`` returns an IntervalArray holding
each exact value, decimal strings included. Predicates need more than an enclosure (2**53 + 1
is not in [2**53, 2**53]): ``exact_points`` keeps, where a value is not a double, its exact
rational value; ``integers`` tells which values are integers (the exponents of ``**``).
"""

from __future__ import annotations

import math
import numbers
from decimal import Decimal, InvalidOperation
from fractions import Fraction
from typing import Any

import numpy as np

from .printing import plain_repr
from .rounding import INF, MAX


def bounds(value: Any, name: str, direction: int) -> np.ndarray:
    """Float64 array of ``value`` rounded downward (direction -1) or upward (+1).

    Floats pass as they are. Integers beyond 2**53, Fractions, Decimals and long doubles
    (also inside lists, where numpy would round them to nearest) round outward. Raises
    TypeError for text, non-numbers and booleans (:func:`outward` and :func:`enclose`
    convert both sides at once, the second decimal text too).
    """
    arr = _as_array(value)
    kind = arr.dtype.kind
    if kind in "US":
        raise TypeError(f"{name} must be real numbers, got dtype {arr.dtype}")
    if kind == "O":
        try:
            items = [exact_to_float(v, direction) for v in arr.ravel()]
        except TypeError as exc:
            raise TypeError(f"{name} must be numeric, got {exc}") from None
        return np.array(items, dtype=np.float64).reshape(arr.shape)
    if kind == "f":
        if arr.dtype.itemsize <= 8:
            return arr.astype(np.float64, copy=False)
        with np.errstate(all="ignore"):   # long double: round outward, not to nearest
            out = arr.astype(np.float64)
            off = (out > arr) if direction < 0 else (out < arr)
            return np.where(off, np.nextafter(out, direction * INF), out)
    if kind in "iu":
        out = arr.astype(np.float64)
        big = np.abs(out) >= 2.0**53
        if big.any():
            flat = out.reshape(-1).copy()
            src = arr.reshape(-1)
            for i in np.flatnonzero(big.reshape(-1)):
                flat[i] = exact_to_float(int(src[i]), direction)
            out = flat.reshape(arr.shape)
        return out
    if kind == "b":
        raise TypeError(f"{name} must be numeric, got booleans")
    raise TypeError(f"{name} must be real numbers, got dtype {arr.dtype}")


def _as_array(value: Any) -> np.ndarray:
    """``np.asarray``, except that a list or tuple holding numbers a double may not hold
    (big ints, Fractions, Decimals, long doubles) stays an object array instead of being
    rounded to nearest by numpy; so does one mixing text with numbers (numpy would turn
    the numbers into text: float32 0.1 into the decimal "0.1")."""
    if isinstance(value, np.ndarray):
        return value
    if isinstance(value, (list, tuple)):
        arr = np.asarray(value, dtype=object)
        items = arr.ravel() if arr.dtype == object else ()
        text = [isinstance(v, str) for v in items]
        if any(_needs_exact(v) for v in items) or (any(text) and not all(text)):
            return arr
    if isinstance(value, (Fraction, Decimal)) or (isinstance(value, int)
                                                  and not isinstance(value, bool)
                                                  and abs(value) >= 2**53):
        return np.array(value, dtype=object)
    return np.asarray(value)


def _needs_exact(v: Any) -> bool:
    if isinstance(v, (bool, np.bool_, float, np.float64, np.float32, np.float16)):
        return False
    return isinstance(v, (int, Fraction, Decimal, np.integer, np.longdouble))


def exact_to_float(v: Any, direction: int, text: bool = False) -> float:
    """A float below (direction -1) or above (+1) the exact value of a number or (with
    ``text``) of decimal text; floats are returned as they are."""
    if isinstance(v, (bool, np.bool_)):
        raise TypeError(f"{type(v).__name__} {plain_repr(v)}")
    if isinstance(v, (float, np.float64, np.float32, np.float16)):
        return float(v)
    if isinstance(v, str) and not text:
        raise TypeError(f"str {plain_repr(v)}")
    if isinstance(v, (str, Decimal)):
        return _decimal_to_float(_decimal(v), direction)
    try:
        exact = _exact(v)
    except _NotANumber:                  # NaN passes on, as a float NaN does
        return math.nan
    if exact is None:                    # an infinity
        return INF if float(v) > 0 else -INF
    try:
        f = float(exact)
    except OverflowError:
        big = MAX if (exact > 0) == (direction < 0) else INF
        return big if exact > 0 else -big
    if direction < 0 and Fraction(f) > exact:
        f = float(np.nextafter(f, -INF))
    elif direction > 0 and Fraction(f) < exact:
        f = float(np.nextafter(f, INF))
    return f


def _decimal(v: str | Decimal) -> Decimal:
    if isinstance(v, Decimal):
        return v
    try:
        return Decimal(v.strip())
    except InvalidOperation:
        raise TypeError(f"text {str(v)!r} is not a decimal number") from None


def _decimal_to_float(d: Decimal, direction: int) -> float:
    """A Decimal rounded down (direction -1) or up (+1), without building its Fraction
    (10**999999999 for 1e-999999999): float() of a Decimal is correctly rounded, and
    Decimal(f).compare(d), exact, says on which side of d the double f lies (beyond the
    double range f is +-inf, and the step towards d gives +-MAX)."""
    return _pair(d)[0 if direction < 0 else 1]


class _NotANumber(ValueError):
    """A NaN of an exact type (Decimal, long double)."""


def _exact(v: Any) -> Fraction | None:
    """The exact rational value of v (None for an infinity); TypeError if not a number."""
    if isinstance(v, (str, np.str_)):
        v = _decimal(v)
    if isinstance(v, Decimal):
        if v.is_nan():
            raise _NotANumber(v)
        return None if v.is_infinite() else Fraction(v)
    if isinstance(v, np.longdouble):
        if not np.isfinite(v):
            if np.isnan(v):
                raise _NotANumber(v)
            return None
        return Fraction(*v.as_integer_ratio())
    if isinstance(v, np.integer):
        return Fraction(int(v))
    if not isinstance(v, numbers.Real):
        raise TypeError(f"{type(v).__name__} {plain_repr(v)}")
    return Fraction(v)


def exact_points(value: Any, name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """(down, up, exact) for real numbers: ``down <= v <= up`` rounded outward, and, where
    ``down < up`` (v is not a double, so ``down < v < up`` with no double in between), the
    exact value v as a Fraction in the object array ``exact`` (None if every v is a double).
    Raises ValueError for NaN, TypeError for non-numbers."""
    arr = _as_array(value)
    down, up = outward(arr, name)
    if np.isnan(down).any():
        raise ValueError(f"{name} must not be NaN")
    if down is up:                       # doubles, passed as they are
        return down, up, None
    gap = down != up
    if not gap.any():
        return down, up, None
    exact = np.full(arr.shape, None, dtype=object)
    for i in np.argwhere(gap):
        exact[tuple(i)] = _exact(arr[tuple(i)])
    return down, up, exact


def integers(value: Any) -> tuple[Any, Any]:
    """(n, integral): which real values are integers, and those integers exactly.

    For a scalar: (int, True) or (None, False). For an array-like: an integer array n
    (int64, or object holding Python ints beyond its range) with 0 where the value is not
    an integer, and the boolean array ``integral``. Floats, long doubles, Fractions and
    Decimals count by their value (2.0 and Fraction(4, 2) are integers); booleans, NaN,
    infinities and non-numbers are not.
    """
    if isinstance(value, int) and not isinstance(value, bool):
        return value, True
    if isinstance(value, float):
        return (int(value), True) if value.is_integer() else (None, False)
    arr = _as_array(value)
    kind = arr.dtype.kind
    if kind == "i" or (kind == "u" and (arr.size == 0 or arr.max() < 2**63)):
        n, integral = arr.astype(np.int64), np.ones(arr.shape, dtype=bool)
    elif kind == "f" and not (np.abs(arr[np.isfinite(arr)]) >= 2.0**63).any():
        with np.errstate(invalid="ignore"):
            integral = np.isfinite(arr) & (arr == np.floor(arr))
        n = np.where(integral, arr, 0).astype(np.int64)
    elif kind in "ufO":                  # beyond int64, or exact numbers: one by one
        items = [_integer_or_none(v) for v in arr.ravel()]
        integral = np.array([v is not None for v in items], dtype=bool).reshape(arr.shape)
        n = _int_array([0 if v is None else v for v in items]).reshape(arr.shape)
    else:
        n, integral = np.zeros(arr.shape, dtype=np.int64), np.zeros(arr.shape, dtype=bool)
    if arr.ndim == 0:
        return (int(n), True) if integral else (None, False)
    return n, integral


def _integer_or_none(v: Any) -> int | None:
    if isinstance(v, (bool, np.bool_)):
        return None
    try:
        exact = _exact(v)
    except (TypeError, ValueError, OverflowError):     # not a number, NaN, infinity
        return None
    return int(exact) if exact is not None and exact.denominator == 1 else None


def _int_array(items: list[int]) -> np.ndarray:
    """int64 where every integer fits, else an object array of Python ints."""
    try:
        return np.array(items, dtype=np.int64)
    except OverflowError:
        return np.array(items, dtype=object)


def enclose(values: Any):
    """The tightest IntervalArray holding each exact value: [v rounded down, v rounded up].

    The one entry for decimal text (read from a file, say), which :func:`as_interval` and
    :func:`interval` refuse: ``"0.1"`` means the real 1/10, which no double holds, so it
    becomes the two doubles around it; a value that is a double stays a point.

    Parameters
    ----------
    values : number, str or array_like
        Numbers of any exact type (floats, ints of any size, ``Fraction``, ``Decimal``,
        ``np.longdouble``) or decimal text, or arrays and nested lists of them; beyond the
        double range a value becomes [MAX, inf] (or [-inf, -MAX]).

    Returns
    -------
    IntervalArray
        Of the shape of ``values`` (0-d for a single value).

    Raises
    ------
    TypeError
        For text that is not a decimal number, booleans and non-numbers.
    ValueError
        For NaN (``"nan"`` included).

    Examples
    --------
    >>> from fractions import Fraction
    >>> from boundfit import interval as iv
    >>> iv.enclose("0.1")
    interval(0.09999999999999999, 0.1)
    >>> iv.enclose(["0.1", "0.5"])
    IntervalArray([0.09999999999999999,                 0.5],
                  [                0.1,                 0.5])
    >>> iv.enclose([Fraction(1, 3), 2**53 + 1])
    IntervalArray([ 0.3333333333333333,    9007199254740992],
                  [0.33333333333333337,    9007199254740994])
    """
    from .array import IntervalArray
    return IntervalArray(*outward(values, "values", text=True))


def outward(value: Any, name: str, text: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(down, up): ``value`` rounded downward and upward as :func:`bounds` does, each exact
    value converted once for both sides. With ``text``, strings are decimal text."""
    arr = _as_array(value)
    if arr.dtype.kind == "O" or (text and arr.dtype.kind in "US"):
        try:
            pairs = [_pair(v, text) for v in arr.ravel()]
        except TypeError as exc:
            raise TypeError(f"{name} must be numeric, got {exc}") from None
        return (np.array([p[0] for p in pairs], dtype=np.float64).reshape(arr.shape),
                np.array([p[1] for p in pairs], dtype=np.float64).reshape(arr.shape))
    return bounds(arr, name, -1), bounds(arr, name, +1)   # numbers: vectorized per side


def _pair(v: Any, text: bool = False) -> tuple[float, float]:
    """(down, up) of one exact value; decimal text and Decimals with one float() and one
    exact comparison (as :func:`_decimal_to_float`, for both sides at once)."""
    if isinstance(v, str) and not text:
        raise TypeError(f"str {plain_repr(v)}")
    if not isinstance(v, (str, Decimal)):
        return exact_to_float(v, -1), exact_to_float(v, +1)
    d = _decimal(v)
    if d.is_nan():
        return math.nan, math.nan
    f = float(d)
    side = Decimal(f).compare(d)
    down = float(np.nextafter(f, -INF)) if side > 0 else f
    up = float(np.nextafter(f, INF)) if side < 0 else f
    return down, up
