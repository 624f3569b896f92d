"""One set of number rules (boundfit/checks.py, issue 17): the public functions' arguments,
the command line's options and the problem files' numbers are checked by the same rule,
with the same message; comparisons are exact (Fraction oracles), whatever the number's type.
"""

from __future__ import annotations

import sys
from decimal import Decimal
from fractions import Fraction

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boundfit import checks
from boundfit.cli import main
from boundfit.io import problem as pb
from boundfit.io.tables import InputError, exact_number

MAX = Fraction(sys.float_info.max)
reals = st.one_of(st.integers(-10**400, 10**400),
                  st.fractions(),
                  st.floats(allow_nan=True, allow_infinity=True),
                  st.builds(lambda m, e: Decimal(m).scaleb(e), st.integers(-10**20, 10**20),
                            st.integers(-500, 400)))


def exact(value) -> Fraction | None:
    """The real a number denotes (None: NaN or infinite)."""
    try:
        return Fraction(value)
    except (ValueError, OverflowError):
        return None


@settings(max_examples=400, deadline=None)
@given(reals, st.sampled_from([0, 0.5, -1]), st.booleans())
def test_exact_real_compares_exactly(value, low, strict):
    x = exact(value)
    ok = x is not None and abs(x) <= MAX and (x > Fraction(low) if strict else
                                               x >= Fraction(low))
    if ok:
        assert checks.exact_real("v", value, low, strict) is value
    else:
        with pytest.raises(checks.Invalid, match=f"v must be a finite number "
                           f"{'>' if strict else '>='} {low:g}, got "):
            checks.exact_real("v", value, low, strict)


@settings(max_examples=400, deadline=None)
@given(reals, st.booleans())
def test_real_number_checks_the_float_it_returns(value, strict):
    """A tolerance that must be > 0 is never returned as 0.0 (1e-400 is refused), and one
    that must be >= 0 is not negative, exactly (-1e-400 is refused)."""
    x = exact(value)
    if (x is not None and abs(x) <= MAX and (x > 0 if strict else x >= 0)
            and (float(value) > 0 if strict else float(value) >= 0)):
        assert checks.real_number("tol", value, 0.0, strict) == float(value)
    else:
        with pytest.raises(checks.Invalid):
            checks.real_number("tol", value, 0.0, strict)


@pytest.mark.parametrize("value", [True, False, "1", None, 1j, [1]])
def test_not_a_number_is_refused_by_every_rule(value):
    for rule in (checks.exact_real, checks.real_number, checks.whole_number):
        with pytest.raises(checks.Invalid):
            rule("x", value)


def test_below_zero_by_less_than_any_double_is_below_zero():
    """A Decimal or Fraction rounds to -0.0, which a float comparison would take for 0."""
    for value in (Decimal("-1e-400"), Fraction(-1, 10**400)):
        with pytest.raises(checks.Invalid, match="must be a finite number >= 0"):
            checks.exact_real("the error bound", value)
    with pytest.raises(checks.Invalid, match="must be a finite number >= 0"):
        checks.real_number("tol", Fraction(-1, 10**400))                # a tuning number too


@pytest.mark.parametrize("args, message", [
    (("n", 5, 8, 100), "n must be an integer between 8 and 100, got 5"),
    (("n", 5.0, 0), "n must be an integer >= 0, got 5.0"),
    (("n", 0, 1), "n must be a positive integer, got 0"),
    (("n", "3", 0), "n must be an integer >= 0, got '3'"),
])
def test_whole_number_messages(args, message):
    with pytest.raises(checks.Invalid) as exc:
        checks.whole_number(*args)
    assert str(exc.value) == message
    assert exc.value.requirement == message[len(args[0]) + 1:]


@pytest.mark.parametrize("text", ["1e999", "-1e999", "nan", "inf", "Infinity"])
def test_text_beyond_the_doubles_is_refused_by_the_same_rule(text):
    with pytest.raises(InputError, match="beyond the float64 range|not a finite number"):
        exact_number("--error", text)
    assert not checks.within_doubles(Decimal(text))


def test_the_text_layer_says_what_the_rule_says():
    """The same rule, the same words: the CLI's text, a TOML value and a Python argument."""
    cases = [
        (lambda: pb.integer("outliers", "-1", 0),
         lambda: checks.whole_number("outliers", -1, 0)),
        (lambda: pb.integer("max_boxes", "0", 1),
         lambda: checks.whole_number("max_boxes", 0, 1)),
        (lambda: pb.positive("eps", "0"),
         lambda: checks.real_number("eps", Decimal("0"), 0, True)),
        (lambda: pb.error_value("-0.5", "error"),
         lambda: checks.exact_real("error", Decimal("-0.5"))),
    ]
    for text_layer, rule in cases:
        with pytest.raises(InputError) as from_text:
            text_layer()
        with pytest.raises(checks.Invalid) as from_rule:
            rule()
        assert str(from_text.value) == str(from_rule.value)


def test_integer_text_keeps_its_digits():
    assert pb.integer("--outliers", " 3 ", 0) == 3
    assert pb.integer("--max-boxes", 10**15, 1) == 10**15
    with pytest.raises(InputError, match=r"--outliers must be an integer >= 0, got '1\.5'"):
        pb.integer("--outliers", "1.5", 0)


@pytest.mark.parametrize("argv, message", [
    (["reproduce", "--out", "x", "--n", "1"], "argument --n: must be an integer between 8 "
                                              "and 2000, got 1"),
    (["reproduce", "--out", "x", "--jobs", "two"], "argument --jobs: must be an integer "
                                                   "between 0 and 256, got 'two'"),
    (["lsq", "--rtol", "-1"], "argument --rtol: must be a finite number >= 0, got -1"),
    (["lsq", "--tol", "x"], "argument --tol: must be a number, got 'x'"),
    (["lsq", "--local-workers", "0"], "argument --local-workers: must be an integer "
                                      "between 1 and 1024, got 0"),
])
def test_option_types_use_the_rules(capsys, argv, message):
    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert message in capsys.readouterr().err
