"""Generate tests/data/itf1788_extra.json: the ITF1788 vectors of sinh, cosh, tanh, atan2
and coshRev, each expected result cross-checked against mpmath.

Run from the repository root: ``.venv/bin/python tests/data/make_itf1788_extra.py``
(a few seconds; needs mpmath and git). The suite is read with ``git show`` from a clone of
the ITF1788 interval test suite (Marco Nehmeier, Maximilian Kiesner, Oliver Heimlich;
upstream repository https://github.com/oheim/ITF1788, commit
b6ee1e24d209c289f99a68ddc357839935799eae, the snapshot of tests/data/itf1788_apache.json);
``--git-dir`` names the clone (default /work/.mirror/oheim+ITF1788/repo/.git).

What is copied (the bare binary64 test cases; the decorated ``*_dec*`` ones are left out):

* ``itl/libieeep1788_elem.itl``: sinh, cosh, tanh and atan2. Apache License 2.0:
  "Unit tests from libieeep1788 for elementary interval functions (Original author: Marco
  Nehmeier) converted into portable ITL format by Oliver Heimlich. Copyright 2013-2015
  Marco Nehmeier (nehmeier@informatik.uni-wuerzburg.de), Copyright 2015-2017 Oliver
  Heimlich (oheim@posteo.de). Licensed under the Apache License, Version 2.0"
  (tests/data/itf1788/LICENSE-Apache-2.0, NOTICE, AUTHORS).
* ``itl/libieeep1788_rev.itl``: coshRev and coshRevBin (op ``coshRev``), Apache-2.0, the
  same authors and notice.
* ``itl/atan2.itl``: atan2, under the FSF all-permissive licence (SPDX FSFAP), whose notice
  is kept in each of its records (``license_notice``): "Test cases for interval inverse
  tangent function with two arguments. Copyright 2015-2016 Oliver Heimlich
  (oheim@posteo.de). Copying and distribution of this file, with or without modification,
  are permitted in any medium without royalty provided the copyright notice and this
  notice are preserved. This file is offered as-is, without any warranty."

The suite's ``fi_lib.itl`` and ``mpfi.itl`` also hold sinh, cosh, tanh (and mpfi atan2)
vectors, under the LGPL-2.1-or-later; they are not copied into the repository (as for
tests/data/itf1788_apache.json). ``--lgpl PATH`` converts and checks them too and writes
them to PATH (outside the repository), where tests/test_hyperbolic.py reads them when the
environment variable ``BOUNDFIT_ITF1788_LGPL_EXTRA`` names that file.

The record format is that of ../shared/itf1788/itf1788_vectors.json (see
tests/data/README.md): ``op``, ``args`` (an interval ``[lo, hi]``, the empty set ``null``,
infinities ``"inf"``/``"-inf"``), ``expected``, ``args_hex``/``expected_hex`` (float.hex),
``source`` (file:line), ``testcase``, ``itl`` (the line as written), ``itl_op``, ``accuracy``
(``tightest``), ``license``, ``upstream`` (repository and commit); ``duplicate_of`` where a
record repeats an earlier one (same op and arguments). atan2's arguments are ``[Y, X]``, as
the suite writes them (atan2(y, x)). Literals are read exactly. An expected bound must be a
double; an argument's decimal literal that is none (the 48 atan2 records with 0.1) means
the nearest double, as in the shared records, and its record carries
``inexact_decimal_literal: "args"`` (the expected results agree with mpmath so read).

Cross-check: every expected interval must equal the tightest binary64 enclosure of the exact
set result, computed with mpmath at 2300 bits and rounded outward (sinh, tanh increasing,
cosh(X) = [cosh mig X, cosh mag X], coshRev the hull of X meeting +-acosh(C & [1, inf]),
atan2 from the angles of the box's corners; see :func:`exact_atan2`). A mismatch fails the
run, as does a line the parser does not read.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from fractions import Fraction
from pathlib import Path

import mpmath

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))   # the tests' helpers
from strategies import round_down, round_up  # noqa: E402
from mpmath import mpf

HERE = Path(__file__).resolve().parent
OUT = HERE / "itf1788_extra.json"
GIT_DIR = "/work/.mirror/oheim+ITF1788/repo/.git"
COMMIT = "b6ee1e24d209c289f99a68ddc357839935799eae"
UPSTREAM = f"https://github.com/oheim/ITF1788 {COMMIT}"
PREC = 2300
MAX = float.fromhex("0x1.fffffffffffffp+1023")
INF = float("inf")

FSFAP_NOTICE = (
    "Test cases for interval inverse tangent function with two arguments. Copyright "
    "2015-2016 Oliver Heimlich (oheim@posteo.de). Copying and distribution of this file, "
    "with or without modification, are permitted in any medium without royalty provided "
    "the copyright notice and this notice are preserved. This file is offered as-is, "
    "without any warranty.")

#: suite file -> (licence, {ITL operation: record op})
SOURCES = {
    "libieeep1788_elem.itl": ("Apache-2.0", {"sinh": "sinh", "cosh": "cosh", "tanh": "tanh",
                                             "atan2": "atan2"}),
    "libieeep1788_rev.itl": ("Apache-2.0", {"coshRev": "coshRev", "coshRevBin": "coshRev"}),
    "atan2.itl": ("FSFAP", {"atan2": "atan2"}),
}
LGPL_SOURCES = {
    "fi_lib.itl": ("LGPL-2.1-or-later", {"sinh": "sinh", "cosh": "cosh", "tanh": "tanh"}),
    "mpfi.itl": ("LGPL-2.1-or-later", {"sinh": "sinh", "cosh": "cosh", "tanh": "tanh",
                                       "atan2": "atan2"}),
}

_TESTCASE = re.compile(r"^\s*testcase\s+(\S+)\s*\{")
_LINE = re.compile(r"^\s*(\w+)\s+((?:\[[^\]]*\]\s*)+)=\s*(\[[^\]]*\])\s*;\s*$")
_INTERVAL = re.compile(r"\[([^\]]*)\]")
_HEX = re.compile(r"^([+-]?)0x([0-9a-f]*)(?:\.([0-9a-f]*))?p([+-]?\d+)$", re.IGNORECASE)


# --- reading the suite ----------------------------------------------------------------

def suite_text(git_dir: str, name: str) -> str:
    return subprocess.run(["git", f"--git-dir={git_dir}", "show", f"{COMMIT}:itl/{name}"],
                          check=True, capture_output=True, text=True).stdout


def literal(text: str, exact: bool = True) -> float:
    """An ITL number as a double: the one it names exactly (ValueError when there is none),
    or with ``exact=False`` the nearest one (the convention of the shared records)."""
    t = text.strip()
    if t.lower().lstrip("+-") == "infinity":
        return -INF if t.startswith("-") else INF
    m = _HEX.match(t)
    if m:
        sign, whole, frac, expo = m.groups()
        digits = (whole or "") + (frac or "")
        value = Fraction(int(digits or "0", 16), 16 ** len(frac or "")) * Fraction(2) ** int(expo)
        value = -value if sign == "-" else value
    else:
        value = Fraction(t)
    f = float(value)
    if exact and Fraction(f) != value:
        raise ValueError(f"{text!r} is not a double")
    return -0.0 if (f == 0 and t.startswith("-")) else f


def is_double(text: str) -> bool:
    try:
        literal(text)
    except ValueError:
        return False
    return True


def interval(text: str, exact: bool = True):
    """An ITL interval literal as (lo, hi), None for the empty set."""
    body = text.strip()
    if body.lower() == "empty":
        return None
    if body.lower() == "entire":
        return (-INF, INF)
    parts = body.split(",")
    if len(parts) != 2:
        raise ValueError(f"interval [{text}] not read")
    return literal(parts[0], exact), literal(parts[1], exact)


def parse(name: str, text: str, licence: str, ops: dict[str, str]) -> list[dict]:
    """The records of the bare test cases of one suite file for the given operations."""
    records, testcase = [], None
    for number, line in enumerate(text.splitlines(), start=1):
        head = _TESTCASE.match(line)
        if head:
            testcase = head.group(1)
            continue
        words = line.split()
        if not words or words[0] not in ops or "_dec" in (testcase or ""):
            continue
        m = _LINE.match(line)
        if not m:
            raise ValueError(f"{name}:{number}: line not read: {line.strip()}")
        literals = _INTERVAL.findall(m.group(2))
        args = [interval(a, exact=False) for a in literals]
        expected = interval(m.group(3)[1:-1])
        record = {"op": ops[m.group(1)], "args": [_json(a) for a in args],
                  "expected": _json(expected), "source": f"{name}:{number}",
                  "testcase": testcase, "itl": line.strip(), "itl_op": m.group(1),
                  "args_hex": [_hex(a) for a in args], "expected_hex": _hex(expected),
                  "accuracy": "tightest", "license": licence, "upstream": UPSTREAM}
        if not all(is_double(v) for a in literals for v in a.split(",")
                   if a.strip().lower() not in ("empty", "entire")):
            record["inexact_decimal_literal"] = "args"
        if licence == "FSFAP":
            record["license_notice"] = FSFAP_NOTICE
        records.append(record)
    return records


def _json(iv):
    return None if iv is None else [_number(v) for v in iv]


def _number(v: float):
    return ("inf" if v > 0 else "-inf") if abs(v) == INF else v


def _hex(iv):
    return None if iv is None else [_number(v) if abs(v) == INF else v.hex() for v in iv]


def mark_duplicates(records: list[dict]) -> None:
    first: dict[str, str] = {}
    for r in records:
        key = json.dumps([r["op"], r["args_hex"]])
        if key in first:
            r["duplicate_of"] = first[key]
        else:
            first[key] = r["source"]


# --- the mpmath reference --------------------------------------------------------------

def exact_unary(op: str, x):
    """The exact image (lo, hi) as mpf (or None) of sinh, cosh, tanh over the double interval x."""
    if x is None:
        return None
    lo, hi = (mpf(v) for v in x)
    if op == "cosh":
        mig = 0 if lo <= 0 <= hi else min(abs(lo), abs(hi))
        return mpmath.cosh(mig), mpmath.cosh(max(abs(lo), abs(hi)))
    f = {"sinh": mpmath.sinh, "tanh": _tanh}[op]
    return f(lo), f(hi)


def _tanh(x):
    """tanh x; for |x| > 400, where 1 - |tanh x| = 2 / (exp(2|x|) + 1) < 2**-1150 is below
    the working precision, sign(x) (1 - 2**-1000): strictly between 1 - 2**-53 and 1, as the
    true value, so it rounds the same way (tanh(+-inf) = +-1 exactly)."""
    if mpmath.isfinite(x) and abs(x) > 400:
        return mpmath.sign(x) * (1 - mpmath.ldexp(1, -1000))
    return mpmath.tanh(x)


def exact_cosh_rev(c, x=(-INF, INF)):
    """Hull of {x' in x : cosh x' in c}: x meeting -R and R, R = acosh(c & [1, inf])."""
    if c is None or x is None or c[1] < 1:
        return None
    r_lo, r_hi = mpmath.acosh(max(mpf(c[0]), 1)), mpmath.acosh(mpf(c[1]))
    xl, xh = mpf(x[0]), mpf(x[1])
    pieces = [(max(xl, a), min(xh, b)) for a, b in ((-r_hi, -r_lo), (r_lo, r_hi))]
    pieces = [(a, b) for a, b in pieces if a <= b]
    if not pieces:
        return None
    return min(a for a, _ in pieces), max(b for _, b in pieces)


def _angle(y, x):
    """atan2(y, x) for a corner of a box, infinite coordinates as limits (y, x not both 0)."""
    return mpmath.atan2(y, x) if mpmath.isfinite(y) and mpmath.isfinite(x) else (
        _angle_at_infinity(y, x))


def _angle_at_infinity(y, x):
    pi = mpmath.pi
    if mpmath.isinf(y) and mpmath.isinf(x):
        return mpmath.atan2(mpmath.sign(y), mpmath.sign(x))
    if mpmath.isinf(x):                       # y finite
        if x > 0:
            return mpf(0)
        return -pi if y < 0 else pi
    return pi / 2 if y > 0 else -pi / 2      # y infinite, x finite


def exact_atan2(y, x):
    """The closed hull of {atan2(y', x') : y' in Y, x' in X, (x', y') != (0, 0)}.

    atan2 takes values in (-pi, pi] and is continuous on the plane but for the origin and the
    cut {y = 0, x < 0}, where it jumps from -pi (below) to pi (on and above it). A box that
    meets the cut and has points below it (y.lo < 0) gives [-pi, pi] (-pi as a limit);
    elsewhere atan2 is continuous on the box without the origin and, its level sets being
    rays from the origin, takes its extremes at the box's corners (the origin excluded;
    an infinite corner counts as the limit direction).
    """
    if y is None or x is None:
        return None
    yl, yh, xl, xh = (mpf(v) for v in (*y, *x))
    if yl == yh == xl == xh == 0:
        return None
    pi = mpmath.pi
    if yl < 0 <= yh and xl < 0:
        return -pi, pi
    corners = [(a, b) for a in (yl, yh) for b in (xl, xh) if not (a == 0 and b == 0)]
    angles = [_angle(a, b) for a, b in corners]
    return min(angles), max(angles)


def reference(record: dict):
    """The tightest binary64 result of a record, (lo, hi) or None, from mpmath."""
    args = [None if a is None else tuple(float(v) for v in a) for a in record["args"]]
    op = record["op"]
    with mpmath.workprec(PREC):
        if op in ("sinh", "cosh", "tanh"):
            exact = exact_unary(op, args[0])
        elif op == "atan2":
            exact = exact_atan2(args[0], args[1])
        else:
            exact = exact_cosh_rev(*args)
        if exact is None:
            return None
        return round_down(exact[0]), round_up(exact[1])


def check(records: list[dict]) -> list[str]:
    """Lines naming every record whose expected result is not the mpmath reference."""
    bad = []
    for r in records:
        want = None if r["expected"] is None else tuple(float(v) for v in r["expected"])
        got = reference(r)
        if got != want:
            bad.append(f"{r['source']}: {r['itl']}  mpmath: {got}")
    return bad


def collect(git_dir: str, sources: dict) -> list[dict]:
    records = []
    for name, (licence, ops) in sources.items():
        records += parse(name, suite_text(git_dir, name), licence, ops)
    mark_duplicates(records)
    return records


def write(records: list[dict], path: Path) -> None:
    path.write_text("[\n" + ",\n".join(json.dumps(r) for r in records) + "\n]\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--git-dir", default=GIT_DIR)
    parser.add_argument("--lgpl", type=Path, help="also write the LGPL vectors to this file")
    options = parser.parse_args(argv)
    outputs = [(collect(options.git_dir, SOURCES), OUT)]
    if options.lgpl:
        outputs.append((collect(options.git_dir, LGPL_SOURCES), options.lgpl))
    for records, _ in outputs:
        bad = check(records)
        if bad:
            print(f"{len(bad)} expected results differ from mpmath:\n" + "\n".join(bad),
                  file=sys.stderr)
            return 1
    for records, path in outputs:
        write(records, path)
        counts: dict[str, int] = {}
        for r in records:
            counts[r["op"]] = counts.get(r["op"], 0) + 1
        print(f"{path}: {len(records)} records {counts}, all equal to mpmath's tightest")
    return 0


if __name__ == "__main__":
    sys.exit(main())
