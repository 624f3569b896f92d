"""The numpy contractor of a paving's constraints (paving/constraints.py), for the models
that do not compile to the C contractor's tape.

HC4-revise and the mean value contractor (contract/hc4.py) on a chunk of boxes at a time,
vectorized over boxes x measurements, each box swept until no width shrinks by ``ratio``
as the C contractor does; the narrowings of the N measurements are combined per parameter
by the q-relaxed intersection (:func:`relaxed_hull`), after the hull over the pieces of a
measurement whose inputs were split and, on a complement, over the ways a row can fail.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .. import interval as iv
from ..contract.hc4 import hc4_revise, intersect_over, mean_value_revise
from ..expr.evaluate import defined_on, evaluate
from ..expr.model import Model
from .constraints import Constraints, failure_sets, static_leaves


def relaxed_hull(x: iv.IntervalArray, q: int, axis: int = 1) -> iv.IntervalArray:
    """Hull of the points lying in at least n - q of the n intervals along ``axis``.

    A point in n - q of them is above n - q lower bounds, so above the (n - q)-th
    smallest, and below the (n - q)-th largest upper bound. q = 0 is the intersection.
    """
    if q == 0:
        return intersect_over(x, axis)
    n = x.shape[axis]
    if q >= n:
        raise ValueError(f"outliers={q} must be less than the number of measurements ({n})")
    lo = np.partition(x.lo, n - q - 1, axis=axis).take(n - q - 1, axis=axis)
    hi = -np.partition(-x.hi, n - q - 1, axis=axis).take(n - q - 1, axis=axis)
    empty = lo > hi
    return iv.IntervalArray._make(np.where(empty, np.inf, lo), np.where(empty, -np.inf, hi))


@dataclass
class NumpyConstraints(Constraints):
    """The constraints as the hc4 functions take them: the model, its inputs, one target
    array per output ((1, N * ways) on a complement: its 2m failure sets one after the
    other, the inputs repeated as often), the q of the relaxed intersection and the values
    of the nodes that do not depend on the parameters (``known``). ``ways``: the ways for a
    row to fail, on a complement (1 on a feasible side)."""

    model: Model
    inputs: dict
    targets: list
    q: int
    known: dict
    mv_width: np.ndarray
    pieces: int = 1
    ways: int = 1
    complement_of: Constraints | None = None
    tape = None                 # the numpy path: no tape

    def complement(self, inner_lo, inner_hi) -> "NumpyConstraints":
        """Each of the 2m failure sets (:func:`failure_sets`) as a copy of the measurements,
        its targets one array per output: a point is in the complement where at least
        q + 1 of the N rows fail (one of their ways holds), the relaxed intersection with
        N - q - 1 outliers (N: the rows, measurements of ``pieces`` pieces each)."""
        m, n = len(self.targets), self.targets[0].size
        sets_lo, sets_hi = failure_sets(m, n, inner_lo, inner_hi)
        copies = {name: _concat([v] * (2 * m)) for name, v in self.inputs.items()}
        targets = [iv.IntervalArray._make(sets_lo[:, j].reshape(1, -1),
                                          sets_hi[:, j].reshape(1, -1), False)
                   for j in range(m)]
        _, known = static_leaves(self.model, copies)
        return NumpyConstraints(self.model, copies, targets, n // self.pieces - self.q - 1,
                                known, self.mv_width, self.pieces, 2 * m, complement_of=self)

    @property
    def settled_bytes(self) -> int:
        return 0

    def contract(self, lo, hi, sweeps: int, ratio: float, settled: np.ndarray | None = None,
                 threads: int = 1):
        """Sweeps box by box, as the C contractor: a box leaves the loop once it is empty
        or no width shrank by ``ratio`` (so a box's result does not depend on the others
        of its chunk)."""
        lo, hi = np.array(lo, dtype=float), np.array(hi, dtype=float)
        active = np.arange(lo.shape[0])
        for _ in range(sweeps):
            if not active.size:
                break
            old_lo, old_hi = lo[active], hi[active]
            new_lo, new_hi = self._sweep(old_lo, old_hi)
            lo[active], hi[active] = new_lo, new_hi
            dead = (new_lo > new_hi).any(axis=1)
            with np.errstate(all="ignore"):
                old_w = old_hi - old_lo
                shrink = np.where(~dead[:, None] & (old_w > 0),
                                  1 - (new_hi - new_lo) / old_w, 0.0)
            shrink = np.where(np.isnan(shrink), 0.0, shrink).max(axis=1, initial=0.0)
            active = active[~dead & (shrink >= ratio)]
        return lo, hi

    def _sweep(self, lo, hi):
        """One sweep on boxes (lo, hi): HC4-revise, then the mean value contractor on the
        narrow ones; empty boxes as +inf rows."""
        box = iv.IntervalArray._make(lo, hi)
        leaves = self.model.box_leaves(box, self.inputs)
        values = evaluate(self.model.graph, leaves, interval=True, known=self.known)
        frozen = self._maybe_undefined(values, lo.shape[0])
        narrowed, _ = hc4_revise(self.model.graph, leaves, self.targets, self.known, values)
        new_lo, new_hi = self._reduce(box, narrowed)
        new_lo[frozen], new_hi[frozen] = lo[frozen], hi[frozen]
        # the mean value contractor pays on small boxes (its pessimism shrinks
        # quadratically with the width): use it there only
        rows = ~(new_lo > new_hi).any(axis=1) & ((new_hi - new_lo) <= self.mv_width).all(axis=1)
        rows &= ~frozen
        if rows.any():
            box2 = iv.IntervalArray._make(new_lo[rows], new_hi[rows])
            narrowed = mean_value_revise(self.model.graph,
                                         self.model.box_leaves(box2, self.inputs),
                                         self.model.params, self.targets, self.known)
            new_lo[rows], new_hi[rows] = self._reduce(box2, narrowed)
        dead = (new_lo > new_hi).any(axis=1)
        new_lo[dead] = np.inf
        new_hi[dead] = -np.inf
        return new_lo, new_hi

    def _maybe_undefined(self, values: list, n_boxes: int) -> np.ndarray:
        """Per box, for the complement of a feasible set: whether f may be undefined
        somewhere on it (from the natural values of its nodes). Such points are outside
        the feasible set, so they belong to the complement, but HC4 drops them (it
        contracts onto where f is defined): cutting them away would call them inside.
        Those boxes are left as they are."""
        if self.complement_of is None:
            return np.zeros(n_boxes, dtype=bool)
        ok = np.broadcast_to(defined_on(self.model.graph, values),
                             (n_boxes, self.targets[0].size))
        return ~ok.all(axis=1)

    def _reduce(self, box, narrowed):
        """Per box: the (relaxed) intersection over the measurements of each parameter (of
        the hulls of each measurement's pieces, where its inputs were split)."""
        cols = [relaxed_hull(_piece_hull(_way_hull(narrowed[p], self.ways), self.pieces),
                             self.q) if p in narrowed
                else box[:, j] for j, p in enumerate(self.model.params)]
        return np.stack([c.lo for c in cols], axis=1), np.stack([c.hi for c in cols], axis=1)


def _piece_hull(x: iv.IntervalArray, pieces: int) -> iv.IntervalArray:
    """(B, N * pieces) narrowed intervals -> (B, N): the hull of each measurement's pieces
    (a measurement holds where one of its pieces does; empty pieces add nothing)."""
    if pieces == 1:
        return x
    b = x.shape[0]
    lo = x.lo.reshape(b, -1, pieces).min(axis=2)
    hi = x.hi.reshape(b, -1, pieces).max(axis=2)
    return iv.IntervalArray._make(lo, hi, False)


def _way_hull(x: iv.IntervalArray, ways: int) -> iv.IntervalArray:
    """(B, ways * N) narrowed intervals, the ways sets one after the other -> (B, N): the
    hull over the ways in which each row fails (a complement's target sets)."""
    if ways == 1:
        return x
    b = x.shape[0]
    lo = x.lo.reshape(b, ways, -1).min(axis=1)
    hi = x.hi.reshape(b, ways, -1).max(axis=1)
    return iv.IntervalArray._make(lo, hi, False)


def _concat(parts: list):
    if isinstance(parts[0], iv.IntervalArray):
        return iv.concatenate(parts)
    return np.concatenate([np.asarray(p) for p in parts])
