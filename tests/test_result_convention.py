"""One result convention for feasible_set and global_lsq (issue 17): the same hull() type,
contains(point), success / message / status, an OptimizeResult-style repr; and one set of
argument checks for both functions."""

import numpy as np
import pytest

from boundfit import Data, feasible_set, model
from boundfit.estimate.global_lsq import global_lsq


@model(inputs=["t"], params=["a", "b"])
def line(t, a, b):
    return a * t + b


T = np.linspace(0.0, 1.0, 8)
DATA = Data(inputs={"t": T}, y=2.0 * T + 1.0, error=0.05)
BOX = {"a": (0, 4), "b": (0, 2)}


@pytest.fixture(scope="module")
def both():
    return (feasible_set(line, DATA, BOX, eps=0.01),
            global_lsq(line, DATA, BOX, rtol=1e-10))


def test_hull_is_the_same_type_in_both(both):
    fs, ls = both
    for res in both:
        h = res.hull()
        assert list(h) == ["a", "b"]
        assert all(isinstance(v, tuple) and len(v) == 2 and all(type(b) is float for b in v)
                   for v in h.values())
    # the least-squares minimiser (2, 1) lies in both hulls
    for res in both:
        assert all(lo <= v <= hi for v, (lo, hi) in zip((2.0, 1.0), res.hull().values()))
    assert ls.hull()["a"][1] - ls.hull()["a"][0] < fs.hull()["a"][1] - fs.hull()["a"][0]


def test_contains_takes_a_dict_or_a_sequence(both):
    fs, ls = both
    assert fs.contains({"a": 2.0, "b": 1.0}) and fs.contains([2.0, 1.0])
    assert not fs.contains({"a": 3.0, "b": 1.0})          # 0.5 off at t = 0.5: excluded
    inner = fs.inner[0]
    centre = inner.mean(axis=1)
    assert fs.inner_contains(centre) and fs.contains(centre)
    box = ls.minimizers[0]
    assert ls.contains(box.mean(axis=1)) and ls.contains(dict(zip(ls.params, box[:, 0])))
    assert not ls.contains([3.0, 1.0])


@pytest.mark.parametrize("point, error, match", [
    ({"a": 1.0}, ValueError, "missing: \\['b'\\]"),
    ({"a": 1.0, "b": 1.0, "c": 0.0}, ValueError, "unknown: \\['c'\\]"),
    ([1.0], ValueError, "one value per parameter"),
    ([1.0, np.nan], ValueError, "finite"),
    (["x", 1.0], TypeError, "numbers"),
])
def test_contains_refuses_a_bad_point(both, point, error, match):
    for res in both:
        with pytest.raises(error, match=match):
            res.contains(point)


def test_status_success_message(both):
    fs, ls = both
    for res in both:
        assert res.status == "complete" and res.success is True
        assert isinstance(res.message, str) and res.message
    short = feasible_set(line, DATA, BOX, eps=1e-6, max_boxes=50)
    assert short.status == "budget_exhausted" and not short.success
    assert "max_boxes" in short.message and "still holds" in short.message
    empty = feasible_set(line, Data(inputs={"t": T}, y=2.0 * T + 9.0, error=0.05), BOX,
                         eps=0.01)
    assert empty.is_empty and empty.success and "contradict" in empty.message


def _fields(text: str) -> dict:
    """name -> first value line of an OptimizeResult-style repr (after the title)."""
    out = {}
    for row in text.splitlines()[1:]:
        name, sep, value = row.partition(": ")
        if sep and " " not in name.strip():
            out[name.strip()] = value
    return out


def test_repr_is_one_name_value_line_per_attribute(both):
    fs, ls = both
    for res, title, wanted in ((fs, "FeasibleSet", {"message", "success", "status", "hull",
                                                    "boxes", "eps", "time"}),
                               (ls, "GlobalLSQResult", {"message", "success", "status",
                                                        "minimum", "fun", "x", "hull", "nit",
                                                        "nfev", "time"})):
        text = repr(res)
        assert text.splitlines()[0] == title
        fields = _fields(text)
        assert wanted <= set(fields), text
        assert fields["status"] == repr(res.status) and fields["success"] == "True"
        # names right-aligned: every ": " separator in the same column
        cols = {row.index(": ") for row in text.splitlines()[1:] if ": " in row}
        assert len(cols) == 1, text
        assert "np.float64" not in text


# --- one set of argument checks ------------------------------------------------------------
@pytest.mark.parametrize("func", [feasible_set, global_lsq])
@pytest.mark.parametrize("kwargs, error, match", [
    (dict(model=lambda t, a, b: a * t + b), TypeError, "decorate the function with @model"),
    (dict(data={"t": T}), TypeError, "data must be a boundfit.Data"),
    (dict(data=Data(inputs={"x": T}, y=T, error=0.1)), ValueError, "inputs"),
    (dict(max_boxes=0), ValueError, "max_boxes must be a positive integer"),
    (dict(max_boxes=True), ValueError, "max_boxes must be a positive integer"),
    (dict(callback=3), TypeError, "callback must be a function"),
])
def test_both_check_their_arguments_alike(func, kwargs, error, match):
    args = dict(model=line, data=DATA, box=BOX)
    args.update(kwargs)
    with pytest.raises(error, match=match):
        func(args.pop("model"), args.pop("data"), args.pop("box"), **args)


@pytest.mark.parametrize("kwargs, match", [
    (dict(batch=0), "batch must be a positive integer"),
    (dict(n_local=-1), "n_local must be an integer >= 0"),
    (dict(tol=-1.0), "tol must be a finite number >= 0"),
    (dict(rtol=float("inf")), "rtol must be a finite number >= 0"),
    (dict(xtol=0.0), "xtol must be a finite number > 0"),
    (dict(tol=True), "tol must be a finite number >= 0"),
])
def test_global_lsq_tuning_arguments(kwargs, match):
    with pytest.raises(ValueError, match=match):
        global_lsq(line, DATA, BOX, **kwargs)
