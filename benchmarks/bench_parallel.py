"""feasible_set and global_lsq on a Dask LocalCluster against the in-process run (issue 15).

Problems (``--only`` picks some):

* ``decay2``:  a * exp(-b t), 8 data, eps 1e-3: a small paving (well under 0.1 s), which
  must stay in process (no task) and lose at most 5 % to the cluster's bookkeeping;
* ``slider4``: the 4-parameter slider-crank calibration (benchmarks/bench_global.py:slider4,
  N = 30), feasible_set at eps = rel(1e-4);
* ``arm3``:    the 6-parameter 3R arm (planar_arm(3, offsets=True), benchmarks/bench_vector.py's
  data, N = 20), eps 3e-3;
* ``lsq4``:    global_lsq on the slider-crank calibration (N = 60).

(The sizes keep each serial run above the issue's 2 s: eps rel(1.2e-4), 3.5e-3 and N = 30
were, until the tape's backward sweep and the Krawczyk step got faster.)

Each is run in process with one thread (``threads=1``), and on a LocalCluster of 1 and of 2
worker processes with one thread each (one C thread per task), in ``--rounds`` interleaved
rounds: min and median wall time; the speed-up is serial / cluster on the medians. Every
cluster paving is checked against the serial one (the same boxes after sorting). The
per-task overhead is the round trip of an empty task and of a one-box paving task (the
job already scattered), median of 50. The scaling model of the last table predicts the
time on W workers from the 2-worker run's measured parts (see BENCHMARKS.md):

    T(W) = T_local + T_hull + (C_tasks + n_tasks * overhead) / W

with T_local the in-process start, T_hull the hull refinement in the driver, C_tasks the CPU
seconds spent inside tasks (summed: on a loaded machine their wall time is longer) and
n_tasks the tasks sent; the speed-up it predicts is the serial run's median CPU seconds
over T(W) (on a loaded machine wall times are inflated, CPU seconds much less).

The threshold table (``--threshold``) runs the decay problem at finer and finer eps in
process and on 2 workers with the in-process start cut to nothing (every run distributed):
where the cluster starts to pay is what LOCAL_SECONDS (boundfit/distributed/paving.py)
should be.

    .venv/bin/python benchmarks/bench_parallel.py [--rounds 3] [--only slider4,arm3]
        [--markdown]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
if HERE not in sys.path:
    sys.path.insert(0, HERE)

from benchlib import fmt_mm, fmt_ratio, fmt_t, machine, print_table  # noqa: E402
from boundfit import Data, exp, feasible_set, model, rel  # noqa: E402
from boundfit.estimate.global_lsq import global_lsq  # noqa: E402

WORKERS = (1, 2)
SPEEDUP_TARGET = 1.7        # issue 15: on 2 workers, problems over 2 s serial
SMALL_LOSS = 0.05           # issue 15: at most 5 % slower under 0.1 s
PREDICT_WORKERS = (2, 4, 8, 16, 32)


@model(inputs=["t"], params=["a", "b"])
def decay(t, a, b):
    return a * exp(-b * t)


def decay2():
    rng = np.random.default_rng(0)
    t = np.linspace(0, 3, 8)
    data = Data({"t": t}, y=2 * np.exp(-0.7 * t) + rng.uniform(-0.04, 0.04, 8), error=0.05)
    return "paving", decay, data, {"a": (0, 5), "b": (0, 3)}, 1e-3


def slider4():
    from bench_global import slider4 as make
    _, m, data, box = make(30)
    return "paving", m, data, box, rel(1e-4)


def arm3():
    from bench_vector import BY_NAME, Case
    case = Case.of(BY_NAME["3R"], 20, 3e-3)
    return "paving", case.model, case.data, case.arm.box(), 3e-3


def lsq4():
    from bench_global import slider4 as make
    _, m, data, box = make(60)
    return "lsq", m, data, box, None


PROBLEMS = {"decay2": ("a exp(-b t), 2 params, N=8, eps 1e-3", decay2),
            "slider4": ("slider crank, 4 params, N=30, eps rel(1e-4)", slider4),
            "arm3": ("3R arm, 6 params, N=20, eps 3e-3", arm3),
            "lsq4": ("global_lsq slider crank, 4 params, N=60", lsq4)}


def solve(problem, client, cpu: list | None = None):
    """(wall seconds, result); the process's CPU seconds appended to ``cpu``."""
    kind, m, data, box, eps = problem
    t0, c0 = time.perf_counter(), time.process_time()
    if kind == "paving":
        res = feasible_set(m, data, box, eps=eps, threads=1, max_boxes=10**8, client=client)
    else:
        res = global_lsq(m, data, box, threads=1, client=client)
    if cpu is not None:
        cpu.append(time.process_time() - c0)
    return time.perf_counter() - t0, res


def canonical(boxes) -> np.ndarray:
    boxes = np.asarray(boxes, dtype=float)
    flat = boxes.reshape(boxes.shape[0], int(np.prod(boxes.shape[1:])))
    return flat[np.lexsort(flat.T[::-1])]


def same_result(kind, a, b) -> bool:
    if kind == "paving":
        return (a.status == b.status and all(
            np.array_equal(canonical(getattr(a, k)), canonical(getattr(b, k)))
            for k in ("inner", "boundary")))
    return (a.status == b.status and float(a.minimum.lo) <= float(b.minimum.hi)
            and float(b.minimum.lo) <= float(a.minimum.hi))


def stats_of(kind, res) -> dict:
    return (res.meta.get("distributed") if kind == "paving" else res.distributed) or {}


def task_overhead(client, problem) -> tuple[float, float]:
    """Median round trips (s) of an empty task and of a one-box paving task (the job of
    ``problem``, caught on its way to the cluster, scattered once)."""
    import boundfit.distributed.paving as dp
    empty = []
    for _ in range(50):
        t0 = time.perf_counter()
        client.submit(int, 0, pure=False).result()
        empty.append(time.perf_counter() - t0)
    seen = {}

    def catch(client_, job, box0, *rest):
        seen.update(job=job, box0=box0)
        raise StopIteration

    original, dp.distributed_loop = dp.distributed_loop, catch
    try:
        solve(problem, client)
    except StopIteration:
        pass
    finally:
        dp.distributed_loop = original
    future = client.scatter(seen["job"], broadcast=True)
    hosts = dp.host_threads(client)
    one = []
    for _ in range(50):
        t0 = time.perf_counter()
        client.submit(dp.pave_task, future, dp.Frontier.fresh(seen["box0"][None], seen["job"]),
                      10, 0.0, hosts, pure=False).result()
        one.append(time.perf_counter() - t0)
    return statistics.median(empty), statistics.median(one)


THRESHOLD_EPS = (1e-3, 3e-4, 1e-4, 5e-5, 2e-5, 1e-5)


def threshold(rounds: int, markdown: bool) -> None:
    """In process against 2 workers, every run distributed, at growing sizes."""
    from distributed import Client, LocalCluster
    import boundfit.distributed.paving as dp
    _, m, data, box, _ = decay2()
    print(f"machine: {machine()}; started {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}")
    rows = []
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=":0") as lc, Client(lc) as client:
        saved = dp.LOCAL_SECONDS
        for eps in THRESHOLD_EPS:
            t_in, t_out = [], []
            for r in range(rounds + 1):
                dp.LOCAL_SECONDS = saved
                a = solve(("paving", m, data, box, eps), None)[0]
                dp.LOCAL_SECONDS = 1e-6
                b = solve(("paving", m, data, box, eps), client)[0]
                if r:                                   # the first round warms up
                    t_in.append(a)
                    t_out.append(b)
            dp.LOCAL_SECONDS = saved
            rows.append([f"{eps:g}", fmt_mm(t_in), fmt_mm(t_out),
                         fmt_ratio(statistics.median(t_in) / statistics.median(t_out))])
    print(f"load after: {os.getloadavg()[0]:.2f}")
    print_table(["eps", "in process", "2 workers (always distributed)", "speed-up"], rows,
                markdown)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--only", default=",".join(PROBLEMS))
    ap.add_argument("--markdown", action="store_true")
    ap.add_argument("--threshold", action="store_true",
                    help="only the table of where the cluster starts to pay")
    args = ap.parse_args()
    if args.threshold:
        threshold(args.rounds, args.markdown)
        return
    from distributed import Client, LocalCluster
    names = [n for n in args.only.split(",") if n]
    problems = {n: PROBLEMS[n][1]() for n in names}
    print(f"machine: {machine()}; started {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}")
    clusters = {w: LocalCluster(n_workers=w, threads_per_worker=1, processes=True,
                                dashboard_address=":0") for w in WORKERS}
    clients = {w: Client(c) for w, c in clusters.items()}
    times = {(n, w): [] for n in names for w in (0,) + WORKERS}
    serial_cpu = {n: [] for n in names}
    last = {}
    ok = {n: True for n in names}
    try:
        for n in names:                                 # warm-up: imports, first scatter
            for w in (0,) + WORKERS:
                solve(problems[n], clients.get(w))
        for _ in range(args.rounds):
            for n in names:
                base = None
                for w in (0,) + WORKERS:
                    t, res = solve(problems[n], clients.get(w), serial_cpu[n] if w == 0 else None)
                    times[n, w].append(t)
                    last[n, w] = res
                    if w == 0:
                        base = res
                    else:
                        ok[n] &= same_result(problems[n][0], base, res)
        overhead = task_overhead(clients[2], problems.get("decay2") or decay2())
    finally:
        for c in clients.values():
            c.close()
        for c in clusters.values():
            c.close()
    print(f"finished {time.strftime('%Y-%m-%d %H:%M:%S UTC', time.gmtime())}; "
          f"load after: {os.getloadavg()[0]:.2f}")
    rows = []
    for n in names:
        serial = statistics.median(times[n, 0])
        cells = [PROBLEMS[n][0], fmt_mm(times[n, 0])]
        for w in WORKERS:
            cells += [fmt_mm(times[n, w]), fmt_ratio(serial / statistics.median(times[n, w]))]
        st = stats_of(problems[n][0], last[n, 2])
        target = ("stays in process" if serial < 0.1 else
                  f">= {SPEEDUP_TARGET}x" if serial > 2 else "none")
        met = (st.get("tasks", 0) == 0 and statistics.median(times[n, 2]) <= serial *
               (1 + SMALL_LOSS)) if serial < 0.1 else \
            (serial / statistics.median(times[n, 2]) >= SPEEDUP_TARGET) if serial > 2 else None
        cells += [str(st.get("tasks", 0)), "yes" if ok[n] else "NO", target,
                  "n/a" if met is None else "met" if met else "missed"]
        rows.append(cells)
    print_table(["problem", "in process", "1 worker", "speed-up", "2 workers", "speed-up",
                 "tasks (2 w)", "same result", "target", "met"], rows, args.markdown)
    print(f"\nper-task overhead (2 workers, median of 50): empty task {fmt_t(overhead[0])}, "
          f"one-box paving task {fmt_t(overhead[1])}")
    rows = []
    for n in names:
        st = stats_of(problems[n][0], last[n, 2])
        if not st.get("tasks"):
            continue
        tasks = st["tasks"]
        serial = statistics.median(serial_cpu[n])
        fixed = st.get("local_seconds", 0.0) + st.get("hull_seconds", 0.0)
        work = st["task_cpu_seconds"] + tasks * overhead[1]
        out_b = st.get("box_bytes_out", 0) / tasks
        back_b = st.get("box_bytes_back", 0) / tasks
        job_b = st.get("job_bytes", st.get("setup_bytes", 0))
        pred = [fixed + work / w for w in PREDICT_WORKERS]
        rows.append([PROBLEMS[n][0], fmt_mm(serial_cpu[n]), str(tasks), f"{out_b / 1e3:.1f} kB",
                     f"{back_b / 1e3:.1f} kB",
                     f"{job_b / 1e3:.1f} kB", fmt_t(fixed),
                     f"{fmt_t(st['task_seconds'])} / {fmt_t(st['task_cpu_seconds'])}",
                     fmt_t(statistics.median(times[n, 2]))]
                    + [fmt_ratio(serial / p) for p in pred])
    print()
    print_table(["problem", "serial CPU", "tasks", "out / task", "back / task", "job (once)",
                 "local + hull", "in tasks (wall / CPU)", "2 workers measured"]
                + [f"model {w} w" for w in PREDICT_WORKERS], rows, args.markdown)


if __name__ == "__main__":
    main()
