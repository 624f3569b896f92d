"""The four operations: tightest enclosures of {x o y : x in X, y in Y}.

Each bound is the float result rounded in the safe direction through the exact
error terms of :mod:`rounding`, so +, -, x, / give the tightest binary64 enclosure wherever
the error-free transformations apply (all but the tiny/huge ranges, where one ulp is added).
Division by an interval containing zero returns the hull of the quotient set;
:func:`div_extended` returns it as two pieces.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import rounding as rnd
from .array import IntervalArray
from .elementwise import accelerated, apply

INF = rnd.INF


def _add_kernel(al, ah, bl, bh):
    return rnd.add_down(al, bl), rnd.add_up(ah, bh)


def _sub_kernel(al, ah, bl, bh):
    return rnd.add_down(al, -bh), rnd.add_up(ah, -bl)


def _neg_kernel(al, ah):
    return -ah, -al


def _mul_kernel(al, ah, bl, bh):
    """For a fixed x, min over y in [bl, bh] of x*y is x*bl if x >= 0 else x*bh (max:
    the other bound), so each bound of the product is the better of two products."""
    lo_nonneg, hi_nonneg = al >= 0, ah >= 0
    lo = np.minimum(rnd.mul_down(al, np.where(lo_nonneg, bl, bh)),
                    rnd.mul_down(ah, np.where(hi_nonneg, bl, bh)))
    hi = np.maximum(rnd.mul_up(al, np.where(lo_nonneg, bh, bl)),
                    rnd.mul_up(ah, np.where(hi_nonneg, bh, bl)))
    return lo, hi


def _regular_div(al, ah, bl, bh):
    """X / Y for 0 not in Y: the quotient is monotone in each variable on the box, so each
    bound is one quotient, chosen by the signs (for Y > 0: lo = al / (bh if al >= 0 else bl),
    hi = ah / (bl if ah >= 0 else bh); Y < 0 mirrors)."""
    b_pos = bl > 0
    x_lo = np.where(b_pos, al, ah)
    y_lo = np.where(b_pos, np.where(al >= 0, bh, bl), np.where(ah >= 0, bh, bl))
    x_hi = np.where(b_pos, ah, al)
    y_hi = np.where(b_pos, np.where(ah >= 0, bl, bh), np.where(al >= 0, bl, bh))
    return rnd.div_down(x_lo, y_lo), rnd.div_up(x_hi, y_hi)


def _div_kernel(al, ah, bl, bh):
    b_has0 = (bl <= 0) & (bh >= 0)
    if not b_has0.any():
        return _regular_div(al, ah, bl, bh) + (None,)
    safe_bl = np.where(b_has0, 1.0, bl)
    safe_bh = np.where(b_has0, 1.0, bh)
    lo, hi = _regular_div(al, ah, safe_bl, safe_bh)
    (lo1, hi1), (lo2, hi2) = _zero_divisor_pieces(al, ah, bl, bh)
    lo = np.where(b_has0, np.fmin(lo1, lo2), lo)
    hi = np.where(b_has0, np.fmax(hi1, hi2), hi)
    empty = b_has0 & (lo > hi)
    return lo, hi, empty


def _zero_divisor_pieces(al, ah, bl, bh):
    """The two pieces of X / Y for Y containing 0 (each may be empty: lo > hi).

    With Y = [bl, bh] containing 0: 0 inside X gives entire, X = [0, 0] gives [0, 0];
    X >= 0 gives [-inf, al/bl] (if bl < 0) and [al/bh, inf] (if bh > 0); X <= 0 mirrors.
    Y = [0, 0] gives empty.
    """
    a_pos = al >= 0
    a_neg = ah <= 0
    a_has0 = ~a_pos & ~a_neg
    a_zero = (al == 0) & (ah == 0)
    b_zero = (bl == 0) & (bh == 0)
    with np.errstate(all="ignore"):
        left_hi = np.where(a_pos, rnd.div_up(al, bl), rnd.div_up(ah, bh))
        right_lo = np.where(a_pos, rnd.div_down(al, bh), rnd.div_down(ah, bl))
    has_left = np.where(a_pos, bl < 0, bh > 0)
    has_right = np.where(a_pos, bh > 0, bl < 0)
    lo1 = np.where(has_left, -INF, INF)
    hi1 = np.where(has_left, left_hi, -INF)
    lo2 = np.where(has_right, right_lo, INF)
    hi2 = np.where(has_right, INF, -INF)
    # 0 inside X: one piece, entire; X = [0, 0]: [0, 0]; Y = [0, 0]: nothing.
    one_piece = a_has0 | a_zero
    lo1 = np.where(one_piece, np.where(a_zero, 0.0, -INF), lo1)
    hi1 = np.where(one_piece, np.where(a_zero, 0.0, INF), hi1)
    lo2 = np.where(one_piece, INF, lo2)
    hi2 = np.where(one_piece, -INF, hi2)
    lo1 = np.where(b_zero, INF, lo1)
    hi1 = np.where(b_zero, -INF, hi1)
    lo2 = np.where(b_zero, INF, lo2)
    hi2 = np.where(b_zero, -INF, hi2)
    return (lo1, hi1), (lo2, hi2)


def add(a: Any, b: Any) -> IntervalArray:
    """``A + B = [a.lo + b.lo, a.hi + b.hi]``, the lower bound rounded down, the upper up.

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward), broadcast together like numpy arrays.

    Returns
    -------
    IntervalArray
        The tightest binary64 enclosure of {x + y : x in A, y in B} (the exact error of
        each bound decides its rounding); empty where an operand is empty. A bound that
        overflows becomes +-inf (outward), [-inf, x] + [y, inf] is entire.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.add(iv.interval(0.1), iv.interval(0.2))     # the exact sum of the two doubles
    interval(0.3, 0.30000000000000004)
    >>> iv.add(iv.interval(1, 2), iv.IntervalArray([0, 10], [1, 20]))
    IntervalArray([ 1, 11], [ 3, 22])
    """
    return apply(_add_kernel, a, b, accel=accelerated("add"))


def sub(a: Any, b: Any) -> IntervalArray:
    """``A - B = [a.lo - b.hi, a.hi - b.lo]``, the lower bound rounded down, the upper up.

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward), broadcast together like numpy arrays.

    Returns
    -------
    IntervalArray
        The tightest binary64 enclosure of {x - y : x in A, y in B}; empty where an
        operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.sub(iv.interval(1, 2), iv.interval(0.5, 3))
    interval(-2, 1.5)
    >>> x = iv.interval(0, 1)
    >>> iv.sub(x, x)                # each occurrence ranges on its own: not [0, 0]
    interval(-1, 1)
    """
    return apply(_sub_kernel, a, b, accel=accelerated("sub"))


def neg(a: Any) -> IntervalArray:
    """``-A = [-a.hi, -a.lo]`` (exact: no rounding).

    Parameters
    ----------
    a : IntervalArray or array_like
        The operand (anything :func:`as_interval` takes).

    Returns
    -------
    IntervalArray
        {-x : x in A}; empty where A is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.neg(iv.interval(1, float("inf")))
    interval(float('-inf'), -1)
    """
    return apply(_neg_kernel, a)


def mul(a: Any, b: Any) -> IntervalArray:
    """``A * B = {x y : x in A, y in B}``: [min, max] of the products of bounds, rounded outward.

    Each bound is the better of two products chosen by the signs of the bounds of A, so
    only the needed products are rounded. 0 * inf counts as 0: the bounds are limits of
    real products, and every real times 0 is 0.

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward), broadcast together like numpy arrays.

    Returns
    -------
    IntervalArray
        The tightest binary64 enclosure of {x y : x in A, y in B} (one ulp wider where a
        product's exact error is not available: tiny or huge operands, below
        ``rounding.TINY`` or above ``rounding.HUGE``); empty where an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.mul(iv.interval(-1, 2), iv.interval(3, 4))
    interval(-4, 8)
    >>> iv.mul(iv.interval(0.1), iv.interval(3))        # 3 times the double 0.1
    interval(0.3, 0.30000000000000004)
    >>> iv.mul(iv.interval(0), iv.interval(1, float("inf")))
    interval(0, 0)
    """
    return apply(_mul_kernel, a, b, accel=accelerated("mul"))


def div(a: Any, b: Any) -> IntervalArray:
    """``A / B = hull {x / y : x in A, y in B, y != 0}`` (IEEE 1788 set-based division).

    A divisor interval containing 0 is no error: its zero is left out of the set, so
    [1, 2] / [0, 1] = [1, inf], [1, 2] / [-1, 1] is entire (the hull of
    [-inf, -1] and [1, inf]: :func:`div_extended` keeps the two pieces) and A / [0, 0] is
    empty.

    Parameters
    ----------
    a : IntervalArray or array_like
        The dividend (anything :func:`as_interval` takes).
    b : IntervalArray or array_like
        The divisor, broadcast with ``a`` like numpy arrays.

    Returns
    -------
    IntervalArray
        The enclosure, rounded outward (tightest wherever the quotients' remainders are
        exact, as for :func:`mul`); empty where an operand is empty or B = [0, 0].

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.div(iv.interval(1), iv.interval(3))
    interval(0.3333333333333333, 0.33333333333333337)
    >>> iv.div(iv.interval(1, 2), iv.interval(0, 1))
    interval(1, float('inf'))
    >>> iv.div(iv.interval(1, 2), iv.interval(-1, 1))
    interval(float('-inf'), float('inf'))
    >>> iv.div(iv.interval(1, 2), iv.interval(0))
    empty()
    """
    return apply(_div_kernel, a, b, creates_empty=True, accel=accelerated("div"))


def div_extended(a: Any, b: Any) -> tuple[IntervalArray, IntervalArray]:
    """The quotient set ``{x / y : x in A, y in B, y != 0}`` as two intervals (the division
    of IEEE 1788 mulRevToPair).

    Where B contains 0 in its interior and A excludes 0, the set has two unbounded pieces,
    e.g. [1, 2] / [-1, 1] = [-inf, -1] and [1, inf]; elsewhere the first piece is
    ``div(a, b)`` and the second is empty (a single piece always comes first).

    Parameters
    ----------
    a : IntervalArray or array_like
        The dividend (anything :func:`as_interval` takes).
    b : IntervalArray or array_like
        The divisor, broadcast with ``a`` like numpy arrays.

    Returns
    -------
    lower, upper : IntervalArray
        The two pieces, bounds rounded outward, ``lower`` below ``upper`` where both are
        nonempty; both empty where an operand is empty or B = [0, 0].

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.div_extended(iv.interval(1, 2), iv.interval(-1, 1))
    (interval(float('-inf'), -1), interval(1, float('inf')))
    >>> iv.div_extended(iv.interval(1, 2), iv.interval(4, 8))
    (interval(0.125, 0.5), empty())
    """
    return (apply(_div_piece_kernel(0), a, b, creates_empty=True),
            apply(_div_piece_kernel(1), a, b, creates_empty=True))


def _div_piece_kernel(piece: int):
    def kernel(al, ah, bl, bh):
        b_has0 = (bl <= 0) & (bh >= 0)
        (lo1, hi1), (lo2, hi2) = _zero_divisor_pieces(al, ah, bl, bh)
        only_second = lo1 > hi1                  # a single piece always comes first
        pieces = ((np.where(only_second, lo2, lo1), np.where(only_second, hi2, hi1)),
                  (np.where(only_second, INF, lo2), np.where(only_second, -INF, hi2)))
        if piece == 0:
            lo, hi = _div_kernel(al, ah, bl, bh)[:2]
        else:
            lo, hi = np.full(al.shape, INF), np.full(al.shape, -INF)
        lo = np.where(b_has0, pieces[piece][0], lo)
        hi = np.where(b_has0, pieces[piece][1], hi)
        return lo, hi, lo > hi
    return kernel


def recip(a: Any) -> IntervalArray:
    """``1 / A = hull {1 / x : x in A, x != 0}``, with the zero rules of :func:`div`.

    Parameters
    ----------
    a : IntervalArray or array_like
        The operand (anything :func:`as_interval` takes).

    Returns
    -------
    IntervalArray
        The enclosure, rounded outward; [1/a.hi, inf] for A = [0, a.hi], entire where 0 is
        inside A, empty for A = [0, 0] or empty A.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.recip(iv.interval(2, 4))
    interval(0.25, 0.5)
    >>> iv.recip(iv.interval(0, 2))
    interval(0.5, float('inf'))
    """
    return div(1.0, a)
