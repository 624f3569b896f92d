"""Every command shown in docs/cli.md, run as shown, prints what the docs show (issue 16).

Each ```console block is a session: ``$ boundfit ...`` lines (with ``\\`` continuations) are
run through ``boundfit.cli.main`` in a folder holding the examples/ files and the data files
the docs show (the first plain block under "## Real data files" is growth.csv; a ``$ cat
FILE`` of a file that does not exist yet shows an input, of one the run wrote an output);
the lines each prints must equal the docs' lines, timings aside. Commands with ``...`` are
elisions, not commands, except the model-text errors (``--model "TEXT" ...``), which are run
on the slider-crank problem and must print the docs' line on stderr.
"""

from __future__ import annotations

import re
import shlex
import shutil
from pathlib import Path

import pytest

from boundfit.cli import main

ROOT = Path(__file__).resolve().parents[1]
DOC = (ROOT / "docs" / "cli.md").read_text()


def console_blocks(text: str) -> list[list[str]]:
    return [block.splitlines() for block in re.findall(r"```console\n(.*?)\n```", text, re.S)]


def sessions(lines: list[str]) -> list[tuple[str, list[str]]]:
    """(command, the lines shown after it) for each ``$`` command of a block."""
    out: list[tuple[str, list[str]]] = []
    i = 0
    while i < len(lines):
        assert lines[i].startswith("$ "), lines[i]
        command = lines[i][2:]
        while command.endswith("\\"):
            i += 1
            command = command[:-1] + lines[i].strip()
        i += 1
        shown = []
        while i < len(lines) and not lines[i].startswith("$ "):
            shown.append(lines[i])
            i += 1
        out.append((command, shown))
    return out


def growth_csv() -> str:
    section = DOC[DOC.index("## Real data files"):]
    return re.search(r"```\n(.*?)\n```", section, re.S).group(1) + "\n"


def normalized(lines: list[str]) -> list[str]:
    return [re.sub(r"in [0-9.]+ s\b", "in T s", line) for line in lines]


BLOCKS = [s for block in console_blocks(DOC) for s in [sessions(block)]
          if not any("..." in command for command, _ in s)]


@pytest.mark.parametrize("session", BLOCKS, ids=[s[0][0][:60] for s in BLOCKS])
def test_the_documented_command_prints_what_the_docs_show(session, tmp_path, capsys,
                                                          monkeypatch):
    for f in (ROOT / "examples").iterdir():
        if f.is_file():
            shutil.copy(f, tmp_path / f.name)
    (tmp_path / "growth.csv").write_text(growth_csv())
    monkeypatch.chdir(tmp_path)
    for command, shown in session:
        argv = shlex.split(command)
        if argv[0] == "cat":
            path = tmp_path / argv[1]
            if path.exists():
                assert path.read_text().splitlines() == shown, command
            else:
                path.write_text("\n".join(shown) + "\n")
            continue
        assert argv[0] == "boundfit"
        if "examples/" in command:
            argv = [a.replace("examples/", "") for a in argv]
        code = main(argv[1:])
        printed = capsys.readouterr().out.splitlines()
        assert code == 0, command
        assert normalized(printed) == normalized(shown), command


def test_every_console_block_is_checked_or_an_elision():
    """No documented session escapes the test but those that elide their options."""
    all_sessions = [sessions(b) for b in console_blocks(DOC)]
    elided = [s for s in all_sessions if any("..." in c for c, _ in s)]
    assert len(BLOCKS) + len(elided) == len(all_sessions)
    assert len(BLOCKS) >= 5


MODEL_ERRORS = [(command, shown) for block in console_blocks(DOC) for command, shown in
                sessions(block) if re.fullmatch(r'boundfit estimate --model "[^"]*" \.\.\.',
                                                command)]
SLIDER_CRANK = ["--data", "slider_crank.csv", "--input", "theta", "--output", "x_c",
                "--error", "0.1", "--param", "L1=0:10", "--param", "L2=0:20"]


@pytest.mark.parametrize("command, shown", MODEL_ERRORS, ids=[c for c, _ in MODEL_ERRORS])
def test_the_documented_model_text_errors_are_the_commands(command, shown, tmp_path,
                                                            capsys, monkeypatch):
    """The elided model-text sessions ('--model "TEXT" ...'), run on the slider-crank
    problem of examples/ whose names the docs' messages use: the same line on stderr."""
    shutil.copy(ROOT / "examples" / "slider_crank.csv", tmp_path)
    monkeypatch.chdir(tmp_path)
    model = shlex.split(command)[3]
    assert main(["estimate", "--model", model, *SLIDER_CRANK, "--out", "o"]) == 2
    assert capsys.readouterr().err.splitlines() == shown
    assert not (tmp_path / "o").exists()


def test_the_model_text_errors_are_checked():
    assert len(MODEL_ERRORS) >= 2
