"""atan2(y, x) over boxes (interval/atan2.py) and in the C tape (contract/atan2.h).

* Forward, numpy and C kernels alike: ITF1788's atan2 vectors (containment, emptiness and at
  most LIBM_ULPS ulps from the tightest result), and random boxes of every kind (signed
  zeros, subnormals, half-lines, the origin on an edge, the branch cut) against an
  independent mpmath oracle: the hull of the exact angles at the four corners (the origin
  and doubly infinite corners left out), or [-pi, pi] where the box crosses the cut; points
  sampled in the box, at exact mpmath angles, always inside.
* Reverse (no ITF vectors exist): every sampled point (y, x) of the box whose exact angle
  lies in Z stays in the narrowed box (points at corners, on edges, next to the axes and the
  cut), the result lies inside the inputs, and a narrow cone contracts to x tan Z.
* End to end: a range-and-bearing localisation (bearings atan2(ly - y, lx - x) +- E to known
  landmarks) through ``@model`` with ``boundfit.atan2`` and ``np.arctan2``, and through the
  CLI's model language, on the C and numpy paths: every point of a dense grid that satisfies
  all constraints exactly (mpmath where the float test is not conclusive) lies in the outer
  boxes, points sampled in inner boxes satisfy them, the truth is inside.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from unittest import mock

import mpmath
import numpy as np
import pytest
from hypothesis import given, strategies as st
from mpmath import mpf

import boundfit
from boundfit import Data, FeasibleSet, feasible_set, model
from boundfit import interval as iv
from boundfit.cli import main
from boundfit.contract import tape as tape_module
from boundfit.interval.atan2 import HALF_PI_HI, HALF_PI_LO, PI_HI, PI_LO, atan2, atan2_rev
from boundfit.interval.rounding import LIBM_ULPS
from itf_records import bounds
from paths import needs_tape, sivia
from strategies import (ENTIRE, MAX, batch, examples, nonempty_intervals, ordinal, round_down,
                        round_up, to_array)

INF = math.inf
ITF_EXTRA = Path(__file__).resolve().parent / "data" / "itf1788_extra.json"


# --- the two implementations: numpy, and the C kernels of the tape ------------------------

def _bounds_of(*operands):
    out = []
    for x in operands:
        out += [np.ascontiguousarray(x.lo, dtype=float).ravel(),
                np.ascontiguousarray(x.hi, dtype=float).ravel()]
    return out


def _c_kernel(name, *operands):
    bounds_ = _bounds_of(*operands)
    lo, hi = np.empty(bounds_[0].size), np.empty(bounds_[0].size)
    tape_module._tape.kernel(name, lo, hi, *bounds_)
    return lo, hi


def _c_atan2(y, x):
    return _c_kernel("atan2", y, x)


def _numpy_atan2(y, x):
    r = atan2(y, x)
    return r.lo.ravel(), r.hi.ravel()


def _c_atan2_rev(z, y, x):
    return _c_kernel("atan2_rev_y", z, y, x), _c_kernel("atan2_rev_x", z, y, x)


def _numpy_atan2_rev(z, y, x):
    ny, nx = atan2_rev(z, y, x)
    return (ny.lo.ravel(), ny.hi.ravel()), (nx.lo.ravel(), nx.hi.ravel())


FORWARD = [pytest.param(_numpy_atan2, id="numpy"), pytest.param(_c_atan2, id="C", marks=needs_tape)]
REVERSE = [pytest.param(_numpy_atan2_rev, id="numpy"),
           pytest.param(_c_atan2_rev, id="C", marks=needs_tape)]


def _ulps(a, b):
    return abs(ordinal(float(a)) - ordinal(float(b)))


# --- forward: ITF1788 -----------------------------------------------------------------------

def _itf_records():
    records = json.loads(ITF_EXTRA.read_text())
    return [r for r in records if r["op"] == "atan2"]


@pytest.mark.parametrize("f", FORWARD)
def test_itf1788_vectors(f):
    """The 207 atan2 cases of libieeep1788_elem.itl and atan2.itl (args [Y, X]): the same
    empty sets, every expected interval contained, each bound at most LIBM_ULPS ulps beyond
    the tightest one (exact where the result is an axis direction: 0, pi/2 or pi)."""
    records = _itf_records()
    assert len(records) == 207
    ys = [bounds(r["args_hex"][0]) for r in records]
    xs = [bounds(r["args_hex"][1]) for r in records]
    lo, hi = f(to_array(ys), to_array(xs))
    worst = 0
    for r, l, h in zip(records, lo, hi):
        want = bounds(r["expected_hex"])
        if want[0] > want[1]:
            assert l == INF and h == -INF, r["itl"]
            continue
        assert l <= want[0] and h >= want[1], (r["itl"], l.hex(), h.hex())
        worst = max(worst, _ulps(l, want[0]), _ulps(h, want[1]))
        if want[0] in (0.0, PI_LO, HALF_PI_LO, -PI_HI, -HALF_PI_HI):
            assert l == want[0], r["itl"]
        if want[1] in (0.0, PI_HI, HALF_PI_HI, -PI_LO, -HALF_PI_LO):
            assert h == want[1], r["itl"]
    assert worst <= LIBM_ULPS


# --- forward: the corner oracle --------------------------------------------------------------

def _corner_angle(y: float, x: float):
    """The exact angle at a corner with at most one infinite coordinate (the limit along
    the box: atan2(y, +inf) = 0, atan2(y >= 0, -inf) = pi, atan2(+-inf, x) = +-pi/2)."""
    if math.isinf(x):
        return mpf(0) if x > 0 else (mpmath.pi if y >= 0 else -mpmath.pi)
    if math.isinf(y):
        return mpmath.pi / 2 if y > 0 else -mpmath.pi / 2
    return mpmath.atan2(mpf(y), mpf(x))


def _oracle(y, x):
    """The exact hull of atan2 over the box minus the origin: None where that is empty."""
    (yl, yh), (xl, xh) = y, x
    if yl > yh or xl > xh or (yl == yh == 0 and xl == xh == 0):
        return None
    if xl < 0 and yl < 0 <= yh:
        return -mpmath.pi, mpmath.pi
    values = [_corner_angle(a, b) for a in (yl, yh) for b in (xl, xh)
              if not (a == 0 and b == 0) and not (math.isinf(a) and math.isinf(b))]
    return min(values), max(values)


def _special_boxes():
    """Boxes around the axes, the cut and the origin, with infinities and signed zeros."""
    ends = [-INF, -2.0, -1.0, -1e-300, -5e-324, -0.0, 0.0, 5e-324, 1e-300, 0.5, 1.0, 3.0, INF]
    pairs = [(a, b) for a in ends for b in ends if a <= b and a < INF and b > -INF]
    return [(y, x) for y in pairs for x in pairs]


@pytest.mark.parametrize("f", FORWARD)
def test_special_boxes_against_the_corner_oracle(f):
    boxes = _special_boxes()
    lo, hi = f(to_array([b[0] for b in boxes]), to_array([b[1] for b in boxes]))
    with mpmath.workprec(200):
        for (y, x), l, h in zip(boxes, lo, hi):
            _assert_tight_enclosure(_oracle(y, x), l, h, (y, x))


def _assert_tight_enclosure(want, lo, hi, where):
    if want is None:
        assert lo == INF and hi == -INF, where
        return
    assert mpf(lo) <= want[0] and mpf(hi) >= want[1], (where, lo, hi)
    assert _ulps(lo, round_down(want[0])) <= LIBM_ULPS, (where, lo)
    assert _ulps(hi, round_up(want[1])) <= LIBM_ULPS, (where, hi)


boxes = batch(st.tuples(nonempty_intervals, nonempty_intervals), max_size=30)


@pytest.mark.parametrize("f", FORWARD)
@examples(150)
@given(boxes, st.integers(0, 2**32 - 1))
def test_random_boxes_against_the_corner_oracle_and_sampled_points(f, pairs, seed):
    lo, hi = f(to_array([p[0] for p in pairs]), to_array([p[1] for p in pairs]))
    rng = np.random.default_rng(seed)
    with mpmath.workprec(200):
        for (y, x), l, h in zip(pairs, lo, hi):
            want = _oracle(y, x)
            _assert_tight_enclosure(want, l, h, (y, x))
            for py, px in _sample(rng, y, x, 8):
                if py != 0 or px != 0:
                    angle = mpmath.atan2(mpf(py), mpf(px))
                    assert mpf(l) <= angle <= mpf(h), ((y, x), (py, px))


def _sample(rng, y, x, n):
    """Finite points of the box: its (finite) corners, points next to the axes, random."""
    def values(a):
        lo, hi = max(a[0], -MAX), min(a[1], MAX)
        near = [v for v in (0.0, 5e-324, -5e-324, 1e-300, -1e-300) if lo <= v <= hi]
        inside = 2 * (lo / 2 + rng.random(n) * (hi / 2 - lo / 2))      # no overflow
        return [lo, hi] + near + list(np.clip(inside, lo, hi))
    ys, xs = values(y), values(x)
    return [(a, b) for a in ys[:4] for b in xs[:4]] + list(zip(ys, xs))


def test_signed_zeros_are_one_zero():
    """[-0, -0] is the same set as [0, 0]: atan2(-0, x < 0) is pi, not -pi."""
    r = atan2(iv.IntervalArray(-0.0, -0.0), iv.IntervalArray(-2.0, -1.0))
    assert (float(r.lo), float(r.hi)) == (PI_LO, PI_HI)
    r = atan2(iv.IntervalArray(-0.0, 1.0), iv.IntervalArray(-0.0, 0.0))
    assert (float(r.lo), float(r.hi)) == (HALF_PI_LO, HALF_PI_HI)


def test_broadcasting_and_the_ufunc():
    y = iv.IntervalArray(np.arange(3.0).reshape(3, 1), np.arange(3.0).reshape(3, 1) + 1)
    x = iv.IntervalArray(np.array([-2.0, -1.0, 1.0, 2.0]), np.array([-1.0, 1.0, 2.0, 3.0]))
    r = atan2(y, x)
    assert r.shape == (3, 4)
    for i in range(3):
        for j in range(4):
            one = atan2(y[i, 0], x[j])
            assert (r.lo[i, j], r.hi[i, j]) == (float(one.lo), float(one.hi))
    via_ufunc = np.arctan2(y, x)
    np.testing.assert_array_equal(via_ufunc.lo, r.lo)
    np.testing.assert_array_equal(via_ufunc.hi, r.hi)
    assert atan2(1.0, 1.0).shape == ()
    assert float(atan2(1, 1).lo) < math.pi / 4 < float(atan2(1, 1).hi)
    assert atan2(iv.empty(2), 1.0).is_empty.all()


# --- reverse ----------------------------------------------------------------------------------

def _angles(points):
    return [mpmath.atan2(mpf(py), mpf(px)) for py, px in points]


def _assert_keeps_every_point(rev, triples, rng):
    zs = to_array([t[0] for t in triples])
    (yl, yh), (xl, xh) = rev(zs, to_array([t[1] for t in triples]),
                             to_array([t[2] for t in triples]))
    kept = 0
    with mpmath.workprec(200):
        for k, (z, y, x) in enumerate(triples):
            assert np.isnan([yl[k], yh[k], xl[k], xh[k]]).sum() == 0
            if yl[k] <= yh[k]:                              # inside the inputs
                assert y[0] <= yl[k] and yh[k] <= y[1] and x[0] <= xl[k] and xh[k] <= x[1]
                assert xl[k] <= xh[k]
            else:
                assert xl[k] > xh[k]                        # both empty together
            points = [p for p in _sample(rng, y, x, 12) if p != (0.0, 0.0)]
            for (py, px), angle in zip(points, _angles(points)):
                if mpf(z[0]) <= angle <= mpf(z[1]):
                    assert yl[k] <= py <= yh[k] and xl[k] <= px <= xh[k], (z, y, x, py, px)
                    kept += 1
    return kept


def _cone_triples(rng, n):
    """Z near and across the axes and the cut, and boxes around a point of its cone."""
    centres = rng.choice([0.0, math.pi / 2, -math.pi / 2, math.pi, -math.pi, 0.3, 2.0, -2.5], n)
    centres = centres + rng.normal(0, 1e-3, n) * rng.choice([0.0, 1.0, 1e-9], n)
    below, above = 10 ** rng.uniform(-12, 0, n), 10 ** rng.uniform(-12, 0, n)
    radius = 10 ** rng.uniform(-3, 3, n)
    triples = []
    for c, w, v, r in zip(centres, below, above, radius):
        t = c + rng.uniform(-w, v)
        py, px = r * math.sin(t), r * math.cos(t)
        dy, dx = r * 10 ** rng.uniform(-12, 0.5, 2) * rng.random((2, 2))
        triples.append(((float(c - w), float(c + v)), (py - dy[0], py + dy[1]),
                        (px - dx[0], px + dx[1])))
    return triples


@pytest.mark.parametrize("rev", REVERSE)
def test_reverse_keeps_every_point_near_the_axes_and_the_cut(rev):
    rng = np.random.default_rng(11)
    triples = _cone_triples(rng, 400)
    triples += [((PI_LO, PI_HI), (-1.0, 1.0), (-2.0, -1.0)),   # the cut itself
                ((-PI_HI, -3.0), (-1.0, 1.0), (-2.0, -1.0)),   # just below it
                ((0.0, 0.0), (-1.0, 1.0), (0.0, 2.0)),         # the positive x axis
                ((HALF_PI_LO, HALF_PI_HI), (-1.0, 3.0), (-1.0, 1.0)),
                ((-4.0, 4.0), ENTIRE, ENTIRE), ((0.1, 0.2), (0.0, 0.0), (0.0, 0.0))]
    assert _assert_keeps_every_point(rev, triples, rng) > 1000


@pytest.mark.parametrize("rev", REVERSE)
@examples(100)
@given(batch(st.tuples(nonempty_intervals, nonempty_intervals, nonempty_intervals), 20),
       st.integers(0, 2**32 - 1))
def test_reverse_keeps_every_point_of_random_boxes(rev, triples, seed):
    _assert_keeps_every_point(rev, triples, np.random.default_rng(seed))


@pytest.mark.parametrize("rev", REVERSE)
def test_reverse_contracts_a_cone_to_the_slopes(rev):
    """y = x tan t on the cone t in [0.5, 0.6] over x in [1, 2]: y in [tan 0.5, 2 tan 0.6]
    (to 1e-12); then x = y / tan t; and boxes the cone misses become empty."""
    z = iv.IntervalArray([0.5, 0.5, -0.2, 3.0], [0.6, 0.6, -0.1, 3.1])
    y = iv.IntervalArray([0.0, 0.0, 1.0, 1.0], [10.0, 0.5, 2.0, 2.0])
    x = iv.IntervalArray([1.0, 0.0, 1.0, 1.0], [2.0, 10.0, 2.0, 2.0])
    (yl, yh), (xl, xh) = rev(z, y, x)
    assert math.tan(0.5) - 1e-12 <= yl[0] <= math.tan(0.5) and 2 * math.tan(0.6) <= yh[0]
    assert yh[0] <= 2 * math.tan(0.6) + 1e-12 and (xl[0], xh[0]) == (1.0, 2.0)
    # y <= 0.5: x = y cot t <= 0.5 / tan 0.5
    assert (yl[1], yh[1]) == (0.0, 0.5) and xh[1] <= 0.5 / math.tan(0.5) + 1e-12
    assert yl[2] > yh[2] and xl[2] > xh[2]          # y > 0 cannot give a negative angle
    assert yl[3] > yh[3] and xl[3] > xh[3]          # x > 0 cannot give an angle near pi


# --- the C tape's kernels are the numpy ones ----------------------------------------------

def _random_intervals(rng, n):
    mid = rng.choice([-1, 1], n) * 10 ** rng.uniform(-8, 3, n)
    mid[rng.random(n) < 0.1] = 0.0
    half = 10 ** rng.uniform(-17, 3, n) * np.abs(mid).clip(1e-3)
    half[rng.random(n) < 0.1] = 0.0
    lo, hi = mid - half, mid + half
    lo[rng.random(n) < 0.05] = -INF
    hi[rng.random(n) < 0.05] = INF
    empty = rng.random(n) < 0.03
    lo[empty], hi[empty] = INF, -INF
    return iv.IntervalArray._make(lo, hi, True)


@needs_tape
def test_c_kernels_agree_with_numpy():
    """On 20000 random boxes: the forward kernels within LIBM_ULPS ulps of each other (both
    are at most that far outside the tightest result), with the same empty sets; the
    reverse kernels bit for bit wherever the forward ones agree (the rest of the rule is
    sin, cos, sqr, sqrt, +, *, / and intersections, the same kernels in both)."""
    rng = np.random.default_rng(5)
    y, x = _random_intervals(rng, 20000), _random_intervals(rng, 20000)
    z = _random_intervals(rng, 20000)
    (c_lo, c_hi), (n_lo, n_hi) = _c_atan2(y, x), _numpy_atan2(y, x)
    empty = n_lo > n_hi
    np.testing.assert_array_equal(c_lo > c_hi, empty)
    for c, n in ((c_lo[~empty], n_lo[~empty]), (c_hi[~empty], n_hi[~empty])):
        assert np.abs(_ordinals(c) - _ordinals(n)).max(initial=0) <= LIBM_ULPS
    same = ((c_lo == n_lo) & (c_hi == n_hi)) | empty
    for (cr_lo, cr_hi), (nr_lo, nr_hi) in zip(_c_atan2_rev(z, y, x), _numpy_atan2_rev(z, y, x)):
        np.testing.assert_array_equal(cr_lo[same], nr_lo[same])
        np.testing.assert_array_equal(cr_hi[same], nr_hi[same])
        assert (nr_lo[same] < nr_hi[same]).sum() > 1000       # many nonempty results compared


def _ordinals(a):
    bits = np.ascontiguousarray(a, dtype=np.float64).view(np.int64)
    return np.where(bits < 0, -(bits & 0x7FFF_FFFF_FFFF_FFFF), bits)


# --- end to end: range-and-bearing localisation --------------------------------------------

@model(inputs=["lx", "ly"], params=["x", "y"])
def bearing(lx, ly, x, y):
    return boundfit.atan2(ly - y, lx - x)


@model(inputs=["lx", "ly"], params=["x", "y"])
def bearing_ufunc(lx, ly, x, y):
    return np.arctan2(ly - y, lx - x)


#: landmarks around the truth (0.7, -0.4); the third is to its left, just above: a bearing
#: near pi, so that the paving's boxes cross the branch cut
LANDMARKS = np.array([[6.0, 1.0], [-4.0, 5.0], [-5.0, -0.2], [1.0, -7.0], [3.0, 8.0]])
TRUTH = (0.7, -0.4)
ERROR = 0.02
BOX = {"x": (-3.0, 3.0), "y": (-3.0, 3.0)}


def bearing_data():
    rng = np.random.default_rng(3)
    exact = np.arctan2(LANDMARKS[:, 1] - TRUTH[1], LANDMARKS[:, 0] - TRUTH[0])
    y = exact + rng.uniform(-ERROR, ERROR, len(LANDMARKS)) * 0.9
    assert np.all(y + ERROR < math.pi)         # the targets do not reach beyond pi
    return Data(inputs={"lx": LANDMARKS[:, 0], "ly": LANDMARKS[:, 1]}, y=y, error=ERROR)


def _feasible(points, data):
    """Which points (x, y) satisfy |atan2(ly - y, lx - x) - y_k| <= E for every k, decided
    exactly (mpmath) where the float test is within 1e-9 of the bound."""
    x, y = points[:, :1], points[:, 1:]
    (lx, ly), bearings = LANDMARKS.T[:, None, :], data.y[None, :]
    gap = np.abs(np.arctan2(ly - y, lx - x) - bearings)
    sure_in, sure_out = gap <= ERROR - 1e-9, gap > ERROR + 1e-9
    for i, k in zip(*np.nonzero(~sure_in & ~sure_out)):
        with mpmath.workprec(200):
            angle = mpmath.atan2(mpf(ly[0, k]) - mpf(y[i, 0]), mpf(lx[0, k]) - mpf(x[i, 0]))
            sure_in[i, k] = abs(angle - mpf(data.y[k])) <= mpf(ERROR)
    return sure_in.all(axis=1)


def _inside_any(points, boxes):
    if len(boxes) == 0:
        return np.zeros(len(points), bool)
    p = points[:, None, :]
    return ((boxes[None, :, :, 0] <= p) & (p <= boxes[None, :, :, 1])).all(axis=2).any(axis=1)


def _check_paving(res, data):
    grid = np.stack(np.meshgrid(np.linspace(0.3, 1.1, 161), np.linspace(-0.8, 0.0, 161)),
                    axis=-1).reshape(-1, 2)
    feasible = _feasible(grid, data)
    assert feasible.sum() > 500
    outer = np.concatenate([res.inner, res.boundary])
    assert np.all(_inside_any(grid[feasible], outer))
    assert _inside_any(np.array([TRUTH]), outer)[0]
    rng = np.random.default_rng(0)
    boxes = res.inner[rng.choice(len(res.inner), min(len(res.inner), 200), replace=False)]
    samples = np.concatenate([rng.uniform(boxes[:, :, 0], boxes[:, :, 1]) for _ in range(5)]
                             + [boxes[:, :, 0], boxes[:, :, 1]])
    assert np.all(_feasible(samples, data))


@pytest.mark.parametrize("mdl", [bearing, bearing_ufunc], ids=["boundfit.atan2", "np.arctan2"])
def test_bearing_localisation_on_both_paths(mdl):
    data = bearing_data()
    compiled = feasible_set(mdl, data, BOX, eps=0.005)
    with mock.patch.object(sivia, "compile_tape", lambda *args, **kwargs: None):
        plain = feasible_set(mdl, data, BOX, eps=0.005)
    for res in (compiled, plain):
        assert res.status == "complete" and len(res.inner) > 100
        _check_paving(res, data)
    # both rigorous; they differ at most where the boundary leaves room
    gap = abs(compiled.volume()["outer"] - plain.volume()["outer"])
    assert gap <= max(compiled.volume()["boundary"], plain.volume()["boundary"])


@needs_tape
def test_bearing_model_runs_on_the_tape():
    targets = [iv.IntervalArray(bearing_data().y_lo.reshape(1, -1),
                                bearing_data().y_hi.reshape(1, -1))]
    side = sivia._Constraints.make(bearing, bearing_data().inputs, targets, 0, np.full(2, 0.1))
    assert side.tape is not None
    assert tape_module._OPCODES["atan2"] == 14 and 14 in side.tape.op


def test_bearing_localisation_through_the_cli(tmp_path):
    data = bearing_data()
    csv = tmp_path / "bearings.csv"
    csv.write_text("lx,ly,bearing\n" + "".join(
        f"{a!r},{b!r},{t!r}\n" for (a, b), t in zip(LANDMARKS.tolist(), data.y.tolist())))
    out = tmp_path / "out"
    assert main(["estimate", "--model", "atan2(ly - y, lx - x)", "--data", str(csv),
                 "--input", "lx,ly", "--output", "bearing", "--error", repr(ERROR),
                 "--param", "x=-3:3", "--param", "y=-3:3", "--eps", "0.005", "--out", str(out),
                 "-q", "--no-plots"]) == 0
    res = FeasibleSet.load(out / "paving.npz")
    _check_paving(res, data)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["hull"]["x"][0] <= TRUTH[0] <= summary["hull"]["x"][1]
    assert summary["hull"]["y"][0] <= TRUTH[1] <= summary["hull"]["y"][1]
