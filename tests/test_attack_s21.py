"""Adversarial review (session 21) of what was built on 18 Dec: the IntervalArray protocol
(sums, dots, combinations, repr), the CSV/option readers (relative and mixed error bounds,
line numbers, --where), summary.json (prediction_band, --json alone, --fail-if-empty),
FeasibleSet's conventions (contains / inner_contains) and the distributed paving.

Each test states one property the documentation promises and checks it against an exact
oracle (Fractions, mpmath) or the serial run. A test that fails here is a bug found (see the
session's report), not an expected failure: none is marked.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import mpmath
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from boundfit import interval as iv
from boundfit.cli import main
from boundfit.interval import IntervalArray
from boundfit.io.problem import Problem, error_value, load_data, load_model
from boundfit.paving.result import FeasibleSet

from strategies import INF, MAX, assert_valid, bounded_intervals, intervals, to_array

FAST = settings(max_examples=60, deadline=None)


# --- the IntervalArray protocol: sums and dots against Fractions --------------------------
def _exact_sum(bounds: list[float]) -> Fraction | float:
    """The exact sum of float bounds (an infinity where one is infinite: all of one sign
    here, since lower bounds are never +inf and upper bounds never -inf)."""
    infinite = [b for b in bounds if math.isinf(b)]
    return infinite[0] if infinite else sum((Fraction(b) for b in bounds), Fraction(0))


def _below(bound: float, exact: Fraction | float) -> bool:
    """bound <= exact, exactly (exact a Fraction or an infinity)."""
    if bound == -INF or exact == INF:
        return True
    return exact != -INF and Fraction(bound) <= exact


def _above(bound: float, exact: Fraction | float) -> bool:
    """bound >= exact, exactly."""
    if bound == INF or exact == -INF:
        return True
    return exact != INF and Fraction(bound) >= exact


def _summary_and_outer_boxes(out):
    """summary.json and the outer boxes (inner, then boundary) of paving.npz in ``out``."""
    summary = json.loads((out / "summary.json").read_text())
    z = np.load(out / "paving.npz")
    return summary, np.concatenate([z["inner"], z["boundary"]])


def _corners_and_centres(boxes, rng, k: int) -> list:
    """The low corner, high corner and centre of k boxes drawn at random (all if fewer)."""
    chosen = boxes[rng.choice(boxes.shape[0], size=min(k, boxes.shape[0]), replace=False)]
    return [p for box in chosen for p in (box[:, 0], box[:, 1], box.mean(axis=1))]


@FAST
@given(st.lists(intervals, min_size=0, max_size=40))
def test_sum_encloses_the_exact_sum_of_the_bounds(pairs):
    """np.sum, .sum() and iv.sum of intervals (infinite ends, empty terms, subnormals,
    values near MAX) contain [sum lo_i, sum hi_i] computed exactly; empty if any term is;
    never a NaN."""
    x = to_array(pairs) if pairs else IntervalArray(np.zeros(0))
    for total in (np.sum(x), x.sum(), iv.sum(x)):
        assert_valid(total)
        if any(p[0] > p[1] for p in pairs):
            assert bool(total.is_empty)
            continue
        assert not bool(total.is_empty)
        assert _below(float(total.lo), _exact_sum([p[0] for p in pairs]))
        assert _above(float(total.hi), _exact_sum([p[1] for p in pairs]))


def test_sum_of_two_huge_intervals_overflows_outward():
    """[1e308, 1e308] + [1e308, 1e308] is [MAX, inf] (the lower bound rounded down stays
    finite, the upper one overflows to inf); the same through a dot with ones."""
    x = IntervalArray([1e308, 1e308])
    for total in (np.sum(x), np.dot(x, np.ones(2)), x @ IntervalArray(np.ones(2))):
        assert float(total.lo) == MAX and float(total.hi) == INF


def _exact_product_range(a: tuple[float, float], b: tuple[float, float]):
    corners = [Fraction(p) * Fraction(q) for p in a for q in b]
    return min(corners), max(corners)


@FAST
@given(st.integers(1, 12).flatmap(lambda n: st.tuples(
    st.lists(bounded_intervals, min_size=n, max_size=n),
    st.lists(bounded_intervals, min_size=n, max_size=n))))
def test_dot_and_matmul_enclose_the_exact_range(ab):
    """np.dot(a, b) and a @ b of bounded interval vectors contain every real
    sum_k a_k b_k with a_k, b_k in them: [sum min corner products, sum max ...] computed
    with Fractions (each corner exact), the result rounded outward (overflow to +-inf)."""
    a_pairs, b_pairs = ab
    a, b = to_array(a_pairs), to_array(b_pairs)
    ranges = [_exact_product_range(p, q) for p, q in zip(a_pairs, b_pairs)]
    lo_exact, hi_exact = sum(r[0] for r in ranges), sum(r[1] for r in ranges)
    for total in (np.dot(a, b), a @ b, iv.dot(a, b)):
        assert_valid(total)
        assert _below(float(total.lo), lo_exact) and _above(float(total.hi), hi_exact)


def test_dot_with_infinite_ends_and_zero_is_nan_free():
    """A zero point times an unbounded interval is [0, 0] (IEEE 1788): the dot of
    [0, 0] . [1, inf] plus [2, 3] . [1, 1] is [2, 3], with no NaN; np.dot with a NaN in a
    float operand is refused, not a NaN bound."""
    a = IntervalArray([0.0, 2.0], [0.0, 3.0])
    b = IntervalArray([1.0, 1.0], [INF, 1.0])
    total = np.dot(a, b)
    assert_valid(total)
    assert (float(total.lo), float(total.hi)) == (2.0, 3.0)
    with pytest.raises((ValueError, TypeError)):
        np.dot(a, np.array([np.nan, 1.0]))


def test_exact_operands_of_where_concatenate_and_stack_convert_outward():
    """Fractions and Decimals mixed with IntervalArrays in np.where / np.concatenate /
    np.stack are enclosed outward (1/3 and 0.1 are not doubles): each result element
    contains the exact value."""
    third, tenth = Fraction(1, 3), Decimal("0.1")
    x = IntervalArray([0.5])
    results = [np.where(np.array([False]), x, np.array([third], dtype=object)),
               np.concatenate([x, np.array([tenth], dtype=object)])[1:],
               np.stack([x[0], IntervalArray(np.array(third, dtype=object))])[1:]]
    exact = [third, Fraction(tenth), third]
    for r, v in zip(results, exact):
        assert Fraction(float(r.lo[0])) <= v <= Fraction(float(r.hi[0])), r


@FAST
@given(st.lists(intervals, min_size=1, max_size=8))
def test_repr_evaluates_back_to_an_equal_array(pairs):
    """repr(IntervalArray) is Python text that evaluates back to the same bounds (every
    float printed so that it reads back exactly, empties and infinities included)."""
    x = to_array(pairs)
    env = {"IntervalArray": IntervalArray, "inf": INF, "nan": math.nan, "np": np}
    back = eval(repr(x), env)  # noqa: S307 - the repr's promise is exactly this
    assert np.array_equal(back.lo, x.lo) and np.array_equal(back.hi, x.hi)
    assert np.array_equal(back.is_empty, x.is_empty)


# --- FeasibleSet conventions -----------------------------------------------------------
def _one_box_set() -> FeasibleSet:
    return FeasibleSet(("a",), inner=np.array([[[0.0, 0.1]]]), boundary=np.zeros((0, 1, 2)),
                       status="complete", box=np.array([[0.0, 1.0]]), eps=0.01)


@pytest.mark.parametrize("point", [
    Fraction(0.1) + Fraction(1, 10**40),                      # just above the double 0.1
    Decimal("0.10000000000000000555111512312578270211815834045410156251"),
])
def test_inner_contains_never_proves_an_exact_point_outside_every_inner_box(point):
    """inner_contains(point) True means "proved consistent": an exact point (a Fraction or
    a Decimal, which a double may not hold) just above the inner box [0, 0.1] (0.1 the
    double) is not in it, so the answer must be False (or a clear error), never True; the
    double 0.1 itself is in it."""
    res = _one_box_set()
    assert res.inner_contains([0.1]) and res.contains({"a": 0.1})
    try:
        inside = res.inner_contains({"a": point})
    except (TypeError, ValueError):
        return
    assert inside is False, f"{point} > 0.1 (the double) was called proved consistent"


def test_contains_refuses_nan_and_wrong_points_clearly():
    """contains / inner_contains refuse NaN, missing or unknown parameters and wrong
    lengths with a ValueError/TypeError naming the parameters (no silent False)."""
    res = _one_box_set()
    for bad in ({"a": math.nan}, {"b": 0.0}, {}, [0.0, 0.0], "a", [None]):
        with pytest.raises((ValueError, TypeError)):
            res.contains(bad)
    assert res.hull() == {"a": (0.0, 0.1)} and res.success


# --- relative and mixed error bounds: the targets against the exact decimals ---------------
_DIGITS = st.integers(0, 10**18)
_DECIMALS = st.builds(lambda sign, m, e: f"{sign}{m}e{e}", st.sampled_from(["", "-"]),
                      _DIGITS, st.integers(-40, 20))


def _targets(tmp: Path, ys: list[str], error: str):
    path = tmp / "rel.csv"
    path.write_text("t,y\n" + "".join(f"{k},{y}\n" for k, y in enumerate(ys)))
    prob = Problem(data=path, params={"a": (0.0, 1.0)}, inputs=["t"], model="a*t",
                   output=["y"], error=error_value(error))
    return load_data(prob, load_model(prob))


@settings(max_examples=40, deadline=None)
@given(st.lists(_DECIMALS, min_size=1, max_size=6),
       st.sampled_from(["", "0.1 + ", "1e-30 + ", "3.3e-7 + "]),
       st.sampled_from(["5%", "0.1%", "33.3%", "1e-9%", "0%"]))
def test_relative_error_targets_enclose_the_exact_decimal_bounds(tmp_path_factory, ys,
                                                                 absolute, percent):
    """--error "E + P%": row k's exact target is [y_k - b_k, y_k + b_k] with b_k = E +
    P/100 |y_k| (decimals, exact): the outer target contains it, the inner target lies in
    it (or is empty), both checked with Fractions."""
    data = _targets(tmp_path_factory.mktemp("rel"), ys, absolute + percent)
    e = Fraction(Decimal(absolute.rstrip(" +") or "0"))
    r = Fraction(Decimal(percent[:-1])) / 100
    for k, text in enumerate(ys):
        y = Fraction(Decimal(text))
        b = e + r * abs(y)
        assert Fraction(float(data.y_lo[k])) <= y - b and y + b <= Fraction(float(data.y_hi[k]))
        if data.inner_lo[k] <= data.inner_hi[k]:
            assert y - b <= Fraction(float(data.inner_lo[k]))
            assert Fraction(float(data.inner_hi[k])) <= y + b


def test_relative_error_of_a_tiny_cell_does_not_hang(tmp_path):
    """A cell "1e-999999999" is a valid decimal (its enclosure is [0, 5e-324], read
    without building 10**999999999, tables.py/convert.py say so); with --error 5% the
    per-row bound E + P/100 |y| must be enclosed as cheaply: the run ends (an answer or a
    clear error) within 9 s (a plain run takes about 1 s; this is a hang check, not a
    timing: 1e-10000000 already takes 9 s, 1e-999999999 minutes). RelativeError.bounds
    builds Fraction(Decimal(cell)), whose denominator is 10**999999999 (minutes of CPU
    and ~400 MB)."""
    data = tmp_path / "tiny.csv"
    data.write_text("t,y\n1,1e-999999999\n2,2\n")
    code = ("import sys; from boundfit.cli import main; sys.exit(main(sys.argv[1:]))")
    argv = ["estimate", "--model", "a*t", "--param", "a=0:2", "--data", str(data),
            "--input", "t", "--output", "y", "--error", "5%", "--json", "-q", "--no-plots"]
    try:
        done = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True,
                              text=True, timeout=9)
    except subprocess.TimeoutExpired:
        pytest.fail("boundfit estimate --error 5% on a cell 1e-999999999 ran past 9 s")
    assert done.returncode in (0, 2) and "Traceback" not in done.stderr, done.stderr


# --- summary.json: prediction_band, line numbers, --json alone, --fail-if-empty ------------
T_TEXT = ["0.1", "0.35", "0.7", "1.3", "2.1", "2.75", "3.3"]
Y_TEXT = ["2.0", "1.62", "1.21", "0.78", "0.45", "0.33", "0.2"]
MODEL = "a*exp(-b*t) + c*sin(3*t)"
PARAMS = ["--param", "a=0:5", "--param", "b=0:3", "--param", "c=-0.2:0.2"]


def _run_estimate(tmp_path: Path, data: Path, out: str | None, *extra: str) -> int:
    argv = ["estimate", "--model", MODEL, *PARAMS, "--data", str(data), "--input", "t",
            "--output", "y", "--error", "0.05", "--eps", "2%", "-q", "--no-plots", *extra]
    return main(argv + (["--out", str(tmp_path / out)] if out else []))


def _model_exact(t_text: str, a: float, b: float, c: float):
    with mpmath.workprec(300):
        t = mpmath.mpf(t_text)              # the decimal the cell spells, to 300 bits
        return a * mpmath.exp(-b * t) + c * mpmath.sin(3 * t)


def test_prediction_band_contains_the_model_at_points_of_the_outer_boxes(tmp_path):
    """summary.json's prediction_band[k] contains f(t_k, p) for every p in the outer
    approximation: at corners, centres and random points of 60 random inner/boundary boxes
    of paving.npz, f evaluated with mpmath at the exact decimal t_k (300 bits, far below
    the bounds' spacing)."""
    data = tmp_path / "d.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T_TEXT, Y_TEXT)))
    assert _run_estimate(tmp_path, data, "o") == 0
    summary, boxes = _summary_and_outer_boxes(tmp_path / "o")
    assert boxes.shape[0] > 10 and len(summary["prediction_band"]) == len(T_TEXT)
    rng = np.random.default_rng(21)
    chosen = boxes[rng.choice(boxes.shape[0], size=min(60, boxes.shape[0]), replace=False)]
    points = []
    for box in chosen:
        lo, hi = box[:, 0], box[:, 1]
        points += [lo, hi, 0.5 * (lo + hi), np.minimum(lo + rng.random(3) * (hi - lo), hi)]
    for row, t_text in zip(summary["prediction_band"], T_TEXT):
        lo, hi = mpmath.mpf(row["lo"]), mpmath.mpf(row["hi"])
        for p in points:
            v = _model_exact(t_text, *map(float, p))
            assert lo <= v <= hi, (row, p.tolist(), mpmath.nstr(v, 20))


def test_band_lines_are_the_file_lines_with_crlf_comments_blanks_and_where(tmp_path):
    """Row numbers in summary.json are the data file's lines (1-based), whatever the line
    endings (CRLF), the comments and blank lines before and between rows, and the rows
    --where drops."""
    rows = ["# a comment", "", "t,y,keep", "# units: h, mg/L", "0.1,2.0,yes", "",
            "0.35,1.62,no", "0.7,1.21,yes", "   # indented comment", "1.3,0.78,yes",
            "2.1,0.45,yes", "2.75,0.33,no", "3.3,0.2,yes"]
    data = tmp_path / "crlf.csv"
    data.write_bytes(("\r\n".join(rows) + "\r\n").encode())
    expected = [k for k, line in enumerate(rows, 1) if line.endswith(",yes")]
    assert _run_estimate(tmp_path, data, "o", "--where", "keep == yes") == 0
    summary = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert [r["line"] for r in summary["prediction_band"]] == expected
    assert [r["index"] for r in summary["prediction_band"]] == list(range(len(expected)))


def test_json_without_out_writes_nothing(tmp_path, monkeypatch, capsys):
    """--json without --out prints summary.json on stdout and writes no file or folder
    (the working directory, the data file's folder and the default output folder stay as
    they were)."""
    data = tmp_path / "d.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T_TEXT, Y_TEXT)))
    work = tmp_path / "cwd"
    work.mkdir()
    monkeypatch.chdir(work)
    before = sorted(p.name for p in tmp_path.rglob("*"))
    assert _run_estimate(tmp_path, data, None, "--json") == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["consistent"] is True and len(printed["prediction_band"]) == len(T_TEXT)
    assert sorted(p.name for p in tmp_path.rglob("*")) == before


def test_fail_if_empty_exits_3_and_says_why(tmp_path, capsys):
    """A proved-empty set with --fail-if-empty exits 3 (0 without it), with one line on
    stderr saying the set is empty; summary.json says consistent false and a null band."""
    data = tmp_path / "d.csv"
    data.write_text("t,y\n" + "".join(f"{t},{float(y) + 50}\n" for t, y in zip(T_TEXT, Y_TEXT)))
    assert _run_estimate(tmp_path, data, "o1") == 0
    capsys.readouterr()
    assert _run_estimate(tmp_path, data, "o2", "--fail-if-empty") == 3
    err = capsys.readouterr().err
    assert "empty" in err.lower() and "Traceback" not in err
    summary = json.loads((tmp_path / "o1" / "summary.json").read_text())
    assert summary["consistent"] is False and summary["prediction_band"] is None


def test_unused_const_is_refused_like_an_unused_param(tmp_path, capsys):
    """--param that the model does not use is refused (exit 2); a --const the model does
    not use is the same kind of mistake (a misspelt name: --const G=9.81 for a model
    using g would be refused as unknown, but G alone is silently ignored)."""
    data = tmp_path / "d.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T_TEXT, Y_TEXT)))
    base = ["estimate", "--data", str(data), "--input", "t", "--output", "y", "--error",
            "0.05", "-q", "--json", "--no-plots"]
    assert main(base + ["--model", "a*t", "--param", "a=0:1", "--param", "b=0:1"]) == 2
    capsys.readouterr()
    assert main(base + ["--model", "a*t", "--param", "a=0:1", "--const", "G=9.81"]) == 2
    err = capsys.readouterr().err
    assert "G" in err and "Traceback" not in err


# --- the distributed paving: the serial run's boxes ------------------------------------
@pytest.fixture(scope="module")
def cluster_client():
    """One LocalCluster of 2 worker processes (1 thread each) for the module."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as local, \
            distributed.Client(local) as client:
        yield client


def test_cluster_paving_with_interval_inputs_and_outliers_is_the_serial_one(monkeypatch,
                                                                          cluster_client):
    """feasible_set(client=...) with interval inputs (exact decimals widened by an input
    error), relative error bounds and one outlier gives the serial run's boxes (sorted),
    its status and hull, tasks cut small so that several run on 2 worker processes."""
    from boundfit.distributed import paving as dist_paving
    from boundfit.estimate.feasible import feasible_set
    from boundfit.paving.resolution import rel
    import tempfile
    monkeypatch.setattr(dist_paving, "LOCAL_SECONDS", 1e-4)
    monkeypatch.setattr(dist_paving, "TASK_SECONDS", 2e-3)
    monkeypatch.setattr(dist_paving, "MIN_TASK_BOXES", 1)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "d.csv"
        ys = list(Y_TEXT)
        ys[3] = "1.9"                                           # the outlier
        path.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T_TEXT, ys)))
        prob = Problem(data=path, params={"a": (0.0, 5.0), "b": (0.0, 3.0),
                                          "c": (-0.2, 0.2)},
                       inputs=["t"], model=MODEL, output=["y"], error=error_value("2% + 0.03"),
                       input_error=Decimal("0.001"))
        model = load_model(prob)
        data = load_data(prob, model)
    box = dict(prob.params)
    serial = feasible_set(model, data, box, eps=rel(4e-3), outliers=1, threads=1)
    other = feasible_set(model, data, box, eps=rel(4e-3), outliers=1, threads=1,
                         client=cluster_client)
    assert other.meta["distributed"]["tasks"] >= 2, other.meta
    assert other.status == serial.status and serial.boundary.shape[0] > 100
    for name in ("inner", "boundary"):
        a, b = (np.asarray(getattr(r, name)).reshape(-1, 6) for r in (serial, other))
        a, b = a[np.lexsort(a.T[::-1])], b[np.lexsort(b.T[::-1])]
        assert a.shape == b.shape and np.array_equal(a, b), name
    assert other.hull() == serial.hull()


# --- the protocol's shapes: numpy's rules, exact on small integers --------------------------
_SHAPES = st.lists(st.integers(0, 3), min_size=1, max_size=4).map(tuple)


@FAST
@given(_SHAPES, st.data())
def test_sum_axes_and_keepdims_follow_numpy_exactly(shape, data):
    """np.sum(x, axis, keepdims) on small integers (sums exact in doubles) gives numpy's
    shape and numpy's values as point intervals, for every axis spelling (None, an int,
    negative, a tuple)."""
    ints = np.arange(int(np.prod(shape)), dtype=float).reshape(shape) - 3
    x = IntervalArray(ints)
    nd = len(shape)
    axis = data.draw(st.one_of(st.none(), st.integers(-nd, nd - 1),
                               st.lists(st.integers(0, nd - 1), unique=True).map(tuple)))
    keep = data.draw(st.booleans())
    want = np.sum(ints, axis=axis, keepdims=keep)
    got = np.sum(x, axis=axis, keepdims=keep)
    assert got.shape == np.shape(want)
    assert np.array_equal(got.lo, want) and np.array_equal(got.hi, want)


@FAST
@given(st.lists(st.integers(1, 3), min_size=1, max_size=3), st.integers(0, 3),
       st.lists(st.integers(1, 3), min_size=0, max_size=2), st.integers(1, 3))
def test_dot_and_matmul_follow_numpy_shapes_exactly(a_lead, n, b_lead, m):
    """np.dot(a, b) for a of shape (..., n) and b of shape (..., n, m) or (n,), and
    a @ b where matmul's leading dimensions broadcast: numpy's shape and numpy's values on
    small integers (exact), empty inner dimension n = 0 included."""
    rng = np.random.default_rng(len(a_lead) * 100 + n * 10 + m)
    a = rng.integers(-4, 5, size=tuple(a_lead) + (n,)).astype(float)
    for b_shape in ((n,), tuple(b_lead) + (n, m)):
        b = rng.integers(-4, 5, size=b_shape).astype(float)
        want = np.dot(a, b)
        got = np.dot(IntervalArray(a), IntervalArray(b))
        assert got.shape == want.shape and np.array_equal(got.lo, want), (a.shape, b.shape)
        assert np.array_equal(got.hi, want)
    b = rng.integers(-4, 5, size=(n, m)).astype(float)
    want = a @ b
    got = IntervalArray(a) @ IntervalArray(b)
    assert got.shape == want.shape and np.array_equal(got.lo, want) and np.array_equal(
        got.hi, want)


def test_concatenate_stack_where_follow_numpy():
    """np.concatenate (axis None and negative), np.stack (negative axis) and np.where
    (a condition of more dimensions than the operands) give numpy's shapes and elements."""
    a, b = np.arange(6.0).reshape(2, 3), -np.arange(6.0).reshape(2, 3)
    x, y = IntervalArray(a), IntervalArray(b)
    cases = [(np.concatenate([x, y], axis=None), np.concatenate([a, b], axis=None)),
             (np.concatenate([x, y], axis=-1), np.concatenate([a, b], axis=-1)),
             (np.stack([x, y], axis=-1), np.stack([a, b], axis=-1)),
             (np.where(np.array([[[True], [False]]] * 2), x, y),
              np.where(np.array([[[True], [False]]] * 2), a, b))]
    for got, want in cases:
        assert got.shape == want.shape and np.array_equal(got.lo, want), (got, want)
        assert np.array_equal(got.hi, want)


def test_predictions_csv_bands_contain_the_model_at_points_of_the_outer_boxes(tmp_path):
    """predictions.csv (--predict) at inputs that are not doubles, far outside the data
    (t = 10, -1) and at 0: each row's y_lo..y_hi contains f(t, p) (mpmath at the exact
    decimal t) at corners, centres and random points of 40 random outer boxes; the inner
    band, where given, lies in the outer one; the input cells keep their values."""
    data = tmp_path / "d.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T_TEXT, Y_TEXT)))
    cells = ["0", "0.123456789012345678901", "1e1", "-1", "2.0000000000000000001"]
    (tmp_path / "p.csv").write_text("t\n" + "\n".join(cells) + "\n")
    assert _run_estimate(tmp_path, data, "o", "--predict", str(tmp_path / "p.csv")) == 0
    lines = (tmp_path / "o" / "predictions.csv").read_text().splitlines()
    assert lines[0].split(",") == ["t", "y_lo", "y_hi", "y_inner_lo", "y_inner_hi"]
    z = np.load(tmp_path / "o" / "paving.npz")
    boxes = np.concatenate([z["inner"], z["boundary"]])
    rng = np.random.default_rng(7)
    chosen = boxes[rng.choice(boxes.shape[0], size=min(40, boxes.shape[0]), replace=False)]
    points = [p for box in chosen for p in (box[:, 0], box[:, 1], box.mean(axis=1),
              np.minimum(box[:, 0] + rng.random(3) * (box[:, 1] - box[:, 0]), box[:, 1]))]
    for cell, line in zip(cells, lines[1:]):
        t, lo, hi, ilo, ihi = line.split(",")
        assert Decimal(t) == Decimal(cell)
        lo, hi = mpmath.mpf(lo), mpmath.mpf(hi)
        if ilo:
            assert lo <= mpmath.mpf(ilo) <= mpmath.mpf(ihi) <= hi
        for p in points:
            v = _model_exact(cell, *map(float, p))
            assert lo <= v <= hi, (cell, p.tolist(), mpmath.nstr(v, 20))


# --- the command: the cluster options, kill -9, the version ----------------------------
def _small_problem(tmp_path: Path) -> list[str]:
    data = tmp_path / "d.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T_TEXT, Y_TEXT)))
    return ["estimate", "--model", "a*exp(-b*t)", "--param", "a=0:5", "--param", "b=0:3",
            "--data", str(data), "--input", "t", "--output", "y", "--error", "0.1", "-q",
            "--no-plots"]


@pytest.mark.parametrize("address", ["", "notaurl", "tcp://127.0.0.1", "tcp://:x"])
def test_a_malformed_scheduler_address_is_bad_input_exit_2(tmp_path, capsys, address):
    """--scheduler with an address that is not one (empty, no port, a bad port) is the
    user's mistake like an unreachable one: exit 2 with one line naming the address and
    what to give, no 'internal error' (exit 1), nothing written."""
    out = tmp_path / "out"
    status = main(_small_problem(tmp_path) + ["--scheduler", address, "--out", str(out)])
    err = capsys.readouterr().err
    assert status == 2, err
    assert "internal error" not in err and "Traceback" not in err and err.count("\n") == 1
    assert not out.exists()


def test_kill_9_while_writing_leaves_the_previous_set_and_the_next_run_completes(tmp_path):
    """SIGKILL while the files are written (the test delay hook holds each file): the
    output folder still holds the previous run's complete set, byte for byte; the next run
    into it (the lock of the killed run is stale: a flock dies with its process) completes
    and leaves one set and nothing beside it but the lock file."""
    import os
    import signal
    import time
    from boundfit.io.estimate_files import WRITE_DELAY_ENV
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "boundfit"] + _small_problem(tmp_path)
    first = subprocess.run(argv + ["--eps", "2%", "--out", str(out)], capture_output=True,
                           text=True, timeout=60)
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    proc = subprocess.Popen(argv + ["--eps", "1%", "--out", str(out)],
                            env=dict(os.environ, **{WRITE_DELAY_ENV: "0.5"}),
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    deadline = time.monotonic() + 30
    while not any(n.startswith(".out.tmp-") and os.listdir(tmp_path / n)
                  for n in os.listdir(tmp_path)):
        assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
        time.sleep(0.005)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=30)
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    again = subprocess.run(argv + ["--eps", "1%", "--out", str(out)], capture_output=True,
                           text=True, timeout=60)
    assert again.returncode == 0, again.stderr
    assert json.loads((out / "summary.json").read_text())["eps"] != json.loads(
        before["summary.json"])["eps"]
    assert sorted(os.listdir(tmp_path)) == [".out.lock", "d.csv", "out"]


@pytest.mark.parametrize("entry", [["-m", "boundfit"], ["-m", "boundfit.cli"]])
def test_version_says_the_version_and_whether_the_c_kernels_are_used(entry):
    """python -m boundfit --version prints 'boundfit VERSION (C kernels: ...)' with the
    installed version (boundfit.__version__) and exits 0; the pure-numpy switch says the
    kernels are not used."""
    import os
    import boundfit
    done = subprocess.run([sys.executable, *entry, "--version"], capture_output=True,
                          text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.startswith(f"boundfit {boundfit.__version__} (C kernels: ")
    pure = subprocess.run([sys.executable, *entry, "--version"], capture_output=True,
                          text=True, timeout=60, env=dict(os.environ, BOUNDFIT_PURE_NUMPY="1"))
    assert pure.returncode == 0 and "in use" not in pure.stdout, pure.stdout


# --- boundfit/checks.py --------------------------------------------------------------
@pytest.mark.parametrize("value", [10**400, -10**400, Fraction(10**400, 3)],
                         ids=["1e400", "-1e400", "fraction"])
def test_real_number_refuses_a_number_beyond_the_doubles_with_a_value_error(value):
    """checks.real_number ('one set of validators ... raises a ValueError that names the
    argument') on an exact number beyond the float64 range (global_lsq(tol=10**400)) is a
    ValueError naming the argument, not float()'s OverflowError."""
    from boundfit import checks
    with pytest.raises(ValueError, match="tol"):
        checks.real_number("tol", value)


def test_prediction_band_with_input_errors_holds_for_every_input_in_its_interval(tmp_path):
    """With --input-error 0.05, --decimal , (semicolons) and a header with units mapped by
    --input "t=t (h)", the true input lies anywhere in [t_k - 0.05, t_k + 0.05] (exact
    decimals): prediction_band[k] contains f(t, p) for t at both ends and inside that
    interval and p at points of 30 random outer boxes (mpmath at 300 bits)."""
    data = tmp_path / "units.csv"
    data.write_text("t (h);y\n" + "".join(f"{t.replace('.', ',')};{y.replace('.', ',')}\n"
                                          for t, y in zip(T_TEXT, Y_TEXT)))
    argv = ["estimate", "--model", MODEL, *PARAMS, "--data", str(data), "--input",
            "t=t (h)", "--output", "y", "--error", "0.1", "--input-error", "0.05",
            "--decimal", ",", "--eps", "3%", "-q", "--no-plots", "--out", str(tmp_path / "o")]
    assert main(argv) == 0
    summary, boxes = _summary_and_outer_boxes(tmp_path / "o")
    points = _corners_and_centres(boxes, np.random.default_rng(5), 30)
    for row, t_text in zip(summary["prediction_band"], T_TEXT):
        lo, hi = mpmath.mpf(row["lo"]), mpmath.mpf(row["hi"])
        t = Decimal(t_text)
        for t_true in (t - Decimal("0.05"), t + Decimal("0.05"), t + Decimal("0.0123")):
            for p in points:
                v = _model_exact(str(t_true), *map(float, p))
                assert lo <= v <= hi, (row, str(t_true), p.tolist(), mpmath.nstr(v, 20))


def test_a_range_as_wide_as_the_doubles_runs_without_numpy_warnings(tmp_path):
    """--param a=-1e308:1e308 is a valid range (finite): the run completes with the hull,
    and nothing but boundfit's own lines reaches stderr: no numpy RuntimeWarning (the
    search box's volume overflows to inf in summary.json's volume)."""
    import warnings
    argv = _small_problem(tmp_path)
    argv[argv.index("a=0:5")] = "a=-1e308:1e308"
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert main(argv + ["--json"]) == 0
    assert [str(w.message) for w in caught if issubclass(w.category, RuntimeWarning)] == []


def test_dot_over_several_blocks_of_products_is_exact_on_integers():
    """A (70, 1000) @ (1000, 3) product spans several blocks of PRODUCTS_PER_BLOCK
    products (rows of the result computed block by block and joined): numpy's values on
    small integers (exact), every row in its place."""
    rng = np.random.default_rng(3)
    a = rng.integers(-9, 10, size=(70, 1000)).astype(float)
    b = rng.integers(-9, 10, size=(1000, 3)).astype(float)
    for got in (IntervalArray(a) @ IntervalArray(b), np.dot(IntervalArray(a), b)):
        assert np.array_equal(got.lo, a @ b) and np.array_equal(got.hi, a @ b)


@pytest.mark.parametrize("where", ["t < 1e999", "t > -1e400"])
def test_where_compares_with_a_number_beyond_the_doubles_exactly_or_says_so(tmp_path,
                                                                            capsys, where):
    """--where compares decimals exactly, so a bound beyond the float64 range is still a
    number: "t < 1e999" keeps every row (each cell is a double-range decimal); if it is
    refused, the message must not call 1e999 "not a number" (it says the range)."""
    argv = _small_problem(tmp_path) + ["--json", "--where", where]
    status = main(argv)
    captured = capsys.readouterr()
    if status == 0:
        kept = json.loads(captured.out)["prediction_band"]
        assert [r["line"] for r in kept] == list(range(2, 2 + len(T_TEXT)))
    else:
        assert status == 2 and "not a number" not in captured.err, captured.err


@settings(max_examples=30, deadline=None)
@given(st.lists(st.tuples(_DECIMALS, _DECIMALS, _DECIMALS,
                          st.integers(0, 10**6).map(lambda k: f"{k}e-7")),
                min_size=1, max_size=5),
       st.tuples(_DECIMALS, _DECIMALS).map(lambda p: tuple(sorted(p, key=Decimal))))
def test_error_pairs_columns_and_interval_data_enclose_the_exact_targets(tmp_path_factory,
                                                                         rows, pair):
    """The exact target of row k is [y - e_hi, y - e_lo] for --error LO:HI (e in [lo, hi]),
    [y - err_k, y + err_k] for an error column, [lo_k, hi_k] for interval data (decimals):
    the outer target contains it, the inner one lies in it (or is empty); Fractions."""
    tmp = tmp_path_factory.mktemp("pairs")
    cells = [(y, min(a, b, key=Decimal), max(a, b, key=Decimal), err) for y, a, b, err in rows]
    path = tmp / "d.csv"
    path.write_text("t,y,lo,hi,err\n" + "".join(f"{k},{y},{lo},{hi},{err}\n"
                                                 for k, (y, lo, hi, err) in enumerate(cells)))
    base = dict(data=path, params={"a": (0.0, 1.0)}, inputs=["t"], model="a*t")
    cases = [(Problem(**base, output=["y"], error=error_value(f"{pair[0]}:{pair[1]}")),
              lambda y, lo, hi, err: (y - Fraction(Decimal(pair[1])),
                                      y - Fraction(Decimal(pair[0])))),
             (Problem(**base, output=["y"], error_column="err"),
              lambda y, lo, hi, err: (y - err, y + err)),
             (Problem(**base, lo_column="lo", hi_column="hi"),
              lambda y, lo, hi, err: (lo, hi))]
    for prob, exact in cases:
        data = load_data(prob, load_model(prob))
        for k, row in enumerate(cells):
            lo, hi = exact(*(Fraction(Decimal(c)) for c in row))
            assert Fraction(float(data.y_lo[k])) <= lo and hi <= Fraction(float(data.y_hi[k]))
            if data.inner_lo[k] <= data.inner_hi[k]:
                assert lo <= Fraction(float(data.inner_lo[k]))
                assert Fraction(float(data.inner_hi[k])) <= hi


def test_vector_prediction_band_contains_both_outputs(tmp_path):
    """A tuple model (x, y) (a tuple --model names its outputs after the --output columns,
    in order), per-output error bounds, the file's columns in another order: the set is
    not empty and prediction_band[k]'s lo and hi lists hold each output's value (mpmath,
    exact decimal input) at points of 30 random outer boxes, in the model's output order."""
    q = ["0.1", "0.5", "0.9", "1.3", "1.7"]
    xs = [f"{1.5 * math.cos(float(v)) + 0.3:.4f}" for v in q]
    ys = [f"{1.5 * math.sin(float(v)) - 0.2:.4f}" for v in q]
    data = tmp_path / "xy.csv"
    data.write_text("q,y,x\n" + "".join(f"{a},{c},{b}\n" for a, b, c in zip(q, xs, ys)))
    argv = ["estimate", "--model", "(r*cos(q) + u, r*sin(q) + v)", "--param", "r=0:3",
            "--param", "u=-1:1", "--param", "v=-1:1", "--data", str(data), "--input", "q",
            "--output", "x,y", "--error", "x=0.01", "--error", "y=0.02", "--eps", "3%", "-q",
            "--no-plots", "--out", str(tmp_path / "o")]
    assert main(argv) == 0
    summary, boxes = _summary_and_outer_boxes(tmp_path / "o")
    points = _corners_and_centres(boxes, np.random.default_rng(11), 30)
    assert summary["outputs"] == ["x", "y"] and summary["consistent"]
    for row, q_text in zip(summary["prediction_band"], q):
        for p in points:
            r, u, v = map(float, p)
            with mpmath.workprec(300):
                t = mpmath.mpf(q_text)
                values = (r * mpmath.cos(t) + u, r * mpmath.sin(t) + v)
            for j, value in enumerate(values):
                assert mpmath.mpf(row["lo"][j]) <= value <= mpmath.mpf(row["hi"][j]), (
                    row, j, p.tolist())


# --- global_lsq against the exact least-squares solution --------------------------------
def _exact_line_fit(t: list[Fraction], y: list[Fraction]):
    """argmin and min of sum (y_k - a t_k - b)^2, from the normal equations (exact)."""
    n, st_, sy = len(t), sum(t), sum(y)
    stt, sty = sum(v * v for v in t), sum(u * v for u, v in zip(t, y))
    a = (n * sty - st_ * sy) / (n * stt - st_ * st_)
    b = (sy - a * st_) / n
    return a, b, sum((v - a * u - b) ** 2 for u, v in zip(t, y))


@pytest.mark.parametrize("decimal_inputs", [False, True], ids=["double-t", "decimal-t"])
def test_global_lsq_encloses_the_exact_minimum_and_minimiser(tmp_path, decimal_inputs):
    """boundfit lsq (global_lsq) on a line fit: the enclosure of the minimum contains the
    exact minimum of S (normal equations in Fractions, at the exact decimal inputs when
    they are not doubles: t = 0.1, 0.2, ...), and the minimisers' hull contains the exact
    argmin."""
    t_text = [f"{k / 10}" if decimal_inputs else f"{k / 8}" for k in range(1, 9)]
    y_text = ["0.31", "0.52", "0.68", "0.93", "1.09", "1.32", "1.48", "1.71"]
    data = tmp_path / "line.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(t_text, y_text)))
    argv = ["lsq", "--model", "a*t + b", "--param", "a=-5:5", "--param", "b=-5:5",
            "--data", str(data), "--input", "t", "--output", "y", "--json", "-q"]
    with pytest.MonkeyPatch.context() as mp:
        import io
        out = io.StringIO()
        mp.setattr(sys, "stdout", out)
        assert main(argv) == 0
    summary = json.loads(out.getvalue())
    assert summary["status"] == "complete"
    t = [Fraction(Decimal(v)) for v in t_text]
    y = [Fraction(Decimal(v)) for v in y_text]
    a, b, smin = _exact_line_fit(t, y)
    lo, hi = summary["minimum"]
    assert Fraction(lo) <= smin <= Fraction(hi), (lo, float(smin), hi)
    hull = summary["minimizers_hull"]
    assert Fraction(hull["a"][0]) <= a <= Fraction(hull["a"][1]), (hull["a"], float(a))
    assert Fraction(hull["b"][0]) <= b <= Fraction(hull["b"][1]), (hull["b"], float(b))


def _decay_minimum(t_text: list[str], y_text: list[str], start) -> tuple[list, object]:
    """The minimiser and minimum of S = sum (y - a exp(-b t) - c)^2 at the exact decimals,
    from the gradient's root near ``start`` (mpmath, 80 digits: far below the spacing of
    the doubles of the enclosures)."""
    with mpmath.workdps(80):
        t = [mpmath.mpf(v) for v in t_text]
        y = [mpmath.mpf(v) for v in y_text]

        def gradient(a, b, c):
            r = [yk - a * mpmath.exp(-b * tk) - c for tk, yk in zip(t, y)]
            e = [mpmath.exp(-b * tk) for tk in t]
            return [-2 * mpmath.fsum(rk * ek for rk, ek in zip(r, e)),
                    2 * mpmath.fsum(rk * a * tk * ek for rk, tk, ek in zip(r, t, e)),
                    -2 * mpmath.fsum(r)]
        x = mpmath.findroot(gradient, [mpmath.mpf(float(v)) for v in start])
        a, b, c = x[0], x[1], x[2]
        smin = mpmath.fsum((yk - a * mpmath.exp(-b * tk) - c) ** 2 for tk, yk in zip(t, y))
        return [a, b, c], smin


def test_global_lsq_on_the_cluster_encloses_the_exact_minimum(monkeypatch, cluster_client):
    """global_lsq(client=...) with tasks cut small (several run) on a decay with an offset
    and decimal data (t = 0.16 k, y to 3 decimals): its enclosure of the minimum contains
    the exact minimum of S and its minimisers' hull the exact argmin (mpmath, the
    gradient's root at 80 digits), as the serial run's do."""
    from boundfit import Data, global_lsq
    from boundfit.distributed import lsq as dist_lsq
    from boundfit.io.expression import parse_model
    monkeypatch.setattr(dist_lsq, "LOCAL_SECONDS", 1e-4)
    monkeypatch.setattr(dist_lsq, "TASK_SECONDS", 2e-2)
    monkeypatch.setattr(dist_lsq, "MIN_TASK_BOXES", 1)
    rng = np.random.default_rng(3)
    t_text = [f"{0.16 * k:.2f}" for k in range(26)]
    y_text = [f"{2 * math.exp(-0.7 * float(t)) + 0.3 + 0.01 * rng.standard_normal():.3f}"
              for t in t_text]
    model = parse_model("a*exp(-b*t) + c", ["t"], ["a", "b", "c"])
    data = Data({"t": iv.enclose([Decimal(v) for v in t_text])},
                y=iv.enclose([Decimal(v) for v in y_text]))
    box = {"a": (0, 5), "b": (0, 3), "c": (-1, 1)}
    for res in (global_lsq(model, data, box), global_lsq(model, data, box,
                                                          client=cluster_client)):
        assert res.status == "complete"
        x, smin = _decay_minimum(t_text, y_text, list(res.x))
        assert mpmath.mpf(float(res.minimum.lo)) <= smin <= mpmath.mpf(float(res.minimum.hi))
        for p, v in zip("abc", x):
            lo, hi = res.hull()[p]
            assert lo <= v <= hi, (p, lo, mpmath.nstr(v, 20), hi)
    assert res.distributed["tasks"] >= 2, res.distributed


@pytest.mark.parametrize("sig, status", [("SIGINT", 130), ("SIGTERM", 143)])
def test_a_signal_during_the_solve_stops_it_and_leaves_the_previous_set(tmp_path, sig,
                                                                        status):
    """Ctrl-C / SIGTERM while the paving runs (a 50 s solve, signalled after 1.5 s): the
    command stops (within 6 s of the signal: the C loop checks for signals), exits
    130 / 143, says 'interrupted', and the output folder holds the previous run's set
    byte for byte, with nothing beside it but the lock file."""
    import os
    import signal
    import time
    data = tmp_path / "d.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T_TEXT, Y_TEXT)))
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "boundfit", "estimate", "--model", MODEL, *PARAMS,
            "--data", str(data), "--input", "t", "--output", "y", "--error", "0.05", "-q",
            "--no-plots", "--out", str(out)]
    first = subprocess.run(argv + ["--eps", "2%"], capture_output=True, text=True, timeout=60)
    assert first.returncode == 0, first.stderr
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    proc = subprocess.Popen(argv + ["--eps", "0.01%"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    time.sleep(1.5)
    assert proc.poll() is None
    proc.send_signal(getattr(signal, sig))
    try:
        _, err = proc.communicate(timeout=6)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail(f"{sig} during the solve: the command was still running 6 s later")
    assert proc.returncode == status, err
    assert "interrupted" in err and "Traceback" not in err
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    assert sorted(os.listdir(tmp_path)) == [".out.lock", "d.csv", "out"]


def test_ctrl_c_with_local_workers_stops_and_leaves_no_worker_processes(tmp_path):
    """Ctrl-C while --local-workers 2 solves (once its worker processes run): exit 130
    within 15 s, 'interrupted', nothing written, and none of the processes the command
    started (the LocalCluster's nannies and workers) is still alive 5 s later."""
    psutil = pytest.importorskip("psutil")
    pytest.importorskip("distributed")
    import signal
    import time
    data = tmp_path / "d.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T_TEXT, Y_TEXT)))
    out = tmp_path / "out"
    argv = [sys.executable, "-m", "boundfit", "estimate", "--model", MODEL, *PARAMS,
            "--data", str(data), "--input", "t", "--output", "y", "--error", "0.05", "-q",
            "--no-plots", "--eps", "0.01%", "--local-workers", "2", "--out", str(out)]
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    parent = psutil.Process(proc.pid)
    deadline = time.monotonic() + 30
    children: list = []
    while len(children) < 2 and time.monotonic() < deadline:
        assert proc.poll() is None, proc.communicate()
        children = parent.children(recursive=True)
        time.sleep(0.2)
    assert len(children) >= 2, "the local workers never started"
    time.sleep(2.0)
    proc.send_signal(signal.SIGINT)
    try:
        _, err = proc.communicate(timeout=15)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        pytest.fail("Ctrl-C with --local-workers: still running 15 s later")
    assert proc.returncode == 130 and "interrupted" in err, err
    assert not out.exists()
    gone, alive = psutil.wait_procs(children, timeout=5)
    for c in alive:
        c.kill()
    assert alive == [], [c.pid for c in alive]


def test_prediction_band_over_a_covering_of_many_boxes_contains_the_model(tmp_path):
    """With more boxes than ROW_BAND_CELLS / N (N = 300 rows), the band at the data rows
    is computed over a Z-order covering of the outer boxes (hulls of neighbours): it must
    still contain f(t_k, p) at points of random outer boxes (mpmath, exact decimal t)."""
    from boundfit.io.estimate_files import ROW_BAND_CELLS
    rng = np.random.default_rng(17)
    t_text = [f"{k / 100:.2f}" for k in range(300)]
    y_text = [f"{2 * math.exp(-0.7 * t) + 0.05 * math.sin(3 * t) + 0.02 * noise:.4f}"
              for t, noise in zip(np.arange(300) / 100, rng.uniform(-1, 1, 300))]
    data = tmp_path / "many.csv"
    data.write_text("t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(t_text, y_text)))
    argv = ["estimate", "--model", MODEL, *PARAMS, "--data", str(data), "--input", "t",
            "--output", "y", "--error", "0.05", "--eps", "0.2%", "-q", "--no-plots",
            "--out", str(tmp_path / "o")]
    assert main(argv) == 0
    summary, boxes = _summary_and_outer_boxes(tmp_path / "o")
    assert boxes.shape[0] > ROW_BAND_CELLS // len(t_text), boxes.shape   # a covering
    chosen = boxes[rng.choice(boxes.shape[0], size=15, replace=False)]
    points = [p for box in chosen for p in (box[:, 0], box[:, 1])]
    for row, t_text_k in list(zip(summary["prediction_band"], t_text))[::10]:
        lo, hi = mpmath.mpf(row["lo"]), mpmath.mpf(row["hi"])
        for p in points:
            v = _model_exact(t_text_k, *map(float, p))
            assert lo <= v <= hi, (row, p.tolist(), mpmath.nstr(v, 20))
