"""sin, cos, tan, atan over intervals, exact on wide intervals and near multiples of pi/2.

The hard part is deciding, for each endpoint x, its quadrant index n = floor(x / (pi/2))
exactly, since that decides whether an extremum (sin, cos) or a pole (tan) lies inside.
Float division by pi/2 gives n up to an error of one for |x| < 2**50. The exact residue
n mod 4 follows from the signs of sin x and cos x, which libm gets right wherever its
relative error is below one (it is below LIBM_ULPS ulps: see docs/rounding.md; no double
other than 0 is a multiple of pi/2, so no sign is ever 0 by accident). The residue picks the
right one of n-1, n, n+1. Beyond |x| = 2**50 the index is not proved: an interval there with
two distinct endpoints gets the full range [-1, 1] (tan: entire), a documented widening;
point intervals are always evaluated from their value.

An extremum at the boundary j*pi/2 lies in [a, b] iff n(a) < j <= n(b).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import rounding as rnd
from .array import IntervalArray
from .kernel import apply

INF = rnd.INF
_TWO_OVER_PI = 2.0 / np.pi
_QUADRANT_LIMIT = 2.0**50


def _quadrant(x: np.ndarray, s: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Exact floor(x / (pi/2)) as floats, and a mask of where it could not be proved."""
    approx = np.floor(x * _TWO_OVER_PI)
    residue = np.where(c > 0, np.where(s >= 0, 0.0, 3.0), np.where(s > 0, 1.0, 2.0))
    shift = np.mod(residue - approx, 4.0)              # 0, 1 or 3 (meaning -1)
    n = approx + np.where(shift == 3.0, -1.0, shift)
    unsure = (shift == 2.0) | ~(np.abs(x) < _QUADRANT_LIMIT)
    return n, unsure


def _boundaries_between(n_lo, n_hi, residue: int) -> np.ndarray:
    """Is there j = residue (mod 4) with n_lo < j <= n_hi?"""
    return np.floor((n_hi - residue) / 4.0) > np.floor((n_lo - residue) / 4.0)


def _clamp_unit(lo, hi):
    return np.maximum(lo, -1.0), np.minimum(hi, 1.0)


def _sincos_kernel(which: str):
    """sin (max at j = 1 mod 4, min at 3) or cos (max at 0, min at 2)."""
    top, bottom = (1, 3) if which == "sin" else (0, 2)

    def kernel(lo, hi):
        s_lo, c_lo, s_hi, c_hi = np.sin(lo), np.cos(lo), np.sin(hi), np.cos(hi)
        n_lo, unsure_lo = _quadrant(lo, s_lo, c_lo)
        n_hi, unsure_hi = _quadrant(hi, s_hi, c_hi)
        f_lo, f_hi = (s_lo, s_hi) if which == "sin" else (c_lo, c_hi)
        at_zero = 0.0 if which == "sin" else 1.0
        low = np.minimum(_reduction_margin(lo, _exact_zero(lo, rnd.libm_down(f_lo), at_zero), -1),
                         _reduction_margin(hi, _exact_zero(hi, rnd.libm_down(f_hi), at_zero), -1))
        high = np.maximum(_reduction_margin(lo, _exact_zero(lo, rnd.libm_up(f_lo), at_zero), 1),
                          _reduction_margin(hi, _exact_zero(hi, rnd.libm_up(f_hi), at_zero), 1))
        full = (n_hi - n_lo >= 4.0) | ((unsure_lo | unsure_hi) & (lo != hi))
        full |= ~np.isfinite(lo) | ~np.isfinite(hi)
        high = np.where(full | _boundaries_between(n_lo, n_hi, top), 1.0, high)
        low = np.where(full | _boundaries_between(n_lo, n_hi, bottom), -1.0, low)
        if which == "sin":  # sin >= 0 on [0, pi], <= 0 on [-pi, 0]: exact and monotone at 0
            low = np.where((lo >= 0) & (n_hi <= 1) & ~full, np.maximum(low, 0.0), low)
            high = np.where((hi <= 0) & (n_lo >= -2) & ~full, np.minimum(high, 0.0), high)
        return _clamp_unit(low, high)

    return kernel


def _reduction_margin(x, value, direction, slope=None):
    """Widen libm's value at arguments |x| >= REDUCTION_LIMIT by REDUCTION_ERROR absolute.

    For huge arguments libm reduces x modulo pi/2 with a finite-precision pi, an absolute
    error in the reduced argument; near a zero of the result it is many ulps (8 ulps of
    cos measured at 6381956970095103 * 2**797, the double closest to a multiple of pi/2).
    sin and cos have slope at most 1; tan's slope is 1 + tan**2 (``slope``).
    """
    far = np.abs(x) >= REDUCTION_LIMIT
    if not far.any():
        return value
    margin = REDUCTION_ERROR if slope is None else rnd.mul_up(REDUCTION_ERROR, slope)
    shifted = rnd.add_up(value, margin) if direction > 0 else rnd.add_down(value, -margin)
    return np.where(far, shifted, value)


REDUCTION_LIMIT = 2.0**20
REDUCTION_ERROR = 2.0**-100


def _exact_zero(x, value, exact):
    """At x = 0 (sin 0 = 0, cos 0 = 1, tan 0 = 0, atan 0 = 0) the libm value is exact."""
    hit = x == 0
    return np.where(hit, exact, value) if hit.any() else value


def _tan_kernel(lo, hi):
    n_lo, unsure_lo = _quadrant(lo, np.sin(lo), np.cos(lo))
    n_hi, unsure_hi = _quadrant(hi, np.sin(hi), np.cos(hi))
    pole = (_boundaries_between(n_lo, n_hi, 1) | _boundaries_between(n_lo, n_hi, 3)
            | ((unsure_lo | unsure_hi) & (lo != hi))
            | ~np.isfinite(lo) | ~np.isfinite(hi))
    t_lo, t_hi = np.tan(lo), np.tan(hi)
    low = _reduction_margin(lo, _exact_zero(lo, rnd.libm_down(t_lo), 0.0), -1,
                            rnd.add_up(rnd.mul_up(t_lo, t_lo), 1.0))
    high = _reduction_margin(hi, _exact_zero(hi, rnd.libm_up(t_hi), 0.0), 1,
                             rnd.add_up(rnd.mul_up(t_hi, t_hi), 1.0))
    # tan >= 0 on [0, pi/2), <= 0 on [-pi/2, 0): exact at 0 and inclusion monotone there
    low = np.where(pole, -INF, np.where((lo >= 0) & (n_lo == 0), np.maximum(low, 0.0), low))
    high = np.where(pole, INF, np.where((hi <= 0) & (n_hi == -1), np.minimum(high, 0.0), high))
    return low, high


_HALF_PI_UP = float(np.nextafter(np.pi / 2, INF))   # fl(pi/2) < pi/2


def _atan_kernel(lo, hi):
    """atan clamped to [-pi/2, pi/2] rounded out, with its sign imposed (exact at 0)."""
    low = np.maximum(rnd.libm_down(np.arctan(lo)), np.where(lo >= 0, 0.0, -_HALF_PI_UP))
    high = np.minimum(rnd.libm_up(np.arctan(hi)), np.where(hi <= 0, 0.0, _HALF_PI_UP))
    return low, high


def sin(x: Any) -> IntervalArray:
    """sin X, exact in the sense of containing every extremum: sin([0, 4]) = [sin 4, 1]."""
    return apply(_sincos_kernel("sin"), x)


def cos(x: Any) -> IntervalArray:
    return apply(_sincos_kernel("cos"), x)


def tan(x: Any) -> IntervalArray:
    """tan X; entire when X contains a pole (pi/2 + k pi, never a double)."""
    return apply(_tan_kernel, x)


def atan(x: Any) -> IntervalArray:
    return apply(_atan_kernel, x)
