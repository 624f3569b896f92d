"""atan2(Y, X) over boxes, and its reverse rule (the HC4 backward step of z = atan2(y, x)).

Set-based semantics (IEEE 1788-2015, ``atan2``): atan2(Y, X) is the hull of
{atan2(y, x) : y in Y, x in X, (x, y) != (0, 0)}, values in (-pi, pi] (atan2(0, x) = pi for
x < 0: the branch cut is the negative x axis, approached from above). Signed zeros are the
same real 0.

Forward. Where the box reaches the cut from below (X.lo < 0 and Y.lo < 0 <= Y.hi) the result
is [-pi, pi] rounded out. Elsewhere the box lies in a closed half-plane y >= 0 (the cut
included, from above), y < 0 or x >= 0 on which atan2 is continuous; it has no critical
point (its gradient is (x, -y) / (x^2 + y^2)) and is monotone along every segment not
through the origin, so the extremes are at corners: with the partial derivatives
d/dy = x / r^2 and d/dx = -y / r^2,

=============  ===============================  ===============================
box            lower bound at (y, x)            upper bound at (y, x)
=============  ===============================  ===============================
Y.lo >= 0      (Y.lo if X.hi > 0 else Y.hi,     (Y.lo if X.lo < 0 else Y.hi,
                X.hi)                            X.lo)
Y.hi < 0       (Y.hi if X.lo < 0 else Y.lo,     (Y.hi if X.hi >= 0 else Y.lo,
                X.lo)                            X.hi)
else (X.lo>=0) (Y.lo, X.lo)                     (Y.hi, X.lo)
=============  ===============================  ===============================

A corner that is the origin is replaced by the far end of an edge leaving it (along such
an edge atan2 is constant): (0, X.hi) where X.hi > 0, else (Y.lo, X.lo). [0, 0] x [0, 0] is
empty. No chosen corner has two infinite coordinates, and libm's atan2 of a corner with one
is the limit along the box (atan2(y, inf) = 0, atan2(inf, x) = pi/2, ...).

Each corner value is libm's atan2 (numpy's ``arctan2``) widened by ``rounding.LIBM_ULPS``
ulps (its error is measured by tests/test_libm_accuracy.py) and clamped to the closed
quadrants holding the corner: [0, pi/2], [pi/2, pi], [-pi, -pi/2], [-pi/2, 0] with pi/2 and
pi rounded outward (pi_lo = fl(pi) < pi < pi_hi = succ(fl(pi))). That makes the axis
directions exact: atan2(0, x > 0) = [0, 0], atan2(y > 0, 0) = [pi/2_lo, pi/2_hi],
atan2(0, x < 0) = [pi_lo, pi_hi] (the one lower bound that is set explicitly).

Reverse (``atan2_rev``). A point (y, x) with atan2(y, x) = t in Z is r (sin t, cos t) with
r = sqrt(x^2 + y^2), so y lies in R sin(Z) and x in R cos(Z) (R from the box, Z first met
with the forward image); where cos(Z) excludes 0 (the cone avoids the y axis, x != 0)
y = x tan t lies in X (sin Z / cos Z), and where sin(Z) excludes 0, x lies in
Y (cos Z / sin Z). Every factor is a rigorous interval operation, so no point of the set
is lost.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import rounding as rnd
from .arithmetic import div, mul
from .array import IntervalArray, as_interval
from .combine import where
from .elementary import sqr, sqrt
from .elementwise import apply
from .setops import intersect
from .trig import cos, sin

PI_LO = math.pi                                   # fl(pi) < pi
PI_HI = float(np.nextafter(math.pi, math.inf))
HALF_PI_LO = math.pi / 2                          # fl(pi/2) < pi/2 (exact halving)
HALF_PI_HI = float(np.nextafter(math.pi / 2, math.inf))


def _corners(yl, yh, xl, xh):
    """The corners (ly, lx) and (uy, ux) where atan2 takes its infimum and supremum over
    the box (outside the cut case), per the table of the module docstring."""
    upper, lower = yl >= 0, yh < 0
    ly = np.where(upper, np.where(xh > 0, yl, yh), np.where(lower & (xl < 0), yh, yl))
    lx = np.where(upper, xh, xl)
    uy = np.where(upper, np.where(xl < 0, yl, yh), np.where(lower & (xh < 0), yl, yh))
    ux = np.where(lower, xh, xl)
    return _off_origin(ly, lx, yl, xl, xh), _off_origin(uy, ux, yl, xl, xh)


def _off_origin(cy, cx, yl, xl, xh):
    """A corner at the origin moved to the far end of an edge leaving it."""
    origin = (cy == 0) & (cx == 0)
    if not origin.any():
        return cy, cx
    right = xh > 0
    return np.where(origin & ~right, yl, cy), np.where(origin, np.where(right, xh, xl), cx)


def _quadrant_floor(y, x):
    """The greatest lower bound of atan2 over the closed quadrants holding (y, x)."""
    return np.where(y >= 0, np.where(x <= 0, HALF_PI_LO, 0.0),
                    np.where(x >= 0, -HALF_PI_HI, -PI_HI))


def _quadrant_ceiling(y, x):
    """The least upper bound of atan2 over the closed quadrants holding (y, x) (the cut
    point (0, x < 0) belongs to the upper left one only)."""
    upper_side = np.where((y == 0) & (x > 0), 0.0, np.where(x >= 0, HALF_PI_HI, PI_HI))
    return np.where(y < 0, np.where(x <= 0, -HALF_PI_LO, 0.0), upper_side)


def _atan2_kernel(yl, yh, xl, xh):
    yl, yh, xl, xh = yl + 0.0, yh + 0.0, xl + 0.0, xh + 0.0        # -0 -> +0
    (ly, lx), (uy, ux) = _corners(yl, yh, xl, xh)
    k = np.size(ly)
    values = np.arctan2(np.concatenate([np.ravel(ly), np.ravel(uy)]),
                        np.concatenate([np.ravel(lx), np.ravel(ux)]))
    low = np.maximum(rnd.libm_down(values[:k]).reshape(np.shape(ly)), _quadrant_floor(ly, lx))
    low = np.where((ly == 0) & (lx < 0), PI_LO, low)
    high = np.minimum(rnd.libm_up(values[k:]).reshape(np.shape(uy)), _quadrant_ceiling(uy, ux))
    cut = (xl < 0) & (yl < 0) & (yh >= 0)
    low, high = np.where(cut, -PI_HI, low), np.where(cut, PI_HI, high)
    only_origin = (yl == 0) & (yh == 0) & (xl == 0) & (xh == 0)
    return low, high, only_origin


def atan2(y: Any, x: Any) -> IntervalArray:
    """atan2(Y, X): the hull of atan2(y, x) over the box Y x X minus the origin.

    Parameters
    ----------
    y, x : IntervalArray or array_like
        The ordinates and the abscissae (numbers are points, exact values rounded outward),
        broadcast together like numpy arrays.

    Returns
    -------
    IntervalArray
        Enclosures in [-pi, pi] rounded outward, at most ``rounding.LIBM_ULPS`` ulps wider
        than the tightest at each end; [-pi, pi] where the box crosses the branch cut (the
        negative x axis); empty where an operand is empty or the box is the origin alone.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.atan2(iv.interval(0), iv.interval(-2, -1))        # pi, rounded outward
    interval(3.141592653589793, 3.1415926535897936)
    >>> iv.atan2(iv.interval(-1, 1), iv.interval(-2, -1))    # across the cut
    interval(-3.1415926535897936, 3.1415926535897936)
    >>> iv.atan2(iv.interval(1, 2), iv.interval(0, 3))       # [atan2(1, 3), pi/2]
    interval(0.3217505543966421, 1.5707963267948968)
    >>> iv.atan2(iv.interval(0), iv.interval(0))
    empty()
    """
    return apply(_atan2_kernel, y, x, creates_empty=True)


def atan2_rev(z: Any, y: Any, x: Any) -> tuple[IntervalArray, IntervalArray]:
    """The backward rule of z = atan2(y, x): the parts of Y and X that can meet Z.

    With R = sqrt(X^2 + Y^2) and Z met with atan2(Y, X): Y' = Y & R sin Z, X' = X & R cos Z,
    then Y' &= X' (sin Z / cos Z) where 0 is not in cos Z and X' &= Y' (cos Z / sin Z) where
    0 is not in sin Z (y = r sin t, x = r cos t, y = x tan t).

    Parameters
    ----------
    z, y, x : IntervalArray or array_like
        The angles, the ordinates and the abscissae, broadcast together.

    Returns
    -------
    (IntervalArray, IntervalArray)
        (Y', X') inside (Y, X), holding every (y, x) of Y x X with (x, y) != (0, 0) and
        atan2(y, x) in Z; both empty where there is no such point proved possible.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.atan2_rev(iv.interval(0.5, 0.6), iv.interval(0, 10), iv.interval(1, 2))
    (interval(0.5463024898437902, 1.3682736166833855), interval(1, 2))
    """
    z, y, x = as_interval(z), as_interval(y), as_interval(x)
    angle = intersect(z, atan2(y, x))
    s, c = sin(angle), cos(angle)
    radius = sqrt(sqr(x) + sqr(y))
    y_new = intersect(y, mul(radius, s))
    x_new = intersect(x, mul(radius, c))
    off_y_axis = (c.lo > 0) | (c.hi < 0)
    y_new = where(off_y_axis, intersect(y_new, mul(x_new, div(s, c))), y_new)
    off_x_axis = (s.lo > 0) | (s.hi < 0)
    x_new = where(off_x_axis, intersect(x_new, mul(y_new, div(c, s))), x_new)
    gone = y_new.is_empty | x_new.is_empty
    return _emptied(y_new, gone), _emptied(x_new, gone)


def _emptied(a: IntervalArray, gone: np.ndarray) -> IntervalArray:
    """a with the elements where ``gone`` made empty."""
    if not gone.any():
        return a
    return IntervalArray._make(np.where(gone, rnd.INF, a.lo), np.where(gone, -rnd.INF, a.hi))
