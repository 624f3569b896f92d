"""Plumbing shared by every interval operation: coercion, broadcasting, empty sets.

An operation is written as a kernel on float arrays of nonempty intervals (at least 1-d,
already broadcast); ``apply`` coerces operands, silences IEEE warnings (inf - inf and
0 * inf are expected and handled), checks the rounding mode and writes the canonical
empty set (+inf, -inf) wherever an operand was empty.
"""

from __future__ import annotations

from typing import Any, Callable

import numpy as np

from . import rounding as rnd
from .array import IntervalArray, as_interval

INF = rnd.INF


def finish(lo: np.ndarray, hi: np.ndarray, empty: np.ndarray | None,
           shape: tuple[int, ...]) -> IntervalArray:
    """Wrap kernel output, writing the canonical empty set where ``empty`` is true."""
    if empty is not None and empty.any():
        lo = np.where(empty, INF, lo)
        hi = np.where(empty, -INF, hi)
        return IntervalArray._make(lo.reshape(shape), hi.reshape(shape), True)
    return IntervalArray._make(lo.reshape(shape), hi.reshape(shape), False)


def apply(kernel: Callable[..., tuple], *operands: Any, creates_empty: bool = False) -> IntervalArray:
    """Run ``kernel(lo1, hi1, lo2, hi2, ...)`` elementwise over broadcast operands.

    The kernel returns (lo, hi) or (lo, hi, empty_mask) when ``creates_empty``.
    """
    rnd.check_rounding_mode()
    items = [as_interval(x) for x in operands]
    try:
        shape = np.broadcast_shapes(*(x.shape for x in items))
    except ValueError:
        raise ValueError("operand shapes " + " and ".join(str(x.shape) for x in items)
                         + " do not broadcast together") from None
    work = shape if shape else (1,)
    bounds = []
    for x in items:
        bounds.append(np.broadcast_to(x.lo, shape).reshape(work))
        bounds.append(np.broadcast_to(x.hi, shape).reshape(work))
    with np.errstate(all="ignore"):
        out = kernel(*bounds)
    lo, hi = out[0], out[1]
    empty = out[2] if creates_empty else None
    if any(x._may_be_empty for x in items):
        operand_empty = np.zeros(work, dtype=bool)
        for k in range(0, len(bounds), 2):
            operand_empty |= bounds[k] > bounds[k + 1]
        empty = operand_empty if empty is None else (empty | operand_empty)
    return finish(_full(lo, work), _full(hi, work), empty, shape)


def _full(a: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    return a if a.shape == shape else np.array(np.broadcast_to(a, shape))
