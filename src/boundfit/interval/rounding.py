"""The rounding model: every step that turns a float computation into an enclosure.

boundfit never touches the floating-point environment. It assumes the IEEE 754 default,
round-to-nearest-even, and gets directed rounding from error-free transformations:

* ``two_sum(a, b)`` returns ``s = fl(a + b)`` and the exact error ``e = (a + b) - s``
  (Knuth). The sign of ``e`` says whether ``s`` lies below or above the exact sum, so
  ``add_up`` returns ``s`` or ``succ(s)``: the tightest upward-rounded sum.
* ``two_prod(a, b)`` returns ``p = fl(a * b)`` and the exact ``e = a*b - p`` (Dekker's
  product with Veltkamp's splitting), valid when ``|p| >= TINY`` and no operand is
  subnormal or huge; elsewhere the error is reported unknown (NaN) and rounding widens
  by one ulp, which always encloses.
* Division and square root use the exact remainder ``r = a - q*b`` (resp. ``a - s*s``),
  whose sign gives the rounding direction.
* ``succ``/``pred`` are the neighbouring floats, computed as ``c + phi*|c|`` in round to
  nearest (Rump, Zimmermann, Boldo, Melquiond 2009) with ``nextafter`` for the rare tiny
  arguments.
* Elementary functions (exp, log, sin, cos, tan, atan) come from numpy's libm, which is not
  correctly rounded. Their error on this platform is measured against mpmath by the test
  suite; results are widened by ``LIBM_ULPS`` ulps on each side (see docs/rounding.md).

``check_rounding_mode()`` raises if some other library (codac does this at import) has
switched the process to a directed rounding mode, since every formula here assumes
round-to-nearest.
"""

from __future__ import annotations

import os
from typing import Callable

import numpy as np

try:  # one-pass C kernels, built at install where a compiler exists (see _accel.c)
    from . import _accel
except ImportError:  # pragma: no cover - depends on the build
    _accel = None

#: Use the C kernels where available; BOUNDFIT_PURE_NUMPY=1 forces the numpy kernels.
USE_ACCEL = _accel is not None and os.environ.get("BOUNDFIT_PURE_NUMPY", "0") in ("", "0")


def accelerated(name: str) -> Callable[..., None] | None:
    """The C kernel of an operation, or None where the extension is not built."""
    return getattr(_accel, name, None)


MAX = float(np.finfo(np.float64).max)
INF = float("inf")
TINY = 2.0**-960            # below this a product's error term may underflow
HUGE = 2.0**995             # above this Veltkamp's split overflows
PRODUCT_MAX = 2.0**1020     # above this a partial product of Dekker's algorithm may overflow
LIBM_ULPS = 2               # widening of libm results, each side
_PHI = 2.0**-53 * (1.0 + 2.0**-52)
_SPLIT = 134217729.0         # 2**27 + 1
_SUCC_TINY = 2.0**-1021     # phi*|c| below this: use nextafter


class RoundingModeError(RuntimeError):
    """The process is not in round-to-nearest mode, so no result would be rigorous."""


def check_rounding_mode() -> None:
    """Raise RoundingModeError unless the FPU rounds to nearest (the IEEE default)."""
    tiny = 2.0**-54
    one = 1.0
    if one + tiny != 1.0 or -one - tiny != -1.0 or (1.0 + 3 * tiny) == 1.0:
        raise RoundingModeError(
            "the floating-point rounding mode is not round-to-nearest; some library "
            "(codac does this at import) changed it, and boundfit's enclosures assume it"
        )


def succ(x: np.ndarray) -> np.ndarray:
    """The least float above each element (succ(inf) = inf, succ(-inf) = -MAX)."""
    e = np.abs(x)
    e *= _PHI
    out = x + e
    tiny = e < _SUCC_TINY
    if tiny.any():
        out[tiny] = np.nextafter(np.broadcast_to(x, out.shape)[tiny], INF)
    return np.fmax(out, -MAX, out=out)


def pred(x: np.ndarray) -> np.ndarray:
    """The greatest float below each element (pred(-inf) = -inf, pred(inf) = MAX)."""
    e = np.abs(x)
    e *= _PHI
    out = x - e
    tiny = e < _SUCC_TINY
    if tiny.any():
        out[tiny] = np.nextafter(np.broadcast_to(x, out.shape)[tiny], -INF)
    return np.fmin(out, MAX, out=out)


def succ_n(x: np.ndarray, n: int) -> np.ndarray:
    """The n-th float above each element (one C pass where built)."""
    if USE_ACCEL and _accel is not None:
        out = np.empty(np.shape(x))
        _accel.succ_n(np.ascontiguousarray(x, dtype=np.float64), n, out)
        return out
    for _ in range(n):
        x = succ(x)
    return x


def pred_n(x: np.ndarray, n: int) -> np.ndarray:
    """The n-th float below each element (one C pass where built)."""
    if USE_ACCEL and _accel is not None:
        out = np.empty(np.shape(x))
        _accel.pred_n(np.ascontiguousarray(x, dtype=np.float64), n, out)
        return out
    for _ in range(n):
        x = pred(x)
    return x


def round_up(value: np.ndarray, err: np.ndarray) -> np.ndarray:
    """Round value + err upward; err is the exact remainder, NaN when unknown."""
    return np.where(err <= 0, value, succ(value))


def round_down(value: np.ndarray, err: np.ndarray) -> np.ndarray:
    """Round value + err downward; err is the exact remainder, NaN when unknown."""
    return np.where(err >= 0, value, pred(value))


# --- error-free transformations -------------------------------------------------------

def two_sum(a, b):
    """s = fl(a + b) and e with a + b = s + e exactly (e is NaN when s overflows).

    Near the overflow threshold an intermediate of Knuth's algorithm can overflow although
    s does not; there the operands are halved (exact, they are huge) and e doubled.
    """
    s = a + b
    bb = s - a
    e = (a - (s - bb)) + (b - bb)
    lost = np.isnan(e) & np.isfinite(s)
    if lost.any():
        ha, hb = a * 0.5, b * 0.5
        hs = ha + hb
        hbb = hs - ha
        e = np.where(lost, ((ha - (hs - hbb)) + (hb - hbb)) * 2.0, e)
    return s, e


def _split(a):
    c = _SPLIT * a
    hi = c - (c - a)
    return hi, a - hi


def two_prod(a, b):
    """p = fl(a * b) and e with a * b = p + e exactly; e is NaN where that may fail.

    A zero operand gives p = e = 0 even against an infinite one (0 * inf = 0, the IEEE
    1788 convention for bound products).

    Dekker's product with Veltkamp's splitting is exact when TINY <= |p| <= PRODUCT_MAX
    (then the exponents of a and b add up to at least e_min + 53, which Boldo (2006) shows
    suffices, subnormal operands included, and no partial product overflows) and no operand
    exceeds HUGE (beyond it the split overflows and e comes out NaN); an exact zero product
    (an operand is 0) has e = 0.
    """
    p = a * b
    ah, al = _split(a)
    bh, bl = _split(b)
    e = ((ah * bh - p) + ah * bl + al * bh) + al * bl
    size = np.abs(p)
    ok = (size >= TINY) & (size <= PRODUCT_MAX)
    if not ok.all():
        zero = (a == 0) | (b == 0)          # exact, and 0 * inf is 0 for a bound product
        p = np.where(zero, 0.0, p)
        # an underflow to 0 leaves the error's sign known: that of the exact product
        underflow_sign = np.where(p == 0, np.sign(a) * np.sign(b), np.nan)
        e = np.where(zero, 0.0, np.where(ok, e, underflow_sign))
    return p, e


# --- directed-rounding arithmetic on floats -------------------------------------------

def add_up(a, b):
    s, e = two_sum(a, b)
    return np.fmax(round_up(s, e), -MAX)


def add_down(a, b):
    s, e = two_sum(a, b)
    return np.fmin(round_down(s, e), MAX)


def sub_up(a, b):
    return add_up(a, -b)


def mul_up(a, b):
    p, e = two_prod(a, b)
    return np.fmax(round_up(p, e), -MAX)


def mul_down(a, b):
    p, e = two_prod(a, b)
    return np.fmin(round_down(p, e), MAX)


def div_remainder(a, b):
    """q = fl(a / b) and the sign-carrying error of q: (a/b - q) has the sign of r/b.

    r = a - q*b is exact (Bohlender): fl(q*b) + e = q*b exactly and a - fl(q*b) is exact
    by Sterbenz's lemma. Returned err = r * sign(b) (NaN where two_prod is unsure).
    """
    q = a / b
    p, e = two_prod(q, b)
    r = (a - p) - e
    err = np.where(np.isfinite(q), r * np.sign(b), np.nan)
    return q, np.where((a == 0) | (np.abs(b) == INF), 0.0, err)


def div_up(a, b):
    q, err = div_remainder(a, b)
    return np.fmax(round_up(q, err), -MAX)


def div_down(a, b):
    q, err = div_remainder(a, b)
    return np.fmin(round_down(q, err), MAX)


def sqrt_remainder(a):
    """s = fl(sqrt(a)) for a >= 0 and err with the sign of sqrt(a) - s (NaN if unsure).

    Arguments below TINY (above 2**1000) are scaled by 2**200 (2**-200) first, exactly,
    and the root scaled back by 2**-100 (2**100), so the remainder is exact for subnormal
    and huge arguments too.
    """
    tiny, huge = a < TINY, (a > 2.0**1000) & (a < INF)
    scale = np.where(tiny, 2.0**200, np.where(huge, 2.0**-200, 1.0))   # exact scalings
    scaled = a * scale
    s = np.sqrt(scaled)
    p, e = two_prod(s, s)
    r = (scaled - p) - e
    s = s * np.where(tiny, 2.0**-100, np.where(huge, 2.0**100, 1.0))
    return s, np.where((a == 0) | (a == INF), 0.0, r)


def sqrt_up(a):
    s, err = sqrt_remainder(a)
    return round_up(s, err)


def sqrt_down(a):
    s, err = sqrt_remainder(a)
    return np.maximum(round_down(s, err), 0.0)


# --- libm results ---------------------------------------------------------------------

def libm_up(value: np.ndarray) -> np.ndarray:
    """An upper bound for f(x) given value = libm f(x), within LIBM_ULPS ulps."""
    return succ_n(value, LIBM_ULPS)


def libm_down(value: np.ndarray) -> np.ndarray:
    """A lower bound for f(x) given value = libm f(x), within LIBM_ULPS ulps."""
    return pred_n(value, LIBM_ULPS)
