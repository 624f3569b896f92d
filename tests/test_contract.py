"""HC4 contraction (boundfit.contract) against the truth, for several traced models.

1. Rigour: a contraction never removes a feasible point. Data are made from a true
   parameter p* (and true inputs) evaluated in high precision (mpmath, 200 bits), with
   noise |e_k| <= E; the target bounds [y_k - E, y_k + E] are rounded outward from the
   exact values, so p* is *exactly* feasible, also on the boundary (e_k = +-E, or E = 0).
   Random boxes contain p* (tight, huge, point boxes, p* on a face). After contraction p*
   must still be in every box (exact float comparison), the true inputs in the narrowed
   interval inputs, and random points of the original box that satisfy all constraints
   with a margin must stay as well.
2. Emptiness: where a 2-parameter box is proved infeasible, a 200 x 200 grid of it holds no
   point that satisfies the constraints even with a small margin the other way.
3. The slider crank from [0, 10] x [0, 20] contracts to a small box around (2, 6), and the
   fixpoint iteration never widens.
4. hc4_revise where the sqrt argument is negative everywhere proves infeasibility.
"""

from __future__ import annotations

import inspect
import math
from dataclasses import dataclass
from types import SimpleNamespace
from typing import Callable

import mpmath
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from mpmath import mpf

import boundfit as bf
from boundfit import cos, interval as iv, model, sin, sqrt
from boundfit.contract import contract, hc4_revise, intersect_over
from strategies import examples

INF = math.inf
MP_BITS = 200
SLACK = mpf(2) ** -150          # relative; far above mpmath's error at 200 bits


# --- the models, written once for boundfit (tracing) and once for mpmath -------------------

class DomainError(ArithmeticError):
    """The exact function is undefined at this point."""


def _mp_sqrt(x):
    if x < 0:
        raise DomainError("sqrt")
    return mpmath.sqrt(x)


def _mp_log(x):
    if x <= 0:
        raise DomainError("log")
    return mpmath.log(x)


def _mp_pown(x, n):
    if n < 0 and x == 0:
        raise DomainError("pown")
    return x ** n


def _mp_pow(a, b):
    # IEEE 1788 pow: x > 0, or x = 0 with y > 0 (0**y = 0)
    if a < 0 or (a == 0 and b <= 0):
        raise DomainError("pow")
    return mpf(0) if a == 0 else mpmath.power(a, b)


BF = SimpleNamespace(sqrt=bf.sqrt, exp=bf.exp, log=bf.log, sin=bf.sin, cos=bf.cos, tan=bf.tan,
                     atan=bf.atan, sqr=bf.sqr, pown=bf.pown, pow=lambda a, b: a ** b)
MP = SimpleNamespace(sqrt=_mp_sqrt, exp=mpmath.exp, log=_mp_log, sin=mpmath.sin, cos=mpmath.cos,
                     tan=mpmath.tan, atan=mpmath.atan, sqr=lambda x: x * x, pown=_mp_pown,
                     pow=_mp_pow)


def slider_body(ns, theta, L1, L2):
    return L1 * ns.cos(theta) + ns.sqrt(L2**2 - (L1 * ns.sin(theta))**2)


def every_body(ns, t, a, b):
    """+, -, *, /, neg, sqr, sqrt, exp, log, sin, cos, tan, atan, abs, pown (3, 4, -2, -3),
    pow with a parameter base and with a parameter exponent."""
    return (a * t - b / (1 + ns.sqr(t)) + t / (a + 1)
            + ns.sqrt(a + t) * ns.exp(-b * t / 4) + ns.log(a + b * t)
            + ns.sin(a * t) * ns.cos(b + t) + ns.tan(0.25 * a * t) + ns.atan(b - t)
            + abs(a - t) + ns.pown(a - t, 3) + ns.pown(b - 1, 4)
            + ns.pown(b + t, -2) + ns.pown(a - 3, -3)
            + ns.pow(a, 0.5 * t) + ns.pow(t, b))


def repeated_body(ns, t, a, b):
    """a and b occur many times (the leaves are shared nodes of the graph), also as both
    arguments of one operation (a + a, a / a, a ** a, b - b)."""
    return (a * ns.exp(-b * t) + a * b * t + ns.sin(a * t) / (1 + b * b) + a * a
            - ns.sqrt(a * b + t) + (a + a) * t + (a / a) * b + ns.pow(a, a) - (b - b) * t)


def arm_body(ns, theta, L1, L2):
    """Vector model; the third output does not depend on the input."""
    return (L1 * ns.cos(theta) + L2 * ns.cos(2 * theta),
            L1 * ns.sin(theta) - L2 * ns.sin(2 * theta),
            L1 * L2)


def powers_body(ns, t, a, b):
    """Other exponents: pown 5, 0, -1, -7 and 402 (the exp/log root fallback beyond 400),
    pow with constant exponents, a constant base, and a division by a parameter expression."""
    return (ns.pown(a - t, 5) + ns.pown(b, 0) + ns.pown(a * t - b, -1) + ns.pown(b + t, -7)
            + 1e-3 * ns.pown(a, 402) + ns.pow(a + t, 0.5) + ns.pow(b + t, -1.5)
            + ns.pow(2.0, b * t) + b / (a - t))


def bare_body(ns, theta, L1, L2):
    """Vector model whose second output is a parameter itself."""
    return (L1 * ns.cos(theta) + L2 * theta, L2)


def _traced(name: str, inputs, params, body):
    def func(**kw):
        return body(BF, **kw)
    func.__signature__ = inspect.Signature(
        [inspect.Parameter(n, inspect.Parameter.POSITIONAL_OR_KEYWORD) for n in (*inputs, *params)])
    func.__name__ = name
    return model(inputs=list(inputs), params=list(params))(func)


@dataclass
class Spec:
    name: str
    input: str
    params: tuple
    body: Callable
    draw_p: Callable          # u in [0, 1]^2 -> p*
    t_range: tuple            # true inputs drawn from here
    domain: tuple             # (lo, hi) of the "huge" box
    n_out: int = 1

    def __post_init__(self):
        self.model = _traced(self.name, (self.input,), self.params, self.body)

    def point(self, t, P):
        """Float values, a list (one per output) of (M, N) arrays; nan outside the domain."""
        P = np.asarray(P, float)
        kw = {self.input: np.asarray(t, float)[None, :]}
        kw.update({n: P[:, j:j + 1] for j, n in enumerate(self.params)})
        with np.errstate(all="ignore"):
            out = self.model(**kw)
        out = out if isinstance(out, tuple) else (out,)
        shape = (P.shape[0], len(t))
        return [np.broadcast_to(np.asarray(o, float), shape) for o in out]

    def exact(self, t: float, p) -> list:
        """Exact (200-bit) outputs at one measurement; DomainError outside the domain."""
        with mpmath.workprec(MP_BITS):
            out = self.body(MP, mpf(t), *(mpf(float(v)) for v in p))
        return list(out) if isinstance(out, tuple) else [out]


SLIDER = Spec("x_c", "theta", ("L1", "L2"), slider_body,
              lambda u: (0.5 + 2.5 * u[0], 0.5 + 2.5 * u[0] + 0.5 + 4.5 * u[1]),
              (-20.0, 20.0), ((0.0, 0.0), (10.0, 20.0)))
EVERY = Spec("every", "t", ("a", "b"), every_body,
             lambda u: (0.5 + 2.0 * u[0], 0.5 + 2.0 * u[1]),
             (0.1, 2.0), ((0.0, 0.0), (10.0, 20.0)))
REPEATED = Spec("repeated", "t", ("a", "b"), repeated_body,
                lambda u: (0.5 + 2.5 * u[0], 0.1 + 1.9 * u[1]),
                (0.0, 3.0), ((0.0, 0.0), (10.0, 20.0)))
ARM = Spec("arm", "theta", ("L1", "L2"), arm_body,
           lambda u: (1.0 + 2.0 * u[0], 0.5 + 1.5 * u[1]),
           (-10.0, 10.0), ((0.0, 0.0), (10.0, 20.0)), n_out=3)
POWERS = Spec("powers", "t", ("a", "b"), powers_body,
              lambda u: (0.95 + 0.1 * u[0], 0.2 + 1.8 * u[1]),
              (1.5, 3.0), ((0.0, 0.0), (10.0, 20.0)))
BARE = Spec("bare", "theta", ("L1", "L2"), bare_body,
            lambda u: (0.5 + 2.0 * u[0], -1.0 + 2.0 * u[1]),
            (-3.0, 3.0), ((0.0, -5.0), (10.0, 5.0)), n_out=2)
SPECS = [SLIDER, EVERY, REPEATED, ARM, POWERS, BARE]
SPEC_IDS = [s.name for s in SPECS]


def test_models_traced_as_intended():
    ops = {n.op for n in EVERY.model.graph.nodes}
    for op in ("add", "sub", "mul", "div", "neg", "sqr", "sqrt", "exp", "log", "sin", "cos",
               "tan", "atan", "abs", "pown", "pow"):
        assert op in ops, op
    assert {n.attr for n in EVERY.model.graph.nodes if n.op == "pown"} == {3, 4, -2, -3}
    pow_args = [tuple(EVERY.model.graph.nodes[a].op for a in n.args)
                for n in EVERY.model.graph.nodes if n.op == "pow"]
    assert ("param", "mul") in pow_args and ("input", "param") in pow_args
    assert {n.attr for n in POWERS.model.graph.nodes if n.op == "pown"} == {5, 0, -1, -7, 402}
    assert sum(n.op == "pow" for n in POWERS.model.graph.nodes) == 3
    assert ARM.model.is_vector and ARM.model.n_outputs == 3
    assert BARE.model.graph.nodes[BARE.model.graph.outputs[1]].op == "param"
    uses = REPEATED.model.graph.uses()
    a = next(i for i, n in enumerate(REPEATED.model.graph.nodes) if n.attr == "a")
    assert uses[a] >= 4
    # the float and the exact versions agree
    for spec in SPECS:
        p = spec.draw_p((0.3, 0.6))
        t = np.array([0.5 * (spec.t_range[0] + spec.t_range[1]) + 0.123])
        f = [o[0, 0] for o in spec.point(t, [p])]
        e = spec.exact(t[0], p)
        assert np.allclose(f, [float(v) for v in e], rtol=1e-12, atol=1e-12)


# --- data ------------------------------------------------------------------------------

def _down(x) -> float:
    x = x - abs(x) * SLACK
    f = float(x)
    while mpf(f) > x:
        f = math.nextafter(f, -INF)
    return f


def _up(x) -> float:
    x = x + abs(x) * SLACK
    f = float(x)
    while mpf(f) < x:
        f = math.nextafter(f, INF)
    return f


@dataclass
class Data:
    t: np.ndarray             # true inputs (N,)
    y_lo: list                # one (N,) array per output
    y_hi: list
    p: np.ndarray             # p*

    def targets(self, spec):
        if spec.n_out == 1:
            return self.y_lo[0], self.y_hi[0]
        return self.y_lo, self.y_hi


def make_data(spec: Spec, p, t, E: float, noise: float, rng) -> Data:
    """Bounds exactly containing f(t_k, p*) + e_k +- E, |e_k| <= noise * E, some e_k at the
    extremes (p* then lies on the boundary of the feasible set)."""
    N = len(t)
    lo = [np.empty(N) for _ in range(spec.n_out)]
    hi = [np.empty(N) for _ in range(spec.n_out)]
    for k in range(N):
        values = spec.exact(t[k], p)
        for j, v in enumerate(values):
            u = rng.choice([-1.0, 1.0]) if rng.random() < 0.3 else rng.uniform(-1, 1)
            e = float(noise * E * u)
            with mpmath.workprec(MP_BITS):
                lo[j][k] = _down(v + mpf(e) - mpf(E))
                hi[j][k] = _up(v + mpf(e) + mpf(E))
    return Data(np.asarray(t, float), lo, hi, np.asarray(p, float))


def interval_inputs(t, delta: float, rng) -> iv.IntervalArray:
    """[t - d1, t + d2] around the true inputs, d in [0, delta], sometimes 0 (t on an end)."""
    d1 = rng.uniform(0, delta, len(t)) * (rng.random(len(t)) > 0.2)
    d2 = rng.uniform(0, delta, len(t)) * (rng.random(len(t)) > 0.2)
    lo, hi = t - d1, t + d2
    assert (lo <= t).all() and (t <= hi).all()
    return iv.IntervalArray(lo, hi)


def boxes_around(p, domain, rng, count: int) -> np.ndarray:
    """(count, n, 2) boxes that all contain p: tight, huge, degenerate, p on a face."""
    p = np.asarray(p, float)
    n = len(p)
    dlo, dhi = np.asarray(domain[0], float), np.asarray(domain[1], float)
    out = []
    kinds = ["domain", "sub_domain", "tight", "point", "face", "face_tight", "mixed", "signed",
             "next", "unbounded"]
    for i in range(count):
        kind = kinds[i % len(kinds)]
        if kind == "domain":
            lo, hi = np.minimum(dlo, p), np.maximum(dhi, p)
        elif kind == "sub_domain":
            lo = rng.uniform(np.minimum(dlo, p), p)
            hi = rng.uniform(p, np.maximum(dhi, p))
        elif kind == "tight":
            w = 10.0 ** rng.uniform(-9, -1, n) * (1 + np.abs(p))
            lo, hi = p - w * rng.random(n), p + w * rng.random(n)
        elif kind == "point":
            lo, hi = p.copy(), p.copy()
        elif kind in ("face", "face_tight"):
            scale = 10.0 if kind == "face" else 10.0 ** rng.uniform(-8, -2)
            w = scale * rng.random(n)
            lower = rng.random(n) < 0.5
            lo = np.where(lower, p, p - w)
            hi = np.where(lower, p + w, p)
        elif kind == "mixed":          # some coordinates degenerate, others wide
            fixed = rng.random(n) < 0.5
            lo = np.where(fixed, p, np.minimum(dlo, p))
            hi = np.where(fixed, p, np.maximum(dhi, p))
        elif kind == "signed":         # reaching negative values (outside the model's domain)
            lo, hi = p - rng.uniform(0, 20, n), p + rng.uniform(0, 20, n)
        elif kind == "next":           # ends one ulp away
            lo, hi = np.nextafter(p, -INF), np.nextafter(p, INF)
        else:                          # half-lines and the entire line
            lo = np.where(rng.random(n) < 0.5, -INF, np.minimum(dlo, p))
            hi = np.where(rng.random(n) < 0.7, INF, p + rng.uniform(0, 5, n))
        lo, hi = np.minimum(lo, p), np.maximum(hi, p)
        out.append(np.stack([lo, hi], axis=1))
    return np.array(out)


def to_boxes(arr) -> iv.IntervalArray:
    arr = np.asarray(arr, float)
    return iv.IntervalArray(arr[..., 0], arr[..., 1])


# --- checks -------------------------------------------------------------------------------

def satisfied(spec, data: Data, P, margin: float) -> np.ndarray:
    """Which points P (M, n) satisfy every constraint with t exact: f >= y_lo + m and
    f <= y_hi - m, with m = margin (1 + |f|) (negative margin: relaxed constraints)."""
    ok = np.ones(len(P), dtype=bool)
    for f, lo, hi in zip(spec.point(data.t, P), data.y_lo, data.y_hi):
        with np.errstate(all="ignore"):
            m = margin * (1 + np.abs(f))
            # nan (outside the domain) and overflow (the real value is huge): not satisfied
            ok &= np.all(np.isfinite(f) & (f >= lo + m) & (f <= hi - m), axis=1)
    return ok


def exact_feasible(spec, data: Data, p) -> bool:
    """Does p satisfy every constraint exactly (200-bit evaluation, t exact)?"""
    try:
        for k, t in enumerate(data.t):
            for v, lo, hi in zip(spec.exact(t, p), data.y_lo, data.y_hi):
                if not (mpf(lo[k]) <= v <= mpf(hi[k])):
                    return False
    except (ArithmeticError, ValueError):
        return False
    return True


def check_rigour(spec, data: Data, boxes: np.ndarray, res, t_iv, rng, n_random: int = 30):
    """p* (and the true inputs) kept by every box, and random feasible points of each box."""
    lo, hi = res.boxes.lo, res.boxes.hi
    keep = np.all((lo <= data.p) & (data.p <= hi), axis=1)
    assert keep.all(), (f"{spec.name}: p* = {data.p.tolist()} removed from boxes "
                        f"{np.flatnonzero(~keep).tolist()}: "
                        + "; ".join(f"{boxes[b].tolist()} -> {np.stack([lo[b], hi[b]], 1).tolist()}"
                                    for b in np.flatnonzero(~keep)[:3]))
    assert not res.infeasible.any()
    if t_iv is not None:
        nt = res.inputs[spec.input]
        assert nt.shape == (len(boxes), len(data.t))
        inside = (nt.lo <= data.t) & (data.t <= nt.hi)
        assert inside.all(), (f"{spec.name}: true inputs removed at (box, k) "
                              f"{np.argwhere(~inside)[:5].tolist()}")
    if not n_random:
        return 0
    # random points of each original box near p* and anywhere in it
    B, n = boxes.shape[0], boxes.shape[1]
    cands, owner = [], []
    for b in range(B):
        blo, bhi = boxes[b, :, 0], boxes[b, :, 1]
        scales = 10.0 ** rng.uniform(-6, 0, (n_random, 1)) * (1 + np.abs(data.p))
        c = data.p + scales * rng.uniform(-1, 1, (n_random, n))
        if np.isfinite(blo).all() and np.isfinite(bhi).all():
            c[: n_random // 5] = rng.uniform(blo, bhi, (n_random // 5, n))
        cands.append(np.clip(c, blo, bhi))
        owner.append(np.full(n_random, b))
    cands, owner = np.concatenate(cands), np.concatenate(owner)
    ok = satisfied(spec, data, cands, 1e-9)
    P, own = cands[ok], owner[ok]
    kept = np.all((lo[own] <= P) & (P <= hi[own]), axis=1)
    if not kept.all():
        q, b = P[~kept][0], own[~kept][0]
        raise AssertionError(
            f"{spec.name}: feasible points removed, e.g. p = {q.tolist()} from box "
            f"{boxes[b].tolist()} -> {np.stack([lo[b], hi[b]], 1).tolist()} "
            f"(exactly feasible per mpmath: {exact_feasible(spec, data, q)})")
    if t_iv is not None:
        nt = res.inputs[spec.input]
        t_in = np.all((nt.lo[own] <= data.t) & (data.t <= nt.hi[own]), axis=1)
        assert t_in.all(), f"{spec.name}: true inputs removed for a box with feasible points"
    return int(ok.sum())


def run_case(spec, p, seed, E, noise, N, use_iv, delta, n_boxes, max_iter, ratio, n_random=30):
    rng = np.random.default_rng(seed)
    t = np.sort(rng.uniform(*spec.t_range, N))
    data = make_data(spec, p, t, E, noise, rng)
    boxes = boxes_around(p, spec.domain, rng, n_boxes)
    t_iv = interval_inputs(t, delta, rng) if use_iv else None
    y_lo, y_hi = data.targets(spec)
    res = contract(spec.model, to_boxes(boxes), {spec.input: t_iv if use_iv else t}, y_lo, y_hi,
                   max_iter=max_iter, ratio=ratio)
    assert res.boxes.shape == boxes.shape[:2]
    return check_rigour(spec, data, boxes, res, t_iv, rng, n_random)


# --- 1. rigour ---------------------------------------------------------------------------

@pytest.mark.parametrize("spec", SPECS, ids=SPEC_IDS)
@settings(examples(10), suppress_health_check=list(HealthCheck))
@given(u=st.tuples(st.floats(0, 1), st.floats(0, 1)),
       seed=st.integers(0, 2**32 - 1),
       E=st.sampled_from([0.0, 1e-12, 1e-6, 1e-3, 0.05, 0.3]),
       noise=st.sampled_from([0.0, 0.2, 0.9, 1.0]),
       N=st.integers(1, 25),
       use_iv=st.booleans(),
       delta=st.sampled_from([0.0, 1e-6, 0.01, 0.05]),
       max_iter=st.integers(1, 12),
       ratio=st.sampled_from([0.0, 0.01, 0.3]))
def test_rigour_property(spec, u, seed, E, noise, N, use_iv, delta, max_iter, ratio):
    run_case(spec, spec.draw_p(u), seed, E, noise, N, use_iv, delta, n_boxes=18,
             max_iter=max_iter, ratio=ratio)


@pytest.mark.parametrize("spec", SPECS, ids=SPEC_IDS)
@pytest.mark.parametrize("seed", [1, 2])
def test_rigour_seeded(spec, seed):
    rng = np.random.default_rng(1000 + seed)
    p = spec.draw_p(rng.random(2))
    feasible = 0
    for use_iv in (False, True):
        feasible += run_case(spec, p, seed, E=0.05, noise=0.5, N=20, use_iv=use_iv, delta=0.02,
                             n_boxes=30, max_iter=10, ratio=0.0, n_random=40)
    assert feasible > 0          # the random-point part checked something


def test_rigour_slider_on_sqrt_domain_boundary():
    """L2 = 0 with theta = 0: the sqrt argument is exactly 0 at the only solution."""
    t = np.array([0.0, 0.0])
    data = make_data(SLIDER, (2.0, 0.0), t, 0.0, 0.0, np.random.default_rng(0))
    boxes = np.array([[[0.0, 10.0], [-1.0, 1.0]], [[2.0, 2.0], [0.0, 0.0]],
                      [[1.0, 3.0], [0.0, 5.0]], [[0.0, 10.0], [-20.0, 0.0]]])
    res = contract(SLIDER.model, to_boxes(boxes), {"theta": t}, data.y_lo[0], data.y_hi[0])
    check_rigour(SLIDER, data, boxes, res, None, None, n_random=0)


def test_rigour_many_turns_interval_inputs():
    """Angles up to 1000 rad, wide interval inputs (several periods of sin and cos)."""
    rng = np.random.default_rng(7)
    t = rng.uniform(-1000, 1000, 20)
    data = make_data(SLIDER, (2.0, 6.0), t, 0.2, 1.0, rng)
    boxes = boxes_around((2.0, 6.0), SLIDER.domain, rng, 18)
    for delta in (0.5, 4.0, 30.0):
        t_iv = interval_inputs(t, delta, rng)
        res = contract(SLIDER.model, to_boxes(boxes), {"theta": t_iv}, data.y_lo[0], data.y_hi[0],
                       max_iter=10, ratio=0.0)
        check_rigour(SLIDER, data, boxes, res, t_iv, rng)


# --- 2. emptiness means no solution ---------------------------------------------------------

def grid_solutions(spec, data: Data, box: np.ndarray, n: int = 200) -> np.ndarray:
    """Points of an n x n grid of the box satisfying the constraints with margin 1e-9 the
    other way (|y - f| <= E + 1e-9)."""
    g0 = np.linspace(box[0, 0], box[0, 1], n)
    g1 = np.linspace(box[1, 0], box[1, 1], n)
    P = np.stack(np.meshgrid(g0, g1, indexing="ij"), axis=-1).reshape(-1, 2)
    # measurement by measurement, keeping only the points that still satisfy all so far
    for k in range(len(data.t)):
        if not len(P):
            break
        one = Data(data.t[k:k + 1], [lo[k:k + 1] for lo in data.y_lo],
                   [hi[k:k + 1] for hi in data.y_hi], data.p)
        P = P[satisfied(spec, one, P, -1e-9)]
    return P


def check_empty_boxes(spec, data, boxes, res) -> int:
    """Every box proved infeasible has no grid solution; returns how many were empty."""
    empty = np.flatnonzero(res.infeasible)
    assert np.all(res.boxes.is_empty[empty]), "infeasible rows must be empty"
    for b in empty:
        sol = grid_solutions(spec, data, boxes[b])
        assert len(sol) == 0, (f"{spec.name}: box {boxes[b].tolist()} proved infeasible but "
                               f"{sol[0].tolist()} satisfies every constraint (+-1e-9; exactly "
                               f"per mpmath: {exact_feasible(spec, data, sol[0])})")
    return len(empty)


def boxes_anywhere(p, domain, rng, count: int) -> np.ndarray:
    """Boxes in the domain (many away from p*), some just next to p* (at several scales)."""
    p = np.asarray(p, float)
    dlo, dhi = np.asarray(domain[0], float), np.asarray(domain[1], float)
    out = []
    for i in range(count):
        if i % 3 == 0:              # beside p*: one coordinate starts just above/below it
            scale = 10.0 ** rng.uniform(-4, 0) * (1 + np.abs(p))
            lo = p - scale * rng.uniform(0, 1, 2)
            hi = p + scale * rng.uniform(0, 1, 2)
            j = rng.integers(2)
            gap = scale[j] * rng.uniform(0.01, 0.5)
            if rng.random() < 0.5:
                lo[j], hi[j] = p[j] + gap, p[j] + gap + scale[j]
            else:
                lo[j], hi[j] = p[j] - gap - scale[j], p[j] - gap
        else:
            a, b = rng.uniform(dlo, dhi), rng.uniform(dlo, dhi)
            w = 10.0 ** rng.uniform(-3, 0) * (dhi - dlo)
            lo, hi = np.minimum(a, b), np.minimum(np.maximum(a, b), np.minimum(a, b) + w)
        out.append(np.stack([lo, hi], axis=1))
    return np.array(out)


@pytest.mark.parametrize("spec", SPECS, ids=SPEC_IDS)
def test_empty_means_no_solution_seeded(spec):
    rng = np.random.default_rng(11)
    total = 0
    for trial in range(2):
        p = spec.draw_p(rng.random(2))
        t = np.sort(rng.uniform(*spec.t_range, 15))
        data = make_data(spec, p, t, 0.1, 0.8, rng)
        boxes = boxes_anywhere(p, spec.domain, rng, 21)
        use_iv = trial == 1
        t_in = interval_inputs(t, 0.01, rng) if use_iv else t
        y_lo, y_hi = data.targets(spec)
        res = contract(spec.model, to_boxes(boxes), {spec.input: t_in}, y_lo, y_hi,
                       max_iter=15, ratio=0.0)
        total += check_empty_boxes(spec, data, boxes, res)
    assert total > 0, "no box was proved infeasible: the test checked nothing"


@pytest.mark.parametrize("spec", SPECS, ids=SPEC_IDS)
def test_empty_when_bounds_too_tight(spec):
    """Noise 0.2 but bounds E = 0.002: usually no parameter fits, from the huge box."""
    rng = np.random.default_rng(5)
    empties = 0
    for _ in range(2):
        p = spec.draw_p(rng.random(2))
        t = np.sort(rng.uniform(*spec.t_range, 15))
        # data with large noise, then shrink the bounds around the noisy values
        data = make_data(spec, p, t, 0.1, 1.0, rng)
        mid = [(lo + hi) / 2 for lo, hi in zip(data.y_lo, data.y_hi)]
        tight = Data(t, [m - 0.002 for m in mid], [m + 0.002 for m in mid], data.p)
        boxes = np.array([np.stack([spec.domain[0], spec.domain[1]], 1),
                          boxes_around(p, spec.domain, rng, 2)[1]])
        y_lo, y_hi = tight.targets(spec)
        res = contract(spec.model, to_boxes(boxes), {spec.input: t}, y_lo, y_hi,
                       max_iter=20, ratio=0.0)
        empties += check_empty_boxes(spec, tight, boxes, res)
    if spec is SLIDER:
        assert empties > 0


@settings(examples(12), suppress_health_check=list(HealthCheck))
@given(spec=st.sampled_from(SPECS), u=st.tuples(st.floats(0, 1), st.floats(0, 1)),
       seed=st.integers(0, 2**32 - 1), E=st.sampled_from([1e-4, 0.01, 0.1, 0.5]),
       noise=st.sampled_from([0.5, 1.0, 3.0]), N=st.integers(1, 15), use_iv=st.booleans())
def test_empty_means_no_solution_property(spec, u, seed, E, noise, N, use_iv):
    rng = np.random.default_rng(seed)
    p = spec.draw_p(u)
    t = np.sort(rng.uniform(*spec.t_range, N))
    data = make_data(spec, p, t, E, noise, rng)
    boxes = boxes_anywhere(p, spec.domain, rng, 6)
    t_in = interval_inputs(t, 0.01, rng) if use_iv else t
    y_lo, y_hi = data.targets(spec)
    res = contract(spec.model, to_boxes(boxes), {spec.input: t_in}, y_lo, y_hi,
                   max_iter=15, ratio=0.0)
    check_empty_boxes(spec, data, boxes, res)


# --- 3. contraction contracts; the fixpoint iteration never widens ---------------------------

@model(inputs=["theta"], params=["L1", "L2"])
def x_c(theta, L1, L2):
    return L1 * cos(theta) + sqrt(L2**2 - (L1 * sin(theta))**2)


def _slider_data(seed: int, N: int = 50, E: float = 0.1):
    rng = np.random.default_rng(seed)
    theta = np.linspace(0.0, 2 * np.pi, N, endpoint=False)
    y = x_c(theta=theta, L1=2.0, L2=6.0) + rng.uniform(-E, E, N)
    # y +- E, rounded outward a little further (|e| <= E with a float-evaluated model)
    return theta, y - E * (1 + 1e-9), y + E * (1 + 1e-9)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_slider_contracts_from_huge_box(seed):
    theta, y_lo, y_hi = _slider_data(seed)
    res = contract(x_c, to_boxes([[[0.0, 10.0], [0.0, 20.0]]]), {"theta": theta}, y_lo, y_hi,
                   max_iter=10, ratio=0.01)
    lo, hi = res.boxes.lo[0], res.boxes.hi[0]
    assert not res.infeasible[0]
    assert lo[0] <= 2.0 <= hi[0] and lo[1] <= 6.0 <= hi[1]
    assert np.all(hi - lo < 1.0), f"box still {np.stack([lo, hi], 1).tolist()}"
    # the same with interval inputs
    t_iv = iv.IntervalArray(theta - 1e-3, theta + 1e-3)
    res = contract(x_c, to_boxes([[[0.0, 10.0], [0.0, 20.0]]]), {"theta": t_iv}, y_lo, y_hi,
                   max_iter=10, ratio=0.01)
    lo, hi = res.boxes.lo[0], res.boxes.hi[0]
    assert lo[0] <= 2.0 <= hi[0] and lo[1] <= 6.0 <= hi[1]
    assert np.all(hi - lo < 1.0)


def _subset(a: iv.IntervalArray, b: iv.IntervalArray) -> np.ndarray:
    """a within b elementwise (empty within anything)."""
    return a.is_empty | ((b.lo <= a.lo) & (a.hi <= b.hi))


@pytest.mark.parametrize("use_iv", [False, True])
def test_fixpoint_iteration_never_widens(use_iv):
    theta, y_lo, y_hi = _slider_data(3)
    rng = np.random.default_rng(3)
    boxes = np.concatenate([[[[0.0, 10.0], [0.0, 20.0]]],
                            boxes_around((2.0, 6.0), SLIDER.domain, rng, 9),
                            boxes_anywhere((2.0, 6.0), SLIDER.domain, rng, 6)])
    inputs = {"theta": iv.IntervalArray(theta - 0.01, theta + 0.01) if use_iv else theta}
    prev = None
    widths = []
    for k in range(1, 13):
        res = contract(x_c, to_boxes(boxes), inputs, y_lo, y_hi, max_iter=k, ratio=0.0)
        assert res.iterations == k
        assert np.all(_subset(res.boxes, to_boxes(boxes)))
        if prev is not None:
            assert np.all(_subset(res.boxes, prev.boxes)), f"iteration {k} widened a box"
            if use_iv:
                assert np.all(_subset(res.inputs["theta"], prev.inputs["theta"]))
        prev = res
        widths.append(np.nansum(np.where(res.boxes.is_empty, 0.0, res.boxes.hi - res.boxes.lo)))
    assert widths[-1] < widths[0]
    # contracting the result again gives a subset of it
    box0 = prev.boxes[0:1]
    again_inputs = {"theta": prev.inputs["theta"][0]} if use_iv else inputs
    again = contract(x_c, box0, again_inputs, y_lo, y_hi, max_iter=5, ratio=0.0)
    assert np.all(_subset(again.boxes, box0))
    assert again.boxes.lo[0, 0] <= 2.0 <= again.boxes.hi[0, 0]


def test_intersect_over():
    x = iv.IntervalArray(np.array([[0.0, 1.0, -1.0], [0.0, 2.0, 0.0], [0.0, 2.0, 0.5]]),
                         np.array([[3.0, 2.0, 5.0], [1.0, 3.0, 9.0], [1.0, 3.0, 1.0]]))
    x = iv.concatenate([x, iv.empty((1, 3))], axis=0)
    r = intersect_over(x, axis=1)
    assert r.lo[0] == 1.0 and r.hi[0] == 2.0
    assert r.is_empty.tolist() == [False, True, True, True]


# --- 4. a sqrt argument negative everywhere -----------------------------------------------

def _negative_sqrt_case():
    theta = np.linspace(np.pi / 4, 3 * np.pi / 4, 20)   # |sin theta| >= 0.7071
    # L2**2 <= 4 < 8 <= (L1 sin theta)**2 for every L1 in [4, 5], L2 in [-2, 2]
    boxes = np.array([[[4.0, 5.0], [0.0, 2.0]], [[3.0, 3.0], [1.0, 1.0]],
                      [[4.0, 5.0], [-2.0, 0.0]], [[4.0, 4.5], [-2.0, 2.0]]])
    return theta, boxes


@pytest.mark.parametrize("targets", ["data", "entire"])
@pytest.mark.parametrize("use_iv", [False, True])
def test_hc4_revise_negative_sqrt_argument(targets, use_iv):
    theta, boxes = _negative_sqrt_case()
    N = len(theta)
    if targets == "data":
        y = x_c(theta=theta, L1=2.0, L2=6.0)
        target = iv.IntervalArray((y - 0.1).reshape(1, -1), (y + 0.1).reshape(1, -1))
    else:
        target = iv.IntervalArray(np.full((1, N), -INF), np.full((1, N), INF))
    inputs = {"theta": iv.IntervalArray(theta - 1e-3, theta + 1e-3) if use_iv else theta}
    leaves = x_c.box_leaves(to_boxes(boxes), inputs)
    narrowed, infeasible = hc4_revise(x_c.graph, leaves, [target])
    assert infeasible.shape == (len(boxes), N)
    assert infeasible.all()
    for name in ("L1", "L2") + (("theta",) if use_iv else ()):
        assert narrowed[name].shape == (len(boxes), N)
        assert narrowed[name].is_empty.all(), name
    y_lo, y_hi = target.lo[0], target.hi[0]
    res = contract(x_c, to_boxes(boxes), inputs, y_lo, y_hi)
    assert res.infeasible.all()
    assert res.boxes.is_empty.all()
    if use_iv:
        assert res.inputs["theta"].is_empty.all()
    # no point of the boxes is in the domain (nan everywhere)
    data = Data(theta, [y_lo], [y_hi], np.array([2.0, 6.0]))
    for b in boxes:
        assert len(grid_solutions(SLIDER, data, b, n=50)) == 0


def test_negative_sqrt_boxes_beside_a_feasible_one():
    """In one batch: the infeasible boxes die, the one holding (2, 6) keeps it."""
    theta, bad = _negative_sqrt_case()
    data = make_data(SLIDER, (2.0, 6.0), theta, 0.1, 1.0, np.random.default_rng(1))
    boxes = np.concatenate([bad[:2], [[[0.0, 10.0], [0.0, 20.0]]], bad[2:]])
    res = contract(x_c, to_boxes(boxes), {"theta": theta}, data.y_lo[0], data.y_hi[0])
    assert res.infeasible.tolist() == [True, True, False, True, True]
    lo, hi = res.boxes.lo[2], res.boxes.hi[2]
    assert lo[0] <= 2.0 <= hi[0] and lo[1] <= 6.0 <= hi[1]


# --- more rigour: special angles, several inputs, open targets, single sweeps --------------

def _half_pi(k: int) -> float:
    with mpmath.workprec(400):
        return float(mpmath.pi * k / 2)


SPECIAL_ANGLES = np.array(
    [0.0, -0.0] + [s * _half_pi(k) for k in (1, 2, 3, 4, 5, 8, 1000, 10**6) for s in (1, -1)]
    + [math.nextafter(_half_pi(1), INF), math.nextafter(_half_pi(2), -INF),
       2.0**50 - 1, 2.0**50, 1e15, 2.0**60, -2.0**53])


@pytest.mark.parametrize("E", [0.0, 1e-9, 0.01])
@pytest.mark.parametrize("spec", [SLIDER, ARM, BARE], ids=lambda s: s.name)
def test_rigour_special_angles(spec, E):
    rng = np.random.default_rng(int(E * 1e9) + len(spec.name))
    p = spec.draw_p(rng.random(2))
    t = SPECIAL_ANGLES
    data = make_data(spec, p, t, E, 1.0, rng)
    boxes = boxes_around(p, spec.domain, rng, 20)
    y_lo, y_hi = data.targets(spec)
    for t_in in (t, interval_inputs(t, 0.01, rng), interval_inputs(t, 3.0, rng)):
        res = contract(spec.model, to_boxes(boxes), {spec.input: t_in}, y_lo, y_hi,
                       max_iter=8, ratio=0.0)
        check_rigour(spec, data, boxes, res, t_in if isinstance(t_in, iv.IntervalArray) else None,
                     rng, n_random=10)


def test_rigour_open_targets():
    """Some measurements bounded on one side only, or not at all (y = [-inf, inf])."""
    rng = np.random.default_rng(21)
    for spec in SPECS:
        p = spec.draw_p(rng.random(2))
        t = np.sort(rng.uniform(*spec.t_range, 16))
        data = make_data(spec, p, t, 0.05, 1.0, rng)
        for lo, hi in zip(data.y_lo, data.y_hi):
            lo[rng.random(len(t)) < 0.3] = -INF
            hi[rng.random(len(t)) < 0.3] = INF
        boxes = boxes_around(p, spec.domain, rng, 20)
        t_iv = interval_inputs(t, 0.02, rng)
        y_lo, y_hi = data.targets(spec)
        res = contract(spec.model, to_boxes(boxes), {spec.input: t_iv}, y_lo, y_hi, max_iter=8)
        check_rigour(spec, data, boxes, res, t_iv, rng, n_random=10)


def _two_inputs_body(ns, x, s, a, b):
    return a * ns.sin(x) + b * s + ns.exp(-a * s) * ns.cos(b * x) - ns.sqr(x - s) / (1 + b * b)


TWO_INPUTS = _traced("two_inputs", ("x", "s"), ("a", "b"), _two_inputs_body)


@pytest.mark.parametrize("seed", [0, 1])
def test_rigour_two_inputs_one_interval_one_point(seed):
    rng = np.random.default_rng(seed)
    N = 20
    x, s = rng.uniform(-3, 3, N), rng.uniform(0, 2, N)
    p = np.array([rng.uniform(0.5, 2), rng.uniform(0.5, 2)])
    E = 0.05
    lo, hi = np.empty(N), np.empty(N)
    for k in range(N):
        with mpmath.workprec(MP_BITS):
            v = _two_inputs_body(MP, mpf(x[k]), mpf(s[k]), mpf(p[0]), mpf(p[1]))
            e = mpf(float(E * rng.uniform(-1, 1)))
            lo[k], hi[k] = _down(v + e - E), _up(v + e + E)
    boxes = boxes_around(p, ((0.0, 0.0), (10.0, 20.0)), rng, 20)
    x_iv = interval_inputs(x, 0.05, rng)
    res = contract(TWO_INPUTS, to_boxes(boxes), {"x": x_iv, "s": s}, lo, hi, max_iter=10)
    assert np.all((res.boxes.lo <= p) & (p <= res.boxes.hi))
    assert set(res.inputs) == {"x"}
    nx = res.inputs["x"]
    assert np.all((nx.lo <= x) & (x <= nx.hi))


@pytest.mark.parametrize("spec", SPECS, ids=SPEC_IDS)
def test_single_sweep_keeps_p_star_and_narrows_within_leaves(spec):
    """hc4_revise itself: the narrowed leaves lie within the given ones and keep p*."""
    rng = np.random.default_rng(4)
    p = spec.draw_p(rng.random(2))
    t = np.sort(rng.uniform(*spec.t_range, 12))
    data = make_data(spec, p, t, 0.01, 1.0, rng)
    boxes = to_boxes(boxes_around(p, spec.domain, rng, 20))
    t_iv = interval_inputs(t, 0.01, rng)
    leaves = spec.model.box_leaves(boxes, {spec.input: t_iv})
    targets = [iv.IntervalArray(lo.reshape(1, -1), hi.reshape(1, -1))
               for lo, hi in zip(data.y_lo, data.y_hi)]
    narrowed, infeasible = hc4_revise(spec.model.graph, leaves, targets)
    assert infeasible.shape == (len(boxes), len(t)) and not infeasible.any()
    for j, name in enumerate(spec.params):
        v = narrowed[name]
        assert v.shape == (len(boxes), len(t))
        assert np.all((v.lo <= p[j]) & (p[j] <= v.hi))
        assert np.all((boxes.lo[:, j:j + 1] <= v.lo) & (v.hi <= boxes.hi[:, j:j + 1]))
    v = narrowed[spec.input]
    assert np.all((v.lo <= t) & (t <= v.hi))
    assert np.all((t_iv.lo <= v.lo) & (v.hi <= t_iv.hi))


def test_no_measurements_leaves_boxes_unchanged():
    """N = 0: no constraint, so nothing can be removed (the boxes come back as they are)."""
    boxes = to_boxes([[[0.0, 10.0], [0.0, 20.0]], [[1.0, 2.0], [3.0, 4.0]]])
    for theta in (np.array([]), iv.IntervalArray(np.array([]), np.array([]))):
        res = contract(x_c, boxes, {"theta": theta}, np.array([]), np.array([]))
        assert not res.infeasible.any()
        assert np.array_equal(res.boxes.lo, boxes.lo) and np.array_equal(res.boxes.hi, boxes.hi)
