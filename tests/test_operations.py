"""The operation registry (boundfit.expr.operations): it agrees with the C tape's enum and with
every consumer, and every record's rules hold, checked generically so that a new record is
tested by adding it.

The rule checks need no oracle beyond the interval functions themselves (whose own tests
compare them with mpmath and ITF1788): over a small box X around x0,

* the interval function contains the point function at sampled points;
* the slope over X meets the difference quotient (f(x1) - f(x0)) / (x1 - x0), enclosed in
  interval arithmetic, for x0, x1 in X (the mean value theorem: it equals f'(xi), xi in X);
* the curvature over X meets the second difference (f(x + h) - 2 f(x) + f(x - h)) / h^2
  (it equals f''(xi) for some xi in [x - h, x + h]);
* the reverse rule keeps every sampled point x of X with f(x) in Z.
"""

import re
from pathlib import Path

import numpy as np
import pytest

import boundfit
from boundfit import interval as iv
from boundfit.contract import tape
from boundfit.expr import functions, graph
from boundfit.expr.operations import OPERATIONS, chain_rule, opcodes, public_functions
from boundfit.interval.ufuncs import _table
from boundfit.io.expression import FUNCTIONS

TAPE_H = Path(__file__).resolve().parents[1] / "src" / "boundfit" / "contract" / "tape.h"
#: where each operation's rules are sampled (default: [-2, 2] per argument)
SAMPLE_RANGE = {"sqrt": [(0.1, 3.0)], "log": [(0.1, 3.0)], "pow": [(0.2, 3.0), (-2.0, 2.0)],
                "tan": [(-1.3, 1.3)], "atan2": [(-2.0, 2.0), (0.2, 2.0)],
                "cosh": [(-3.0, 3.0)], "sinh": [(-3.0, 3.0)]}
EXPONENTS = {"pown": [-3, -1, 0, 1, 2, 3, 5]}
RNG = np.random.default_rng(20261218)


def c_enum() -> list[str]:
    text = TAPE_H.read_text()
    body = re.search(r"enum\s*\{([^}]*)\}", text).group(1)
    return [name.strip() for name in body.split(",") if name.strip()]


def test_opcodes_agree_with_the_c_enum():
    names = c_enum()
    assert names[:2] == ["OP_PARAM", "OP_DATA"]
    from_c = {name[3:].lower(): code for code, name in enumerate(names) if code >= 2}
    assert opcodes() == from_c
    assert tape._OPCODES == from_c


def test_the_tapes_total_operations_are_the_records_defined_everywhere():
    """tape_eval.h's OP_TOTAL (the backward sweep skips such a node where nothing narrowed
    it) names exactly the operations with an opcode whose record is defined on all of the
    real line (no domain, or one that only asks differentiability)."""
    body = re.search(r"OP_TOTAL\[N_OPS\]\s*=\s*\{([^}]*)\}",
                     (TAPE_H.parent / "tape_eval.h").read_text()).group(1)
    from_c = set(re.findall(r"\[OP_([A-Z0-9]+)\]\s*=\s*1", body))
    line = iv.interval(-np.inf, np.inf)
    total = {op.name.upper() for op in OPERATIONS.values() if op.opcode is not None
             and (op.domain is None or np.all(op.domain((line,) * op.arity, None, False)))}
    assert from_c == total


def test_every_consumer_reads_the_registry():
    ufuncs = graph._UFUNCS
    table = _table()
    for op in OPERATIONS.values():
        for u in op.ufuncs:
            assert ufuncs[u] == op.name
            if not op.exponent:
                assert table[u] is op.interval
    for op in public_functions():
        assert FUNCTIONS[op.name][1] == op.arity
        assert getattr(boundfit, op.name) is getattr(functions, op.name)
        assert op.name in boundfit.__all__ and op.name in boundfit.expr.__all__


def cases(op):
    ranges = SAMPLE_RANGE.get(op.name, [(-2.0, 2.0)] * op.arity)
    for attr in EXPONENTS.get(op.name, [None]):
        for _ in range(40):
            centre = [RNG.uniform(lo, hi) for lo, hi in ranges]
            radius = [10.0 ** RNG.uniform(-6, -1) for _ in ranges]
            yield attr, centre, radius


def boxes(centre, radius):
    return [iv.interval(c - r, c + r) for c, r in zip(centre, radius)]


def inside(value, box) -> bool:
    return bool(box.lo <= value <= box.hi)


@pytest.mark.parametrize("name", OPERATIONS)
def test_interval_function_contains_the_point_function(name):
    op = OPERATIONS[name]
    for attr, centre, radius in cases(op):
        X = boxes(centre, radius)
        F = op.apply_interval(X, attr)
        for t in np.linspace(-1, 1, 5):
            x = [c + t * r for c, r in zip(centre, radius)]
            with np.errstate(all="ignore"):
                value = float(op.apply_point(x, attr))
            if np.isfinite(value):
                assert inside(value, F), (name, attr, x, value, F)


def point_values(op, x, attr):
    """f at the points x (exact doubles) in interval arithmetic."""
    return op.apply_interval([iv.interval(v) for v in x], attr)


@pytest.mark.parametrize("name", [n for n, op in OPERATIONS.items() if op.arity == 1])
def test_unary_slope_and_curvature_meet_the_difference_quotients(name):
    op = OPERATIONS[name]
    for attr, centre, radius in cases(op):
        X = boxes(centre, radius)[0]
        V = op.apply_interval([X], attr)
        partial = chain_rule(op, [X], V, [(iv.interval(1.0),)], attr)[0]
        x0, x1 = centre[0] - radius[0] / 2, centre[0] + radius[0] / 3
        q = (point_values(op, [x1], attr) - point_values(op, [x0], attr)) / iv.interval(x1 - x0)
        d1 = iv.interval(0.0) if partial is None else partial
        assert not iv.intersect(d1, q).is_empty, (name, attr, centre, radius, d1, q)
        if op.curvature is None:
            continue
        slope = op.slope(X, V, attr)
        d2 = op.curvature(X, V, slope, attr)
        d2 = iv.interval(0.0) if d2 is None else d2
        h = radius[0] / 2
        second = (point_values(op, [centre[0] + h], attr) - 2 * point_values(op, [centre[0]], attr)
                  + point_values(op, [centre[0] - h], attr)) / iv.sqr(iv.interval(h))
        assert not iv.intersect(d2, second).is_empty, (name, attr, centre, radius, d2, second)


@pytest.mark.parametrize("name", [n for n, op in OPERATIONS.items() if op.arity == 2])
def test_binary_slopes_and_curvatures_meet_the_difference_quotients(name):
    op = OPERATIONS[name]
    for attr, centre, radius in cases(op):
        X = boxes(centre, radius)
        V = op.apply_interval(X, attr)
        if op.slope is None:
            continue
        slopes = op.slope(*X, V)
        for k in range(2):
            x0, x1 = list(centre), list(centre)
            x0[k] -= radius[k] / 2
            x1[k] += radius[k] / 3
            q = ((point_values(op, x1, attr) - point_values(op, x0, attr))
                 / iv.interval(x1[k] - x0[k]))
            assert not iv.intersect(slopes[k], q).is_empty, (name, k, centre, radius)
        if op.curvature is None:
            continue
        faa, fab, fbb = op.curvature(*X, V)
        for k, d2 in ((0, faa), (1, fbb)):
            h = radius[k] / 2
            up, mid, down = list(centre), list(centre), list(centre)
            up[k] += h
            down[k] -= h
            second = (point_values(op, up, attr) - 2 * point_values(op, mid, attr)
                      + point_values(op, down, attr)) / iv.sqr(iv.interval(h))
            assert not iv.intersect(d2, second).is_empty, (name, k, centre, radius)
        ha, hb = radius[0] / 2, radius[1] / 2           # the mixed difference
        corners = [[centre[0] + sa * ha, centre[1] + sb * hb] for sa in (1, -1) for sb in (1, -1)]
        f = [point_values(op, c, attr) for c in corners]
        mixed = (f[0] - f[1] - f[2] + f[3]) / (iv.interval(2 * ha) * iv.interval(2 * hb))
        assert not iv.intersect(fab, mixed).is_empty, (name, centre, radius)


@pytest.mark.parametrize("name", OPERATIONS)
def test_reverse_rule_keeps_every_sampled_solution(name):
    op = OPERATIONS[name]
    for attr, centre, radius in cases(op):
        X = boxes(centre, radius)
        F = op.apply_interval(X, attr)
        if F.is_empty:
            continue
        Z = iv.interval(F.lo, F.lo + (F.hi - F.lo) / 2)      # the lower half of the image
        narrowed = op.reverse(Z, tuple(X), attr)
        grid = np.linspace(-1, 1, 7)
        for t in np.array(np.meshgrid(*[grid] * op.arity)).reshape(op.arity, -1).T:
            x = [c + s * r for c, s, r in zip(centre, t, radius)]
            value = point_values(op, x, attr)
            if value.is_empty or value.lo > Z.hi or value.hi < Z.lo:
                continue                                     # provably not a solution
            if value.lo >= Z.lo and value.hi <= Z.hi:        # provably a solution
                for v, N in zip(x, narrowed):
                    assert inside(v, N), (name, attr, x, Z, narrowed)
