"""The operations of the model language, each in one place.

Every operation a model graph can hold is one :class:`Operation` record in :data:`OPERATIONS`:
its point and interval functions, the reverse rule of the contractors, its first and second
derivatives, where it is defined, the numpy ufuncs that mean it, whether it is a function of the
model language (``boundfit.NAME`` and the model text of the command line) and its opcode in the C
tape. The evaluation modes (:mod:`.evaluate`), the Hessian (:mod:`.hessian`), the graph's ufunc
protocol and text (:mod:`.graph`), the public functions (:mod:`.functions`), the HC4 contractor
(:mod:`boundfit.contract.hc4`), the tape compiler (:mod:`boundfit.contract.tape`), the model-text
parser (:mod:`boundfit.io.expression`) and IntervalArray's ufunc table
(:mod:`boundfit.interval.ufuncs`) read their entries from here, so an elementary function is
added with its interval kernel and one record (tests/test_operations.py checks the records
against the C enum of ``contract/tape.h`` and against every consumer).

Derivative rules, with a the (first) argument, b the second, v = f(a[, b]):

* ``slope`` of a unary operation: phi'(a), the factor of d(a); of a binary operation the pair
  (df/da, df/db); ``None`` for a factor that is identically zero.
* ``curvature`` of a unary operation: phi''(a) (given phi'(a) too); of a binary operation the
  triple (d2f/da2, d2f/dadb, d2f/db2); ``None``: the Hessian does not cover the operation.
* ``chain``: the first-order rule on the partials themselves, where the arithmetic has a
  cheaper or tighter form than slope times partial ((da - v db) / b for a quotient); the
  operations without one use ``slope`` through :func:`chain_rule`.

All of them are interval computations in interval mode (the arguments are IntervalArrays).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .. import interval as iv


@dataclass(frozen=True)
class Operation:
    """One operation of the model language (see the module docstring for the rules).

    ``reverse(z, args, attr)`` narrows the arguments of z = f(*args): a tuple of the new
    argument enclosures, every point of the constraint kept. ``domain(args, attr,
    differentiable)`` is where f is proved defined on the whole argument intervals (and,
    with ``differentiable``, differentiable there, so the mean value theorem applies through
    it); ``None``: defined and differentiable everywhere. ``exponent``: the operation carries
    an integer (pown's n) in its node's attr. ``opcode``: its code in the C tape
    (``contract/tape.h``), None where the tape does not run it (the numpy path then does).
    ``public``: a function of the model language, ``boundfit.NAME`` and the command line's
    model text; ``arg_names``: its arguments' names there (default x, y). ``partner``:
    an operation whose value at the same argument gives the slope, ``partner_slope(value)``
    (sin's slope is cos a, cos's is -sin a): where the graph holds both, the derivative
    rules take it from there instead of computing it again (as the C tape does).
    """

    name: str
    arity: int
    point: Callable[..., Any]
    interval: Callable[..., Any]
    reverse: Callable[..., tuple]
    slope: Callable[..., Any] | None = None
    curvature: Callable[..., Any] | None = None
    chain: Callable[..., tuple] | None = None
    domain: Callable[..., Any] | None = None
    ufuncs: tuple = ()
    exponent: bool = False
    opcode: int | None = None
    public: bool = False
    arg_names: tuple[str, ...] = ()
    partner: str | None = None
    partner_slope: Callable[[Any], Any] | None = None

    @property
    def arguments(self) -> tuple[str, ...]:
        """The arguments' names, as the public function's signature shows them."""
        return self.arg_names or ("x", "y")[:self.arity]

    def apply_point(self, values, attr: Any = None):
        """The plain numpy value (not rigorous)."""
        return self.point(*values, attr) if self.exponent else self.point(*values)

    def apply_interval(self, values, attr: Any = None):
        """The rigorous enclosure."""
        return self.interval(*values, attr) if self.exponent else self.interval(*values)


# --- the partial-derivative helpers shared by the rules -----------------------------------

def scale(d, factor):
    """d * factor, with None the zero partial."""
    return None if d is None else d * factor


def plus(a, b):
    """a + b of partials (None: zero)."""
    if a is None:
        return b
    if b is None:
        return a
    return a + b


def minus(a, b):
    """a - b of partials (None: zero)."""
    if b is None:
        return a
    return -b if a is None else a - b


def chain_rule(op: Operation, args: list, v, partials: list, attr: Any = None,
               slope: Any = None) -> tuple:
    """The partials of v = op(*args) from those of its arguments (tuples, one entry per
    parameter): ``op.chain`` where it has one, else slope times partial (summed over the
    arguments, first argument first). ``slope``: a unary operation's slope, where already
    known (:func:`partner_slope`)."""
    if op.chain is not None:
        return op.chain(*args, v, *partials, attr)
    if op.arity == 1:
        factor = op.slope(args[0], v, attr) if slope is None else slope
        return tuple(None if factor is None else scale(x, factor) for x in partials[0])
    fa, fb = op.slope(*args, v)
    return tuple(plus(scale(x, fa), scale(y, fb)) for x, y in zip(*partials))


def partner_nodes(nodes: list) -> dict[int, int]:
    """Node index -> the index of its partner node (the same argument, the operation its
    record names as ``partner``: cos(a) for sin(a)), for the nodes that have one."""
    at = {(node.op, node.args): i for i, node in enumerate(nodes)}
    found = {}
    for i, node in enumerate(nodes):
        record = OPERATIONS.get(node.op)
        if record is not None and record.partner is not None:
            k = at.get((record.partner, node.args))
            if k is not None:
                found[i] = k
    return found


def partner_slope(op: Operation, i: int, values: list, partners: dict[int, int]):
    """The slope of node i from its partner's value (:func:`partner_nodes`), or None where
    it has no partner (the record's slope then applies)."""
    k = partners.get(i)
    return None if k is None or op.partner_slope is None else op.partner_slope(values[k])


# --- the rules of each operation -------------------------------------------------------------

def sign(x):
    """The sign of x as an interval (the derivative of abs away from 0): [-1, 1] over 0."""
    if isinstance(x, iv.IntervalArray):
        empty = x.is_empty
        lo = np.where(x.lo > 0, 1.0, np.where(x.lo == 0, 0.0, -1.0))
        hi = np.where(x.hi < 0, -1.0, np.where(x.hi == 0, 0.0, 1.0))
        return iv.IntervalArray._make(np.where(empty, np.inf, lo), np.where(empty, -np.inf, hi))
    return np.sign(x)


def _excludes_zero(x) -> Any:
    return (x.lo > 0) | (x.hi < 0)


def _sqrt_domain(args, attr, differentiable):
    return args[0].lo > 0 if differentiable else args[0].lo >= 0


def _positive_domain(args, attr, differentiable):
    return args[0].lo > 0


def _tan_domain(args, attr, differentiable):
    t = iv.tan(args[0])
    return np.isfinite(t.lo) & np.isfinite(t.hi)


def _unary_rev(rev):
    return lambda z, args, attr: (rev(z, args[0]),)


def _add_rev(z, args, attr):
    x, y = args
    return iv.intersect(x, z - y), iv.intersect(y, z - x)


def _sub_rev(z, args, attr):
    x, y = args
    return iv.intersect(x, z + y), iv.intersect(y, x - z)


def _mul_rev(z, args, attr):
    x, y = args
    x = iv.mul_rev(y, z, x)
    return x, iv.mul_rev(x, z, y)


def _div_rev(z, args, attr):
    x, y = args
    x = iv.intersect(x, z * y)
    return x, iv.mul_rev(z, x, y)


def _pow_rev(z, args, attr):
    x, y = args
    x = iv.pow_rev1(y, z, x)
    return x, iv.pow_rev2(x, z, y)


def _add_chain(a, b, v, da, db, attr):
    return tuple(plus(x, y) for x, y in zip(da, db))


def _sub_chain(a, b, v, da, db, attr):
    return tuple(minus(x, y) for x, y in zip(da, db))


def _div_chain(a, b, v, da, db, attr):          # (da - v db) / b
    return tuple(None if (x is None and y is None) else minus(x, scale(y, v)) / b
                 for x, y in zip(da, db))


def _either(point: Callable, interval: Callable) -> Callable:
    """f in interval arithmetic on an IntervalArray, the numpy function on floats (the
    derivative rules serve both modes)."""
    return lambda a, *rest: (interval if isinstance(a, iv.IntervalArray) else point)(a, *rest)


_square = _either(np.square, iv.sqr)
_sin = _either(np.sin, iv.sin)
_cos = _either(np.cos, iv.cos)
_log = _either(np.log, iv.log)
_pown = _either(lambda x, n: np.power(x, float(n)), iv.pown)


def _pown_slope(a, v, n):
    return None if n == 0 else n * _pown(a, n - 1)


def _pown_curvature(a, v, d1, n):
    return None if n in (0, 1) else (n * (n - 1)) * _pown(a, n - 2)


_sinh = _either(np.sinh, iv.sinh)
_cosh = _either(np.cosh, iv.cosh)


def _atan2_slope(y, x, v):
    """(d/dy, d/dx) atan2(y, x) = (x / s, -(y / s)), s = x^2 + y^2 (tape_eval.h: the same
    operations in the same order)."""
    s = _square(x) + _square(y)
    return x / s, -(y / s)


def _atan2_curvature(y, x, v):
    """(d2/dy2, d2/dydx, d2/dx2) atan2(y, x) = (-2xy, y^2 - x^2, 2xy) / s^2."""
    s2 = _square(_square(x) + _square(y))
    xy = 2 * (x * y)
    return -xy / s2, (_square(y) - _square(x)) / s2, xy / s2


def _atan2_domain(args, attr, differentiable):
    """Away from the origin and from the branch cut (the negative x axis), where atan2 is
    continuous and differentiable (also "defined", conservatively: callers rely on
    continuity)."""
    y, x = args
    return (x.lo > 0) | (y.lo > 0) | (y.hi < 0)


def _sqrt_slope(a, v, attr):
    return 1 / (2 * v)


def _tan_slope(a, v, attr):
    return 1 + _square(v)


def _atan_slope(a, v, attr):
    return 1 / (1 + _square(a))


OPERATIONS: dict[str, Operation] = {op.name: op for op in [
    Operation("add", 2, np.add, iv.add, _add_rev, chain=_add_chain, ufuncs=(np.add,), opcode=2),
    Operation("sub", 2, np.subtract, iv.sub, _sub_rev, chain=_sub_chain,
              ufuncs=(np.subtract,), opcode=3),
    Operation("mul", 2, np.multiply, iv.mul, _mul_rev, slope=lambda a, b, v: (b, a),
              ufuncs=(np.multiply,), opcode=4),
    Operation("div", 2, np.true_divide, iv.div, _div_rev, chain=_div_chain,
              domain=lambda args, attr, d: _excludes_zero(args[1]), ufuncs=(np.true_divide,),
              opcode=5),
    Operation("pow", 2, np.power, iv.pow, _pow_rev,
              slope=lambda a, b, v: (b * a ** (b - 1), _log(a) * v),
              domain=_positive_domain),
    Operation("neg", 1, np.negative, iv.neg, lambda z, args, attr: (iv.intersect(args[0], -z),),
              chain=lambda a, v, da, attr: tuple(None if x is None else -x for x in da),
              ufuncs=(np.negative,), opcode=6),
    Operation("sqr", 1, np.square, iv.sqr, _unary_rev(iv.sqr_rev),
              slope=lambda a, v, attr: 2 * a, curvature=lambda a, v, d1, attr: iv.interval(2.0),
              ufuncs=(np.square,), opcode=7, public=True),
    Operation("sqrt", 1, np.sqrt, iv.sqrt, _unary_rev(iv.sqrt_rev), slope=_sqrt_slope,
              curvature=lambda a, v, d1, attr: -d1 / (2 * a),   # -1/(4 a^(3/2))
              domain=_sqrt_domain, ufuncs=(np.sqrt,), opcode=8, public=True),
    Operation("exp", 1, np.exp, iv.exp, _unary_rev(iv.exp_rev), slope=lambda a, v, attr: v,
              curvature=lambda a, v, d1, attr: v, ufuncs=(np.exp,), opcode=11, public=True),
    Operation("log", 1, np.log, iv.log, _unary_rev(iv.log_rev), slope=lambda a, v, attr: 1 / a,
              curvature=lambda a, v, d1, attr: -1 / _square(a), domain=_positive_domain,
              ufuncs=(np.log,), opcode=12, public=True),
    Operation("sin", 1, np.sin, iv.sin, _unary_rev(iv.sin_rev),
              slope=lambda a, v, attr: _cos(a), curvature=lambda a, v, d1, attr: -v,
              ufuncs=(np.sin,), opcode=9, public=True, partner="cos",
              partner_slope=lambda c: c),
    Operation("cos", 1, np.cos, iv.cos, _unary_rev(iv.cos_rev),
              slope=lambda a, v, attr: -_sin(a), curvature=lambda a, v, d1, attr: -v,
              ufuncs=(np.cos,), opcode=10, public=True, partner="sin",
              partner_slope=lambda s: -s),
    Operation("tan", 1, np.tan, iv.tan, _unary_rev(iv.tan_rev), slope=_tan_slope,
              curvature=lambda a, v, d1, attr: 2 * v * d1, domain=_tan_domain,
              ufuncs=(np.tan,), public=True),
    Operation("atan", 1, np.arctan, iv.atan, _unary_rev(iv.atan_rev), slope=_atan_slope,
              curvature=lambda a, v, d1, attr: -2 * a * _square(d1), ufuncs=(np.arctan,),
              public=True),
    Operation("sinh", 1, np.sinh, iv.sinh, _unary_rev(iv.sinh_rev),
              slope=lambda a, v, attr: _cosh(a), curvature=lambda a, v, d1, attr: v,
              ufuncs=(np.sinh,), public=True),
    Operation("cosh", 1, np.cosh, iv.cosh, _unary_rev(iv.cosh_rev),
              slope=lambda a, v, attr: _sinh(a), curvature=lambda a, v, d1, attr: v,
              ufuncs=(np.cosh,), public=True),
    Operation("tanh", 1, np.tanh, iv.tanh, _unary_rev(iv.tanh_rev),
              slope=lambda a, v, attr: 1 - _square(v),
              curvature=lambda a, v, d1, attr: -2 * v * d1, ufuncs=(np.tanh,), public=True),
    Operation("atan2", 2, np.arctan2, iv.atan2,
              lambda z, args, attr: iv.atan2_rev(z, *args), slope=_atan2_slope,
              curvature=_atan2_curvature, domain=_atan2_domain, ufuncs=(np.arctan2,),
              opcode=14, public=True, arg_names=("y", "x")),
    Operation("abs", 1, np.abs, iv.abs, _unary_rev(iv.abs_rev),
              slope=lambda a, v, attr: sign(a), curvature=lambda a, v, d1, attr: None,
              domain=lambda args, attr, d: _excludes_zero(args[0]) if d else True,
              ufuncs=(np.absolute, np.fabs), opcode=13),
    Operation("pown", 1, _pown, iv.pown,
              lambda z, args, n: (iv.pown_rev(z, args[0], n),), slope=_pown_slope,
              curvature=_pown_curvature,
              domain=lambda args, n, d: _excludes_zero(args[0]) if n < 0 else True,
              exponent=True),
]}


def public_functions() -> list[Operation]:
    """The functions of the model language, in the registry's order."""
    return [op for op in OPERATIONS.values() if op.public]


def ufunc_names() -> dict[Any, str]:
    """numpy ufunc -> operation name, for tracing models written with numpy."""
    return {u: op.name for op in OPERATIONS.values() for u in op.ufuncs}


def opcodes() -> dict[str, int]:
    """Operation name -> opcode of the C tape, for the operations it runs."""
    return {op.name: op.opcode for op in OPERATIONS.values() if op.opcode is not None}
