"""Batched SIVIA with contractors: inner and outer approximations of a feasible set.

S = {p in P0 : f(t_k, p) in [y_k] for all k} (or for all but q of them, with outliers).
A frontier of boxes is processed breadth-first, a chunk of boxes at a time, every step
vectorized over boxes x measurements:

1. contract each box with HC4 sweeps against f(t_k, p) in [y_k]: what is cut away is
   proved outside S;
2. contract what is left against the complement (f_k <= inner_lo_k or f_k >= inner_hi_k
   for more than q of the k): what is cut away now is proved inside S, and is kept as inner
   boxes (the two contractions together form a separator, as in codac's SepInverse);
3. what remains is bisected along its widest dimension (relative to the initial box,
   paving/bisection.py), its halves going to the back of the frontier, until it is no
   wider than eps; then it is halved once more and both halves are contracted to a
   fixpoint, and what is left of them is boundary;
4. the boundary boxes that carry a bound of the outer hull (the interval estimate of each
   parameter) are refined further (a branch and bound on each bound, contracting against
   the constraints only: paving/hull_refinement.py), so that the hull is tight to much
   better than eps.

The contractions run in C over the model compiled to a tape (contract/tape.py) where the
model allows it, else in numpy (contract/hc4.py): one constraint type per back end
(paving/constraints.py, paving/numpy_constraints.py). Both sweep each box until no width
shrinks by ``ratio`` (a box's result does not depend on the other boxes of its chunk) with
the same rounding kernels, so both give the same boxes, bit for bit, and the same paving;
where sin, cos, exp or log of a parameter is involved the C library's functions and
numpy's may differ by an ulp, and then the boxes by a few ulps and the pavings more: both
are guaranteed.

The outer contraction (1) uses the outer targets, rounded outward; the inner test (2) the
inner targets, rounded inward (``inner_targets``, see boundfit.estimate.data), so that what
it proves inside is inside for the exact data. Boxes that can no longer be halved (eps below
the spacing of the doubles) become boundary as they are (status "eps_below_resolution"),
and the paving stops with "budget_exhausted" before its boxes exceed ``max_boxes`` or their
memory ``max_memory`` (see :class:`MemoryModel`).

With q > 0 the N per-measurement contractions are combined by the q-relaxed intersection
(a point must lie in at least N - q of them), as in GOMNE, instead of the intersection.
inner is inside S, inner plus boundary covers S: both are guaranteed.
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from functools import partial
from typing import Any, Callable

import numpy as np

from .. import interval as iv
from ..contract.tape import compile_tape, pave, thread_count
from ..expr.model import Model
# private names here (the tests reach them as sivia._Boxes, sivia._bisect, sivia._Constraints)
from .bisection import Boxes as _Boxes, bisect as _bisect, stack_bounds
from .constraints import Constraints as _Constraints, TapeConstraints
from .hull_refinement import sharpen_hull


@dataclass
class PavingRun:
    """Raw output of :func:`sivia`: boxes as (M, n, 2) float arrays and counters."""

    inner: np.ndarray
    boundary: np.ndarray
    status: str
    steps: int
    boxes_processed: int
    seconds: float
    unsplittable: int = 0           # boxes wider than eps that could not be halved
    limit: str | None = None        # the budget that stopped it: "max_boxes", "max_memory"
    max_memory: int = 0             # the memory limit it ran under, bytes
    bytes_per_box: int = 0          # the memory model's cost of a box
    step_bytes: int = 0             # ... and of one step
    distributed: dict | None = None  # how a run on a cluster went (distributed.paving.Stats)


def _repeat(x: iv.IntervalArray, m: int) -> iv.IntervalArray:
    """Each measurement's target m times over, for its m pieces."""
    if m == 1:
        return x
    return iv.IntervalArray._make(np.repeat(x.lo, m, axis=-1), np.repeat(x.hi, m, axis=-1), False)


def split_inputs(inputs: dict[str, Any], pieces: int) -> tuple[dict[str, Any], int]:
    """The interval inputs cut into pieces, for a tighter paving where inputs are
    uncertain (errors in variables): ∃ t in [t_k] with f(t, p) in F_k holds where it holds
    for one piece of [t_k], and ∀ t in [t_k] where it holds for every piece; each piece
    has its own natural enclosure, far less pessimistic than the whole interval's where t
    occurs several times in f. With d interval inputs, each is cut into
    q = floor(pieces^(1/d)) equal parts and measurement k becomes the q^d combinations, in
    consecutive order (point inputs repeated). The cuts are doubles from lo to hi, the
    pieces [x_i, x_i+1] sharing their ends: together they cover the interval exactly.
    Returns (inputs, pieces per measurement); (inputs, 1) when nothing is cut."""
    names = [k for k, v in inputs.items() if isinstance(v, iv.IntervalArray)]
    q = int(np.floor(pieces ** (1 / len(names)) + 1e-9)) if names and pieces > 1 else 1
    if q <= 1:
        return inputs, 1
    combos = np.indices((q,) * len(names)).reshape(len(names), -1)     # (d, q^d)
    m = combos.shape[1]
    out = {}
    for name, value in inputs.items():
        if name in names:
            lo, hi = _cuts(value, q)
            pick = combos[names.index(name)]
            out[name] = iv.IntervalArray._make(lo[:, pick].ravel(), hi[:, pick].ravel(), False)
        else:
            out[name] = np.repeat(np.asarray(value, dtype=float), m)
    return out, m


def _cuts(x: iv.IntervalArray, q: int) -> tuple[np.ndarray, np.ndarray]:
    """q pieces of each interval of x ((N,)): (lo, hi), (N, q) each, covering it; an
    interval with an infinite end, or empty, is not cut (each piece is all of it)."""
    lo, hi = x.lo.reshape(-1, 1), x.hi.reshape(-1, 1)
    with np.errstate(all="ignore"):
        cut = np.clip(lo + (hi - lo) * (np.arange(q + 1) / q), lo, hi)
    cut[:, 0], cut[:, -1] = lo[:, 0], hi[:, 0]
    p_lo, p_hi = cut[:, :-1].copy(), cut[:, 1:].copy()
    whole = (~(np.isfinite(lo) & np.isfinite(hi)) | (lo > hi)).ravel()
    p_lo[whole], p_hi[whole] = lo[whole], hi[whole]
    return p_lo, p_hi


def _difference(out_lo, out_hi, in_lo, in_hi):
    """The boxes of out minus in (in inside out, both (B, n)), as up to 2n slabs per box;
    where in is empty (+inf rows), the whole of out."""
    empty = (in_lo > in_hi).any(axis=1)
    pieces_lo, pieces_hi = [out_lo[empty]], [out_hi[empty]]
    out_lo, out_hi, in_lo, in_hi = out_lo[~empty], out_hi[~empty], in_lo[~empty], in_hi[~empty]
    cur_lo, cur_hi = out_lo.copy(), out_hi.copy()
    for j in range(out_lo.shape[1]):
        for side in (in_lo[:, j] > cur_lo[:, j], in_hi[:, j] < cur_hi[:, j]):
            pieces_lo.append(cur_lo[side].copy())
            pieces_hi.append(cur_hi[side].copy())
        below, above = in_lo[:, j] > cur_lo[:, j], in_hi[:, j] < cur_hi[:, j]
        pieces_hi[-2][:, j] = in_lo[below, j]
        pieces_lo[-1][:, j] = in_hi[above, j]
        cur_lo[:, j], cur_hi[:, j] = in_lo[:, j], in_hi[:, j]
    return np.concatenate(pieces_lo), np.concatenate(pieces_hi)


def restrict_inner(inner: np.ndarray, boundary: np.ndarray,
                   box_in: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Inner boxes ((M, n, 2)) cut to ``box_in`` ((n, 2), the search box rounded inward):
    the feasible set lies in the exact search box, which a box rounded outward exceeds by
    up to an ulp per side; what sticks out joins the boundary (it may hold no feasible
    point, and the outer side must keep it)."""
    lo, hi = inner[:, :, 0], inner[:, :, 1]
    out = ((lo < box_in[:, 0]) | (hi > box_in[:, 1])).any(axis=1)
    if not out.any():
        return inner, boundary
    o_lo, o_hi = lo[out], hi[out]
    c_lo, c_hi = np.maximum(o_lo, box_in[:, 0]), np.minimum(o_hi, box_in[:, 1])
    empty = (c_lo > c_hi).any(axis=1)          # _difference: all of such a box sticks out
    s_lo, s_hi = _difference(o_lo, o_hi, c_lo, c_hi)
    kept = np.concatenate([inner[~out], stack_bounds(c_lo[~empty], c_hi[~empty])])
    return kept, np.concatenate([boundary, stack_bounds(s_lo, s_hi)])


def _separate(feasible: _Constraints, infeasible: _Constraints, boxes: _Boxes, sweeps: int,
              ratio: float):
    """Contract boxes from both sides: ((inner pieces), undecided boxes), dropping what is
    proved outside."""
    lo, hi = feasible.contract(boxes.lo, boxes.hi, sweeps, ratio)    # what is cut is outside
    alive = ~(lo > hi).any(axis=1)
    lo, hi = lo[alive], hi[alive]
    in_lo, in_hi = infeasible.contract(lo, hi, sweeps, ratio)         # what is cut is inside
    left = ~(in_lo > in_hi).any(axis=1)
    return _difference(lo, hi, in_lo, in_hi), _Boxes(in_lo[left], in_hi[left])


def _outer_only(feasible: _Constraints, lo, hi, sweeps: int, ratio: float):
    """Contract boxes (lo, hi) against the constraints only (no inner test): (no inner
    pieces, the boxes left)."""
    lo, hi = feasible.contract(lo, hi, sweeps, ratio)
    alive = ~(lo > hi).any(axis=1)
    return (lo[:0], hi[:0]), _Boxes(lo[alive], hi[alive])


def sivia(model: Model, inputs: dict[str, Any], targets: list, box0: np.ndarray,
          eps: float | np.ndarray, outliers: int = 0, max_boxes: int = 10**6, sweeps: int = 3,
          ratio: float = 0.1, mv_fraction: float = 0.01,
          callback: Callable[[dict], None] | None = None, *,
          inner_targets: tuple[np.ndarray, np.ndarray], max_memory: int | None = None,
          threads: int | None = None, input_pieces: int = 1, client: Any = None) -> PavingRun:
    """Pave ``box0`` ((n, 2) floats) into inner and boundary boxes of the feasible set.

    ``targets``: one (1, N) IntervalArray per model output, the outer targets (rounded
    outward); ``inner_targets``: (lo, hi), (m, N) floats each (m outputs; (N,) for one),
    the inner targets (rounded inward, lo > hi where empty; see
    :class:`~boundfit.estimate.data.Data`). Outer contractions use the first, the inner
    test the second. For a vector model a measurement row holds where every output meets
    its target, and ``outliers`` counts rows.

    ``eps``: a width, or one width per parameter ((n,) floats): a box is bisected until it
    is no wider than eps in every dimension; then, unless it is no wider than eps / 2 in
    every dimension already, it is halved once more (across its widest dimension relative
    to ``box0``) and both halves are contracted to a fixpoint: what is left is boundary.

    Budgets: when the boxes kept (inner + boundary + frontier) would exceed ``max_boxes``,
    or the memory of the boxes plus that of one more step would exceed ``max_memory`` bytes
    (None or 0: :func:`default_max_memory`; the costs are those of :class:`MemoryModel`),
    the frontier becomes boundary and the status is "budget_exhausted" (the outer
    approximation stays valid). A box wider than eps that cannot be halved any more (no
    double strictly inside its dimensions wider than eps: eps is below the resolution of
    the box's coordinates) becomes boundary as it is, and is counted in ``unsplittable``;
    the status is then "eps_below_resolution" (unless a budget was exhausted), and the
    outer approximation is still guaranteed. ``callback(info)`` is called after every
    chunk with counters (progress reporting). ``sweeps``/``ratio``: HC4 sweeps per step,
    stopping when no width shrinks by ``ratio``; boxes narrower than ``mv_fraction`` of the
    initial box also get the mean value contractor. ``threads``: the C contractor shares
    each chunk among this many threads (None: :func:`default_threads`); the boxes do not
    depend on it, but the memory model charges each thread's scratch (:class:`MemoryModel`),
    so a ``max_memory`` budget can be reached sooner with more threads. ``input_pieces``:
    interval inputs are cut into about this many pieces per measurement
    (:func:`split_inputs`; 1: not cut).

    ``client``: a connected ``dask.distributed.Client`` to run the loop on its cluster
    (boundfit.distributed.paving: the same boxes; a problem that ends within its first
    LOCAL_SECONDS stays in process), or None. A model that does not compile to the tape
    (the numpy path) always runs in process (``PavingRun.distributed`` says so).
    """
    start = time.perf_counter()
    n = box0.shape[0]
    eps = np.broadcast_to(np.asarray(eps, dtype=float), (n,))
    task_threads = None if threads is None else max(1, int(threads))   # a cluster's tasks'
    threads = default_threads() if threads is None else max(1, int(threads))
    inputs, targets, inner_targets, pieces = _in_pieces(inputs, targets, inner_targets,
                                                        input_pieces)
    n_meas = targets[0].shape[-1]
    chunk = int(max(16, min(4096, (1 << 19) // max(n_meas, 1))))
    scale = _scale(box0)
    # the tape compiler as this module names it: patching sivia.compile_tape to return
    # None is how the tests put a paving on the numpy path
    feasible = _Constraints.make(model, inputs, targets, outliers, mv_fraction * scale,
                                 pieces=pieces, compiler=compile_tape)
    infeasible = feasible.complement(*inner_targets)
    budget = _Budget(int(max_boxes), int(max_memory or default_max_memory()),
                     MemoryModel.of(feasible, infeasible, chunk, threads))

    def progress(step: int, n_inner: int, n_boundary: int, pending: int, processed: int):
        if callback is not None:
            callback({"step": step, "inner": n_inner, "boundary": n_boundary,
                      "frontier": pending, "processed": processed,
                      "seconds": time.perf_counter() - start})

    loop_args = (feasible, infeasible, box0, eps, scale, sweeps, ratio, chunk, budget,
                 threads, progress, eps / 2**HULL_DEPTH)
    inner, boundary, steps, processed, unsplittable, limit, extra, stats = _run_loop(
        client, loop_args, task_threads)
    status = "budget_exhausted" if limit else "complete"
    if status == "complete" and unsplittable:
        status = "eps_below_resolution"
    if extra:                           # the hull refinement: reported as one more step
        processed += extra
        steps += 1
        progress(steps, inner.shape[0], boundary.shape[0], 0, processed)
    return PavingRun(inner, boundary, status, steps, processed, time.perf_counter() - start,
                     unsplittable, limit, budget.max_memory, budget.memory.bytes_per_box,
                     budget.memory.step_bytes, stats)


def _in_pieces(inputs: dict, targets: list, inner_targets: tuple,
               input_pieces: int) -> tuple[dict, list, tuple, int]:
    """The problem with its interval inputs cut into pieces (:func:`split_inputs`): the
    inputs, each measurement's outer and inner targets repeated for its pieces, and the
    pieces per measurement."""
    inputs, pieces = split_inputs(inputs, input_pieces)
    targets = [_repeat(t, pieces) for t in targets]
    inner_targets = tuple(np.repeat(np.asarray(b, dtype=float).reshape(len(targets), -1),
                                    pieces, axis=1) for b in inner_targets)
    return inputs, targets, inner_targets, pieces


def _run_loop(client: Any, loop_args: tuple, task_threads: int | None) -> tuple:
    """The loop for these constraints (``loop_args``: :func:`_loop_numpy`'s arguments): on
    the cluster of ``client`` where the model compiles to the tape, else in process, in C
    over the tape or in numpy. Returns the loop's (inner, boundary, steps, processed,
    unsplittable, limit, boxes the hull refinement separated) and how a cluster run went
    (its Stats as a dict; None without a client)."""
    feasible = loop_args[0]
    if feasible.tape is None:
        stats = None if client is None else {"tasks": 0, "in_process": "the model does not "
                                             "compile to the tape"}
        return (*_loop_numpy(*loop_args), stats)
    if client is None:
        return (*_loop_tape(*loop_args), None)
    *run, stats = _loop_cluster(client, *loop_args, task_threads)
    return (*run, stats.as_dict())


def _loop_numpy(feasible: _Constraints, infeasible: _Constraints, box0, eps, scale,
                sweeps: int, ratio: float, chunk: int, budget: "_Budget", threads: int,
                progress: Callable, tiny: np.ndarray):
    """The SIVIA loop (steps 1 to 3 of the module's docstring) in numpy, a chunk of boxes
    at a time, then (unless a budget stopped it) the hull refinement (step 4) to ``tiny``:
    (inner, boundary, steps, processed, unsplittable, limit, boxes the refinement
    separated). One thread (``threads`` is the C loop's)."""
    n = box0.shape[0]
    frontier = [_Boxes(box0[None, :, 0].copy(), box0[None, :, 1].copy())]
    separate = partial(_separate, feasible, infeasible)
    pending = 1
    inner, boundary = [], []
    n_inner = n_boundary = processed = steps = unsplittable = 0
    limit = None
    while pending:
        limit = budget.exceeded(n_inner + n_boundary, pending)
        if limit:
            rest = _take(frontier, pending)
            boundary.append(stack_bounds(rest.lo, rest.hi))
            break
        boxes = _take(frontier, chunk)
        pending -= len(boxes)
        processed += len(boxes)
        steps += 1
        (piece_lo, piece_hi), boxes = separate(boxes, sweeps, ratio)
        inner.append(stack_bounds(piece_lo, piece_hi))
        n_inner += piece_lo.shape[0]
        small = ((boxes.hi - boxes.lo) <= eps).all(axis=1)
        if small.any():      # last chance to shrink: halve once more, contract to a fixpoint
            last = boxes[small]
            wide = ((last.hi - last.lo) > eps / 2).any(axis=1)
            halves, stuck = _bisect(last[wide], scale, 0.0)
            (piece_lo, piece_hi), left = separate(_Boxes.concat([last[~wide], stuck, halves]),
                                                  2 * sweeps, ratio / 10)
            inner.append(stack_bounds(piece_lo, piece_hi))
            boundary.append(stack_bounds(left.lo, left.hi))
            n_inner += piece_lo.shape[0]
            n_boundary += len(left)
        if (~small).any():
            halves, stuck = _bisect(boxes[~small], scale, eps)
            frontier.append(halves)
            pending += len(halves)
            boundary.append(stack_bounds(stuck.lo, stuck.hi))
            n_boundary += len(stuck)
            unsplittable += len(stuck)
        progress(steps, n_inner, n_boundary, pending, processed)
    inner, boundary, extra = _cat(inner, n), _cat(boundary, n), 0
    if not limit and boundary.shape[0]:
        inner, boundary, extra = sharpen_hull(
            partial(_outer_only, feasible, sweeps=sweeps, ratio=ratio),
            inner, boundary, scale, tiny, budget.box_limit(), HULL_ROUNDS,
            hull_budget(processed))
    return inner, boundary, steps, processed, unsplittable, limit, extra


def _loop_tape(feasible: TapeConstraints, infeasible: TapeConstraints, box0, eps, scale,
               sweeps: int, ratio: float, chunk: int, budget: "_Budget", threads: int,
               progress: Callable, tiny: np.ndarray):
    """The same loop and hull refinement in C over the tape (contract/tape_pave.h), the
    same boxes in the same order, and the same result."""
    memory = budget.memory
    run = pave(feasible.tape, box0, feasible.side(), infeasible.side(), eps, scale,
               feasible.mv_width, sweeps, ratio, chunk,
               (budget.max_boxes, budget.max_memory, memory.bytes_per_box, memory.step_bytes),
               threads, progress,
               (tiny, budget.box_limit(), HULL_ROUNDS, HULL_FLOOR, HULL_SHARE, 0))
    return (stack_bounds(run.inner_lo, run.inner_hi),
            stack_bounds(run.boundary_lo, run.boundary_hi), run.steps, run.processed,
            run.unsplittable, run.limit, run.hull_separated)


def _loop_cluster(client, feasible: TapeConstraints, infeasible: TapeConstraints, box0, eps,
                  scale, sweeps: int, ratio: float, chunk: int, budget: "_Budget",
                  threads: int, progress: Callable, tiny: np.ndarray,
                  task_threads: int | None):
    """The tape loop on a Dask cluster (boundfit.distributed.paving): as :func:`_loop_tape`,
    the same boxes (in another order), plus the run's Stats. ``task_threads``: the C
    loop's threads in each task (None: each worker machine's cores shared among the task
    threads of the workers on it)."""
    from ..distributed.paving import PaveJob, distributed_loop
    memory = budget.memory
    job = PaveJob(feasible.tape, feasible.side(), infeasible.side(), eps, scale,
                  feasible.mv_width, sweeps, ratio, chunk, task_threads,
                  (budget.max_memory, memory.bytes_per_box, memory.step_bytes), tiny)
    return distributed_loop(client, job, box0, budget, threads, progress,
                            (HULL_ROUNDS, HULL_FLOOR, HULL_SHARE))


def _scale(box0: np.ndarray) -> np.ndarray:
    """The width of each dimension of the initial box, against which boxes are measured
    when choosing where to bisect (half of it where it exceeds the largest double; 1 for a
    point range)."""
    lo, hi = box0[:, 0], box0[:, 1]
    with np.errstate(over="ignore"):
        width = hi - lo
    width = np.where(np.isfinite(width), width, 0.5 * hi - 0.5 * lo)
    return np.where(hi > lo, width, 1.0)


def default_threads() -> int:
    """The threads of a paving by default: the cores this process may run on."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


MEMORY_FRACTION = 0.5   # the default max_memory: this fraction of the physical memory


def default_max_memory() -> int:
    """The default memory limit of a paving: MEMORY_FRACTION of the machine's memory (the
    physical memory from os.sysconf, or the container's limit where it is lower), or 4 GiB
    where the system does not tell."""
    total = min(_physical_memory(), _cgroup_limit())
    return int(MEMORY_FRACTION * total) if 0 < total < float("inf") else 4 << 30


def _physical_memory() -> float:
    try:
        total = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (AttributeError, ValueError, OSError):
        return float("inf")
    return total if total > 0 else float("inf")


CGROUP_LIMITS = ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes")


def _cgroup_limit() -> float:
    """The memory limit of this process's control group (v2 or v1), inf if none."""
    for path in CGROUP_LIMITS:
        try:
            with open(path) as f:
                text = f.read().strip()
        except OSError:
            continue
        if text.isdigit() and int(text) > 0:
            return float(int(text))
    return float("inf")


@dataclass(frozen=True)
class MemoryModel:
    """What a paving holds in memory, in bytes, for n parameters.

    ``bytes_per_box``: every box kept (inner, boundary) or waiting in the frontier costs
    96 n bytes: 16 n stored (lo and hi as float64) and up to five times that in transient
    copies (the frontier taken a chunk at a time and halved, the result assembled, and
    the hull refined, which copies the boundary boxes a few times over); on the C path
    also its settled bits (:meth:`Tape.settled_bytes` for each side, N / 4 bytes in all)
    and up to five copies of them;
    ``step_bytes``: the most one step adds on top, the boxes it creates (each box of a
    chunk yields at most 4n + 2) plus the working memory of the contractors on one chunk
    (the C contractor's scratch, :meth:`Tape.scratch_bytes`, one per thread, or for the numpy path
    NUMPY_BYTES_PER_ELEMENT * (n + 1) per node of the model and element of the
    (chunk, N) arrays). Measured with tracemalloc in tests/test_feasible.py.
    """

    bytes_per_box: int
    step_bytes: int

    @classmethod
    def of(cls, feasible: "_Constraints", infeasible: "_Constraints", chunk: int,
           threads: int = 1) -> "MemoryModel":
        n = feasible.mv_width.size
        per_box = 96 * n + 6 * (feasible.settled_bytes + infeasible.settled_bytes)
        created = chunk * (4 * n + 2) * per_box
        work = max(_working_bytes(side, chunk, threads) for side in (feasible, infeasible))
        return cls(per_box, created + work)


NUMPY_BYTES_PER_ELEMENT = 24     # per node, element of the (chunk, N) arrays and (n + 1)


def _working_bytes(side: "_Constraints", chunk: int, threads: int = 1) -> int:
    """The working memory of one contraction of a chunk: the C contractor's scratch (one
    per thread), or,
    for the numpy path, NUMPY_BYTES_PER_ELEMENT * (n + 1) per node and element of the
    (chunk, N) arrays (interval values, backward narrowings and the mean value
    contractor's gradients: measured in tests/test_feasible.py)."""
    n = side.mv_width.size
    if isinstance(side, TapeConstraints):
        scratch = side.tape.scratch_bytes(side.sets_lo.shape[0], side.required)
        return scratch * min(thread_count(threads), chunk) + 64 * n * chunk
    n_nodes = len(side.model.graph.nodes)
    n_meas = side.targets[0].size
    return NUMPY_BYTES_PER_ELEMENT * (n + 1) * n_nodes * chunk * n_meas


@dataclass(frozen=True)
class _Budget:
    """The limits of a paving: boxes kept and bytes held."""

    max_boxes: int
    max_memory: int
    memory: MemoryModel

    def exceeded(self, kept: int, pending: int) -> str | None:
        """Which limit one more step could exceed ("max_boxes", "max_memory"), or None."""
        if kept + pending > self.max_boxes:
            return "max_boxes"
        held = (kept + pending) * self.memory.bytes_per_box
        if held + self.memory.step_bytes > self.max_memory:
            return "max_memory"
        return None

    def box_limit(self) -> int:
        """The most boxes the memory limit leaves room for, and at most max_boxes."""
        room = (self.max_memory - self.memory.step_bytes) // self.memory.bytes_per_box
        return int(max(0, min(self.max_boxes, room)))


HULL_DEPTH = 16         # boxes carrying a bound of the hull are refined to eps / 2**HULL_DEPTH
HULL_ROUNDS = 256       # bisection rounds per bound, at most
HULL_SHARE = 1.5        # no round starts once the refinement has separated this many times
HULL_FLOOR = 2048       # the boxes the loop processed, or this many if more (see hull_budget)


def hull_budget(processed: int) -> float:
    """The hull refinement's work budget after a loop that processed ``processed`` boxes:
    no round starts once it has separated HULL_SHARE times as many, or HULL_FLOOR if that
    is more. The refinement then costs at most about 1.5 times as much as the loop, except
    on small pavings, where HULL_FLOOR (256 rounds of a 2-parameter refinement) costs
    little. The C loop computes the same (contract/tape_pave.h, py_pave)."""
    return max(HULL_SHARE * processed, float(HULL_FLOOR))


def _take(frontier: list, k: int) -> _Boxes:
    """The first k boxes of the frontier (a FIFO of :class:`_Boxes` batches)."""
    parts, got = [], 0
    while frontier and got < k:
        need = k - got
        if len(frontier[0]) <= need:
            part = frontier.pop(0)
        else:
            part, frontier[0] = frontier[0][:need], frontier[0][need:]
        parts.append(part)
        got += len(part)
    return _Boxes.concat(parts)


def _cat(parts: list, n: int) -> np.ndarray:
    parts = [p for p in parts if p.shape[0]]
    return np.concatenate(parts) if parts else np.zeros((0, n, 2))
