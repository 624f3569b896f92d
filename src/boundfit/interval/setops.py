"""Set operations and comparisons: hull, intersect, minimum, maximum, subset, interior,
disjoint, equal. The empty set is the identity of hull and is a subset of everything.

A number operand is the point it denotes. hull, intersect, minimum and maximum take its
tightest enclosure (results stay outward); the predicates compare it exactly, since an
enclosure would decide wrongly: ``subset(2.0**53, 2**53 + 1)`` is false, though the
enclosure [2**53, 2**53 + 2] of 2**53 + 1 contains 2**53.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np

from .array import IntervalArray, as_interval
from .convert import exact_points
from .elementwise import accelerated, apply


def hull(a: Any, b: Any) -> IntervalArray:
    """The interval hull of A union B: [min(a.lo, b.lo), max(a.hi, b.hi)] (no rounding).

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands (anything :func:`as_interval` takes: a number becomes its tightest
        enclosure), broadcast together like numpy arrays.

    Returns
    -------
    IntervalArray
        The smallest interval containing both, elementwise; the empty set is the identity
        (hull(A, empty) = A).

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.hull(iv.interval(1, 2), iv.interval(4, 5))
    interval(1, 5)
    >>> iv.hull(iv.interval(1, 2), iv.empty())
    interval(1, 2)
    """
    a, b = as_interval(a), as_interval(b)
    lo = np.minimum(a.lo, b.lo)
    hi = np.maximum(a.hi, b.hi)
    return IntervalArray._make(lo, hi, a._may_be_empty and b._may_be_empty)


def intersect(a: Any, b: Any) -> IntervalArray:
    """A intersected with B: [max(a.lo, b.lo), min(a.hi, b.hi)] (no rounding).

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands (anything :func:`as_interval` takes: a number becomes its tightest
        enclosure), broadcast together like numpy arrays.

    Returns
    -------
    IntervalArray
        The common part, elementwise; empty where A and B are disjoint or one is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.intersect(iv.interval(1, 3), iv.interval(2, 5))
    interval(2, 3)
    >>> iv.intersect(iv.interval(1, 2), iv.interval(3, 4))
    empty()
    """
    def kernel(al, ah, bl, bh):
        lo, hi = np.maximum(al, bl), np.minimum(ah, bh)
        return lo, hi, lo > hi
    return apply(kernel, a, b, creates_empty=True, accel=accelerated("intersect"))


def minimum(a: Any, b: Any) -> IntervalArray:
    """``{min(x, y) : x in A, y in B} = [min(a.lo, b.lo), min(a.hi, b.hi)]`` (no rounding).

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands (anything :func:`as_interval` takes: a number becomes its tightest
        enclosure), broadcast together like numpy arrays.

    Returns
    -------
    IntervalArray
        The elementwise minimum; empty where an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.minimum(iv.interval(1, 4), iv.interval(2, 3))
    interval(1, 3)
    """
    return apply(lambda al, ah, bl, bh: (np.minimum(al, bl), np.minimum(ah, bh)), a, b)


def maximum(a: Any, b: Any) -> IntervalArray:
    """``{max(x, y) : x in A, y in B} = [max(a.lo, b.lo), max(a.hi, b.hi)]`` (no rounding).

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands (anything :func:`as_interval` takes: a number becomes its tightest
        enclosure), broadcast together like numpy arrays.

    Returns
    -------
    IntervalArray
        The elementwise maximum; empty where an operand is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.maximum(iv.interval(1, 4), iv.interval(2, 3))
    interval(2, 4)
    """
    return apply(lambda al, ah, bl, bh: (np.maximum(al, bl), np.maximum(ah, bh)), a, b)


class _End(NamedTuple):
    """One end (all lower or all upper bounds) of a predicate's operand, held exactly.

    Each value is the double ``f``, or, where ``gap`` is true, a real strictly between ``f``
    and the next double (an exact number that is not a double: 2**53 + 1, Fraction(1, 3));
    ``exact`` then holds it as a Fraction. IntervalArrays and doubles have no gaps.
    """

    f: np.ndarray
    gap: np.ndarray | None = None
    exact: np.ndarray | None = None


def _ends(x: Any) -> tuple[_End, _End, Any]:
    """(lower end, upper end, operand): numbers are points, kept exact."""
    if isinstance(x, IntervalArray):
        return _End(x.lo), _End(x.hi), x
    down, up, exact = exact_points(x, "operand")
    end = _End(down) if exact is None else _End(down, down != up, exact)
    return end, end, None


def _empty(operand: IntervalArray | None) -> Any:
    """Where the operand is the empty set (numbers never are)."""
    return False if operand is None else operand.is_empty


def _pair(a: Any, b: Any):
    """The ends of both operands, after checking that their shapes broadcast."""
    ea, eb = _ends(a), _ends(b)
    if ea[0].f.shape == eb[0].f.shape:
        return ea, eb, ea[0].f.shape
    try:
        shape = np.broadcast_shapes(ea[0].f.shape, eb[0].f.shape)
    except ValueError:
        raise ValueError(f"operand shapes {ea[0].f.shape} and {eb[0].f.shape} do not "
                         "broadcast together") from None
    return ea, eb, shape


def _less(a: _End, b: _End, or_equal: bool) -> np.ndarray:
    """a < b (or a <= b), exactly: a real in the gap above f lies above f and below every
    larger double; two reals in the same gap are compared as Fractions."""
    if a.gap is None and b.gap is None:
        return a.f <= b.f if or_equal else a.f < b.f
    ag = False if a.gap is None else a.gap
    bg = False if b.gap is None else b.gap
    same = a.f == b.f
    result = (a.f < b.f) | (same & ((ag <= bg) if or_equal else (ag < bg)))
    return _exact_ties(result, same & ag & bg, a, b,
                       (lambda x, y: x <= y) if or_equal else (lambda x, y: x < y))


def _same(a: _End, b: _End) -> np.ndarray:
    """a == b, exactly."""
    if a.gap is None and b.gap is None:
        return a.f == b.f
    ag = False if a.gap is None else a.gap
    bg = False if b.gap is None else b.gap
    same = a.f == b.f
    return _exact_ties(same & (ag == bg), same & ag & bg, a, b, lambda x, y: x == y)


def _exact_ties(result, tie, a: _End, b: _End, compare) -> np.ndarray:
    """``result`` with ``compare`` of the exact values where both lie in the same gap."""
    if not np.any(tie):
        return result
    result = np.array(np.broadcast_to(result, np.shape(tie)))
    ea, eb = (np.broadcast_to(e.exact, np.shape(tie)) for e in (a, b))
    result[tie] = [compare(x, y) for x, y in zip(ea[tie], eb[tie])]
    return result


def _neg_inf(e: _End) -> np.ndarray:
    return (e.f == -np.inf) if e.gap is None else (e.f == -np.inf) & ~e.gap


def subset(a: Any, b: Any) -> np.ndarray:
    """Whether A is a subset of B: b.lo <= a.lo and a.hi <= b.hi, or A empty.

    The empty set is a subset of every set. Numbers are exact points:
    ``subset(2.0**53, 2**53 + 1)`` is false though both round to 2**53.

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands, broadcast together like numpy arrays; a number is the exact point
        it denotes (an int beyond 2**53, a ``Fraction`` or a ``Decimal`` is compared
        exactly, not through its enclosure).

    Returns
    -------
    numpy.ndarray of bool
        One answer per element, of the broadcast shape (0-d for two single intervals).

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.subset(iv.IntervalArray([1, 0], [2, 5]), iv.interval(0, 3))
    array([ True, False])
    >>> iv.subset([2.0**53, 0], 2**53 + 1)
    array([False, False])
    >>> iv.subset(iv.empty(2), iv.interval(0))
    array([ True,  True])
    """
    (al, ah, a), (bl, bh, _), shape = _pair(a, b)
    return _shaped(_empty(a) | (_less(bl, al, True) & _less(ah, bh, True)), shape)


def interior(a: Any, b: Any) -> np.ndarray:
    """Whether A lies in the interior of B: b.lo < a.lo and a.hi < b.hi, or A empty.

    An infinite end of B holds the same infinite end of A in its interior
    (interior([0, inf], [-1, inf]) is true), as in IEEE 1788.

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands, broadcast together like numpy arrays; a number is the exact point
        it denotes (an int beyond 2**53, a ``Fraction`` or a ``Decimal`` is compared
        exactly, not through its enclosure).

    Returns
    -------
    numpy.ndarray of bool
        One answer per element, of the broadcast shape (0-d for two single intervals).

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.interior(iv.IntervalArray([1, 0], [2, 2]), iv.interval(0, 3))
    array([ True, False])
    """
    (al, ah, a), (bl, bh, _), shape = _pair(a, b)
    left = _less(bl, al, False) | (_neg_inf(bl) & _neg_inf(al))
    right = _less(ah, bh, False) | ((ah.f == np.inf) & (bh.f == np.inf))
    return _shaped(_empty(a) | (left & right), shape)


def disjoint(a: Any, b: Any) -> np.ndarray:
    """Whether A and B have no common point: a.hi < b.lo or b.hi < a.lo, or one is empty.

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands, broadcast together like numpy arrays; a number is the exact point
        it denotes (an int beyond 2**53, a ``Fraction`` or a ``Decimal`` is compared
        exactly, not through its enclosure).

    Returns
    -------
    numpy.ndarray of bool
        One answer per element, of the broadcast shape (0-d for two single intervals).

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.disjoint(iv.IntervalArray([3, 2], [4, 4]), iv.interval(1, 2))   # [1, 2] meets [2, 4]
    array([ True, False])
    """
    (al, ah, a), (bl, bh, b), shape = _pair(a, b)
    return _shaped(_empty(a) | _empty(b) | _less(ah, bl, False) | _less(bh, al, False), shape)


def equal(a: Any, b: Any) -> np.ndarray:
    """Whether A and B are the same set: a.lo = b.lo and a.hi = b.hi, or both empty.

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The operands, broadcast together like numpy arrays; a number is the exact point
        it denotes (an int beyond 2**53, a ``Fraction`` or a ``Decimal`` is compared
        exactly, not through its enclosure).

    Returns
    -------
    numpy.ndarray of bool
        One answer per element, of the broadcast shape (0-d for two single intervals).

    Examples
    --------
    >>> from fractions import Fraction
    >>> from boundfit import interval as iv
    >>> iv.equal(iv.IntervalArray([1, 0], [2, 2]), iv.interval(1, 2))
    array([ True, False])
    >>> iv.equal([0.1, 0.5], Fraction(1, 10))       # the double 0.1 is not 1/10
    array([False, False])
    """
    (al, ah, _), (bl, bh, _), shape = _pair(a, b)
    return _shaped(_same(al, bl) & _same(ah, bh), shape)


def contains(x: IntervalArray, points: Any) -> np.ndarray:
    """Elementwise: the real number is in the interval; compared exactly (Fraction(1, 3)
    is not in [0.3333333333333333, 0.3333333333333333]). Infinities are not real numbers,
    so no interval contains them; NaN raises ValueError."""
    (lo, hi, _), (p, _, _), shape = _pair(x, points)
    finite = np.isfinite(p.f) if p.gap is None else np.isfinite(p.f) | p.gap
    return _shaped(finite & _less(lo, p, True) & _less(p, hi, True), shape)


def _shaped(result: Any, shape: tuple[int, ...]) -> np.ndarray:
    """A predicate's result as a boolean array of the broadcast shape."""
    return result if np.shape(result) == shape else np.broadcast_to(result, shape).copy()
