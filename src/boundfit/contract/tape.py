"""A model compiled for the C contractor (_tape.c): the whole fixpoint in one call.

The graph becomes a tape of nodes in topological order: parameters, data rows (the N
values of every node that is the same for every box: measured inputs, cos(theta_k),
constants) and the operations of the live nodes (those that depend on a parameter or on
an interval input). :meth:`Tape.contract` then runs, per box, the same sweeps as the numpy
path (HC4-revise, the mean value contractor on small boxes, the relaxed intersection of
the per-measurement results, each box until no width shrinks by ``ratio``) with the same
rounding kernels, without a Python step between operations: it returns the same boxes bit
for bit, except where sin, cos, exp or log of a parameter is involved, where the C
library's functions and numpy's may differ by an ulp and the boxes by a few ulps (both
rigorous). :meth:`Tape.scratch_bytes` is the memory one call takes. :meth:`Tape.lsq_bounds`
and :meth:`Tape.lsq_hessian` are global_lsq's bounds and its Krawczyk step's Hessian over
boxes.

The C contractor covers + - * / neg sqr sqrt abs sin cos exp log in the live part of the
model, with one output or several (a vector model: a measurement row then has one target
per output in every target set, and holds where every output meets its target);
:func:`compile_tape` returns None for anything else (or where the extension is not built,
or BOUNDFIT_PURE_NUMPY=1), and the numpy path runs instead.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .. import interval as iv
from ..expr.evaluate import varying
from ..expr.model import Model
from ..expr.operations import opcodes
from ..interval import rounding as rnd

try:  # built at install where a compiler exists, like interval/_accel.c
    from . import _tape
except ImportError:  # pragma: no cover - exercised only without a compiler
    _tape = None

_PARAM, _DATA = 0, 1
MAX_PARAMS = 64                 # the C contractor's limit (more: the numpy path)
BLOCK = 16384                   # measurements per block in the C contractor (its BLOCK)
GROUP_ELEMS, GROUP_MAX = 512, 64  # a group's elements and boxes, at most (tape_contract.h)
MAX_THREADS = 64                # threads of one call, at most (tape_contract.h)
SLOT_BYTES = 3200               # a box's state in a group (its Slot), at most
_OPCODES = opcodes()            # operation name -> tape.h's enum value (expr/operations.py)


@dataclass(frozen=True)
class Tape:
    """The compiled model: per node an opcode and two arguments (-1: none), a live flag,
    the data rows ((n_data, N) lower and upper bounds) and the output nodes."""

    op: np.ndarray
    arg0: np.ndarray
    arg1: np.ndarray
    live: np.ndarray
    data_lo: np.ndarray
    data_hi: np.ndarray
    n_params: int
    outputs: np.ndarray

    @property
    def n_outputs(self) -> int:
        return self.outputs.size

    @property
    def n_measurements(self) -> int:
        return self.data_lo.shape[1]

    def scratch_bytes(self, n_sets: int, required: int, block: int = BLOCK) -> int:
        """The scratch memory of one thread of a :meth:`contract` call (allocated and
        freed by the call), in bytes, for ``n_sets`` target sets and ``required``
        constraints: the sizes of ``setup`` in _tape.c. Rows hold E elements, the
        measurements of one block of at most ``block``, or a group's boxes x measurements
        (node values, derivatives, gathered rows; the per-constraint results of the
        relaxed intersection, one set per box of a group; the list of empty data rows)."""
        n, n_nodes, n_data = self.n_params, self.op.size, self.data_lo.shape[0]
        n_meas, m = self.n_measurements, self.n_outputs
        group = self.group_size(block)
        n_block = min(n_meas, block)
        e = max(group * n_meas, n_block)
        rows = max(n_nodes, n) * e
        gathered = (n_nodes + n_data + m) * e
        block_rows = (n_data + n_sets * m) * n_block
        grouped = (n_data + n_sets * m + 2 * n) * e
        k_all = n_sets * n_meas
        relaxed = required not in (k_all, 1)
        doubles = (rows * 6 + gathered * 2 + block_rows * 2 + grouped * 2 + rows * n * 2
                   + e * 4 + e * n * 4 + (group * k_all * n * 2 if relaxed else 0))
        return (8 * doubles + 5 * e + group * k_all + 8 * (3 * e + group + 1)
                + n_nodes * n + 4 * n + SLOT_BYTES * group + 4 * (n_data + 1))

    def group_size(self, block: int = BLOCK) -> int:
        """Boxes contracted together in one pass (_tape.c's group_size): where the
        measurements are few, as many as make GROUP_ELEMS elements (at most GROUP_MAX)."""
        n_meas = self.n_measurements
        if n_meas > block or 2 * n_meas > GROUP_ELEMS:
            return 1
        return min(GROUP_MAX, GROUP_ELEMS // n_meas)

    def settled_bytes(self) -> int:
        """Bytes per box of the settled bits that :meth:`contract` reads and updates."""
        return (self.n_measurements + 7) // 8

    def contract(self, lo: np.ndarray, hi: np.ndarray, target_lo: np.ndarray,
                 target_hi: np.ndarray, required: int, complement: bool, sweeps: int,
                 ratio: float, mv_width: np.ndarray, settled: np.ndarray | None = None,
                 threads: int = 1, block: int | None = None,
                 thread_work: float | None = None,
                 pieces: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """Contract the boxes (lo, hi), (B, n) each, against f(t_k, p) in target_{s,k}
        ((T, m, N) bounds: m outputs, row k holds in set s where every output meets its
        target; (T, N) for one output) for at least ``required`` of the T*N constraints
        (``pieces`` > 1: of their groups of ``pieces`` consecutive measurements, the pieces
        of one measurement whose interval inputs were split; a group holds where one of its
        pieces does, so its narrowed box is the hull of theirs). ``complement``:
        the constraints describe the complement of a feasible set, which also holds the
        points where f is undefined: boxes where f may be undefined are left as they are.

        ``settled``: None, or a (B, :meth:`settled_bytes`) uint8 array, updated in place:
        bit k of row b says that measurement k is decided on box b in a way no sub-box can
        change (f(t_k, p) in the target on the whole box; for a complement, every side
        impossible there). Such measurements are skipped; the caller passes a box's bits
        on to its halves. The boxes are the same as without.
        ``threads``: the boxes are shared among up to this many threads, or where there are
        fewer boxes than threads and several blocks, the blocks of each box; a box's result
        depends on that box alone, and on neither the count nor the sharing. At most one
        thread per ``thread_work`` box x measurement x node evaluations is started (None:
        the C default, 200000; less work does not pay for a thread).
        ``block``: measurements per block (the C default bounds the scratch memory; the
        result does not depend on it). Returns new arrays; empty boxes are rows of
        (+inf, -inf)."""
        rnd.check_rounding_mode()
        lo = np.array(lo, dtype=np.float64, order="C")
        hi = np.array(hi, dtype=np.float64, order="C")
        t_lo, t_hi = self._targets(target_lo, target_hi)
        if lo.ndim != 2 or lo.shape != hi.shape or lo.shape[1] != self.n_params:
            raise ValueError(f"the boxes' lo and hi must both be (B, {self.n_params}) arrays, "
                             f"got {lo.shape} and {hi.shape}")
        if np.isnan(lo).any() or np.isnan(hi).any() or np.isnan(t_lo).any() or np.isnan(t_hi).any():
            raise ValueError("the boxes and the targets must not hold NaN")
        if settled is not None and (not isinstance(settled, np.ndarray)
                                    or settled.dtype != np.uint8 or not settled.flags.c_contiguous
                                    or settled.shape != (lo.shape[0], self.settled_bytes())):
            raise ValueError(f"settled must be a C-contiguous uint8 array of shape "
                             f"{(lo.shape[0], self.settled_bytes())}")
        if lo.shape[0]:
            _tape.contract(self.op, self.arg0, self.arg1, self.live, self.outputs,
                           self.data_lo.shape[0],
                           self.data_lo, self.data_hi, self.n_measurements, t_lo, t_hi,
                           t_lo.shape[0], int(required), int(pieces), int(bool(complement)),
                           np.ascontiguousarray(mv_width, dtype=np.float64), self.n_params,
                           lo, hi, int(sweeps), float(ratio), settled, thread_count(threads),
                           BLOCK if block is None else int(block),
                           *(() if thread_work is None else (float(thread_work),)))
        return lo, hi

    def lsq_bounds(self, lo: np.ndarray, hi: np.ndarray, y_lo: np.ndarray,
                   y_hi: np.ndarray, threads: int = 1) -> dict:
        """global_lsq's bounds over the boxes (lo, hi), (B, n) each, for the measurements'
        enclosures [y_lo_k, y_hi_k] (tape_lsq.h): "lb" a lower bound of S over each box
        (inf where some f_k is empty), "ub" an upper bound of S at its centre (inf where not
        proved), "defined", "valid" (the mean value theorem holds for every k), the
        enclosure of dS/dp / (-2) as "g_lo", "g_hi" (B, n), and the centres "mid".
        ``threads``: the boxes are shared among up to this many threads (one per
        THREAD_WORK box x measurement x node evaluations); each box's bounds are its own,
        so they do not depend on the threads."""
        rnd.check_rounding_mode()
        if self.n_outputs != 1:
            raise ValueError("lsq_bounds needs a one-output tape")
        lo = np.ascontiguousarray(lo, dtype=np.float64)
        hi = np.ascontiguousarray(hi, dtype=np.float64)
        n, B = self.n_params, lo.shape[0]
        out = np.empty((B, 4 + 2 * n))
        if B:
            _tape.lsq(self.op, self.arg0, self.arg1, self.live, self.outputs,
                      self.data_lo.shape[0], self.data_lo, self.data_hi, self.n_measurements,
                      np.ones(n), n, lo, hi, np.ascontiguousarray(y_lo, dtype=np.float64),
                      np.ascontiguousarray(y_hi, dtype=np.float64), out,
                      thread_count(threads))
        return {"lb": out[:, 0], "ub": out[:, 1], "defined": out[:, 2] > 0,
                "valid": out[:, 3] > 0, "g_lo": out[:, 4:4 + n], "g_hi": out[:, 4 + n:]}

    def lsq_hessian(self, lo: np.ndarray, hi: np.ndarray, centres: np.ndarray,
                    y_lo: np.ndarray, y_hi: np.ndarray, threads: int = 1) -> dict:
        """global_lsq's Krawczyk quantities over the boxes (lo, hi), (B, n) each, with
        centres ``centres`` (B, n) inside them, for the measurements' enclosures
        [y_lo_k, y_hi_k] (tape_hessian.h): "ok" (B,) where every live node is proved twice
        differentiable on the box, "s_lo", "s_hi" (B,) the enclosure of S(c), "g_lo",
        "g_hi" (B, n) that of g(c) = grad S(c) / 2, and "h_lo", "h_hi" (B, n, n) that of
        H(X) = hess S / 2 over the box (NaN in S(c) and g(c) where f is undefined at c).
        ``threads`` as for :meth:`lsq_bounds`."""
        rnd.check_rounding_mode()
        if self.n_outputs != 1:
            raise ValueError("lsq_hessian needs a one-output tape")
        lo, hi, centres = (np.ascontiguousarray(a, dtype=np.float64) for a in (lo, hi, centres))
        n, B = self.n_params, lo.shape[0]
        if lo.shape != (B, n) or hi.shape != (B, n) or centres.shape != (B, n):
            raise ValueError(f"lo, hi and centres must all be (B, {n}) arrays")
        out = np.empty((B, 3 + 2 * n + 2 * n * n))
        if B:
            _tape.lsq_hessian(self.op, self.arg0, self.arg1, self.live, self.outputs,
                              self.data_lo.shape[0], self.data_lo, self.data_hi,
                              self.n_measurements, np.ones(n), n, lo, hi, centres,
                              np.ascontiguousarray(y_lo, dtype=np.float64),
                              np.ascontiguousarray(y_hi, dtype=np.float64), out,
                              thread_count(threads))
        h = out[:, 3 + 2 * n:].reshape(B, 2, n, n)
        return {"ok": out[:, 0] > 0, "s_lo": out[:, 1], "s_hi": out[:, 2],
                "g_lo": out[:, 3:3 + n], "g_hi": out[:, 3 + n:3 + 2 * n],
                "h_lo": h[:, 0], "h_hi": h[:, 1]}

    def _targets(self, target_lo, target_hi) -> tuple[np.ndarray, np.ndarray]:
        """Targets as (T, m, N) C-contiguous doubles ((T, N) taken as m = 1)."""
        out = []
        for t in (target_lo, target_hi):
            t = np.ascontiguousarray(t, dtype=np.float64)
            if t.ndim == 2 and self.n_outputs == 1:
                t = t.reshape(t.shape[0], 1, t.shape[1])
            if t.ndim != 3 or t.shape[1:] != (self.n_outputs, self.n_measurements):
                raise ValueError(f"the targets must be (T, {self.n_outputs}, "
                                 f"{self.n_measurements}) arrays, got shape {t.shape}")
            out.append(t)
        return out[0], out[1]


@dataclass(frozen=True)
class Side:
    """One side of the separator for :meth:`Tape.pave`: (T, m, N) targets, the constraints
    that must hold (``required``, of groups of ``pieces``), and whether boxes keep settled
    bits for it."""

    target_lo: np.ndarray
    target_hi: np.ndarray
    required: int
    pieces: int = 1
    settled: bool = True


@dataclass
class Paved:
    """What :func:`pave` returns: inner and boundary boxes ((M, n) lo and hi each), the
    steps, the boxes processed and those that could not be halved, the budget that stopped
    the loop (None, "max_boxes" or "max_memory"), the boxes the hull refinement
    separated (0 when it did not run), and where the work budget (``stop``) ended the loop
    (``stopped``), the frontier it left (empty otherwise) with its boxes' settled bits
    (``frontier_bits``: one (F, bytes) uint8 array per side)."""

    inner_lo: np.ndarray
    inner_hi: np.ndarray
    boundary_lo: np.ndarray
    boundary_hi: np.ndarray
    steps: int
    processed: int
    unsplittable: int
    limit: str | None
    hull_separated: int
    frontier_lo: np.ndarray | None = None
    frontier_hi: np.ndarray | None = None
    stopped: bool = False
    frontier_bits: tuple | None = None


def pave(tape: "Tape", box0: np.ndarray, feasible: Side, complement: Side, eps: np.ndarray,
          scale: np.ndarray, mv_width: np.ndarray, sweeps: int, ratio: float, chunk: int,
          budget: tuple[int, int, int, int], threads: int,
          progress: Callable[[int, int, int, int, int], None] | None,
          hull: tuple[np.ndarray, int, int, float, float, int],
          preset: tuple[np.ndarray, np.ndarray] | None = None,
          stop: tuple[int, float] = (0, 0.0), bits: tuple | None = None) -> Paved:
    """The SIVIA loop of paving/sivia.py run in C (tape_pave.h): the same boxes in the same
    order. ``box0``: the initial box ((n, 2)), or a first frontier ((F, n, 2), F >= 0,
    processed in that order, its boxes without settled bits). ``budget``: max_boxes,
    max_memory, bytes_per_box, step_bytes (see sivia._Budget); ``progress(step, inner,
    boundary, frontier, processed)`` after every step. Signals (Ctrl-C) and the progress
    function's exceptions stop it and propagate. ``hull``: (tiny, max_boxes, rounds, floor,
    share, prior) of the hull refinement that follows (as hull_refinement.sharpen_hull, with
    the budget of sivia.hull_budget: the larger of floor and share times the boxes
    processed, ``prior`` before this call and this call's), unless a budget or ``stop``
    ended the loop (rounds 0: none). ``preset``: (inner, boundary) boxes ((M, n,
    2)) the run starts with (with an empty frontier: the hull refinement of boxes paved
    elsewhere). ``stop``: (boxes, seconds), a work budget (0: none): before each step after
    the first, the loop stops once it has processed that many boxes or run that long, and
    hands back its frontier (``Paved.frontier_lo``/``frontier_hi``, ``stopped``).
    ``bits``: None, or the settled bits of the first frontier's boxes as a previous run
    handed them back (``Paved.frontier_bits``): they change no box, only the work."""
    rnd.check_rounding_mode()
    n = tape.n_params
    first = np.asarray(box0, dtype=np.float64).reshape(-1, n, 2)

    def sides(s: Side):
        lo, hi = tape._targets(s.target_lo, s.target_hi)
        return lo, hi, lo.shape[0], int(s.required)

    f_lo, f_hi, f_t, f_req = sides(feasible)
    c_lo, c_hi, c_t, c_req = sides(complement)
    vec = [np.ascontiguousarray(v, dtype=np.float64)
           for v in (first[:, :, 0], first[:, :, 1], eps, scale, mv_width)]
    given = None if preset is None else tuple(
        np.ascontiguousarray(np.asarray(b, dtype=np.float64).reshape(-1, n, 2)[:, :, k])
        for b in preset for k in (0, 1))
    out = _tape.pave(tape.op, tape.arg0, tape.arg1, tape.live, tape.outputs,
                     tape.data_lo.shape[0],
                     tape.data_lo, tape.data_hi, tape.n_measurements, vec[4], n,
                     f_lo, f_hi, f_t, f_req, int(feasible.pieces), int(feasible.settled),
                     c_lo, c_hi, c_t, c_req, int(complement.settled),
                     vec[0], vec[1], vec[2], vec[3], int(sweeps), float(ratio), int(chunk),
                     *(_budget_float(b) for b in budget), thread_count(threads),
                     progress if progress is not None else None,
                     np.ascontiguousarray(hull[0], dtype=np.float64), _budget_float(hull[1]),
                     int(hull[2]), float(hull[3]), float(hull[4]), _budget_float(hull[5]), given,
                     _budget_float(stop[0]), float(stop[1]),
                     *((None, None) if bits is None else
                       (np.ascontiguousarray(b, dtype=np.uint8) for b in bits)))
    boxes = [np.frombuffer(b, dtype=np.float64).reshape(-1, n) for b in out[:4] + out[9:11]]
    frontier_bits = tuple(np.frombuffer(b, dtype=np.uint8).reshape(
        boxes[4].shape[0], tape.settled_bytes() if side.settled else 0)
        for b, side in zip(out[12:14], (feasible, complement)))
    return Paved(*boxes[:4], out[4], out[5], out[6], (None, "max_boxes", "max_memory")[out[7]],
                 out[8], boxes[4], boxes[5], bool(out[11]), frontier_bits)


def _budget_float(value: int) -> float:
    """A budget (boxes, bytes; any size of int) as the C loop's double: beyond 2**62 no
    paving reaches it, and the comparisons come out as with the exact integer."""
    return float(min(int(value), 1 << 62))


def thread_count(threads: int) -> int:
    """The threads a call of the C contractor can use: 1 to MAX_THREADS."""
    return max(1, min(int(threads), MAX_THREADS))


def compile_tape(model: Model, leaves: dict[str, Any], known: dict[int, Any],
                 n: int) -> Tape | None:
    """The tape of a model (one output or several) for the leaves of
    :meth:`Model.box_leaves` (params (B, 1), inputs (1, n)) and the box-independent values
    ``known`` (:func:`~boundfit.expr.evaluate.static_values`); None where the C contractor
    cannot run it (some output depends on no parameter, among other things)."""
    if _tape is None or not rnd.USE_ACCEL or len(model.params) > MAX_PARAMS:
        return None
    graph = model.graph
    out = max(graph.outputs)
    live = varying(graph, leaves)
    if not all(live[k] for k in graph.outputs):
        return None
    op, arg0, arg1, rows_lo, rows_hi = [], [], [], [], []
    for i, node in enumerate(graph.nodes[:out + 1]):
        a = (list(node.args) + [-1, -1])[:2]
        if node.op == "param":
            op.append(_PARAM)
            a = [model.params.index(node.attr), -1]
        elif not live[i] or node.op == "input":
            value = iv.as_interval(known[i] if i in known else
                                   node.attr if node.op == "const" else leaves[node.attr])
            op.append(_DATA)
            a = [len(rows_lo), -1]
            rows_lo.append(np.broadcast_to(value.lo, (1, n)).ravel())
            rows_hi.append(np.broadcast_to(value.hi, (1, n)).ravel())
        elif node.op in _OPCODES:
            op.append(_OPCODES[node.op])
        else:
            return None
        arg0.append(a[0])
        arg1.append(a[1])
    if not rows_lo:
        rows_lo, rows_hi = [np.zeros(n)], [np.zeros(n)]
    return Tape(np.array(op, dtype=np.int32), np.array(arg0, dtype=np.int32),
                np.array(arg1, dtype=np.int32),
                np.array(live[:out + 1], dtype=np.uint8), np.ascontiguousarray(rows_lo),
                np.ascontiguousarray(rows_hi), len(model.params),
                np.array(graph.outputs, dtype=np.int32))

