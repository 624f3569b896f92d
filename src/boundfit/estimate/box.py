"""The parameter box of an estimation problem, checked, and where a result reaches it."""

from __future__ import annotations

from typing import Mapping

import numpy as np

from ..expr.model import Model
from ..interval import convert


def parameter_box(model: Model, box: dict) -> tuple[np.ndarray, np.ndarray]:
    """The search box given as parameter name -> (lo, hi), one finite, ordered range per
    parameter the model uses, with a clear error for anything else, as two (n, 2) arrays:

    * outward: the exact bounds (floats, ints of any size, Fractions, Decimals, long
      doubles, decimal text) rounded lo down and hi up, a box that holds the exact range
      (what is searched);
    * inward: rounded lo up and hi down, the doubles that surely lie in the exact range
      (lo > hi where none does): inner points and upper bounds of a minimum must lie in it.
    """
    if not isinstance(box, dict):
        raise TypeError("box must be a dict: parameter name -> (lo, hi)")
    unknown = sorted(set(box) - set(model.params))
    if unknown:
        raise ValueError(f"unknown parameter(s) {unknown}; the model's parameters are "
                         f"{list(model.params)}")
    missing = [p for p in model.params if p not in box]
    if missing:
        raise ValueError(f"no range given for parameter(s) {missing}")
    graph = model.graph
    count = graph.uses()
    used = {node.attr for i, node in enumerate(graph.nodes)
            if node.op == "param" and (count[i] or i in graph.outputs)}
    unused = [p for p in model.params if p not in used]
    if unused:      # its axis would be bisected to eps for nothing
        raise ValueError(f"parameter(s) {unused} do not occur in the model {model.text}")
    outward, inward = [], []
    for p in model.params:
        try:
            lo, hi = box[p]
            out = (convert.exact_to_float(lo, -1, text=True),
                   convert.exact_to_float(hi, +1, text=True))
            inw = (convert.exact_to_float(lo, +1, text=True),
                   convert.exact_to_float(hi, -1, text=True))
        except (TypeError, ValueError):
            raise ValueError(f"the range of {p!r} must be a pair of numbers (lo, hi), "
                             f"got {box[p]!r}") from None
        if not (np.isfinite(out[0]) and np.isfinite(out[1])):
            raise ValueError(f"the range of {p!r} must be finite (bounded), got "
                             f"({out[0]}, {out[1]})")
        if out[0] > out[1]:
            raise ValueError(f"the range of {p!r} is inverted: lo {out[0]} > hi {out[1]}")
        outward.append(out)
        inward.append(inw)
    return np.array(outward), np.array(inward)


def touches_prior(hull: Mapping[str, tuple[float, float] | None],
                  box: Mapping[str, tuple[float, float]]) -> dict[str, list[str]]:
    """The parameters whose hull reaches the search box (the prior), with the sides
    reached, "lo" and/or "hi": there the prior, not the data, bounds the parameter, and
    consistent values may lie beyond it.

    ``hull``: parameter -> (lo, hi), or None (an empty set touches nothing), as
    :meth:`FeasibleSet.hull` gives it; ``box``: parameter -> (lo, hi), the box searched
    (``dict(zip(res.params, res.box))``). The paving's boxes come from bisecting that box,
    so a hull that reaches a side equals it exactly; a parameter that touches no side is
    left out.
    """
    touched: dict[str, list[str]] = {}
    for p, h in hull.items():
        if h is None:
            continue
        lo, hi = box[p]
        sides = [side for side, reached in (("lo", h[0] <= lo), ("hi", h[1] >= hi))
                 if reached]
        if sides:
            touched[p] = sides
    return touched
