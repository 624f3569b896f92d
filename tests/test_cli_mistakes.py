"""Issue 16, mistakes that should be caught: a parameter the model does not use (command
line and library, one validator), the hull touching the prior box (touches_prior), a
number beyond the float64 range in a model text, and data without an error bound given to
a feasible set. Through the real command where there is one."""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from boundfit import Data, feasible_set, global_lsq, model
from boundfit.cli import main
from boundfit.estimate.box import parameter_box, touches_prior
from boundfit.io.expression import ExpressionError, parse_model

T = [0.0, 0.5, 1.0, 1.5, 2.0]
Y = [1.0, 1.5, 2.0, 2.5, 3.0]


@model(inputs=["t"], params=["a", "b"])
def line(t, a, b):
    return a * t + b


def data_file(tmp_path: Path) -> Path:
    path = tmp_path / "d.csv"
    path.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T, Y)))
    return path


def run(capsys, command: str, *args: str) -> tuple[int, str]:
    status = main([command, *args])
    return status, capsys.readouterr().err


# --- a parameter the model does not use -------------------------------------------------
@pytest.mark.parametrize("command, extra", [("estimate", ["--error", "0.1"]), ("lsq", [])])
def test_unused_param_is_an_error_naming_it(tmp_path, capsys, command, extra):
    out = tmp_path / "o"
    status, err = run(capsys, command, "--model", "a*t + b", "--data", str(data_file(tmp_path)),
                      "--input", "t", "--output", "y", *extra, "--param", "a=0:2",
                      "--param", "b=0:2", "--param", "c=0:1", "--out", str(out), "-q")
    assert status == 2 and "['c'] do not occur in the model" in err
    assert err.startswith(f"boundfit {command}: error: --param: ") and err.count("\n") == 1
    assert not out.exists()                              # refused before any work


@pytest.mark.parametrize("solve", [feasible_set, global_lsq])
def test_library_refuses_box_keys_the_model_does_not_use(solve):
    """feasible_set and global_lsq share parameter_box: a key that is not a parameter, and
    a parameter the model's graph does not use, are errors naming it."""
    data = Data({"t": T}, y=Y, error=0.1)
    with pytest.raises(ValueError, match=r"unknown parameter\(s\) \['c'\]"):
        solve(line, data, {"a": (0, 2), "b": (0, 2), "c": (0, 1)})

    @model(inputs=["t"], params=["a", "b", "c"])
    def no_c(t, a, b, c):
        return a * t + b
    with pytest.raises(ValueError, match=r"\['c'\] do not occur in the model"):
        solve(no_c, data, {"a": (0, 2), "b": (0, 2), "c": (0, 1)})


# --- the hull touches the prior box -----------------------------------------------------
def test_touches_prior_names_the_sides_reached():
    box = {"a": (0.0, 2.0), "b": (-1.0, 1.0), "c": (0.0, 1.0)}
    hull = {"a": (0.0, 1.5), "b": (-0.5, 1.0), "c": (0.25, 0.75)}
    assert touches_prior(hull, box) == {"a": ["lo"], "b": ["hi"]}
    assert touches_prior({"a": (0.0, 2.0)}, box) == {"a": ["lo", "hi"]}
    assert touches_prior({"a": None, "b": None}, box) == {}          # an empty set


def test_touches_prior_on_real_results():
    """b's range [0.9, 1.05] is narrower than the data allow (b in about [0.9, 1.1]): its
    hull reaches the range's low side; a's range is wide and is not reached."""
    data = Data({"t": T}, y=Y, error=0.1)
    wide = feasible_set(line, data, {"a": (0, 3), "b": (-1, 2)}, eps=1e-2)
    assert touches_prior(wide.hull(), dict(zip(wide.params, wide.box))) == {}
    narrow = feasible_set(line, data, {"a": (0, 3), "b": (0.95, 1.05)}, eps=1e-2)
    hull = narrow.hull()
    assert touches_prior(hull, dict(zip(narrow.params, narrow.box))) == {"b": ["lo", "hi"]}
    assert hull["b"] == tuple(narrow.box[1])           # the range searched (outward)


# --- a number beyond the float64 range in a model ---------------------------------------
@pytest.mark.parametrize("text, column", [("a*t + 1e999", 7), ("(a*t, b*1e400)", 9),
                                          ("a*t + b*-2E+309", 10)])
def test_huge_literal_names_the_number_and_column(text, column):
    number = text[column - 1:].split(")")[0].split("*")[0]
    with pytest.raises(ExpressionError) as err:
        parse_model(text, ["t"], ["a", "b"], outputs=["y", "z"] if "," in text else None)
    message = str(err.value)
    assert f"the number {number} is beyond the float64 range" in message
    assert f"at column {column}" in message and "cannot trace" not in message


def test_huge_literal_through_the_command(tmp_path, capsys):
    status, err = run(capsys, "estimate", "--model", "a*t + b + 1e999", "--data",
                      str(data_file(tmp_path)), "--input", "t", "--output", "y", "--error",
                      "0.1", "--param", "a=0:2", "--param", "b=0:2", "--out",
                      str(tmp_path / "o"))
    assert status == 2
    assert "--model: the number 1e999 is beyond the float64 range" in err
    assert "at column 11" in err


def test_tiny_literal_is_enclosed_not_refused():
    m = parse_model("a*t + 1e-400", ["t"], ["a"])
    (c,) = [n.attr for n in m.graph.nodes if n.op == "const"]
    assert float(c.lo) == 0.0 and float(c.hi) == 5e-324


# --- data without error bounds ----------------------------------------------------------
def test_data_without_error_is_for_least_squares_only():
    data = Data({"t": T}, y=Y)
    assert not data.has_error_bound and data.n == len(T) and data.error is None
    assert "no error bound" in repr(data)
    with pytest.raises(ValueError, match="the data have no error bound"):
        feasible_set(line, data, {"a": (0, 2), "b": (0, 2)})
    res = global_lsq(line, data, {"a": (0, 2), "b": (0, 2)})
    assert res.status == "complete" and res.contains({"a": 1.0, "b": 1.0})


def test_vector_data_bound_every_output_or_none():
    y = {"u": [1.0, 2.0], "v": [3.0, 4.0]}
    assert not Data({"t": [0.0, 1.0]}, y=y).has_error_bound
    assert Data({"t": [0.0, 1.0]}, y=y, error={"u": 0.1, "v": 0.2}).has_error_bound
    with pytest.raises(ValueError, match="no error bound for output 'v'"):
        Data({"t": [0.0, 1.0]}, y=y, error={"u": 0.1})
    arr = np.array([[1.0, 3.0], [2.0, 4.0]])
    data = Data({"t": [0.0, 1.0]}, y=arr)
    assert data.n == 2 and data.n_outputs == 2 and data.y_lo is None


def test_estimate_without_an_error_bound_points_to_lsq(tmp_path, capsys):
    status, err = run(capsys, "estimate", "--model", "a*t + b", "--data",
                      str(data_file(tmp_path)), "--input", "t", "--output", "y", "--param",
                      "a=0:2", "--param", "b=0:2", "--out", str(tmp_path / "o"))
    assert status == 2 and "give the error bound" in err and "boundfit lsq" in err


def test_parameter_box_is_the_one_validator():
    """What both solvers call: outward and inward boxes of the exact ranges."""
    out, inward = parameter_box(line, {"a": ("0.1", "0.3"), "b": (0, 1)})
    lo, hi = Fraction("0.1"), Fraction("0.3")
    assert Fraction(out[0, 0]) < lo < Fraction(inward[0, 0])
    assert Fraction(inward[0, 1]) < hi < Fraction(out[0, 1])


def test_huge_integer_literal_is_named_too():
    text = "a*t + " + "1" + "0" * 400
    with pytest.raises(ExpressionError, match=r"the number 100000000000\.\.\. \(401 digits\) "
                                              r"is beyond the float64 range.* at column 7"):
        parse_model(text, ["t"], ["a"])


def test_folded_integers_beyond_the_range_are_enclosed_not_a_tracing_error():
    """10**400 is a real beyond the doubles: its enclosure [MAX, inf] (as 1e308*10), while
    integers stay exact inside the range (10**400 - 10**400 + 1 is 1)."""
    (c,) = [n.attr for n in parse_model("a*t + 10**400", ["t"], ["a"]).graph.nodes
            if n.op == "const"]
    assert float(c.lo) == 1.7976931348623157e308 and float(c.hi) == math.inf
    (c,) = [n.attr for n in parse_model("a*t + (10**400 - 10**400 + 1)", ["t"], ["a"])
            .graph.nodes if n.op == "const"]
    assert c.is_point and float(c.lo) == 1.0
