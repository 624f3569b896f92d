"""Set operations and comparisons: hull, intersect, minimum, maximum, subset, interior,
disjoint, equal. The empty set is the identity of hull and is a subset of everything."""

from __future__ import annotations

from typing import Any

import numpy as np

from .array import IntervalArray, as_interval
from .kernel import accelerated, apply


def hull(a: Any, b: Any) -> IntervalArray:
    """The smallest interval containing both (elementwise)."""
    a, b = as_interval(a), as_interval(b)
    lo = np.minimum(a.lo, b.lo)
    hi = np.maximum(a.hi, b.hi)
    return IntervalArray._make(lo, hi, a._may_be_empty and b._may_be_empty)


def intersect(a: Any, b: Any) -> IntervalArray:
    """A intersected with B (empty where they are disjoint)."""
    def kernel(al, ah, bl, bh):
        lo, hi = np.maximum(al, bl), np.minimum(ah, bh)
        return lo, hi, lo > hi
    return apply(kernel, a, b, creates_empty=True, accel=accelerated("intersect"))


def minimum(a: Any, b: Any) -> IntervalArray:
    """{min(x, y)}: [min(a_lo, b_lo), min(a_hi, b_hi)]."""
    return apply(lambda al, ah, bl, bh: (np.minimum(al, bl), np.minimum(ah, bh)), a, b)


def maximum(a: Any, b: Any) -> IntervalArray:
    """{max(x, y)}: [max(a_lo, b_lo), max(a_hi, b_hi)]."""
    return apply(lambda al, ah, bl, bh: (np.maximum(al, bl), np.maximum(ah, bh)), a, b)


def _pair(a: Any, b: Any) -> tuple[IntervalArray, IntervalArray]:
    return as_interval(a), as_interval(b)


def subset(a: Any, b: Any) -> np.ndarray:
    """A is a subset of B (the empty set is a subset of every set)."""
    a, b = _pair(a, b)
    return a.is_empty | ((b.lo <= a.lo) & (a.hi <= b.hi))


def interior(a: Any, b: Any) -> np.ndarray:
    """A lies in the interior of B (unbounded ends count as interior)."""
    a, b = _pair(a, b)
    inf = np.inf
    left = (b.lo < a.lo) | ((b.lo == -inf) & (a.lo == -inf))
    right = (a.hi < b.hi) | ((b.hi == inf) & (a.hi == inf))
    return a.is_empty | (left & right)


def disjoint(a: Any, b: Any) -> np.ndarray:
    """A and B have no common point."""
    a, b = _pair(a, b)
    return a.is_empty | b.is_empty | (a.hi < b.lo) | (b.hi < a.lo)


def equal(a: Any, b: Any) -> np.ndarray:
    """A and B are the same set."""
    a, b = _pair(a, b)
    return (a.lo == b.lo) & (a.hi == b.hi)
