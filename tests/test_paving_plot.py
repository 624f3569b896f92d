"""FeasibleSet.plot with bounded memory (issue 18): at most ``max_rectangles`` rectangles, the
rest as a raster that covers every box it stands for; green only on inner boxes."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import PolyCollection  # noqa: E402

from boundfit import FeasibleSet  # noqa: E402
from boundfit.paving.result import BOUNDARY_COLOR, INNER_COLOR  # noqa: E402


def random_set(m: int, n: int = 2, seed: int = 0) -> FeasibleSet:
    rng = np.random.default_rng(seed)
    lo = rng.uniform(0, 1, (m, n))
    boxes = np.stack([lo, lo + rng.uniform(1e-3, 0.05, (m, n))], axis=-1)
    box = np.array([[0.0, 2.0]] * n)
    return FeasibleSet([f"p{k}" for k in range(n)], boxes[: m // 3], boxes[m // 3:],
                       "complete", box, 1e-3)


@pytest.fixture(autouse=True)
def close_figures():
    yield
    plt.close("all")


def collections(ax):
    return {c.get_label(): c for c in ax.collections if isinstance(c, PolyCollection)}


def corners(boxes, a, b):
    """The rectangles' vertices as PolyCollection holds them: (M, 4, 2)."""
    x, y = boxes[:, a], boxes[:, b]
    return np.stack([np.stack([x[:, i], y[:, j]], axis=-1)
                     for i, j in ((0, 0), (1, 0), (1, 1), (0, 1))], axis=1)


def drawn(coll):
    return np.array([p.vertices[:4] for p in coll.get_paths()])


def test_few_boxes_are_all_rectangles():
    res = random_set(300)
    ax = res.plot()
    colls = collections(ax)
    assert not ax.images
    assert np.array_equal(drawn(colls["inner"]), corners(res.inner, 0, 1))
    assert np.array_equal(drawn(colls["boundary"]), corners(res.boundary, 0, 1))
    assert tuple(colls["inner"].get_facecolor()[0]) == matplotlib.colors.to_rgba(INNER_COLOR)


@pytest.mark.parametrize("n, dims", [(2, None), (3, ("p2", "p0"))])
def test_many_boxes_raster_covers_what_it_stands_for(n, dims):
    res = random_set(3000, n)
    dims = dims or res.params[:2]
    a, b = (res.params.index(d) for d in dims)
    limit = 200
    ax = res.plot(dims=dims, max_rectangles=limit)
    colls = collections(ax)
    assert "boundary" not in colls and len(ax.images) == 1
    # green: exactly the `limit` inner boxes with the largest projections
    green = drawn(colls["inner"])
    area = np.prod(res.inner[:, (a, b), 1] - res.inner[:, (a, b), 0], axis=1)
    largest = np.sort(np.argsort(-area, kind="stable")[:limit])
    expected = corners(res.inner[largest], a, b)
    assert green.shape == (limit, 4, 2)
    assert sorted(map(bytes, green)) == sorted(map(bytes, expected))
    # the raster colours exactly the cells that the other boxes touch
    image = ax.images[0]
    rgba = np.asarray(image.get_array())
    x0, x1, y0, y1 = image.get_extent()
    h, w = rgba.shape[:2]
    dx, dy = (x1 - x0) / w, (y1 - y0) / h
    rest = np.ones(res.inner.shape[0], bool)
    rest[largest] = False
    touched = np.zeros((h, w), bool)
    for box in np.concatenate([res.boundary, res.inner[rest]]):
        i0, i1 = np.clip(np.floor((box[a] - x0) / dx), 0, w - 1).astype(int)
        j0, j1 = np.clip(np.floor((box[b] - y0) / dy), 0, h - 1).astype(int)
        touched[j0:j1 + 1, i0:i1 + 1] = True
    assert np.array_equal(rgba[..., 3] > 0, touched)
    assert touched.any() and not touched.all()
    yellow = np.round(np.array(matplotlib.colors.to_rgba(BOUNDARY_COLOR)) * 255)
    assert (rgba[touched] == yellow).all()


def test_max_rectangles_zero_draws_only_the_raster():
    res = random_set(100)
    ax = res.plot(max_rectangles=0)
    assert len(collections(ax)["inner"].get_paths()) == 0 and len(ax.images) == 1


@pytest.mark.parametrize("bad", [-1, True, 1.5, "10"])
def test_max_rectangles_validation(bad):
    with pytest.raises(ValueError, match="max_rectangles must be an integer >= 0"):
        random_set(10).plot(max_rectangles=bad)


def test_limits_and_labels_unchanged_by_the_raster():
    res = random_set(500)
    full, lean = res.plot(), res.plot(max_rectangles=10)
    assert full.get_xlim() == lean.get_xlim() and full.get_ylim() == lean.get_ylim()
    assert lean.get_xlabel() == "p0" and lean.get_ylabel() == "p1"


# --- paving.png of boundfit estimate (io/estimate_files.py) -------------------------------
@pytest.mark.parametrize("n", [2, 3])
def test_paving_png_draws_a_bounded_number_of_rectangles_and_no_legend_on_the_set(n):
    from boundfit.io import estimate_files as io_out
    res = random_set(3 * io_out.PAVING_MAX_RECTANGLES, n)
    fig = io_out._paving_figure(res)
    limit = io_out.PAVING_MAX_RECTANGLES if n == 2 else io_out.PAIRS_MAX_RECTANGLES
    panels = [ax for ax in fig.axes if ax.axison]
    assert len(panels) == n * (n - 1) // 2
    for ax in panels:
        assert sum(len(c.get_paths()) for c in ax.collections) <= limit
        assert len(ax.images) == 1 and ax.get_legend() is None      # the rest: a raster
    assert len(fig.legends) == 1                                     # below the axes
    assert plt.get_fignums() == []                                   # not pyplot's figure
    assert io_out.paving_png(res)[:8] == b"\x89PNG\r\n\x1a\n"


# --- one parameter: intervals on a line ---------------------------------------------------
def line_set(m: int, width: float = 0.01, seed: int = 0) -> FeasibleSet:
    rng = np.random.default_rng(seed)
    lo = np.sort(rng.uniform(0, 1, m))
    boxes = np.stack([lo, lo + rng.uniform(width / 100, width, m)], axis=-1)[:, None, :]
    inner = rng.random(m) < 0.4
    return FeasibleSet(["p"], boxes[inner], boxes[~inner], "complete", [[0.0, 2.0]], 1e-3)


def test_one_parameter_is_drawn_as_intervals_on_a_line():
    res = line_set(300)
    ax = res.plot()
    colls = collections(ax)
    assert set(colls) == {"inner", "boundary"} and not ax.images      # one collection each
    for name, boxes in (("inner", res.inner), ("boundary", res.boundary)):
        bars = np.stack([boxes[:, 0], np.broadcast_to([0.0, 1.0], boxes[:, 0].shape)], axis=1)
        assert np.array_equal(drawn(colls[name]), corners(bars, 0, 1))
    assert tuple(colls["inner"].get_facecolor()[0]) == matplotlib.colors.to_rgba(INNER_COLOR)
    assert tuple(colls["boundary"].get_facecolor()[0]) == matplotlib.colors.to_rgba(
        BOUNDARY_COLOR)
    (lo, hi), = res.hull().values()
    pad = 0.1 * (hi - lo)
    assert ax.get_xlim() == (lo - pad, hi + pad) and ax.get_ylim() == (0.0, 1.0)
    assert ax.get_xlabel() == "p" and ax.get_ylabel() == "" and len(ax.get_yticks()) == 0
    named = collections(res.plot(dims=["p"]))
    assert np.array_equal(drawn(named["inner"]), drawn(colls["inner"]))


def test_one_parameter_many_boxes_raster_covers_them():
    res = line_set(600, width=1e-3)
    limit = 100
    ax = res.plot(max_rectangles=limit)
    colls = collections(ax)
    assert "boundary" not in colls and len(ax.images) == 1
    assert len(colls["inner"].get_paths()) == limit
    image = ax.images[0]
    rgba = np.asarray(image.get_array())
    x0, x1, _, _ = image.get_extent()
    columns = rgba[..., 3].any(axis=0)
    assert (rgba[..., 3].any(axis=0) == rgba[..., 3].all(axis=0)).all()  # whole columns
    dx = (x1 - x0) / rgba.shape[1]
    largest = np.argsort(-(res.inner[:, 0, 1] - res.inner[:, 0, 0]), kind="stable")[:limit]
    rest = np.ones(res.inner.shape[0], bool)
    rest[largest] = False
    touched = np.zeros(rgba.shape[1], bool)
    for box in np.concatenate([res.boundary, res.inner[rest]]):
        i0, i1 = np.clip(np.floor((box[0] - x0) / dx), 0, rgba.shape[1] - 1).astype(int)
        touched[i0:i1 + 1] = True
    assert np.array_equal(columns, touched) and touched.any() and not touched.all()


def test_an_empty_one_parameter_set_draws_nothing():
    ax = FeasibleSet(["p"], [], [], "complete", [[0.0, 1.0]], 0.1).plot()
    assert all(len(c.get_paths()) == 0 for c in collections(ax).values())


@pytest.mark.parametrize("n, dims, match", [
    (3, ("p0", "p1", "p2"), r"dims must name two of \['p0', 'p1', 'p2'\], got"),
    (3, ("p2",), r"dims must name two of \['p0', 'p1', 'p2'\], got \['p2'\]"),
    (1, ("p0", "p0"), r"dims must name one of \['p0'\], got \['p0', 'p0'\]"),
    (1, ("q",), r"dims must name one of \['p0'\], got \['q'\]"),
])
def test_dims_must_name_two_parameters_or_the_one(n, dims, match):
    with pytest.raises(ValueError, match=match):
        random_set(10, n).plot(dims=dims)


def test_estimate_writes_the_paving_png_of_a_one_parameter_model(tmp_path):
    from boundfit.cli import main
    from boundfit.io import estimate_files as io_out
    data = tmp_path / "line.csv"
    data.write_text("t,y\n1,2.1\n2,3.9\n3,6.2\n")
    out = tmp_path / "res"
    assert main(["estimate", "--model", "p*t", "--data", str(data), "--input", "t",
                 "--output", "y", "--error", "0.5", "--param", "p=0:10", "--eps", "1e-3",
                 "--out", str(out)]) == 0
    png = (out / "paving.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    res = FeasibleSet.load(out / "paving.npz")
    assert len(res.params) == 1 and not res.is_empty
    assert io_out.paving_png(res)[:8] == b"\x89PNG\r\n\x1a\n"
    assert res.plot().get_xlabel() == "p"
