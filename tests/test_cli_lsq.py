"""Issue 16, least squares without a feasible set: ``boundfit lsq`` (and global_lsq) need
no error bound. Through the real command (``boundfit.cli.main``) on files in tmp_path; the
oracle is the exact least-squares line of the decimal data (rational arithmetic)."""

from __future__ import annotations

import json
import math
from fractions import Fraction
from pathlib import Path

import pytest

from boundfit import Data, global_lsq, model
from boundfit.cli import main
from boundfit.estimate.global_lsq import GlobalLSQResult
from terminal import stderr_on_a_terminal

T = ["0", "0.5", "1", "1.5", "2", "2.5"]
Y = ["1.02", "1.49", "2.03", "2.47", "3.01", "3.52"]
LINE = ["--model", "a*t + b", "--input", "t", "--output", "y", "--param", "a=0:3",
        "--param", "b=-1:2"]


def exact_fit() -> tuple[Fraction, Fraction, Fraction]:
    """(a, b, S) of the least-squares line through the exact decimal data."""
    t, y = [Fraction(v) for v in T], [Fraction(v) for v in Y]
    n, st, sy = len(t), sum(t), sum(y)
    stt, sty = sum(v * v for v in t), sum(u * v for u, v in zip(t, y))
    a = (n * sty - st * sy) / (n * stt - st * st)
    b = (sy - a * st) / n
    return a, b, sum((v - a * u - b) ** 2 for u, v in zip(t, y))


def data_file(tmp_path: Path) -> Path:
    path = tmp_path / "d.csv"
    path.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T, Y)))
    return path


def lsq(capsys, *args: str) -> tuple[int, str, str]:
    status = main(["lsq", *args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_lsq_needs_no_error_bound_and_encloses_the_exact_fit(tmp_path, capsys):
    out = tmp_path / "fit"
    status, printed, err = lsq(capsys, "--data", str(data_file(tmp_path)), *LINE, "--out",
                               str(out), "-q")
    assert status == 0, err
    assert {p.name for p in out.iterdir()} == {"summary.json", "lsq.npz"}
    s = json.loads((out / "summary.json").read_text())
    a, b, smin = exact_fit()
    lo, hi = s["minimum"]
    assert Fraction(lo) <= smin <= Fraction(hi) and s["status"] == "complete"
    assert hi - lo <= 1e-8 * hi                                    # the default rtol
    for name, value in (("a", a), ("b", b)):
        h_lo, h_hi = s["minimizers_hull"][name]
        assert Fraction(h_lo) <= value <= Fraction(h_hi)
    assert s["problem"]["error"] is None and s["files"] == ["summary.json", "lsq.npz"]
    assert s["command"][:2] == ["boundfit", "lsq"]
    saved = GlobalLSQResult.load(out / "lsq.npz")
    assert float(saved.minimum.lo) == lo and float(saved.minimum.hi) == hi
    assert "minimum sum of squares in" in printed and f"wrote 2 files to {out}" in printed


def test_lsq_without_out_prints_and_writes_nothing(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    status, printed, _ = lsq(capsys, "--data", str(data_file(tmp_path)), *LINE, "--json")
    assert status == 0
    s = json.loads(printed)
    assert s["files"] == [] and s["status"] == "complete"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.csv"]


def test_an_error_bound_changes_nothing(tmp_path, capsys):
    """Least squares does not use the bound: the same minimum with or without --error."""
    runs = []
    for extra in ([], ["--error", "0.1"]):
        status, printed, err = lsq(capsys, "--data", str(data_file(tmp_path)), *LINE,
                                   "--json", *extra)
        assert status == 0, err
        runs.append(json.loads(printed))
    assert runs[0]["minimum"] == runs[1]["minimum"]
    assert runs[0]["minimizers_hull"] == runs[1]["minimizers_hull"]


def test_tolerances_and_budget(tmp_path, capsys):
    path = str(data_file(tmp_path))
    status, printed, _ = lsq(capsys, "--data", path, *LINE, "--json", "--rtol", "0.5")
    loose = json.loads(printed)
    assert status == 0 and loose["rtol"] == 0.5
    hi = loose["minimum"][1]
    assert hi - loose["minimum"][0] <= 0.5 * hi
    _, _, smin = exact_fit()
    model_exp = ["--model", "a*exp(-b*t)", "--input", "t", "--output", "y", "--param",
                 "a=0:10", "--param", "b=-2:2"]
    status, printed, _ = lsq(capsys, "--data", path, *model_exp, "--json", "--max-boxes",
                             "3", "--rtol", "1e-12")
    budget = json.loads(printed)
    assert status == 0 and budget["status"] == "budget_exhausted" and budget["n_boxes"] <= 3
    assert budget["minimum"][0] <= budget["minimum"][1]
    status, printed, _ = lsq(capsys, "--data", path, *LINE, "--json", "--tol", "1e-3",
                             "--rtol", "0")
    tight = json.loads(printed)
    assert status == 0 and tight["minimum"][1] - tight["minimum"][0] <= 1e-3
    assert Fraction(tight["minimum"][0]) <= smin <= Fraction(tight["minimum"][1])


@pytest.mark.parametrize("args, message", [
    (["--max-boxes", "0"], "--max-boxes: must be an integer between 1 and"),
    (["--rtol", "-1"], "--rtol: must be a finite number >= 0"),
    (["--tol", "nan"], "--tol: must be a finite number >= 0"),
    (["--tol", "0", "--rtol", "0"], "give a positive tol or rtol"),
    (["--eps", "1e-3"], "unrecognized arguments: --eps"),
    (["--outliers", "1"], "unrecognized arguments: --outliers"),
])
def test_bad_solver_options(tmp_path, capsys, args, message):
    """Exit status 2 and one line naming the problem (argparse's own errors exit through
    SystemExit, as for every subcommand)."""
    try:
        status = main(["lsq", "--data", str(data_file(tmp_path)), *LINE, *args])
    except SystemExit as exc:
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2 and message in err and "Traceback" not in err


def test_interval_data_are_refused(tmp_path, capsys):
    path = tmp_path / "i.csv"
    path.write_text("t,lo,hi\n0,0.9,1.1\n1,1.9,2.1\n2,2.9,3.1\n")
    status, _, err = lsq(capsys, "--data", str(path), "--model", "a*t + b", "--input", "t",
                         "--lo-column", "lo", "--hi-column", "hi", "--param", "a=0:3",
                         "--param", "b=-1:2", "--out", str(tmp_path / "o"))
    assert status == 2 and "needs point measurements" in err
    assert not (tmp_path / "o").exists()


def test_lsq_from_a_config_without_an_error(tmp_path, capsys):
    data_file(tmp_path)
    (tmp_path / "p.toml").write_text('model = "a*t + b"\ndata = "d.csv"\ninputs = "t"\n'
                                     'output = "y"\nout = "fit"\n'
                                     '[params]\na = [0, 3]\nb = [-1, 2]\n')
    status, _, err = lsq(capsys, "--config", str(tmp_path / "p.toml"), "-q")
    assert status == 0, err
    s = json.loads((tmp_path / "fit" / "summary.json").read_text())
    _, _, smin = exact_fit()
    assert Fraction(s["minimum"][0]) <= smin <= Fraction(s["minimum"][1])


def test_library_global_lsq_takes_data_without_error():
    """Data(inputs, y): the same enclosure as with an error bound (it plays no part)."""
    @model(inputs=["t"], params=["a", "b"])
    def line(t, a, b):
        return a * t + b
    t = [float(v) for v in T]
    box = {"a": (0, 3), "b": (-1, 2)}
    bare = global_lsq(line, Data({"t": t}, y=[float(v) for v in Y]), box)
    bounded = global_lsq(line, Data({"t": t}, y=[float(v) for v in Y], error=0.1), box)
    assert (float(bare.minimum.lo), float(bare.minimum.hi)) == \
        (float(bounded.minimum.lo), float(bounded.minimum.hi))
    assert math.isfinite(bare.fx) and bare.status == "complete"


def test_estimate_global_lsq_message_needs_no_error_bound(tmp_path, capsys):
    path = tmp_path / "i.csv"
    path.write_text("t,lo,hi\n0,0.9,1.1\n1,1.9,2.1\n")
    status = main(["estimate", "--data", str(path), "--model", "a*t + b", "--input", "t",
                   "--lo-column", "lo", "--hi-column", "hi", "--param", "a=0:3", "--param",
                   "b=-1:2", "--global-lsq", "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert status == 2 and "--global-lsq needs point measurements (--output)" in err
    assert "error bound" not in err


def test_lsq_progress_on_a_terminal_uses_the_one_reporter(tmp_path):
    """On a pty, `boundfit lsq` shows the search's counters on one live line (the shared
    reporter, boundfit.io.progress), ended by a newline; -q shows nothing."""
    path = data_file(tmp_path)
    for quiet in (False, True):
        code, text = stderr_on_a_terminal(["lsq", "--data", str(path), *LINE,
                                           *["-q"] * quiet])
        assert code == 0
        if quiet:
            assert text == ""
        else:
            assert "\r" in text and "global least squares:" in text and "minimum in [" in text
            assert text.endswith("\n")


def test_a_vector_model_needs_no_error_bound_either(tmp_path, capsys):
    """Least squares of a tuple model (u = a t, v = b t) from data without an error bound:
    the minimisers are the two separate least-squares slopes (exact rational oracle)."""
    u = ["0.1", "0.22", "0.29", "0.41"]
    v = ["1.1", "1.9", "3.2", "3.9"]
    t = ["1", "2", "3", "4"]
    path = tmp_path / "uv.csv"
    path.write_text("t,u,v\n" + "".join(f"{a},{b},{c}\n" for a, b, c in zip(t, u, v)))
    code = main(["lsq", "--model", "(a*t, b*t)", "--data", str(path), "--input", "t",
                 "--output", "u,v", "--param", "a=0:1", "--param", "b=0:2", "--json", "-q"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0 and out["status"] == "complete"
    tt = [Fraction(x) for x in t]
    for name, col in (("a", u), ("b", v)):
        slope = sum(a * Fraction(b) for a, b in zip(tt, col)) / sum(a * a for a in tt)
        lo, hi = out["minimizers_hull"][name]
        assert Fraction(lo) <= slope <= Fraction(hi)
