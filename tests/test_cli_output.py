"""What ``boundfit estimate`` writes and prints, through the real command (``main`` or a
subprocess): summary.json's prediction band at the data rows (numbered by file line),
outlying rows, the prior box reached, an empty set, --json alone, --no-plots, the plots
(every parameter count, interval inputs, several inputs, vector models) drawn without
touching the caller's matplotlib, and the progress line on a terminal."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest

from boundfit import FeasibleSet
from boundfit.cli import main
from boundfit.io import estimate_files as io_out
from terminal import stderr_on_a_terminal

MODEL = "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)"
TRUTH = (2.0, 6.0)
PNG = b"\x89PNG\r\n\x1a\n"


def crank(theta, L1, L2, prec=60):
    with mpmath.workprec(prec):
        t = mpmath.mpf(theta)
        return L1 * mpmath.cos(t) + mpmath.sqrt(L2 ** 2 - (L1 * mpmath.sin(t)) ** 2)


@pytest.fixture
def data(tmp_path) -> tuple[Path, list[int], np.ndarray, np.ndarray]:
    """A CSV file with comments and blank lines (so file lines differ from row numbers),
    12 measurements of the true crank within 0.1, the last one wild (an outlier)."""
    rng = np.random.default_rng(3)
    theta = np.linspace(0, 2 * np.pi, 12, endpoint=False)
    y = np.array([float(crank(t, *TRUTH)) for t in theta]) + rng.uniform(-0.09, 0.09, 12)
    y[-1] += 3.0
    text, lines, line = ["# a comment", "", "theta,x_c"], [], 3
    for k, (t, v) in enumerate(zip(theta, y)):
        if k == 5:
            text.append("# a comment between the rows")
            line += 1
        line += 1
        text.append(f"{float(t)!r},{float(v)!r}")
        lines.append(line)
    path = tmp_path / "crank.csv"
    path.write_text("\n".join(text) + "\n")
    return path, lines, theta, y


def base(path: Path, *extra: str, out: Path | None = None) -> list[str]:
    return ["estimate", "--model", MODEL, "--data", str(path), "--input", "theta",
            "--output", "x_c", "--error", "0.1", "--param", "L1=0:10", "--param", "L2=0:20",
            "--eps", "0.02", *(["--out", str(out)] if out else []), *extra]


def strict(text: str) -> dict:
    def refuse(name):
        raise ValueError(f"not strict JSON: {name}")
    return json.loads(text, parse_constant=refuse)


def test_the_band_at_the_data_rows_holds_the_truth_and_names_file_lines(data, tmp_path,
                                                                        capsys):
    path, lines, theta, y = data
    out = tmp_path / "o"
    assert main(base(path, "--outliers", "1", out=out)) == 0
    printed = capsys.readouterr().out
    s = strict((out / "summary.json").read_text())
    assert s["consistent"] is True
    rows = s["prediction_band"]
    assert [r["line"] for r in rows] == lines and [r["index"] for r in rows] == list(range(12))
    for r, t in zip(rows, theta):
        exact = crank(t, *TRUTH)              # the true parameters are consistent
        assert r["lo"] <= exact <= r["hi"], (r, exact)
    assert s["inconsistent_measurements"] == [11] and s["inconsistent_lines"] == [lines[11]]
    assert rows[11]["hi"] < y[11] - 0.1 or rows[11]["lo"] > y[11] + 0.1
    assert "proved" in s["meanings"]["inconsistent_measurements"]
    assert f"data lines {lines[11]}" in printed


def test_the_band_over_a_covering_holds_the_band_over_every_box(data, tmp_path, monkeypatch):
    path, *_ = data
    out = tmp_path / "o"
    assert main(base(path, "--outliers", "1", "--no-plots", out=out)) == 0
    full = strict((out / "summary.json").read_text())["prediction_band"]
    res = FeasibleSet.load(out / "paving.npz")
    assert res.n_boxes > 40
    monkeypatch.setattr(io_out, "ROW_BAND_CELLS", 12 * 7)         # 7 boxes: coarse
    coarse_out = tmp_path / "coarse"
    assert main(base(path, "--outliers", "1", "--no-plots", out=coarse_out)) == 0
    coarse = strict((coarse_out / "summary.json").read_text())["prediction_band"]
    for c, f in zip(coarse, full):
        assert c["lo"] <= f["lo"] and c["hi"] >= f["hi"]
    assert any(c["hi"] - c["lo"] > f["hi"] - f["lo"] for c, f in zip(coarse, full))


@pytest.mark.parametrize("n, k", [(1000, 7), (5000, 64), (64, 64), (3000, 1)])
@pytest.mark.parametrize("dims", [1, 2, 4])
def test_a_covering_holds_every_box_within_its_count(n, k, dims):
    rng = np.random.default_rng(n + dims)
    lo = rng.uniform(-1, 1, (n, dims))
    boxes = np.stack([lo, lo + rng.uniform(0, 0.1, (n, dims))], axis=2)
    cover = io_out.covering(boxes, k)
    assert cover.shape[0] <= max(k, 1) and cover.shape[1:] == (dims, 2)
    inside = ((cover[None, :, :, 0] <= boxes[:, None, :, 0])
              & (boxes[:, None, :, 1] <= cover[None, :, :, 1])).all(axis=2).any(axis=1)
    assert inside.all()                        # every box lies in one box of the covering


def test_an_empty_set_is_stated_and_fail_if_empty_exits_3(data, tmp_path, capsys):
    path, *_ = data
    out = tmp_path / "o"
    args = base(path, out=out)
    args[args.index("L2=0:20")] = "L2=10:11"
    assert main(args) == 0
    err = capsys.readouterr().err
    assert "EMPTY" in err and "proved" in err and len(err.splitlines()) == 1
    s = strict((out / "summary.json").read_text())
    assert s["consistent"] is False and s["prediction_band"] is None
    assert sorted(os.listdir(out)) == sorted(s["files"])
    assert main(args + ["--fail-if-empty"]) == 3
    assert "EMPTY" in capsys.readouterr().err


def test_json_without_out_prints_and_writes_nothing(data, tmp_path):
    path, *_ = data
    before = sorted(os.listdir(tmp_path))
    proc = subprocess.run([sys.executable, "-m", "boundfit.cli",
                           *base(path, "--json", "--outliers", "1")],
                          capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    s = strict(proc.stdout)
    assert s["files"] == [] and len(s["prediction_band"]) == 12
    assert sorted(os.listdir(tmp_path)) == before and proc.stderr == ""


def test_no_plots_writes_the_rest_without_matplotlib(data, tmp_path):
    path, *_ = data
    out = tmp_path / "o"
    code = ("import sys; from boundfit.cli import main; "
            f"status = main({base(path, '--no-plots', '--outliers', '1', out=out)!r}); "
            "print(status, 'matplotlib' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert proc.stdout.split()[-2:] == ["0", "False"], proc.stderr      # never imported
    s = strict((out / "summary.json").read_text())
    assert sorted(os.listdir(out)) == sorted(s["files"]) == ["paving.npz", "summary.json"]


def test_the_prior_box_reached_is_said(data, tmp_path, capsys):
    path, *_ = data
    out = tmp_path / "o"
    args = base(path, "--outliers", "1", out=out)
    args[args.index("L2=0:20")] = "L2=5.99:20"
    assert main(args) == 0
    printed = capsys.readouterr().out
    s = strict((out / "summary.json").read_text())
    assert s["touches_prior"] == {"L2": ["lo"]} and 5.98 < s["hull"]["L2"][0] <= 5.99
    assert "reaches the search range's lo end" in printed and "bounds L2" in printed


@pytest.mark.parametrize("case", ["one parameter", "three parameters", "input errors",
                                  "global lsq"])
def test_the_plots_of_every_shape(data, tmp_path, case):
    path, *_ = data
    out = tmp_path / "o"
    args = base(path, "--outliers", "1", out=out)
    if case == "one parameter":
        args[args.index("--model") + 1] = MODEL.replace("L2", "6")
        i = args.index("L2=0:20")
        del args[i - 1:i + 1]
    elif case == "three parameters":
        args[args.index("--model") + 1] = MODEL + " + c"
        args[args.index("0.02")] = "0.05"
        args += ["--param", "c=-0.2:0.2", "--max-boxes", "20000"]
    elif case == "input errors":
        args += ["--input-error", "0.01"]
    else:
        args += ["--global-lsq"]
    assert main(args) == 0
    for name in io_out.PLOTS:
        assert (out / name).read_bytes()[:8] == PNG, name


def test_several_inputs_and_a_vector_model(tmp_path):
    root = Path(__file__).resolve().parents[1] / "examples"
    out = tmp_path / "arm"
    assert main(["estimate", "--model",
                 "(L1*cos(q1) + L2*cos(q1+q2), L1*sin(q1) + L2*sin(q1+q2))",
                 "--data", str(root / "arm.csv"), "--input", "q1,q2", "--output", "x,y",
                 "--error", "x=0.01", "--error", "y=0.02", "--param", "L1=0.5:1.5",
                 "--param", "L2=0.3:0.9", "--out", str(out)]) == 0
    s = strict((out / "summary.json").read_text())
    row = s["prediction_band"][0]
    assert row["line"] == 3 and len(row["lo"]) == len(row["hi"]) == 2     # x and y
    assert (out / "residuals.png").read_bytes()[:8] == PNG


def test_drawing_leaves_the_callers_matplotlib_alone(data, tmp_path):
    import matplotlib
    import matplotlib.pyplot as plt
    path, *_ = data
    before = matplotlib.get_backend()
    matplotlib.use("svg")
    try:
        assert main(base(path, "--outliers", "1", out=tmp_path / "o")) == 0
        assert matplotlib.get_backend() == "svg" and plt.get_fignums() == []
    finally:
        matplotlib.use(before)


def test_a_terminal_gets_a_progress_line_while_the_outputs_are_written(data, tmp_path):
    path, *_ = data
    for quiet in (False, True):
        code, text = stderr_on_a_terminal(base(path, "--outliers", "1", *["-q"] * quiet,
                                               out=tmp_path / f"o{quiet}"))
        assert code == 0
        if quiet:
            assert text == ""
        else:
            for name in io_out.FILES:
                assert f"writing {name} (" in text, name
            assert "\r" in text and "boxes processed" in text and text.endswith("\n")


def test_residuals_show_the_dense_band_the_fit_and_the_outlier(data):
    import boundfit as bf
    path, lines, theta, y = data
    crank_model = bf.Model(lambda theta, L1, L2: L1 * bf.cos(theta)
                           + bf.sqrt(L2 ** 2 - (L1 * bf.sin(theta)) ** 2),
                           ["theta"], ["L1", "L2"])
    d = bf.Data({"theta": theta}, y, error=0.1)
    res = bf.feasible_set(crank_model, d, {"L1": (0, 10), "L2": (0, 20)}, eps=0.02,
                          outliers=1)
    bands = io_out.Bands(res)
    band = bands.at_rows(d)
    with io_out._style():                                   # as residuals_png draws it
        fig = io_out._residuals_figure(bands, d, band, ["x_c"], {"L1": 2.0, "L2": 6.0})
    values, residuals = fig.axes[:2]
    labels = [h.get_label() for h in fig.legends[0].legend_handles]
    assert any("outliers" in t for t in labels) and any("least-squares" in t for t in labels)
    band_poly = values.collections[0].get_paths()[0].vertices
    assert len(band_poly) >= 2 * io_out.CURVE_POINTS        # evaluated densely, not per row
    for ax in (values, residuals):
        assert ax.get_legend() is None
        assert not ax.yaxis.get_major_formatter().get_useOffset()


def test_a_model_without_inputs(tmp_path):
    path = tmp_path / "mean.csv"
    path.write_text("y\n1.0\n1.1\n0.95\n")
    out = tmp_path / "o"
    assert main(["estimate", "--model", "a", "--data", str(path), "--output", "y", "--error",
                 "0.1", "--param", "a=0:5", "--global-lsq", "--out", str(out)]) == 0
    s = strict((out / "summary.json").read_text())
    assert [r["line"] for r in s["prediction_band"]] == [2, 3, 4]
    lo, hi = s["hull"]["a"]
    assert all(r["lo"] <= lo and r["hi"] >= hi for r in s["prediction_band"])   # y = a
    assert (out / "residuals.png").read_bytes()[:8] == PNG


@pytest.mark.parametrize("argv, code, message", [
    (["estimate", "--out", "{out}"], 2, "need matplotlib, which is not installed: pip install "
                                        "'boundfit[plot]', or give --no-plots"),
    (["estimate", "--out", "{out}", "--no-plots"], 0, None),
    (["estimate", "--json"], 0, None),
    (["reproduce", "--quick", "--out", "{out}"], 2, "pip install 'boundfit[plot]'"),
])
def test_without_matplotlib_the_plots_say_what_to_install(data, tmp_path, argv, code, message):
    """matplotlib is the plot extra: without it, a command that would draw stops before any
    work with the install hint (exit 2, nothing written); one that does not draw runs."""
    path, *_ = data
    out = tmp_path / "o"
    argv = [a.replace("{out}", str(out)) for a in argv]
    if argv[0] == "estimate":
        argv = base(path) + argv[1:]
    shim = ("import sys; sys.modules['matplotlib'] = None; from boundfit.cli import main; "
            "sys.exit(main(sys.argv[1:]))")
    proc = subprocess.run([sys.executable, "-c", shim, *argv], capture_output=True,
                          text=True, timeout=300)
    assert proc.returncode == code, proc.stderr
    if message is None:
        assert "Traceback" not in proc.stderr
    else:
        assert message in proc.stderr and "Traceback" not in proc.stderr
        assert not out.exists()
