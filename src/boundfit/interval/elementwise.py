"""Applying a kernel elementwise, the plumbing of every interval operation: coercion,
broadcasting, empty sets (the C kernels themselves are kernels.h, called through _accel.c).

An operation is written as a kernel on float arrays of nonempty intervals (at least 1-d,
already broadcast); ``apply`` coerces operands, silences IEEE warnings (inf - inf and
0 * inf are expected and handled), checks the rounding mode and writes the canonical
empty set (+inf, -inf) wherever an operand was empty.
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np

from . import rounding as rnd
from .array import IntervalArray, as_interval

INF = rnd.INF

accelerated = rnd.accelerated


def finish(lo: np.ndarray, hi: np.ndarray, empty: np.ndarray | None,
           shape: tuple[int, ...]) -> IntervalArray:
    """Wrap kernel output, writing the canonical empty set where ``empty`` is true."""
    if empty is not None and empty.any():
        lo[empty] = INF
        hi[empty] = -INF
        return IntervalArray._make(lo.reshape(shape), hi.reshape(shape), True)
    return IntervalArray._make(lo.reshape(shape), hi.reshape(shape), False)


BLOCK = 1 << 13   # elements per chunk: temporaries (64 KiB) stay in cache and below
                  # the allocator's mmap threshold (128 KiB), which costs page faults


def apply(kernel: Callable[..., tuple], *operands: Any, creates_empty: bool = False,
          accel: Callable[..., None] | None = None,
          data: tuple[np.ndarray, ...] = ()) -> IntervalArray:
    """Run ``kernel(lo1, hi1, lo2, hi2, ..., *data)`` elementwise over broadcast operands.

    The kernel sees 1-d chunks of at most BLOCK elements (size-1 operands stay size 1 and
    broadcast) and returns (lo, hi), or (lo, hi, empty_mask) when ``creates_empty``.
    ``data`` are plain arrays (per-element exponents) broadcast and chunked with the
    operands. ``accel(*bounds, lo, hi)``, the same operation in C, runs instead where it
    is built; it writes empty results as (+inf, -inf).
    """
    rnd.check_rounding_mode()
    items = [as_interval(x) for x in operands]
    shapes = [x.shape for x in items] + [np.shape(d) for d in data]
    if all(sh == shapes[0] for sh in shapes):
        shape = shapes[0]
    else:
        try:
            shape = np.broadcast_shapes(*shapes)
        except ValueError:
            raise ValueError("operand shapes " + " and ".join(map(str, shapes))
                             + " do not broadcast together") from None
    size = math.prod(shape)
    bounds = []
    for x in items:
        bounds.append(_flat(x.lo, shape, size))
        bounds.append(_flat(x.hi, shape, size))
    extra = [_flat(np.asarray(d), shape, size) for d in data]
    may_be_empty = any(x._may_be_empty for x in items)
    lo = np.empty(size)
    hi = np.empty(size)
    empty = np.zeros(size, dtype=bool) if (creates_empty or may_be_empty) else None
    if accel is not None and rnd.USE_ACCEL:
        accel(*[np.ascontiguousarray(b) for b in bounds], lo, hi)
        if creates_empty:
            empty |= lo > hi
        if may_be_empty:
            for k in range(0, len(bounds), 2):
                empty |= bounds[k] > bounds[k + 1]
        return finish(lo, hi, empty, shape)
    with np.errstate(all="ignore"):
        for start in range(0, size, BLOCK):
            part = slice(start, start + BLOCK)
            args = [b if b.size == 1 else b[part] for b in bounds]
            out = kernel(*args, *[d if d.size == 1 else d[part] for d in extra])
            lo[part] = out[0]
            hi[part] = out[1]
            if creates_empty and out[2] is not None:
                empty[part] = out[2]
            if may_be_empty:
                for k in range(0, len(args), 2):
                    empty[part] |= args[k] > args[k + 1]
    return finish(lo, hi, empty, shape)


def _flat(a: np.ndarray, shape: tuple[int, ...], size: int) -> np.ndarray:
    """a broadcast to shape and flattened (a copy only where broadcasting needs one)."""
    if a.size == 1:
        return a.reshape(1)
    if a.shape == shape:
        return a.reshape(size)
    return np.broadcast_to(a, shape).reshape(size)
