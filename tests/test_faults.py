"""Nothing lost under faults: real signals, kill -9, a full or read-only disk, concurrent
runs, outputs that would replace inputs, a closed stdout.

The signals are sent at moments read from the file system (the run's staging folder beside
--out and the files in it), not after fixed sleeps. After each, --out must hold one run's
complete set: the previous run's, byte for byte, or the new run's, whose summary.json
agrees with its paving.npz (same eps, same hull) and lists exactly the files present.
"""

from __future__ import annotations

import fcntl
import json
import os
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from boundfit import FeasibleSet
from boundfit.cli import main

MODEL = "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)"
BOUNDFIT = [sys.executable, "-m", "boundfit.cli"]
OLD_EPS, NEW_EPS = "1e-2", "1e-3"
INTERRUPTED = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGKILL: -signal.SIGKILL}
TIMEOUT = 120


def estimate_args(data: Path, out: Path, eps: str, *extra: str) -> list[str]:
    return ["estimate", "--model", MODEL, "--data", str(data), "--input", "theta",
            "--output", "x_c", "--error", "0.1", "--param", "L1=0:10", "--param", "L2=0:20",
            "--eps", eps, "--out", str(out), "-q", *extra]


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    rng = np.random.default_rng(5)
    theta = np.linspace(0.0, 2 * np.pi, 400, endpoint=False)
    x = 2 * np.cos(theta) + np.sqrt(36 - (2 * np.sin(theta)) ** 2) + rng.uniform(-0.1, 0.1,
                                                                                   400)
    path = tmp_path_factory.mktemp("data") / "crank.csv"
    path.write_text("theta,x_c\n" + "".join(f"{float(t)!r},{float(v)!r}\n"
                                            for t, v in zip(theta, x)))
    return path


@pytest.fixture(scope="module")
def previous_set(data, tmp_path_factory) -> Path:
    """A complete set from an earlier run (eps 1e-2), to copy into each test's --out."""
    out = tmp_path_factory.mktemp("prev") / "out"
    assert main(estimate_args(data, out, OLD_EPS)) == 0
    return out


@pytest.fixture
def out(previous_set, tmp_path) -> Path:
    target = tmp_path / "work" / "out"
    shutil.copytree(previous_set, target)
    return target


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def leftovers(out: Path) -> list[str]:
    return sorted(n for n in os.listdir(out.parent) if n not in (out.name, f".{out.name}.lock"))


def check_one_complete_set(out: Path) -> str:
    """--out holds one run's complete, consistent set; returns that run's eps."""
    summary = json.loads((out / "summary.json").read_text())
    assert sorted(os.listdir(out)) == sorted(summary["files"])
    fs = FeasibleSet.load(out / "paving.npz")
    assert fs.eps == summary["eps"]
    hull = fs.hull()
    assert {p: list(h) for p, h in hull.items()} == summary["hull"]
    for png in ("paving.png", "residuals.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    return repr(summary["problem"]["eps"])


def staging_holds(out: Path, name: str | None):
    """A condition: a staging folder of --out exists (and holds ``name``)."""
    def cond() -> bool:
        for entry in os.listdir(out.parent):
            if entry.startswith(f".{out.name}.tmp-"):
                try:
                    if name is None or name in os.listdir(out.parent / entry):
                        return True
                except FileNotFoundError:
                    continue
        return False
    return cond


def wait_until(proc: subprocess.Popen, cond, timeout: float = TIMEOUT) -> bool:
    """Poll until ``cond()`` (True) or the process ends first (False)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.001)
    raise AssertionError("the moment never came")


_SPAWNED: list[subprocess.Popen] = []


def spawn(args: list[str], **kw) -> subprocess.Popen:
    """``python -m boundfit.cli ARGS``, killed at the end of the test if still running."""
    proc = subprocess.Popen(BOUNDFIT + args, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)
    _SPAWNED.append(proc)
    return proc


@pytest.fixture(autouse=True)
def _kill_spawned():
    yield
    while _SPAWNED:
        proc = _SPAWNED.pop()
        if proc.poll() is None:
            proc.kill()
        proc.communicate()


MOMENTS = {                 # moment -> (condition factory, the run surely not yet switched in)
    "start-up": (lambda out: (lambda: True), True),
    "writing: paving.npz done, paving.png being drawn": (
        lambda out: staging_holds(out, "paving.npz"), True),
    "writing: paving.png done, residuals.png being drawn": (
        lambda out: staging_holds(out, "paving.png"), False),
}


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGKILL],
                         ids=["SIGINT", "SIGTERM", "SIGKILL"])
@pytest.mark.parametrize("moment", list(MOMENTS))
def test_a_signal_at_any_moment_leaves_one_complete_set(data, out, sig, moment):
    before = snapshot(out)
    make_cond, surely_before_switch = MOMENTS[moment]
    proc = spawn(estimate_args(data, out, NEW_EPS))
    reached = wait_until(proc, make_cond(out))
    if reached:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=TIMEOUT)
    interrupted = proc.returncode != 0
    if interrupted and moment != "start-up":
        assert proc.returncode == INTERRUPTED[sig], err
        if sig != signal.SIGKILL:
            assert err == "boundfit estimate: interrupted\n"
    if interrupted:
        assert snapshot(out) == before                       # the previous set, untouched
    else:
        assert check_one_complete_set(out) == repr(float(NEW_EPS))
    if reached and surely_before_switch:
        assert interrupted and snapshot(out) == before
    if sig != signal.SIGKILL:
        assert leftovers(out) == []
    else:                       # the next run completes, and cleans what kill -9 left behind
        assert main(estimate_args(data, out, NEW_EPS)) == 0
        assert check_one_complete_set(out) == repr(float(NEW_EPS)) and leftovers(out) == []


def test_sigterm_during_data_loading_is_a_clean_exit(data, out, monkeypatch, capsys):
    from boundfit.io import problem

    def load_and_get_terminated(*args, **kw):
        os.kill(os.getpid(), signal.SIGTERM)                 # a real signal, to this process
        time.sleep(30)                                       # interrupted by the handler
        pytest.fail("SIGTERM did not interrupt")

    monkeypatch.setattr(problem, "load_data", load_and_get_terminated)
    before, handler = snapshot(out), signal.getsignal(signal.SIGTERM)
    assert main(estimate_args(data, out, NEW_EPS)) == 143
    assert capsys.readouterr().err == "boundfit estimate: interrupted\n"
    assert snapshot(out) == before and leftovers(out) == []
    assert signal.getsignal(signal.SIGTERM) == handler             # restored after main()


def test_ctrl_c_during_data_loading_prints_interrupted(data, out, monkeypatch, capsys):
    from boundfit.io import problem

    def interrupted(*args, **kw):
        raise KeyboardInterrupt

    monkeypatch.setattr(problem, "load_data", interrupted)
    assert main(estimate_args(data, out, NEW_EPS)) == 130
    assert capsys.readouterr().err == "boundfit estimate: interrupted\n"


def test_two_concurrent_runs_leave_one_complete_set(data, out):
    procs = [spawn(estimate_args(data, out, eps)) for eps in (NEW_EPS, "2e-3")]
    results = [(p.wait(timeout=TIMEOUT), p.stderr.read()) for p in procs]
    for p in procs:
        p.stdout.close()
        p.stderr.close()
    assert any(rc == 0 for rc, _ in results), results
    for rc, err in results:
        assert rc == 0 or (rc == 2 and "another boundfit run is writing to it" in err), err
    eps = check_one_complete_set(out)
    assert eps in {repr(1e-3), repr(2e-3)} and leftovers(out) == []


def test_a_run_into_a_locked_folder_fails_before_any_work(data, out, capsys):
    before = snapshot(out)
    fd = os.open(out.parent / ".out.lock", os.O_RDWR | os.O_CREAT)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)       # as a run in progress holds it
        assert main(estimate_args(data, out, NEW_EPS)) == 2
    finally:
        os.close(fd)
    err = capsys.readouterr().err
    assert "another boundfit run is writing to it" in err and len(err.splitlines()) == 1
    assert snapshot(out) == before


@pytest.fixture
def tmpfs(tmp_path):
    """A small file system of our own (needs root and mount; skipped otherwise)."""
    mnt = tmp_path / "mnt"
    mnt.mkdir()
    if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=1m", "tmpfs", str(mnt)],
                      capture_output=True).returncode != 0:
        pytest.skip("cannot mount a tmpfs here")
    yield mnt
    subprocess.run(["umount", "-l", str(mnt)], capture_output=True)


def fill(folder: Path, leave: int) -> Path:
    """A file that fills the file system up to ``leave`` bytes."""
    st = os.statvfs(folder)
    filler = folder / "filler"
    with open(filler, "wb") as f:
        f.write(b"\0" * max(0, st.f_bavail * st.f_frsize - leave))
    return filler


@pytest.mark.parametrize("leave", [0, 24 << 10], ids=["full", "room-for-some-files"])
def test_a_full_disk_leaves_the_previous_set(data, tmpfs, capsys, leave):
    out = tmpfs / "out"
    assert main(estimate_args(data, out, OLD_EPS)) == 0
    before = snapshot(out)
    filler = fill(tmpfs, leave)
    capsys.readouterr()
    assert main(estimate_args(data, out, NEW_EPS)) == 2
    err = capsys.readouterr().err
    assert "No space left on device" in err and len(err.splitlines()) == 1, err
    assert snapshot(out) == before and leftovers(out) == ["filler"]
    filler.unlink()
    assert main(estimate_args(data, out, NEW_EPS)) == 0
    assert check_one_complete_set(out) == repr(1e-3)


def test_a_read_only_file_system_is_refused_before_any_work(data, tmpfs, capsys):
    out = tmpfs / "out"
    assert main(estimate_args(data, out, OLD_EPS)) == 0
    before = snapshot(out)
    if subprocess.run(["mount", "-o", "remount,ro", str(tmpfs)],
                      capture_output=True).returncode != 0:
        pytest.skip("cannot remount read-only")
    capsys.readouterr()
    assert main(estimate_args(data, out, NEW_EPS)) == 2
    err = capsys.readouterr().err
    assert "cannot use --out" in err and len(err.splitlines()) == 1, err
    assert snapshot(out) == before


@pytest.mark.parametrize("name", ["summary.json", "paving.npz", "paving.png", "residuals.png"])
@pytest.mark.parametrize("how", ["the file itself", "a symlink to it", "a hard link to it"])
def test_an_output_that_would_replace_the_data_is_refused(data, tmp_path, capsys, name, how):
    out = tmp_path / "d"
    out.mkdir()
    shutil.copy(data, out / name)
    given = {"the file itself": out / name, "a symlink to it": tmp_path / "link.csv",
             "a hard link to it": tmp_path / "hard.csv"}[how]
    if how == "a symlink to it":
        given.symlink_to(out / name)
    elif how == "a hard link to it":
        os.link(out / name, given)
    content = data.read_bytes()
    assert main(estimate_args(given, out, NEW_EPS)) == 2
    err = capsys.readouterr().err
    assert "would replace its input" in err and len(err.splitlines()) == 1, err
    assert (out / name).read_bytes() == content and os.listdir(out) == [name]


def test_a_config_among_the_outputs_is_refused(data, tmp_path, capsys):
    out = tmp_path / "d"
    out.mkdir()
    config = out / "summary.json"
    config.write_text(textwrap.dedent(f"""\
        model = "{MODEL}"
        data = "{data}"
        inputs = ["theta"]
        output = "x_c"
        error = 0.1
        eps = 1e-2
        out = "."
        [params]
        L1 = [0, 10]
        L2 = [0, 20]
        """))
    content = config.read_bytes()
    assert main(["estimate", "--config", str(config), "-q"]) == 2
    assert "would replace its input" in capsys.readouterr().err
    assert config.read_bytes() == content


def test_a_closed_stdout_is_a_normal_end(data, out):
    proc = spawn(estimate_args(data, out, NEW_EPS))
    proc.stdout.close()                                      # like `| head` that has quit
    err = proc.stderr.read()
    assert proc.wait(timeout=TIMEOUT) == 0, err
    assert err == ""
    check_one_complete_set(out)


@pytest.mark.parametrize("env, name", [({"PYTHONIOENCODING": "ascii"}, "résultats"),
                                       ({}, os.fsdecode(b"out\xff"))],
                         ids=["ascii-terminal", "undecodable-bytes"])
def test_a_file_name_stdout_cannot_encode_is_a_normal_end(data, tmp_path, env, name):
    out = tmp_path / name
    proc = subprocess.run(BOUNDFIT + estimate_args(data, out, NEW_EPS), capture_output=True,
                          env=dict(os.environ, **env), timeout=TIMEOUT)
    assert proc.returncode == 0, proc.stderr
    assert b"wrote 4 files to " in proc.stdout and proc.stderr == b""
    check_one_complete_set(out)


# -- boundfit reproduce ----------------------------------------------------------------------

def _stat(pid: int) -> list[str]:
    """State, parent pid, ... of a process from /proc ([] once it is gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return []


def children(pid: int) -> list[int]:
    return [int(p) for p in os.listdir("/proc") if p.isdigit()
            and _stat(int(p))[1:2] == [str(pid)]]


def alive(pid: int) -> bool:
    return _stat(pid)[:1] not in ([], ["Z"], ["X"])


def wait_for_workers(proc: subprocess.Popen, n: int) -> list[int]:
    """The pids of the ``n`` worker processes of ``proc``, once they all run."""
    deadline = time.monotonic() + TIMEOUT
    while time.monotonic() < deadline and proc.poll() is None:
        workers = children(proc.pid)
        if len(workers) >= n:
            return workers
        time.sleep(0.01)
    raise AssertionError(f"{n} workers never ran")


def wait_gone(pids: list[int], timeout: float = 30) -> list[int]:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline and any(alive(p) for p in pids):
        time.sleep(0.05)
    return [p for p in pids if alive(p)]


def read_until(stream, text: str) -> str:
    seen = ""
    for line in stream:
        seen += line
        if text in line:
            return seen
    raise AssertionError(f"{text!r} never came:\n{seen}")


@pytest.fixture
def previous_reproduction(tmp_path) -> Path:
    """A folder as a finished reproduction leaves it (report.md listed in summary.json)."""
    out = tmp_path / "repro"
    out.mkdir()
    (out / "report.md").write_text("# an earlier reproduction\n")
    (out / "summary.json").write_text(json.dumps({"files": {"report.md": "the report",
                                                            "summary.json": "numbers"}}))
    return out


linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"),
                                reason="/proc and PR_SET_PDEATHSIG")


@linux_only
def test_reproduce_sigterm_in_the_mse_study_stops_at_once(previous_reproduction):
    out = previous_reproduction
    before = snapshot(out)
    proc = spawn(["reproduce", "--out", str(out), "--quick", "--n", "8", "--runs", "100000",
                  "--jobs", "2"])                        # a study of half an hour at least
    read_until(proc.stderr, "(6/7) MSE study")
    workers = wait_for_workers(proc, 2)                      # the study's pool is at work
    proc.send_signal(signal.SIGTERM)
    _, err = proc.communicate(timeout=TIMEOUT)               # the study is cut short
    assert proc.returncode == 143, err
    assert err.splitlines()[-1] == "boundfit reproduce: interrupted" and "Traceback" not in err
    assert wait_gone(workers) == []                          # no orphaned workers
    assert snapshot(out) == before and leftovers(out) == []


MSE_STUDY = """
from boundfit.reproduce import Config, studies
cfg = Config.quick().with_options(n=8, runs=100_000, jobs=2)   # half an hour at least
studies.mse_study(cfg, progress=lambda k, n: print(f"runs: {k}/{n}", flush=True))
"""


@linux_only
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["SIGINT", "SIGKILL"])
def test_the_mse_pool_dies_with_its_parent(sig):
    proc = subprocess.Popen([sys.executable, "-c", MSE_STUDY], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    _SPAWNED.append(proc)
    read_until(proc.stdout, "runs: ")
    workers = wait_for_workers(proc, 2)
    proc.send_signal(sig)                                    # to the parent only
    out, err = proc.communicate(timeout=TIMEOUT)             # the study is cut short
    assert proc.returncode != 0
    if sig == signal.SIGINT:
        assert err.rstrip().endswith("KeyboardInterrupt")    # the parent's, nothing else
    assert wait_gone(workers) == []


def _report_mask_then_init(init, path, parent, mask):
    """An MSE worker's initializer `init` that first writes down the mask it was born with."""
    blocked = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    Path(path, str(os.getpid())).write_text(" ".join(str(int(s)) for s in sorted(blocked)))
    init(parent, mask)


@linux_only
def test_mse_workers_are_born_deaf_to_stop_signals(tmp_path, monkeypatch):
    """A SIGTERM sent to a worker before its initializer has run must wait for the
    worker's own handler (the forked parent's would raise Terminated, with a traceback):
    so workers start with SIGINT and SIGTERM blocked and let them in afterwards."""
    import functools
    import multiprocessing as mp
    from boundfit.reproduce import studies
    monkeypatch.setattr(studies, "_worker_init",
                        functools.partial(_report_mask_then_init, studies._worker_init,
                                          str(tmp_path)))
    before = signal.pthread_sigmask(signal.SIG_BLOCK, [])
    with studies._quiet_pool(mp.get_context("fork"), 2) as pool:
        masks = pool.map(_mask_now, range(4))
    born = [set(map(int, f.read_text().split())) for f in tmp_path.iterdir()]
    assert len(born) == 2 and all({signal.SIGINT, signal.SIGTERM} <= m for m in born)
    assert all(not {signal.SIGINT, signal.SIGTERM} & set(m) for m in masks)
    assert signal.pthread_sigmask(signal.SIG_BLOCK, []) == before     # the parent's again


def _mask_now(_):
    return [int(s) for s in signal.pthread_sigmask(signal.SIG_BLOCK, [])]


def test_reproduce_refuses_a_folder_with_foreign_files(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "thesis.tex").write_text("months of work")
    assert main(["reproduce", "--out", str(out), "--quick"]) == 2
    err = capsys.readouterr().err
    assert "did not write (thesis.tex)" in err and "--force" in err
    assert os.listdir(out) == ["thesis.tex"]


@pytest.mark.parametrize("size", ["abc", "4X", "-1", "0", "", "1e9", "9" * 400, "1e30T"])
def test_a_bad_max_memory_is_refused(data, tmp_path, capsys, size):
    with pytest.raises(SystemExit) as exc:
        main(estimate_args(data, tmp_path / "o", NEW_EPS, f"--max-memory={size}"))
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "--max-memory" in err and len(err.splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_max_memory_reaches_the_solver(data, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(estimate_args(data, out, "1e-4", "--max-memory", "1M", "--json")) == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["status"] == "budget_exhausted"             # stopped by the memory budget
    (l1lo, l1hi), (l2lo, l2hi) = summary["hull"]["L1"], summary["hull"]["L2"]
    assert l1lo <= 2 <= l1hi and l2lo <= 6 <= l2hi             # and still guaranteed
    assert main(estimate_args(data, out, "1e-4", "--max-memory", "4G", "--json")) == 0
    assert json.loads(capsys.readouterr().out)["status"] == "complete"


@pytest.mark.parametrize("option", ["--out", "--model-file"])
def test_an_overlong_path_is_a_clear_error(data, tmp_path, capsys, option):
    """A name over the file system's limit (255 bytes) is exit 2 with one line, for the
    output folder and for a model file alike (not an OSError traceback)."""
    long = str(tmp_path / ("x" * 300))
    args = estimate_args(data, tmp_path / "o", NEW_EPS)
    if option == "--out":
        args[args.index("--out") + 1] = long
    else:
        i = args.index("--model")
        args[i:i + 2] = ["--model-file", long + ".py:f"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "File name too long" in err and len(err.splitlines()) == 1


def test_a_model_file_that_is_not_a_regular_file(data, tmp_path, capsys):
    args = estimate_args(data, tmp_path / "o", NEW_EPS)
    i = args.index("--model")
    args[i:i + 2] = ["--model-file", "/dev/null:f"]
    assert main(args) == 2
    assert "is not a regular file" in capsys.readouterr().err
