"""Four defects a reviewer found in the result and data objects: FeasibleSet's constructor
accepted anything, Data's NaN error showed a private exception class, predict's inner band
broke its chain at box faces (an ulp between two inward value intervals), and plot could not
draw a one-parameter set (tests/test_paving_plot.py)."""

from __future__ import annotations

import traceback
from fractions import Fraction

import numpy as np
import pytest

from boundfit import Data, FeasibleSet, model
from boundfit.paving.result import touching_pairs

BOX2 = [[0.0, 4.0], [0.0, 4.0]]


# --- 1. FeasibleSet's constructor checks its arguments ------------------------------------
def make(**kw):
    args = dict(params=["a", "b"], inner=[[[0, 1], [0, 1]]], boundary=[], status="complete",
                box=BOX2, eps=0.5)
    args.update(kw)
    return FeasibleSet(**args)


@pytest.mark.parametrize("kw, error, match", [
    (dict(status="bogus"), ValueError, r"status must be one of .*complete.*got 'bogus'"),
    (dict(status=None), ValueError, "status must be one of"),
    (dict(inner=[[0, 1, 2]]), ValueError, r"inner has shape \(1, 3\), not \(M, 2, 2\)"),
    (dict(boundary=[[[0, 1]]]), ValueError, r"boundary has shape \(1, 1, 2\), not \(M, 2, 2\)"),
    (dict(box=[[0, 4]]), ValueError, r"box has shape \(1, 2\), not \(2, 2\)"),
    (dict(inner=[[[0, np.nan], [0, 1]]]), ValueError, "inner holds NaN or infinite bounds"),
    (dict(box=[[0, np.inf], [0, 4]]), ValueError, "box holds NaN or infinite bounds"),
    (dict(inner=[[[1, 0], [0, 1]]]), ValueError, r"inner holds an inverted interval"),
    (dict(boundary=[[[3, 5], [0, 1]]]), ValueError, "boundary holds a box outside the search"),
    (dict(inner=[[["0", "1"], [0, 1]]]), TypeError, "inner must be"),
    (dict(inner=[[[True, False], [0, 1]]]), TypeError, "inner must be numeric"),
    (dict(inner=[[[0, 1], [0]]]), ValueError, r"inner must be an \(M, 2, 2\) array"),
    (dict(params="ab"), ValueError, "params must be a sequence of distinct non-empty names"),
    (dict(params=["a", "a"]), ValueError, "params must be a sequence of distinct"),
    (dict(params=[], inner=[], box=[]), ValueError, "params must be a sequence of distinct"),
    (dict(params=["a", 3]), ValueError, "params must be a sequence of distinct"),
    (dict(seconds=-1.0), ValueError, r"seconds must be a finite number >= 0, got -1\.0"),
    (dict(seconds=np.nan), ValueError, "seconds must be a finite number"),
    (dict(meta=[("limit", 3)]), TypeError, "meta must be a dict or None"),
])
def test_constructor_refuses_bad_arguments_naming_them(kw, error, match):
    with pytest.raises(error, match=match):
        make(**kw)


def test_constructor_accepts_every_status_and_empty_box_lists():
    for status in ("complete", "budget_exhausted", "eps_below_resolution"):
        res = make(status=status, inner=[], boundary=np.zeros((0, 2, 2)))
        assert res.status == status and res.is_empty and res.inner.shape == (0, 2, 2)


def test_constructor_keeps_float_boxes_as_they_are():
    inner = np.array([[[0.1, 0.2], [0.3, 0.4]]])
    res = make(inner=inner)
    assert res.inner.dtype == np.float64 and np.array_equal(res.inner, inner)


def test_exact_bounds_round_inward_for_inner_and_outward_for_boundary_and_box():
    third, two_thirds = Fraction(1, 3), Fraction(2, 3)
    box = [[Fraction(-1, 3), Fraction(10, 3)]]
    res = FeasibleSet(["a"], [[[third, two_thirds]]], [[[two_thirds, Fraction(4, 3)]]],
                      "complete", box, 0.5)
    (ilo, ihi), = res.inner[0]
    (blo, bhi), = res.boundary[0]
    assert third < Fraction(ilo) and Fraction(ihi) < two_thirds            # inward
    assert Fraction(blo) < two_thirds and Fraction(4, 3) < Fraction(bhi)   # outward
    assert Fraction(res.box[0, 0]) < box[0][0] and box[0][1] < Fraction(res.box[0, 1])


# --- 2. Data's non-finite values raise a plain ValueError -----------------------------------
@pytest.mark.parametrize("kw, message", [
    (dict(y=[1.0, np.nan], error=0.1), "y has a non-finite value (nan) at measurement 1"),
    (dict(y=[1.0, 10**400], error=0.1), "y has a value beyond the float range at measurement 1"),
    (dict(y=[1.0, 2.0], error=np.nan), "error must be finite"),
    (dict(y=[1.0, 2.0], error=(0.0, np.inf)), "error upper bound must be finite"),
    (dict(y_lo=[1.0, -np.inf], y_hi=[2.0, 3.0]),
     "y_lo has a non-finite value (-inf) at measurement 1"),
    (dict(y={"x": [1.0, 2.0], "z": [np.nan, 1.0]}, error=0.1),
     "output 'z': y has a non-finite value (nan) at measurement 0"),
])
def test_non_finite_data_raise_a_plain_value_error(kw, message):
    with pytest.raises(ValueError) as info:
        Data({"t": [1.0, 2.0]}, **kw)
    assert type(info.value) is ValueError and str(info.value) == message
    shown = "".join(traceback.format_exception_only(info.type, info.value))
    assert shown == f"ValueError: {message}\n"


def test_non_finite_input_raises_a_plain_value_error():
    with pytest.raises(ValueError) as info:
        Data({"t": [1.0, np.inf]}, y=[1.0, 2.0], error=0.1)
    assert type(info.value) is ValueError
    assert str(info.value) == "input 't' has a non-finite value (inf) at measurement 1"


# --- 3. predict's inner band chains boxes that touch -------------------------------------
@model(inputs=["t"], params=["p"])
def line(t, p):
    return p * t


@model(inputs=["t"], params=["a", "b"])
def plane(t, a, b):
    return a + b * t


@model(inputs=["t"], params=["p"])
def hyperbola(t, p):
    return 1 / (p - t)


def up(x):
    return float(np.nextafter(x, np.inf))


def down(x):
    return float(np.nextafter(x, -np.inf))


def exact(x):
    return Fraction(float(x))


def test_the_reviewers_two_boxes_sharing_a_face_give_the_whole_band():
    inner = np.array([[[up(1.9), 2.05]], [[2.05, down(2.2)]]])
    res = FeasibleSet(["p"], inner, [], "complete", [[0, 10]], 0.1)
    band = res.predict({"t": [5.0]}, model=line)
    lo, hi = band.inner_lo[0, 0], band.inner_hi[0, 0]
    # attained: the exact image of the union [up(1.9), down(2.2)] is 5 * that interval
    assert 5 * exact(inner[0, 0, 0]) <= exact(lo) and exact(hi) <= 5 * exact(inner[1, 0, 1])
    assert lo == pytest.approx(9.5, abs=1e-14) and hi == pytest.approx(11.0, abs=1e-14)


def test_boxes_apart_do_not_chain():
    inner = np.array([[[1.9, 2.0]], [[2.1, 2.2]]])
    band = FeasibleSet(["p"], inner, [], "complete", [[0, 10]], 0.1).predict(
        {"t": [5.0]}, model=line)
    lo, hi = exact(band.inner_lo[0, 0]), exact(band.inner_hi[0, 0])
    pieces = [(5 * exact(b[0, 0]), 5 * exact(b[0, 1])) for b in inner]
    assert any(a <= lo and hi <= b for a, b in pieces)          # inside one piece's image
    assert hi - lo > Fraction(49, 100)                           # and nearly all of it


def exact_images_1d(boxes, t):
    """The exact image p * t of each connected union of the 1-d boxes: a sorted list of
    Fraction intervals (the boxes touch where one's hi >= the next's lo, exactly)."""
    spans = sorted((exact(b[0, 0]), exact(b[0, 1])) for b in boxes)
    merged = [list(spans[0])]
    for lo, hi in spans[1:]:
        if lo <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    tt = exact(t)
    return [tuple(sorted((lo * tt, hi * tt))) for lo, hi in merged]


def inside_one(band_lo, band_hi, images):
    lo, hi = exact(band_lo), exact(band_hi)
    return any(a <= lo and hi <= b for a, b in images)


@pytest.mark.parametrize("seed", range(8))
def test_inner_band_of_a_monotone_line_is_attained_and_as_wide_as_a_connected_piece(seed):
    rng = np.random.default_rng(seed)
    cuts = np.unique(rng.uniform(1.0, 3.0, 40))
    pieces = np.stack([cuts[:-1], cuts[1:]], axis=-1)[:, None, :]      # (K, 1, 2), touching
    chosen = rng.random(len(pieces)) < 0.7
    inner, boundary = pieces[chosen], pieces[~chosen]
    res = FeasibleSet(["p"], inner, boundary, "complete", [[1.0, 3.0]], 0.1)
    t = np.concatenate([rng.uniform(-3, 3, 6), [0.0, 1.0]])
    band = res.predict({"t": t}, model=line)
    for k, tk in enumerate(t):
        images = exact_images_1d(inner, tk)
        lo, hi = band.inner_lo[k, 0], band.inner_hi[k, 0]
        assert inside_one(lo, hi, images), (tk, lo, hi)             # every value attained
        widest = max(b - a for a, b in images)
        scale = max(abs(a) for image in images for a in image)
        assert exact(hi) - exact(lo) >= widest - Fraction(1e-13) * scale   # the widest piece
        # the outer band holds f at points of every outer box (ends and random points)
        points = np.concatenate([res.outer[:, 0, :].ravel(),
                                 rng.uniform(res.outer[:, 0, 0], res.outer[:, 0, 1])])
        values = [exact(p) * exact(tk) for p in points]
        assert exact(band.lo[k, 0]) <= min(values) and max(values) <= exact(band.hi[k, 0])


def components_exact(boxes):
    """Connected components (closed boxes touching, exactly) of (M, n, 2) boxes: lists of
    indices, by a plain pairwise union-find (the oracle of touching_pairs)."""
    parent = list(range(len(boxes)))

    def root(i):
        while parent[i] != i:
            i = parent[i]
        return i
    for i in range(len(boxes)):
        for j in range(i + 1, len(boxes)):
            if all(boxes[i, d, 0] <= boxes[j, d, 1] and boxes[j, d, 0] <= boxes[i, d, 1]
                   for d in range(boxes.shape[1])):
                parent[root(i)] = root(j)
    groups: dict[int, list[int]] = {}
    for i in range(len(boxes)):
        groups.setdefault(root(i), []).append(i)
    return list(groups.values())


def grid_boxes(rng, cells=7):
    """Cells of a random grid of [0, 1]^2 (faces, edges and corners shared exactly)."""
    xs = np.unique(np.r_[0.0, rng.uniform(0, 1, cells - 1), 1.0])
    ys = np.unique(np.r_[0.0, rng.uniform(0, 1, cells - 1), 1.0])
    return np.array([[[x0, x1], [y0, y1]] for x0, x1 in zip(xs[:-1], xs[1:])
                     for y0, y1 in zip(ys[:-1], ys[1:])])


@pytest.mark.parametrize("seed", range(6))
def test_touching_pairs_are_exactly_the_touching_boxes(seed):
    rng = np.random.default_rng(seed)
    boxes = grid_boxes(rng)[rng.random(49) < 0.5]
    boxes = np.concatenate([boxes, boxes[:3] + 0.01])                  # some overlap
    i, j = touching_pairs(boxes)
    got = {(min(a, b), max(a, b)) for a, b in zip(i.tolist(), j.tolist())}
    want = {(a, b) for a in range(len(boxes)) for b in range(a + 1, len(boxes))
            if np.all((boxes[a, :, 0] <= boxes[b, :, 1]) & (boxes[b, :, 0] <= boxes[a, :, 1]))}
    assert got == want and len(i) == len(got) and np.all(i < j)


@pytest.mark.parametrize("seed", range(6))
def test_inner_band_in_two_dimensions_is_attained_by_a_connected_union(seed):
    """a + b t, t >= 0, is increasing in a and b: the exact image of a cell is [a0 + b0 t,
    a1 + b1 t], of a connected union of cells the hull of its cells' images (continuous on a
    connected set), and values of overlapping images are attained too."""
    rng = np.random.default_rng(100 + seed)
    cells = grid_boxes(rng)
    chosen = rng.random(len(cells)) < 0.45
    inner, boundary = cells[chosen], cells[~chosen]
    res = FeasibleSet(["a", "b"], inner, boundary, "complete", [[0, 1], [0, 1]], 0.1)
    t = np.array([0.0, 0.25, 1.0, 3.5, 7.0])
    band = res.predict({"t": t}, model=plane)
    for k, tk in enumerate(t):
        tt = exact(tk)
        image = [(exact(c[0, 0]) + exact(c[1, 0]) * tt, exact(c[0, 1]) + exact(c[1, 1]) * tt)
                 for c in inner]
        per_component = sorted((min(image[i][0] for i in comp), max(image[i][1] for i in comp))
                               for comp in components_exact(inner))
        merged = [list(per_component[0])]
        for a, b in per_component[1:]:
            if a <= merged[-1][1]:
                merged[-1][1] = max(merged[-1][1], b)
            else:
                merged.append([a, b])
        lo, hi = band.inner_lo[k, 0], band.inner_hi[k, 0]
        assert inside_one(lo, hi, merged), (tk, lo, hi)
        widest = max(b - a for a, b in per_component)
        assert exact(hi) - exact(lo) >= widest - Fraction(1e-13) * (1 + tt)
        corners = [exact(c[0, i]) + exact(c[1, j]) * tt for c in res.outer
                   for i in (0, 1) for j in (0, 1)]
        assert exact(band.lo[k, 0]) <= min(corners) and max(corners) <= exact(band.hi[k, 0])


def test_a_box_where_f_is_not_continuous_does_not_join_its_neighbours():
    """1 / (p - t): at t = 0 the middle box holds the pole, so the values between the outer
    boxes' images (0 among them) are never reached; at t = 5 all three chain."""
    inner = np.array([[[-2.0, -1.0]], [[-1.0, 1.0]], [[1.0, 2.0]]])
    res = FeasibleSet(["p"], inner, [], "complete", [[-2, 2]], 0.1)
    band = res.predict({"t": [0.0, 5.0]}, model=hyperbola)
    lo, hi = exact(band.inner_lo[0, 0]), exact(band.inner_hi[0, 0])
    assert any(a <= lo and hi <= b for a, b in [(-1, Fraction(-1, 2)), (Fraction(1, 2), 1)])
    lo, hi = exact(band.inner_lo[1, 0]), exact(band.inner_hi[1, 0])
    assert Fraction(-1, 3) <= lo and hi <= Fraction(-1, 7)             # 1 / (p - 5), p in [-2, 2]
    assert hi - lo > Fraction(1, 3) - Fraction(1, 7) - Fraction(1e-14)


def test_vector_outputs_chain_by_the_same_adjacency():
    @model(inputs=["t"], params=["p"], outputs=["u", "v"])
    def pair(t, p):
        return p * t, -p

    inner = np.array([[[up(1.9), 2.05]], [[2.05, down(2.2)]]])
    res = FeasibleSet(["p"], inner, [], "complete", [[0, 10]], 0.1)
    band = res.predict({"t": [5.0, 2.0]}, model=pair)
    p_lo, p_hi = exact(inner[0, 0, 0]), exact(inner[1, 0, 1])
    for k, t in enumerate((5, 2)):
        lo, hi = map(exact, (band.inner_lo[k, 0], band.inner_hi[k, 0]))
        assert t * p_lo <= lo and hi <= t * p_hi and hi - lo > t * (p_hi - p_lo) - Fraction(1e-13)
        lo, hi = map(exact, (band.inner_lo[k, 1], band.inner_hi[k, 1]))
        assert -p_hi <= lo and hi <= -p_lo and hi - lo > p_hi - p_lo - Fraction(1e-13)


def test_rows_with_different_poles_chain_only_the_boxes_without_theirs():
    """1 / (p - t) over touching boxes: at each row t the boxes holding p = t break the
    union; the band lies in the exact image of one connected union of the others (1 / (p - t)
    is monotone on each, with the image [1 / (P1 - t), 1 / (P0 - t)] of [P0, P1])."""
    rng = np.random.default_rng(7)
    cuts = np.unique(np.r_[-2.0, rng.uniform(-2, 2, 15), 2.0])
    inner = np.stack([cuts[:-1], cuts[1:]], axis=-1)[:, None, :]
    res = FeasibleSet(["p"], inner, [], "complete", [[-2, 2]], 0.1)
    t = np.r_[rng.uniform(-2.5, 2.5, 40), cuts[3], -3.0, 3.0]
    band = res.predict({"t": t}, model=hyperbola)
    for k, tk in enumerate(t):
        free = [b for b in inner if not b[0, 0] <= tk <= b[0, 1]]
        images = []
        for lo, hi in exact_images_1d(np.array(free), 1.0) if free else []:
            if not lo <= exact(tk) <= hi:
                images.append((1 / (hi - exact(tk)), 1 / (lo - exact(tk))))
        assert inside_one(band.inner_lo[k, 0], band.inner_hi[k, 0], images), tk
        widest = max(b - a for a, b in images)
        assert exact(band.inner_hi[k, 0]) - exact(band.inner_lo[k, 0]) >= widest * (
            1 - Fraction(1e-12))


@pytest.mark.parametrize("n, block, widest", [(1, 1 << 20, 2), (3, 1 << 20, 2), (4, 1 << 20, 2),
                                              (3, 7, 2), (2, 1 << 20, 0), (3, 1 << 20, 9)])
def test_touching_pairs_on_integer_boxes_in_any_dimension(n, block, widest, monkeypatch):
    """Boxes on an integer lattice (widths 0 to ``widest``: points only, or some spanning
    many slabs): faces, edges, corners and points meet exactly; whatever parameters the
    slabs and the sweep pick and however the candidates are cut into blocks, exactly the
    brute-force pairs are found."""
    monkeypatch.setattr("boundfit.paving.result._PAIR_BLOCK", block)
    rng = np.random.default_rng(n + 10 * widest)
    lo = rng.integers(0, 5, (120, n)).astype(float)
    boxes = np.stack([lo, lo + rng.integers(0, widest + 1, (120, n))], axis=-1)
    i, j = touching_pairs(boxes)
    got = set(zip(i.tolist(), j.tolist()))
    want = {(a, b) for a in range(len(boxes)) for b in range(a + 1, len(boxes))
            if np.all((boxes[a, :, 0] <= boxes[b, :, 1]) & (boxes[b, :, 0] <= boxes[a, :, 1]))}
    assert got == want and len(i) == len(got) and np.all(i < j)
