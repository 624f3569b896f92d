"""The hull refinement of a paving (step 4 of paving/sivia.py): a branch and bound on each
bound of the outer hull, so that the hull is tight to much better than the paving's eps.

The C loop refines the hull in the same way, step for step (contract/tape_pave.h).
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from .bisection import Boxes, bisect, split_axis, stack_bounds


def sharpen_hull(separate: Callable, inner: np.ndarray, boundary: np.ndarray,
                 scale: np.ndarray, tiny: np.ndarray, max_boxes: int, rounds: int,
                 budget: float):
    """Refine the boundary boxes that carry a bound of the outer hull.

    The hull of inner and boundary is the guaranteed interval estimate of each parameter;
    boundary boxes up to eps wide leave each of its bounds loose by about the square of
    their width. Each round, for each bound (p_j low or high), the widest box attaining it
    (of several, the first in the canonical order: :func:`_first_widest`) is halved
    (:func:`~boundfit.paving.bisection.bisect`) and both halves are separated (what is cut
    away is outside or inside, as in the main loop): a branch and bound for min and max
    p_j over the outer set, all bounds at once. A bound is settled once the boxes attaining
    it are no wider than ``tiny`` (per dimension), or an inner box attains it (then it is a
    bound of the set itself). A box that can no longer be halved settles its bounds as
    well. ``separate(lo, hi)`` returns ((inner pieces), boxes left) as sivia's
    ``_separate`` does (the caller contracts against the constraints only: only the outer
    set matters here). Stops after ``rounds`` rounds, before a round once ``budget`` boxes
    have been separated (the caller's share of the paving's work: sivia.HULL_SHARE), or
    before the boxes kept would exceed ``max_boxes``. Returns (inner, boundary, boxes
    separated).

    The rounds work on a pool: the boxes within the widest boundary box's width of some
    bound. A bound only rises (halves and contracted boxes end no lower than their box),
    so while every bound stays within that margin of where it started no box outside the
    pool can attain one, and the choices are those over all boxes; a bound that moves
    further brings the boxes back together and a new pool is taken.
    """
    separated = 0
    settled = np.zeros(2 * boundary.shape[1], dtype=bool)    # per bound: lows, then highs
    reach = _ends(inner).min(axis=0) if inner.shape[0] else None
    pool, rest, start, margin = _hull_pool(boundary)
    for _ in range(rounds):
        if not pool.shape[0] or settled.all() or separated >= budget:
            break
        ends = _ends(pool)
        best = ends.min(axis=0)
        if rest.shape[0] and (best > start + margin).any():     # a bound left the margin
            pool, rest, start, margin = _hull_pool(np.concatenate([pool, rest]))
            ends = _ends(pool)
            best = ends.min(axis=0)
        width = (pool[:, :, 1] - pool[:, :, 0]).max(axis=1)
        attaining = (ends == best) & ((pool[:, :, 1] - pool[:, :, 0]) > tiny).any(axis=1)[:, None]
        rows = np.flatnonzero(attaining.any(axis=1))
        stuck = split_axis(pool[rows, :, 0], pool[rows, :, 1], scale, 0.0)[0] < 0
        attaining[rows[stuck]] = False          # boxes that can no longer be halved
        settled |= ~attaining.any(axis=0)
        if reach is not None:
            settled |= reach <= best            # an inner box reaches as far
        score = np.where(attaining & ~settled, width[:, None], -1.0)
        chosen = np.zeros(pool.shape[0], dtype=bool)
        chosen[_first_widest(pool, score)[~settled]] = True   # the widest per open bound
        held = inner.shape[0] + pool.shape[0] + rest.shape[0]
        if not chosen.any() or held + chosen.sum() > max_boxes:
            break
        halves, _ = bisect(Boxes(pool[chosen, :, 0], pool[chosen, :, 1]), scale, 0.0)
        (p_lo, p_hi), left = separate(halves.lo, halves.hi)
        separated += len(halves)
        if p_lo.shape[0]:
            inner = np.concatenate([inner, stack_bounds(p_lo, p_hi)])
            found = _ends(inner).min(axis=0)
            reach = found if reach is None else np.minimum(reach, found)
        pool = np.concatenate([pool[~chosen], stack_bounds(left.lo, left.hi)])
    return inner, np.concatenate([pool, rest]), separated


def _first_widest(pool: np.ndarray, score: np.ndarray) -> np.ndarray:
    """Per column of ``score`` ((M, 2n)), the row of the highest score, of several the
    first in the canonical order (lexicographic on the lows, then the highs: contract/
    tape_pave.h's box_before), so that the hull refinement's result depends on the set of
    boxes and not on their order."""
    n = pool.shape[1]
    rank = np.empty(pool.shape[0], dtype=np.int64)
    keys = [pool[:, j, 1] for j in reversed(range(n))] + [pool[:, j, 0] for j in reversed(range(n))]
    rank[np.lexsort(keys)] = np.arange(pool.shape[0])
    top = score == score.max(axis=0, initial=-np.inf)
    return np.where(top, rank[:, None], pool.shape[0]).argmin(axis=0)


def _ends(boxes: np.ndarray) -> np.ndarray:
    """Every bound of every box as a minimum: the lows, then minus the highs ((M, 2n))."""
    return np.concatenate([boxes[:, :, 0], -boxes[:, :, 1]], axis=1)


def _hull_pool(boxes: np.ndarray):
    """(pool, rest, start, margin): the boxes within ``margin`` (the widest box's width) of
    some bound of their hull, the others, and those bounds (as minima, :func:`_ends`)."""
    ends = _ends(boxes)
    start = ends.min(axis=0)
    margin = float((boxes[:, :, 1] - boxes[:, :, 0]).max())
    near = (ends <= start + margin).any(axis=1)
    return boxes[near], boxes[~near], start, margin
