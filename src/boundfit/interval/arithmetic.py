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
from .kernel import accelerated, apply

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
    """[a] + [b] = [a_lo + b_lo rounded down, a_hi + b_hi rounded up]."""
    return apply(_add_kernel, a, b, accel=accelerated("add"))


def sub(a: Any, b: Any) -> IntervalArray:
    """[a] - [b] = [a_lo - b_hi, a_hi - b_lo], rounded outward."""
    return apply(_sub_kernel, a, b, accel=accelerated("sub"))


def neg(a: Any) -> IntervalArray:
    return apply(_neg_kernel, a)


def mul(a: Any, b: Any) -> IntervalArray:
    """[a] * [b]: min and max of the four bound products, rounded outward (0 * inf = 0)."""
    return apply(_mul_kernel, a, b, accel=accelerated("mul"))


def div(a: Any, b: Any) -> IntervalArray:
    """[a] / [b]: the hull of {x / y : x in a, y in b, y != 0}.

    [1, 2] / [-1, 1] is entire, [1, 2] / [0, 1] is [1, inf], x / [0, 0] is empty.
    """
    return apply(_div_kernel, a, b, creates_empty=True, accel=accelerated("div"))


def div_extended(a: Any, b: Any) -> tuple[IntervalArray, IntervalArray]:
    """The quotient set {x / y : y != 0} as two intervals (lower piece first).

    Where b contains 0 in its interior and a excludes 0, the set has two unbounded
    pieces, e.g. [1, 2] / [-1, 1] = [-inf, -1] and [1, inf]; elsewhere the first piece is
    ``div(a, b)`` and the second is empty (a single piece always comes first).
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
    """1 / [a], with the same zero rules as :func:`div`."""
    return div(1.0, a)
