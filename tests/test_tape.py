"""The C contractor (contract/_tape.c) against the numpy path it replaces.

Both run the same sweeps with the same rounding kernels and the same per-box stopping rule
(a box leaves the sweeps once no width shrank by ``ratio``), so they give the same boxes bit
for bit: a box's contraction, for the feasible side and the complement, with the
intersection and with the q-relaxed intersection, with and without the mean value
contractor, on models that use every operation of the tape (+ - * / neg sqr sqrt abs,
interval inputs); and hence whole pavings (random problems, below). Where sin, cos, exp or
log of a parameter is in the model, the C library's functions and numpy's may differ by an
ulp now and then; a contraction then differs by a few ulps, and so may the paving: both are
guaranteed (outer contains every feasible point, inner boxes are feasible), which
tests/test_inner_rigour.py and tests/test_feasible.py check on each path.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from unittest import mock

from hypothesis import given, strategies as st

from boundfit import Data, atan2, cos, exp, feasible_set, log, model, sin, sqrt
from boundfit import interval as iv
from boundfit.contract import tape as tape_module
from itf_records import bound_arrays, intervals
from paths import crank, needs_tape, sivia
from strategies import examples


@model(inputs=["t"], params=["a", "b", "c"])
def rational(t, a, b, c):
    return (a * t - b) / (1 + c**2 * t) - (-a) * b + sqrt(c**2 + t) + abs(a - 2 * t)


def _crank_case(n, seed):
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rng = np.random.default_rng(seed)
    y = crank(theta, 2.0, 6.0) + rng.uniform(-0.1, 0.1, n)
    return crank, Data(inputs={"theta": theta}, y=y, error=0.1), np.array([2.0, 6.0])


def _rational_case(n, seed):
    rng = np.random.default_rng(seed)
    t = rng.uniform(0.5, 3.0, n)
    truth = np.array([1.0, -0.5, 0.7])
    y = rational(t, *truth) + rng.uniform(-0.05, 0.05, n)
    inputs = {"t": iv.IntervalArray(t - 1e-3, t + 1e-3)}        # uncertain inputs: live data
    return rational, Data(inputs=inputs, y=y, error=0.05), truth


def _pair(model_, data, q, mv_width):
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    compiled = sivia._Constraints.make(model_, data.inputs, targets, q, mv_width)
    plain = sivia._Constraints.make(model_, data.inputs, targets, q, mv_width, compiled=False)
    assert compiled.tape is not None and plain.tape is None
    inner = (data.inner_lo, data.inner_hi)
    return (compiled, plain), (compiled.complement(*inner), plain.complement(*inner))


def _random_boxes(rng, centre, count):
    for _ in range(count):
        c = centre + rng.normal(0, 1, centre.size) * 10 ** rng.uniform(-4, 0.3)
        w = 10 ** rng.uniform(-4, 0.3, centre.size)
        yield (c - w)[None], (c + w)[None]


@needs_tape
@pytest.mark.parametrize("case", [_crank_case, _rational_case])
@pytest.mark.parametrize("q", [0, 3])
@pytest.mark.parametrize("mv", [False, True])
def test_same_boxes_as_numpy(case, q, mv):
    model_, data, centre = case(40, seed=q)
    mv_width = np.full(centre.size, 0.5 if mv else -1.0)
    rng = np.random.default_rng(7)
    outcomes = {"empty": 0, "narrowed": 0, "kept": 0}
    for lo, hi in _random_boxes(rng, centre, 60):
        for compiled, plain in _pair(model_, data, q, mv_width):
            got = compiled.contract(lo, hi, 3, 0.1)
            want = plain.contract(lo, hi, 3, 0.1)
            np.testing.assert_array_equal(got[0], want[0])
            np.testing.assert_array_equal(got[1], want[1])
            kind = ("empty" if (got[0] > got[1]).any() else
                    "kept" if np.array_equal(got[0], lo) and np.array_equal(got[1], hi)
                    else "narrowed")
            outcomes[kind] += 1
    assert min(outcomes.values()) > 0, outcomes      # every kind of outcome was compared


@model(inputs=["t"], params=["a", "b"])
def homographic(t, a, b):
    return (a * t + 1) / (b - t)


@model(inputs=["t"], params=["a", "b"])
def shifted_root(t, a, b):
    return sqrt(a * t - b) + a * b


PAVING_CASES = {   # model, box, truth, eps
    "homographic": (homographic, {"a": (-1.0, 3.0), "b": (0.0, 8.0)}, (1.0, 5.0), 0.1),
    "shifted_root": (shifted_root, {"a": (0.0, 4.0), "b": (-2.0, 2.0)}, (2.0, 0.5), 0.1),
    "crank": (crank, {"L1": (0.0, 10.0), "L2": (0.0, 20.0)}, (2.0, 6.0), 0.2),
    "rational": (rational, {"a": (0.0, 2.0), "b": (-1.0, 0.0), "c": (0.0, 1.5)},
                 (1.0, -0.5, 0.7), 0.3),
}


@st.composite
def paving_problems(draw):
    name = draw(st.sampled_from(sorted(PAVING_CASES)))
    mdl, box, truth, eps = PAVING_CASES[name]
    n = draw(st.integers(2, 8))
    q = draw(st.integers(0, min(2, n - 1)))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    t = rng.uniform(0.5, 3.0, n)
    E = draw(st.sampled_from([0.1, 1.0 / 3.0, 0.05, 0.3]))
    y = np.asarray(mdl(t, *truth), dtype=float) + E * rng.uniform(-1.1, 1.1, n)
    y[:q] += 3.0
    inputs = {mdl.inputs[0]: iv.IntervalArray(t - 1e-3, t + 1e-3)
              if draw(st.booleans()) else t}
    kind = draw(st.sampled_from(["symmetric", "asymmetric", "interval"]))
    if kind == "symmetric":
        data = Data(inputs=inputs, y=y, error=E)
    elif kind == "asymmetric":
        data = Data(inputs=inputs, y=y, error=(-E / 3, E))
    else:
        data = Data(inputs=inputs, y_lo=y - E, y_hi=y + E / 7)
    return mdl, data, box, q, eps * draw(st.sampled_from([1.0, 0.5]))


@needs_tape
@examples(12)
@given(paving_problems())
def test_same_pavings_as_numpy(problem):
    """Whole pavings of random problems without sin, cos, exp or log of a parameter
    ((a t + 1)/(b - t), sqrt(a t - b) + a b, the crank, a rational model with interval
    inputs), with outliers, asymmetric errors and interval data: the same inner and
    boundary boxes, bit for bit, on the C path and on the numpy path."""
    mdl, data, box, q, eps = problem
    # the paths agree whatever the hull refinement's cap: 64 rounds (not 256) keep the
    # numpy path's per-round Python loop short
    with mock.patch.object(sivia, "HULL_ROUNDS", 64):
        compiled = feasible_set(mdl, data, box=box, eps=eps, outliers=q)
        with mock.patch.object(sivia, "compile_tape", lambda *args, **kwargs: None):
            plain = feasible_set(mdl, data, box=box, eps=eps, outliers=q)
    np.testing.assert_array_equal(compiled.inner, plain.inner)
    np.testing.assert_array_equal(compiled.boundary, plain.boundary)
    assert compiled.status == plain.status
    assert compiled.meta["steps"] == plain.meta["steps"]


@needs_tape
def test_numpy_sweeps_stop_box_by_box():
    """A chunk of boxes on the numpy path gives each box what it gets alone (the C rule),
    also where the boxes of the chunk need different numbers of sweeps."""
    mdl, box, truth, _ = PAVING_CASES["homographic"]
    t = np.linspace(0.5, 3.0, 9)
    data = Data(inputs={"t": t}, y=np.asarray(mdl(t, *truth), dtype=float), error=0.1)
    (compiled, plain), (c_side, p_side) = _pair(mdl, data, 0, np.full(2, 0.3))
    rng = np.random.default_rng(4)
    boxes = list(_random_boxes(rng, np.array(truth), 40))
    lo = np.concatenate([b[0] for b in boxes])
    hi = np.concatenate([b[1] for b in boxes])
    for side, c in ((plain, compiled), (p_side, c_side)):
        got = side.contract(lo, hi, 3, 0.1)
        for i, (b_lo, b_hi) in enumerate(boxes):
            alone = side.contract(b_lo, b_hi, 3, 0.1)
            np.testing.assert_array_equal(got[0][i], alone[0][0])
            np.testing.assert_array_equal(got[1][i], alone[1][0])
        np.testing.assert_array_equal(got[0], c.contract(lo, hi, 3, 0.1)[0])
        np.testing.assert_array_equal(got[1], c.contract(lo, hi, 3, 0.1)[1])


@model(inputs=["theta"], params=["L1", "L2", "e", "theta0"])
def offset_crank(theta, L1, L2, e, theta0):
    return L1 * cos(theta + theta0) + sqrt(L2**2 - (L1 * sin(theta + theta0) - e)**2)


def _assert_nearly_the_numpy_boxes(model_, data, truth, mv, seed):
    """C and numpy contractions of random boxes around ``truth``: the same emptiness, and
    bounds within 1e-12 of the box width; both outcomes seen."""
    outcomes = {"empty": 0, "narrowed": 0}
    for compiled, plain in _pair(model_, data, 0, np.full(truth.size, 0.5 if mv else -1.0)):
        for lo, hi in _random_boxes(np.random.default_rng(seed), truth, 60):
            got, want = compiled.contract(lo, hi, 3, 0.1), plain.contract(lo, hi, 3, 0.1)
            empty = (got[0] > got[1]).any()
            assert empty == (want[0] > want[1]).any()
            if not empty:
                scale = (hi - lo).max()
                assert np.abs(got[0] - want[0]).max() <= 1e-12 * scale
                assert np.abs(got[1] - want[1]).max() <= 1e-12 * scale
            outcomes["empty" if empty else "narrowed"] += 1
    assert min(outcomes.values()) > 0, outcomes


@needs_tape
@pytest.mark.parametrize("mv", [False, True])
def test_with_live_sin_cos_nearly_the_same_boxes_as_numpy(mv):
    """sin and cos of a parameter: the reverse rules use glibc's asin/acos, the numpy path
    numpy's, which differ by an ulp now and then; the boxes agree to a few ulps of the box
    width, and both are rigorous (the kernels are checked on their own below)."""
    theta = np.linspace(0, 2 * np.pi, 60, endpoint=False)
    rng = np.random.default_rng(2)
    truth = np.array([2.0, 6.0, 0.5, 0.05])
    data = Data(inputs={"theta": theta}, y=offset_crank(theta, *truth) + rng.uniform(-0.1, 0.1, 60),
                error=0.1)
    _assert_nearly_the_numpy_boxes(offset_crank, data, truth, mv, seed=4)


@model(inputs=["t"], params=["a", "b", "c"])
def kinetics(t, a, b, c):
    return a * exp(-b * t) + log(c + t)


@needs_tape
@pytest.mark.parametrize("mv", [False, True])
def test_with_live_exp_log_nearly_the_same_boxes_as_numpy(mv):
    """exp and log of a parameter: the C library's functions and numpy's differ by an ulp
    now and then, so the boxes agree to a few ulps of the box width."""
    rng = np.random.default_rng(3)
    t = np.linspace(0.1, 4.0, 50)
    truth = np.array([2.0, 0.7, 1.5])
    data = Data(inputs={"t": t}, y=kinetics(t, *truth) + rng.uniform(-0.02, 0.02, 50),
                error=0.02)
    _assert_nearly_the_numpy_boxes(kinetics, data, truth, mv, seed=6)


@model(inputs=["lx", "ly"], params=["x", "y"])
def bearing(lx, ly, x, y):
    return atan2(ly - y, lx - x)


@model(inputs=["t"], params=["a", "b"])
def arm_angle(t, a, b):
    return atan2(a * sin(t) + b, a * cos(t) - 0.3 * b)


@needs_tape
@pytest.mark.parametrize("mv", [False, True])
@pytest.mark.parametrize("case", ["bearing", "arm"])
def test_with_live_atan2_nearly_the_same_boxes_as_numpy(case, mv):
    """atan2 of parameters (each argument depending on one parameter; both on both): the C
    library's atan2 and numpy's may differ by an ulp, so the boxes agree to a few ulps of
    the box width (the kernels are compared in tests/test_atan2.py)."""
    rng = np.random.default_rng(8)
    if case == "bearing":
        marks = np.array([[6.0, 1.0], [-4.0, 5.0], [-5.0, -0.2], [1.0, -7.0], [3.0, 8.0]])
        truth = np.array([0.7, -0.4])
        mdl, inputs = bearing, {"lx": marks[:, 0], "ly": marks[:, 1]}
    else:
        truth = np.array([2.0, 0.5])
        mdl, inputs = arm_angle, {"t": np.linspace(0, 2 * np.pi, 40, endpoint=False)}
    y = mdl(*inputs.values(), *truth)
    data = Data(inputs=inputs, y=y + rng.uniform(-0.02, 0.02, y.size), error=0.02)
    _assert_nearly_the_numpy_boxes(mdl, data, truth, mv, seed=9)


@needs_tape
def test_an_atan2_node_needs_two_arguments():
    """atan2 is binary (opcode 14, after the unary ones): a node without its second
    argument is refused, as a unary node with one is."""
    marks = np.array([[6.0, 1.0], [-4.0, 5.0]])
    data = Data(inputs={"lx": marks[:, 0], "ly": marks[:, 1]}, y=np.zeros(2), error=0.1)
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    side = sivia._Constraints.make(bearing, data.inputs, targets, 0, np.ones(2))
    t = side.tape
    node = int(np.flatnonzero(t.op == 14)[0])
    arg1 = t.arg1.copy()
    arg1[node] = -1
    bad = tape_module.Tape(t.op, t.arg0, arg1, t.live, t.data_lo, t.data_hi, t.n_params,
                           t.outputs)
    with pytest.raises(ValueError, match=f"bad node {node}"):
        bad.contract(np.zeros((1, 2)), np.ones((1, 2)), side.sets_lo, side.sets_hi, 2, False,
                     3, 0.1, np.ones(2))
    got = t.contract(np.zeros((1, 2)), np.ones((1, 2)), side.sets_lo, side.sets_hi, 2, False,
                     3, 0.1, np.ones(2))
    assert got[0].shape == (1, 2)


@model(inputs=["t"], params=["a", "b"])
def pole(t, a, b):
    return a / (b - t) + sqrt(a * b)


@needs_tape
@pytest.mark.parametrize("mv", [-1.0, 0.5, 1e300])
def test_same_boxes_as_numpy_on_extreme_boxes(mv):
    """Boxes up to 1e300 wide, point boxes, divisors containing 0 (extended division,
    entire intermediate values), square roots of partly negative intervals."""
    t = np.linspace(0, 3, 30)
    data = Data(inputs={"t": t}, y=pole(t, 2.0, 5.0), error=0.5)
    rng = np.random.default_rng(12)
    for compiled, plain in _pair(pole, data, 0, np.full(2, mv)):
        for trial in range(100):
            kind = trial % 4
            c = rng.normal(0, 1, 2) * 10 ** rng.uniform(-3, 3 if kind else 300, 2)
            w = np.zeros(2) if kind == 3 else 10 ** rng.uniform(-16, 3 if kind else 300, 2)
            with np.errstate(over="ignore"):
                lo, hi = (c - w)[None], (c + w)[None]
            if not np.all(np.isfinite(lo) & np.isfinite(hi)):
                continue
            got, want = compiled.contract(lo, hi, 3, 0.1), plain.contract(lo, hi, 3, 0.1)
            np.testing.assert_array_equal(got[0], want[0])
            np.testing.assert_array_equal(got[1], want[1])


@needs_tape
def test_same_boxes_as_numpy_for_a_batch():
    """A chunk of boxes: each C box is the numpy one run on its own."""
    model_, data, centre = _crank_case(30, seed=1)
    (compiled, plain), _ = _pair(model_, data, 0, np.full(2, 0.2))
    rng = np.random.default_rng(3)
    boxes = list(_random_boxes(rng, centre, 25))
    lo = np.concatenate([b[0] for b in boxes])
    hi = np.concatenate([b[1] for b in boxes])
    got_lo, got_hi = compiled.contract(lo, hi, 3, 0.1)
    for i, (b_lo, b_hi) in enumerate(boxes):
        want_lo, want_hi = plain.contract(b_lo, b_hi, 3, 0.1)
        np.testing.assert_array_equal(got_lo[i], want_lo[0])
        np.testing.assert_array_equal(got_hi[i], want_hi[0])


@needs_tape
@pytest.mark.parametrize("q", [0, 3])
def test_blocks_of_measurements_change_nothing(q):
    """The C contractor bounds its memory by taking the measurements a block at a time;
    the boxes are the same whatever the block size (here 7 and 16 against one block)."""
    model_, data, centre = _crank_case(40, seed=5)
    changed = 0
    for side, _ in _pair(model_, data, q, np.full(2, 0.5)):
        lo = np.concatenate([b[0] for b in _random_boxes(np.random.default_rng(9), centre, 40)])
        hi = np.concatenate([b[1] for b in _random_boxes(np.random.default_rng(9), centre, 40)])
        args = (side.sets_lo, side.sets_hi, side.required, side.complement_of is not None, 3,
                0.1, side.mv_width)
        whole = side.tape.contract(lo, hi, *args)
        for block in (7, 16):
            got = side.tape.contract(lo, hi, *args, block=block)
            np.testing.assert_array_equal(got[0], whole[0])
            np.testing.assert_array_equal(got[1], whole[1])
        changed += int(not (np.array_equal(whole[0], lo) and np.array_equal(whole[1], hi)))
    assert changed                                      # some boxes were narrowed


@needs_tape
def test_unsupported_operations_fall_back_to_numpy():
    @model(inputs=["t"], params=["k"])
    def decay(t, k):
        return (k * t) ** 3

    data = Data(inputs={"t": np.linspace(0, 1, 5)}, y=np.zeros(5), error=0.1)
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    assert sivia._Constraints.make(decay, data.inputs, targets, 0, np.ones(1)).tape is None
    # the numbers only depend on the inputs here: cos(theta) is data, the tape is used
    assert sivia._Constraints.make(crank, {"theta": np.zeros(5)}, targets, 0,
                                   np.ones(2)).tape is not None


@needs_tape
def test_bad_tape_is_a_clear_error():
    model_, data, _ = _crank_case(10, seed=0)
    (compiled, _), _ = _pair(model_, data, 0, np.ones(2))
    t = compiled.tape
    bad = tape_module.Tape(t.op, np.full_like(t.arg0, 99), t.arg1, t.live, t.data_lo, t.data_hi,
                           t.n_params, t.outputs)
    with pytest.raises(ValueError, match="bad node"):
        bad.contract(np.zeros((1, 2)), np.ones((1, 2)), compiled.sets_lo, compiled.sets_hi, 10,
                     False, 3, 0.1, np.ones(2))
    with pytest.raises(ValueError, match="required"):
        t.contract(np.zeros((1, 2)), np.ones((1, 2)), compiled.sets_lo, compiled.sets_hi, 11,
                   False, 3, 0.1, np.ones(2))


@model(inputs=["t"], params=["a", "b"])
def root(t, a, b):
    return sqrt(b - a * a * t)


@pytest.mark.parametrize("compiled", [True, False])
def test_points_where_the_model_is_undefined_are_never_inner(compiled, monkeypatch):
    """S = {0 <= b - a^2 <= 1} from sqrt(b - a^2) in [-0.5, 1]: below the parabola the model
    is undefined, so those points are outside S, though they satisfy no complement
    constraint either (f <= -0.5 has no solution). Inner boxes must avoid them."""
    if not compiled:
        monkeypatch.setattr(sivia, "compile_tape", lambda *args, **kwargs: None)
    data = Data(inputs={"t": np.array([1.0])}, y=np.array([0.25]), error=0.75)
    res = feasible_set(root, data, box={"a": (-2, 2), "b": (-2, 2)}, eps=0.05)
    assert len(res.inner) > 50
    rng = np.random.default_rng(0)
    for box in res.inner:
        corners = np.array(np.meshgrid(*box)).reshape(2, -1).T
        points = np.vstack([corners, rng.uniform(box[:, 0], box[:, 1], size=(50, 2))])
        a, b = points[:, 0], points[:, 1]
        assert np.all(b - a * a >= 0) and np.all(b - a * a <= 1 + 1e-12)
    # the band between b = a^2 and b = a^2 + 1 inside the box has area (8 sqrt 2 - 4) / 3
    area = (8 * np.sqrt(2) - 4) / 3
    assert 0.95 * area < res.volume()["inner"] <= area <= res.volume()["outer"] < 1.05 * area


# --- the element kernels of the tape ---------------------------------------------------

def _kernel(name, *operands):
    """The C kernel over interval operands (IntervalArrays); an IntervalArray."""
    bounds = []
    for x in operands:
        bounds += [np.ascontiguousarray(x.lo, dtype=float), np.ascontiguousarray(x.hi, dtype=float)]
    lo, hi = np.empty(bounds[0].size), np.empty(bounds[0].size)
    tape_module._tape.kernel(name, lo, hi, *bounds)
    return lo, hi


def _random_intervals(rng, n, scale):
    """Intervals of every width around points of every magnitude, with some half-lines,
    points, zeros and empties."""
    mid = rng.choice([-1, 1], n) * 10 ** rng.uniform(-8, np.log10(scale), n)
    mid[rng.random(n) < 0.05] = 0.0
    with np.errstate(over="ignore"):                    # overflows are half-lines
        half = 10 ** rng.uniform(-17, np.log10(scale), n) * np.abs(mid).clip(1e-3)
        half[rng.random(n) < 0.1] = 0.0
        lo, hi = mid - half, mid + half
    lo[rng.random(n) < 0.03] = -np.inf
    hi[rng.random(n) < 0.03] = np.inf
    empty = rng.random(n) < 0.03
    lo[empty], hi[empty] = np.inf, -np.inf
    return iv.IntervalArray._make(lo, hi, True)


def _ordinal(x):
    bits = np.ascontiguousarray(x, dtype=np.float64).view(np.int64)
    return np.where(bits < 0, -(bits & 0x7FFF_FFFF_FFFF_FFFF), bits)


@needs_tape
@pytest.mark.parametrize("name", ["sin", "cos"])
@pytest.mark.parametrize("scale", [10.0, 1e6, 1e300])
def test_sin_cos_kernels_are_the_numpy_ones(name, scale):
    x = _random_intervals(np.random.default_rng(int(scale) % 1000), 20000, scale)
    near = np.arange(-40, 40) * (np.pi / 4)                 # near extrema and zeros
    x = iv.concatenate([x, iv.IntervalArray(near - 1e-12, near + 1e-12),
                        iv.IntervalArray(near, near)])
    lo, hi = _kernel(name, x)
    want = getattr(iv, name)(x)
    np.testing.assert_array_equal(lo, want.lo)
    np.testing.assert_array_equal(hi, want.hi)


@needs_tape
@pytest.mark.parametrize("name", ["sqr_rev", "sqrt_rev", "abs_rev", "abs"])
def test_square_root_and_abs_kernels_are_the_numpy_ones(name):
    rng = np.random.default_rng(5)
    c, x = _random_intervals(rng, 20000, 1e10), _random_intervals(rng, 20000, 1e10)
    operands = (c,) if name == "abs" else (c, x)
    lo, hi = _kernel(name, *operands)
    want = getattr(iv, name)(*operands)
    np.testing.assert_array_equal(lo, want.lo)
    np.testing.assert_array_equal(hi, want.hi)


@needs_tape
def test_mul_rev_kernel_contains_numpy_and_equals_it_for_bounded_factors():
    rng = np.random.default_rng(6)
    b, c, x = (_random_intervals(rng, 30000, 1e8) for _ in range(3))
    lo, hi = _kernel("mul_rev", b, c, x)
    want = iv.mul_rev(b, c, x)
    empty = want.lo > want.hi
    assert np.all(empty | ((lo <= want.lo) & (hi >= want.hi)))
    # the numpy path drops the point 0 where c / b only approaches it (b unbounded)
    bounded = np.isfinite(b.lo) & np.isfinite(b.hi)
    np.testing.assert_array_equal(lo[bounded], want.lo[bounded])
    np.testing.assert_array_equal(hi[bounded], want.hi[bounded])


@needs_tape
@pytest.mark.parametrize("name", ["add", "sub"])
def test_sum_row_kernels_are_numpy_bits_in_moderate_and_other_rows(name):
    """The C row loops of + and - skip the overflow guards where every bound of the row is
    finite with magnitude <= 2**1000 (moderate_row): the same bits as the numpy kernels, in
    rows that are moderate (edges 2**1000 and its neighbours, subnormals, zeros of both
    signs, ulp-close opposite values) and in rows that are not (one huge, infinite or empty
    operand among them)."""
    rng = np.random.default_rng(23)
    edge = np.array([2.0**1000, np.nextafter(2.0**1000, 0), 5e-324, 0.0, -0.0, 1.0,
                     np.nextafter(1.0, 2.0), 2.0**-1022, 3.0 * 2.0**999])
    pool = np.concatenate([edge, -edge, rng.standard_normal(2000) *
                           10.0**rng.integers(-320, 300, 2000)])
    op = iv.add if name == "add" else iv.sub
    for extra in (None, 2.0**1000 * 1.5, np.inf, "empty"):
        ends = rng.choice(pool, (4, 5000))
        if extra is not None and extra != "empty":
            ends[1, 11] = extra
        a = iv.IntervalArray(np.minimum(ends[0], ends[1]), np.maximum(ends[0], ends[1]))
        if extra == "empty":
            a = iv.IntervalArray(a.lo, a.hi, empty=np.arange(5000) == 7)
        b = iv.IntervalArray(np.minimum(ends[2], ends[3]), np.maximum(ends[2], ends[3]))
        lo, hi = _kernel(name, a, b)
        want = op(a, b)
        empty = want.lo > want.hi                # C writes an empty sum as [MAX, -MAX]
        assert np.array_equal(lo > hi, empty)
        for got, ref in ((lo, want.lo), (hi, want.hi)):
            np.testing.assert_array_equal(got[~empty], ref[~empty])
            np.testing.assert_array_equal(np.signbit(got[~empty]), np.signbit(ref[~empty]))


@needs_tape
@pytest.mark.parametrize("name", ["sin_rev", "cos_rev"])
def test_sin_cos_reverse_kernels(name):
    """Rigour: every float x' of x with f(x') in c (decided with mpmath) is kept. Tightness:
    within a few ulps of the numpy kernel (glibc's asin/acos here, numpy's own there)."""
    import mpmath
    rng = np.random.default_rng(8)
    n = 4000
    x = _random_intervals(rng, n, 50.0)
    finite = np.isfinite(x.lo) & np.isfinite(x.hi) & (x.lo <= x.hi)
    points = np.where(finite, np.where(finite, x.lo, 0) + rng.random(n) *
                      np.where(finite, x.hi - x.lo, 0), 0.0)
    f = np.sin(points) if name == "sin_rev" else np.cos(points)
    width = 10 ** rng.uniform(-16, 0, n)
    c = iv.IntervalArray(np.maximum(f - width * rng.random(n), -2.0), f + width * rng.random(n))
    c = iv.IntervalArray._make(np.where(x.lo > x.hi, np.inf, c.lo),
                               np.where(x.lo > x.hi, -np.inf, c.hi), True)
    lo, hi = _kernel(name, c, x)
    mp_f = mpmath.sin if name == "sin_rev" else mpmath.cos
    for k in range(n):
        if not (x.lo[k] <= points[k] <= x.hi[k]):
            continue
        with mpmath.workprec(200):
            value = mp_f(mpmath.mpf(points[k]))
        if c.lo[k] <= value <= c.hi[k]:
            assert lo[k] <= points[k] <= hi[k], (k, x[k], c[k], points[k], lo[k], hi[k])
    want = getattr(iv, name)(c, x)
    both = (lo <= hi) & (want.lo <= want.hi)
    assert np.all((lo > hi) == (want.lo > want.hi))
    assert np.abs(_ordinal(lo[both]) - _ordinal(want.lo[both])).max() <= 2 * 2 + 1
    assert np.abs(_ordinal(hi[both]) - _ordinal(want.hi[both])).max() <= 2 * 2 + 1


ITF_DATA = Path(__file__).resolve().parent / "data" / "itf1788_reverse.json"
ITF_OPS = {"sqrRev": ("sqr_rev", 1), "absRev": ("abs_rev", 1), "sinRev": ("sin_rev", 1),
           "cosRev": ("cos_rev", 1), "mulRev": ("mul_rev", 2)}


@needs_tape
@pytest.mark.parametrize("op", sorted(ITF_OPS))
def test_reverse_kernels_contain_the_itf1788_results(op):
    """The ITF1788 vectors of the reverse operations the tape uses: every C result contains
    the tightest one; sqrRev and absRev are tightest; sinRev and cosRev within the libm
    margin; mulRev tightest, except that it may keep the point 0 where the quotient only
    approaches it."""
    name, n_fixed = ITF_OPS[op]
    records = [r for r in json.loads(ITF_DATA.read_text()) if r["op"] == op]
    assert records
    columns = []
    for k in range(n_fixed + 1):        # the optional last operand x is entire by default
        columns.append(intervals([r["args_hex"][k] if len(r["args_hex"]) > k
                                  else ["-inf", "inf"] for r in records]))
    lo, hi = _kernel(name, *columns)
    t_lo, t_hi = bound_arrays([r.get("tightest_hex", r["expected_hex"]) for r in records])
    t_empty = t_lo > t_hi
    assert np.all(t_empty | ((lo <= t_lo) & (hi >= t_hi))), op
    both = ~t_empty & (lo <= hi)
    wider = np.maximum(_ordinal(t_lo[both]) - _ordinal(lo[both]),
                       _ordinal(hi[both]) - _ordinal(t_hi[both]))
    if op == "mulRev":
        extra = wider > 0
        assert np.all((lo[both][extra] == 0) | (hi[both][extra] == 0)), op
        assert np.all((lo <= hi) == ~t_empty | (lo == 0) | (hi == 0))
    else:
        assert wider.max(initial=0) <= (0 if op in ("sqrRev", "absRev") else 2 * 2 + 1), op
        assert np.all((lo > hi) == t_empty), op


@needs_tape
@pytest.mark.parametrize("name", ["exp", "log"])
def test_exp_log_kernels(name):
    """The C library's exp and log (numpy has its own on AVX-512): within a few ulps of
    numpy's kernels, and containing the function of every interval's endpoints (mpmath);
    the reverse rules, x & log(c) and x & exp(c), likewise."""
    import mpmath
    rng = np.random.default_rng(11)
    x = _random_intervals(rng, 20000, 700.0)
    c = _random_intervals(rng, 20000, 50.0)
    mp_f = mpmath.exp if name == "exp" else mpmath.log
    lo, hi = _kernel(name, x)
    for got, want in (((lo, hi), getattr(iv, name)(x)),
                      (_kernel(name + "_rev", c, x),
                       iv.intersect(x, (iv.log if name == "exp" else iv.exp)(c)))):
        assert np.all((got[0] > got[1]) == (want.lo > want.hi))
        both = got[0] <= got[1]
        assert np.abs(_ordinal(got[0][both]) - _ordinal(want.lo[both])).max() <= 2 * 2 + 1
        assert np.abs(_ordinal(got[1][both]) - _ordinal(want.hi[both])).max() <= 2 * 2 + 1
    inside = (lo <= hi) & np.isfinite(x.lo) & np.isfinite(x.hi) & (x.lo > 0)
    for k in np.flatnonzero(inside)[:2000]:
        with mpmath.workprec(120):
            assert lo[k] <= mp_f(mpmath.mpf(x.lo[k])) and mp_f(mpmath.mpf(x.hi[k])) <= hi[k]


@model(inputs=["t"], params=["p"])
def reciprocal(t, p):
    return t / p


@needs_tape
def test_mean_value_centre_of_a_half_line_lies_in_it():
    """The centre of [2, inf] is MAX (as IntervalArray.mid), not 0 (where 1/p has no
    value): the mean value pass must not empty a box of feasible points."""
    targets = [iv.IntervalArray(np.array([[0.0]]), np.array([[0.5]]))]
    for mv_width in (np.inf, 1e300):
        got = sivia._Constraints.make(reciprocal, {"t": np.array([1.0])}, targets, 0,
                                      np.full(1, mv_width))
        want = sivia._Constraints.make(reciprocal, {"t": np.array([1.0])}, targets, 0,
                                       np.full(1, mv_width), compiled=False)
        lo, hi = np.array([[1.0]]), np.array([[np.inf]])
        result = got.contract(lo, hi, 3, 0.1)
        assert result[0][0, 0] <= 3.0 <= result[1][0, 0]        # 1/3 is in [0, 0.5]
        np.testing.assert_array_equal(result[0], want.contract(lo, hi, 3, 0.1)[0])


@model(inputs=["t"], params=["a"])
def with_unused_part(t, a):
    unused = sqrt(a)                                    # noqa: F841 (never returned)
    return a * t


@pytest.mark.parametrize("compiled", [True, False])
def test_a_sub_expression_the_model_does_not_return_does_not_restrict_it(compiled):
    """a * t is defined for a < 0; the unused sqrt(a) must not cut those points."""
    assert "sqrt" not in with_unused_part.text
    data = Data(inputs={"t": np.array([1.0, 2.0])}, y=np.array([-1.5, -3.0]), error=0.6)
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    side = sivia._Constraints.make(with_unused_part, data.inputs, targets, 0, np.ones(1),
                                   compiled=compiled)
    lo, hi = side.contract(np.array([[-2.0]]), np.array([[-1.0]]), 3, 0.1)
    assert lo[0, 0] <= -1.5 <= hi[0, 0]


def test_more_parameters_than_the_c_contractor_takes_fall_back_to_numpy():
    names = [f"p{i}" for i in range(tape_module.MAX_PARAMS + 1)]
    namespace: dict = {}
    exec(f"def f(t, {', '.join(names)}):\n    return t * ({' + '.join(names)})", namespace)
    many = model(inputs=["t"], params=names)(namespace["f"])
    data = Data(inputs={"t": np.array([1.0])}, y=np.array([0.0]), error=1.0)
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    side = sivia._Constraints.make(many, data.inputs, targets, 0, np.ones(len(names)))
    assert side.tape is None
    lo, hi = side.contract(np.full((1, len(names)), -1.0), np.full((1, len(names)), 0.01), 2, 0.1)
    assert np.all(lo <= hi)
