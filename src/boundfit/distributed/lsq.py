"""global_lsq's branch and bound spread over a Dask cluster.

The driver holds the live boxes (a pool ordered by lower bound), the finished ones and the
best upper bound U. It first searches in process for LOCAL_SECONDS (a search that ends by
then is the serial one, and no task is sent); then it ships the search's fixed parts once
(estimate/global_lsq.py:_Setup: the objective with its tape and data, the box, the
tolerances; scattered to every worker) and keeps about TASKS_PER_THREAD tasks per worker
thread in flight, each given the pool's boxes of smallest lower bound (the pool shared
evenly among the free slots, at least MIN_TASK_BOXES and at most a batch each), the U
found so far (so that every worker prunes with it), the LM end points so far, a share
of the box and LM budgets (the shares of the tasks in flight are reserved: the run keeps
to max_boxes and max_local), and the smallest lower bound of the boxes held elsewhere. A
task searches its boxes best first for TASK_SECONDS (or until the enclosure is within the
tolerances) and hands back its live and finished boxes, its U and point, its LM end points
and counters;
the driver merges them, prunes the pool with the new U, and stops as the serial search
does: tolerances met (over every box, those in flight included), budget spent, callback.

Every box dropped anywhere is proven free of global minimisers against a U that is an
upper bound of the minimum, whatever its age, so the guarantee is the serial one; which
boxes are left, and the counters, depend on when each task finished. A task whose worker
dies is run again by the scheduler (the driver holds its input boxes); on stopping, the
input boxes of the tasks still in flight are returned to the live boxes.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from . import RunStats

LOCAL_SECONDS = 0.25        # in-process search before the cluster is used
TASK_SECONDS = 0.5          # a task's work budget
TASKS_PER_THREAD = 2        # tasks in flight per worker thread
MIN_TASK_BOXES = 64         # boxes per task, at least (where the pool has them)


@dataclass
class Stats(RunStats):
    """How a distributed search ran (:class:`RunStats`), and the setup's pickled bytes."""

    setup_bytes: int = 0


def lsq_task(cfg, f, best_ub: float, best_x, local_ends: list, max_local: int,
             max_boxes: int, seconds: float, others_low: float, threads: int | None,
             host_threads: dict) -> dict:
    """One task, on a worker: search the live boxes ``f`` = (lo, hi, lb) for up to
    ``seconds`` (global_lsq._Search.run), pruning with ``best_ub``, the C calls over
    ``threads`` threads (None: the worker machine's cores shared among the task threads
    of its workers, ``host_threads`` per host)."""
    from ..estimate.global_lsq import _no_boxes, _Search
    from .paving import _worker_threads
    start, cpu = time.perf_counter(), time.process_time()
    cfg.obj.threads = threads or _worker_threads(host_threads)   # the same in every task here
    search = _Search(cfg, f, _no_boxes(cfg.lo0.size), best_ub, best_x, local_ends, max_local)
    search.run(max_boxes, None, seconds, others_low)
    return {"f": search.f, "d": search.d, "best_ub": search.best_ub, "best_x": search.best_x,
            "ends": search.local_ends[len(local_ends):], "n_boxes": search.n_boxes,
            "n_iter": search.n_iter, "n_loc": search.n_loc,
            "seconds": time.perf_counter() - start, "cpu_seconds": time.process_time() - cpu}


def distributed_search(client, search, max_boxes: int, callback,
                       task_threads: int | None = None) -> tuple[str, dict]:
    """Run ``search`` (global_lsq._Search, holding the initial box) on the cluster of
    ``client``, each task's C calls over ``task_threads`` threads (None: see
    :func:`lsq_task`): (status, Stats as a dict); the search holds the boxes left, its best
    bound and point, and the counters, as after global_lsq's serial loop."""
    stats = Stats()
    t = time.perf_counter()
    status = search.run(max_boxes, callback, LOCAL_SECONDS)
    stats.local_seconds = time.perf_counter() - t
    if status != "paused":
        return status, stats.as_dict()
    status = _Driver(client, search, max_boxes, callback, stats, task_threads).run()
    return status, stats.as_dict()


class _Driver:
    """The pool (``search.f``) and the tasks in flight of one distributed search."""

    def __init__(self, client, search, max_boxes: int, callback, stats: Stats,
                 task_threads: int | None):
        from .paving import host_threads
        self.client, self.search, self.max_boxes = client, search, max_boxes
        self.callback, self.stats = callback, stats
        self.task_threads, self.host_threads = task_threads, host_threads(client)
        self.flight: dict = {}          # future -> (boxes, their lowest bound, budget, LM runs)

    def run(self) -> str:
        from ..distributed import scatter_everywhere, worker_count
        from .paving import _finished, _pickled_size
        s = self.search
        cfg = scatter_everywhere(self.client, s.cfg)
        self.stats.setup_bytes = _pickled_size(s.cfg)
        slots = TASKS_PER_THREAD * worker_count(self.client)
        status = None
        while status is None:
            while s.f[0].shape[0] and len(self.flight) < slots and self._submit(cfg, slots):
                pass
            if not self.flight:
                status = "budget_exhausted" if s.f[0].shape[0] else "complete"
                break
            merged = [self._merge(future) for future in _finished(self.flight)]
            if not all(merged):             # the setup was lost with its workers: again
                cfg = scatter_everywhere(self.client, s.cfg)
            if self.callback is not None and self.callback(s.state()):
                status = "stopped"
            elif s.converged(self._low()):
                status = "complete"
        self._recall()
        return status

    def _submit(self, cfg, slots: int) -> bool:
        """Send the pool's boxes of smallest lower bound as a task (the pool shared evenly
        among the free slots, at most a batch each); False where the box budget has no
        room left."""
        s = self.search
        reserved = sum(task[2] for task in self.flight.values())
        room = self.max_boxes - s.n_boxes - reserved
        if room <= 0:
            return False
        free = slots - len(self.flight)
        lo, hi, lb = s.f
        k = min(s.cfg.batch, max(MIN_TASK_BOXES, math.ceil(lb.size / free)))   # best first
        order = np.argsort(lb, kind="stable")
        take, rest = order[:k], order[k:]
        boxes = (lo[take], hi[take], lb[take])
        s.f = (lo[rest], hi[rest], lb[rest])
        budget = max(1, room // free)
        lm = max(0, s.max_local - s.n_loc - sum(task[3] for task in self.flight.values())) // free
        future = self.client.submit(
            lsq_task, cfg, boxes, s.best_ub, s.best_x, s.local_ends, lm, budget,
            TASK_SECONDS, self._low(), self.task_threads, self.host_threads, pure=False)
        self.flight[future] = (boxes, float(boxes[2].min(initial=np.inf)), budget, lm)
        self.stats.tasks += 1
        self.stats.box_bytes_out += sum(a.nbytes for a in boxes)
        return True

    def _merge(self, future) -> bool:
        """Take a finished task's boxes and bounds; False where it was cancelled because
        the scattered setup was lost (its boxes go back to the pool)."""
        from concurrent.futures import CancelledError
        s = self.search
        boxes = self.flight.pop(future)[0]
        try:
            out = future.result()
        except CancelledError:
            s.f = tuple(np.concatenate([a, b]) for a, b in zip(s.f, boxes))
            return False
        finally:
            future.release()
        s.f = tuple(np.concatenate([a, b]) for a, b in zip(s.f, out["f"]))
        s.d = tuple(np.concatenate([a, b]) for a, b in zip(s.d, out["d"]))
        if out["best_x"] is not None:
            s.offer(out["best_x"], out["best_ub"])
        s.local_ends.extend(out["ends"])
        s.n_boxes += out["n_boxes"]
        s.n_iter += out["n_iter"]
        s.n_loc += out["n_loc"]
        s.prune()
        self.stats.box_bytes_back += sum(a.nbytes for a in out["f"] + out["d"])
        self.stats.task_seconds += out["seconds"]
        self.stats.task_cpu_seconds += out["cpu_seconds"]
        return True

    def _low(self) -> float:
        """The smallest lower bound of every box: held here or in flight."""
        flying = min((task[1] for task in self.flight.values()), default=math.inf)
        return min(self.search.low(), flying)

    def _recall(self):
        """Cancel the tasks in flight and take their input boxes back as live boxes."""
        s = self.search
        for future, (boxes, *_) in list(self.flight.items()):
            future.cancel()
            s.f = tuple(np.concatenate([a, b]) for a, b in zip(s.f, boxes))
        self.flight.clear()
        s.prune()
