"""merge_options (io/problem.py): a TOML problem file's values with the command line's over
them (issue 17: the merge is a problem-description job, not the CLI's).

Directly (what wins where both give a value, what stays, what is converted), then through
``boundfit estimate`` and ``boundfit lsq``: the command line's range and error bound are
the ones the solve used, as the summary echoes them.
"""

from __future__ import annotations

import json
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import pytest

from boundfit.cli import main
from boundfit.io.problem import KEYS, build_problem, merge_options
from boundfit.io.tables import InputError

TOML = ('model = "a*t + b"\ndata = "d.csv"\ninputs = ["t"]\noutput = "y"\n'
        'error = {y = 0.5}\neps = "1%"\nout = "res"\n'
        '[params]\na = [0, 10]\nb = [-5, 5]\n')
DATA = "t,y\n0,1\n1,3\n2,5\n3,7\n"


@pytest.fixture
def config(tmp_path) -> Path:
    (tmp_path / "d.csv").write_text(DATA)
    path = tmp_path / "problem.toml"
    path.write_text(TOML)
    return path


def none_given() -> dict:
    return dict.fromkeys(KEYS)


def test_without_a_file_the_command_line_values_are_the_values():
    values = merge_options(None, {**none_given(), "model": "a*t", "data": "d.csv",
                                  "params": ["a=0.1:0.3"], "const": ["g=9.81"]})
    assert set(values) == {"model", "data", "params", "const"}    # None: not given
    lo, hi = values["params"]["a"]                   # converted, rounded outward
    assert Fraction(lo) <= Fraction("0.1") and Fraction("0.3") <= Fraction(hi)
    assert values["const"] == {"g": Decimal("9.81")}                 # exact


def test_values_only_the_file_gives_stay(config):
    values = merge_options(str(config), none_given())
    assert values["model"] == "a*t + b" and values["inputs"] == ["t"]
    assert values["data"] == str(config.parent / "d.csv")    # resolved against its folder
    assert values["out"] == str(config.parent / "res")
    assert values["error"] == {"y": Decimal("0.5")}
    assert values["params"] == {"a": (0.0, 10.0), "b": (-5.0, 5.0)}
    assert values["config"] == config


def test_the_command_line_replaces_whole_values(config):
    values = merge_options(str(config), {**none_given(), "params": ["a=1:2"],
                                         "error": ["0.25"], "inputs": ["t=time"],
                                         "eps": ["1e-3"], "out": "elsewhere"})
    assert values["params"] == {"a": (1.0, 2.0)}       # the whole [params] table: no b
    assert values["error"] == ["0.25"]                  # every bound, the table gone
    assert values["inputs"] == ["t=time"]
    assert values["eps"] == ["1e-3"]
    assert values["out"] == "elsewhere"                 # as given: not the file's folder
    assert values["model"] == "a*t + b"                 # not given: the file's


def test_a_model_on_the_command_line_replaces_the_file_model_of_either_form(tmp_path):
    (tmp_path / "d.csv").write_text(DATA)
    text = tmp_path / "text.toml"
    text.write_text('model = "a*t"\ndata = "d.csv"\n[params]\na = [0, 1]\n')
    from_file = tmp_path / "file.toml"
    from_file.write_text('model_file = "m.py:f"\ndata = "d.csv"\n[params]\na = [0, 1]\n')
    values = merge_options(str(text), {**none_given(), "model_file": "n.py:g"})
    assert values["model_file"] == "n.py:g" and "model" not in values
    values = merge_options(str(from_file), {**none_given(), "model": "a*t**2"})
    assert values["model"] == "a*t**2" and "model_file" not in values


def test_both_model_forms_on_the_command_line_are_refused_as_both(config, capsys):
    """(Before the merge moved, both were dropped and the message asked for a model.)"""
    values = merge_options(str(config), {**none_given(), "model": "a*t",
                                         "model_file": "m.py:f"})
    with pytest.raises(InputError, match="give either --model or --model-file, not both"):
        build_problem(values)
    assert main(["estimate", "--config", str(config), "--model", "a*t", "--model-file",
                 "m.py:f"]) == 2
    assert capsys.readouterr().err == ("boundfit estimate: error: give either --model or "
                                       "--model-file, not both\n")


def test_merged_values_build_the_problem_of_the_command_line(config):
    prob = build_problem(merge_options(str(config), {
        **none_given(), "params": ["a=0:4", "b=-1:1"], "error": ["0.25"]}))
    assert prob.params == {"a": (0.0, 4.0), "b": (-1.0, 1.0)}
    assert prob.error == Decimal("0.25")
    assert prob.out == config.parent / "res"


@pytest.mark.parametrize("options, message", [
    ({"params": ["a"]}, "--param must be NAME=LO:HI"),
    ({"params": ["a=0:1", "a=1:2"]}, "duplicated parameter 'a'"),
    ({"const": ["g"]}, "--const must be NAME=VALUE"),
    ({"const": ["g=abc"]}, "not a number"),
])
def test_bad_command_line_values_are_input_errors(config, options, message):
    with pytest.raises(InputError, match=message):
        merge_options(str(config), {**none_given(), **options})


def test_an_unknown_key_is_refused():
    with pytest.raises(ValueError, match="unknown problem key 'param'"):
        merge_options(None, {"param": ["a=0:1"]})


# --- through the commands ----------------------------------------------------------------
def test_estimate_solves_the_command_line_problem_over_the_file(config, capsys):
    out = config.parent / "cli_out"
    status = main(["estimate", "--config", str(config), "--param", "a=1:3",
                   "--param", "b=0:2", "--error", "0.25", "--out", str(out), "--json",
                   "--no-plots", "-q"])
    assert status == 0, capsys.readouterr().err
    summary = json.loads(capsys.readouterr().out)
    assert summary["problem"]["params"] == {"a": [1.0, 3.0], "b": [0.0, 2.0]}
    assert summary["problem"]["error"] == 0.25
    assert summary["problem"]["out"] == str(out.resolve())
    assert summary["problem"]["eps"] == "1%"                         # the file's
    assert summary["consistent"]                        # y = 2t + 1: a = 2, b = 1
    assert summary["hull"]["a"][0] <= 2.0 <= summary["hull"]["a"][1]
    assert json.loads((out / "summary.json").read_text())["problem"] == summary["problem"]


def test_lsq_takes_the_file_problem_and_the_command_line_ranges(config, capsys):
    status = main(["lsq", "--config", str(config), "--param", "a=0:4", "--param", "b=-2:2",
                   "--json", "-q"])
    assert status == 0, capsys.readouterr().err
    summary = json.loads(capsys.readouterr().out)
    assert summary["problem"]["params"] == {"a": [0.0, 4.0], "b": [-2.0, 2.0]}
    lo, hi = summary["minimizers_hull"]["a"]
    assert lo <= 2.0 <= hi and summary["minimum"][0] <= 0.0
