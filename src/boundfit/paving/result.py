"""FeasibleSet: the result of a paving, with its summaries, persistence and plot."""

from __future__ import annotations

import json
import os
import zipfile
from pathlib import Path
from typing import Any, Sequence

import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from ..files import atomic_file
from ..interval.printing import format_bound

FORMAT_VERSION = 1


class FeasibleSet:
    """Guaranteed inner and outer approximations of a feasible parameter set.

    ``inner`` (proved inside), ``boundary`` (undecided, no wider than eps) and ``outer``
    (their union, which contains every feasible point) are (M, n, 2) float arrays of boxes
    [lo, hi] per parameter, in the order of ``params``.
    """

    def __init__(self, params: Sequence[str], inner: np.ndarray, boundary: np.ndarray,
                 status: str, box: np.ndarray, eps: float, seconds: float = 0.0,
                 meta: dict | None = None):
        self.params = tuple(params)
        self.inner = np.asarray(inner, dtype=float).reshape(-1, len(self.params), 2)
        self.boundary = np.asarray(boundary, dtype=float).reshape(-1, len(self.params), 2)
        self.status = status
        self.box = np.asarray(box, dtype=float)
        self.eps = float(eps)
        self.time = float(seconds)
        self.meta = dict(meta or {})

    @property
    def outer(self) -> np.ndarray:
        return np.concatenate([self.inner, self.boundary])

    @property
    def is_empty(self) -> bool:
        """True when no box remains: the data contradict the model on the whole box (proved)."""
        return self.inner.shape[0] == 0 and self.boundary.shape[0] == 0

    @property
    def n_boxes(self) -> int:
        return self.inner.shape[0] + self.boundary.shape[0]

    def hull(self) -> dict[str, tuple[float, float] | None]:
        """Guaranteed interval of each parameter: the hull of the outer approximation
        (None for every parameter when the set is empty)."""
        if self.is_empty:
            return {p: None for p in self.params}
        outer = self.outer
        lo, hi = outer[:, :, 0].min(axis=0), outer[:, :, 1].max(axis=0)
        return {p: (float(a), float(b)) for p, a, b in zip(self.params, lo, hi)}

    def volume(self) -> dict[str, float]:
        """Volumes (products of widths) of the inner and outer approximations."""
        def vol(b):
            return float(np.prod(b[:, :, 1] - b[:, :, 0], axis=1).sum()) if b.size else 0.0
        inner, boundary = vol(self.inner), vol(self.boundary)
        return {"inner": inner, "boundary": boundary, "outer": inner + boundary}

    def components(self) -> list[np.ndarray]:
        """Connected components of the outer approximation (boxes touching or overlapping,
        closed boxes), largest first, each an (M, n, 2) array."""
        outer = self.outer
        m = outer.shape[0]
        if m == 0:
            return []
        order = np.argsort(outer[:, 0, 0], kind="stable")
        boxes = outer[order]
        lo0, hi0 = boxes[:, 0, 0], boxes[:, 0, 1]
        ends = np.searchsorted(lo0, hi0, side="right")      # candidates j in (i, ends_i)
        counts = np.maximum(ends - np.arange(m) - 1, 0)
        i = np.repeat(np.arange(m), counts)
        j = i + 1 + (np.arange(counts.sum()) - np.repeat(np.cumsum(counts) - counts, counts))
        touch = np.all((boxes[i, :, 0] <= boxes[j, :, 1]) & (boxes[j, :, 0] <= boxes[i, :, 1]),
                       axis=1)
        graph = coo_matrix((np.ones(int(touch.sum())), (i[touch], j[touch])), shape=(m, m))
        _, labels = connected_components(graph, directed=False)
        groups = [boxes[labels == k] for k in np.unique(labels)]
        return sorted(groups, key=lambda g: -g.shape[0])

    # --- persistence -------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write an .npz (boxes) with JSON metadata; atomically (temp file, then rename)."""
        path = Path(path)
        meta = dict(self.meta, params=list(self.params), status=self.status, eps=self.eps,
                    time=self.time, format_version=FORMAT_VERSION)
        from .. import __version__
        meta["boundfit_version"] = __version__
        with atomic_file(path) as f:
            np.savez_compressed(f, inner=self.inner, boundary=self.boundary, box=self.box,
                                meta=np.array(json.dumps(meta)))

    @classmethod
    def load(cls, path: str | os.PathLike) -> "FeasibleSet":
        """Read a file written by :meth:`save`; ValueError if it is not one."""
        try:
            with np.load(path, allow_pickle=False) as data:
                meta = json.loads(str(data["meta"]))
                arrays = {k: data[k] for k in ("inner", "boundary", "box")}
        except FileNotFoundError:
            raise
        except (ValueError, KeyError, TypeError, OSError, zipfile.BadZipFile,
                json.JSONDecodeError) as exc:
            raise ValueError(f"{path}: not a boundfit feasible-set file "
                             f"({type(exc).__name__}: {exc})") from None
        if not isinstance(meta, dict) or meta.get("format_version") != FORMAT_VERSION:
            raise ValueError(f"{path}: not a boundfit feasible-set file of format "
                             f"{FORMAT_VERSION}")
        keep = {k: v for k, v in meta.items()
                if k not in ("params", "status", "eps", "time", "format_version")}
        return cls(meta["params"], arrays["inner"], arrays["boundary"], meta["status"],
                   arrays["box"], meta["eps"], meta["time"], keep)

    # --- display -----------------------------------------------------------------------
    def plot(self, ax: Any = None, dims: Sequence[str] | None = None):
        """Draw the paving projected on two parameters: inner green, boundary yellow."""
        import matplotlib.pyplot as plt
        from matplotlib.collections import PatchCollection
        from matplotlib.patches import Rectangle

        dims = tuple(dims or self.params[:2])
        if len(dims) != 2 or any(d not in self.params for d in dims):
            raise ValueError(f"dims must name two of {list(self.params)}, got {list(dims)}")
        a, b = (self.params.index(d) for d in dims)
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 5))
        for boxes, color, label in ((self.boundary, "#f2c200", "boundary"),
                                    (self.inner, "#2ca02c", "inner")):
            rects = [Rectangle((x[a, 0], x[b, 0]), x[a, 1] - x[a, 0], x[b, 1] - x[b, 0])
                     for x in boxes]
            ax.add_collection(PatchCollection(rects, facecolor=color, edgecolor="none",
                                              label=label))
        box = self.hull() if not self.is_empty else None
        if box is not None:
            (x0, x1), (y0, y1) = box[dims[0]], box[dims[1]]
            pad_x, pad_y = 0.1 * (x1 - x0) or 1e-9, 0.1 * (y1 - y0) or 1e-9
            ax.set_xlim(x0 - pad_x, x1 + pad_x)
            ax.set_ylim(y0 - pad_y, y1 + pad_y)
        ax.set_xlabel(dims[0])
        ax.set_ylabel(dims[1])
        ax.legend(handles=[Rectangle((0, 0), 1, 1, color="#2ca02c", label="inner"),
                           Rectangle((0, 0), 1, 1, color="#f2c200", label="boundary")],
                  loc="best")
        return ax

    def __repr__(self) -> str:
        lines = [f"FeasibleSet({self.status}, {self.inner.shape[0]} inner + "
                 f"{self.boundary.shape[0]} boundary boxes, eps={self.eps:g}, "
                 f"{self.time:.3g} s)"]
        if self.is_empty:
            lines.append("  empty: the data contradict the model on the whole box (proved)")
        else:
            v = self.volume()
            for p, (lo, hi) in self.hull().items():
                lines.append(f"  {p:>8s} in [{format_bound(lo)}, {format_bound(hi)}]")
            lines.append(f"  volume: inner {v['inner']:.4g}, outer {v['outer']:.4g}")
        return "\n".join(lines)
