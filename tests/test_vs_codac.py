"""boundfit's feasible sets against codac's on the slider crank.

(a) Always: against codac's results recorded in tests/data/codac_reference.json (made by
``benchmarks/bench_vs_codac.py --write-reference``): for the same data and eps, boundfit's outer
hull must lie inside codac's (up to 1e-12 relative) and its boundary volume must be no larger
than codac's (up to 1e-9 relative).

(b) When codac is importable (checked in a subprocess), the same comparison against a live codac
run of a small case, through benchmarks/codac_pave.py in a subprocess.

codac is never imported in this process: ``import codac`` switches the whole process to upward
rounding and never restores it.
"""

from __future__ import annotations

import functools
import importlib.util
import json
import math
import os
import sys

import pytest

from boundfit import feasible_set

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
REFERENCE = os.path.join(ROOT, "tests", "data", "codac_reference.json")
HULL_REL = 1e-12
VOLUME_REL = 1e-9


def _bench():
    """benchmarks/bench_vs_codac.py as a module (it imports boundfit only, never codac)."""
    benchmarks = os.path.join(ROOT, "benchmarks")
    if benchmarks not in sys.path:                       # for its benchlib import
        sys.path.insert(0, benchmarks)
    spec = importlib.util.spec_from_file_location(
        "bench_vs_codac", os.path.join(ROOT, "benchmarks", "bench_vs_codac.py"))
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("bench_vs_codac", mod)
    spec.loader.exec_module(mod)
    return mod


bench = _bench()

with open(REFERENCE) as _f:
    REF = json.load(_f)


@functools.lru_cache(maxsize=None)
def _boundfit(kind: str, n: int, eps: float, seed: int):
    prob = bench.Problem(kind, n, seed)
    res = feasible_set(prob.model, prob.data, box=prob.box, eps=eps)
    assert res.status == "complete"
    return prob, res


def _report(label, prob, res, hull_ref, boundary_ref, inner_ref):
    vol = res.volume()
    hull = res.hull()
    lines = [f"{label}: boundfit boundary volume {vol['boundary']:.6e}, codac "
             f"{boundary_ref:.6e} (ratio {vol['boundary'] / boundary_ref:.4f}); inner "
             f"{vol['inner']:.6e} vs {inner_ref:.6e}"]
    for p in prob.params:
        (a, b), (c, d) = hull[p], hull_ref[p]
        lines.append(f"  {p}: boundfit [{a!r}, {b!r}], codac [{c!r}, {d!r}] "
                     f"(boundfit - codac: lo {a - c:+.3e}, hi {b - d:+.3e})")
    text = "\n".join(lines)
    print(text)
    return text


def _hull_outside(prob, res, hull_ref):
    """The bounds of boundfit's outer hull that lie outside codac's (beyond 1e-12 rel)."""
    hull = res.hull()
    bad = []
    for p in prob.params:
        (a, b), (c, d) = hull[p], hull_ref[p]
        tol = HULL_REL * max(abs(c), abs(d))
        if a < c - tol:
            bad.append(f"{p} lo {a!r} < codac's {c!r}")
        if b > d + tol:
            bad.append(f"{p} hi {b!r} > codac's {d!r}")
    return bad


CASES = [pytest.param(c, id=f"N{c['N']}-eps{c['eps']:g}") for c in REF["cases"]]

@pytest.mark.parametrize("case", CASES)
def test_reference_data_unchanged(case):
    prob = bench.Problem(case["model"], case["N"], REF["data"]["seed"])
    assert prob.data_sha256() == case["data_sha256"], (
        "the data generation changed since the reference was recorded; rerun "
        f"{REF['command']}")


@pytest.mark.parametrize("case", CASES)
def test_outer_hull_inside_codac_recorded(case):
    prob, res = _boundfit(case["model"], case["N"], case["eps"], REF["data"]["seed"])
    text = _report(f"N={case['N']} eps={case['eps']:g} (codac {REF['codac_version']}, recorded)",
                   prob, res, case["hull"], case["boundary_volume"], case["inner_volume"])
    bad = _hull_outside(prob, res, case["hull"])
    assert not bad, "boundfit's outer hull is not inside codac's: " + "; ".join(bad) + "\n" + text


@pytest.mark.parametrize("case", CASES)
def test_boundary_volume_vs_codac_recorded(case):
    prob, res = _boundfit(case["model"], case["N"], case["eps"], REF["data"]["seed"])
    text = _report(f"N={case['N']} eps={case['eps']:g} (codac {REF['codac_version']}, recorded)",
                   prob, res, case["hull"], case["boundary_volume"], case["inner_volume"])
    assert res.volume()["boundary"] <= case["boundary_volume"] * (1 + VOLUME_REL), text


# --- (b) live codac, in a subprocess ------------------------------------------------------

@functools.lru_cache(maxsize=None)
def _codac_importable() -> bool:
    return bench.codac_available()


LIVE = [pytest.param(("slider2", 40, 3e-3), id="slider2-N40-eps3e-3"),
        pytest.param(("slider3", 60, 3e-2), id="slider3-N60-eps3e-2")]


@functools.lru_cache(maxsize=None)
def _live(kind, n, eps):
    if not _codac_importable():
        pytest.skip("codac is not importable (pip install codac==2.1.2, the bench extra)")
    prob, res = _boundfit(kind, n, eps, bench.SEED)
    cd = bench.run_codac(prob, eps, repeat=1, timeout=60)
    if "skipped" in cd:
        pytest.fail(f"codac took too long on {kind} N={n} eps={eps:g}")
    hull_ref = dict(zip(prob.params, cd["hull"]))
    return prob, res, cd, hull_ref


@pytest.mark.parametrize("case", LIVE)
def test_outer_hull_inside_codac_live(case):
    prob, res, cd, hull_ref = _live(*case)
    text = _report(f"{case} (codac {cd['version']}, live)", prob, res, hull_ref,
                   cd["boundary_volume"], cd["inner_volume"])
    bad = _hull_outside(prob, res, hull_ref)
    assert not bad, "boundfit's outer hull is not inside codac's: " + "; ".join(bad) + "\n" + text


@pytest.mark.parametrize("case", LIVE)
def test_boundary_volume_vs_codac_live(case):
    prob, res, cd, hull_ref = _live(*case)
    text = _report(f"{case} (codac {cd['version']}, live)", prob, res, hull_ref,
                   cd["boundary_volume"], cd["inner_volume"])
    assert res.volume()["boundary"] <= cd["boundary_volume"] * (1 + VOLUME_REL), text


def test_this_process_still_rounds_to_nearest():
    """Nothing above imported codac here (it would leave the FPU rounding upward)."""
    assert "codac" not in sys.modules
    one, tiny = float(len(REF["cases"]) > 0), math.ldexp(1.0, -53)   # not constant-folded
    assert one + tiny == one, "rounding upward"
    assert one - tiny / 2 == one, "rounding downward or toward zero"
