"""Interval matrix products: every entry is an interval sum of interval products."""

from __future__ import annotations

from typing import Any

import numpy as np

from .array import IntervalArray, as_interval


def matmul(a: Any, b: Any) -> IntervalArray:
    """A @ B with numpy's matmul shape rules (1-d operands are vectors).

    Entry (i, j) is sum_k A[i, k] * B[k, j] with each product and each partial sum rounded
    outward, so it contains every real A'B' with A' in A and B' in B. The loop runs over
    the inner dimension only; the products for all (i, j) are one array operation.
    """
    a, b = as_interval(a), as_interval(b)
    if a.ndim == 0 or b.ndim == 0:
        raise ValueError("matmul: operands must be at least 1-d (use * for scalars)")
    a2 = a.reshape(1, -1) if a.ndim == 1 else a
    b2 = b.reshape(-1, 1) if b.ndim == 1 else b
    n = a2.shape[-1]
    if b2.shape[-2] != n:
        raise ValueError(f"matmul: inner dimensions differ ({a.shape} @ {b.shape})")
    shape = np.broadcast_shapes(a2.shape[:-2], b2.shape[:-2]) + (a2.shape[-2], b2.shape[-1])
    total = IntervalArray(np.zeros(shape))     # an empty sum (n = 0) is 0
    for k in range(n):
        term = a2[..., :, k:k + 1] * b2[..., k:k + 1, :]
        total = term if k == 0 else total + term
    if a.ndim == 1:
        total = total[..., 0, :]
    if b.ndim == 1:
        total = total[..., 0]
    return total
