"""Expression graphs: a model traced once into a DAG of primitive operations.

Tracing calls the user's function with :class:`Symbol` arguments. Every operation on a
symbol appends a node to the function's :class:`Graph` instead of computing, so the function
runs once and its arithmetic is recorded. Nodes are hash-consed: the same operation on the
same arguments is one node (common sub-expressions are shared), and a few rewrites that
provably reduce pessimism are applied as nodes are made:

* ``x * x`` and ``x ** 2`` become ``sqr(x)`` (one occurrence of x: sqr([-1, 1]) = [0, 1]
  where [-1, 1] * [-1, 1] = [-1, 1]);
* ``x + 0``, ``x - 0``, ``x * 1``, ``x / 1``, ``x ** 1`` become x (``x - x`` is left alone:
  it is 0 only where x is defined, and a box where it is not must stay infeasible);
* operations on constant nodes are folded rigorously: constants are intervals, and a
  folded result is the interval enclosing the real result. A number combined with a
  symbol becomes its tightest enclosure: a double stays a point, a Fraction, a Decimal or
  an int beyond 2**53 is enclosed outward. (A Python expression of plain numbers such as
  ``0.1 * 3`` inside the model function is computed by Python before the tracer sees it:
  the model receives the double 0.30000000000000004. Write exact values, such as
  ``Fraction(3, 10)``, or pass them in as IntervalArrays.)
"""

from __future__ import annotations

import numbers
from dataclasses import dataclass, field
from decimal import Decimal
from typing import Any

import numpy as np

from .. import interval as iv
from ..interval.convert import integers
from ..interval.printing import format_constant
from ..interval.printing import plain_repr
from .operations import ufunc_names


class TracingError(TypeError):
    """The model function used something that an expression graph cannot hold."""


@dataclass(frozen=True)
class Node:
    """One vertex of the graph: an operation on earlier vertices (by index)."""

    op: str                      # "input", "param", "const" or a primitive
    args: tuple[int, ...] = ()
    attr: Any = None             # leaf name, pown exponent or constant (0-d IntervalArray)

    def key(self):
        if self.op == "const":
            return ("const", float(self.attr.lo), float(self.attr.hi))
        return (self.op, self.args, self.attr)


@dataclass
class Graph:
    """Nodes in topological order, with the indices of the leaves and outputs."""

    nodes: list[Node] = field(default_factory=list)
    index: dict = field(default_factory=dict)
    outputs: list[int] = field(default_factory=list)

    def add(self, node: Node) -> int:
        k = node.key()
        found = self.index.get(k)
        if found is not None:
            return found
        self.nodes.append(node)
        self.index[k] = len(self.nodes) - 1
        return len(self.nodes) - 1

    def leaf(self, kind: str, name: str) -> int:
        return self.add(Node(kind, (), name))

    def constant(self, value: Any) -> int:
        return self.add(Node("const", (), _as_constant(value)))

    def pruned(self) -> "Graph":
        """The graph without the operations that no output depends on (the leaves stay).

        A model function may compute a sub-expression it never returns; its domain (a
        square root, a logarithm) must not restrict the model's, and its values must not
        be computed for nothing.
        """
        keep = [node.op in ("input", "param") for node in self.nodes]
        for k in self.outputs:
            keep[k] = True
        for i in range(len(self.nodes) - 1, -1, -1):
            if keep[i]:
                for a in self.nodes[i].args:
                    keep[a] = True
        if all(keep):
            return self
        new, where = Graph(), {}
        for i, node in enumerate(self.nodes):
            if keep[i]:
                where[i] = len(new.nodes)
                moved = Node(node.op, tuple(where[a] for a in node.args), node.attr)
                new.nodes.append(moved)
                new.index[moved.key()] = where[i]
        new.outputs = [where[k] for k in self.outputs]
        return new

    def uses(self) -> list[int]:
        """How many times each node is an argument (the occurrences of sub-expressions)."""
        count = [0] * len(self.nodes)
        for node in self.nodes:
            for a in node.args:
                count[a] += 1
        return count

    def text(self, i: int | None = None) -> str:
        """The expression of node i (default: the outputs) as readable text.

        Every operation is in parentheses, except that a chain of + and - (or of * and /)
        is written flat, as Python reads it: ``(a + b - c)``, not ``((a + b) - c)``. Built
        with an explicit stack (a flat sum of 10 000 terms is 10 000 nested nodes), so no
        depth is too deep to print.
        """
        if i is None:
            return ", ".join(self.text(k) for k in self.outputs)
        pieces: list[str] = []
        todo: list[int | str | tuple[int]] = [i]
        while todo:
            item = todo.pop()
            if isinstance(item, str):
                pieces.append(item)
            elif isinstance(item, tuple):
                todo.extend(reversed(self._layout(item[0])[1:-1]))   # without its parentheses
            else:
                todo.extend(reversed(self._layout(item)))
        return "".join(pieces)

    def _layout(self, i: int) -> list[int | str | tuple[int]]:
        """Node i as text pieces and argument nodes (a 1-tuple: an argument written
        without its parentheses), in reading order."""
        node = self.nodes[i]
        if node.op in ("input", "param"):
            return [node.attr]
        if node.op == "const":
            return [format_constant(node.attr.lo, node.attr.hi)]
        if node.op in _INFIX:
            left, right = node.args
            group = _CHAIN.get(node.op)
            if group is not None and _CHAIN.get(self.nodes[left].op) == group:
                left = (left,)
            return ["(", left, f" {_INFIX[node.op]} ", right, ")"]
        if node.op == "neg":
            return ["(-", node.args[0], ")"]
        if node.op == "pown":
            return [node.args[0], f"**{node.attr}"]
        pieces: list[int | str | tuple[int]] = [f"{node.op}("]
        for k, a in enumerate(node.args):
            pieces += [", ", a] if k else [a]
        return pieces + [")"]


_INFIX = {"add": "+", "sub": "-", "mul": "*", "div": "/", "pow": "**"}
#: left-associative operations of equal precedence: (a + b) - c is written a + b - c
_CHAIN = {"add": 1, "sub": 1, "mul": 2, "div": 2}


def _as_constant(value: Any) -> iv.IntervalArray:
    """A model constant as a 0-d interval: an IntervalArray as it is, a number (float,
    int of any size, Fraction, Decimal, numpy scalar) as its tightest enclosure."""
    if isinstance(value, iv.IntervalArray):
        if value.ndim:
            raise TracingError("array-valued constants in a model are not supported; "
                               "pass arrays as inputs")
        return value
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (numbers.Real, Decimal)):
        raise TracingError(f"a model can combine symbols only with real numbers, "
                           f"not {type(value).__name__}")
    text = plain_repr(value)
    shown = text if len(text) < 40 else text[:30] + "..."
    try:
        constant = iv.enclose(value)
    except (TypeError, ValueError):             # NaN, an infinity
        raise TracingError(f"a model constant must be a finite real number, "
                           f"got {shown}") from None
    if np.isinf(constant.lo) or np.isinf(constant.hi):
        raise TracingError(f"a model constant must be finite and within the double range "
                           f"(|x| <= {iv.convert.MAX!r}), got {shown}")
    return constant


class Symbol:
    """A traced value: a node of a graph, with the arithmetic of the model language."""

    __slots__ = ("graph", "id")
    __array_priority__ = 200

    def __init__(self, graph: Graph, node_id: int):
        self.graph = graph
        self.id = node_id

    @property
    def node(self) -> Node:
        return self.graph.nodes[self.id]

    # arithmetic
    def __add__(self, o): return apply("add", self, o)
    def __radd__(self, o): return apply("add", o, self)
    def __sub__(self, o): return apply("sub", self, o)
    def __rsub__(self, o): return apply("sub", o, self)
    def __mul__(self, o): return apply("mul", self, o)
    def __rmul__(self, o): return apply("mul", o, self)
    def __truediv__(self, o): return apply("div", self, o)
    def __rtruediv__(self, o): return apply("div", o, self)
    def __neg__(self): return apply("neg", self)
    def __pos__(self): return self
    def __abs__(self): return apply("abs", self)

    def __pow__(self, exponent):
        """pown for a number that is an integer (2, 2.0, Fraction(4, 2)), pow otherwise
        (an IntervalArray exponent included): the rule of IntervalArray ``**``."""
        if not isinstance(exponent, (Symbol, iv.IntervalArray)):
            n, integral = integers(exponent)
            if np.ndim(integral) == 0 and integral:
                return apply("pown", self, attr=n)
        return apply("pow", self, exponent)

    def __rpow__(self, base):
        return apply("pow", base, self)

    # what a graph cannot hold
    def __bool__(self):
        raise TracingError("a model cannot branch on a symbol (Python `if`, `and`, `or`, "
                           "comparisons or min/max of symbols): the expression must be the "
                           "same for every parameter value")

    def _compare(self, other):
        raise TracingError("comparisons of symbols (<, <=, >, >=, ==, !=) cannot be traced; a "
                           "model is one expression, without branches")

    __lt__ = __le__ = __gt__ = __ge__ = __eq__ = __ne__ = _compare
    __hash__ = object.__hash__

    def __float__(self):
        raise TracingError("a symbol has no float value while tracing: use boundfit's "
                           "functions (boundfit.sin, ...) or numpy's (np.sin), not the math "
                           "module's (math.sin)")

    __int__ = __index__ = __complex__ = __float__

    def __array_ufunc__(self, ufunc, method, *inputs, **kwargs):
        name = _UFUNCS.get(ufunc)
        if name is None:
            raise TracingError(f"numpy.{ufunc.__name__} is not supported in a model; supported: "
                               + ", ".join(sorted(f"np.{u.__name__}" for u in _UFUNCS)))
        if method != "__call__":
            raise TracingError(f"numpy.{ufunc.__name__}.{method} is not supported in a model "
                               f"(only the plain call numpy.{ufunc.__name__}(...))")
        if kwargs:
            raise TracingError(f"numpy.{ufunc.__name__} in a model takes no keyword arguments "
                               f"(got {', '.join(sorted(kwargs))})")
        if name == "power":
            return inputs[0] ** inputs[1]
        return apply(name, *inputs)

    def __array_function__(self, func, types, args, kwargs):
        raise TracingError(f"numpy.{func.__name__} is not supported in a model")

    def __repr__(self):
        return f"Symbol({self.graph.text(self.id)})"


#: numpy ufunc -> the operation it records (np.power: pown or pow, as ``**`` decides)
_UFUNCS = {**ufunc_names(), np.power: "power"}


def apply(op: str, *operands: Any, attr: Any = None) -> Symbol:
    """Record ``op(*operands)`` in the graph of the symbol operands, with the rewrites."""
    graph = next(o.graph for o in operands if isinstance(o, Symbol))
    ids = []
    for o in operands:
        if isinstance(o, Symbol):
            if o.graph is not graph:
                raise TracingError("symbols of two different models cannot be combined")
            ids.append(o.id)
        else:
            ids.append(graph.constant(o))
    return Symbol(graph, _simplified(graph, op, tuple(ids), attr))


def _is_const(graph: Graph, i: int, value: float | None = None) -> bool:
    node = graph.nodes[i]
    if node.op != "const":
        return False
    return value is None or (node.attr.lo == value and node.attr.hi == value)


def _simplified(graph: Graph, op: str, args: tuple[int, ...], attr: Any) -> int:
    if all(_is_const(graph, a) for a in args):
        from .evaluate import interval_op
        values = [graph.nodes[a].attr for a in args]
        folded = interval_op(op, values, attr)
        if not folded.is_empty and np.isfinite(folded.lo) and np.isfinite(folded.hi):
            return graph.constant(folded)
    if op == "mul" and args[0] == args[1]:
        return graph.add(Node("sqr", (args[0],)))
    if op == "pown" and attr == 2:
        return graph.add(Node("sqr", args))
    if op == "pown" and attr == 1:
        return args[0]
    if op in ("add", "sub") and _is_const(graph, args[1], 0.0):
        return args[0]
    if op == "add" and _is_const(graph, args[0], 0.0):
        return args[1]
    if op in ("mul", "div") and _is_const(graph, args[1], 1.0):
        return args[0]
    if op == "mul" and _is_const(graph, args[0], 1.0):
        return args[1]
    return graph.add(Node(op, args, attr))
