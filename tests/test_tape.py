"""The C contractor (contract/_tape.c) against the numpy path it replaces.

Both run the same sweeps with the same rounding kernels, so on one box at a time (where the
C per-box stopping rule and the numpy per-chunk rule coincide) they must give the same
boxes bit for bit: for the feasible side and the complement, with the intersection and
with the q-relaxed intersection, with and without the mean value contractor, on models
that use every operation of the tape (+ - * / neg sqr sqrt, interval inputs).
"""

from __future__ import annotations

import importlib

import numpy as np
import pytest

from boundfit import Data, cos, feasible_set, model, sin, sqrt
from boundfit import interval as iv
from boundfit.contract import tape as tape_module

sivia = importlib.import_module("boundfit.paving.sivia")

needs_tape = pytest.mark.skipif(tape_module._tape is None or not tape_module.rnd.USE_ACCEL,
                                reason="the C contractor is not built")


@model(inputs=["theta"], params=["L1", "L2"])
def crank(theta, L1, L2):
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2)


@model(inputs=["t"], params=["a", "b", "c"])
def rational(t, a, b, c):
    return (a * t - b) / (1 + c**2 * t) - (-a) * b + sqrt(c**2 + t)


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
    return (compiled, plain), (compiled.complement(), plain.complement())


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
def test_unsupported_operations_fall_back_to_numpy():
    @model(inputs=["t"], params=["k"])
    def decay(t, k):
        return sin(k * t)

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
                           t.n_params)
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
