"""Evaluating a graph: point values, natural interval inclusion, derivatives, centred form.

One walk over the nodes in topological order serves every mode; what changes is the value
type (float arrays or IntervalArrays) and, for derivatives, a tuple of partial derivatives
carried along (forward-mode automatic differentiation). All of it broadcasts like numpy,
so parameters of shape (B, 1) against inputs of shape (N,) evaluate B boxes x N measurements
in one pass, with no Python loop over either.

Forms of an interval enclosure of f over a box [p] (for fixed inputs):

* natural: every operation in interval arithmetic (width shrinks linearly with the box);
* centred (mean value): f(c) + sum_j J_j([p]) ([p_j] - c_j) with c the midpoint and J the
  interval Jacobian: shrinks quadratically, but pessimistic on wide boxes;
* combined: their intersection, never worse than either.

In interval mode every value is an interval, the inputs included: a float input enters as
a point interval, so whatever is computed from it (a partial derivative such as 1/t or
t*t, the sum t - s + u) is enclosed, never rounded to nearest. Only point mode (all
leaves floats, no interval requested) computes in plain floating point.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from .. import interval as iv
from .graph import Graph
from .operations import OPERATIONS, chain_rule, partner_nodes, partner_slope


def interval_op(op: str, values: Sequence[Any], attr: Any = None) -> iv.IntervalArray:
    """One primitive in interval arithmetic."""
    return OPERATIONS[op].apply_interval(values, attr)


def point_op(op: str, values: Sequence[Any], attr: Any = None) -> np.ndarray:
    """One primitive in floating point (not rigorous: the plain numpy value)."""
    return OPERATIONS[op].apply_point(values, attr)


def _is_interval(values: dict) -> bool:
    return any(isinstance(v, iv.IntervalArray) for v in values.values())


def _leaf(name: str, value: Any, interval: bool):
    """A leaf's value in the mode: in interval mode a float input is the point interval
    [x, x] (exact), so nothing derived from it is rounded to nearest."""
    if not interval or isinstance(value, iv.IntervalArray):
        return value
    try:
        return iv.IntervalArray(value)
    except ValueError as exc:          # NaN, or an infinite point
        raise ValueError(f"{name}: {exc}") from None


def _constant(node, interval: bool):
    c = node.attr
    if interval:
        return c
    return float(c.lo) if c.lo == c.hi else float(c.mid)


def evaluate(graph: Graph, leaves: dict[str, Any], interval: bool | None = None,
             known: dict[int, Any] | None = None) -> list:
    """Values of every node, given the values of the leaves by name.

    Interval mode (IntervalArrays, rigorous) when any leaf is an IntervalArray or
    ``interval`` is true; point mode (numpy floats) otherwise. ``known``: node index ->
    value already computed (see :func:`static_values`), reused instead of recomputed.
    """
    if interval is None:
        interval = _is_interval(leaves)
    op_of = interval_op if interval else point_op
    known = known or {}
    values: list = []
    with np.errstate(all="ignore"):
        for i, node in enumerate(graph.nodes):
            if i in known:
                values.append(known[i])
            elif node.op in ("input", "param"):
                values.append(_leaf(node.attr, leaves[node.attr], interval))
            elif node.op == "const":
                values.append(_constant(node, interval))
            else:
                values.append(op_of(node.op, [values[a] for a in node.args], node.attr))
    return values


def varying(graph: Graph, leaves: dict[str, Any]) -> list[bool]:
    """Per node: does its value depend on an interval leaf (a parameter box, an uncertain
    input)? Nodes that do not are the same for every box."""
    flags: list[bool] = []
    for node in graph.nodes:
        if node.op in ("input", "param"):
            flags.append(isinstance(leaves[node.attr], iv.IntervalArray))
        else:
            flags.append(any(flags[a] for a in node.args))
    return flags


def static_values(graph: Graph, leaves: dict[str, Any]) -> dict[int, Any]:
    """Interval values of the nodes that depend on no interval leaf (e.g. sin(theta) of
    exact inputs): computed once, reused for every box by ``evaluate(known=...)``."""
    flags = varying(graph, leaves)
    values = evaluate(graph, leaves, interval=True)
    return {i: v for i, (v, f) in enumerate(zip(values, flags))
            if not f and graph.nodes[i].op not in ("param", "const")}


# --- forward-mode automatic differentiation --------------------------------------------

_ONE = iv.interval(1.0)      # d leaf / d leaf in interval mode


def gradient(graph: Graph, leaves: dict[str, Any], wrt: Sequence[str],
             interval: bool | None = None, values: list | None = None) -> tuple[list, list]:
    """Output values and their partial derivatives with respect to the leaves ``wrt``.

    Returns (values, partials): for each output, its value and a tuple of len(wrt) partial
    derivatives (None where identically zero), in point or interval arithmetic.
    ``values``: the node values for these leaves, if already computed.

    In interval mode every node value and every partial is an IntervalArray (a float in
    ``values`` is taken as a point interval, the seeds d leaf / d leaf are [1, 1]), so each
    partial encloses the exact derivative at every point of the box: d(p/t)/dp = 1/t for
    t = 3 is an interval containing 1/3, not the float nearest to it.
    """
    if interval is None:
        interval = _is_interval(leaves)
    if values is None:
        values = evaluate(graph, leaves, interval)
    elif interval:
        values = [iv.as_interval(v) for v in values]
    one = _ONE if interval else 1.0
    zero = (None,) * len(wrt)
    partners = partner_nodes(graph.nodes)
    partials: list = []
    with np.errstate(all="ignore"):
        for i, node in enumerate(graph.nodes):
            if node.op in ("input", "param"):
                partials.append(tuple(one if node.attr == w else None for w in wrt))
            elif node.op == "const" or all(x is None for a in node.args for x in partials[a]):
                partials.append(zero)        # no rule evaluated where nothing depends on wrt
            else:
                op = OPERATIONS[node.op]
                partials.append(chain_rule(op, [values[a] for a in node.args], values[i],
                                           [partials[a] for a in node.args], node.attr,
                                           partner_slope(op, i, values, partners)))
    return ([values[k] for k in graph.outputs], [partials[k] for k in graph.outputs])


def _inside_domain(op: str, attr: Any, args: list, differentiable: bool = True) -> Any:
    """Where the operation is defined on all of its argument intervals, and, with
    ``differentiable``, differentiable there too (the mean value theorem then applies
    through it: sqrt away from 0, abs away from its kink); True where nothing is excluded."""
    domain = OPERATIONS[op].domain
    if domain is None:
        return True
    return domain([iv.as_interval(a) for a in args], attr, differentiable)


def defined_on(graph: Graph, values: list, differentiable: bool = False,
               varying_nodes: list[bool] | None = None) -> Any:
    """Where f is proved defined at every point of the box (and, with ``differentiable``,
    differentiable), from the natural values of its nodes: no square root or log of an
    interval reaching below its domain, no divisor or negative power of an interval
    containing 0, no pole of tan, no empty value. False means "maybe not" (the natural
    enclosure silently leaves undefined points out). ``varying_nodes`` (see
    :func:`varying`): differentiability in the parameters asks nothing of a node that does
    not depend on them (abs of a data column may sit on its kink), only that it is
    defined."""
    ok: Any = True
    for i, (node, value) in enumerate(zip(graph.nodes, values)):
        if isinstance(value, iv.IntervalArray):
            ok = ok & ~value.is_empty
        if node.args:
            smooth = differentiable and (varying_nodes is None or varying_nodes[i])
            ok = ok & _inside_domain(node.op, node.attr, [values[a] for a in node.args],
                                     smooth)
    return ok


@dataclass
class MeanValue:
    """The pieces of the mean value form over a box: f(c), the interval Jacobian J over
    the box, the midpoints c, the boxes, and where the theorem applies (``valid``);
    ``centre_values``: every node's value at c (f(c) are the outputs')."""

    boxes: dict
    mids: dict
    f_c: list
    jac: list
    valid: Any
    box_values: list
    centre_values: list


def mean_value(graph: Graph, leaves: dict[str, Any], wrt: Sequence[str],
               box_values: list | None = None) -> MeanValue:
    """f(c) and J([p]) for the mean value form f(p) in f(c) + J([p]) (p - c).

    The mean value theorem needs f defined and differentiable on the whole box: ``valid``
    is false where some operation meets the edge of its domain (sqrt or log of an interval
    reaching 0 or below, a divisor containing 0, abs at 0, a pole of tan) or is empty.
    ``box_values``: the natural values of all nodes over the box, if already computed.
    """
    boxes = {w: iv.as_interval(leaves[w]) for w in wrt}
    over_box = dict(leaves, **boxes)
    if box_values is None:
        box_values = evaluate(graph, over_box, interval=True)
    valid = defined_on(graph, box_values, differentiable=True,
                       varying_nodes=varying(graph, over_box))
    mids = {w: np.where(np.isfinite(b.mid), b.mid, 0.0) for w, b in boxes.items()}
    at_centre = dict(leaves, **{w: iv.IntervalArray(m) for w, m in mids.items()})
    centre_values = evaluate(graph, at_centre, interval=True)
    f_c = [centre_values[k] for k in graph.outputs]
    _, jac = gradient(graph, over_box, wrt, interval=True, values=box_values)
    return MeanValue(boxes, mids, f_c, jac, valid, box_values, centre_values)


def centred(graph: Graph, leaves: dict[str, Any], wrt: Sequence[str],
            box_values: list | None = None) -> list:
    """Mean-value form of each output over the interval leaves ``wrt`` (others fixed).

    f(c) + sum_j J_j([p]) ([p_j] - c_j), with c the midpoints (f(c) evaluated rigorously
    with point intervals) and J the interval Jacobian over the box; entire where the mean
    value theorem does not apply (no information, never wrong), empty where f is defined
    nowhere on the box.
    """
    mv = mean_value(graph, leaves, wrt, box_values)
    out = []
    for k, value, partials in zip(graph.outputs, mv.f_c, mv.jac):
        total = value
        for w, d in zip(wrt, partials):
            if d is not None:
                total = total + d * (mv.boxes[w] - mv.mids[w])
        undefined = iv.as_interval(mv.box_values[k]).is_empty     # f is nowhere defined
        shape = np.broadcast_shapes(total.shape, np.shape(mv.valid), undefined.shape)
        ok = np.broadcast_to(mv.valid, shape) & np.broadcast_to(~total.is_empty, shape)
        lo = np.where(ok, np.broadcast_to(total.lo, shape), -np.inf)
        hi = np.where(ok, np.broadcast_to(total.hi, shape), np.inf)
        undefined = np.broadcast_to(undefined, shape)
        out.append(iv.IntervalArray._make(np.where(undefined, np.inf, lo),
                                          np.where(undefined, -np.inf, hi)))
    return out


def natural(graph: Graph, leaves: dict[str, Any]) -> list:
    """The natural inclusion of each output."""
    values = evaluate(graph, leaves, interval=True)
    return [values[k] for k in graph.outputs]


def combined(graph: Graph, leaves: dict[str, Any], wrt: Sequence[str]) -> list:
    """Natural and centred forms intersected."""
    over_box = dict(leaves, **{w: iv.as_interval(leaves[w]) for w in wrt})
    values = evaluate(graph, over_box, interval=True)
    return [iv.intersect(values[k], c)
            for k, c in zip(graph.outputs, centred(graph, leaves, wrt, values))]
