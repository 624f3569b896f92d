"""``boundfit estimate --help`` names the model text's functions from the parser's own table
(boundfit.io.expression.FUNCTIONS), so a function added there is in the help without an
edit of cli.py; the table is read only when the help is shown.
"""

from __future__ import annotations

import re
import subprocess
import sys

import pytest

from boundfit.cli import main
from boundfit.io import expression


def estimate_help(capsys) -> str:
    with pytest.raises(SystemExit) as exc:
        main(["estimate", "--help"])
    assert exc.value.code == 0
    return capsys.readouterr().out


def model_text_paragraph(help_text: str) -> str:
    """The help's 'Model text: ...' paragraph, its lines joined."""
    match = re.search(r"^Model text: (.*?)\nWrites", help_text, re.S | re.M)
    assert match, help_text
    return " ".join(match.group(1).split())


def test_the_help_lists_every_function_of_the_parser(capsys):
    paragraph = model_text_paragraph(estimate_help(capsys))
    listed = paragraph.split("the functions ", 1)[1].split(";", 1)[0]
    names = re.findall(r"([a-z_][a-z0-9_]*)(?:\([^)]*\))?", listed)
    assert names == ([n for n, (_, arity) in expression.FUNCTIONS.items() if arity == 1]
                     + [n for n, (_, arity) in expression.FUNCTIONS.items() if arity > 1])
    assert "pown(x, n)" in listed                  # the arguments' names, from pown itself
    assert paragraph.endswith("nothing is eval'd.")


def test_a_function_added_to_the_parser_is_in_the_help(capsys, monkeypatch):
    def hypot(x, y):
        return (x**2 + y**2) ** 0.5

    monkeypatch.setitem(expression.FUNCTIONS, "sec", (lambda x: 1 / x, 1))
    monkeypatch.setitem(expression.FUNCTIONS, "hypot", (hypot, 2))
    monkeypatch.setitem(expression.FUNCTIONS, "clamp", (lambda *args: args[0], 3))
    listed = model_text_paragraph(estimate_help(capsys))
    assert " sec " in listed and "hypot(x, y)" in listed
    assert "clamp(a, b, c)" in listed              # no names to show: placeholders


def test_the_help_lines_stay_within_the_epilog_width(capsys):
    help_text = estimate_help(capsys)
    start = help_text.index("Model text:")
    for line in help_text[start:help_text.index("Writes", start)].splitlines():
        assert len(line) <= 91, line


def test_building_the_parser_loads_no_numpy():
    """The functions and the number rules are imported when the help is shown or an option
    parsed: --version and the signal handling stay ahead of numpy."""
    code = ("import sys; from boundfit.cli import build_parser; build_parser(); "
            "print('numpy' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == "False", proc.stderr
