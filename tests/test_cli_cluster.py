"""--scheduler / --local-workers of `boundfit estimate` and `boundfit lsq` (issue 15), through
the real command: the same results as in process, clear errors (exit 2) when the cluster
cannot be used. The runs against `dask scheduler` / `dask worker` processes are in
tests/test_distributed.py."""

import json
import subprocess
import sys

import numpy as np
import pytest

from boundfit.paving.result import FeasibleSet

SHIM = ("import sys; sys.modules['distributed'] = None; "
        "from boundfit.cli import main; sys.exit(main(sys.argv[1:]))")


@pytest.fixture(scope="module")
def table(tmp_path_factory):
    t = np.linspace(0.0, 3.0, 12)
    y = 2.0 * np.exp(-0.7 * t) + 0.01 * np.sin(7 * t)
    path = tmp_path_factory.mktemp("data") / "decay.csv"
    path.write_text("t,y\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(t, y)))
    return path


def args(command: str, data, *extra) -> list:
    base = [command, "--model", "a*exp(-b*t)", "--data", str(data), "--input", "t",
            "--output", "y", "--param", "a=0:5", "--param", "b=0:3", "--json", "-q"]
    if command == "estimate":
        base += ["--error", "0.02", "--eps", "1e-3", "--no-plots"]
    return base + list(extra)


def run(argv: list, shim: bool = False) -> subprocess.CompletedProcess:
    code = SHIM if shim else "import sys; from boundfit.cli import main; sys.exit(main())"
    return subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True,
                          timeout=300)


def test_local_workers_give_the_in_process_result(table, tmp_path):
    serial = run(args("estimate", table, "--out", str(tmp_path / "a")))
    local = run(args("estimate", table, "--out", str(tmp_path / "b"), "--local-workers", "2"))
    assert serial.returncode == 0 and local.returncode == 0, local.stderr
    a = FeasibleSet.load(tmp_path / "a" / "paving.npz")
    b = FeasibleSet.load(tmp_path / "b" / "paving.npz")

    def key(boxes):
        return np.lexsort(boxes.reshape(len(boxes), -1).T[::-1])

    for part in ("inner", "boundary"):
        x, y = getattr(a, part), getattr(b, part)
        np.testing.assert_array_equal(x[key(x)], y[key(y)])
    assert json.loads(local.stdout)["hull"] == json.loads(serial.stdout)["hull"]


def test_lsq_on_local_workers(table):
    serial = run(args("lsq", table))
    local = run(args("lsq", table, "--local-workers", "1"))
    assert serial.returncode == 0 and local.returncode == 0, local.stderr
    a, b = json.loads(serial.stdout), json.loads(local.stdout)
    assert a["minimum"] == b["minimum"]


def test_scheduler_and_local_workers_are_exclusive(table):
    proc = run(args("estimate", table, "--scheduler", "tcp://127.0.0.1:1",
                    "--local-workers", "2"))
    assert proc.returncode == 2 and "not allowed with argument" in proc.stderr


@pytest.mark.parametrize("command", ["estimate", "lsq"])
def test_without_dask_it_says_what_to_install(table, tmp_path, command):
    proc = run(args(command, table, "--out", str(tmp_path / "o"), "--local-workers", "2"),
               shim=True)
    assert proc.returncode == 2, proc.stderr
    assert "pip install 'boundfit[dask]'" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "o").exists()


def test_without_dask_in_process_runs_as_before(table):
    proc = run(args("estimate", table), shim=True)
    assert proc.returncode == 0, proc.stderr
