"""The paper's Example 3.1, f(x) = x**2 - 3 (x - exp(x)) on [0, 1], checked with the code of
examples/inclusion_convergence.py (the same numbers as docs/inclusion.md)."""

import sys
from pathlib import Path

import mpmath
import numpy as np
import pytest
from mpmath import mpf

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples"))
import inclusion_convergence as ic  # noqa: E402

from boundfit import interval as iv  # noqa: E402

FORMS = ic.FORMS
ULP_AT_9 = float(np.spacing(9.0))


@pytest.fixture(scope="module")
def rows():
    return ic.convergence_table()


def exact(expr: str) -> mpf:
    with mpmath.workdps(60):
        return {"3e+1": 3 * mpmath.e + 1, "3e-2": 3 * mpmath.e - 2}[expr]


def test_traced_as_the_paper_writes_it():
    # x**2 is the square function, not x*x (the same here since x >= 0)
    assert ic.f.text == "(sqr(x) - (3 * (x - exp(x))))"


def test_natural_inclusion_is_the_papers_0_3e_plus_1():
    nat = ic.f(iv.interval(0, 1))
    assert nat.lo == 0.0
    assert mpf(float(nat.hi)) >= exact("3e+1")                    # encloses the real 3e + 1
    assert float(nat.hi) - float(exact("3e+1")) <= 4 * ULP_AT_9   # and is within a few ulps
    enc = ic.f.enclose(iv.interval(0, 1), form="natural")
    assert enc.lo == nat.lo and enc.hi == nat.hi


def test_natural_inclusion_is_inside_0_9_16():
    nat = ic.f(iv.interval(0, 1))
    assert bool(iv.subset(nat, iv.interval(0, 9.16)))


def test_true_range_endpoints():
    lo, hi = ic.true_range()
    assert lo == 3 and ic.f_exact(0) == 3
    assert abs(hi - exact("3e-2")) < mpf(10) ** -50 and abs(ic.f_exact(1) - hi) < mpf(10) ** -50
    assert 6.15 < hi < 6.16


@pytest.mark.parametrize("form", FORMS)
def test_true_range_in_every_form_over_0_1(form):
    enc = ic.f.enclose(iv.interval(0, 1), form=form)
    lo, hi = ic.true_range()
    assert mpf(float(enc.lo)) <= lo and mpf(float(enc.hi)) >= hi


@pytest.mark.parametrize("form", FORMS)
@pytest.mark.parametrize("m", [2, 16, 1024])
def test_every_piece_encloses_its_range(form, m):
    # f is increasing, so f([a, b]) = [f(a), f(b)]; compared exactly with mpmath
    enc = ic.enclosures(m, form)
    edges = np.arange(m + 1) / m
    fe = [ic.f_exact(e) for e in edges]
    assert all(mpf(lo) <= fe[i] and mpf(hi) >= fe[i + 1]
               for i, (lo, hi) in enumerate(zip(enc.lo.tolist(), enc.hi.tolist())))
    assert (ic.piece_excess(m, enc) >= 0).all()


def test_hulls_contain_true_range(rows):
    lo, hi = ic.true_range()
    for r in rows:
        for form in FORMS:
            assert mpf(r[f"{form}_lo"]) <= lo and mpf(r[f"{form}_hi"]) >= hi
            assert r[f"{form}_excess"] >= 0


@pytest.mark.parametrize("m", [1, 8, 1024])
def test_combined_is_inside_natural_and_centred(m):
    c = ic.enclosures(m, "combined")
    assert iv.subset(c, ic.enclosures(m, "natural")).all()
    assert iv.subset(c, ic.enclosures(m, "centred")).all()


def test_1024_pieces_combined_hull_is_within_1e_5_of_true_range(rows):
    r = rows[-1]
    assert r["m"] == 1024
    lo, hi = ic.true_range()
    assert 0 <= lo - mpf(r["combined_lo"]) <= 1e-5
    assert 0 <= mpf(r["combined_hi"]) - hi <= 1e-5


def test_natural_piece_excess_is_exactly_6h(rows):
    # On [a, a + h] the natural inclusion is sqr + 3 exp (both tight, increasing) minus 3 [x]:
    # only the two occurrences of x are independent, which costs exactly 6 h of width.
    for r in rows:
        assert r["natural_piece_excess"] == pytest.approx(6 * r["h"], abs=1e-13)
        assert r["natural_excess"] == pytest.approx(6 * r["h"], abs=1e-13)


def test_observed_orders(rows):
    last = rows[-4:]                   # the last three doublings: m = 128 -> 256 -> 512 -> 1024
    for r in last[1:]:
        assert 0.8 <= r["natural_piece_order"] <= 1.2
        assert 1.8 <= r["centred_piece_order"] <= 2.2
        assert 1.8 <= r["combined_piece_order"] <= 2.2
        assert 0.8 <= r["natural_order"] <= 1.2       # the hull over [0, 1] too
        assert 1.8 <= r["centred_order"] <= 2.2
        # what the data show more sharply: 1.000 and 2.00 to two decimals
        assert abs(r["natural_piece_order"] - 1) < 1e-9
        assert abs(r["centred_piece_order"] - 2) < 0.01


def test_markdown_table_has_one_line_per_m(rows):
    text = ic.markdown_tables(rows)
    assert text.count("\n| 1024 |") == 2
    assert "[0.000000, 9.154845]" in text


def test_script_writes_figure_and_markdown(tmp_path, capsys):
    out, md = tmp_path / "fig.png", tmp_path / "t.md"
    ic.main(["--out", str(out), "--markdown", str(md), "--kmax", "3"])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "| 8 |" in md.read_text()
    assert "[0, 9.15484548537714]" in capsys.readouterr().out
