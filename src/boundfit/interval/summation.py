"""Rigorous sums of intervals over axes, with numpy's ``axis`` and ``keepdims`` rules.

The sum of intervals is the interval of the sums of their bounds,

    [a_1, b_1] + ... + [a_n, b_n] = [a_1 + ... + a_n, b_1 + ... + b_n],

and boundfit computes it pairwise: a balanced tree of interval additions (the first half
of the terms added to the second half, log2(n) rounds of vectorized :func:`.arithmetic.add`),
each lower bound rounded down and each upper bound rounded up. Every partial sum therefore
encloses the exact partial sums of any reals chosen in the terms, and so does the total.
Each term passes through at most ceil(log2 n) directed roundings, each within 2**-52 of
its partial sum, so each bound lies within about ceil(log2 n) 2**-52 sum_i |bound_i| of the
exact one (a left-to-right loop: n - 1 in place of ceil(log2 n)).

Special values follow from interval addition: a sum with an empty term is empty; a sum of
no terms is [0, 0]; [-inf, x] + [y, inf] is entire; a bound that overflows becomes +-inf
(outward) or +-MAX (inward), as in every addition.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import arithmetic   # a module: array.py imports this one while arithmetic loads
from .array import IntervalArray, as_interval


def sum(x: Any, axis: Any = None, keepdims: bool = False) -> IntervalArray:
    """The rigorous sum over ``axis``: ``sum_i [a_i, b_i] = [sum_i a_i, sum_i b_i]``, every
    partial sum of lower bounds rounded down and of upper bounds rounded up.

    The terms are added pairwise (a balanced tree of vectorized interval additions), so
    each bound is within about ``ceil(log2 n) 2**-52 sum_i |bound_i|`` of the exact one.

    Parameters
    ----------
    x : IntervalArray or array_like
        The terms (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward).
    axis : None, int or tuple of int, optional
        The axes summed, as for ``np.sum`` (negative ones count from the end); default
        None: every axis.
    keepdims : bool, optional
        Keep the summed axes, with length 1 (default False: drop them).

    Returns
    -------
    IntervalArray
        An enclosure of sum_i x_i for every choice of reals x_i in the terms; empty
        where a term is empty, [0, 0] for a sum of no terms, and entire where
        [-inf, x] meets [y, inf].

    Raises
    ------
    numpy.exceptions.AxisError
        For an axis out of range (ValueError for a repeated one, TypeError for one that is
        not an integer).

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.sum([0.1, 0.2, 0.3])             # the exact sum of the three doubles
    interval(0.6, 0.6000000000000001)
    >>> x = iv.IntervalArray([[1, 2], [3, 4]], [[2, 3], [4, 5]])
    >>> iv.sum(x, axis=0)
    IntervalArray([4, 6], [6, 8])
    >>> iv.sum(x, axis=1, keepdims=True)
    IntervalArray([[3],
                   [7]],
                  [[5],
                   [9]])
    """
    x = as_interval(x)
    axes = normalize_axes(axis, x.ndim)
    kept = [k for k in range(x.ndim) if k not in axes]
    shape = (math.prod(x.shape[k] for k in axes),) + tuple(x.shape[k] for k in kept)
    order = list(axes) + kept                  # the summed axes first, as one
    terms = IntervalArray._make(x.lo.transpose(order).reshape(shape),
                                x.hi.transpose(order).reshape(shape), x._may_be_empty)
    total = pairwise_sum(terms)
    if keepdims:
        return total.reshape(tuple(1 if k in axes else n for k, n in enumerate(x.shape)))
    return total


def pairwise_sum(terms: IntervalArray) -> IntervalArray:
    """The rigorous sum over the first axis: while more than one term is left, the first
    half is added to the second half (an odd last term waits for the next round). The
    halves are contiguous blocks of a C-ordered array, so no round copies its operands."""
    if terms.shape[0] == 0:
        zeros = np.zeros(terms.shape[1:])
        return IntervalArray._make(zeros, zeros.copy(), False)
    while terms.shape[0] > 1:
        n = terms.shape[0]
        half = n // 2
        pairs = arithmetic.add(terms[:half], terms[half:2 * half])
        terms = pairs if n % 2 == 0 else _append(pairs, terms[n - 1:])
    return terms[0]


def _append(front: IntervalArray, last: IntervalArray) -> IntervalArray:
    return IntervalArray._make(np.concatenate([front.lo, last.lo]),
                               np.concatenate([front.hi, last.hi]),
                               front._may_be_empty or last._may_be_empty)


def normalize_axes(axis: Any, ndim: int) -> tuple[int, ...]:
    """``axis`` (None, an int or a tuple of ints) as sorted nonnegative axes of an
    ``ndim``-dimensional array; numpy's AxisError when one is out of range, ValueError
    when one repeats, TypeError when one is not an integer."""
    if axis is None:
        return tuple(range(ndim))
    items = axis if isinstance(axis, tuple) else (axis,)
    axes = []
    for a in items:
        if isinstance(a, (bool, np.bool_)) or not isinstance(a, (int, np.integer)):
            raise TypeError(f"axis must be None, an integer or a tuple of integers, "
                            f"got {type(a).__name__}")
        a = int(a)
        if not -ndim <= a < ndim:
            raise np.exceptions.AxisError(a, ndim)
        axes.append(a % ndim)
    if len(set(axes)) != len(axes):
        raise ValueError(f"axis {tuple(int(a) for a in items)} repeats an axis")
    return tuple(sorted(axes))
