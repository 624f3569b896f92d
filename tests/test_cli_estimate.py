"""``boundfit estimate`` through the real command (subprocess): results, files, and every
bad-input case of the issue (exit status 2, one clear line on stderr, nothing written)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from boundfit import FeasibleSet
from boundfit.cli import main

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "slider_crank.csv"
MODEL = "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)"
FILES = {"summary.json", "paving.npz", "paving.png", "residuals.png"}


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "boundfit.cli", "estimate", *map(str, args)],
                          capture_output=True, text=True, timeout=120, cwd=cwd)


def rows(n=12, seed=0, noise=0.1):
    rng = np.random.default_rng(seed)
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    x = 2 * np.cos(theta) + np.sqrt(36 - (2 * np.sin(theta)) ** 2)
    return [float(t) for t in theta], [float(v) for v in x + rng.uniform(-noise, noise, n)]


@pytest.fixture
def csv(tmp_path):
    theta, y = rows()
    p = tmp_path / "m.csv"
    p.write_text("theta,x_c,err\n" + "".join(f"{t!r},{v!r},0.1\n" for t, v in zip(theta, y)))
    return p


def base(data, out, *extra, model=MODEL):
    return ["--model", model, "--data", data, "--input", "theta", "--output", "x_c",
            "--error", "0.1", "--param", "L1=0:10", "--param", "L2=0:20", "--eps", "1e-2",
            "--out", out, *extra]


def check_ok(proc, out):
    assert proc.returncode == 0, proc.stderr
    assert {p.name for p in out.iterdir()} == FILES
    return json.loads((out / "summary.json").read_text())


def test_example_csv_contains_true_parameters(tmp_path):
    out = tmp_path / "res"
    proc = run(*base(EXAMPLE, out))
    s = check_ok(proc, out)
    assert s["status"] == "complete" and not s["empty"]
    (l1lo, l1hi), (l2lo, l2hi) = s["hull"]["L1"], s["hull"]["L2"]
    assert l1lo <= 2.0 <= l1hi and l2lo <= 6.0 <= l2hi
    assert s["n_measurements"] == 40
    assert s["problem"]["model"] == MODEL and s["problem"]["params"]["L1"] == [0.0, 10.0]
    assert set(s["versions"]) >= {"boundfit", "python", "numpy"}
    assert s["boxes"]["outer"] == s["boxes"]["inner"] + s["boxes"]["boundary"] > 0
    assert "L1" in proc.stdout and "L2" in proc.stdout and "complete" in proc.stdout
    assert proc.stderr == ""                       # no progress bar when not a TTY
    res = FeasibleSet.load(out / "paving.npz")
    assert res.hull()["L1"] == tuple(s["hull"]["L1"])
    assert not list(out.glob(".*.tmp"))


def test_json_tsv_error_column_input_error(tmp_path, csv):
    tsv = tmp_path / "m.tsv"
    tsv.write_text(csv.read_text().replace(",", "\t"))
    out = tmp_path / "o"
    proc = run("--model", MODEL, "--data", tsv, "--input", "theta", "--output", "x_c",
               "--error-column", "err", "--input-error", "1e-4", "--param", "L1=0:10",
               "--param", "L2=0:20", "--eps", "1e-2", "--out", out, "--json")
    s = check_ok(proc, out)
    assert json.loads(proc.stdout) == s
    assert s["hull"]["L1"][0] <= 2.0 <= s["hull"]["L1"][1]
    assert s["problem"]["input_error"] == 1e-4


def test_interval_columns_and_toml(tmp_path):
    theta, y = rows()
    data = tmp_path / "iv.csv"
    data.write_text("theta,lo,hi\n" + "".join(f"{t!r},{v - 0.1!r},{v + 0.1!r}\n"
                                              for t, v in zip(theta, y)))
    cfg = tmp_path / "problem.toml"
    cfg.write_text(f'model = "{MODEL}"\ndata = "iv.csv"\ninputs = ["theta"]\n'
                   'lo_column = "lo"\nhi_column = "hi"\neps = 1e-2\nout = "res"\n'
                   '[params]\nL1 = [0, 10]\nL2 = [0, 20]\n')
    proc = run("--config", cfg)
    s = check_ok(proc, tmp_path / "res")
    assert s["hull"]["L2"][0] <= 6.0 <= s["hull"]["L2"][1]


def test_model_file_decorated_and_plain(tmp_path, csv):
    mf = tmp_path / "mymodel.py"
    mf.write_text("from boundfit import model, sqrt, cos, sin\n"
                  "@model(inputs=['theta'], params=['L1', 'L2'])\n"
                  "def xc(theta, L1, L2):\n"
                  "    return L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)\n"
                  "def plain(theta, L1, L2):\n"
                  "    return L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)\n")
    for func in ("xc", "plain"):
        out = tmp_path / func
        args = base(csv, out)
        args[0:2] = ["--model-file", f"{mf}:{func}"]
        s = check_ok(run(*args), out)
        assert s["hull"]["L1"][0] <= 2.0 <= s["hull"]["L1"][1]


def test_empty_set_is_success_and_stated(tmp_path, csv):
    out = tmp_path / "o"
    proc = run(*base(csv, out)[:-2], "--out", out, "--param", "L1=5:6", "--param", "L2=0:1")
    assert proc.returncode == 2                   # duplicated --param: a bad input
    proc = run("--model", MODEL, "--data", csv, "--input", "theta", "--output", "x_c",
               "--error", "0.1", "--param", "L1=5:6", "--param", "L2=10:11", "--eps", "1e-2",
               "--out", out)
    s = check_ok(proc, out)
    assert s["empty"] and s["hull"] == {"L1": None, "L2": None}
    assert "EMPTY" in proc.stdout and "proved" in proc.stdout


def test_three_parameters_pairs_plot(tmp_path, csv):
    out = tmp_path / "o"
    proc = run("--model", "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2) + c",
               "--data", csv, "--input", "theta", "--output", "x_c", "--error", "0.1",
               "--param", "L1=1.5:2.5", "--param", "L2=5.5:6.5", "--param", "c=-0.2:0.2",
               "--eps", "5e-2", "--max-boxes", "20000", "--out", out)
    s = check_ok(proc, out)
    assert s["params"] == ["L1", "L2", "c"]
    assert (out / "paving.png").stat().st_size > 1000


def test_global_lsq(tmp_path, csv):
    out = tmp_path / "o"
    proc = run(*base(csv, out, "--global-lsq"))
    s = check_ok(proc, out)
    g = s["global_lsq"]
    assert g["status"] == "complete" and g["minimum"][0] <= g["minimum"][1]
    for name, truth in (("L1", 2.0), ("L2", 6.0)):
        lo, hi = g["minimizers_hull"][name]
        assert lo <= g["x"][name] + 1e-9 and g["x"][name] - 1e-9 <= hi
        assert abs(g["x"][name] - truth) < 0.2          # noise 0.1 on 12 angles
    assert "global least squares (complete)" in proc.stdout


def test_global_lsq_needs_point_data(tmp_path):
    out = tmp_path / "o"
    data = _write(tmp_path, "i.csv", "theta,lo,hi\n0,7.9,8.1\n1,6.5,6.9\n2,4.9,5.3\n")
    proc = run("--model", MODEL, "--data", data, "--input", "theta", "--lo-column", "lo",
               "--hi-column", "hi", "--param", "L1=0:10", "--param", "L2=0:20",
               "--global-lsq", "--out", out)
    assert proc.returncode == 2 and "--global-lsq needs point measurements" in proc.stderr
    assert not out.exists()


def _write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return p


BAD = {
    "missing file": (lambda t, c: base(t / "nope.csv", t / "o"), "not found"),
    "missing column": (lambda t, c: base(_write(t, "a.csv", "theta,y\n0,1\n1,2\n"), t / "o"),
                       "no column 'x_c'"),
    "non-numeric cell": (lambda t, c: base(_write(t, "a.csv", "theta,x_c\n0,8\n1,abc\n"),
                                           t / "o"), "not a number: 'abc'"),
    "empty cell": (lambda t, c: base(_write(t, "a.csv", "theta,x_c\n0,8\n1,\n"), t / "o"),
                   "empty cell"),
    "nan value": (lambda t, c: base(_write(t, "a.csv", "theta,x_c\n0,8\n1,nan\n"), t / "o"),
                  "not a finite number"),
    "inf value": (lambda t, c: base(_write(t, "a.csv", "theta,x_c\n0,inf\n1,7\n"), t / "o"),
                  "not a finite number"),
    "lo > hi": (lambda t, c: ["--model", MODEL, "--data",
                              _write(t, "a.csv", "theta,lo,hi\n0,7.9,8.1\n1,7.5,7.4\n"),
                              "--input", "theta", "--lo-column", "lo", "--hi-column", "hi",
                              "--param", "L1=0:10", "--param", "L2=0:20", "--out", t / "o"],
                "line 3: lo > hi"),
    "negative error bound": (lambda t, c: base(c, t / "o")[:8] + ["--error", "-0.5"]
                             + base(c, t / "o")[10:],
                             "error bound must be a finite number >= 0, got -0.5"),
    "negative error in column": (
        lambda t, c: ["--model", MODEL, "--data",
                      _write(t, "a.csv", "theta,x_c,err\n0,8,0.1\n1,7,-0.1\n"), "--input",
                      "theta", "--output", "x_c", "--error-column", "err", "--param",
                      "L1=0:10", "--param", "L2=0:20", "--out", t / "o"],
        "negative error bound"),
    "empty csv": (lambda t, c: base(_write(t, "a.csv", ""), t / "o"), "empty"),
    "header only": (lambda t, c: base(_write(t, "a.csv", "theta,x_c\n"), t / "o"),
                    "no data rows"),
    "duplicated parameter": (lambda t, c: base(c, t / "o", "--param", "L1=0:3"),
                             "duplicated parameter 'L1'"),
    "inverted range": (lambda t, c: [a if a != "L2=0:20" else "L2=20:0"
                                     for a in base(c, t / "o")], "inverted"),
    "eps zero": (lambda t, c: [a if a != "1e-2" else "0" for a in base(c, t / "o")],
                 "--eps must be a finite number > 0, got 0"),
    "eps negative": (lambda t, c: [a if a != "1e-2" else "-1e-3" for a in base(c, t / "o")],
                     "--eps must be a finite number > 0, got -0.001"),
    "undefined name": (lambda t, c: base(c, t / "o", model="L1*cos(theta) + L3"),
                       "undefined name 'L3' (not a declared input or parameter: L1, L2, "
                       "theta) at column 17"),
    "unknown function": (lambda t, c: base(c, t / "o", model="L1*sec(theta) + L2"),
                         "unknown function 'sec'"),
    "attribute access": (lambda t, c: base(c, t / "o", model="L1*os.system(theta) + L2"),
                         "'os.system'"),
    "dunder import": (lambda t, c: base(c, t / "o", model="__import__('os') + L1 + L2"),
                      "unknown function '__import__'"),
    "lambda": (lambda t, c: base(c, t / "o", model="(lambda: L1)() + L2"), "not allowed"),
    "bad toml": (lambda t, c: ["--config", _write(t, "p.toml", "model = [\n")], "not valid TOML"),
    "unknown toml key": (lambda t, c: ["--config", _write(t, "p.toml", "modle = 'x'\n")],
                         "unknown key 'modle'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input(tmp_path, csv, case):
    make, expected = BAD[case]
    proc = run(*make(tmp_path, csv))
    assert proc.returncode == 2, (proc.stdout, proc.stderr)
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("boundfit estimate: error: "), proc.stderr
    assert expected in lines[0]
    assert "Traceback" not in proc.stderr and proc.stdout == ""
    assert not (tmp_path / "o").exists()
    assert not list(tmp_path.rglob("*.tmp"))


def test_out_is_a_file(tmp_path, csv):
    f = tmp_path / "o"
    f.write_text("x")
    proc = run(*base(csv, f))
    assert proc.returncode == 2 and "not a folder" in proc.stderr


def test_demo_and_reproduce_help_still_work():
    proc = subprocess.run([sys.executable, "-m", "boundfit.cli", "--help"], capture_output=True,
                          text=True, timeout=60)
    assert proc.returncode == 0 and "estimate" in proc.stdout and "reproduce" in proc.stdout
    proc = subprocess.run([sys.executable, "-m", "boundfit.cli", "estimate", "--help"],
                          capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and "examples:" in proc.stdout


def test_a_param_the_model_does_not_use_is_an_error(tmp_path, capsys):
    """Issue 16: --param q for a model without q is refused, naming q, before any work."""
    data = tmp_path / "d.csv"
    data.write_text("t,y\n1,1\n2,2.1\n")
    out = tmp_path / "o"
    assert main(["estimate", "--model", "p*t", "--data", str(data), "--input", "t",
                 "--output", "y", "--error", "0.1", "--param", "p=0:2", "--param", "q=0:1",
                 "--out", str(out)]) == 2
    assert "['q'] do not occur in the model" in capsys.readouterr().err
    assert not out.exists()


def test_the_default_eps_is_relative_to_each_range(tmp_path, capsys):
    """Issue 16: without --eps every parameter gets 0.1 % of its own range (the help and
    docs/cli.md say so); --eps 1% and NAME=EPS change it."""
    data = tmp_path / "d.csv"
    data.write_text("t,y\n0,1\n1,2.1\n2,2.9\n")
    args = ["--model", "a*t + b", "--data", str(data), "--input", "t", "--output", "y",
            "--error", "0.2", "--param", "a=0:3", "--param", "b=-10:10", "-q", "--no-plots"]
    widths = []
    for extra in ([], ["--eps", "1%"], ["--eps", "1%", "--eps", "b=0.5"]):
        out = tmp_path / f"o{len(widths)}"
        assert main(["estimate", *args, *extra, "--out", str(out)]) == 0
        widths.append(json.loads((out / "summary.json").read_text())["eps"])
    assert widths[0] == {"a": pytest.approx(0.003), "b": pytest.approx(0.02)}
    assert widths[1] == {"a": pytest.approx(0.03), "b": pytest.approx(0.2)}
    assert widths[2] == {"a": pytest.approx(0.03), "b": 0.5}
    assert "default 0.1%" in " ".join(build_help().split())


def build_help() -> str:
    from boundfit.cli import build_parser
    parser = build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    return sub.choices["estimate"].format_help()
