"""Second derivatives of a traced model: forward-mode AD of second order, in interval
arithmetic.

Every node carries its value v, its gradient g (one partial per parameter, None where it is
identically zero) and its Hessian h (the upper triangle, a dict (i, j) -> value for i <= j,
missing where identically zero). The rules, with a' the gradient and a'' the Hessian of an
argument:

    a + b, a - b:   g = a' +- b',          h = a'' +- b''
    a * b:          g = b a' + a b',       h = b a'' + a b'' + a'_i b'_j + b'_i a'_j
    a / b:          a * (1/b)
    phi(a):         g = phi'(a) a',        h = phi'(a) a'' + phi''(a) a'_i a'_j
    phi(a, b):      g = phi_a a' + phi_b b',
                    h = phi_a a'' + phi_b b'' + phi_aa a'_i a'_j
                        + phi_ab (a'_i b'_j + b'_i a'_j) + phi_bb b'_i b'_j

with the derivatives of phi from its record in :mod:`.operations` (slope and curvature; 1/x
for the quotient) evaluated in interval arithmetic over the box, so each entry encloses the
exact second derivative at every point of the box where f is twice differentiable
(:func:`twice_differentiable` says where that is proved). ``x ** y`` with a variable
exponent is not covered (:func:`hessian` returns None for such a model).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from .. import interval as iv
from . import functions as fn
from .evaluate import defined_on, evaluate
from .graph import Graph
from .operations import OPERATIONS, partner_nodes, partner_slope, plus as _add

#: the operations handled by the structure of the rules above (the others by their
#: registry record's slope and curvature)
_ARITHMETIC = {"input", "param", "const", "add", "sub", "neg", "mul", "div"}


def supports(graph: Graph) -> bool:
    """Whether :func:`hessian` covers every operation of the graph (the arithmetic, and
    every operation whose record has a curvature)."""
    return all(node.op in _ARITHMETIC or OPERATIONS[node.op].curvature is not None
               for node in graph.nodes)


def _mul(a, b):
    return None if a is None or b is None else a * b


def _phi(op: str, attr: Any, a, v, d1=None):
    """(phi'(a), phi''(a)) of a unary operation with value v = phi(a); ``d1``: phi'(a)
    where already known (from a partner node)."""
    if op == "recip":                           # the quotient's 1/b
        return -1 / fn.sqr(a), 2 / (fn.sqr(a) * a)
    record = OPERATIONS[op]
    if d1 is None:
        d1 = record.slope(a, v, attr)
    return d1, record.curvature(a, v, d1, attr)


def _unary(op, attr, a, v, g, h, n, d1=None):
    d1, d2 = _phi(op, attr, a, v, d1)
    g2 = tuple(_mul(d1, x) for x in g)
    h2 = {}
    for i in range(n):
        for j in range(i, n):
            term = _add(_mul(d1, h.get((i, j))), _mul(d2, _mul(g[i], g[j])))
            if term is not None:
                h2[(i, j)] = term
    return g2, h2


def _binary(op, a, b, v, ga, gb, ha, hb, n):
    fa, fb = OPERATIONS[op].slope(a, b, v)
    faa, fab, fbb = OPERATIONS[op].curvature(a, b, v)
    g = tuple(_add(_mul(fa, x), _mul(fb, y)) for x, y in zip(ga, gb))
    h = {}
    for i in range(n):
        for j in range(i, n):
            first = _add(_mul(fa, ha.get((i, j))), _mul(fb, hb.get((i, j))))
            mixed = _add(_mul(ga[i], gb[j]), _mul(gb[i], ga[j]))
            second = _add(_add(_mul(faa, _mul(ga[i], ga[j])), _mul(fab, mixed)),
                          _mul(fbb, _mul(gb[i], gb[j])))
            term = _add(first, second)
            if term is not None:
                h[(i, j)] = term
    return g, h


def _product(a, b, ga, gb, ha, hb, n):
    g = tuple(_add(_mul(b, x), _mul(a, y)) for x, y in zip(ga, gb))
    h = {}
    for i in range(n):
        for j in range(i, n):
            term = _add(_add(_mul(b, ha.get((i, j))), _mul(a, hb.get((i, j)))),
                        _add(_mul(ga[i], gb[j]), _mul(gb[i], ga[j])))
            if term is not None:
                h[(i, j)] = term
    return g, h


def hessian(graph: Graph, leaves: dict[str, Any], wrt: Sequence[str],
            values: list | None = None):
    """(values, gradients, hessians) of the outputs over the interval leaves: per output
    its value, a tuple of len(wrt) partials and a dict (i, j) -> second partial (i <= j),
    all IntervalArrays (None / missing: identically zero); None where the model has an
    operation this module does not cover. ``values``: the interval values of all nodes for
    these leaves, if already computed. A node that depends on no leaf of ``wrt`` (sin of a
    data column) has no derivatives, and none of its rules is evaluated."""
    if not supports(graph):
        return None
    n = len(wrt)
    if values is None:
        leaves = {k: iv.as_interval(v) for k, v in leaves.items()}
        values = evaluate(graph, leaves, interval=True)
    values = [iv.as_interval(v) for v in values]
    one = iv.IntervalArray(1.0)
    partners = partner_nodes(graph.nodes)
    grads: list = []
    hess: list = []
    with np.errstate(all="ignore"):
        for i, node in enumerate(graph.nodes):
            if node.op in ("input", "param"):
                grads.append(tuple(one if node.attr == w else None for w in wrt))
                hess.append({})
                continue
            if node.op == "const" or all(
                    not hess[k] and all(x is None for x in grads[k]) for k in node.args):
                grads.append((None,) * n)
                hess.append({})
                continue
            a = values[node.args[0]]
            ga, ha = grads[node.args[0]], hess[node.args[0]]
            if len(node.args) > 1:
                b = values[node.args[1]]
                gb, hb = grads[node.args[1]], hess[node.args[1]]
            if node.op in ("add", "sub"):
                sign = 1 if node.op == "add" else -1
                g = tuple(_add(x, None if y is None else (y if sign > 0 else -y))
                          for x, y in zip(ga, gb))
                h = {k: v for k, v in ha.items()}
                for k, v in hb.items():
                    h[k] = _add(h.get(k), v if sign > 0 else -v)
            elif node.op == "neg":
                g = tuple(None if x is None else -x for x in ga)
                h = {k: -v for k, v in ha.items()}
            elif node.op == "mul":
                g, h = _product(a, b, ga, gb, ha, hb, n)
            elif node.op == "div":
                r = 1 / b
                gr, hr = _unary("recip", None, b, r, gb, hb, n)
                g, h = _product(a, r, ga, gr, ha, hr, n)
            elif len(node.args) > 1:
                g, h = _binary(node.op, a, b, values[i], ga, gb, ha, hb, n)
            else:
                g, h = _unary(node.op, node.attr, a, values[i], ga, ha, n,
                              partner_slope(OPERATIONS[node.op], i, values, partners))
            grads.append(g)
            hess.append(h)
    return ([values[k] for k in graph.outputs], [grads[k] for k in graph.outputs],
            [hess[k] for k in graph.outputs])


def twice_differentiable(graph: Graph, values: list) -> Any:
    """Where every operation is proved twice differentiable on the box (from the natural
    values of the nodes): the first-order conditions of :func:`~.evaluate.defined_on` (sqrt
    away from 0, abs away from its kink, no divisor or negative power containing 0, no
    pole), which the rules above also need, and no empty value."""
    return defined_on(graph, values, differentiable=True)
