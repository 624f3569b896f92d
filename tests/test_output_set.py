"""OutputSet (boundfit.io.output_set): an output folder is written as a whole.

* a run that ends well replaces the folder's previous set wholesale (both switch schemes:
  the atomic exchange and the two-rename fallback); one that raises leaves it as it was,
  byte for byte, and leaves no staging folder behind;
* foreign files refuse the run, and with force are kept (the same files, hard-linked);
  files created in the folder while the run works are kept too;
* a run never replaces one of its inputs: same name, through a symbolic link either way,
  through a hard link;
* a second run into a locked folder is refused with a clear message;
* leftovers of killed runs are cleaned by the next run, and a fallback switch killed
  between its two renames is undone;
* bad folders are refused before any work: a file, a symbolic link loop, a name too long.
"""

from __future__ import annotations

import fcntl
import json
import os
from pathlib import Path

import pytest

from boundfit.io import output_set
from boundfit.io.output_set import OutputError, OutputSet


def write_set(folder: Path, tag: str, names=("a.txt", "b.txt")) -> None:
    for n in names:
        (folder / n).write_text(f"{tag}:{n}\n")
    (folder / "summary.json").write_text(json.dumps({"run": tag, "files": [*names,
                                                                           "summary.json"]}))


def snapshot(folder: Path) -> dict[str, bytes]:
    return {p.name: p.read_bytes() for p in sorted(folder.iterdir())}


def siblings(folder: Path) -> list[str]:
    """Entries beside ``folder`` other than itself and its lock file."""
    return sorted(n for n in os.listdir(folder.parent)
                  if n not in (folder.name, f".{folder.name}.lock"))


@pytest.fixture
def previous(tmp_path) -> Path:
    out = tmp_path / "out"
    with OutputSet(out) as staging:
        write_set(staging, "old", names=("a.txt", "b.txt", "only_old.txt"))
    return out


def test_a_new_folder_gets_the_whole_set(tmp_path):
    out = tmp_path / "deep" / "out"
    with OutputSet(out, files=["a.txt"]) as staging:
        assert staging.parent == out.parent and not out.exists()
        write_set(staging, "new")
    assert json.loads((out / "summary.json").read_text())["run"] == "new"
    assert sorted(os.listdir(out)) == ["a.txt", "b.txt", "summary.json"]
    assert siblings(out) == []


@pytest.mark.parametrize("exchange", [True, False], ids=["renameat2", "two-renames"])
def test_a_run_replaces_the_previous_set_wholesale(previous, monkeypatch, exchange):
    if not exchange:
        monkeypatch.setattr(output_set, "_exchange", lambda a, b: False)
    with OutputSet(previous) as staging:
        assert sorted(os.listdir(staging)) == []
        write_set(staging, "new")
    assert snapshot(previous) == {"a.txt": b"new:a.txt\n", "b.txt": b"new:b.txt\n",
                                  "summary.json": (previous / "summary.json").read_bytes()}
    assert json.loads((previous / "summary.json").read_text())["run"] == "new"
    assert siblings(previous) == []


def test_a_failed_run_leaves_the_previous_set_as_it_was(previous):
    before = snapshot(previous)
    with pytest.raises(RuntimeError):
        with OutputSet(previous) as staging:
            write_set(staging, "new")
            raise RuntimeError("the solve failed")
    assert snapshot(previous) == before
    assert siblings(previous) == []


def test_an_interrupt_leaves_the_previous_set_as_it_was(previous):
    before = snapshot(previous)
    with pytest.raises(KeyboardInterrupt):
        with OutputSet(previous) as staging:
            (staging / "a.txt").write_text("half")
            raise KeyboardInterrupt
    assert snapshot(previous) == before and siblings(previous) == []


def test_foreign_files_refuse_the_run(previous):
    (previous / "notes.txt").write_text("mine")
    with pytest.raises(OutputError, match="did not write .*notes.txt.*--force"):
        with OutputSet(previous):
            pytest.fail("the block must not run")
    assert (previous / "notes.txt").read_text() == "mine"
    assert siblings(previous) == []


def test_force_keeps_foreign_files_and_folders(previous):
    (previous / "notes.txt").write_text("mine")
    (previous / "sub").mkdir()
    (previous / "sub" / "deep.txt").write_text("deep")
    (previous / "link").symlink_to("notes.txt")
    inode = (previous / "notes.txt").stat().st_ino
    with OutputSet(previous, force=True) as staging:
        write_set(staging, "new")
    assert (previous / "notes.txt").read_text() == "mine"
    assert (previous / "notes.txt").stat().st_ino == inode          # the same file
    assert (previous / "sub" / "deep.txt").read_text() == "deep"
    assert os.readlink(previous / "link") == "notes.txt"
    assert not (previous / "only_old.txt").exists()


def test_files_created_while_the_run_works_are_kept(previous):
    with OutputSet(previous) as staging:
        write_set(staging, "new")
        (previous / "late.txt").write_text("written meanwhile")
    assert (previous / "late.txt").read_text() == "written meanwhile"
    assert (previous / "a.txt").read_text() == "new:a.txt\n"


def test_a_folder_without_a_listing_may_hold_only_this_runs_names(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "a.txt").write_text("from an older version")
    with OutputSet(out, files=["a.txt", "summary.json"]) as staging:
        write_set(staging, "new")
    assert (out / "a.txt").read_text() == "new:a.txt\n"


@pytest.mark.parametrize("name", ["a.txt", "summary.json"])
def test_an_input_among_the_outputs_is_refused(previous, tmp_path, name):
    before = snapshot(previous)
    with pytest.raises(OutputError, match="replace its input"):
        with OutputSet(previous, inputs=[previous / name]):
            pytest.fail("the block must not run")
    assert snapshot(previous) == before


def test_an_input_behind_a_symlink_is_refused(previous, tmp_path):
    link = tmp_path / "data.csv"
    link.symlink_to(previous / "a.txt")                  # the input points into the set
    with pytest.raises(OutputError, match="replace its input"):
        with OutputSet(previous, inputs=[link]):
            pass
    data = tmp_path / "real.csv"
    data.write_text("x\n1\n")
    (previous / "b.txt").unlink()
    (previous / "b.txt").symlink_to(data)                # the set points to the input
    with pytest.raises(OutputError, match="replace its input"):
        with OutputSet(previous, inputs=[data]):
            pass
    assert data.read_text() == "x\n1\n"


def test_an_input_hard_linked_into_the_set_is_refused(previous, tmp_path):
    data = tmp_path / "data.csv"
    os.link(previous / "a.txt", data)
    with pytest.raises(OutputError, match="replace its input"):
        with OutputSet(previous, inputs=[data]):
            pass


def test_an_input_beside_the_set_is_fine(previous, tmp_path):
    data = tmp_path / "data.csv"
    data.write_text("x\n1\n")
    with OutputSet(previous, inputs=[data]) as staging:
        write_set(staging, "new")
    assert data.read_text() == "x\n1\n"


def test_a_locked_folder_is_refused(previous):
    before = snapshot(previous)
    fd = os.open(previous.parent / ".out.lock", os.O_RDWR)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)   # what another run holds
        with pytest.raises(OutputError, match="another boundfit run is writing to it"):
            with OutputSet(previous):
                pass
    finally:
        os.close(fd)
    assert snapshot(previous) == before
    with OutputSet(previous) as staging:                 # free again
        write_set(staging, "new")


def test_leftovers_of_killed_runs_are_cleaned(previous):
    for name in (".out.tmp-999999-abc_1234", ".out.old-999999"):
        (previous.parent / name).mkdir()
        (previous.parent / name / "x").write_text("stale")
    with OutputSet(previous) as staging:
        write_set(staging, "new")
    assert siblings(previous) == []


@pytest.mark.parametrize("name", [".out.tmp-mine", ".out.tmp-A.tmp-123-abcdefgh",
                                  ".out.old-A.tmp-999-zzzzzzzz", ".out.old-7.old-123",
                                  ".out.tmp-1-abc"])
def test_other_folders_hidden_siblings_are_left_alone(previous, name):
    """Only this folder's own staging and old names are cleaned: a user's .out.tmp-mine,
    the staging folder of a run into out.tmp-A, the leftovers of out.old-A are not ours."""
    (previous.parent / name).mkdir()
    (previous.parent / name / "x").write_text("theirs")
    with OutputSet(previous) as staging:
        write_set(staging, "new")
    assert siblings(previous) == [name]
    assert (previous.parent / name / "x").read_text() == "theirs"


def test_another_folders_complete_leftover_is_never_switched_in(tmp_path):
    """A complete set left by a run into K.old-A is not K's old folder: an interrupted
    first run into K leaves K absent."""
    other = tmp_path / ".K.old-A.tmp-999-zzzzzzzz"
    other.mkdir()
    write_set(other, "other")
    with pytest.raises(KeyboardInterrupt):
        with OutputSet(tmp_path / "K"):
            raise KeyboardInterrupt
    assert not (tmp_path / "K").exists() and other.exists()


def test_a_switch_killed_between_its_two_renames_is_undone(previous):
    before = snapshot(previous)
    os.rename(previous, previous.parent / ".out.old-999999")   # killed right here
    with pytest.raises(RuntimeError):
        with OutputSet(previous):
            raise RuntimeError("look only")
    assert snapshot(previous) == before and siblings(previous) == []


def test_a_file_is_refused(tmp_path):
    f = tmp_path / "afile"
    f.write_text("x")
    with pytest.raises(OutputError, match="not a folder"):
        with OutputSet(f):
            pass
    assert f.read_text() == "x"


def test_a_symlink_loop_is_refused(tmp_path):
    (tmp_path / "a").symlink_to(tmp_path / "b")
    (tmp_path / "b").symlink_to(tmp_path / "a")
    with pytest.raises(OutputError, match="(?i)symbolic links"):
        with OutputSet(tmp_path / "a" / "out"):
            pass


@pytest.mark.parametrize("where", ["last", "middle"])
def test_a_name_too_long_is_refused(tmp_path, where):
    long = "x" * (os.pathconf(tmp_path, "PC_NAME_MAX") + 1)
    out = tmp_path / long if where == "last" else tmp_path / long / "out"
    with pytest.raises(OutputError, match="(?i)too long|longer than"):
        with OutputSet(out):
            pass
    assert os.listdir(tmp_path) == []


def test_a_symlinked_folder_is_written_through_the_link(previous, tmp_path):
    link = tmp_path / "link"
    link.symlink_to(previous)
    with OutputSet(link) as staging:
        write_set(staging, "new")
    assert link.is_symlink() and (link / "a.txt").read_text() == "new:a.txt\n"


def test_a_signal_during_the_switch_waits_until_the_switch_is_done(previous, monkeypatch):
    import signal
    real_exchange = output_set._exchange

    def exchange_interrupted(a, b):
        os.kill(os.getpid(), signal.SIGINT)                  # arrives during the switch
        return real_exchange(a, b)

    monkeypatch.setattr(output_set, "_exchange", exchange_interrupted)
    with pytest.raises(KeyboardInterrupt):
        with OutputSet(previous) as staging:
            write_set(staging, "new")
    assert json.loads((previous / "summary.json").read_text())["run"] == "new"
    assert sorted(os.listdir(previous)) == ["a.txt", "b.txt", "summary.json"]
    assert siblings(previous) == []


def test_a_partly_removed_old_set_is_not_put_back(previous):
    old = previous.parent / ".out.old-999999"
    os.rename(previous, old)
    (old / "a.txt").unlink()                     # killed while removing it after a switch
    with OutputSet(previous) as staging:
        write_set(staging, "new")
    assert json.loads((previous / "summary.json").read_text())["run"] == "new"
    assert siblings(previous) == []
