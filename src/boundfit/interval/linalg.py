"""Interval matrix products: every entry is a rigorous sum of interval products.

Entry (i, j) of A B is sum_k A[i, k] B[k, j]: each product is rounded outward
(:func:`.arithmetic.mul`) and the products are summed pairwise with outward rounding
(:func:`.summation.pairwise_sum`), so the entry contains every real sum_k a_ik b_kj with
a_ik in A[i, k] and b_kj in B[k, j]; an empty factor gives an empty entry.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import arithmetic   # a module: array.py imports this one while arithmetic loads
from .array import IntervalArray, as_interval
from .summation import pairwise_sum

#: Products held at once by one block of :func:`_product_sum` (16 bytes each): 1 MiB, so
#: that a block and its partial sums stay in cache (2**18 and more ran 2x to 3.5x slower).
PRODUCTS_PER_BLOCK = 1 << 16


def matmul(a: Any, b: Any) -> IntervalArray:
    """A @ B: entry (i, j) encloses {sum_k a_ik b_kj : a_ik in A[i, k], b_kj in B[k, j]}.

    numpy's matmul shape rules: 1-d operands are vectors (a row on the left, a column on
    the right, that axis dropped from the result) and the leading dimensions broadcast.
    Each product is rounded outward (:func:`mul`) and the products are summed pairwise
    with outward rounding (:func:`sum`).

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The factors, at least 1-d (anything :func:`as_interval` takes: numbers are
        points, exact values enclosed outward).

    Returns
    -------
    IntervalArray
        Shape ``batch + (a.shape[-2], b.shape[-1])`` (less the vector axes); an entry is
        empty where one of its factors is.

    Raises
    ------
    ValueError
        For a 0-d operand (use ``*``), inner dimensions that differ or leading dimensions
        that do not broadcast.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> m = iv.IntervalArray([[1, 0], [0, 1]], [[2, 0], [0, 1]])    # diag([1, 2], 1)
    >>> iv.matmul(m, [1, -1])
    IntervalArray([ 1, -1], [ 2, -1])
    """
    a, b = as_interval(a), as_interval(b)
    if a.ndim == 0 or b.ndim == 0:
        raise ValueError("matmul: operands must be at least 1-d (use * for scalars)")
    a2 = a.reshape(1, -1) if a.ndim == 1 else a
    b2 = b.reshape(-1, 1) if b.ndim == 1 else b
    if b2.shape[-2] != a2.shape[-1]:
        raise ValueError(f"matmul: inner dimensions differ "
                         f"({a.shape} @ {b.shape})")
    try:
        batch = np.broadcast_shapes(a2.shape[:-2], b2.shape[:-2])
    except ValueError:
        raise ValueError(f"matmul: the leading dimensions of {a.shape} and "
                         f"{b.shape} do not broadcast together") from None
    a2 = _broadcast(a2, batch + a2.shape[-2:])
    b2 = _broadcast(b2, batch + b2.shape[-2:])
    shape = batch + (a2.shape[-2], b2.shape[-1])
    lo, hi = np.empty(shape), np.empty(shape)
    for index in np.ndindex(batch):
        entry = _product_sum(a2[index], b2[index])
        lo[index], hi[index] = entry.lo, entry.hi
    total = IntervalArray._make(lo, hi, a._may_be_empty or b._may_be_empty)
    if a.ndim == 1:
        total = total[..., 0, :]
    if b.ndim == 1:
        total = total[..., 0]
    return total


def dot(a: Any, b: Any) -> IntervalArray:
    """np.dot for intervals: sums of interval products, each entry enclosing the real
    dot products of every choice of reals in the factors.

    np.dot's rules: a product for a 0-d operand; else the sum over the last axis of
    ``a`` and the second-to-last of ``b`` (its only axis when 1-d), so that
    ``dot(a, b)[i, j, k, m] = sum(a[i, j, :] * b[k, :, m])``. Each product is rounded
    outward (:func:`mul`) and the products are summed pairwise with outward rounding.

    Parameters
    ----------
    a, b : IntervalArray or array_like
        The factors (anything :func:`as_interval` takes: numbers are points, exact values
        enclosed outward).

    Returns
    -------
    IntervalArray
        Shape ``a.shape[:-1] + b.shape[:-2] + b.shape[-1:]``; an entry is empty where one
        of its factors is; a sum over an axis of length 0 is [0, 0].

    Raises
    ------
    ValueError
        If the summed axes differ in length.

    Examples
    --------
    >>> from boundfit import interval as iv
    >>> iv.dot(iv.IntervalArray([1, 2], [2, 3]), [0.1, 1])    # [1, 2] 0.1 + [2, 3] 1
    interval(2.0999999999999996, 3.2)
    """
    a, b = as_interval(a), as_interval(b)
    if a.ndim == 0 or b.ndim == 0:
        return arithmetic.mul(a, b)
    n = a.shape[-1]
    inner = 0 if b.ndim == 1 else b.ndim - 2
    if b.shape[inner] != n:
        raise ValueError(f"dot: shapes {a.shape} and {b.shape} are not "
                         f"aligned: {n} (dim {a.ndim - 1}) != {b.shape[inner]} (dim {inner})")
    b_shape = b.shape[:inner] + b.shape[inner + 1:]
    a2 = a.reshape(math.prod(a.shape[:-1]), n)          # (-1 is ambiguous when n = 0)
    columns = math.prod(b_shape)
    b2 = IntervalArray._make(np.moveaxis(b.lo, inner, 0).reshape(n, columns),
                             np.moveaxis(b.hi, inner, 0).reshape(n, columns), b._may_be_empty)
    return _product_sum(a2, b2).reshape(a.shape[:-1] + b_shape)


def _product_sum(a: IntervalArray, b: IntervalArray) -> IntervalArray:
    """The (p, q) matrix product of a (p, n) and b (n, q): the products of a block of rows
    as one (n, rows, q) array, summed over its first axis; a block holds at most
    PRODUCTS_PER_BLOCK products (at least one row)."""
    p, n = a.shape
    q = b.shape[1]
    rows = max(1, PRODUCTS_PER_BLOCK // max(1, n * q))
    columns = b.reshape(n, 1, q)
    blocks = [pairwise_sum(arithmetic.mul(_rows(a, start, rows), columns))
              for start in range(0, max(p, 1), rows)]     # p = 0: one block, no rows
    if len(blocks) == 1:
        return blocks[0]
    return IntervalArray._make(np.concatenate([t.lo for t in blocks]),
                               np.concatenate([t.hi for t in blocks]),
                               a._may_be_empty or b._may_be_empty)


def _rows(a: IntervalArray, start: int, count: int) -> IntervalArray:
    """Rows start ... start + count - 1 of the (p, n) array a, as an (n, rows, 1) array."""
    block = a.T[:, start:start + count]
    return block.reshape(a.shape[1], block.shape[1], 1)


def _broadcast(x: IntervalArray, shape: tuple[int, ...]) -> IntervalArray:
    if x.shape == shape:
        return x
    return IntervalArray._make(np.broadcast_to(x.lo, shape), np.broadcast_to(x.hi, shape),
                               x._may_be_empty)
