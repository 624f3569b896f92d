"""The bisection of boxes shared by the paving (paving/sivia.py, its hull refinement) and the
global least-squares search (estimate/global_lsq.py).

The rule, box by box: halve across the dimension j of largest width relative to the search
box, (hi_j - lo_j) / scale_j, among the dimensions that can be halved: wider than eps_j,
with the midpoint m_j = 0.5 lo_j + 0.5 hi_j (no overflow where lo_j + hi_j would) a double
strictly inside (lo_j < m_j < hi_j); of several, the first. The halves are [lo, hi] with
hi_j = m_j and with lo_j = m_j: they share the face m_j, and together they are the box. A
box with no such dimension cannot be halved (eps is below the resolution of the doubles
there, or the box is a point).

The C loop (contract/tape_pave.h, split_axis) halves by the same rule, in the same
arithmetic, so that both loops give the same boxes bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class Boxes:
    """A batch of boxes: lo and hi, (B, n) each (the C loop's boxes also carry settled
    bits, contract/tape_pave.h)."""

    lo: np.ndarray
    hi: np.ndarray

    def __len__(self) -> int:
        return self.lo.shape[0]

    def __getitem__(self, rows) -> "Boxes":
        return Boxes(self.lo[rows], self.hi[rows])

    @staticmethod
    def concat(parts: list["Boxes"]) -> "Boxes":
        return Boxes(np.concatenate([p.lo for p in parts]), np.concatenate([p.hi for p in parts]))


def stack_bounds(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Boxes as one (B, n, 2) array (the layout of a paving's results) from their (B, n)
    lower and upper bounds."""
    return np.stack([lo, hi], axis=-1)


def split_axis(lo: np.ndarray, hi: np.ndarray, scale: np.ndarray,
               eps: float | np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per box ((B, n) bounds), the dimension to halve by the module's rule and its midpoint:
    (axis, mid), (B,) each; axis -1 where the box cannot be halved. ``scale``: the width of
    each dimension of the search box ((n,), positive; a power of two times it chooses the
    same axes, as global_lsq's half widths); ``eps``: a width, or one per dimension, that
    a dimension must exceed to be halved (0: any width)."""
    with np.errstate(over="ignore"):
        width = hi - lo
        mid = 0.5 * lo + 0.5 * hi
    ok = (width > eps) & (lo < mid) & (mid < hi)
    score = np.where(ok, width / scale, -1.0)
    axis = np.where(ok.any(axis=1), np.argmax(score, axis=1), -1)
    return axis, mid[np.arange(lo.shape[0]), axis]


def bisect(boxes: Boxes, scale: np.ndarray, eps: float | np.ndarray) -> tuple[Boxes, Boxes]:
    """Halve each box by the module's rule (:func:`split_axis`): (the halves, every left half
    first, then the right halves, in the order of their boxes; the boxes that cannot be
    halved)."""
    axis, mid = split_axis(boxes.lo, boxes.hi, scale, eps)
    stuck = axis < 0
    keep, boxes, axis, mid = boxes[stuck], boxes[~stuck], axis[~stuck], mid[~stuck]
    rows = np.arange(len(boxes))
    left_hi = boxes.hi.copy()
    left_hi[rows, axis] = mid
    right_lo = boxes.lo.copy()
    right_lo[rows, axis] = mid
    halves = Boxes(np.concatenate([boxes.lo, right_lo]), np.concatenate([left_hi, boxes.hi]))
    return halves, keep
