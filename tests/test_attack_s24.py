"""Attack (session 24) on global_lsq(threads=...) and on the scheduler address checks.

threads: the claim is that each C call shares its batch's boxes among threads and that the
search, its boxes, enclosure, best point and counters are bit for bit the same for any
number of threads; bad values are a clear error. The problems here have thousands of
measurements so that each batch's work (boxes x (N + 16) x nodes) is worth several threads
in the C job (tape_contract.h's THREAD_WORK), not only one.

addresses: text that is not an address is a ValueError naming it; an address nobody listens
at is SchedulerUnreachable, fast; no Dask Client is made before the address is checked and
reached (a Client that fails to start can break the next one). Strict xfails are FINDINGS:
defects found by this attack, described exactly in their reasons; "Was a FINDING" marks a
check that failed on this attack's first commit and passes since the fix (2cfbe13).
"""

from __future__ import annotations

import contextlib
from decimal import Decimal
import math
import socket
import subprocess
import sys
import textwrap
import threading
import time
from unittest import mock

import mpmath
import numpy as np
import pytest
from scipy.optimize import least_squares

from boundfit import Data, exp, feasible_set, log, model, sin, sqrt
from boundfit import interval as iv
from boundfit.checks import Invalid
from boundfit.contract import tape as tape_module
from boundfit.estimate.global_lsq import _Objective, global_lsq
from boundfit.models import planar_arm
from paths import needs_tape

distributed = pytest.importorskip("distributed")
from boundfit.distributed import (PROBE_THREAD, SchedulerUnreachable, cluster,  # noqa: E402
                                  connect)

pytestmark = needs_tape


# --- models and problems ------------------------------------------------------------------
@model(inputs=["t"], params=["a", "b"])
def decay(t, a, b):
    return a * exp(-b * t)


@model(inputs=["t"], params=["a", "w"])
def wave(t, a, w):
    return a * sin(w * t)


@model(inputs=["t"], params=["a", "b"])
def edge(t, a, b):
    """Undefined on parts of the box: sqrt(a - b t) needs a >= b t, log(b) needs b > 0."""
    return sqrt(a - b * t) + log(b)


@model(inputs=["t"], params=["a", "b"])
def tiny(t, a, b):
    return a * 1e-150 * exp(-b * t)


@model(inputs=["t"], params=["a", "b"])
def huge(t, a, b):
    return a * 1e150 * exp(-b * t)


def noisy(values, seed: int, size: float) -> np.ndarray:
    return values + np.random.default_rng(seed).uniform(-size, size, np.shape(values))


def problems() -> dict:
    """name -> (model, data, box), with thousands of measurements: a box's work in the C
    job is (N + 16) x nodes, so a batch of a few boxes is worth several threads
    (box_job_threads in _tape.c; test_..._bits_with_any_threads checks that some are)."""
    t, t_long = np.linspace(0.0, 3.0, 16000), np.linspace(0.0, 3.0, 16000)
    arm = planar_arm(2)
    rng = np.random.default_rng(5)
    q = {"q1": rng.uniform(0, math.pi, 8000), "q2": rng.uniform(-1, 1, 8000)}
    x, y = arm(**q, L1=1.0, L2=0.6)
    t_text = [f"{v:.4f}" for v in np.linspace(0.0, 3.0, 12000)]
    y_text = noisy(2 * np.exp(-0.7 * np.linspace(0.0, 3.0, 12000)), 8, 0.05)
    return {
        "exp": (decay, Data({"t": t}, y=noisy(2 * np.exp(-0.7 * t), 0, 0.05)),
                {"a": (0, 5), "b": (0, 3)}),
        "trig": (wave, Data({"t": t_long}, y=noisy(1.5 * np.sin(2 * t_long), 1, 0.05)),
                 {"a": (0, 3), "w": (1, 3)}),
        "domain_edges": (edge, Data({"t": t}, y=noisy(np.sqrt(2 - 0.5 * t) + np.log(0.5), 2,
                                                          0.01)),
                         {"a": (-1, 4), "b": (-0.5, 2)}),
        "tiny": (tiny, Data({"t": t}, y=noisy(2e-150 * np.exp(-0.7 * t), 3, 1e-152)),
                 {"a": (0, 5), "b": (0, 3)}),
        "huge": (huge, Data({"t": t}, y=noisy(2e150 * np.exp(-0.7 * t), 4, 1e148)),
                 {"a": (0, 5), "b": (0, 3)}),
        "interval_inputs_decimal_data": (                  # t "0.0003" etc. enclosed outward
            decay, Data({"t": iv.enclose(t_text)},
                        y=[Decimal(f"{v:.5f}") for v in y_text]),
            {"a": (0, 5), "b": (0, 3)}),
        "vector_stack_outputs": (arm, Data(q, y={"x": noisy(x, 6, 0.01),
                                                 "y": noisy(y, 7, 0.01)}),
                                 {"L1": (0.5, 1.5), "L2": (0.3, 0.9)}),
    }


PROBLEMS = problems()


def fingerprint(res) -> tuple:
    """Everything a search reports that must not depend on the threads, as exact bits."""
    return (res.status, res.minimizers.shape, res.minimizers.tobytes(),
            float(res.minimum.lo).hex(), float(res.minimum.hi).hex(),
            None if res.x is None else np.asarray(res.x).tobytes(), float(res.fun).hex(),
            res.n_boxes, res.n_iter, res.n_local)


# --- threads: the same search, bit for bit ---------------------------------------------------
THREAD_WORK = 200_000       # box x measurement x node evaluations a C thread pays for
#                             (tape_contract.h)


@contextlib.contextmanager
def thread_worthy_calls():
    """The lsq_bounds calls made inside, as the threads their work pays for (B (N + 16)
    nodes / THREAD_WORK, box_job_threads in _tape.c)."""
    worth: list = []
    bounds = tape_module.Tape.lsq_bounds

    def recording(self, lo, hi, *args, **kwargs):
        worth.append(lo.shape[0] * (self.n_measurements + 16) * len(self.op) / THREAD_WORK)
        return bounds(self, lo, hi, *args, **kwargs)
    with mock.patch.object(tape_module.Tape, "lsq_bounds", recording):
        yield worth


@pytest.mark.parametrize("name", sorted(PROBLEMS))
def test_search_is_the_same_bits_with_any_threads(name):
    """threads 1, 5 and None (the cores: 2 on the 2-core machine of this attack; 64 and
    10**9 are in the tape test below): the same minimiser boxes, enclosure, best point,
    fun and counters, compared as bits; some of the batches were worth 2 threads or more
    (else the check would prove nothing)."""
    m, data, box = PROBLEMS[name]
    with thread_worthy_calls() as worth:
        runs = {k: global_lsq(m, data, box, threads=k, max_boxes=3000)
                for k in (1, 5, None)}
    assert max(worth) >= 2
    assert runs[1].status == "complete" and runs[1].n_boxes > 1
    want = fingerprint(runs[1])
    for k, res in runs.items():
        assert fingerprint(res) == want, k


def test_a_search_cut_short_is_the_same_with_any_threads():
    """Stopped by max_boxes and by the callback (after 4 iterations, the states it saw
    compared too): the same status, boxes left, enclosure and counters at 1, 5 and None."""
    m, data, box = PROBLEMS["domain_edges"]
    budget = {k: fingerprint(global_lsq(m, data, box, threads=k, max_boxes=25))
              for k in (1, 5, None)}
    assert budget[1][0] == "budget_exhausted" and len(set(budget.values())) == 1
    seen: dict = {}

    def stop_after_4(k):
        def callback(state):
            seen.setdefault(k, []).append(repr(sorted(state.items())))
            return state["iteration"] >= 4
        return callback
    stopped = {k: fingerprint(global_lsq(m, data, box, threads=k, callback=stop_after_4(k)))
               for k in (1, 5, None)}
    assert stopped[1][0] == "stopped" and len(set(stopped.values())) == 1
    assert seen[1] == seen[5] == seen[None]


def test_numpy_integer_and_huge_threads_are_accepted_and_change_nothing():
    m, data, box = PROBLEMS["exp"]
    want = fingerprint(global_lsq(m, data, box, threads=1))
    for k in (np.int64(2), np.uint8(7), 10**30):
        assert fingerprint(global_lsq(m, data, box, threads=k)) == want, k


@pytest.mark.parametrize("bad", [0, -1, np.int64(0), np.int64(-3), 1.5, 2.0, True, False, "2",
                                 [2], complex(2, 0)])
def test_bad_threads_are_a_clear_error_naming_threads(bad):
    m, data, box = PROBLEMS["exp"]
    with pytest.raises(Invalid, match=r"^threads must be a positive integer, got "):
        global_lsq(m, data, box, threads=bad)


def tape_boxes(seed: int, count: int, lo, hi, width: float):
    """``count`` random boxes inside [lo, hi] (some degenerate), and their centres."""
    rng = np.random.default_rng(seed)
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    a = rng.uniform(lo, hi, (count, lo.size))
    b = np.minimum(a + rng.uniform(0, width, a.shape) * (hi - lo), hi)
    b[::17] = a[::17]                                    # points
    return a, b, np.clip(0.5 * (a + b), a, b)


def small(name: str, n: int = 800):
    """The problem ``name`` (exp, domain_edges, tiny, huge) on its first n measurements
    (still 300 boxes x n x nodes: work for many threads), and its objective."""
    m, data, box = PROBLEMS[name]
    return _Objective(m, Data({"t": data.inputs["t"][:n]}, y=data.y[:n])), box


@pytest.mark.parametrize("name", ["exp", "domain_edges", "tiny", "huge"])
def test_tape_bounds_and_hessians_over_many_boxes_do_not_depend_on_threads(name):
    """lsq_bounds / lsq_hessian of 300 boxes (the domain-edge model is undefined on many,
    NaN and inf included): the bits at 1 thread are those at 2, 5, 64 and 10**9."""
    obj, box = small(name)
    lo, hi, c = tape_boxes(11, 300, [v[0] for v in box.values()],
                           [v[1] for v in box.values()], 0.05)
    y_lo, y_hi = obj.y_iv.lo.ravel(), obj.y_iv.hi.ravel()

    def both(k):
        with np.errstate(all="ignore"):
            return (obj.tape.lsq_bounds(lo, hi, y_lo, y_hi, k),
                    obj.tape.lsq_hessian(lo, hi, c, y_lo, y_hi, k))
    want = both(1)
    if name == "domain_edges":
        assert not want[0]["defined"].all() and want[0]["defined"].any()
    for k in (2, 5, 64, 10**9):
        for got, ref in zip(both(k), want):
            for key in ref:
                np.testing.assert_array_equal(got[key], ref[key], err_msg=f"{k} {key}")


@pytest.fixture
def raw_threads(monkeypatch):
    """Tape.lsq_bounds / lsq_hessian pass ``threads`` to the C entry points unchanged."""
    monkeypatch.setattr(tape_module, "thread_count", lambda k: k)


@pytest.mark.parametrize("entry", ["lsq_bounds", "lsq_hessian"])
def test_c_entry_points_refuse_bad_threads(raw_threads, entry):
    """_tape.lsq / _tape.lsq_hessian called with threads 0, negative or past a C int:
    a ValueError / OverflowError / TypeError, never a crash; a huge int is clamped (64)."""
    obj, _ = small("exp")
    lo, hi, c = tape_boxes(3, 300, [0, 0], [5, 3], 0.05)
    y = (obj.y_iv.lo.ravel(), obj.y_iv.hi.ravel())
    args = (lo, hi, *y) if entry == "lsq_bounds" else (lo, hi, c, *y)
    call = getattr(obj.tape, entry)
    for bad in (0, -1, -(2**31)):
        with pytest.raises(ValueError, match="threads must be >= 1"):
            call(*args, bad)
    with pytest.raises(OverflowError):
        call(*args, 2**31)
    with pytest.raises(TypeError):
        call(*args, 1.5)
    with np.errstate(all="ignore"):
        one, many = call(*args, 1), call(*args, 2**31 - 1)
    for key in one:
        np.testing.assert_array_equal(one[key], many[key], err_msg=key)


SCARCE_MEMORY = textwrap.dedent("""
    import resource, sys
    import numpy as np
    from boundfit import Data, exp, model
    from boundfit.estimate.global_lsq import _Objective

    @model(inputs=["t"], params=["a", "b"])
    def decay(t, a, b):
        return a * exp(-b * t)
    t = np.linspace(0, 3, 200_000)      # a thread's Hessian scratch: about 170 MB
    obj = _Objective(decay, Data({"t": t}, y=2 * np.exp(-0.7 * t)))
    lo = np.random.default_rng(0).uniform([0, 0], [5, 3], (12, 2))
    hi, y = lo + 0.01, (obj.y_iv.lo.ravel(), obj.y_iv.hi.ravel())
    calls = {"bounds": lambda k: obj.tape.lsq_bounds(lo, hi, *y, k),
             "hessian": lambda k: obj.tape.lsq_hessian(lo, hi, 0.5 * (lo + hi), *y, k)}
    one = {name: call(1) for name, call in calls.items()}
    size = next(int(line.split()[1]) for line in open("/proc/self/status")
                if line.startswith("VmSize")) * 1024
    limit = size + (600 << 20)          # room for a few threads' scratch, not for 12
    resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
    for name, call in calls.items():
        many = call(64)
        assert all(np.array_equal(one[name][k], many[k], equal_nan=True) for k in many), name
    print("same")
""")


def test_threads_whose_memory_cannot_be_had_fall_back_to_fewer():
    """64 threads asked for over 12 boxes of 200000 measurements each (work for 12), with
    the address space capped 600 MiB above what the process holds: 12 threads' Hessian
    scratch (about 2 GB) cannot be had, a few can; the results are those of 1 thread."""
    status, out, err = run_limited([sys.executable, "-c", SCARCE_MEMORY], 60.0)
    assert status == 0 and out.strip() == "same", (status, out, err[-800:])


def test_two_searches_at_once_from_python_threads_equal_the_serial_ones():
    """The C calls release the GIL: two global_lsq calls (threads=2 each) running at the
    same time in two Python threads give the serial results, bit for bit."""
    names = ["exp", "domain_edges"]
    serial = {n: fingerprint(global_lsq(*PROBLEMS[n], threads=2, max_boxes=3000))
              for n in names}
    got: dict = {}
    errors: list = []

    def run(n):
        try:
            got[n] = fingerprint(global_lsq(*PROBLEMS[n], threads=2, max_boxes=3000))
        except BaseException as exc:                     # noqa: BLE001  (reported below)
            errors.append(exc)
    workers = [threading.Thread(target=run, args=(n,)) for n in names]
    for w in workers:
        w.start()
    for w in workers:
        w.join(60)
    assert not errors and got == serial


# --- rigour where threads meet numbers -------------------------------------------------------
def mp_S(t, y, a, b) -> mpmath.mpf:
    """S(a, b) of decay in 60-digit arithmetic from the doubles' exact values."""
    with mpmath.workdps(60):
        return sum((mpmath.mpf(float(yk)) - mpmath.mpf(float(a))
                    * mpmath.exp(-mpmath.mpf(float(b)) * mpmath.mpf(float(tk)))) ** 2
                   for tk, yk in zip(t, y))


def test_enclosure_with_two_threads_holds_the_mpmath_minimum():
    """A 6-point decay fit: the least-squares point found by LM and by a dense grid, S
    there in mpmath, is >= the enclosure's lower end (min S <= S(x)); the enclosure's upper
    end is not below it by more than rounding; S at the search's best point x, in mpmath,
    lies between the lower end and ``fun``."""
    t = np.array([0.0, 0.5, 1.0, 1.5, 2.0, 3.0])
    y = np.array([2.02, 1.38, 1.01, 0.69, 0.50, 0.24])
    res = global_lsq(decay, Data({"t": t}, y=y), {"a": (0, 5), "b": (0, 3)}, threads=2)
    assert res.status == "complete"
    grid = np.stack(np.meshgrid(np.linspace(0, 5, 201), np.linspace(0, 3, 201)), -1)
    S = ((y - grid[..., :1] * np.exp(-grid[..., 1:] * t)) ** 2).sum(-1)
    start = grid.reshape(-1, 2)[np.argmin(S)]
    best = least_squares(lambda p: y - p[0] * np.exp(-p[1] * t), start, method="lm",
                         xtol=1e-15, ftol=1e-15, gtol=1e-15).x
    s = mp_S(t, y, *best)
    lo, hi = mpmath.mpf(float(res.minimum.lo)), mpmath.mpf(float(res.minimum.hi))
    assert lo <= s, (lo, s)
    assert s <= hi * (1 + mpmath.mpf(1e-9)), (s, hi)
    s_x = mp_S(t, y, *res.x)                              # fun: an upper bound of S(x)
    assert lo <= s_x <= mpmath.mpf(float(res.fun)), (lo, s_x, res.fun)


# --- a cluster: global_lsq's threads on workers ----------------------------------------------
@pytest.fixture(scope="module")
def client():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as local, \
            distributed.Client(local) as c:
        yield c


@pytest.mark.parametrize("threads", [None, 2])
def test_distributed_global_lsq_with_threads_is_still_right(client, threads, monkeypatch):
    """On 2 single-threaded workers, threads None and 2 (no in-process head start, so the
    tasks do the search): complete, the enclosure meets the serial one's and holds S at the
    serial search's best point from above."""
    from boundfit.distributed import lsq
    monkeypatch.setattr(lsq, "LOCAL_SECONDS", 1e-9)   # 0 is "no limit"
    m, data, box = PROBLEMS["domain_edges"]
    serial = global_lsq(m, data, box, threads=1)
    res = global_lsq(m, data, box, threads=threads, client=client)
    assert res.status == serial.status == "complete"
    assert res.distributed is not None and res.distributed["tasks"] >= 1
    assert float(res.minimum.lo) <= float(serial.minimum.hi)
    assert float(serial.minimum.lo) <= float(res.minimum.hi)
    assert float(res.minimum.lo) <= serial.fun


def test_distributed_global_lsq_refuses_bad_threads_before_any_task(client):
    m, data, box = PROBLEMS["exp"]
    with mock.patch.object(client, "submit", side_effect=AssertionError("submitted")):
        for bad in (0, -2, 1.5, True):
            with pytest.raises(Invalid, match="threads"):
                global_lsq(m, data, box, threads=bad, client=client)


# --- addresses -------------------------------------------------------------------------------
NOT_ADDRESSES = ["", "   ", "udp://x:1", "inproc://x", "inproc://10.0.0.1/1/1",
                 "tls://127.0.0.1:1", "ws://127.0.0.1:1", "wss://127.0.0.1:1",
                 "tcp://", "tcp://host", "tcp://127.0.0.1:", "tcp://127.0.0.1:abc",
                 "tcp://127.0.0.1:-1", "tcp://127.0.0.1:0", "tcp://127.0.0.1:65536",
                 "tcp://[::1]", "tcp://:8786", "tcp://127.0.0.1:1:2", "tcp://[::1"]


@contextlib.contextmanager
def no_client_made():
    """distributed.Client replaced by a recorder that fails as an unreachable one would
    (OSError): the list of its calls. No real Client is started."""
    calls: list = []

    class Recorder:
        def __init__(self, *args, **kwargs):
            calls.append(args)
            raise OSError("a Client was made")
    with mock.patch.object(distributed, "Client", Recorder):
        yield calls


@contextlib.contextmanager
def listening(mode: str):
    """A plain TCP server on 127.0.0.1 (not Dask): "close" closes each connection at once,
    "silent" accepts and keeps it, never answering, "http" answers with HTTP error pages and
    closes. Yields its port."""
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(16)
    kept: list = []

    def serve():
        while True:
            try:
                conn, _ = server.accept()
            except OSError:
                return
            if mode == "http":
                with conn:
                    conn.sendall(b"HTTP/1.1 400 Bad Request\r\n\r\n" * 50)
            elif mode == "close":
                conn.close()
            else:
                kept.append(conn)
    threading.Thread(target=serve, daemon=True).start()
    try:
        yield server.getsockname()[1]
    finally:
        server.close()
        for conn in kept:
            conn.close()


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.parametrize("address", NOT_ADDRESSES)
def test_text_that_is_not_an_address_is_a_value_error_naming_it(client, address):
    """Through connect and cluster, three times each with a cluster open, no Client made."""
    with no_client_made() as calls:
        for _ in range(3):
            with pytest.raises(ValueError, match="not a scheduler address") as err:
                connect(address, timeout=1.0)
            assert repr(address) in str(err.value)
            with pytest.raises(ValueError, match="not a scheduler address"):
                with cluster(address, timeout=1.0):
                    pass
    assert calls == []
    assert client.submit(int, "7").result() == 7


@pytest.mark.parametrize("address", ["tcp://127.0.0.1:PORT", "127.0.0.1:PORT",
                                     "tcp://[::1]:1", "tcp://no-such-host.invalid:8786"])
def test_nobody_listening_is_unreachable_fast_and_no_client_made(client, address):
    address = address.replace("PORT", str(free_port()))
    with no_client_made() as calls:
        for _ in range(3):
            start = time.perf_counter()
            with pytest.raises(SchedulerUnreachable) as err:
                connect(address, timeout=2.0)
            if ".invalid" not in address:      # a name lookup is not bounded by the timeout
                assert time.perf_counter() - start < 12.0, "not within about the timeout (a hang)"
            assert address in str(err.value) and "within 2 s" in str(err.value)
            with pytest.raises(SchedulerUnreachable, match="within 2 s"):
                with cluster(address, timeout=2.0):
                    pass
    assert calls == []
    assert client.submit(int, "8").result() == 8


def test_a_server_that_closes_at_once_is_unreachable_every_time(client):
    """A real Client against a port that accepts and closes: SchedulerUnreachable within
    about the timeout, five times, and the open cluster still works after."""
    with listening("close") as port:
        for _ in range(5):
            start = time.perf_counter()
            with pytest.raises(SchedulerUnreachable, match=f"127.0.0.1:{port}"):
                connect(f"tcp://127.0.0.1:{port}", timeout=2.0)
            assert time.perf_counter() - start < 15.0          # a hang guard, not a timing
    assert client.submit(int, "9").result() == 9


def test_feasible_set_and_global_lsq_with_an_address_fail_plainly(client):
    t = np.linspace(0.0, 3.0, 8)
    data = Data({"t": t}, y=2 * np.exp(-0.7 * t), error=0.05)
    box = {"a": (0, 5), "b": (0, 3)}
    for _ in range(3):
        for address in ("tcp://127.0.0.1", f"tcp://127.0.0.1:{free_port()}"):
            want = SchedulerUnreachable if address.count(":") == 2 else ValueError
            with pytest.raises(want, match="scheduler"):
                feasible_set(decay, data, box, eps=0.1, client=address)
            with pytest.raises(want, match="scheduler"):
                global_lsq(decay, data, box, threads=2, client=address)
    assert client.submit(int, "10").result() == 10


@pytest.mark.parametrize("address", ["udp://127.0.0.1:PORT", "tls://127.0.0.1:PORT",
                                     "ws://127.0.0.1:PORT", "inproc://127.0.0.1/PORT/1"])
def test_another_scheme_with_a_listener_is_refused_before_a_client(client, address):
    """Was a FINDING (udp:// and tls:// where something listens passed the probe and
    started a Client that failed with Dask's own errors; inproc:// went straight to one):
    a ValueError naming the address, no Client made, three times, the cluster still up."""
    with listening("close") as port, no_client_made() as calls:
        address = address.replace("PORT", str(port))
        for _ in range(3):
            with pytest.raises(ValueError, match="boundfit connects to tcp://") as err:
                connect(address, timeout=1.0)
            assert not isinstance(err.value, SchedulerUnreachable)
            assert repr(address) in str(err.value)
    assert calls == []
    assert client.submit(int, "12").result() == 12


@pytest.mark.parametrize("timeout", [1e10, 86400.5, 1e300])
def test_a_huge_timeout_is_a_clear_error(timeout):
    """Was a FINDING: timeout=1e10 passed the check and the socket probe raised a bare
    OverflowError ('timestamp out of range for platform time_t')."""
    with no_client_made() as calls, pytest.raises(Invalid, match=r"^timeout \(seconds\)"):
        connect("tcp://127.0.0.1:1", timeout=timeout)
    assert calls == []


@pytest.mark.parametrize("mode, timeout, reason", [
    ("http", 2.0, "HTTP error pages, not Dask's framing (Dask reads the text as a frame "
                  "length: the reason given is MemoryError)"),
    ("silent", 1.0, "accepts and never answers")])
def test_a_server_that_is_no_scheduler_fails_each_time_and_leaves_nothing(client, mode,
                                                                         timeout, reason):
    """Three connects, with a cluster open, to a server that ``reason``:
    SchedulerUnreachable within about the timeout each time, no Client made, no probe
    thread left running after, and the cluster still works."""
    with listening(mode) as port, no_client_made() as calls:
        for _ in range(3):
            start = time.perf_counter()
            with pytest.raises(SchedulerUnreachable, match=f"within {timeout:g} s"):
                connect(f"tcp://127.0.0.1:{port}", timeout=timeout)
            assert time.perf_counter() - start < 12.0         # a hang guard
    assert calls == []
    deadline = time.perf_counter() + 2.0
    while time.perf_counter() < deadline and any(
            t.name == PROBE_THREAD for t in threading.enumerate()):
        time.sleep(0.05)
    assert not any(t.name == PROBE_THREAD for t in threading.enumerate())
    assert client.submit(int, "15").result() == 15


def test_the_real_scheduler_is_still_reached(client):
    """The probes let a real scheduler through: its address as given, without tcp:// and
    padded with blanks, each a working Client of its own."""
    address = client.scheduler.address
    for text in (address, address.replace("tcp://", ""), f"  {address}  "):
        other, owned = connect(text, timeout=5.0)
        try:
            assert owned and other.submit(int, "16").result() == 16
        finally:
            other.close()
    assert client.submit(int, "17").result() == 17


def test_a_worker_address_is_refused_plainly(client):
    """The tcp:// address of a Dask worker (not its scheduler: both are tcp://host:port) is a
    ValueError naming it and saying a Worker answers there, before any Client is made (was a
    FINDING: both probes passed, then a Client failed with Dask's bare "Worker.identity()
    got an unexpected keyword argument 'n_workers'"). distributed.Client is replaced by a
    recorder here, so that no failed Client start is left in this process."""
    worker = next(iter(client.scheduler_info()["workers"]))
    with no_client_made() as calls, pytest.raises(ValueError) as err:
        connect(worker, timeout=2.0)
    assert calls == [], "a Client was started for a worker's address"
    assert worker in str(err.value) and "Worker answers" in str(err.value), str(err.value)
    assert client.submit(int, "14").result() == 14


@pytest.mark.parametrize("port", ["+1", " 1", "\u0661", "0x1f", "1_0"])
def test_a_port_in_other_digits_is_not_an_address(port):
    """A port that int() reads but that is not written in the digits 0-9 ('+1', ' 1',
    Arabic-Indic one, '1_0') is not an address (was: taken as port 1 or 10)."""
    address = f"tcp://127.0.0.1:{port}"
    with no_client_made() as calls, pytest.raises(ValueError, match="not a scheduler") as err:
        connect(address, timeout=1.0)
    assert calls == [] and repr(address) in str(err.value), str(err.value)


SILENT_CONNECT = textwrap.dedent("""
    import socket, sys, threading, time
    from boundfit.distributed import SchedulerUnreachable, connect
    server = socket.socket(); server.bind(("127.0.0.1", 0)); server.listen(4)
    kept = []
    threading.Thread(target=lambda: [kept.append(server.accept()) for _ in range(4)],
                     daemon=True).start()
    start = time.perf_counter()
    try:
        connect(f"tcp://127.0.0.1:{server.getsockname()[1]}", timeout=1.0)
    except SchedulerUnreachable as exc:
        print("unreachable", round(time.perf_counter() - start, 2), exc, flush=True)
        sys.exit(0)
    sys.exit(1)
""")


def run_limited(argv: list, seconds: float) -> tuple[int | None, str, str]:
    """(exit status, stdout, stderr) of a subprocess; status None where it ran past
    ``seconds`` (then killed)."""
    with subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True) as proc:
        try:
            out, err = proc.communicate(timeout=seconds)
            return proc.returncode, out, err
        except subprocess.TimeoutExpired:
            proc.kill()
            out, err = proc.communicate()
            return None, out, err


def test_a_server_that_never_answers_is_unreachable_within_the_timeout():
    """Was a FINDING: the probe passed and distributed.Client waited for the handshake
    forever (over 300 s measured with timeout=2)."""
    status, out, err = run_limited([sys.executable, "-c", SILENT_CONNECT], 60.0)
    assert status == 0 and out.startswith("unreachable"), (status, out, err[-500:])


CLI_SILENT = textwrap.dedent("""
    import socket, sys, threading
    server = socket.socket(); server.bind(("127.0.0.1", 0)); server.listen(4)
    kept = []
    threading.Thread(target=lambda: [kept.append(server.accept()) for _ in range(4)],
                     daemon=True).start()
    import functools
    import boundfit.distributed as d
    d.cluster = functools.partial(d.cluster, timeout=1.0)   # the CLI's, 1 s not 10 s
    from boundfit.cli import main
    sys.exit(main(sys.argv[1:] + ["--scheduler",
                                  f"tcp://127.0.0.1:{server.getsockname()[1]}"]))
""")


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    t = np.linspace(0.0, 3.0, 12)
    y = 2.0 * np.exp(-0.7 * t)
    path = tmp_path_factory.mktemp("data") / "decay.csv"
    path.write_text("t,y\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y)))
    return path


def estimate_args(table, out, command: str = "estimate") -> list:
    extra = ["--error", "0.02", "--eps", "1e-2", "--no-plots"] if command == "estimate" else []
    return [command, "--model", "a*exp(-b*t)", "--data", str(table), "--input", "t",
            "--output", "y", "--param", "a=0:5", "--param", "b=0:3", *extra, "-q",
            "--out", str(out)]


def test_cli_against_a_server_that_never_answers_exits_2(table, tmp_path):
    """Was a FINDING (the handshake hang above, through the CLI); the CLI\'s connect
    timeout cut to 1 s here (10 s by default)."""
    out = tmp_path / "never"
    status, _, err = run_limited([sys.executable, "-c", CLI_SILENT,
                                  *estimate_args(table, out)], 60.0)
    assert status == 2 and len(err.strip().splitlines()) == 1, (status, err[-500:])
    assert not out.exists()


CLI_ADDRESSES = ["tcp://", "tcp://host", "tcp://127.0.0.1", "tcp://127.0.0.1:",
                 "tcp://127.0.0.1:abc", "tcp://127.0.0.1:-1", "tcp://127.0.0.1:65536",
                 "tcp://[::1]", "tcp://[::1]:1", "tcp://no-such-host.invalid:8786",
                 "tcp://127.0.0.1:FREE", "tls://127.0.0.1:FREE", "tcp://127.0.0.1:CLOSE",
                 "", "   "]


def test_cli_scheduler_addresses_exit_2_with_one_line(client, table, tmp_path, capsys):
    """boundfit estimate (and lsq) --scheduler ADDRESS, in this process with a cluster
    open, twice for each address: exit 2, one line on stderr, no Traceback, --out not
    created."""
    from boundfit.cli import main
    with listening("close") as closing:
        for k, address in enumerate(CLI_ADDRESSES * 2):
            address = address.replace("FREE", str(free_port())).replace("CLOSE", str(closing))
            out = tmp_path / "out"
            command = "lsq" if k % 3 == 2 else "estimate"
            status = main(estimate_args(table, out, command) + ["--scheduler", address])
            captured = capsys.readouterr()
            lines = captured.err.strip().splitlines()
            assert status == 2, (address, captured.err)
            assert len(lines) == 1 and "Traceback" not in captured.err, (address, lines)
            assert "--scheduler" in lines[0] or "scheduler at" in lines[0], (address, lines)
            assert not out.exists(), address
    assert client.submit(int, "11").result() == 11
