"""Elementary functions: sqr, sqrt, pown, pow, exp, log, abs.

Set-based semantics: f(X) is the hull of {f(x) : x in X and in the domain of f}; a result
is empty when X misses the domain entirely (sqrt([-2, -1]), log([-2, 0])).
sqr, sqrt and pown use the exact error terms of :mod:`rounding` (sqr and sqrt are tightest,
pown is exact up to one rounding per multiplication); exp and log widen libm by
``rounding.LIBM_ULPS`` and keep the known signs (exp x >= 1 for x >= 0, log x >= 0 for
x >= 1), which makes them exact at exp 0 = 1 and log 1 = 0.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import convert, rounding as rnd
from .array import IntervalArray, as_interval
from .elementwise import accelerated, apply

INF = rnd.INF


def _mig_mag(lo, hi):
    contains0 = (lo <= 0) & (hi >= 0)
    mig = np.where(contains0, 0.0, np.minimum(np.abs(lo), np.abs(hi)))
    mag = np.maximum(np.abs(lo), np.abs(hi))
    return mig, mag


def _abs_kernel(lo, hi):
    return _mig_mag(lo, hi)


def _sqr_kernel(lo, hi):
    mig, mag = _mig_mag(lo, hi)
    return np.maximum(rnd.mul_down(mig, mig), 0.0), rnd.mul_up(mag, mag)


def _sqrt_kernel(lo, hi):
    empty = hi < 0
    lo_c = np.maximum(lo, 0.0)
    hi_c = np.maximum(hi, 0.0)
    return rnd.sqrt_down(lo_c), rnd.sqrt_up(hi_c), empty


def _exp_kernel(lo, hi):
    """exp, with exp(x) >= 1 for x >= 0 and <= 1 for x <= 0 imposed on the widened libm
    values: exact at 0, and inclusion monotone there."""
    low = np.maximum(rnd.libm_down(np.exp(lo)), lo >= 0)
    high = np.minimum(rnd.libm_up(np.exp(hi)), np.where(hi <= 0, 1.0, INF))
    return low, high


def _log_kernel(lo, hi):
    empty = hi <= 0
    low = np.where(lo <= 0, -INF, rnd.libm_down(np.log(np.maximum(lo, 0.0))))
    high = rnd.libm_up(np.log(np.maximum(hi, 0.0)))
    # log >= 0 from 1 on and <= 0 up to 1: exact at 1 and inclusion monotone there
    low = np.maximum(low, np.where(lo >= 1, 0.0, -INF))
    high = np.minimum(high, np.where(hi <= 1, 0.0, INF))
    return low, high, empty


def power_up(base: np.ndarray, n: Any) -> np.ndarray:
    """An upper bound of base**n for base >= 0: binary powering, each product rounded up.
    n is an integer >= 1, or an integer array >= 0 (broadcast with base)."""
    return _powering(base, n, rnd.mul_up)


def power_down(base: np.ndarray, n: Any) -> np.ndarray:
    """A lower bound of base**n for base >= 0 (as :func:`power_up`, rounded down)."""
    return _powering(base, n, lambda a, b: np.maximum(rnd.mul_down(a, b), 0.0))


def _powering(base: np.ndarray, n: Any, mul) -> np.ndarray:
    """base**n by squaring: base**n is the product of base**(2**k) over the bits k of n
    (the first factor taken as it is, not multiplied by 1, which rounding may move).
    A loop over the bits (at most 63: larger exponents saturate, see
    :func:`_saturated_power`), never over elements."""
    if np.ndim(n):
        return _powering_per_element(base, n, mul)
    n = int(n)
    if n >= _SATURATING:
        return _saturated_power(base, mul is rnd.mul_up)
    result, square = None, base
    while True:
        if n & 1:
            result = square if result is None else mul(result, square)
        n >>= 1
        if not n:
            return result
        square = mul(square, square)


#: From this exponent on, base**n of a double base >= 0 is 0, 1 or beyond the doubles: a
#: double b > 1 is at least 1 + 2**-52 and (1 + 2**-52)**(2**63) > exp(2047) > MAX; a double
#: b < 1 is at most 1 - 2**-53 and (1 - 2**-53)**(2**63) < exp(-1024), below the smallest
#: subnormal (about exp(-744.4)).
_SATURATING = 2**63
_SMALLEST = 5e-324


def _saturated_power(base: np.ndarray, up: bool) -> np.ndarray:
    """A bound of base**n for base >= 0 and n >= 2**63: upper (up) or lower."""
    if up:
        return np.where(base > 1, INF, np.where(base == 1, 1.0, np.where(base > 0, _SMALLEST, 0.0)))
    return np.where(base > 1, rnd.MAX, np.where(base == 1, 1.0, 0.0))


def _powering_per_element(base: np.ndarray, n: np.ndarray, mul) -> np.ndarray:
    """_powering with an integer array n >= 0 (broadcast with base); base**0 = 1."""
    if n.dtype == object:               # exponents beyond int64: those saturate
        huge = np.array([v >= _SATURATING for v in n.flat], dtype=bool).reshape(n.shape)
        small = _powering_per_element(base, np.where(huge, 0, n).astype(np.int64), mul)
        return np.where(huge, _saturated_power(base, mul is rnd.mul_up), small)
    shape = np.broadcast_shapes(np.shape(base), np.shape(n))
    result, started, square = np.ones(shape), np.zeros(shape, dtype=bool), base
    while True:
        odd = (n & 1).astype(bool)
        result = np.where(odd, np.where(started, mul(result, square), square), result)
        started = started | odd
        n = n >> 1
        if not np.any(n):
            return result
        square = mul(square, square)


def _pown_kernel(n: Any):
    """x**n for n >= 0 (an integer, or per element an integer array chunk passed last)."""
    def kernel(lo, hi, *per_element):
        m = per_element[0] if per_element else n
        if np.ndim(m) == 0:
            return _even_power(lo, hi, m) if m % 2 == 0 else _odd_power(lo, hi, m)
        even = (m % 2 == 0).astype(bool)
        (even_lo, even_hi), (odd_lo, odd_hi) = _even_power(lo, hi, m), _odd_power(lo, hi, m)
        return np.where(even, even_lo, odd_lo), np.where(even, even_hi, odd_hi)
    return kernel


def _even_power(lo, hi, m):
    """[mig**m, mag**m]: x**m for even m depends on |x| only."""
    mig, mag = _mig_mag(lo, hi)
    return power_down(mig, m), power_up(mag, m)


def _odd_power(lo, hi, m):
    """[lo**m, hi**m]: x**m is increasing for odd m."""
    low = np.where(lo >= 0, power_down(np.abs(lo), m), -power_up(np.abs(lo), m))
    high = np.where(hi >= 0, power_up(np.abs(hi), m), -power_down(np.abs(hi), m))
    return low, high


def abs(x: Any) -> IntervalArray:  # noqa: A001  (the interval counterpart of abs)
    """``|X| = {|x| : x in X} = [mig X, mag X]`` (exact: no rounding).

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward).

    Returns
    -------
    IntervalArray
        [0, mag X] where 0 is in X, else ``[min(|x.lo|, |x.hi|), max(|x.lo|, |x.hi|)]``;
        empty where X is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.abs(iv.interval(-3, 2))
    interval(0, 3)
    >>> iv.abs(iv.interval(-3, -2))
    interval(2, 3)
    """
    return apply(_abs_kernel, x)


def sqr(x: Any) -> IntervalArray:
    """``X**2 = {x**2 : x in X} = [mig(X)**2, mag(X)**2]``, rounded outward.

    One occurrence of X, so tighter than X * X, where the two factors range independently:
    sqr([-1, 1]) = [0, 1] while [-1, 1] * [-1, 1] = [-1, 1].

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward).

    Returns
    -------
    IntervalArray
        The tightest binary64 enclosure (each bound a product with its exact error term);
        empty where X is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.sqr(iv.interval(-1, 1))
    interval(0, 1)
    >>> iv.sqr(iv.interval(0.1))        # the square of the double 0.1, enclosed
    interval(0.01, 0.010000000000000002)
    """
    return apply(_sqr_kernel, x, accel=accelerated("sqr"))


def sqrt(x: Any) -> IntervalArray:
    """``sqrt X = {sqrt x : x in X, x >= 0}`` (X meets sqrt's domain [0, inf]).

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward).

    Returns
    -------
    IntervalArray
        [sqrt max(x.lo, 0), sqrt x.hi], each bound the correctly rounded root rounded
        outward (decided by the exact remainder): the tightest binary64 enclosure; empty
        where X lies below 0 or is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.sqrt(iv.interval(2))
    interval(1.414213562373095, 1.4142135623730951)
    >>> iv.sqrt(iv.interval(-1, 4))     # only the part in the domain
    interval(0, 2)
    >>> iv.sqrt(iv.interval(-2, -1))
    empty()
    """
    return apply(_sqrt_kernel, x, creates_empty=True, accel=accelerated("sqrt"))


def exp(x: Any) -> IntervalArray:
    """``exp X = {e**x : x in X} = [exp x.lo, exp x.hi]`` (exp is increasing).

    Each bound is libm's value widened by ``rounding.LIBM_ULPS`` ulps, with the known
    signs imposed (exp x >= 1 for x >= 0, exp x <= 1 for x <= 0), so exp [0, 0] = [1, 1]
    exactly and exp [-inf, 0] = [0, 1].

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward).

    Returns
    -------
    IntervalArray
        The enclosure, at most ``LIBM_ULPS`` ulps wider than the tightest at each end;
        an overflowing upper bound is inf; empty where X is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.exp(iv.interval(0, 1))
    interval(1, 2.718281828459046)
    >>> iv.exp(iv.interval(float("-inf"), 0))
    interval(0, 1)
    """
    return apply(_exp_kernel, x)


def log(x: Any) -> IntervalArray:
    """``log X = {ln x : x in X, x > 0}`` (X meets log's domain (0, inf]).

    Each bound is libm's value widened by ``rounding.LIBM_ULPS`` ulps, with the known
    signs imposed (log x >= 0 for x >= 1, log x <= 0 for x <= 1), so log [1, 1] = [0, 0]
    exactly. A lower bound of X at or below 0 gives -inf (the limit of log at 0).

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward).

    Returns
    -------
    IntervalArray
        The enclosure, at most ``LIBM_ULPS`` ulps wider than the tightest at each end;
        empty where X lies at or below 0 (log [-2, 0] is empty) or is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.log(iv.interval(1, 2))
    interval(0, 0.6931471805599455)
    >>> iv.log(iv.interval(0, 1))
    interval(float('-inf'), 0)
    >>> iv.log(iv.interval(-2, 0))
    empty()
    """
    return apply(_log_kernel, x, creates_empty=True)


def pown(x: Any, n: Any) -> IntervalArray:
    """``X**n = {x**n : x in X, x != 0 if n < 0}`` for an integer n (IEEE 1788 pown).

    Defined for negative x (unlike :func:`pow`); x**0 = 1 for every x. Odd n is increasing,
    even n depends on ``|x|`` only, and each bound comes from binary powering with every
    product rounded outward. A negative n gives ``1 / X**|n|`` with the zero rules of
    :func:`~boundfit.interval.div`: pown([0, 0], -1) is empty, pown([-1, 1], -2) = [1, inf].

    Parameters
    ----------
    x : IntervalArray or array_like
        The base (anything :func:`as_interval` takes).
    n : int or array_like of int
        The exponent: a Python or numpy integer of any size (not a float, not a bool), or
        an integer array broadcast with ``x``, one exponent per element.

    Returns
    -------
    IntervalArray
        The enclosure, rounded outward: exact up to one rounding per multiplication
        (sqr's tightest bounds for n = 2); empty where X is empty or X = [0, 0] and n < 0.

    Raises
    ------
    TypeError
        If ``n`` is not an integer or an integer array.

    Examples
    --------
    >>> import numpy as np
    >>> from boundfit import interval as iv
    >>> iv.pown(iv.interval(-2, 1), 3)
    interval(-8, 1)
    >>> iv.pown(iv.interval(-2, 1), np.array([2, 3]))
    IntervalArray([ 0, -8], [ 4,  1])
    >>> iv.pown(iv.interval(-1, 1), -2)
    interval(1, float('inf'))
    >>> iv.pown(iv.interval(0), -1)
    empty()
    """
    n = _integer_exponent(n)
    x = as_interval(x)
    if np.ndim(n):
        return _pown_array(x, n)
    if n == 0:
        return apply(lambda lo, hi: (np.ones_like(lo), np.ones_like(hi)), x)
    if n == 1:
        return x
    if n == 2:
        return sqr(x)
    if n < 0:
        return _reciprocal_power(x, -n, pown(x, -n))
    return apply(_pown_kernel(n), x)


def _reciprocal_power(x: IntervalArray, m: Any, x_to_m: IntervalArray) -> IntervalArray:
    """X**-m for m >= 1 from x_to_m = X**m. Both 1 / X**m and (1/X)**m are enclosures: the
    first is tight for moderate x, the second where X**m would overflow; their
    intersection keeps the better bound of each."""
    from .arithmetic import div, recip
    from .setops import intersect
    return intersect(div(1.0, x_to_m), pown(recip(x), m))


def _pown_array(x: IntervalArray, n: np.ndarray) -> IntervalArray:
    """pown with one integer exponent per element: the same bounds as the scalar pown."""
    m = np.abs(n)
    result = apply(_pown_kernel(None), x, data=(m,))
    negative = (n < 0).astype(bool)
    if not negative.any():
        return result
    return _select(negative, _reciprocal_power(x, m, result), result)


def _select(mask: np.ndarray, a: IntervalArray, b: IntervalArray) -> IntervalArray:
    """a where mask, else b (broadcast)."""
    lo = np.where(mask, a.lo, b.lo)
    hi = np.where(mask, a.hi, b.hi)
    return IntervalArray._make(lo, hi, a._may_be_empty or b._may_be_empty)


def _integer_exponent(n: Any) -> Any:
    """n as an int or an integer array; TypeError for anything else (2.0 included)."""
    if _is_int(n):
        return int(n)
    if isinstance(n, np.ndarray) and (n.dtype.kind in "iu" or (
            n.dtype == object and all(_is_int(v) for v in n.flat))):
        return convert.integers(n)[0]
    raise TypeError(f"pown exponent must be an integer (or an integer array), got "
                    f"{type(n).__name__}")


def _is_int(v: Any) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, bool)


def power(x: Any, y: Any) -> IntervalArray:
    """X ** y as the operator ``**`` and ``np.power`` mean it.

    An exponent given as numbers (a scalar or an array, of any exact type) means pown where
    it is an integer (2, 2.0, Fraction(4, 2), np.array([2])) and pow elsewhere, element by
    element: ``[-2, -1] ** 2 = [1, 4]``, ``[-2, -1] ** np.array([2, 0.5])`` is ([1, 4], empty).
    An IntervalArray exponent is a set of reals: always pow, even a point [2, 2] (the result
    must not change when the exponent interval grows by an ulp; see :func:`pow`).
    """
    if isinstance(y, IntervalArray):
        return pow(x, y)
    n, integral = convert.integers(y)
    if np.ndim(integral) == 0:
        return pown(x, n) if integral else pow(x, y)
    if integral.all():
        return pown(x, n)
    if not integral.any():
        return pow(x, y)
    return _select(integral, pown(x, n), pow(x, y))


def pow(x: Any, y: Any) -> IntervalArray:  # noqa: A001  (IEEE 1788 pow)
    """``X**Y = hull {x**y : x in X, y in Y, x > 0, or x = 0 and y > 0}`` (IEEE 1788 pow).

    The real power is defined for nonnegative bases only: the negative part of X is left
    out (pow([-2, -1], Y) is empty; use :func:`pown` for integer powers of negative
    numbers), and 0**y only for y > 0 (pow([0, 0], [0, 0]) is empty). The operator
    ``**`` calls :func:`pown` where its exponent is an integer number, and pow for an
    IntervalArray exponent, even a point [2, 2].

    Parameters
    ----------
    x : IntervalArray or array_like
        The base (anything :func:`as_interval` takes).
    y : IntervalArray or array_like
        The exponent, a set of reals, broadcast with ``x`` like numpy arrays.

    Returns
    -------
    IntervalArray
        exp(Y * log X) (each step rounded outward, so some ulps wider than the tightest),
        with 0 added where 0 is in X and Y has positive members; empty where an operand
        is empty or no pair (x, y) is in the domain.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.pow(iv.interval(0, 4), iv.interval(0.5))
    interval(0, 2.0000000000000013)
    >>> iv.pow(iv.interval(-2, 4), iv.interval(0.5))    # the negative bases are left out
    interval(0, 2.0000000000000013)
    >>> iv.pow(iv.interval(-2, -1), iv.interval(2))
    empty()
    >>> iv.pow(iv.interval(0), iv.interval(-1, 1))      # 0**y only for y > 0
    interval(0, 0)
    """
    from .arithmetic import mul
    x = as_interval(x)
    y = as_interval(y)
    positive_part = exp(mul(y, log(x)))
    zero_reachable = (x.lo <= 0) & (x.hi >= 0) & (y.hi > 0)
    zero_reachable = np.broadcast_to(zero_reachable, positive_part.shape)
    lo = np.where(zero_reachable, np.minimum(positive_part.lo, 0.0), positive_part.lo)
    hi = np.where(zero_reachable, np.maximum(positive_part.hi, 0.0), positive_part.hi)
    empty_input = np.broadcast_to(x.is_empty | y.is_empty, lo.shape)
    lo = np.where(empty_input, INF, lo)
    hi = np.where(empty_input, -INF, hi)
    return IntervalArray._make(lo, hi, True)

