"""Ctrl-C (SIGINT) and SIGTERM while ``boundfit estimate`` writes its outputs, through a
real subprocess: the solve's result (paving.npz) is written first, and the output folder
then holds the previous run's complete set, untouched (exit 130, or 143), never a mix.

The test hook BOUNDFIT_TEST_WRITE_DELAY makes the command wait before each file, so that
the signal surely lands while it writes; it changes nothing else (checked here too)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from boundfit import FeasibleSet
from boundfit.io.estimate_files import WRITE_DELAY_ENV

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "slider_crank.csv"
MODEL = "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)"
TIMEOUT = 120
ORDER = ["paving.npz", "paving.png", "residuals.png", "summary.json"]


def args(out: Path, eps: str) -> list[str]:
    return [sys.executable, "-m", "boundfit.cli", "estimate", "--model", MODEL, "--data",
            str(EXAMPLE), "--input", "theta", "--output", "x_c", "--error", "0.1",
            "--param", "L1=0:10", "--param", "L2=0:20", "--eps", eps, "--out", str(out)]


def spawn(out: Path, eps: str, delay: float) -> subprocess.Popen:
    env = dict(os.environ, **{WRITE_DELAY_ENV: str(delay)})
    return subprocess.Popen(args(out, eps), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env)


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def staging(out: Path) -> list[str] | None:
    """The files written in the run's staging folder beside ``out`` (not those being
    written: hidden temporary files; None while there is no staging folder)."""
    for entry in os.listdir(out.parent):
        if entry.startswith(f".{out.name}.tmp-"):
            try:
                return sorted(n for n in os.listdir(out.parent / entry) if n[0] != ".")
            except FileNotFoundError:
                return None
    return None


def wait_for(proc: subprocess.Popen, cond, timeout: float = TIMEOUT):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        value = cond()
        if value:
            return value
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.002)
    raise AssertionError("the moment never came")


@pytest.fixture
def previous(tmp_path) -> Path:
    """An output folder holding a complete earlier run (eps 0.05)."""
    out = tmp_path / "out"
    proc = subprocess.run(args(out, "0.05"), capture_output=True, text=True, timeout=TIMEOUT)
    assert proc.returncode == 0, proc.stderr
    return out


@pytest.mark.parametrize("sig, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)],
                         ids=["SIGINT", "SIGTERM"])
@pytest.mark.parametrize("written", [1, 2, 3], ids=["npz", "npz+paving", "npz+both-png"])
def test_a_signal_while_writing_leaves_the_previous_set(previous, sig, status, written):
    before = snapshot(previous)
    proc = spawn(previous, "0.02", delay=0.6)
    files = wait_for(proc, lambda: (lambda f: f if f and len(f) >= written else None)(
        staging(previous)))
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=TIMEOUT)
    assert proc.returncode == status, err
    assert err == "boundfit estimate: interrupted\n"
    assert files == sorted(ORDER[:written])           # the solve's result came first
    assert snapshot(previous) == before               # the earlier run's set, untouched
    assert sorted(os.listdir(previous.parent)) == [".out.lock", "out"]   # nothing left over


def test_the_delay_hook_changes_nothing_but_the_time(tmp_path):
    slow, fast = tmp_path / "slow", tmp_path / "fast"
    p1 = spawn(slow, "0.02", delay=0.05)
    p2 = spawn(fast, "0.02", delay=0.0)
    for p in (p1, p2):
        _, err = p.communicate(timeout=TIMEOUT)
        assert p.returncode == 0, err
    a, b = (json.loads((d / "summary.json").read_text()) for d in (slow, fast))
    for key in ("hull", "boxes", "prediction_band", "inconsistent_measurements", "files"):
        assert a[key] == b[key], key
    fa, fb = FeasibleSet.load(slow / "paving.npz"), FeasibleSet.load(fast / "paving.npz")
    assert np.array_equal(fa.inner, fb.inner) and np.array_equal(fa.boundary, fb.boundary)
    assert sorted(os.listdir(slow)) == sorted(ORDER)


def test_the_run_after_an_interrupted_one_completes(previous):
    proc = spawn(previous, "0.02", delay=0.6)
    wait_for(proc, lambda: staging(previous))
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=TIMEOUT)
    again = subprocess.run(args(previous, "0.02"), capture_output=True, text=True,
                           timeout=TIMEOUT)
    assert again.returncode == 0, again.stderr
    summary = json.loads((previous / "summary.json").read_text())
    assert summary["problem"]["eps"] == 0.02 and sorted(summary["files"]) == sorted(ORDER)


def test_ctrl_c_twice_while_writing_leaves_nothing_behind(previous):
    before = snapshot(previous)
    proc = spawn(previous, "0.02", delay=0.6)
    wait_for(proc, lambda: staging(previous))
    proc.send_signal(signal.SIGINT)
    time.sleep(0.01)
    if proc.poll() is None:
        proc.send_signal(signal.SIGINT)               # while it cleans up after the first
    _, err = proc.communicate(timeout=TIMEOUT)
    # 130, or killed by the second SIGINT when it came after the first was handled
    assert proc.returncode in (130, -signal.SIGINT), err
    assert snapshot(previous) == before
    assert sorted(os.listdir(previous.parent)) == [".out.lock", "out"]
