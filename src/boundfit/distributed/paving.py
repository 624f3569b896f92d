"""The SIVIA loop of paving/sivia.py spread over a Dask cluster, with the serial run's boxes.

Parallel branch and bound over independent boxes: a box's inner and boundary boxes depend
on that box alone (its contractions do not look at the other boxes of its chunk, and the
settled bits it inherits change no box), so the paving of a box is the union of the pavings
of the frontier it leaves after any number of steps. The driver

1. paves in process for up to ``local_seconds`` (LOCAL_SECONDS): a problem that finishes
   there is the serial run itself, and no task is sent (below that size the cluster
   cannot pay for its overhead: BENCHMARKS.md, "Distributed paving");
2. otherwise ships what the tasks share once (:class:`PaveJob`: the tape, the targets of
   both sides, eps, the scale, the loop's settings; scattered to every worker, the model
   itself is not needed there), cuts the frontier into tasks of boxes and keeps about
   TASKS_PER_THREAD tasks per worker thread in flight; each task runs the C loop on its
   boxes for up to ``task_seconds`` and hands back its inner and boundary boxes and what
   is left of its frontier, which goes back into the pool to be cut again (one heavy
   corner of the box does not serialize the run);
3. once the frontier is empty, refines the hull in process on the gathered boxes: the
   refinement's choices depend on the set of boxes and not their order
   (tape_pave.h:box_before), so its boxes are the serial run's too.

The budgets keep their meaning: the driver checks max_boxes and max_memory on everything it
holds (kept + frontier) before sending a task, and each task runs under its share of the
room left, so no task can take the run past max_boxes; a task that reaches its share makes
the run "budget_exhausted" (its frontier, and every other, becomes boundary), and then the
boxes may differ from the serial run's, never the guarantee. Counters: ``processed`` and
``unsplittable`` are the serial run's; ``steps`` counts the chunks of every task.

Faults: a task whose worker dies is run again by the scheduler on another worker (Dask
keeps the scattered job on every worker and the driver holds the task's input boxes), and
a task's result is only used once it is complete, so the result does not change.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from . import RunStats
from ..contract.tape import Side, Tape, pave

LOCAL_SECONDS = 0.1         # in-process work before the cluster is used (measured, see above)
TASK_SECONDS = 0.5          # a task's work budget: coarse against Dask's ms per task
TASKS_PER_THREAD = 2        # tasks in flight per worker thread (one runs, one waits)
MIN_TASK_BOXES = 16         # fewer boxes than this per task are not worth a task


@dataclass
class Frontier:
    """Boxes still to pave ((F, n, 2)) with their settled bits, one (F, bytes) uint8 array
    per side of the separator (contract/tape.py:Tape.contract): a box's bits change none of
    its boxes, only the work, so they travel with it from task to task."""

    boxes: np.ndarray
    bits: tuple

    def __len__(self) -> int:
        return self.boxes.shape[0]

    @classmethod
    def of(cls, run) -> "Frontier":
        """The frontier a C loop handed back (contract/tape.py:Paved)."""
        return cls(_stack(run.frontier_lo, run.frontier_hi), run.frontier_bits)

    @classmethod
    def fresh(cls, boxes: np.ndarray, job: "PaveJob") -> "Frontier":
        """Boxes without settled bits."""
        return cls(boxes, tuple(np.zeros((boxes.shape[0], job.settled_bytes(side)), np.uint8)
                                for side in (job.feasible, job.complement)))

    def split(self, k: int) -> tuple["Frontier", "Frontier"]:
        """(the first k boxes, the others)."""
        return (Frontier(self.boxes[:k], tuple(b[:k] for b in self.bits)),
                Frontier(self.boxes[k:], tuple(b[k:] for b in self.bits)))

    @staticmethod
    def concat(parts: list["Frontier"]) -> "Frontier":
        return Frontier(np.concatenate([p.boxes for p in parts]),
                        tuple(np.concatenate([p.bits[s] for p in parts]) for s in (0, 1)))

    @property
    def nbytes(self) -> int:
        return self.boxes.nbytes + sum(b.nbytes for b in self.bits)


@dataclass(frozen=True)
class PaveJob:
    """What every task of one paving shares (scattered once): the tape and both sides of
    the separator, eps, the bisection's scale, the mean value width, the sweeps, ratio and
    chunk of the loop, its threads (None: the worker's cores over its task threads), the
    memory model (max_memory, bytes_per_box, step_bytes) and the hull's tiny widths."""

    tape: Tape
    feasible: Side
    complement: Side
    eps: np.ndarray
    scale: np.ndarray
    mv_width: np.ndarray
    sweeps: int
    ratio: float
    chunk: int
    threads: int | None
    memory: tuple[int, int, int]
    tiny: np.ndarray

    def settled_bytes(self, side: Side) -> int:
        return self.tape.settled_bytes() if side.settled else 0

    def run(self, frontier: Frontier, max_boxes: int, seconds: float, threads: int,
            hull: tuple[int, int, float, float, int] = (0, 0, 0.0, 0.0, 0), preset=None,
            progress=None, stop_boxes: int = 0):
        """The C loop (contract/tape.py:pave) on ``frontier`` under max_boxes and the
        memory model, stopping after ``seconds`` or ``stop_boxes`` boxes processed (0: not
        before the end); ``hull``: (max_boxes, rounds, floor, share, prior) of the
        refinement (rounds 0: none; see contract/tape.py:pave)."""
        max_memory, bytes_per_box, step_bytes = self.memory
        budget = (max_boxes, max_memory, bytes_per_box, step_bytes)
        return pave(self.tape, frontier.boxes, self.feasible, self.complement, self.eps,
                    self.scale, self.mv_width, self.sweeps, self.ratio, self.chunk, budget,
                    threads, progress, (self.tiny, *hull), preset,
                    (stop_boxes, seconds), frontier.bits)


@dataclass
class TaskResult:
    """What a task hands back: its inner and boundary boxes ((M, n, 2)) and its frontier,
    the boxes it processed, its steps, the boxes it could not halve, and the budget that
    stopped it (None, "max_boxes", "max_memory")."""

    inner: np.ndarray
    boundary: np.ndarray
    frontier: Frontier
    processed: int
    steps: int
    unsplittable: int
    limit: str | None
    seconds: float
    cpu_seconds: float = 0.0


def pave_task(job: PaveJob, frontier: Frontier, max_boxes: int, seconds: float,
              host_threads: dict) -> TaskResult:
    """One task, on a worker: pave ``frontier`` for up to ``seconds``; ``host_threads``:
    the task threads of all workers per host (for :func:`_worker_threads`)."""
    start, cpu = time.perf_counter(), time.process_time()
    run = job.run(frontier, max_boxes, seconds, job.threads or _worker_threads(host_threads))
    return TaskResult(_stack(run.inner_lo, run.inner_hi), _stack(run.boundary_lo, run.boundary_hi),
                      Frontier.of(run), run.processed, run.steps,
                      run.unsplittable, run.limit, time.perf_counter() - start,
                      time.process_time() - cpu)


def _worker_threads(host_threads: dict) -> int:
    """The C loop's threads in a task: the worker machine's cores shared among the task
    threads of the workers on that machine (a LocalCluster's workers share one)."""
    from distributed import get_worker
    from ..paving.sivia import default_threads
    worker = get_worker()
    sharing = host_threads.get(_host(worker.address), worker.state.nthreads)
    return max(1, default_threads() // max(1, sharing))


def host_threads(client) -> dict:
    """The task threads of the cluster's workers, summed per host."""
    out: dict = {}
    for address, w in client.scheduler_info(n_workers=-1).get("workers", {}).items():
        host = _host(address)
        out[host] = out.get(host, 0) + int(w.get("nthreads", 1))
    return out


def _host(address: str) -> str:
    """The host of a worker address such as tcp://10.0.0.1:40123."""
    return address.split("://")[-1].rsplit(":", 1)[0]


@dataclass
class Stats(RunStats):
    """How a distributed paving ran (:class:`RunStats`), the job's pickled bytes and the
    seconds of the hull refinement in the driver after the tasks."""

    job_bytes: int = 0
    hull_seconds: float = 0.0


def distributed_loop(client, job: PaveJob, box0: np.ndarray, budget, threads: int,
                     progress: Callable, hull: tuple[int, float, float]):
    """sivia's loop (as sivia._loop_tape: (inner, boundary, steps, processed, unsplittable,
    limit, boxes the hull refinement separated), plus :class:`Stats`) on the cluster of
    ``client``; ``budget``: sivia._Budget; ``hull``: the hull refinement's rounds, floor and
    share (sivia.hull_budget). The work budgets are the module's LOCAL_SECONDS and
    TASK_SECONDS at the time of the call."""
    local_seconds, task_seconds = LOCAL_SECONDS, TASK_SECONDS
    stats = Stats()
    start = time.perf_counter()
    first = job.run(Frontier.fresh(box0[None], job), budget.max_boxes, local_seconds, threads,
                    (budget.box_limit(), *hull, 0), progress=progress)
    stats.local_seconds = time.perf_counter() - start
    if not first.stopped:                         # the serial run, whole
        return (_stack(first.inner_lo, first.inner_hi),
                _stack(first.boundary_lo, first.boundary_hi), first.steps, first.processed,
                first.unsplittable, first.limit, first.hull_separated, stats)
    driver = _Driver(client, job, budget, progress, stats, task_seconds)
    frontier = driver.take(first)
    frontier = driver.grow(frontier, threads)
    stats.local_seconds = time.perf_counter() - start
    if len(frontier):
        driver.run(frontier)
    inner, boundary = driver.boxes()
    separated = 0
    if not driver.limit and boundary.shape[0]:
        t = time.perf_counter()
        run = job.run(Frontier.fresh(np.zeros((0,) + box0.shape), job), budget.max_boxes, 0.0,
                      threads, (budget.box_limit(), *hull, driver.processed),
                      preset=(inner, boundary))
        inner = _stack(run.inner_lo, run.inner_hi)
        boundary = _stack(run.boundary_lo, run.boundary_hi)
        separated = run.hull_separated
        stats.hull_seconds = time.perf_counter() - t
    return (inner, boundary, driver.steps, driver.processed, driver.unsplittable, driver.limit,
            separated, stats)


class _Driver:
    """The frontier pool and the tasks in flight of one distributed paving."""

    def __init__(self, client, job: PaveJob, budget, progress: Callable, stats: Stats,
                 task_seconds: float):
        self.client, self.budget, self.progress, self.stats = client, budget, progress, stats
        self.task_seconds = task_seconds
        self.inner: list = []
        self.boundary: list = []
        self.kept = self.steps = self.processed = self.unsplittable = 0
        self.limit: str | None = None
        self.job = job
        self.job_future = None

    def add(self, steps: int, processed: int, unsplittable: int, inner, boundary):
        self.steps += steps
        self.processed += processed
        self.unsplittable += unsplittable
        self.inner.append(inner)
        self.boundary.append(boundary)
        self.kept += inner.shape[0] + boundary.shape[0]

    def take(self, run) -> Frontier:
        """Keep an in-process run's boxes; its frontier."""
        self.add(run.steps, run.processed, run.unsplittable, _stack(run.inner_lo, run.inner_hi),
                 _stack(run.boundary_lo, run.boundary_hi))
        if run.limit:
            self.limit = run.limit
        return Frontier.of(run)

    def grow(self, frontier: Frontier, threads: int) -> Frontier:
        """Pave in process, a frontier's worth of boxes at a time (breadth first), until
        the frontier can give every task slot MIN_TASK_BOXES boxes (or is done, or a
        budget stopped it): a first frontier of a few boxes would make one task do all."""
        from ..distributed import worker_count
        want = MIN_TASK_BOXES * TASKS_PER_THREAD * worker_count(self.client)
        while 0 < len(frontier) < want and not self.limit:
            self.limit = self.budget.exceeded(self.kept, len(frontier))
            if self.limit:
                break
            room = self.budget.max_boxes - self.kept
            run = self.job.run(frontier, room, 0.0, threads, stop_boxes=len(frontier))
            frontier = self.take(run)
            self.progress(self.steps, sum(b.shape[0] for b in self.inner),
                          sum(b.shape[0] for b in self.boundary), len(frontier),
                          self.processed)
        if self.limit and len(frontier):
            self.boundary.append(frontier.boxes)
            self.kept += len(frontier)
            frontier = frontier.split(0)[0]
        return frontier

    def boxes(self):
        n = self.job.eps.size
        return _cat(self.inner, n), _cat(self.boundary, n)

    def run(self, frontier: Frontier):
        """Pave the frontier on the cluster until it is empty or a budget is reached."""
        from ..distributed import scatter_everywhere, worker_count
        self.job_future = scatter_everywhere(self.client, self.job)
        self.stats.job_bytes = _pickled_size(self.job)
        pool = [frontier]
        pending = len(frontier)           # boxes in the pool and in flight
        flight: dict = {}                 # future -> (its boxes, its max_boxes)
        slots = TASKS_PER_THREAD * worker_count(self.client)
        hosts = host_threads(self.client)
        while pool or flight:
            while pool and len(flight) < slots and not self.limit:
                self.limit = self.budget.exceeded(self.kept, pending)
                if self.limit:
                    break
                boxes = _take(pool, self._share(pool, slots - len(flight)))
                room = (self.budget.max_boxes - self.kept - pending) // slots
                task = (boxes, len(boxes) + room)
                flight[self._submit(*task, hosts)] = task
            if self.limit:                  # the frontier becomes boundary
                self.boundary.extend(p.boxes for p in pool)
                self.kept += sum(len(p) for p in pool)
                pending -= sum(len(p) for p in pool)
                pool = []
            if not flight:
                break
            lost: list[tuple[Frontier, int]] = []
            for future in _finished(flight):
                task = flight.pop(future)
                boxes = task[0]
                result = self._result(future)
                if result is None:
                    lost.append(task)
                    continue
                pending += len(result.frontier) - len(boxes)
                self._take_result(result)
                if len(result.frontier):
                    if self.limit:
                        self.boundary.append(result.frontier.boxes)
                        self.kept += len(result.frontier)
                        pending -= len(result.frontier)
                    else:
                        pool.append(result.frontier)
            if lost:                        # the job was lost with its workers: again
                self.job_future = scatter_everywhere(self.client, self.job)
                for task in lost:
                    flight[self._submit(*task, hosts)] = task
            self.progress(self.steps, sum(b.shape[0] for b in self.inner),
                          sum(b.shape[0] for b in self.boundary), pending, self.processed)

    def _submit(self, boxes: Frontier, max_boxes: int, hosts: dict):
        self.stats.tasks += 1
        self.stats.box_bytes_out += boxes.nbytes
        return self.client.submit(pave_task, self.job_future, boxes, max_boxes,
                                  self.task_seconds, hosts, pure=False)

    @staticmethod
    def _result(future) -> TaskResult | None:
        """A finished task's result, or None where it was cancelled because the scattered
        job was lost (every worker holding it died)."""
        from concurrent.futures import CancelledError
        try:
            return future.result()
        except CancelledError:
            return None
        finally:
            future.release()

    def _take_result(self, result: TaskResult):
        self.add(result.steps, result.processed, result.unsplittable, result.inner,
                 result.boundary)
        self.stats.box_bytes_back += (result.inner.nbytes + result.boundary.nbytes
                                      + result.frontier.nbytes)
        self.stats.task_seconds += result.seconds
        self.stats.task_cpu_seconds += result.cpu_seconds
        if result.limit and not self.limit:
            self.limit = result.limit

    @staticmethod
    def _share(pool: list, free: int) -> int:
        """Boxes for the next task: the pool shared evenly among the free slots (at least
        MIN_TASK_BOXES, where there are that many)."""
        size = sum(len(p) for p in pool)
        return max(MIN_TASK_BOXES, math.ceil(size / max(1, free)))


def _finished(flight: dict) -> list:
    """The futures of ``flight`` that are done (waiting for one at least), cancelled
    ones included (distributed.wait raises for those)."""
    from concurrent.futures import CancelledError
    from distributed import wait
    try:
        done, _ = wait(list(flight), return_when="FIRST_COMPLETED")
    except CancelledError:
        done = [f for f in flight if f.done()]
    return list(done)


def _take(pool: list, k: int) -> Frontier:
    """The first k boxes of the pool (a list of Frontiers), removed from it."""
    parts, got = [], 0
    while pool and got < k:
        part = pool[0]
        if len(part) <= k - got:
            pool.pop(0)
        else:
            part, pool[0] = part.split(k - got)
        parts.append(part)
        got += len(part)
    return Frontier.concat(parts)


def _stack(lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.stack([lo, hi], axis=-1)


def _cat(parts: list, n: int) -> np.ndarray:
    parts = [p for p in parts if p.shape[0]]
    return np.concatenate(parts) if parts else np.zeros((0, n, 2))


def _pickled_size(obj: Any) -> int:
    """Bytes of ``obj`` as Dask ships it (cloudpickle: a model's function by value where
    it cannot be imported by name)."""
    import cloudpickle  # type: ignore[import-untyped]
    return len(cloudpickle.dumps(obj))
