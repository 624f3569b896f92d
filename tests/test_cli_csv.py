"""Issue 16, real CSV files, through the real command (``boundfit.cli.main``) on files
written into tmp_path: delimiters (sniffed and --delimiter), decimal commas, headers with
units mapped to model names, comment lines, --where, relative and mixed error bounds, named
constants, and the same in a TOML config.

The oracle of each feature is the same problem written the plain way (a comma file with
plain headers and dots, an error column holding the exact decimal bounds, the constant
written into the model text): the printed hull must be the same, bit for bit.
"""

from __future__ import annotations

import json
from decimal import Decimal
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from boundfit import interval as iv
from boundfit.cli import main
from boundfit.io.tables import InputError, parse_where, read_cells

T = ["0", "0.5", "1", "1.5", "2", "2.5"]
Y = ["1.02", "1.49", "2.03", "2.47", "3.01", "3.52"]
MODEL = "a*t + b"
PARAMS = ["--param", "a=0:3", "--param", "b=-1:2", "--eps", "1e-2"]


def write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


def plain(tmp_path: Path, name: str = "plain.csv") -> Path:
    return write(tmp_path / name, "t,y\n" + "".join(f"{t},{y}\n" for t, y in zip(T, Y)))


def estimate(tmp_path: Path, out: str, *args: str) -> dict:
    """Run boundfit estimate; its summary.json (the run must succeed)."""
    folder = tmp_path / out
    status = main(["estimate", "--model", MODEL, *PARAMS, "-q", "--no-plots", "--out",
                   str(folder), *args])
    assert status == 0
    return json.loads((folder / "summary.json").read_text())


def refused(capsys, *args: str) -> str:
    """Run boundfit estimate expecting bad input: exit 2, one line on stderr (returned)."""
    status = main(["estimate", "--model", MODEL, *PARAMS, "-q", *args])
    err = capsys.readouterr().err
    assert status == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    return err


def hull_of(tmp_path: Path, out: str, *args: str) -> dict:
    return estimate(tmp_path, out, *args)["hull"]


@pytest.fixture
def reference(tmp_path):
    """The hull of the plain comma file with --error 0.1."""
    return hull_of(tmp_path, "ref", "--data", str(plain(tmp_path)), "--input", "t",
                   "--output", "y", "--error", "0.1")


# --- delimiters ------------------------------------------------------------------------
@pytest.mark.parametrize("name, sep", [("d.csv", ";"), ("d.txt", "\t"), ("d.tsv", "\t"),
                                       ("d.csv", "|"), ("d.dat", "   "), ("d.dat", " \t "),
                                       ("d.csv", ", ")])
def test_sniffed_delimiters_read_the_same_data(tmp_path, reference, name, sep):
    path = write(tmp_path / name, f"t{sep}y\n" + "".join(f"{t}{sep}{y}\n"
                                                          for t, y in zip(T, Y)))
    assert hull_of(tmp_path, "o", "--data", str(path), "--input", "t", "--output", "y",
                   "--error", "0.1") == reference


def test_whitespace_dat_with_leading_blanks_comments_and_a_quoted_header(tmp_path, reference):
    text = ("# a .dat file as instruments write them\n"
            '   "t (h)"     y  \n'
            + "".join(f"  {t}\t  {y}   \n" + ("# a comment between rows\n" if k == 2 else "")
                      for k, (t, y) in enumerate(zip(T, Y))))
    path = write(tmp_path / "run.dat", text)
    assert hull_of(tmp_path, "o", "--data", str(path), "--input", "t=t (h)", "--output",
                   "y", "--error", "0.1") == reference


def test_delimiter_option_overrides_the_sniffer(tmp_path, reference, capsys):
    # every line splits into two fields at the ';' and at the ':' alike
    text = "t;x:y\n" + "".join(f"{t};{y}:9\n" for t, y in zip(T, Y))
    path = write(tmp_path / "d.txt", text)
    assert "no column 'y'" in refused(capsys, "--data", str(path), "--input", "t",
                                      "--output", "y", "--error", "0.1", "--out",
                                      str(tmp_path / "x"))
    path2 = write(tmp_path / "d2.txt", "t|y\n" + "".join(f"{t}|{y}\n" for t, y in zip(T, Y)))
    assert hull_of(tmp_path, "o", "--data", str(path2), "--delimiter", "|", "--input", "t",
                   "--output", "y", "--error", "0.1") == reference
    tabbed = write(tmp_path / "d3.csv", "t\ty\n" + "".join(f"{t}\t{y}\n" for t, y in zip(T, Y)))
    assert hull_of(tmp_path, "o2", "--data", str(tabbed), "--delimiter", "tab", "--input",
                   "t", "--output", "y", "--error", "0.1") == reference


def test_bad_delimiter_is_refused(tmp_path, capsys):
    err = refused(capsys, "--data", str(plain(tmp_path)), "--delimiter", "x", "--input",
                  "t", "--output", "y", "--error", "0.1", "--out", str(tmp_path / "o"))
    assert "--delimiter must be one of" in err
    assert not (tmp_path / "o").exists()


# --- decimal commas --------------------------------------------------------------------
def comma_file(tmp_path: Path) -> Path:
    return write(tmp_path / "eu.csv", "t;y\n" + "".join(
        f"{t.replace('.', ',')};{y.replace('.', ',')}\n" for t, y in zip(T, Y)))


def test_decimal_comma_reads_the_same_numbers(tmp_path, reference):
    assert hull_of(tmp_path, "o", "--data", str(comma_file(tmp_path)), "--decimal", ",",
                   "--input", "t", "--output", "y", "--error", "0.1") == reference


def test_decimal_comma_mistakes_are_explained(tmp_path, capsys):
    out = ["--out", str(tmp_path / "o"), "--input", "t", "--output", "y", "--error", "0.1"]
    err = refused(capsys, "--data", str(comma_file(tmp_path)), *out)
    assert "line 2, column 'y'" in err and "give --decimal ," in err     # the row 0;1,02
    err = refused(capsys, "--data", str(plain(tmp_path)), "--decimal", ",", *out)
    assert "needs a delimiter other than the comma" in err
    err = refused(capsys, "--data", str(comma_file(tmp_path)), "--decimal", ",",
                  "--delimiter", ",", *out)
    assert "needs a delimiter other than the comma" in err
    dotted = write(tmp_path / "mixed.csv", "t;y\n0;1,5\n1;2.5\n")
    err = refused(capsys, "--data", str(dotted), "--decimal", ",", *out)
    assert "line 3, column 'y'" in err and "'2.5' has a '.'" in err
    assert "--decimal must be" in refused(capsys, "--data", str(plain(tmp_path)),
                                          "--decimal", ";", *out)
    assert not (tmp_path / "o").exists()


def test_decimal_comma_cells_are_the_exact_decimals(tmp_path):
    path = write(tmp_path / "eu.csv", "y;z\n0,1;-2,675e-3\n")
    table = read_cells(path, ["y", "z"], decimal=",")
    assert table.values == {"y": [Decimal("0.1")], "z": [Decimal("-2.675e-3")]}


# --- headers with units or spaces -----------------------------------------------------
def units_file(tmp_path: Path) -> Path:
    rows = "".join(f"{t},{y},0.1,{Decimal(y) - Decimal('0.1')},{Decimal(y) + Decimal('0.1')}\n"
                   for t, y in zip(T, Y))
    return write(tmp_path / "units.csv",
                 't (h),OD (600 nm),"err, abs",y lo,y hi\n' + rows)


def test_headers_with_units_map_to_model_names(tmp_path, reference):
    path = str(units_file(tmp_path))
    s = estimate(tmp_path, "o", "--data", path, "--input", "t=t (h)",
                 "--output", "y=OD (600 nm)", "--error", "0.1")
    assert s["hull"] == reference
    assert s["problem"]["inputs"] == ["t"] and s["problem"]["output"] == "y"
    assert s["problem"]["columns"] == {"t": "t (h)", "y": "OD (600 nm)"}
    # the error column has a comma in its header: quoted; the model name as OUTPUT=
    assert hull_of(tmp_path, "o2", "--data", path, "--input", 't="t (h)"', "--output",
                   "y=OD (600 nm)", "--error-column", 'y="err, abs"') == reference
    # interval data: y - 0.1 and y + 0.1 exact in the cells, so the oracle is the same
    # cells under plain headers (--error 0.1 rounds y and y +- 0.1 apart: a looser hull)
    bounds = write(tmp_path / "lohi.csv", "t,lo,hi\n" + "".join(
        f"{t},{Decimal(y) - Decimal('0.1')},{Decimal(y) + Decimal('0.1')}\n"
        for t, y in zip(T, Y)))
    assert hull_of(tmp_path, "o3", "--data", path, "--input", "t=t (h)", "--lo-column",
                   "y lo", "--hi-column", '"y hi"') == hull_of(
        tmp_path, "o4", "--data", str(bounds), "--input", "t", "--lo-column", "lo",
        "--hi-column", "hi")


def test_an_unknown_header_lists_the_columns(tmp_path, capsys):
    err = refused(capsys, "--data", str(units_file(tmp_path)), "--input", "t=t(h)",
                  "--output", "y=OD (600 nm)", "--error", "0.1", "--out", str(tmp_path / "o"))
    assert "no column 't(h)'" in err and "'t (h)'" in err
    err = refused(capsys, "--data", str(units_file(tmp_path)), "--input", "t=",
                  "--output", "y", "--error", "0.1", "--out", str(tmp_path / "o"))
    assert "give NAME or NAME=COLUMN" in err


# --- --where ---------------------------------------------------------------------------
def groups_file(tmp_path: Path) -> Path:
    rows = []
    for k, (t, y) in enumerate(zip(T, Y)):
        rows.append(f"{t},{y},treated,{k}\n")
        rows.append(f"{t},{float(y) + 5},control,{k}\n")        # far off the treated line
    return write(tmp_path / "groups.csv", "t,y,state,dose\n" + "".join(rows))


def test_where_keeps_the_rows_asked_for(tmp_path, reference):
    s = estimate(tmp_path, "o", "--data", str(groups_file(tmp_path)), "--where",
                 "state == treated", "--input", "t", "--output", "y", "--error", "0.1")
    assert s["hull"] == reference and s["n_measurements"] == len(T)
    assert s["problem"]["where"] == "state == treated"
    assert hull_of(tmp_path, "o2", "--data", str(groups_file(tmp_path)), "--where",
                   "state != control and dose >= 0 or dose < -1", "--input", "t",
                   "--output", "y", "--error", "0.1") == reference


def test_where_compares_numbers_exactly(tmp_path):
    """0.10000000000000001 > 0.1 exactly, although both are the same double."""
    path = write(tmp_path / "d.csv", "t,y\n0.1,1\n0.10000000000000001,2\n0.2,3\n")
    table = read_cells(path, ["y"], where=parse_where("t > 0.1"))
    assert table.values["y"] == [Decimal(2), Decimal(3)] and table.lines == [3, 4]
    table = read_cells(path, ["y"], where=parse_where("t == 0.1 or t == 0.2"))
    assert table.values["y"] == [Decimal(1), Decimal(3)]


@pytest.mark.parametrize("where, message", [
    ("state = treated", "unexpected '='"),
    ("state ==", "expected COLUMN OP VALUE at the end"),
    ("state < treated", "compares numbers"),
    ("state == treated dose > 1", "expected 'and' or 'or' at column 18"),
    ("__import__('os').system('x') == 1", "--where:"),
    ("color == red", "no column 'color'"),
    ("state > 1", "line 2, column 'state': not a number"),
    ("dose > 100", "keeps none of its 12 rows"),
])
def test_bad_where_is_refused(tmp_path, capsys, where, message):
    err = refused(capsys, "--data", str(groups_file(tmp_path)), "--where", where, "--input",
                  "t", "--output", "y", "--error", "0.1", "--out", str(tmp_path / "o"))
    assert message in err
    assert not (tmp_path / "o").exists()


def test_rows_filtered_out_are_not_read(tmp_path, reference):
    """A control row's empty cell does not matter when --where drops the row; the rows
    kept keep their file lines."""
    text = "t,y,state\n" + "".join(f"{t},{y},treated\n" for t, y in zip(T, Y)) + "9,,control\n"
    path = write(tmp_path / "d.csv", text)
    s = estimate(tmp_path, "o", "--data", str(path), "--where", "state == treated",
                 "--input", "t", "--output", "y", "--error", "0.1")
    assert s["hull"] == reference
    table = read_cells(path, ["y"], where=parse_where("state == treated"))
    assert table.lines == [2, 3, 4, 5, 6, 7]
    with pytest.raises(InputError, match="line 8, column 'y': an empty cell"):
        read_cells(path, ["y"])


# --- relative and mixed error bounds ---------------------------------------------------
def bounds_file(tmp_path: Path, absolute: str, percent: str) -> Path:
    """The data with a column of the exact bounds absolute + percent/100 |y|."""
    e = [Decimal(absolute) + Decimal(percent) / 100 * abs(Decimal(y)) for y in Y]
    return write(tmp_path / "bounds.csv", "t,y,e\n" + "".join(
        f"{t},{y},{b}\n" for t, y, b in zip(T, Y, e)))


@pytest.mark.parametrize("error, absolute, percent", [
    ("5%", "0", "5"), ("0.1 + 2%", "0.1", "2"), ("2% + 0.1", "0.1", "2"),
    ("0.01+3.3%", "0.01", "3.3")])
def test_relative_error_is_the_exact_bound_per_row(tmp_path, error, absolute, percent):
    path = str(bounds_file(tmp_path, absolute, percent))
    s = estimate(tmp_path, "o", "--data", path, "--input", "t", "--output", "y",
                 "--error", error)
    assert s["hull"] == hull_of(tmp_path, "o2", "--data", path, "--input", "t", "--output",
                                "y", "--error-column", "e")
    assert s["problem"]["error"] == error.strip()


@pytest.mark.parametrize("cell", ["-1.49", "1e-100000", "123456789.123456789e300",
                                  "0.000000000000000000000000000000000000000000000000017"])
def test_relative_error_bounds_are_enclosed_outward(cell):
    """0.01 + 3.3% of |y|: the enclosure Data gets holds the exact rational bound (one
    outward rounding of the exact decimal, as an error column of the exact bounds gives;
    for a cell whose exact bound has too many digits, outward interval arithmetic, no
    slower than the cell's own enclosure)."""
    from boundfit.io.problem import error_value
    rel = error_value("0.01 + 3.3%")
    enc = rel.bounds([Decimal(cell)])
    exact = Fraction("0.01") + Fraction("0.033") * abs(Fraction(Decimal(cell)))
    assert Fraction(float(enc.lo[0])) <= exact <= Fraction(float(enc.hi[0]))
    if cell == "-1.49":     # not a double: the one rounding is strict on both sides
        assert Fraction(float(enc.lo[0])) < exact < Fraction(float(enc.hi[0]))
        np.testing.assert_array_equal(enc.hi, iv.enclose([exact]).hi)


@pytest.mark.parametrize("error, message", [
    ("-5%", "must be a finite number >= 0, got -5"), ("5% + 2%", "E + P%"),
    ("1 + 2 + 3%", "E + P%"),
    ("x%", "not a number"), ("0.1 + %", "not a number")])
def test_bad_relative_error_is_refused(tmp_path, capsys, error, message):
    err = refused(capsys, "--data", str(plain(tmp_path)), "--input", "t", "--output", "y",
                  "--error", error, "--out", str(tmp_path / "o"))
    assert message in err


# --- named constants -------------------------------------------------------------------
def test_const_is_the_exact_decimal(tmp_path):
    path = str(plain(tmp_path))
    args = ["--data", path, "--input", "t", "--output", "y", "--error", "0.1",
            "--param", "k=0:1"]
    with_const = main(["estimate", "--model", "a*t + b + k*g*t*0", "--const", "g=9.81",
                       *PARAMS, *args, "-q", "--no-plots", "--out", str(tmp_path / "c")])
    literal = main(["estimate", "--model", "a*t + b + k*9.81*t*0", *PARAMS, *args, "-q",
                    "--no-plots", "--out", str(tmp_path / "l")])
    assert with_const == literal == 0
    read = lambda d: json.loads((tmp_path / d / "summary.json").read_text())  # noqa: E731
    assert read("c")["hull"] == read("l")["hull"]
    assert read("c")["problem"]["const"] == {"g": 9.81}


def test_const_shifts_the_model_exactly(tmp_path):
    """b + c with c = 0.1 (not a double): the hull of b is the reference's minus the real
    0.1, enclosed outward."""
    path = str(plain(tmp_path))
    base = ["--data", path, "--input", "t", "--output", "y", "--error", "0.1"]
    shifted = hull_of(tmp_path, "s", *base, "--const", "c=0.1", "--model", "a*t + b + c")
    literal = hull_of(tmp_path, "l", *base, "--model", "a*t + b + 0.1")
    assert shifted == literal


@pytest.mark.parametrize("const, message", [
    ("g", "--const must be NAME=VALUE"), ("t=1", "is an input or a parameter"),
    ("pi=3", "built in"), ("sin=1", "is a function"), ("g=abc", "not a number"),
    ("g=1e999", "beyond the float64 range"), ("2g=1", "not a valid name")])
def test_bad_const_is_refused(tmp_path, capsys, const, message):
    err = refused(capsys, "--data", str(plain(tmp_path)), "--input", "t", "--output", "y",
                  "--error", "0.1", "--const", const, "--out", str(tmp_path / "o"))
    assert message in err


# --- the same in a TOML config ---------------------------------------------------------
def test_config_mirrors_the_options(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    rows = []
    for t, y in zip(T, Y):
        rows.append(f"{t.replace('.', ',')};{y.replace('.', ',')};treated\n")
        rows.append(f"{t.replace('.', ',')};9;control\n")
    write(data / "eu.txt", "# exported\n\"t (h)\";OD;state\n" + "".join(rows))
    write(tmp_path / "p.toml", '''
model = "a*t + b + c"
data = "data/eu.txt"
inputs = {t = "t (h)"}
output = ["y=OD"]
error = "0.1 + 2%"
where = "state == treated"
delimiter = ";"
decimal = ","
eps = 1e-2
out = "res"

[params]
a = [0, 3]
b = [-1, 2]

[const]
c = 0.1
''')
    assert main(["estimate", "--config", str(tmp_path / "p.toml"), "-q", "--no-plots"]) == 0
    s = json.loads((tmp_path / "res" / "summary.json").read_text())
    cli = estimate(tmp_path, "cli", "--model", "a*t + b + c", "--const", "c=0.1", "--data",
                   str(data / "eu.txt"), "--input", "t=t (h)", "--output", "y=OD",
                   "--error", "0.1 + 2%", "--where", "state == treated", "--delimiter",
                   ";", "--decimal", ",")
    assert s["hull"] == cli["hull"] and s["n_measurements"] == len(T)
    assert s["problem"]["error"] == "0.1 + 2%" and s["problem"]["decimal"] == ","


@pytest.mark.parametrize("line, message", [
    ('where = 1', "where must be a string"),
    ('decimal = ";"', "--decimal must be"),
    ('delimiter = "x"', "--delimiter must be"),
    ('error = "5"', "error must be"),
    ('inputs = {t = 1}', "inputs must be"),
    ('const = {g = "9.81"}', "const must be a table of name = number"),
])
def test_config_values_of_the_wrong_kind_are_refused(tmp_path, capsys, line, message):
    plain(tmp_path)
    keys = {"model": '"a*t + b"', "data": '"plain.csv"', "inputs": '"t"', "output": '"y"',
            "out": '"r"', "error": "0.1"}
    key, _, value = line.partition(" = ")
    keys[key] = value
    write(tmp_path / "p.toml", "".join(f"{k} = {v}\n" for k, v in keys.items())
          + '[params]\na = [0, 3]\nb = [-1, 2]\n')
    assert main(["estimate", "--config", str(tmp_path / "p.toml"), "-q"]) == 2
    assert message in capsys.readouterr().err


def test_predict_reads_its_inputs_under_the_same_headers(tmp_path):
    """--predict FILE: the inputs are found under the headers --input maps them to, with
    the same --delimiter and --decimal as the data."""
    poses = write(tmp_path / "at.csv", '"t (h)";note\n0,25;a\n3;b\n')
    data = write(tmp_path / "d.csv", comma_file(tmp_path).read_text().replace("t;", "t (h);", 1))
    out = tmp_path / "o"
    assert main(["estimate", "--model", MODEL, *PARAMS, "-q", "--no-plots", "--out", str(out),
                 "--data", str(data), "--decimal", ",", "--input",
                 "t=t (h)", "--output", "y", "--error", "0.1", "--predict", str(poses)]) == 0
    lines = (out / "predictions.csv").read_text().splitlines()
    assert len(lines) == 3 and lines[0].startswith("t (h),")
    lo, hi = (float(v) for v in lines[2].split(",")[1:3])     # the row t = 3
    s = json.loads((out / "summary.json").read_text())
    (a_lo, a_hi), (b_lo, b_hi) = s["hull"]["a"], s["hull"]["b"]
    assert lo <= 4 <= hi                  # (a, b) = (1, 1) fits every row within 0.1
    assert a_lo * 3 + b_lo - 1e-9 <= lo and hi <= a_hi * 3 + b_hi + 1e-9   # inside the hull's


cells = st.builds(lambda m, e: f"{m}e{e}", st.integers(-10**12, 10**12), st.integers(-30, 30))


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(cells, cells, cells), min_size=1, max_size=12),
       st.sampled_from([",", ";", "\t", "|", " ", "  \t"]), st.booleans())
def test_every_delimiter_reads_the_exact_cells(tmp_path_factory, rows, sep, comma):
    """Whatever the delimiter (sniffed) and decimal mark, the cells are the decimals
    written. Headers with blanks are quoted."""
    if comma and sep == ",":
        sep = ";"
    path = tmp_path_factory.mktemp("t") / "d.txt"
    mark = (lambda v: v.replace(".", ",")) if comma else (lambda v: v)  # noqa: E731
    as_text = lambda d: mark(str(d))                                      # noqa: E731
    header = sep.join(['"a b"', "c", "d"])
    path.write_text(header + "\n" + "".join(
        sep.join(as_text(Decimal(v)) for v in row) + "\n" for row in rows))
    table = read_cells(path, ["a b", "c", "d"], decimal="," if comma else ".")
    for j, name in enumerate(["a b", "c", "d"]):
        assert table.values[name] == [Decimal(row[j]) for row in rows]
