"""The constraint sets a paving contracts boxes against, one type per back end.

A constraint set is the model with one set of targets: f(t_k, p) in target_k for at least
N - q of the N measurements k (for a vector model, f_j(t_k, p) in target_jk for every
output j: a measurement row holds or fails as a whole, and q counts rows). Its
:meth:`~Constraints.complement` against the inner targets holds the points that violate
more than q of them: what a contraction cuts away from it is proved inside the feasible
set.

:meth:`Constraints.make` puts the constraints on the C contractor, :class:`TapeConstraints`
(below), where the model compiles to the tape (contract/tape.py), and on the numpy
contractor, :class:`~boundfit.paving.numpy_constraints.NumpyConstraints`
(paving/numpy_constraints.py), where it does not. Both contract a box until no width
shrinks by ``ratio``, with the same rounding kernels, so both give the same boxes.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Callable

import numpy as np

from .. import interval as iv
from ..contract.tape import Side, Tape, compile_tape
from ..expr.evaluate import static_values
from ..expr.model import Model


class Constraints(ABC):
    """What both back ends give a paving: :meth:`contract`, :meth:`complement`,
    :attr:`settled_bytes`; ``tape`` (None on the numpy path), ``mv_width`` (boxes no wider
    than this, per parameter, also get the mean value contractor), ``pieces`` (consecutive
    measurements that are the pieces of one, sivia.split_inputs) and ``complement_of``
    (the feasible side, on a complement; None on a feasible side)."""

    tape: Tape | None
    mv_width: np.ndarray
    pieces: int
    complement_of: "Constraints | None"

    @classmethod
    def make(cls, model: Model, inputs: dict, targets: list, q: int, mv_width: np.ndarray,
             compiled: bool = True, pieces: int = 1,
             compiler: Callable[..., Tape | None] = compile_tape) -> "Constraints":
        """The constraints f(t_k, p) in targets (one (1, N) IntervalArray per output) for at
        least N / pieces - q of the measurements: on the C contractor where ``compiler``
        (:func:`~boundfit.contract.tape.compile_tape`) compiles the model to the tape (and
        ``compiled``), else on numpy."""
        leaves, known = static_leaves(model, inputs)
        size = targets[0].size
        tape = compiler(model, leaves, known, size) if compiled else None
        if tape is None:
            from .numpy_constraints import NumpyConstraints
            return NumpyConstraints(model, inputs, targets, q, known, mv_width, pieces)
        return TapeConstraints(tape, np.stack([t.lo.reshape(-1) for t in targets])[None],
                               np.stack([t.hi.reshape(-1) for t in targets])[None],
                               size // pieces - q, mv_width, pieces)

    @abstractmethod
    def contract(self, lo: np.ndarray, hi: np.ndarray, sweeps: int, ratio: float,
                 settled: np.ndarray | None = None,
                 threads: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """HC4 sweeps (and the mean value contractor on the narrow boxes) on a chunk of
        boxes, each until no width shrinks by ``ratio`` or ``sweeps`` are done: narrowed
        (lo, hi), +inf rows where empty. ``settled`` (the C contractor's, updated in place)
        and ``threads``: see :meth:`Tape.contract`; the numpy path ignores both."""

    @abstractmethod
    def complement(self, inner_lo: np.ndarray, inner_hi: np.ndarray) -> "Constraints":
        """The points violating more than q constraints against the inner targets ((m, N)
        bounds, rounded inward, so that a point that violates none of these is consistent
        with the exact data), on the same back end (:func:`failure_sets`)."""

    @property
    @abstractmethod
    def settled_bytes(self) -> int:
        """Bytes per box of the settled bits (:meth:`Tape.contract`); 0 on the numpy path."""


def static_leaves(model: Model, inputs: dict) -> tuple[dict, dict]:
    """The model's leaves on a placeholder box, and the values of its nodes that do not
    depend on the parameters (expr.evaluate.static_values)."""
    leaves = model.box_leaves(iv.IntervalArray(np.zeros((1, len(model.params)))), inputs)
    return leaves, static_values(model.graph, leaves)


def failure_sets(m: int, n: int, inner_lo: np.ndarray,
                 inner_hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The target sets of a complement, (2m, m, n) bounds each: f_jk <= inner_lo_jk or
    f_jk >= inner_hi_jk, set (j, side) bounding output j only (the others entire), are the
    ways in which row k can fail; a row counts once whichever ways (and pieces of its split
    inputs: it fails for some input in its interval where one piece fails) it fails in (its
    narrowed box is the hull of theirs). Where inner_lo_jk > inner_hi_jk (no double is
    provably consistent) every f satisfies one side: every point is in the complement for
    that row. ``inner_lo``, ``inner_hi``: m * n bounds each, of any shape."""
    lo = np.asarray(inner_lo, dtype=float).reshape(-1)
    hi = np.asarray(inner_hi, dtype=float).reshape(-1)
    if lo.shape != (m * n,) or hi.shape != (m * n,):
        raise ValueError(f"the inner targets need {m * n} bounds each, got {lo.size} and "
                         f"{hi.size}")
    lo, hi = lo.reshape(m, n), hi.reshape(m, n)
    entire_lo, entire_hi = np.full((m, n), -np.inf), np.full((m, n), np.inf)
    sets_lo, sets_hi = [], []
    for j in range(m):
        for side_lo, side_hi in ((-np.inf, lo[j]), (hi[j], np.inf)):
            s_lo, s_hi = entire_lo.copy(), entire_hi.copy()
            s_lo[j], s_hi[j] = side_lo, side_hi
            sets_lo.append(s_lo)
            sets_hi.append(s_hi)
    return np.stack(sets_lo), np.stack(sets_hi)


@dataclass
class TapeConstraints(Constraints):
    """The constraints on the C contractor: the tape, T target sets over the N rows
    ((T, m, N) bounds, m outputs: a feasible side has one, a complement the 2m of
    :func:`failure_sets`), and how many rows (of groups of ``pieces``) must meet one of the
    sets (``required``)."""

    tape: Tape
    sets_lo: np.ndarray
    sets_hi: np.ndarray
    required: int
    mv_width: np.ndarray
    pieces: int = 1
    complement_of: Constraints | None = None

    def contract(self, lo, hi, sweeps: int, ratio: float, settled: np.ndarray | None = None,
                 threads: int = 1):
        return self.tape.contract(lo, hi, self.sets_lo, self.sets_hi, self.required,
                                  self.complement_of is not None, sweeps, ratio,
                                  self.mv_width, settled if self.settled_bytes else None,
                                  threads, pieces=self.pieces)

    def complement(self, inner_lo, inner_hi) -> "TapeConstraints":
        """A feasible side requires N - q rows; its complement, more than q failing ones:
        N - required + 1 rows meeting one of the failure sets."""
        m, n = self.sets_lo.shape[1:]
        sets_lo, sets_hi = failure_sets(m, n, inner_lo, inner_hi)
        return TapeConstraints(self.tape, sets_lo, sets_hi,
                               n // self.pieces - self.required + 1, self.mv_width,
                               self.pieces, complement_of=self)

    @property
    def settled_bytes(self) -> int:
        return self.tape.settled_bytes()

    def side(self) -> Side:
        """This side of the separator for the C loop (:func:`~boundfit.contract.tape.pave`)."""
        return Side(self.sets_lo, self.sets_hi, self.required, self.pieces,
                    settled=bool(self.settled_bytes))
