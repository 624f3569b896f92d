"""``boundfit estimate`` with several outputs (an arm measured in x and y): tuple model
text, --output per output, --error per output, --predict, and the bad-input cases (exit 2,
one clear line, nothing written)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from boundfit.cli import main

ARM = "(L1*cos(q1) + L2*cos(q1+q2), L1*sin(q1) + L2*sin(q1+q2))"
TRUTH = {"L1": 1.0, "L2": 0.6}


def _arm_csv(path: Path, n: int = 25, seed: int = 1, bad_row: int | None = None) -> Path:
    rng = np.random.default_rng(seed)
    q1, q2 = rng.uniform(-1.5, 1.5, n), rng.uniform(-1.5, 1.5, n)
    x = np.cos(q1) + 0.6 * np.cos(q1 + q2) + rng.uniform(-0.009, 0.009, n)
    y = np.sin(q1) + 0.6 * np.sin(q1 + q2) + rng.uniform(-0.019, 0.019, n)
    if bad_row is not None:
        x[bad_row] += 0.5
        y[bad_row] -= 0.5
    path.write_text("q1,q2,x,y,ex,ey\n" + "".join(
        f"{a:.6f},{b:.6f},{c:.6f},{d:.6f},0.01,0.02\n" for a, b, c, d in zip(q1, q2, x, y)))
    return path


def _args(data: Path, out: Path, *extra: str) -> list[str]:
    return ["estimate", "--model", ARM, "--data", str(data), "--input", "q1,q2",
            "--output", "x,y", "--param", "L1=0.5:1.5", "--param", "L2=0.3:0.9",
            "--out", str(out), "-q", *extra]


def _summary(out: Path) -> dict:
    return json.loads((out / "summary.json").read_text())


def _contains_truth(s: dict) -> bool:
    return all(s["hull"][p][0] <= v <= s["hull"][p][1] for p, v in TRUTH.items())


@pytest.mark.parametrize("errors", [
    ["--error", "x=0.01", "--error", "y=0.02"],
    ["--error-column", "x=ex", "--error-column", "y=ey"],
    ["--error", "x=0.01", "--error-column", "y=ey"],
    ["--error", "0.02"],
])
def test_arm_from_x_and_y_columns(tmp_path, capsys, errors):
    data = _arm_csv(tmp_path / "arm.csv")
    out = tmp_path / "out"
    assert main(_args(data, out, *errors)) == 0, capsys.readouterr().err
    s = _summary(out)
    assert s["outputs"] == ["x", "y"] and s["status"] == "complete"
    assert _contains_truth(s) and s["inconsistent_measurements"] == []
    assert set(s["files"]) == {p.name for p in out.iterdir()}


def test_outliers_count_rows_in_the_cli(tmp_path, capsys):
    data = _arm_csv(tmp_path / "arm.csv", bad_row=4)
    out = tmp_path / "out"
    assert main(_args(data, out, "--error", "x=0.01", "--error", "y=0.02")) == 0
    assert _summary(out)["empty"]
    assert main(_args(data, out, "--error", "x=0.01", "--error", "y=0.02",
                      "--outliers", "1")) == 0
    s = _summary(out)
    assert _contains_truth(s) and s["boxes"]["inner"] > 0
    assert s["inconsistent_measurements"] == [4]


def test_predict_writes_guaranteed_bands(tmp_path, capsys):
    data = _arm_csv(tmp_path / "arm.csv")
    poses = tmp_path / "poses.csv"
    poses.write_text("q2,q1\n0.5,0\n-0.5,1\n")
    out = tmp_path / "out"
    assert main(_args(data, out, "--error", "x=0.01", "--error", "y=0.02",
                      "--predict", str(poses))) == 0, capsys.readouterr().err
    lines = (out / "predictions.csv").read_text().splitlines()
    assert lines[0] == ("q1,q2,x_lo,x_hi,x_inner_lo,x_inner_hi,"
                        "y_lo,y_hi,y_inner_lo,y_inner_hi")
    for line, (q1, q2) in zip(lines[1:], [(0.0, 0.5), (1.0, -0.5)]):
        cells = line.split(",")
        assert (float(cells[0]), float(cells[1])) == (q1, q2)
        x_lo, x_hi, xi_lo, xi_hi, y_lo, y_hi, yi_lo, yi_hi = map(float, cells[2:])
        x = np.cos(q1) + 0.6 * np.cos(q1 + q2)
        y = np.sin(q1) + 0.6 * np.sin(q1 + q2)
        assert x_lo <= x <= x_hi and y_lo <= y <= y_hi
        assert x_lo <= xi_lo <= xi_hi <= x_hi and y_lo <= yi_lo <= yi_hi <= y_hi
    assert _summary(out)["predictions"]["rows"] == 2


def test_config_with_outputs_and_errors_per_output(tmp_path, capsys):
    data = _arm_csv(tmp_path / "arm.csv")
    cfg = tmp_path / "p.toml"
    cfg.write_text(f'model = "{ARM}"\ndata = "{data}"\ninputs = ["q1", "q2"]\n'
                   f'output = ["x", "y"]\nerror = {{x = 0.01, y = [-0.02, 0.02]}}\n'
                   f'out = "{tmp_path / "out"}"\n[params]\nL1 = [0.5, 1.5]\nL2 = [0.3, 0.9]\n')
    assert main(["estimate", "--config", str(cfg), "-q"]) == 0, capsys.readouterr().err
    assert _contains_truth(_summary(tmp_path / "out"))


@pytest.mark.parametrize("change, message", [
    ({"--output": "x", "--error": ["0.02"]}, "the model has 2 output(s) (y0, y1) but "
                                            "--output gives 1 column(s) (x)"),
    ({"--output": "x,y,ex", "--error": ["0.02"]}, "the model has 2 output(s)"),
    ({"--error": ["x=0.01", "z=0.1"]}, "an error is given for 'z', which is not an --output"),
    ({"--error": ["x=0.01"]}, "give the error bound of output 'y'"),
    ({"--error": ["x=0.01", "x=0.02", "y=0.1"]}, "gives output 'x' twice"),
    ({"--error": ["0.1", "0.2"]}, "given twice for every output"),
    ({"--output": "x,x"}, "names a column twice"),
    ({"--model": "(L1*cos(q1), )"}, "an output of the tuple is empty"),
])
def test_bad_vector_options_are_clear_errors(tmp_path, capsys, change, message):
    data = _arm_csv(tmp_path / "arm.csv")
    out = tmp_path / "out"
    args = _args(data, out)
    for opt, value in change.items():
        values = value if isinstance(value, list) else [value]
        while opt in args:
            k = args.index(opt)
            del args[k:k + 2]
        for v in values:
            args[1:1] = [opt, v]
    if "--error" not in change:
        args += ["--error", "x=0.01", "--error", "y=0.02"]
    assert main(args) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1, err
    assert not out.exists()


def test_nan_in_an_output_names_the_column_and_line(tmp_path, capsys):
    data = _arm_csv(tmp_path / "arm.csv")
    lines = data.read_text().splitlines()
    cells = lines[3].split(",")
    cells[3] = "nan"
    lines[3] = ",".join(cells)
    data.write_text("\n".join(lines) + "\n")
    out = tmp_path / "out"
    assert main(_args(data, out, "--error", "0.02")) == 2
    err = capsys.readouterr().err
    assert "line 4" in err and "'y'" in err, err
    assert not out.exists()


def test_the_worked_example_of_docs_cli_md(tmp_path, capsys, monkeypatch):
    """The 2R arm example of docs/cli.md, run from examples/: the lines it shows."""
    root = Path(__file__).resolve().parents[1]
    doc = (root / "docs" / "cli.md").read_text()
    block = doc[doc.index("## Worked example: a 2R arm"):]
    block = block[block.index("```console"):]
    block = block[:block.index("\n```\n")]
    shown = [line for line in block.splitlines()[1:] if not line.startswith(("$", "   "))]
    monkeypatch.chdir(root / "examples")
    out = tmp_path / "arm"
    assert main(["estimate", "--model", ARM, "--data", "arm.csv", "--input", "q1,q2",
                 "--output", "x,y", "--error", "x=0.01", "--error", "y=0.02",
                 "--param", "L1=0.5:1.5", "--param", "L2=0.3:0.9",
                 "--predict", "arm_poses.csv", "--out", str(out)]) == 0
    printed = capsys.readouterr().out.splitlines()
    printed += (out / "predictions.csv").read_text().splitlines()
    strip = lambda line: re.sub(r"in [0-9.]+ s", "in T s", line)  # noqa: E731
    expected = [strip(line) for line in shown if not line.startswith("wrote ")]
    got = [strip(line) for line in printed if not line.startswith("wrote ")]
    assert got == expected
