"""Numbers read from text (CSV cells, command-line values, TOML) are the decimal reals they
denote (issue 11), and bad input files get one clear error naming the file (issue 18).

The oracles are exact: ``Fraction(text)`` is the real a decimal denotes, ``Fraction(float)``
the real a double holds.
"""

from __future__ import annotations

import json
import subprocess
import sys
from decimal import Decimal
from fractions import Fraction
from itertools import combinations
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boundfit import FeasibleSet, feasible_set, model
from boundfit import interval as iv
from boundfit.io import problem as pb
from boundfit.io.tables import InputError, read_cells, read_table


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def encloses_tightly(lo: float, hi: float, exact: Fraction) -> bool:
    """lo <= exact <= hi, one double apart at most (a point where exact is a double)."""
    if Fraction(lo) == exact:
        return hi == lo
    return Fraction(lo) < exact < Fraction(hi) and np.nextafter(lo, np.inf) == hi


# --- CSV cells: tightest enclosures ----------------------------------------------------
def test_cells_are_enclosed_points_where_doubles(tmp_path):
    path = write(tmp_path / "d.csv", "t,y\n0.5,0.1\n3,0.3\n1e3,-2.675\n0.25,1e-500\n")
    table = read_table(path, ["t", "y"])
    assert np.all(table["t"].is_point)                  # exact doubles stay points
    assert table["t"].lo.tolist() == [0.5, 3.0, 1000.0, 0.25]
    for lo, hi, text in zip(table["y"].lo, table["y"].hi, ["0.1", "0.3", "-2.675", "1e-500"]):
        assert encloses_tightly(float(lo), float(hi), Fraction(text))
    assert table["y"].lo[3] == 0.0 and table["y"].hi[3] == 5e-324


decimals = st.builds(lambda m, e: f"{m}e{e}", st.integers(-10**25, 10**25),
                     st.integers(-340, 300))


@settings(max_examples=300, deadline=None)
@given(st.lists(decimals, min_size=1, max_size=8))
def test_enclosure_is_tight_and_agrees_with_enclose(texts):
    """The cells' Decimals and their text give the same tightest enclosure."""
    values = [Decimal(t) for t in texts]
    enc = iv.enclose(values)
    ref = iv.enclose(texts)
    assert np.array_equal(enc.lo, ref.lo) and np.array_equal(enc.hi, ref.hi)
    for lo, hi, t in zip(enc.lo, enc.hi, texts):
        if abs(Fraction(t)) <= Fraction(np.finfo(float).max):
            assert encloses_tightly(float(lo), float(hi), Fraction(t))


def test_huge_negative_exponent_is_quick_and_enclosed():
    enc = iv.enclose([Decimal("1e-999999999"), Decimal("-3e-999999999")])
    assert enc.lo.tolist() == [0.0, -5e-324] and enc.hi.tolist() == [5e-324, 0.0]


# --- CSV: bad files --------------------------------------------------------------------
BAD_CSV = {
    "over the field limit": ("t,y\n0," + "1" * 200_000 + "\n",
                             "line 2: a field longer than 131072 characters"),
    "unclosed quote to the end": ("t,y\n0,1\n1,\"2\n" + "3,4\n" * 40_000,
                                  "line 3: a field longer than 131072 characters "
                                  "(an unclosed quote?)"),
    "beyond float64": ("t,y\n0,1e400\n", "line 2, column 'y': '1e400' is beyond the float64"),
    "nan": ("t,y\n0,NaN\n", "line 2, column 'y': 'NaN' is not a finite number"),
    "signalling nan": ("t,y\n0,sNaN\n", "'sNaN' is not a finite number"),
    "infinity": ("t,y\n0,-Infinity\n", "is not a finite number"),
    "hex": ("t,y\n0,0x10\n", "not a number: '0x10'"),
    "empty cell": ("t,y\n0,\n", "line 2, column 'y': an empty cell"),
    "short row": ("t,y\n0\n", "line 2: 1 fields, the header has 2"),
    "duplicated column": ("t,y,y\n0,1,2\n", "column 'y' appears twice"),
    "header only": ("# c\nt,y\n\n", "a header but no data rows"),
}


@pytest.mark.parametrize("case", sorted(BAD_CSV))
def test_bad_csv(tmp_path, case):
    text, expected = BAD_CSV[case]
    path = write(tmp_path / "d.csv", text)
    with pytest.raises(InputError) as err:
        read_cells(path, ["t", "y"])
    assert str(err.value).startswith(str(path)) and expected in str(err.value), err.value


def test_not_utf8_csv(tmp_path):
    path = tmp_path / "d.csv"
    path.write_bytes(b"t,y\n0,\xff\n")
    with pytest.raises(InputError, match="not a text file"):
        read_cells(path, ["t", "y"])


def test_line_numbers_follow_the_file(tmp_path):
    """A quoted field over two lines, CRLF ends, comments and blank lines: the message names
    the line of the file."""
    path = write(tmp_path / "d.csv", 't,y\r\n# c\r\n"0\n",1\r\n\r\n2,x\r\n')
    with pytest.raises(InputError, match=r"line 6, column 'y': not a number: 'x'"):
        read_cells(path, ["t", "y"])
    path = write(tmp_path / "e.csv", "t,y\n# c\n1,2\n\n3,4\n")
    assert read_cells(path, ["t", "y"]).lines == [3, 5]


# --- command-line numbers --------------------------------------------------------------
def test_param_range_contains_the_decimal_box():
    lo, hi = pb.param_range("a", "0.1:0.3")
    assert Fraction(lo) < Fraction("0.1") and Fraction("0.3") < Fraction(hi)
    assert encloses_tightly(lo, np.nextafter(lo, np.inf), Fraction("0.1"))
    assert encloses_tightly(np.nextafter(hi, -np.inf), hi, Fraction("0.3"))
    assert pb.param_range("a", "-2:0.5") == (-2.0, 0.5)           # doubles stay exact
    assert pb.param_range("a", [Decimal("0.1"), 1]) == (lo, 1.0)


def test_exact_comparisons_of_decimals():
    """Inverted or negative by less than a double's spacing is still refused."""
    with pytest.raises(InputError, match="inverted"):
        pb.param_range("a", "0.30000000000000000001:0.3")
    with pytest.raises(InputError, match="inverted"):
        pb.error_value("0.10000000000000000001:0.1")
    with pytest.raises(InputError, match=">= 0"):
        pb.error_value("-1e-400")
    assert pb.error_value("0.1") == Decimal("0.1")
    assert pb.error_value("0:0.5") == (Decimal(0), Decimal("0.5"))
    assert pb.input_error_value(["theta=0.001"]) == {"theta": Decimal("0.001")}


@pytest.mark.parametrize("text", ["nan", "inf", "1e400", "abc", "", "0x1p3"])
def test_bad_numbers(text):
    with pytest.raises(InputError, match="the error bound"):
        pb.error_value(text)


def test_tuning_numbers_are_plain_floats():
    assert pb.number("--eps", "0.1") == 0.1
    assert pb.positive("--eps", "1e-3") == 1e-3
    with pytest.raises(InputError, match="--eps must be a finite number > 0, got 0"):
        pb.positive("--eps", "0")


# --- end to end: decimal data, exact oracle ---------------------------------------------
@model(inputs=["t"], params=["a", "b"])
def line(t, a, b):
    return a + b * t


T = ["0.1", "0.2", "0.3", "0.45", "0.6"]
Y = ["1.23", "1.16", "1.1", "0.99", "0.88"]
E = "0.1"
BOX = {"a": ("1", "1.6"), "b": ("-1.5", "0")}


def _solve(tmp_path, rows, error, box, eps, mdl=line, inputs=("t",)):
    data = write(tmp_path / "d.csv", ",".join(list(inputs) + ["y"]) + "\n"
                 + "".join(",".join(r) + "\n" for r in rows))
    prob = pb.build_problem({
        "model_file": "unused.py:f", "data": data, "inputs": list(inputs), "output": "y",
        "error": error, "out": tmp_path / "out",
        "params": pb.params_from_options([f"{k}={lo}:{hi}" for k, (lo, hi) in box.items()])})
    return feasible_set(mdl, pb.load_data(prob, mdl), prob.params, eps=eps)


def _exact_constraints():
    """(alpha, beta, lo, hi): lo <= alpha*a + beta*b <= hi, all exact."""
    e = Fraction(E)
    cons = [(Fraction(1), Fraction(t), Fraction(y) - e, Fraction(y) + e) for t, y in zip(T, Y)]
    cons.append((Fraction(1), Fraction(0), *map(Fraction, BOX["a"])))
    cons.append((Fraction(0), Fraction(1), *map(Fraction, BOX["b"])))
    return cons


def _feasible(cons, a, b):
    return all(lo <= al * a + be * b <= hi for al, be, lo, hi in cons)


def _vertices(cons):
    """The vertices of the exact feasible polygon (intersections of constraint lines)."""
    lines = [(al, be, c) for al, be, lo, hi in cons for c in (lo, hi)]
    out = set()
    for (a1, b1, c1), (a2, b2, c2) in combinations(lines, 2):
        det = a1 * b2 - a2 * b1
        if det:
            a, b = (c1 * b2 - c2 * b1) / det, (a1 * c2 - a2 * c1) / det
            if _feasible(cons, a, b):
                out.add((a, b))
    return out


def _in_box(box, a, b):
    return (Fraction(box[0, 0]) <= a <= Fraction(box[0, 1])
            and Fraction(box[1, 0]) <= b <= Fraction(box[1, 1]))


def test_decimal_data_end_to_end_linear_model(tmp_path):
    """Inputs, measurements and E are decimals that doubles cannot hold: every vertex of the
    exact feasible polygon lies in an outer box (so the hull contains the exact set), and
    every corner of every inner box (so, by convexity, every point) satisfies the exact
    decimal constraints."""
    res = _solve(tmp_path, zip(T, Y), E, BOX, 0.02)
    cons = _exact_constraints()
    vertices = _vertices(cons)
    assert len(vertices) >= 3 and res.inner.shape[0] > 0
    hull = res.hull()
    for a, b in vertices:
        assert Fraction(hull["a"][0]) <= a <= Fraction(hull["a"][1])
        assert Fraction(hull["b"][0]) <= b <= Fraction(hull["b"][1])
        assert any(_in_box(box, a, b) for box in res.outer)
    for box in res.inner:
        for a in map(Fraction, box[0]):
            for b in map(Fraction, box[1]):
                assert _feasible(cons, a, b)


@model(inputs=["t"], params=["a"])
def level(t, a):
    return a + t


def test_decimal_edges_are_respected_to_the_last_bit(tmp_path):
    """f = a, y = 0.2, |e| <= 0.1, a in [0.1, 0.3]: the exact feasible set is the whole
    decimal box [0.1, 0.3]. Its edges are not doubles: the outer hull must reach past them
    (the box and the outer target rounded outward) and no inner box may (inward)."""
    res = _solve(tmp_path, [("0", "0.2")], "0.1", {"a": ("0.1", "0.3")}, 1e-3, level)
    lo, hi = res.hull()["a"]
    assert Fraction(lo) <= Fraction("0.1") and Fraction("0.3") <= Fraction(hi)
    assert res.inner.shape[0] > 0
    assert Fraction(float(res.inner[:, 0, 0].min())) >= Fraction("0.1")
    assert Fraction(float(res.inner[:, 0, 1].max())) <= Fraction("0.3")


def test_columns_reach_data_as_floats_or_enclosures(tmp_path):
    data = write(tmp_path / "d.csv", "t,y,lo,hi\n0.5,1,0.9,1.1\n0.25,2,1.9,2.5\n")
    prob = pb.build_problem({"model_file": "x.py:f", "data": data, "inputs": ["t"],
                             "lo_column": "lo", "hi_column": "hi", "out": tmp_path / "o",
                             "params": {"a": (0.0, 1.0), "b": (0.0, 1.0)}})
    d = pb.load_data(prob, line)
    assert isinstance(d.inputs["t"], np.ndarray)                # 0.5, 0.25: doubles
    assert Fraction(float(d.y_lo[0])) <= Fraction("0.9") <= Fraction(float(d.inner_lo[0]))
    assert Fraction(float(d.inner_hi[1])) <= Fraction("2.5") <= Fraction(float(d.y_hi[1]))
    prob.input_error = Decimal("0.1")
    d = pb.load_data(prob, line)
    t = d.inputs["t"]
    assert isinstance(t, iv.IntervalArray)
    assert Fraction(float(t.lo[0])) <= Fraction("0.4") and Fraction("0.6") <= Fraction(
        float(t.hi[0]))


def test_interval_data_inverted_by_less_than_an_ulp(tmp_path):
    data = write(tmp_path / "d.csv", "t,lo,hi\n0,1,2\n0,0.10000000000000000002,"
                                     "0.10000000000000000001\n")
    prob = pb.build_problem({"model_file": "x.py:f", "data": data, "inputs": ["t"],
                             "lo_column": "lo", "hi_column": "hi", "out": tmp_path / "o",
                             "params": {"a": (0.0, 1.0), "b": (0.0, 1.0)}})
    with pytest.raises(InputError, match=r"d.csv line 3: lo > hi \(0.10000000000000000002 > "):
        pb.load_data(prob, line)


# --- TOML ------------------------------------------------------------------------------
GOOD_TOML = ('model = "a + b*t"\ndata = "d.csv"\ninputs = ["t"]\noutput = "y"\n'
             'out = "res"\n')


def config(tmp_path, extra: str, params: str = "a = [0, 10]\nb = [0, 20]\n") -> Path:
    """GOOD_TOML with the keys of extra replaced, and the [params] table."""
    keys = {line.split("=")[0].strip() for line in extra.splitlines()}
    good = "".join(line + "\n" for line in GOOD_TOML.splitlines()
                   if line.split("=")[0].strip() not in keys)
    return write(tmp_path / "p.toml", good + extra + "[params]\n" + params)


def test_toml_numbers_are_decimals(tmp_path):
    cfg = pb.load_config(str(config(tmp_path, "error = 0.1\ninput_error = {t = 1e-3}\n"
                                              "eps = 1e-2\nmax_boxes = 5\noutliers = 0\n",
                                    "a = [0.1, 0.3]\nb = [-2, 1e1]\n")))
    assert cfg["error"] == Decimal("0.1") and cfg["input_error"] == {"t": Decimal("0.001")}
    assert cfg["eps"] == 0.01 and cfg["max_boxes"] == 5 and cfg["outliers"] == 0
    assert cfg["params"]["a"] == pb.param_range("a", "0.1:0.3")
    assert cfg["params"]["b"] == (-2.0, 10.0)
    assert pb.load_config(str(config(tmp_path, "error = [0, 0.5]\n")))["error"] == (
        Decimal(0), Decimal("0.5"))


EPS_FORMS = ("eps must be a number, a percentage such as \"0.1%\", or a table of "
             "parameter = either, got ")
BAD_TOML = {
    "max_boxes zero": ("max_boxes = 0\n", None, "max_boxes must be a positive integer, got 0"),
    "max_boxes negative": ("max_boxes = -5\n", None,
                           "max_boxes must be a positive integer, got -5"),
    "max_boxes float": ("max_boxes = 10.0\n", None, "max_boxes must be an integer, got 10.0"),
    "max_boxes string": ('max_boxes = "10"\n', None, "max_boxes must be an integer, got '10'"),
    "outliers false": ("outliers = false\n", None,
                       "outliers must be an integer, got false (a boolean)"),
    "outliers true": ("outliers = true\n", None, "outliers must be an integer"),
    "outliers negative": ("outliers = -1\n", None, "outliers must be an integer >= 0, got -1"),
    "eps bool": ("eps = true\n", None, EPS_FORMS + "true (a boolean)"),
    "eps string": ('eps = "1e-3"\n', None, EPS_FORMS + "'1e-3' (a string)"),
    "eps zero": ("eps = 0\n", None, "eps must be a finite number > 0, got 0"),
    "eps nan": ("eps = nan\n", None, "eps: NaN is not a finite number"),
    "eps array": ("eps = [1e-3]\n", None, EPS_FORMS + "an array of 1"),
    "error string": ('error = "0.1"\n', None, "error must be a number E, a pair [lo, hi] of "
                     "numbers, a relative bound \"P%\" or \"E + P%\", or a table of output = "
                     "any of them, got '0.1' (a string)"),
    "error bool": ("error = false\n", None, "error must be a number E, a pair"),
    "error triple": ("error = [0, 0.1, 0.2]\n", None, "got an array of 3"),
    "error table": ('error = {x = "0"}\n', None, "error must be a number E, a pair [lo, hi] "
                                                "of numbers, a relative bound \"P%\" or \"E + "
                                                "P%\", or a table of output = any of them, "
                                                "got a table"),
    "error inf": ("error = inf\n", None, "error: Infinity is not a finite number"),
    "error negative": ("error = -0.1\n", None, "error must be a finite number >= 0, got -0.1"),
    "error inverted": ("error = [0.2, 0.1]\n", None, "inverted"),
    "error huge": ("error = 1e400\n", None, "beyond the float64 range"),
    "input_error bool": ("input_error = {t = true}\n", None,
                         "input_error must be a number or a table of input = number"),
    "input_error negative": ("input_error = -1\n", None,
                             "input_error must be a finite number >= 0, got -1"),
    "inputs numbers": ("inputs = [1]\n", None, "inputs must be a column name or a list"),
    "data number": ("data = 3\n", None, "data must be a string (a file name), got 3"),
    "global_lsq int": ("global_lsq = 1\n", None, "global_lsq must be true or false, got 1"),
    "params string range": ("", 'a = "0:10"\n', "params must be a table of name = [lo, hi]"),
    "params mixed range": ("", 'a = [0, "1"]\n', "params must be a table"),
    "params nested table": ("", "a = {lo = 0, hi = 1}\n", "params must be a table"),
    "params bool range": ("", "a = [false, true]\n", "params must be a table"),
    "params inverted": ("", "a = [2, 1]\n", "the range of parameter 'a' is inverted: 2 > 1"),
    "params not a table": ("params = 3\n", "", None),
    "unknown key": ("modle = 'x'\n", None, "unknown key 'modle'"),
    "unknown table": ("[solver]\neps = 1\n", None, "unknown key 'solver'"),
    "nan range": ("", "a = [nan, 1]\n", "parameter 'a': NaN is not a finite number"),
}


@pytest.mark.parametrize("case", sorted(BAD_TOML))
def test_bad_toml(tmp_path, case):
    extra, params, expected = BAD_TOML[case]
    if case == "params not a table":        # params given twice: TOML itself refuses
        path = config(tmp_path, extra)
        expected = "not valid TOML"
    else:
        path = config(tmp_path, extra, *(() if params is None else (params,)))
    with pytest.raises(InputError) as err:
        pb.load_config(str(path))
    message = str(err.value)
    assert message.startswith(f"{path}: ") and expected in message, message


def test_binary_toml_names_the_file(tmp_path):
    path = tmp_path / "p.toml"
    path.write_bytes(b'model = "\xff\xfe"\n')
    with pytest.raises(InputError, match=rf"^{path}: not a text file \(not UTF-8 at byte 9\)"):
        pb.load_config(str(path))


def test_toml_with_bom_is_read(tmp_path):
    path = tmp_path / "p.toml"
    path.write_bytes(b"\xef\xbb\xbf" + config(tmp_path, "eps = 0.5\n").read_bytes())
    assert pb.load_config(str(path))["eps"] == 0.5


def test_zero_and_false_are_values_not_defaults(tmp_path):
    """max_boxes = 0 or outliers = false once fell back to the defaults (`or`)."""
    base = {"model": "a", "data": "d.csv", "output": "y", "error": "0.1", "out": tmp_path / "o",
            "params": {"a": (0.0, 1.0)}}
    with pytest.raises(InputError, match="--max-boxes must be a positive integer, got 0"):
        pb.build_problem(dict(base, max_boxes=0))
    with pytest.raises(InputError, match="--outliers must be an integer >= 0, got False"):
        pb.build_problem(dict(base, outliers=False))
    assert pb.build_problem(dict(base, outliers=0, eps=None)).eps == pb.DEFAULT_EPS


# --- through the command -----------------------------------------------------------------
@pytest.mark.parametrize("toml, expected", [
    ("max_boxes = 0\n", "max_boxes must be a positive integer, got 0"),
    ("outliers = false\n", "outliers must be an integer, got false (a boolean)"),
])
def test_bad_toml_through_the_command(tmp_path, toml, expected):
    path = config(tmp_path, toml)
    proc = subprocess.run([sys.executable, "-m", "boundfit.cli", "estimate", "--config",
                           str(path)], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip() == f"boundfit estimate: error: {path}: {expected}"


def test_big_field_through_the_command(tmp_path):
    data = write(tmp_path / "d.csv", "t,y\n0," + "1" * 200_000 + "\n")
    proc = subprocess.run([sys.executable, "-m", "boundfit.cli", "estimate", "--model",
                           "a + t", "--data", str(data), "--input", "t", "--output", "y",
                           "--error", "0.1", "--param", "a=0:1", "--out",
                           str(tmp_path / "o")], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert f"{data} line 2: a field longer than 131072 characters" in proc.stderr


def test_feasible_set_file_error_is_one_line(tmp_path):
    path = write(tmp_path / "p.npz", "")
    with pytest.raises(ValueError, match=f"^{path}: not a boundfit feasible-set file: "
                                         "the file is empty$"):
        FeasibleSet.load(path)


def test_decimal_edges_through_the_command(tmp_path):
    """The same problem as test_decimal_edges_are_respected_to_the_last_bit, typed on the
    command line: summary.json's hull reaches past the decimal edges 0.1 and 0.3."""
    data = write(tmp_path / "d.csv", "t,y\n0,0.2\n")
    out = tmp_path / "o"
    proc = subprocess.run([sys.executable, "-m", "boundfit.cli", "estimate", "--model", "a + t",
                           "--data", str(data), "--input", "t", "--output", "y", "--error",
                           "0.1", "--param", "a=0.1:0.3", "--eps", "1e-3", "--out", str(out),
                           "--json"], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    lo, hi = json.loads(proc.stdout)["hull"]["a"]
    assert Fraction(lo) < Fraction("0.1") and Fraction("0.3") < Fraction(hi)
    inner = FeasibleSet.load(out / "paving.npz").inner
    assert inner.shape[0] > 0
    assert Fraction(float(inner[:, 0, 0].min())) >= Fraction("0.1")
    assert Fraction(float(inner[:, 0, 1].max())) <= Fraction("0.3")
