"""sin, cos, tan, atan over intervals, rigorous for every double argument.

Every finite endpoint x is reduced by reduction.reduce_half_pi: x = n pi/2 + r with the
quadrant q = n mod 4 proved and r = r_hi + d, d in [r_lo - 2 err, r_lo + 2 err] (err the
proved reduction error; |r| <= pi/4 up to 2**-31). The functions are evaluated on r:

    sin x = sin r, cos r, -sin r, -cos r  for q = 0, 1, 2, 3   (cos x: q + 1),
    tan x = tan r (q even),  -1 / tan r (q odd),

from libm at r_hi widened by LIBM_ULPS ulps, plus the first-order term d f'(xi) with a
proved bound of the slope for |xi| <= pi/4 + 2**-31 (xi between r_hi and r; |d| < 2**-52):

* sin: f' = cos xi in [0, C + 2**-51], C = libm cos r_hi (cos moves by at most |d|, libm
  by two ulps of C);
* cos: f' = -sin xi, of the sign of -r, |f'| <= |S| + 2**-51 (S = libm sin r_hi);
* tan: f' = 1 + tan**2 xi in [1, 1 + (|T| + 2**-50)**2].

So sin x = sin(r_hi) + [min(d, 0), max(d, 0)] * slope, rounded outward once; where x is
not reduced (|x| <= fl(pi/4)) d = 0 and the result is libm's, widened as before.

Quadrants of wide intervals: the floor index N(x) = floor(x / (pi/2)) = n - [r < 0]. For
|x| < 2**50 it is exact as a float (the float estimate rint(x 2/pi) is off by at most one
and q picks the right one). Where an endpoint is larger, either the interval is 8 or more
wide (it holds a period: the full range) or both endpoints are of one sign and at least
2**50 - 8, hi - lo is exact (Sterbenz) and N(hi) - N(lo) = round((hi - lo) 2/pi
+ phi(lo) - phi(hi)) with phi = x / (pi/2) - N in [0, 1) known to 2**-50: the indices are
then taken relative to N(lo) mod 4, which is all that the tests below use. An extremum at
the boundary j pi/2 lies in [a, b] iff N(a) < j <= N(b).

For every double x, |r| is at least about 2**-62 (the doubles nearest to multiples of pi/2:
tests/data/trig_hard_cases.json), far above err, so the sign of r, hence N, is exact.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import rounding as rnd
from .array import IntervalArray
from .elementwise import apply
from .reduction import INV_HALF_PI, QUARTER_PI, reduce_half_pi

INF = rnd.INF
_INDEX_LIMIT = 2.0**50      # floor indices are exact floats below this
_WIDE = 8.0                 # wider than 2 pi: the interval holds a whole period
_SLOPE_PAD = 2.0**-51
_OUT = 1.0 + 2.0**-50       # |p| * _OUT bounds a product p = fl(a*b) outward
#: Documented widening beyond the tightest enclosure, ulps per side, where an endpoint is
#: reduced (|x| > fl(pi/4)): libm's margin plus one ulp for adding the proved first-order
#: term; tan in odd quadrants is -1/tan r, where the margin on tan r grows by up to 4/m**2
#: ulps of the reciprocal (docs/rounding.md).
REDUCED_ULPS = rnd.LIBM_ULPS + 1
TAN_REDUCED_ULPS = 2 * REDUCED_ULPS + 1
#: Below this magnitude an endpoint is not reduced (libm's value, widened by LIBM_ULPS).
UNREDUCED_LIMIT = QUARTER_PI


# --- endpoints ------------------------------------------------------------------------

def _reduce(x):
    """q, r_hi and d in [d_lo, d_hi] with r = r_hi + d (exactly 0 where not reduced)."""
    q, r_hi, r_lo, err = reduce_half_pi(x)
    return q, r_hi, r_lo - 2.0 * err, r_lo + 2.0 * err    # fl error below err: see above


def _floor_index(x, q, r):
    """floor(x / (pi/2)), exact for |x| < 2**50 (elsewhere not used)."""
    t = np.rint(x * INV_HALF_PI)
    shift = (q - t.astype(np.int64)) & 3        # 0, 1 or 3 (meaning -1)
    return t + np.where(shift == 3, -1.0, shift) - (r < 0)


def _indices(lo, hi, red_lo, red_hi):
    """Floor indices (N_lo, N_hi), exact up to a common multiple of 4, and where [lo, hi]
    holds a whole period (or is unbounded)."""
    (q_lo, r_lo, _, _), (q_hi, r_hi, _, _) = red_lo, red_hi
    n_lo, n_hi = _floor_index(lo, q_lo, r_lo), _floor_index(hi, q_hi, r_hi)
    small = (np.abs(lo) < _INDEX_LIMIT) & (np.abs(hi) < _INDEX_LIMIT)
    full = ~np.isfinite(lo) | ~np.isfinite(hi)
    if not small.all():
        width = hi - lo
        phi_lo = r_lo * INV_HALF_PI + (r_lo < 0)
        phi_hi = r_hi * INV_HALF_PI + (r_hi < 0)
        base = np.mod(q_lo - (r_lo < 0), 4.0)
        steps = np.rint(width * INV_HALF_PI + phi_lo - phi_hi)
        n_lo = np.where(small, n_lo, base)
        n_hi = np.where(small, n_hi, base + steps)
        full |= ~small & ~(width < _WIDE)
    return n_lo, n_hi, small, full


def _corrected(value, exact_zero, u_lo, u_hi, slope):
    """[libm_down(value) + u_lo slope, libm_up(value) + u_hi slope] rounded outward
    (u_lo <= 0 <= u_hi, slope > 0, so |fl(u slope)| (1 + 2**-50) bounds the product outward:
    no product here underflows, a nonzero |d| exceeds 2**-131 and slopes 2**-51); exact
    where x = 0."""
    low, high = rnd.libm_down(value), rnd.libm_up(value)
    if u_lo.any() or u_hi.any():            # some endpoint was reduced
        low = rnd.add_down(low, u_lo * slope * _OUT)
        high = rnd.add_up(high, u_hi * slope * _OUT)
    if exact_zero is not None:
        low = np.where(exact_zero[0], exact_zero[1], low)
        high = np.where(exact_zero[0], exact_zero[1], high)
    return low, high


def _sin_or_cos_of_r(odd, r, d_lo, d_hi, x):
    """Bounds of sin r (where not odd) or cos r (where odd), r = r_hi + d."""
    s, c = np.sin(r), np.cos(r)
    up_part, down_part = np.maximum(d_hi, 0.0), np.minimum(d_lo, 0.0)
    # cos: slope -sin xi, of the sign of -r: d [-K, 0] for r > 0 (both signs if r is tiny)
    flip = odd & (r > 0)
    u_lo = np.where(flip, -up_part, down_part)
    u_hi = np.where(flip, -down_part, up_part)
    tiny = odd & (np.abs(r) <= 2.0**-120)
    if tiny.any():
        u_lo = np.where(tiny, np.minimum(-up_part, down_part), u_lo)
        u_hi = np.where(tiny, np.maximum(-down_part, up_part), u_hi)
    slope = np.where(odd, np.abs(s), c) + _SLOPE_PAD
    zero = x == 0
    exact = (zero, np.where(odd, 1.0, 0.0)) if zero.any() else None
    return _corrected(np.where(odd, c, s), exact, u_lo, u_hi, slope)


def _sincos_endpoint(x, red, shift: int):
    """Bounds of sin x (shift 0) or cos x (shift 1) at each endpoint."""
    q, r, d_lo, d_hi = red
    quadrant = (q + shift) & 3
    low, high = _sin_or_cos_of_r((quadrant & 1) == 1, r, d_lo, d_hi, x)
    negative = quadrant >= 2
    return np.where(negative, -high, low), np.where(negative, -low, high)


# --- kernels ----------------------------------------------------------------------------

def _boundaries_between(n_lo, n_hi, residue: int) -> np.ndarray:
    """Is there j = residue (mod 4) with n_lo < j <= n_hi?"""
    return np.floor((n_hi - residue) / 4.0) > np.floor((n_lo - residue) / 4.0)


def _clamp_unit(lo, hi):
    return np.maximum(lo, -1.0), np.minimum(hi, 1.0)


def _reduce_both(lo, hi):
    """The reductions of both endpoint arrays, computed in one pass."""
    q, r, d_lo, d_hi = _reduce(np.concatenate([lo, hi]))
    k = lo.size
    return (q[:k], r[:k], d_lo[:k], d_hi[:k]), (q[k:], r[k:], d_lo[k:], d_hi[k:])


def _sincos_kernel(which: str):
    """sin (max at j = 1 mod 4, min at 3) or cos (max at 0, min at 2)."""
    top, bottom = (1, 3) if which == "sin" else (0, 2)
    shift = 0 if which == "sin" else 1

    def kernel(lo, hi):
        red_lo, red_hi = _reduce_both(lo, hi)
        n_lo, n_hi, small, full = _indices(lo, hi, red_lo, red_hi)
        lo_low, lo_high = _sincos_endpoint(lo, red_lo, shift)
        hi_low, hi_high = _sincos_endpoint(hi, red_hi, shift)
        low, high = np.minimum(lo_low, hi_low), np.maximum(lo_high, hi_high)
        full |= n_hi - n_lo >= 4.0
        high = np.where(full | _boundaries_between(n_lo, n_hi, top), 1.0, high)
        low = np.where(full | _boundaries_between(n_lo, n_hi, bottom), -1.0, low)
        if which == "sin":  # sin >= 0 on [0, pi], <= 0 on [-pi, 0]: exact and monotone at 0
            low = np.where((lo >= 0) & (n_hi <= 1) & small & ~full, np.maximum(low, 0.0), low)
            high = np.where((hi <= 0) & (n_lo >= -2) & small & ~full, np.minimum(high, 0.0), high)
        return _clamp_unit(low, high)

    return kernel


def _tan_endpoint(x, red):
    """Bounds of tan x: tan r (q even) or -1 / tan r (q odd)."""
    q, r, d_lo, d_hi = red
    t = np.tan(r)
    pad = np.abs(t) + 2.0**-50
    slope = 1.0 + pad * pad * _OUT + 2.0**-50             # >= 1 + tan**2 xi
    u_lo = np.where(d_lo < 0, d_lo, 0.0)                  # d * [1, slope]
    u_hi = np.where(d_hi > 0, d_hi, 0.0)
    zero = x == 0
    low, high = _corrected(t, (zero, 0.0) if zero.any() else None, u_lo, u_hi, slope)
    odd = (q & 1) == 1
    if odd.any():
        one_sign = (low > 0) | (high < 0)
        inv_lo = np.where(one_sign, rnd.div_down(-1.0, np.where(odd, low, 1.0)), -INF)
        inv_hi = np.where(one_sign, rnd.div_up(-1.0, np.where(odd, high, 1.0)), INF)
        low, high = np.where(odd, inv_lo, low), np.where(odd, inv_hi, high)
    return low, high


def _tan_kernel(lo, hi):
    red_lo, red_hi = _reduce_both(lo, hi)
    n_lo, n_hi, small, full = _indices(lo, hi, red_lo, red_hi)
    pole = _boundaries_between(n_lo, n_hi, 1) | _boundaries_between(n_lo, n_hi, 3) | full
    low, _ = _tan_endpoint(lo, red_lo)
    _, high = _tan_endpoint(hi, red_hi)
    # tan >= 0 on [0, pi/2), <= 0 on [-pi/2, 0): exact at 0 and inclusion monotone there
    low = np.where(pole, -INF, np.where((lo >= 0) & (n_lo == 0) & small,
                                        np.maximum(low, 0.0), low))
    high = np.where(pole, INF, np.where((hi <= 0) & (n_hi == -1) & small,
                                        np.minimum(high, 0.0), high))
    return low, high


_HALF_PI_UP = float(np.nextafter(np.pi / 2, INF))   # fl(pi/2) < pi/2


def _atan_kernel(lo, hi):
    """atan clamped to [-pi/2, pi/2] rounded out, with its sign imposed (exact at 0)."""
    low = np.maximum(rnd.libm_down(np.arctan(lo)), np.where(lo >= 0, 0.0, -_HALF_PI_UP))
    high = np.minimum(rnd.libm_up(np.arctan(hi)), np.where(hi <= 0, 0.0, _HALF_PI_UP))
    return low, high


def sin(x: Any) -> IntervalArray:
    """``sin X = {sin x : x in X}``: the hull of the values at the ends and of every
    extremum (+-1 at pi/2 + k pi) inside X.

    Each finite end is reduced by a proved argument reduction (x = n pi/2 + r, n mod 4
    exact, r enclosed), so the result holds for every double, 1e22 included; sin [0, 0]
    = [0, 0] exactly and the sign of sin is imposed on [-pi, pi].

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument in radians, of any magnitude and width (anything :func:`as_interval`
        takes: numbers are points, exact values enclosed outward).

    Returns
    -------
    IntervalArray
        The enclosure within [-1, 1], at most ``trig.REDUCED_ULPS`` ulps wider than the
        tightest at each end (``rounding.LIBM_ULPS`` where ``|x| <= fl(pi/4)``); [-1, 1] for X
        unbounded or wider than a period; empty where X is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.sin(iv.interval(0, 4))        # [sin 4, 1]: the maximum at pi/2 is inside
    interval(-0.7568024953079285, 1)
    >>> iv.sin(iv.interval(1e22))
    interval(-0.8522008497671891, -0.8522008497671886)
    """
    return apply(_sincos_kernel("sin"), x)


def cos(x: Any) -> IntervalArray:
    """``cos X = {cos x : x in X}``: the hull of the values at the ends and of every
    extremum (+1 at 2k pi, -1 at (2k + 1) pi) inside X.

    Evaluated as :func:`sin` is, by the same proved reduction; cos [0, 0] = [1, 1]
    exactly.

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument in radians, of any magnitude and width (anything :func:`as_interval`
        takes: numbers are points, exact values enclosed outward).

    Returns
    -------
    IntervalArray
        The enclosure within [-1, 1], at most ``trig.REDUCED_ULPS`` ulps wider than the
        tightest at each end; [-1, 1] for X unbounded or wider than a period; empty where
        X is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.cos(iv.interval(0, 1))
    interval(0.5403023058681394, 1)
    >>> iv.cos(iv.interval(1, 4))        # the minimum at pi is inside
    interval(-1, 0.54030230586814)
    """
    return apply(_sincos_kernel("cos"), x)


def tan(x: Any) -> IntervalArray:
    """``tan X = hull {tan x : x in X, x not a pole}``, the poles pi/2 + k pi.

    No double is a pole, so X holds one exactly when a pole lies between its ends: the
    result is then entire (the hull of the two unbounded branches). Elsewhere tan is
    increasing and the bounds are those of the ends, reduced as for :func:`sin`
    (tan r, or -1 / tan r in odd quadrants); tan [0, 0] = [0, 0] exactly.

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument in radians, of any magnitude and width (anything :func:`as_interval`
        takes: numbers are points, exact values enclosed outward).

    Returns
    -------
    IntervalArray
        The enclosure, at most ``trig.TAN_REDUCED_ULPS`` ulps wider than the tightest at
        each end; entire where X contains a pole or is unbounded; empty where X is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.tan(iv.interval(0, 1))
    interval(0, 1.557407724654903)
    >>> iv.tan(iv.interval(1, 2))        # pi/2 is inside
    interval(float('-inf'), float('inf'))
    """
    return apply(_tan_kernel, x)


def atan(x: Any) -> IntervalArray:
    """``atan X = {atan x : x in X} = [atan x.lo, atan x.hi]`` (atan is increasing), in
    (-pi/2, pi/2).

    Parameters
    ----------
    x : IntervalArray or array_like
        The argument (anything :func:`as_interval` takes), infinite ends included.

    Returns
    -------
    IntervalArray
        libm's bounds widened by ``rounding.LIBM_ULPS`` ulps, clamped to pi/2 rounded
        outward, with the sign of x imposed (atan [0, 0] = [0, 0] exactly); empty where X
        is empty.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.atan(iv.interval(0, 1))
    interval(0, 0.7853981633974485)
    >>> iv.atan(iv.interval(float("-inf"), float("inf")))     # +-pi/2, rounded outward
    interval(-1.5707963267948968, 1.5707963267948968)
    """
    return apply(_atan_kernel, x)
