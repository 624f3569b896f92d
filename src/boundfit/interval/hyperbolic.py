"""Hyperbolic functions sinh, cosh, tanh and their reverses (IEEE 1788-2015, set-based).

Forward: ``f(X)`` is the hull of ``{f(x) : x in X}``. sinh and tanh are increasing, so
``f(X) = [f(X.lo), f(X.hi)]`` with each end rounded outward; cosh is even and increasing in
``|x|``, so ``cosh(X) = [cosh(mig X), cosh(mag X)]``.

Reverse (the backward rules of contractors, like :mod:`reverse`): ``f_rev(c, x)`` encloses the
hull of ``{x' in x : f(x') in c}`` (``x`` defaults to the entire line):

======================  ===================================================================
``sinh_rev(c, x)``      ``x`` meets ``[asinh c.lo, asinh c.hi]`` (sinh maps R onto R)
``cosh_rev(c, x)``      ``x`` meets ``+-acosh(c & [1, inf])``: two pieces, as ``sqr_rev``
``tanh_rev(c, x)``      ``x`` meets ``atanh(c & (-1, 1))``: ``tanh_rev([1, 2])`` is empty
                        (tanh never reaches 1), ``tanh_rev([0, 1]) = [0, inf]``
======================  ===================================================================

How the bounds are made rigorous
--------------------------------
Every function value comes from numpy (np.sinh, np.cosh, np.tanh, np.arcsinh, np.arccosh,
np.arctanh), widened by ``rounding.LIBM_ULPS`` ulps on its side (tanh by ``TANH_ULPS``);
the error of these six on this platform is measured against mpmath by
tests/test_libm_accuracy.py (below 1.9 ulps, docs/rounding.md). numpy's tanh is its own SIMD
code where the CPU has it and the C library's elsewhere, and glibc's tanh errs by more than
2 ulps (2.12 measured, at x = 0.2281292362721975), hence its wider margin. The widened value
is then intersected with what is known exactly:

* signs and fixed points: sinh, tanh, asinh, atanh are odd with the sign of ``x`` and are
  exactly 0 at 0; cosh >= 1 with cosh 0 = 1; acosh >= 0 with acosh 1 = 0; ``|tanh x| <= 1``.
* ``|tanh x| <= |x| <= |sinh x|`` and ``|asinh y| <= |y| <= |atanh y|``.
* small arguments, ``0 < |x| < 2**-26``: ``sinh x - x`` and ``atanh x - x`` lie strictly
  between 0 and ``x**3 / 2.9``, ``x - tanh x`` and ``x - asinh x`` between 0 and ``x**3 / 3``,
  and ``x**3 / 2.9 < |x| 2**-53 <= ulp(x)`` (subnormals included), so the value lies between
  ``x`` and its neighbour away from (sinh, atanh) or towards (tanh, asinh) zero: the result
  is the tightest. Likewise ``1 < cosh x < 1 + x**2 < 1 + 2**-52``: cosh is in
  ``[1, succ(1)]``.
* overflow: sinh and cosh exceed the largest double ``MAX`` exactly when
  ``|x| > OVERFLOW_EDGE = 0x1.633ce8fb9f87dp+9`` (710.4758600739439; mpmath, checked by the
  tests). Beyond it a bound on the far side is ``inf`` and the near side is ``MAX`` (a finite
  double below the true value, never inf); up to it the far side is at most ``MAX``
  (``inf`` only where the value truly overflows).
* tanh near 1: ``tanh x >= 1 - 2**-53`` (the double below 1) exactly when
  ``x >= TANH_ONE = 0x1.2b708872320e2p+4`` (18.714973875118524); tanh x < 1 for every finite x,
  so from there on ``tanh x`` is in ``[1 - 2**-53, 1]``, the tightest interval.

Each kernel evaluates one libm call per bound, no Python loop per element.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import rounding as rnd
from .array import IntervalArray, as_interval, entire
from .elementary import _mig_mag
from .elementwise import apply
from .setops import hull, intersect

INF = rnd.INF
MAX = rnd.MAX

#: The largest double x with sinh(x) <= MAX (also the largest with cosh(x) <= MAX).
OVERFLOW_EDGE = float.fromhex("0x1.633ce8fb9f87dp+9")
#: The least double x with tanh(x) >= 1 - 2**-53.
TANH_ONE = float.fromhex("0x1.2b708872320e2p+4")
#: Below this magnitude a function's value and its argument are at most one ulp apart.
SMALL = 2.0**-26
#: The margin of numpy's tanh: numpy's SIMD tanh stays below 1.2 ulps, the C library's
#: (glibc 2.36), which numpy calls on CPUs without those kernels, reaches 2.12.
TANH_ULPS = rnd.LIBM_ULPS + 1
_BELOW_ONE = 1.0 - 2.0**-53          # the double below 1
_ABOVE_ONE = 1.0 + 2.0**-52          # the double above 1


# --- bounds of the point functions ----------------------------------------------------

def _neighbour_where_small(up, x, positive: bool):
    """up, lowered to succ(x) where 0 < x < SMALL (positive) or -SMALL < x < 0 (not
    positive): where the value lies between x and succ(x)."""
    small = ((x > 0) & (x < SMALL)) if positive else ((x < 0) & (x > -SMALL))
    if small.any():
        up[small] = np.minimum(up[small], rnd.succ(x[small]))
    return up


def _sinh_up(x):
    """An upper bound of sinh x: <= x for x <= 0, -MAX below -OVERFLOW_EDGE, MAX up to
    OVERFLOW_EDGE, succ x for 0 < x < SMALL."""
    cap = np.where(x <= 0, np.where(x < -OVERFLOW_EDGE, -MAX, x),
                   np.where(x <= OVERFLOW_EDGE, MAX, INF))
    up = np.minimum(rnd.libm_up(np.sinh(x)), cap)
    return _neighbour_where_small(up, x, positive=True)


def _sinh_down(x):
    return -_sinh_up(-x)


def _cosh_up(m):
    """An upper bound of cosh m for m >= 0: 1 at 0, succ(1) below SMALL, MAX up to
    OVERFLOW_EDGE."""
    cap = np.where(m <= OVERFLOW_EDGE, np.where(m < SMALL, np.where(m == 0, 1.0, _ABOVE_ONE),
                                                MAX), INF)
    return np.minimum(rnd.libm_up(np.cosh(m)), cap)


def _cosh_down(m):
    """A lower bound of cosh m for m >= 0: at least 1, MAX beyond OVERFLOW_EDGE."""
    return np.maximum(rnd.libm_down(np.cosh(m)), np.where(m > OVERFLOW_EDGE, MAX, 1.0))


def _tanh_up(x):
    """An upper bound of tanh x: <= min(x, 1) for x >= 0, <= 0 for x < 0, -(1 - 2**-53)
    from -TANH_ONE down (-1 at -inf), succ x for -SMALL < x < 0."""
    cap = np.where(x >= 0, np.minimum(x, 1.0),
                   np.where(x <= -TANH_ONE, np.where(x == -INF, -1.0, -_BELOW_ONE), 0.0))
    up = np.minimum(rnd.succ_n(np.tanh(x), TANH_ULPS), cap)
    return _neighbour_where_small(up, x, positive=False)


def _tanh_down(x):
    return -_tanh_up(-x)


def _asinh_up(y):
    """An upper bound of asinh y: <= y for y >= 0, <= 0 below, succ y for -SMALL < y < 0."""
    up = np.minimum(rnd.libm_up(np.arcsinh(y)), np.where(y >= 0, y, 0.0))
    return _neighbour_where_small(up, y, positive=False)


def _asinh_down(y):
    return -_asinh_up(-y)


def _atanh_up(y):
    """An upper bound of atanh y for -1 <= y <= 1 (inf at 1, numpy's value): <= y for
    y <= 0, succ y for 0 < y < SMALL."""
    up = np.minimum(rnd.libm_up(np.arctanh(y)), np.where(y <= 0, y, INF))
    return _neighbour_where_small(up, y, positive=True)


def _atanh_down(y):
    return -_atanh_up(-y)


def _acosh_down(y):
    """A lower bound of acosh y for y >= 1 (0 at 1)."""
    return np.maximum(rnd.libm_down(np.arccosh(y)), 0.0)


def _acosh_up(y):
    """An upper bound of acosh y for y >= 1 (0 at 1)."""
    return np.where(y == 1, 0.0, rnd.libm_up(np.arccosh(y)))


# --- kernels --------------------------------------------------------------------------

def _sinh_kernel(lo, hi):
    return _sinh_down(lo), _sinh_up(hi)


def _cosh_kernel(lo, hi):
    mig, mag = _mig_mag(lo, hi)
    return _cosh_down(mig), _cosh_up(mag)


def _tanh_kernel(lo, hi):
    return _tanh_down(lo), _tanh_up(hi)


def _sinh_rev_kernel(cl, ch, xl, xh):
    lo = np.maximum(_asinh_down(cl), xl)
    hi = np.minimum(_asinh_up(ch), xh)
    return lo, hi, lo > hi


def _tanh_rev_kernel(cl, ch, xl, xh):
    """x & atanh(c & (-1, 1)); empty where c misses (-1, 1)."""
    miss = (cl >= 1) | (ch <= -1)
    lo = np.maximum(np.where(cl <= -1, -INF, _atanh_down(np.maximum(cl, -1.0))), xl)
    hi = np.minimum(np.where(ch >= 1, INF, _atanh_up(np.minimum(ch, 1.0))), xh)
    return lo, hi, miss | (lo > hi)


def _acosh_kernel(lo, hi):
    """acosh(c & [1, inf]): [acosh max(c.lo, 1), acosh c.hi]; empty where c.hi < 1."""
    ch = np.maximum(hi, 1.0)
    return _acosh_down(np.maximum(lo, 1.0)), _acosh_up(ch), hi < 1


# --- public functions -----------------------------------------------------------------

def sinh(x: Any) -> IntervalArray:
    """sinh X = [sinh X.lo, sinh X.hi] (sinh is increasing), rounded outward.

    Parameters
    ----------
    x : IntervalArray or anything ``as_interval`` takes
        The argument intervals (broadcast like numpy).

    Returns
    -------
    IntervalArray
        The enclosure, rounded outward (libm's value widened, the exact facts imposed:
        docs/rounding.md); empty where x is empty.

    Examples
    --------
    >>> from boundfit.interval import interval
    >>> sinh(interval(0, 1))
    interval(0, 1.1752011936438018)
    >>> sinh(interval(0, float("inf")))
    interval(0, float('inf'))
    """
    return apply(_sinh_kernel, x)


def cosh(x: Any) -> IntervalArray:
    """cosh X = [cosh mig X, cosh mag X], rounded outward (cosh >= 1, cosh 0 = 1).

    Parameters
    ----------
    x : IntervalArray or anything ``as_interval`` takes
        The argument intervals (broadcast like numpy).

    Returns
    -------
    IntervalArray
        The enclosure, rounded outward (libm's value widened, the exact facts imposed:
        docs/rounding.md); empty where x is empty.

    Examples
    --------
    >>> from boundfit.interval import interval
    >>> cosh(interval(-1, 2))
    interval(1, 3.7621956910836323)
    """
    return apply(_cosh_kernel, x)


def tanh(x: Any) -> IntervalArray:
    """tanh X = [tanh X.lo, tanh X.hi] rounded outward, inside [-1, 1] (widened by
    TANH_ULPS: the C library's tanh errs by more than LIBM_ULPS).

    Parameters
    ----------
    x : IntervalArray or anything ``as_interval`` takes
        The argument intervals (broadcast like numpy).

    Returns
    -------
    IntervalArray
        The enclosure, rounded outward (libm's value widened, the exact facts imposed:
        docs/rounding.md); empty where x is empty.

    Examples
    --------
    >>> from boundfit.interval import interval
    >>> tanh(interval(20, 30))
    interval(0.9999999999999999, 1)
    >>> tanh(entire(()))
    interval(-1, 1)
    """
    return apply(_tanh_kernel, x)


def _entire_default(x: Any) -> IntervalArray:
    return entire(()) if x is None else as_interval(x)


def sinh_rev(c: Any, x: Any = None) -> IntervalArray:
    """Hull of {x' in x : sinh(x') in c} = x intersected with [asinh c.lo, asinh c.hi].

    Parameters
    ----------
    c : IntervalArray or anything ``as_interval`` takes
        The intervals the function's values must lie in.
    x : IntervalArray, optional
        Where x' is sought (default: the whole real line).

    Returns
    -------
    IntervalArray
        The hull, rounded outward (every solution kept); empty where there is none.

    Examples
    --------
    >>> from boundfit.interval import interval
    >>> sinh_rev(interval(-1, 1))
    interval(-0.8813735870195433, 0.8813735870195433)
    """
    return apply(_sinh_rev_kernel, c, _entire_default(x), creates_empty=True)


def cosh_rev(c: Any, x: Any = None) -> IntervalArray:
    """Hull of {x' in x : cosh(x') in c}: x meets [-acosh c.hi, -acosh c.lo] or
    [acosh c.lo, acosh c.hi] (c cut to [1, inf]).

    Parameters
    ----------
    c : IntervalArray or anything ``as_interval`` takes
        The intervals the function's values must lie in.
    x : IntervalArray, optional
        Where x' is sought (default: the whole real line).

    Returns
    -------
    IntervalArray
        The hull, rounded outward (every solution kept); empty where there is none.

    Examples
    --------
    >>> from boundfit.interval import interval
    >>> cosh_rev(interval(1, 1))
    interval(0, 0)
    >>> cosh_rev(interval(1, 2), interval(0, 5))
    interval(0, 1.316957896924817)
    >>> cosh_rev(interval(0, 0.5))
    empty()
    """
    root = apply(_acosh_kernel, c, creates_empty=True)
    xs = _entire_default(x)
    return hull(intersect(xs, -root), intersect(xs, root))


def tanh_rev(c: Any, x: Any = None) -> IntervalArray:
    """Hull of {x' in x : tanh(x') in c} = x intersected with atanh(c & (-1, 1)).

    Parameters
    ----------
    c : IntervalArray or anything ``as_interval`` takes
        The intervals the function's values must lie in.
    x : IntervalArray, optional
        Where x' is sought (default: the whole real line).

    Returns
    -------
    IntervalArray
        The hull, rounded outward (every solution kept); empty where there is none.

    Examples
    --------
    >>> from boundfit.interval import interval
    >>> tanh_rev(interval(0, 1))
    interval(0, float('inf'))
    >>> tanh_rev(interval(1, 1))
    empty()
    """
    return apply(_tanh_rev_kernel, c, _entire_default(x), creates_empty=True)
