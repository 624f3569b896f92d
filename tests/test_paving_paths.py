"""The paving's fast paths change no box: settled measurements, threads; and eps per
parameter or relative means what docs/feasible.md says.

* Settled bits (contract/_tape.c): a measurement decided on a box in a way no sub-box can
  change is skipped on the box's descendants. Contracting children with the bits they
  inherit gives the boxes that contracting them afresh gives, and every bit set is true
  (checked here with the numpy interval evaluation of the model on the box).
* Threads: the boxes of a paving are the same, in the same order, for any thread count.
* eps: a number, rel(f) or a dict; boundary boxes no wider than eps_j in dimension j;
  rel(f) is f times each range; bad values are refused with a message; files keep it.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from boundfit import Data, FeasibleSet, exp, feasible_set, model, rel
from boundfit import interval as iv
from boundfit.cli import main
from boundfit.paving.constraints import TapeConstraints
from paths import crank, needs_tape, sivia


@model(inputs=["t"], params=["p1", "p2"])
def biexp(t, p1, p2):
    return 20 * exp(-p1 * t) - 8 * exp(-p2 * t)


def crank_data(n: int, seed: int = 1) -> Data:
    theta = np.linspace(0, 2 * np.pi, n, endpoint=False)
    rng = np.random.default_rng(seed)
    y = crank(theta, 2.0, 6.0) + rng.uniform(-0.1, 0.1, n)
    return Data(inputs={"theta": theta}, y=y, error=0.1)


def biexp_data(n: int = 10, seed: int = 2) -> Data:
    t = np.linspace(0.75, 25, n)
    rng = np.random.default_rng(seed)
    y = biexp(t, 0.4, 0.1) + rng.uniform(-0.5, 0.5, n)
    return Data(inputs={"t": t}, y=y, error=0.5)


CRANK_BOX = {"L1": (0.0, 10.0), "L2": (0.0, 20.0)}
BIEXP_BOX = {"p1": (0.0, 1.5), "p2": (0.0, 1.0)}


# --- settled measurements ------------------------------------------------------------------

def _sides(mdl, data, q):
    targets = [iv.IntervalArray(data.y_lo.reshape(1, -1), data.y_hi.reshape(1, -1))]
    side = sivia._Constraints.make(mdl, data.inputs, targets, q, np.full(2, 0.05))
    return side, side.complement(data.inner_lo, data.inner_hi)


def _boxes_near(rng, centre, count, width):
    w = width * 10 ** rng.uniform(-2, 0, (count, centre.size))
    c = centre + rng.normal(0, 1, (count, centre.size)) * w
    return c - w, c + w


def _halves(lo, hi, bits):
    """Every box halved across its first dimension, each half with the box's bits."""
    mid = 0.5 * lo[:, 0] + 0.5 * hi[:, 0]
    left_hi, right_lo = hi.copy(), lo.copy()
    left_hi[:, 0], right_lo[:, 0] = mid, mid
    return (np.concatenate([lo, right_lo]), np.concatenate([left_hi, hi]),
            np.concatenate([bits, bits]))


def _bits(settled, n):
    return np.unpackbits(settled, axis=1, bitorder="little")[:, :n].astype(bool)


@needs_tape
@pytest.mark.parametrize("q", [0, 2])
@pytest.mark.parametrize("case", ["crank", "biexp"])
def test_inherited_bits_give_the_boxes_of_a_fresh_contraction(case, q):
    mdl, data, centre, width = ((crank, crank_data(60), np.array([2.0, 6.0]), 0.3)
                                if case == "crank" else
                                (biexp, biexp_data(), np.array([0.4, 0.1]), 0.05))
    rng = np.random.default_rng(5)
    set_bits = 0
    for side in _sides(mdl, data, q):
        lo, hi = _boxes_near(rng, centre, 300, width)
        bits = np.zeros((lo.shape[0], side.settled_bytes), np.uint8)
        lo, hi = side.contract(lo, hi, 3, 0.1, bits)
        alive = ~(lo > hi).any(axis=1)
        lo, hi, bits = _halves(lo[alive], hi[alive], bits[alive])
        inherited = bits.copy()
        got = side.contract(lo, hi, 3, 0.1, inherited)
        fresh = side.contract(lo, hi, 3, 0.1, np.zeros_like(bits))
        plain = side.contract(lo, hi, 3, 0.1)
        np.testing.assert_array_equal(got[0], fresh[0])
        np.testing.assert_array_equal(got[1], fresh[1])
        np.testing.assert_array_equal(got[0], plain[0])
        np.testing.assert_array_equal(got[1], plain[1])
        assert np.all(inherited | bits == inherited)      # bits are only ever added
        set_bits += int(_bits(bits, data.n).sum())
    assert set_bits > 0                                   # the inheritance was exercised


@needs_tape
@pytest.mark.parametrize("case", ["crank", "biexp"])
def test_every_settled_bit_is_true(case):
    """Feasible side: bit k set => f(t_k, box) lies in [y_lo_k, y_hi_k]; complement side:
    bit k set => f(t_k, box) lies strictly inside (inner_lo_k, inner_hi_k). Checked with
    the numpy interval evaluation of the model over the contracted box."""
    mdl, data, centre, width = ((crank, crank_data(40), np.array([2.0, 6.0]), 0.3)
                                if case == "crank" else
                                (biexp, biexp_data(), np.array([0.4, 0.1]), 0.05))
    feasible, complement = _sides(mdl, data, 0)
    lo, hi = _boxes_near(np.random.default_rng(8), centre, 400, width)
    checked = 0
    for side, inside in ((feasible, lambda f: (f.lo >= data.y_lo) & (f.hi <= data.y_hi)),
                         (complement, lambda f: (f.lo > data.inner_lo) & (f.hi < data.inner_hi))):
        bits = np.zeros((lo.shape[0], side.settled_bytes), np.uint8)
        c_lo, c_hi = side.contract(lo, hi, 3, 0.1, bits)
        alive = ~(c_lo > c_hi).any(axis=1)
        settled = _bits(bits, data.n)
        for b in np.flatnonzero(alive & settled.any(axis=1)):
            box = iv.IntervalArray(c_lo[b], c_hi[b])
            f = mdl(*data.inputs.values(), *(box[j] for j in range(2)))
            assert np.all(inside(f)[settled[b]]), b
            checked += int(settled[b].sum())
    assert checked > 0


@needs_tape
def test_pavings_are_the_same_without_settled_bits(monkeypatch):
    data = crank_data(300)
    with_bits = feasible_set(crank, data, CRANK_BOX, eps=0.02)
    monkeypatch.setattr(TapeConstraints, "settled_bytes", property(lambda self: 0))
    without = feasible_set(crank, data, CRANK_BOX, eps=0.02)
    np.testing.assert_array_equal(with_bits.inner, without.inner)
    np.testing.assert_array_equal(with_bits.boundary, without.boundary)
    assert with_bits.meta["steps"] == without.meta["steps"]


def test_settled_array_of_the_wrong_shape_is_refused():
    data = crank_data(20)
    side, _ = _sides(crank, data, 0)
    if side.tape is None:
        pytest.skip("the C contractor is not built")
    lo, hi = np.array([[1.0, 5.0]]), np.array([[3.0, 7.0]])
    with pytest.raises(ValueError, match="settled must be"):
        side.tape.contract(lo, hi, side.sets_lo, side.sets_hi, side.required, False, 3, 0.1,
                           side.mv_width, np.zeros((1, 1), np.uint8))


# --- threads -------------------------------------------------------------------------------

@pytest.mark.parametrize("case", ["crank", "biexp", "crank-q"])
def test_threads_change_nothing(case):
    mdl, data, box, eps, q = {"crank": (crank, crank_data(200), CRANK_BOX, 0.02, 0),
                              "crank-q": (crank, crank_data(50), CRANK_BOX, 0.05, 2),
                              "biexp": (biexp, biexp_data(), BIEXP_BOX, 0.002, 0)}[case]
    runs = [feasible_set(mdl, data, box, eps=eps, outliers=q, threads=t) for t in (1, 2, 3, 8)]
    for other in runs[1:]:
        np.testing.assert_array_equal(other.inner, runs[0].inner)
        np.testing.assert_array_equal(other.boundary, runs[0].boundary)
        assert other.status == runs[0].status


@needs_tape
@pytest.mark.parametrize("q", [0, 3])
def test_threaded_contraction_gives_each_box_its_own_result(q):
    """3000 boxes x 60 measurements: enough work for every thread asked for (the C code
    starts one thread per THREAD_WORK evaluations at most)."""
    data = crank_data(60)
    rng = np.random.default_rng(11)
    for side in _sides(crank, data, q):
        lo, hi = _boxes_near(rng, np.array([2.0, 6.0]), 3000, 0.3)
        bits = [np.zeros((lo.shape[0], side.settled_bytes), np.uint8) for _ in range(3)]
        one = side.contract(lo, hi, 3, 0.1, bits[0], threads=1)
        for t, b in ((4, bits[1]), (7, bits[2])):
            many = side.contract(lo, hi, 3, 0.1, b, threads=t)
            np.testing.assert_array_equal(many[0], one[0])
            np.testing.assert_array_equal(many[1], one[1])
            np.testing.assert_array_equal(b, bits[0])


@needs_tape
@pytest.mark.parametrize("q", [0, 3])
@pytest.mark.parametrize("case", ["crank", "biexp"])
def test_threads_sharing_the_blocks_of_a_box_change_nothing(case, q):
    """Fewer boxes than threads, measurements in several blocks: the threads share each
    box's blocks (the crew mode of _tape.c), combined in order. Blocks of 16 (and of 7,
    where the crew is not used: settled bits of two blocks would share a byte), each box
    alone and in small batches, both sides: the serial boxes, and the serial settled bits
    (and perhaps more: the bits are true either way, test_every_settled_bit_is_true)."""
    mdl, data, centre, width = ((crank, crank_data(203), np.array([2.0, 6.0]), 0.3)
                                if case == "crank" else
                                (biexp, biexp_data(100), np.array([0.4, 0.1]), 0.05))
    rng = np.random.default_rng(13)
    lo, hi = _boxes_near(rng, centre, 40, width)
    for side in _sides(mdl, data, q):
        tape = side.tape

        def contract(l, h, bits, threads, block, *, side=side, tape=tape):
            return tape.contract(l, h, side.sets_lo, side.sets_hi, side.required,
                                 side.complement_of is not None, 3, 0.1, side.mv_width,
                                 bits, threads, block, thread_work=0)

        for rows in (slice(0, 1), slice(1, 3), slice(3, 40)):
            for block in (16, 7):
                want_bits = np.zeros((lo[rows].shape[0], tape.settled_bytes()), np.uint8)
                want = contract(lo[rows], hi[rows], want_bits, 1, block)
                for threads in (2, 5, 64):
                    bits = np.zeros_like(want_bits)
                    got = contract(lo[rows], hi[rows], bits, threads, block)
                    np.testing.assert_array_equal(got[0], want[0])
                    np.testing.assert_array_equal(got[1], want[1])
                    # a run stopped by a decided block leaves the later runs' measurements
                    # classified (and their bits set) where the serial pass never got
                    assert np.all(bits & want_bits == want_bits)
                plain = side.contract(lo[rows], hi[rows], 3, 0.1)
                np.testing.assert_array_equal(want[0], plain[0])
                np.testing.assert_array_equal(want[1], plain[1])


@pytest.mark.parametrize("bad", [0, -1, 1.5, True, "2"])
def test_bad_thread_counts_are_refused(bad):
    with pytest.raises(ValueError, match="threads must be a positive integer"):
        feasible_set(crank, crank_data(10), CRANK_BOX, eps=0.5, threads=bad)


# --- eps -----------------------------------------------------------------------------------

def _widths(res):
    return res.boundary[:, :, 1] - res.boundary[:, :, 0]


def test_eps_per_parameter_bounds_each_dimension():
    data = crank_data(50)
    res = feasible_set(crank, data, CRANK_BOX, eps={"L1": 0.01, "L2": 0.08})
    assert res.eps == {"L1": 0.01, "L2": 0.08}
    w = _widths(res)
    assert np.all(w[:, 0] <= 0.01) and np.all(w[:, 1] <= 0.08)
    same = feasible_set(crank, data, CRANK_BOX, eps=0.01)
    assert np.all(_widths(same) <= 0.01)
    assert res.boundary.shape[0] < same.boundary.shape[0]     # L2 is left coarser


def test_relative_eps_is_a_fraction_of_each_range():
    data = crank_data(50)
    res = feasible_set(crank, data, CRANK_BOX, eps=rel(1e-3))
    assert res.eps == {"L1": 10 * 1e-3, "L2": 20 * 1e-3}
    absolute = feasible_set(crank, data, CRANK_BOX, eps={"L1": 0.01, "L2": 0.02})
    np.testing.assert_array_equal(res.inner, absolute.inner)
    np.testing.assert_array_equal(res.boundary, absolute.boundary)
    mixed = feasible_set(crank, data, CRANK_BOX, eps={"L1": 0.01, "L2": rel(1e-3)})
    np.testing.assert_array_equal(mixed.boundary, absolute.boundary)
    assert "eps: L1=0.01, L2=0.02" in repr(res)


def test_a_point_range_gets_eps_zero_from_rel_and_is_never_split():
    data = crank_data(30)
    res = feasible_set(crank, data, {"L1": (2.0, 2.0), "L2": (0.0, 20.0)}, eps=rel(1e-3))
    assert res.eps["L1"] == 0.0 and res.status == "complete"
    assert np.all(res.outer[:, 0, :] == 2.0)


@pytest.mark.parametrize("eps, message", [
    (0, "eps must be a positive number or rel"),
    (-1e-3, "eps must be a positive number or rel"),
    (float("nan"), "eps must be a positive number or rel"),
    (True, "eps must be a positive number or rel"),
    ({"L1": 0.1}, r"no width for parameter\(s\) \['L2'\]"),
    ({"L1": 0.1, "L2": 0.1, "L3": 0.1}, r"unknown parameter\(s\) \['L3'\]"),
    ({"L1": 0.1, "L2": -2}, r"eps\['L2'\] must be a positive number"),
    ([0.1, 0.2], "eps must be a positive number or rel"),
])
def test_bad_eps_is_refused(eps, message):
    with pytest.raises(ValueError, match=message):
        feasible_set(crank, crank_data(10), CRANK_BOX, eps=eps)


@pytest.mark.parametrize("fraction", [0, -0.1, float("inf"), "1e-3", True])
def test_bad_rel_is_refused(fraction):
    with pytest.raises(ValueError, match="rel\\(\\) takes a positive fraction"):
        rel(fraction)


def test_eps_per_parameter_survives_save_and_load(tmp_path):
    res = feasible_set(crank, crank_data(20), CRANK_BOX, eps={"L1": 0.1, "L2": 0.4})
    res.save(tmp_path / "fs.npz")
    back = FeasibleSet.load(tmp_path / "fs.npz")
    assert back.eps == {"L1": 0.1, "L2": 0.4}


@pytest.mark.parametrize("eps, message", [
    ({"L1": 0.1}, "eps names ['L1'], not the params"),
    ({"L1": 0.1, "L2": -1.0}, "L2 must be a finite number >= 0"),
    ({"L1": 0.1, "L2": "x"}, "L2 must be a finite number >= 0"),
    (-1.0, "eps must be a finite number > 0"),
])
def test_files_with_bad_eps_are_refused(tmp_path, eps, message):
    res = feasible_set(crank, crank_data(20), CRANK_BOX, eps=0.5)
    res.save(tmp_path / "fs.npz")
    with np.load(tmp_path / "fs.npz") as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays["meta"]))
    meta["eps"] = eps
    arrays["meta"] = np.array(json.dumps(meta))
    np.savez_compressed(tmp_path / "bad.npz", **arrays)
    with pytest.raises(ValueError) as err:
        FeasibleSet.load(tmp_path / "bad.npz")
    assert message in str(err.value)


# --- eps on the command line -----------------------------------------------------------------

@pytest.fixture
def crank_csv(tmp_path):
    theta = np.linspace(0, 2 * np.pi, 30, endpoint=False)
    y = crank(theta, 2.0, 6.0) + np.random.default_rng(3).uniform(-0.1, 0.1, theta.size)
    path = tmp_path / "crank.csv"
    path.write_text("theta,x\n" + "".join(f"{t},{v}\n" for t, v in zip(theta.tolist(), y.tolist())))
    return path


def _estimate(csv, out, *eps):
    argv = ["estimate", "--model", "L1*cos(theta) + sqrt(L2**2 - (L1*sin(theta))**2)",
            "--data", str(csv), "--input", "theta", "--output", "x", "--error", "0.1",
            "--param", "L1=0:10", "--param", "L2=0:20", "--out", str(out), "-q"]
    for e in eps:
        argv += ["--eps", e]
    return main(argv)


@pytest.mark.parametrize("eps, widths, echo", [
    ((), {"L1": 0.01, "L2": 0.02}, "0.1%"),
    (("2%",), {"L1": 0.2, "L2": 0.4}, "2%"),
    (("0.05",), {"L1": 0.05, "L2": 0.05}, 0.05),
    (("L2=0.1", "1%"), {"L1": 0.1, "L2": 0.1}, {"L1": "1%", "L2": 0.1}),
    (("L1=5%",), {"L1": 0.5, "L2": 0.02}, {"L1": "5%", "L2": "0.1%"}),
])
def test_cli_eps_forms(crank_csv, tmp_path, eps, widths, echo):
    out = tmp_path / "out"
    assert _estimate(crank_csv, out, *eps) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["eps"] == pytest.approx(widths, rel=1e-15)
    assert summary["problem"]["eps"] == echo
    fs = FeasibleSet.load(out / "paving.npz")
    assert fs.eps == summary["eps"]


@pytest.mark.parametrize("eps, message", [
    (("L3=0.1",), "eps names 'L3', which is not a --param"),
    (("1%", "2%"), "give one --eps for all parameters"),
    (("L1=0.1", "L1=0.2"), "--eps gives 'L1' twice"),
    (("0%",), "--eps must be a finite number > 0, got 0"),
    (("L1=abc",), "--eps L1"),
])
def test_cli_bad_eps(crank_csv, tmp_path, capsys, eps, message):
    out = tmp_path / "out"
    assert _estimate(crank_csv, out, *eps) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


# --- the hull -----------------------------------------------------------------------------

@model(inputs=["t"], params=["p1", "p2"])
def exp_decay(t, p1, p2):
    return p1 * exp(p2 * t)


def test_hull_is_tight_to_far_better_than_eps():
    """The hull's bounds are refined on boxes of eps / 2**16: at eps = 1e-2 they agree with
    those at eps = 1e-4 to 1e-12 (the looseness of a bound goes as the square of the width
    of the boxes carrying it), on the interval data of the Octave interval manual's
    exponential example."""
    t = np.array([0.2, 1.0, 2.0, 4.0])
    data = Data(inputs={"t": t}, y_lo=np.array([1.5, 0.7, 0.1, -0.1]),
                y_hi=np.array([2.0, 0.8, 0.3, 0.03]))
    box = {"p1": (-3.0, 3.0), "p2": (-3.0, 3.0)}
    coarse = feasible_set(exp_decay, data, box, eps=1e-2).hull()
    fine = feasible_set(exp_decay, data, box, eps=1e-4).hull()
    for p in box:
        np.testing.assert_allclose(coarse[p], fine[p], rtol=0, atol=1e-12)


# --- errors in variables: interval inputs cut into pieces -----------------------------------

@pytest.mark.parametrize("pieces", [2, 3, 8, 9])
def test_split_inputs_cover_every_interval_exactly(pieces):
    rng = np.random.default_rng(pieces)
    lo = np.concatenate([rng.normal(0, 1, 20), [0.0, 1.0, 5e-324, -1e308, 2.0, -np.inf, 3.0]])
    hi = np.concatenate([lo[:20] + rng.uniform(0, 2, 20), [0.0, np.nextafter(1.0, 2.0),
                                                           1e-323, 1e308, 2.0, 0.0, np.inf]])
    u = iv.IntervalArray(lo, hi)
    s_in = np.arange(lo.size, dtype=float)
    out, m = sivia.split_inputs({"u": u, "s": s_in}, pieces)
    assert m == pieces and out["u"].shape == (lo.size * m,)
    np.testing.assert_array_equal(out["s"], np.repeat(s_in, m))
    p_lo, p_hi = out["u"].lo.reshape(-1, m), out["u"].hi.reshape(-1, m)
    assert np.all(p_lo <= p_hi)
    np.testing.assert_array_equal(p_lo[:, 0], lo)
    np.testing.assert_array_equal(p_hi[:, -1], hi)
    finite = np.isfinite(lo) & np.isfinite(hi)
    np.testing.assert_array_equal(p_hi[finite, :-1], p_lo[finite, 1:])     # no gap
    assert np.all((p_lo[~finite] == lo[~finite, None]) & (p_hi[~finite] == hi[~finite, None]))


def test_two_interval_inputs_are_cut_into_all_combinations():
    a, b = iv.IntervalArray([0.0], [1.0]), iv.IntervalArray([10.0], [12.0])
    out, m = sivia.split_inputs({"a": a, "b": b}, 9)
    assert m == 9                                       # 3 pieces of each, 3 x 3 pairs
    pieces_a = list(zip(out["a"].lo, out["a"].hi))
    pieces_b = list(zip(out["b"].lo, out["b"].hi))
    assert len(set(zip(pieces_a, pieces_b))) == 9
    for pieces, (lo, hi) in ((pieces_a, (0.0, 1.0)), (pieces_b, (10.0, 12.0))):
        chain = sorted(set(pieces))
        assert len(chain) == 3 and all(pieces.count(p) == 3 for p in chain)
        assert chain[0][0] == lo and chain[-1][1] == hi
        assert all(chain[i][1] == chain[i + 1][0] for i in range(2))


def _jw93_eiv():
    t = np.array([0.75, 1.5, 2.25, 3.0, 6.0, 9.0, 13.0, 17.0, 21.0, 25.0])
    y_lo = np.array([2.7, 1.04, -0.21, -0.61, -0.98, -0.66, -0.38, -0.16, -0.11, -0.06])
    y_hi = np.array([12.1, 7.14, 5.31, 4.01, 0.52, 0.02, 0.01, 0.05, 0.04, 0.04])
    return t, Data(inputs={"t": iv.IntervalArray(t - 1, t + 1)}, y_lo=y_lo, y_hi=y_hi), y_lo, y_hi


def test_pieces_tighten_the_outer_set_and_keep_every_feasible_point():
    """Errors in variables (Applied Interval Analysis, §6.3.4: y = 20 e^(-p1 t) - 8 e^(-p2 t),
    times known to +-1): with the times cut into pieces the outer set shrinks towards the
    brute-force one, and still holds every parameter for which some sampled time in each
    [t_k - 1, t_k + 1] fits (a dense grid of p and t)."""
    t, data, y_lo, y_hi = _jw93_eiv()
    box = {"p1": (0.0, 1.2), "p2": (0.0, 0.5)}
    whole = feasible_set(biexp_jw, data, box, eps=0.02, input_pieces=1)
    cut = feasible_set(biexp_jw, data, box, eps=0.02)            # the default: 8 pieces
    assert cut.meta["input_pieces"] == 8
    assert cut.volume()["outer"] < 0.9 * whole.volume()["outer"]
    assert cut.hull()["p1"][1] < whole.hull()["p1"][1] - 0.05    # brute force: 0.99
    p1, p2 = np.meshgrid(np.linspace(0, 1.2, 241), np.linspace(0, 0.5, 101), indexing="ij")
    fits = np.ones(p1.shape, bool)
    for k in range(t.size):
        ts = np.linspace(t[k] - 1, t[k] + 1, 81)
        f = 20 * np.exp(-p1[..., None] * ts) - 8 * np.exp(-p2[..., None] * ts)
        fits &= ((f >= y_lo[k] + 1e-9) & (f <= y_hi[k] - 1e-9)).any(axis=-1)
    points = np.stack([p1[fits], p2[fits]], axis=1)
    assert points.shape[0] > 1000
    outer = cut.outer
    inside = ((points[:, None, :] >= outer[None, :, :, 0])
              & (points[:, None, :] <= outer[None, :, :, 1])).all(axis=2).any(axis=1)
    assert inside.all(), points[~inside][:5]


@model(inputs=["t"], params=["p1", "p2"])
def biexp_jw(t, p1, p2):
    return 20 * exp(-p1 * t) - 8 * exp(-p2 * t)


@pytest.mark.parametrize("bad", [0, -2, 1.5, True, "8"])
def test_bad_input_pieces_are_refused(bad):
    _, data, _, _ = _jw93_eiv()
    with pytest.raises(ValueError, match="input_pieces must be a positive integer"):
        feasible_set(biexp_jw, data, {"p1": (0.0, 1.2), "p2": (0.0, 0.5)}, eps=0.1,
                     input_pieces=bad)


@model(inputs=["t"], params=["a", "b"])
def line(t, a, b):
    return a * t + b


@needs_tape
@pytest.mark.parametrize("budget", [50, 3000])
def test_the_c_loop_gives_the_numpy_loops_boxes_on_a_box_wider_than_the_doubles(budget,
                                                                                monkeypatch):
    """A search range wider than the largest double (hi - lo overflows): both loops measure
    it the same way (sivia._scale) and bisect the same boxes, within and out of budget."""
    t = np.linspace(0.0, 1.0, 6)
    data = Data(inputs={"t": t}, y=2 * t + 1, error=0.1)
    box = {"a": (-1.7e308, 1.7e308), "b": (0.0, 2.0)}
    c = feasible_set(line, data, box, eps=0.05, max_boxes=budget)
    monkeypatch.setattr(sivia, "compile_tape", lambda *args, **kwargs: None)
    p = feasible_set(line, data, box, eps=0.05, max_boxes=budget)
    np.testing.assert_array_equal(c.inner, p.inner)
    np.testing.assert_array_equal(c.boundary, p.boundary)
    assert (c.status, c.meta["steps"]) == (p.status, p.meta["steps"])


# --- the C loop: progress and interruptions ----------------------------------------------

def test_progress_is_reported_after_every_step_and_its_exception_stops_the_paving():
    data = crank_data(40)
    seen = []
    res = feasible_set(crank, data, CRANK_BOX, eps=0.05, callback=seen.append)
    steps = [info["step"] for info in seen]
    assert steps == list(range(1, len(steps) + 1)) and steps[-1] == res.meta["steps"]
    assert seen[-1]["frontier"] == 0 and seen[-1]["processed"] == res.meta["boxes_processed"]

    class Stop(Exception):
        pass

    def stop_at_three(info):
        if info["step"] == 3:
            raise Stop(info["step"])

    with pytest.raises(Stop):
        feasible_set(crank, data, CRANK_BOX, eps=0.05, callback=stop_at_three)


# --- atan2 on the C path: settled bits and threads ---------------------------------------------

@model(inputs=["lx", "ly"], params=["x", "y"])
def bearing(lx, ly, x, y):
    return np.arctan2(ly - y, lx - x)


def bearing_data(seed: int = 4) -> Data:
    marks = np.array([[6.0, 1.0], [-4.0, 5.0], [-5.0, -0.2], [1.0, -7.0], [3.0, 8.0]])
    y = bearing(marks[:, 0], marks[:, 1], 0.7, -0.4)
    y = y + np.random.default_rng(seed).uniform(-0.02, 0.02, y.size)
    return Data(inputs={"lx": marks[:, 0], "ly": marks[:, 1]}, y=y, error=0.02)


@needs_tape
def test_atan2_settled_bits_are_true_and_inherited_bits_change_no_box():
    """A bearing model (atan2 of both parameters, the C tape's binary opcode 14): children
    contracted with their parents' bits give the boxes of a fresh contraction, and every
    bit set holds on the contracted box by the numpy interval evaluation."""
    data = bearing_data()
    checked = 0
    for side, inside in zip(_sides(bearing, data, 0),
                            (lambda f: (f.lo >= data.y_lo) & (f.hi <= data.y_hi),
                             lambda f: (f.lo > data.inner_lo) & (f.hi < data.inner_hi))):
        lo, hi = _boxes_near(np.random.default_rng(6), np.array([0.7, -0.4]), 300, 0.2)
        bits = np.zeros((lo.shape[0], side.settled_bytes), np.uint8)
        lo, hi = side.contract(lo, hi, 3, 0.1, bits)
        alive = ~(lo > hi).any(axis=1)
        for b in np.flatnonzero(alive & _bits(bits, data.n).any(axis=1)):
            f = bearing(*data.inputs.values(), iv.IntervalArray(lo[b, 0], hi[b, 0]),
                        iv.IntervalArray(lo[b, 1], hi[b, 1]))
            assert np.all(inside(f)[_bits(bits, data.n)[b]]), b
            checked += 1
        lo, hi, bits = _halves(lo[alive], hi[alive], bits[alive])
        got = side.contract(lo, hi, 3, 0.1, bits.copy())
        fresh = side.contract(lo, hi, 3, 0.1, np.zeros_like(bits))
        np.testing.assert_array_equal(got[0], fresh[0])
        np.testing.assert_array_equal(got[1], fresh[1])
    assert checked > 0


def test_atan2_pavings_do_not_depend_on_threads():
    data = bearing_data()
    box = {"x": (-3.0, 3.0), "y": (-3.0, 3.0)}
    runs = [feasible_set(bearing, data, box, eps=0.01, threads=t) for t in (1, 3)]
    np.testing.assert_array_equal(runs[0].inner, runs[1].inner)
    np.testing.assert_array_equal(runs[0].boundary, runs[1].boundary)
    assert len(runs[0].inner) > 50
