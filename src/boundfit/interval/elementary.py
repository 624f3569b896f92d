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

from . import rounding as rnd
from .array import IntervalArray, as_interval
from .kernel import accelerated, apply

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


def power_up(base: np.ndarray, n: int) -> np.ndarray:
    """An upper bound of base**n for base >= 0 and n >= 1 (binary powering, rounded up)."""
    result = None
    square = base
    while True:
        if n & 1:
            result = square if result is None else rnd.mul_up(result, square)
        n >>= 1
        if not n:
            return result
        square = rnd.mul_up(square, square)


def power_down(base: np.ndarray, n: int) -> np.ndarray:
    """A lower bound of base**n for base >= 0 and n >= 1 (binary powering, rounded down)."""
    result = None
    square = base
    while True:
        if n & 1:
            result = square if result is None else np.maximum(rnd.mul_down(result, square), 0.0)
        n >>= 1
        if not n:
            return result
        square = np.maximum(rnd.mul_down(square, square), 0.0)


def _pown_kernel(n: int):
    def kernel(lo, hi):
        if n % 2 == 0:
            mig, mag = _mig_mag(lo, hi)
            return power_down(mig, n), power_up(mag, n)
        low = np.where(lo >= 0, power_down(np.abs(lo), n), -power_up(np.abs(lo), n))
        high = np.where(hi >= 0, power_up(np.abs(hi), n), -power_down(np.abs(hi), n))
        return low, high
    return kernel


def abs(x: Any) -> IntervalArray:  # noqa: A001  (the interval counterpart of abs)
    """|X| = [mig X, mag X]."""
    return apply(_abs_kernel, x)


def sqr(x: Any) -> IntervalArray:
    """X**2 as one occurrence of X: sqr([-1, 1]) = [0, 1] (while [-1,1]*[-1,1] = [-1, 1])."""
    return apply(_sqr_kernel, x, accel=accelerated("sqr"))


def sqrt(x: Any) -> IntervalArray:
    """sqrt of X intersected with [0, inf]; sqrt([-1, 4]) = [0, 2], sqrt([-2, -1]) is empty."""
    return apply(_sqrt_kernel, x, creates_empty=True, accel=accelerated("sqrt"))


def exp(x: Any) -> IntervalArray:
    return apply(_exp_kernel, x)


def log(x: Any) -> IntervalArray:
    """Natural log of X intersected with (0, inf]; log([0, 1]) = [-inf, 0], log([-2, 0]) empty."""
    return apply(_log_kernel, x, creates_empty=True)


def pown(x: Any, n: int) -> IntervalArray:
    """X**n for an integer n (IEEE 1788 pown): defined for negative x; x**0 = 1.

    Negative n gives 1 / X**|n| with the division's zero rules: pown([0, 0], -1) is empty,
    pown([-1, 1], -2) = [1, inf].
    """
    if isinstance(n, (bool, np.bool_)) or not isinstance(n, (int, np.integer)):
        raise TypeError(f"pown exponent must be an integer, got {type(n).__name__}")
    n = int(n)
    x = as_interval(x)
    if n == 0:
        return apply(lambda lo, hi: (np.ones_like(lo), np.ones_like(hi)), x)
    if n == 1:
        return x
    if n == 2:
        return sqr(x)
    if n < 0:
        # Both are enclosures; 1 / x**|n| is tight for moderate x, (1/x)**|n| where x**|n|
        # would overflow. Their intersection keeps the better bound of each.
        from .arithmetic import div, recip
        from .setops import intersect
        return intersect(div(1.0, pown(x, -n)), pown(recip(x), -n))
    return apply(_pown_kernel(n), x)


def pow(x: Any, y: Any) -> IntervalArray:  # noqa: A001  (IEEE 1788 pow)
    """X**Y = hull{x**y : x in X, x >= 0, y in Y, and y > 0 where x = 0}.

    Computed as exp(Y * log X) with 0 added where 0 is in X and Y has positive members;
    pow([-2, -1], Y) is empty (use pown for integer powers of negative numbers).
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

