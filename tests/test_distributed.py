"""Pavings and global least squares on a real Dask cluster (issue 15): the same boxes as the
serial run whatever the workers and the order in which tasks finish, small problems stay in
process, a worker killed mid-run changes nothing, an unreachable scheduler is a clear error,
and ``boundfit estimate --scheduler`` against ``dask scheduler`` / ``dask worker`` processes
started from the command line. One LocalCluster (2 worker processes, 1 thread each) serves
the module."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from boundfit import Data, FeasibleSet, exp, feasible_set, model, rel  # noqa: E402
from boundfit.distributed import SchedulerUnreachable, cluster, connect  # noqa: E402
from boundfit.distributed import lsq as dist_lsq  # noqa: E402
from boundfit.distributed import paving as dist_paving  # noqa: E402
from boundfit.estimate.global_lsq import global_lsq  # noqa: E402
from boundfit.models.slider_crank import slider_position_offset  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


@model(inputs=["t"], params=["a", "b"])
def decay(t, a, b):
    return a * exp(-b * t)


@model(inputs=["t"], params=["a", "b", "c"])
def decay_offset(t, a, b, c):
    return a * exp(-b * t) + c


def decay_data(n=8, seed=0):
    rng = np.random.default_rng(seed)
    t = np.linspace(0, 3, n)
    return Data({"t": t}, y=2 * np.exp(-0.7 * t) + rng.uniform(-0.04, 0.04, n), error=0.05)


DECAY_BOX = {"a": (0, 5), "b": (0, 3)}


def slider4(n=30):
    """The 4-parameter slider-crank calibration of benchmarks/bench_global.py."""
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rng = np.random.default_rng(0)
    y = slider_position_offset(theta=theta, L1=50.0, L2=150.0, e=1.5,
                               theta0=math.radians(0.5)) + rng.uniform(0, 0.5, n)
    box = {"L1": (0, 100), "L2": (0, 300), "e": (-10, 10), "theta0": (-math.pi, math.pi)}
    return Data({"theta": theta}, y=y, error=(0.0, 0.5)), box


@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as local, \
            distributed.Client(local) as c:
        yield c


@pytest.fixture
def fine_tasks(monkeypatch):
    """Work budgets small enough that a small problem becomes many tasks."""
    monkeypatch.setattr(dist_paving, "LOCAL_SECONDS", 1e-4)
    monkeypatch.setattr(dist_paving, "TASK_SECONDS", 2e-3)
    monkeypatch.setattr(dist_lsq, "LOCAL_SECONDS", 1e-4)
    monkeypatch.setattr(dist_lsq, "TASK_SECONDS", 2e-2)
    monkeypatch.setattr(dist_lsq, "MIN_TASK_BOXES", 1)


def canonical(boxes: np.ndarray) -> np.ndarray:
    """Boxes ((M, n, 2)) sorted lexicographically on their bounds."""
    boxes = np.asarray(boxes, dtype=float)
    flat = boxes.reshape(boxes.shape[0], int(np.prod(boxes.shape[1:])))
    return flat[np.lexsort(flat.T[::-1])]


def assert_same_paving(serial: FeasibleSet, other: FeasibleSet):
    assert other.status == serial.status
    for name in ("inner", "boundary"):
        a, b = canonical(getattr(serial, name)), canonical(getattr(other, name))
        assert a.shape == b.shape, name
        assert np.array_equal(a, b), name
    for key in ("boxes_processed", "unsplittable", "limit"):
        assert other.meta[key] == serial.meta[key], key
    assert other.hull() == serial.hull()


def scheduler_transitions(client) -> int:
    """The scheduler's transition count once it has stopped moving (what earlier tests
    cancelled may still be settling)."""
    def count():
        return client.run_on_scheduler(lambda dask_scheduler: dask_scheduler.transition_counter)
    last, now = -1, count()
    while now != last:
        time.sleep(0.3)
        last, now = now, count()
    return now


# --- identical results -------------------------------------------------------------------
@pytest.mark.parametrize("eps", [1e-3, 1e-4])
def test_same_boxes_as_serial(client, fine_tasks, eps):
    data = decay_data()
    serial = feasible_set(decay, data, DECAY_BOX, eps=eps, threads=1)
    other = feasible_set(decay, data, DECAY_BOX, eps=eps, client=client, threads=1)
    assert other.meta["distributed"]["tasks"] >= 2          # it did run on the cluster
    assert other.meta["distributed"]["hull_seconds"] > 0    # ... and refined the hull after
    assert_same_paving(serial, other)


def test_same_boxes_whatever_the_task_sizes_and_threads(client, monkeypatch):
    """Other work budgets cut the frontier differently and tasks finish in other orders;
    two C threads per task change nothing either."""
    data, box = slider4()
    serial = feasible_set(slider_position_offset, data, box, eps=rel(2e-3), threads=1)
    monkeypatch.setattr(dist_paving, "LOCAL_SECONDS", 1e-4)
    runs = []
    for seconds, threads in ((1e-3, 1), (2e-2, 2)):
        monkeypatch.setattr(dist_paving, "TASK_SECONDS", seconds)
        runs.append(feasible_set(slider_position_offset, data, box, eps=rel(2e-3),
                                 client=client, threads=threads))
    assert runs[0].meta["distributed"]["tasks"] > runs[1].meta["distributed"]["tasks"] >= 2
    for other in runs:
        assert_same_paving(serial, other)


def test_vector_model_and_outliers(client, fine_tasks):
    """Several outputs and the q-relaxed intersection: the same boxes as serial."""
    @model(inputs=["t"], params=["a", "b"], outputs=["u", "v"])
    def pair(t, a, b):
        return a * exp(-b * t), a * t

    t = np.linspace(0.2, 3, 10)
    y = np.stack([2 * np.exp(-0.7 * t), 2 * t], axis=1)
    y[3, 0] += 1.0                                       # one outlier row
    data = Data({"t": t}, y=y, error=0.05)
    serial = feasible_set(pair, data, DECAY_BOX, eps=1e-3, outliers=1, threads=1)
    other = feasible_set(pair, data, DECAY_BOX, eps=1e-3, outliers=1, client=client)
    assert other.meta["distributed"]["tasks"] >= 2
    assert_same_paving(serial, other)


def test_scheduler_address_instead_of_a_client(client, fine_tasks):
    data = decay_data()
    serial = feasible_set(decay, data, DECAY_BOX, eps=1e-3)
    other = feasible_set(decay, data, DECAY_BOX, eps=1e-3, client=client.scheduler.address)
    assert other.meta["distributed"]["tasks"] >= 1
    assert_same_paving(serial, other)


def test_budget_keeps_the_guarantee(client, fine_tasks):
    """max_boxes reached on the cluster: status and limit as serial, and the outer set
    still covers every feasible point (the complete serial run's boxes)."""
    data = decay_data()
    full = feasible_set(decay, data, DECAY_BOX, eps=1e-4)
    cut = feasible_set(decay, data, DECAY_BOX, eps=1e-4, max_boxes=2000, client=client)
    assert cut.status == "budget_exhausted" and cut.meta["limit"] == "max_boxes"
    serial = feasible_set(decay, data, DECAY_BOX, eps=1e-4, max_boxes=2000)
    assert serial.status == cut.status                      # (the boxes may differ)
    assert len(cut.inner) + len(cut.boundary) < len(full.inner) + len(full.boundary)
    centres = full.inner.mean(axis=2)                       # feasible points
    outer = cut.outer
    inside = ((outer[None, :, :, 0] <= centres[:, None]) &
              (centres[:, None] <= outer[None, :, :, 1])).all(axis=2).any(axis=1)
    assert inside.all()
    inner = cut.inner                                       # still inside the set
    for box in inner[:: max(1, len(inner) // 200)]:
        assert full.contains(box.mean(axis=1))


# --- the C loop's pieces: resuming from a frontier, the hull on a set of boxes -----------
@pytest.fixture
def job(client, monkeypatch):
    """The PaveJob and initial box of a slider-crank paving (caught on its way to the
    cluster)."""
    seen = {}
    original = dist_paving.distributed_loop

    def spy(client_, job_, box0, *rest):
        seen.update(job=job_, box0=box0)
        return original(client_, job_, box0, *rest)

    monkeypatch.setattr(dist_paving, "distributed_loop", spy)
    data, box = slider4()
    feasible_set(slider_position_offset, data, box, eps=rel(5e-3), client=client)
    return seen["job"], seen["box0"]


def fresh(job, boxes):
    return dist_paving.Frontier.fresh(boxes, job)


def boxes_of(run, part):
    return np.stack([getattr(run, f"{part}_lo"), getattr(run, f"{part}_hi")], axis=-1)


def test_loop_stopped_and_resumed_from_its_frontier_gives_the_same_boxes(job):
    job, box0 = job
    whole = job.run(fresh(job, box0[None]), 10**9, 0.0, 1)
    assert not whole.stopped and not boxes_of(whole, "frontier").size
    first = job.run(fresh(job, box0[None]), 10**9, 0.0, 1, stop_boxes=300)
    assert first.stopped and first.processed >= 300
    frontier = dist_paving.Frontier.of(first)
    assert any(bits.any() for bits in frontier.bits)       # settled bits handed back
    order = np.arange(len(frontier))[::-1]                  # in another order too
    rest = job.run(dist_paving.Frontier(frontier.boxes[order],
                                        tuple(b[order] for b in frontier.bits)), 10**9, 0.0, 1)
    bare = job.run(fresh(job, frontier.boxes), 10**9, 0.0, 1)
    for part in ("inner", "boundary"):                      # the bits change no box
        assert np.array_equal(canonical(boxes_of(rest, part)), canonical(boxes_of(bare, part)))
    for part in ("inner", "boundary"):
        joined = np.concatenate([boxes_of(first, part), boxes_of(rest, part)])
        assert np.array_equal(canonical(joined), canonical(boxes_of(whole, part))), part
    assert first.processed + rest.processed == whole.processed


def test_hull_refinement_depends_on_the_set_of_boxes_not_their_order(job):
    job, box0 = job
    serial = job.run(fresh(job, box0[None]), 10**9, 0.0, 1, hull=(10**9, 64, 0.0, 1.0, 0))
    raw = job.run(fresh(job, box0[None]), 10**9, 0.0, 1)
    inner, boundary = boxes_of(raw, "inner"), boxes_of(raw, "boundary")
    rng = np.random.default_rng(0)
    for order in (np.arange(len(boundary)), rng.permutation(len(boundary)),
                  np.arange(len(boundary))[::-1]):
        refined = job.run(fresh(job, np.zeros((0,) + box0.shape)), 10**9, 0.0, 1,
                          hull=(10**9, 64, 0.0, 1.0, raw.processed),
                          preset=(inner[rng.permutation(len(inner))], boundary[order]))
        assert refined.hull_separated == serial.hull_separated > 0
        for part in ("inner", "boundary"):
            assert np.array_equal(canonical(boxes_of(refined, part)),
                                  canonical(boxes_of(serial, part))), part


# --- small problems stay in process ------------------------------------------------------
def test_small_problem_stays_in_process(client):
    """A problem that ends within LOCAL_SECONDS sends no task (the scheduler sees no
    transition) and is the serial run, in the same order."""
    data = decay_data()
    before = scheduler_transitions(client)
    other = feasible_set(decay, data, DECAY_BOX, eps=1e-3, client=client)
    assert scheduler_transitions(client) == before
    assert other.meta["distributed"]["tasks"] == 0
    serial = feasible_set(decay, data, DECAY_BOX, eps=1e-3)
    assert np.array_equal(other.inner, serial.inner)
    assert np.array_equal(other.boundary, serial.boundary)


def test_numpy_path_runs_in_process_and_says_so(client, monkeypatch):
    import boundfit.interval.rounding as rnd
    monkeypatch.setattr(rnd, "USE_ACCEL", False)
    res = feasible_set(decay, decay_data(), DECAY_BOX, eps=1e-2, client=client)
    assert res.meta["distributed"]["tasks"] == 0
    assert "tape" in res.meta["distributed"]["in_process"]


# --- global least squares ----------------------------------------------------------------
def lsq_problem():
    rng = np.random.default_rng(3)
    t = np.linspace(0, 4, 25)
    data = Data({"t": t}, y=2 * np.exp(-0.7 * t) + 0.3 + 0.01 * rng.standard_normal(25),
                error=0.05)
    return data, {"a": (0, 5), "b": (0, 3), "c": (-1, 1)}


def test_global_lsq_on_the_cluster(client, fine_tasks):
    """Tasks share the best upper bound; the enclosure of the minimum is as guaranteed as
    the serial one (both contain the minimum, so they meet) and the minimisers' hulls
    meet."""
    data, box = lsq_problem()
    serial = global_lsq(decay_offset, data, box)
    other = global_lsq(decay_offset, data, box, client=client)
    assert other.distributed["tasks"] >= 2
    assert serial.status == other.status == "complete"
    assert other.minimum.lo <= serial.minimum.hi and serial.minimum.lo <= other.minimum.hi
    rel_width = (other.minimum.hi - other.minimum.lo) / other.minimum.hi
    assert rel_width <= 1e-8
    for p, (lo, hi) in serial.hull().items():
        d_lo, d_hi = other.hull()[p]
        assert d_lo <= hi and lo <= d_hi, p
    assert other.contains(other.x) or other.fx >= other.minimum.lo


def test_global_lsq_small_stays_in_process(client):
    data = decay_data(20)
    before = scheduler_transitions(client)
    other = global_lsq(decay, data, DECAY_BOX, client=client)
    assert scheduler_transitions(client) == before
    assert other.distributed["tasks"] == 0
    serial = global_lsq(decay, data, DECAY_BOX)
    assert np.array_equal(other.minimizers, serial.minimizers)
    assert float(other.minimum.lo) == float(serial.minimum.lo)
    assert other.fx == serial.fx


# --- faults ------------------------------------------------------------------------------
def test_unreachable_scheduler_is_a_clear_error():
    with socket.socket() as s:                  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    start = time.monotonic()
    with pytest.raises(SchedulerUnreachable) as err:
        connect(address, timeout=1.0)
    assert time.monotonic() - start < 30
    assert isinstance(err.value, ValueError)
    assert address in str(err.value) and "1 s" in str(err.value)
    with pytest.raises(SchedulerUnreachable):
        with cluster(scheduler=address, timeout=1.0):
            pass


def test_addresses_that_are_not_ones_fail_plainly_every_time(client):
    """Text that is no scheduler address, or one nobody listens at, is refused before Dask
    makes a Client, every time: a Client that fails to start could leave Dask's loop runner
    so that the next one failed with a bare AssertionError (seen in CI with a cluster open)."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    for _ in range(10):
        for address in ("notaurl", "tcp://127.0.0.1", "tcp://:x", "tcp://:8786",
                        "tcp://127.0.0.1:0", "tcp://127.0.0.1:70000"):
            with pytest.raises(ValueError, match="not a scheduler address") as err:
                connect(address, timeout=1.0)
            assert repr(address) in str(err.value)
        with pytest.raises(SchedulerUnreachable, match=f"127.0.0.1:{port}"):
            connect(f"tcp://127.0.0.1:{port}", timeout=1.0)
    assert client.submit(int, "7").result() == 7         # the open cluster still works


def test_bad_client_arguments():
    with pytest.raises(TypeError, match="scheduler address"):
        feasible_set(decay, decay_data(), DECAY_BOX, eps=1e-2, client=42)
    with pytest.raises(ValueError, match="not both"):
        with cluster(scheduler="tcp://127.0.0.1:1", local_workers=2):
            pass
    with pytest.raises(ValueError, match="local_workers"):
        with cluster(local_workers=0):
            pass
    with cluster() as nothing:
        assert nothing is None


def test_without_dask_it_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "distributed", None)     # import distributed fails
    with pytest.raises(ImportError, match=r"pip install 'boundfit\[dask\]'"):
        feasible_set(decay, decay_data(), DECAY_BOX, eps=1e-2, client="tcp://127.0.0.1:1")


def test_worker_killed_mid_run_changes_nothing(client, monkeypatch):
    """SIGKILL to a worker process while it runs a task (from the driver's progress
    callback, once tasks are in flight): its tasks run again elsewhere (the nanny restarts
    it), and the boxes are the serial run's."""
    data, box = slider4()
    serial = feasible_set(slider_position_offset, data, box, eps=rel(2e-3), threads=1)
    monkeypatch.setattr(dist_paving, "LOCAL_SECONDS", 1e-4)
    monkeypatch.setattr(dist_paving, "TASK_SECONDS", 5e-3)
    pids = client.run(os.getpid)
    killed = []

    def progress(info):
        busy = [w for w, tasks in client.processing().items() if tasks]
        if not killed and busy:
            killed.append((pids[busy[0]], info["processed"]))
            os.kill(pids[busy[0]], signal.SIGKILL)

    other = feasible_set(slider_position_offset, data, box, eps=rel(2e-3), client=client,
                         callback=progress, threads=1)
    assert killed and killed[0][1] < other.meta["boxes_processed"]      # killed mid-run
    client.wait_for_workers(2, timeout=60)
    assert killed[0][0] not in client.run(os.getpid).values()           # a new process
    assert_same_paving(serial, other)
    client.wait_for_workers(2, timeout=60)


def test_global_lsq_worker_killed_mid_run(client, fine_tasks, monkeypatch):
    """A worker SIGKILLed while it searches: the search completes with the guarantee (the
    minimum's enclosure meets the serial one, as narrow as asked)."""
    monkeypatch.setattr(dist_lsq, "TASK_SECONDS", 2e-3)
    data, box = lsq_problem()
    serial = global_lsq(decay_offset, data, box)
    pids = client.run(os.getpid)
    killed = []

    def stop_never(state):
        busy = [w for w, tasks in client.processing().items() if tasks]
        if not killed and busy:
            killed.append(state["n_boxes"])
            os.kill(pids[busy[0]], signal.SIGKILL)
        return False

    other = global_lsq(decay_offset, data, box, client=client, callback=stop_never)
    assert killed and killed[0] < other.n_boxes
    assert other.status == "complete"
    assert other.minimum.lo <= serial.minimum.hi and serial.minimum.lo <= other.minimum.hi
    assert (other.minimum.hi - other.minimum.lo) <= 1e-8 * other.minimum.hi
    client.wait_for_workers(2, timeout=60)


def test_lone_worker_killed_the_job_is_scattered_again(monkeypatch):
    """A cluster of one worker, SIGKILLed mid-run: the scattered job dies with it; the
    driver scatters it again to the restarted worker, resubmits, and the boxes are the
    serial run's."""
    data, box = slider4()
    serial = feasible_set(slider_position_offset, data, box, eps=rel(2e-3), threads=1)
    monkeypatch.setattr(dist_paving, "LOCAL_SECONDS", 1e-4)
    monkeypatch.setattr(dist_paving, "TASK_SECONDS", 5e-3)
    import boundfit.distributed as bd
    scatters = []
    scatter = bd.scatter_everywhere
    monkeypatch.setattr(bd, "scatter_everywhere",
                        lambda *a, **k: scatters.append(1) or scatter(*a, **k))
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as local, \
            distributed.Client(local) as lone:
        pid = next(iter(lone.run(os.getpid).values()))
        killed = []

        def progress(info):
            if not killed and any(lone.processing().values()):
                killed.append(info["processed"])
                os.kill(pid, signal.SIGKILL)

        other = feasible_set(slider_position_offset, data, box, eps=rel(2e-3), client=lone,
                             callback=progress, threads=1)
        assert killed and killed[0] < other.meta["boxes_processed"]
        assert pid not in lone.run(os.getpid).values()
    assert len(scatters) >= 2                               # scattered again
    assert_same_paving(serial, other)


# --- the command line against dask scheduler / dask worker processes ----------------------
SLIDER4_MODEL = "L1*cos(theta + theta0) + sqrt(L2**2 - (L1*sin(theta + theta0) - e)**2)"


def estimate_args(csv: Path, out: Path, *extra) -> list:
    return [sys.executable, "-m", "boundfit.cli", "estimate", "--model", SLIDER4_MODEL,
            "--data", str(csv), "--input", "theta", "--output", "x_c", "--error", "0:0.5",
            "--param", "L1=0:100", "--param", "L2=0:300", "--param", "e=-10:10",
            "--param", f"theta0={-math.pi!r}:{math.pi!r}", "--eps", "0.03%",
            "--out", str(out), "--json", "--no-plots", *extra]


def start(args: list, log: Path) -> subprocess.Popen:
    return subprocess.Popen(args, stdout=log.open("w"), stderr=subprocess.STDOUT,
                            start_new_session=True)


def wait_for(path: Path, seconds: float = 60):
    end = time.monotonic() + seconds
    while not path.exists():
        if time.monotonic() > end:
            raise TimeoutError(f"{path} did not appear")
        time.sleep(0.1)


def test_cli_scheduler_and_workers_from_the_command_line(tmp_path):
    """``dask scheduler`` and two ``dask worker`` processes, then ``boundfit estimate
    --scheduler ADDRESS``: the paving file holds the serial run's boxes."""
    data, _ = slider4()
    csv = tmp_path / "m.csv"
    csv.write_text("theta,x_c\n" + "".join(f"{float(t)!r},{float(v)!r}\n" for t, v in
                                         zip(data.inputs["theta"], np.asarray(data.y))))
    dask = str(Path(sys.executable).with_name("dask"))
    info = tmp_path / "scheduler.json"
    procs = [start([dask, "scheduler", "--host", "127.0.0.1", "--port", "0",
                    "--no-dashboard", "--scheduler-file", str(info)], tmp_path / "s.log")]
    try:
        wait_for(info)
        for i in range(2):
            procs.append(start([dask, "worker", "--scheduler-file", str(info), "--nthreads",
                                "1", "--nworkers", "1", "--no-dashboard"],
                               tmp_path / f"w{i}.log"))
        address = json.loads(info.read_text())["address"]
        with distributed.Client(address, timeout=30) as c:
            c.wait_for_workers(2, timeout=60)
        serial = subprocess.run(estimate_args(csv, tmp_path / "serial"), capture_output=True,
                                text=True, timeout=300)
        assert serial.returncode == 0, serial.stderr
        other = subprocess.run(estimate_args(csv, tmp_path / "dist", "--scheduler", address),
                               capture_output=True, text=True, timeout=300)
        assert other.returncode == 0, other.stderr
    finally:
        for p in procs:
            os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            p.wait(timeout=30)
    a = FeasibleSet.load(tmp_path / "serial" / "paving.npz")
    b = FeasibleSet.load(tmp_path / "dist" / "paving.npz")
    assert b.meta["distributed"]["tasks"] >= 1
    assert_same_paving(a, b)


def test_cli_unreachable_scheduler_exits_2(tmp_path):
    data, _ = slider4()
    csv = tmp_path / "m.csv"
    csv.write_text("theta,x_c\n" + "".join(f"{float(t)!r},{float(v)!r}\n" for t, v in
                                         zip(data.inputs["theta"], np.asarray(data.y))))
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    proc = subprocess.run(estimate_args(csv, tmp_path / "o", "--scheduler",
                                        f"tcp://127.0.0.1:{port}"),
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert f"tcp://127.0.0.1:{port}" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()
