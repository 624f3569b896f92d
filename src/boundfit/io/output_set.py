"""Writing files so that nothing is lost.

* :func:`atomic_file` / :func:`atomic_write`: one file; a reader never sees it half written,
  and a failed write leaves nothing behind (the old file, if any, stays as it was).
* :class:`OutputSet`: a whole output folder. The run writes into a fresh hidden sibling
  folder, which is switched in with one atomic exchange of the two folders when the run
  ends well; so the folder always holds one complete run's files (the previous run's until
  the switch, this run's after it), whatever interrupts the run: an exception, a signal,
  ``kill -9``, a full disk. A lock file beside the folder keeps a second run out while one
  is writing, and the inputs of a run are never among the files it replaces.
"""

from __future__ import annotations

import ctypes
import errno
import fcntl
import hashlib
import json
import os
import re
import shutil
import signal
import tempfile
import threading
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Iterable, Iterator

MANIFEST = "summary.json"            # a boundfit output folder lists its files in it
_MANIFEST_MAX_BYTES = 64 << 20
_RENAME_EXCHANGE = 2                 # linux/fs.h
_AT_FDCWD = -100


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_file(path: str | os.PathLike) -> Iterator[BinaryIO]:
    """A binary file to write; it replaces ``path`` (by a rename) only when the block ends
    without an exception. The file gets the usual permissions (0666 less the umask)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as f:
            yield f
        os.chmod(tmp, 0o666 & ~_umask())          # mkstemp makes it 0600
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write(path: str | os.PathLike, payload: bytes | str) -> Path:
    """Write bytes (or text, as UTF-8) to ``path`` atomically."""
    with atomic_file(path) as f:
        f.write(payload.encode("utf-8") if isinstance(payload, str) else payload)
    return Path(path)


class OutputError(Exception):
    """An output folder that cannot be used; the message says why, for the user."""


class OutputSet:
    """The output folder ``out`` of one run, written as a whole.

    ``with OutputSet(out, files=..., inputs=...) as staging:`` checks everything that can be
    checked before the work (the folder can be created and renamed, no other run holds it,
    no input would be replaced, no foreign files unless ``force``) and raises
    :class:`OutputError` if not; the block writes its files into ``staging``, a fresh
    folder beside ``out``; when the block ends without an exception, ``staging`` becomes
    ``out`` in one atomic step (Linux ``renameat2(RENAME_EXCHANGE)``; elsewhere two renames,
    undone by the next run if interrupted between them), otherwise ``out`` stays as it was.

    ``files``: the names this run writes (they may be replaced); the files listed in the
    folder's summary.json (``"files"``, a list or a dict), written by an earlier run, may be
    replaced too. Anything else in the folder is foreign: the run refuses to start unless
    ``force``, and then foreign entries are kept (hard-linked into the new folder, or copied
    where links are impossible), as are entries created in the folder while the run works.
    ``inputs``: files the run reads; a run that would replace one (same path after
    resolving symbolic links, or the same file through a hard link) is refused.

    Leftovers of runs killed with ``kill -9`` (hidden ``.NAME.tmp-*``/``.NAME.old-*``
    folders beside ``out``) are removed by the next run into the same folder. The lock
    file ``.NAME.lock`` beside ``out`` stays (empty); removing a lock file is never safe.
    """

    def __init__(self, out: str | os.PathLike, files: Iterable[str] = (),
                 inputs: Iterable[str | os.PathLike] = (), force: bool = False):
        self.out = Path(out)
        self.files = set(files)
        self.inputs = [Path(p) for p in inputs]
        self.force = force
        self.target = Path()
        self.staging: Path | None = None
        self._stem = ""                      # the name in the hidden siblings' names
        self._replaceable: set[str] = set()
        self._lock_fd: int | None = None

    # -- the context manager -------------------------------------------------------------
    def __enter__(self) -> Path:
        self.target = self._resolve()
        try:
            self._prepare()
        except BaseException:
            self._unlock()
            raise
        return self.staging

    def __exit__(self, exc_type, exc, tb) -> bool:
        try:
            if exc_type is None:
                self._commit()
        finally:
            if self.staging is not None:
                with _signals_deferred():            # a second Ctrl-C leaves no half folder
                    _remove(self.staging)
            self._unlock()
        return False

    # -- before the work -----------------------------------------------------------------
    def _fail(self, reason: str) -> OutputError:
        return OutputError(f"cannot use --out {self.out}: {reason}")

    def _resolve(self) -> Path:
        try:
            os.stat(self.out)
        except FileNotFoundError:
            pass
        except OSError as exc:                       # a symlink loop, a name too long, ...
            raise self._fail(exc.strerror or str(exc)) from None
        target = Path(os.path.realpath(self.out))
        if target.parent == target:
            raise self._fail("the root folder cannot be an output folder")
        return target

    def _prepare(self) -> None:
        self._check_path()
        self._lock()
        self._clean_stale()
        self._check_contents()
        try:
            self.staging = Path(tempfile.mkdtemp(prefix=self._hidden("tmp") + f"{os.getpid()}-",
                                                 dir=self.target.parent))
            os.chmod(self.staging, 0o777 & ~_umask())
        except OSError as exc:
            raise self._fail(exc.strerror or str(exc)) from None

    def _check_path(self) -> None:
        """The parent folder exists (created) and is writable; the name fits the file
        system; the folder, if there, is a writable folder that can be renamed."""
        parent, name = self.target.parent, os.fsencode(self.target.name)
        try:
            parent.mkdir(parents=True, exist_ok=True)
            name_max = os.pathconf(parent, "PC_NAME_MAX")
        except OSError as exc:
            raise self._fail(exc.strerror or str(exc)) from None
        if len(name) > name_max:
            raise self._fail(f"the name is longer than this file system allows ({name_max} "
                             "bytes)")
        if self.target.exists() and not self.target.is_dir():
            raise self._fail("it exists and is not a folder")
        if os.path.ismount(self.target):
            raise self._fail("it is a mount point (a run replaces the folder as a whole)")
        for folder in (parent, self.target):
            if folder.exists() and not os.access(folder, os.W_OK | os.X_OK):
                raise self._fail(f"{folder} is not writable")
        self._stem = self.target.name if len(name) + 40 <= name_max else \
            "boundfit-" + hashlib.sha256(name).hexdigest()[:16]

    def _hidden(self, kind: str) -> str:
        """The name prefix of this folder's hidden siblings: staging or old folders."""
        return f".{self._stem}.{kind}-"

    def _is_ours(self, name: str, kind: str) -> bool:
        """Whether a sibling's name is exactly one this folder's runs give their staging
        (``.NAME.tmp-PID-XXXXXXXX``, tempfile's 8 characters) or old folders
        (``.NAME.old-PID``): not another folder's (``--out NAME.tmp-A`` stages in
        ``.NAME.tmp-A.tmp-...``), nor a user's ``.NAME.tmp-mine``."""
        tail = r"\d+-[a-z0-9_]{8}" if kind == "tmp" else r"\d+"
        return re.fullmatch(re.escape(self._hidden(kind)) + tail, name) is not None

    def lock_path(self) -> Path:
        """The lock file beside the output folder (valid once the block has started)."""
        return self.target.parent / f".{self._stem}.lock"

    def _lock(self) -> None:
        try:
            fd = os.open(self.lock_path(), os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o666)
        except OSError as exc:
            raise self._fail(exc.strerror or str(exc)) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as exc:
            os.close(fd)
            if exc.errno in (errno.EWOULDBLOCK, errno.EAGAIN):
                raise self._fail("another boundfit run is writing to it (it holds the lock "
                                 f"{self.lock_path()}); wait for it to finish") from None
            raise self._fail(exc.strerror or str(exc)) from None
        self._lock_fd = fd

    def _unlock(self) -> None:
        if self._lock_fd is not None:
            os.close(self._lock_fd)                  # closing releases the flock
            self._lock_fd = None

    def _clean_stale(self) -> None:
        """Remove the leftovers of killed runs (safe: every writer holds the lock); if one
        was killed between the two renames of the fallback switch, put its old folder back
        (when it is a complete set: every file its summary.json lists is there)."""
        parent = self.target.parent
        siblings = [parent / n for n in os.listdir(parent)]
        olds = sorted((p for p in siblings if self._is_ours(p.name, "old")),
                      key=lambda p: p.stat().st_mtime)
        if olds and not os.path.lexists(self.target) and _is_complete(olds[-1]):
            os.rename(olds.pop(), self.target)
        for p in siblings:
            if self._is_ours(p.name, "tmp") or p in olds:
                _remove(p)

    def _check_contents(self) -> None:
        entries = set(os.listdir(self.target)) if self.target.is_dir() else set()
        self._replaceable = self.files | (_listed_files(self.target) & entries)
        foreign = sorted(entries - self._replaceable)
        if foreign and not self.force:
            shown = ", ".join(foreign[:5]) + (", ..." if len(foreign) > 5 else "")
            raise self._fail(f"it holds files that boundfit did not write ({shown}); choose "
                             "a new or empty folder, or pass --force to keep them there and "
                             "write beside them")
        for path in self.inputs:
            clash = self._replaced_input(path)
            if clash is not None:
                raise self._fail(f"the run would replace its input {path} ({clash}); write "
                                 "the results to another folder")

    def _replaced_input(self, path: Path) -> Path | None:
        """The output file that is ``path`` (by name, symbolic or hard link), if any."""
        try:
            real, st = os.path.realpath(path), os.stat(path)
        except OSError:
            return None
        for name in sorted(self._replaceable):
            candidate = self.target / name
            if os.path.realpath(candidate) == real:
                return candidate
            try:
                if os.path.samestat(os.stat(candidate), st):
                    return candidate
            except OSError:
                continue
        return None

    # -- after the work ------------------------------------------------------------------
    def _commit(self) -> None:
        staging = self.staging
        _fsync_tree(staging)
        if self.target.is_dir():
            _keep_foreign(self.target, staging, self._replaceable)
            shutil.copymode(self.target, staging)
        old = self.target.parent / (self._hidden("old") + str(os.getpid()))
        with _signals_deferred():
            if not self.target.exists():
                os.rename(staging, self.target)
                old = None
            elif _exchange(staging, self.target):
                os.rename(staging, old)
            else:
                os.rename(self.target, old)
                try:
                    os.rename(staging, self.target)
                except OSError:
                    os.rename(old, self.target)
                    raise
            self.staging = None
            _fsync_dir(self.target.parent)
            if old is not None:
                _move_late_entries(old, self.target, self._replaceable)
                _remove(old)


def _listed_files(folder: Path) -> set[str]:
    """The plain file names that ``folder/summary.json`` lists under ``"files"``."""
    path = folder / MANIFEST
    try:
        if not path.is_file() or path.stat().st_size > _MANIFEST_MAX_BYTES:
            return set()
        listed = json.loads(path.read_text(encoding="utf-8")).get("files", ())
    except (OSError, ValueError, AttributeError):
        return set()
    if not isinstance(listed, (list, dict)):
        return set()
    return {n for n in listed if isinstance(n, str) and n and "/" not in n
            and n not in (".", "..")} | {MANIFEST}


def _is_complete(folder: Path) -> bool:
    """Whether ``folder`` holds every file its summary.json lists (and lists some)."""
    listed = _listed_files(folder)
    return bool(listed) and listed <= set(os.listdir(folder))


def _keep_foreign(old: Path, new: Path, replaceable: set[str]) -> None:
    """Hard-link (or copy) every entry of ``old`` that is not replaced into ``new``."""
    for name in sorted(set(os.listdir(old)) - replaceable):
        src, dst = old / name, new / name
        if os.path.lexists(dst):
            continue
        if src.is_dir() and not src.is_symlink():
            shutil.copytree(src, dst, symlinks=True, copy_function=_link_or_copy)
        else:
            _link_or_copy(src, dst)


def _link_or_copy(src, dst) -> None:
    try:
        os.link(src, dst, follow_symlinks=False)
    except OSError:
        shutil.copy2(src, dst, follow_symlinks=False)


def _move_late_entries(old: Path, new: Path, replaceable: set[str]) -> None:
    """Entries that appeared in the folder between keeping the foreign ones and the switch."""
    for name in set(os.listdir(old)) - replaceable:
        if not os.path.lexists(new / name):
            os.rename(old / name, new / name)


def _exchange(a: Path, b: Path) -> bool:
    """Swap two folders atomically (Linux renameat2); False where that is not available."""
    try:
        fn = ctypes.CDLL(None, use_errno=True).renameat2
    except (AttributeError, OSError):
        return False
    fn.argtypes = [ctypes.c_int, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p,
                   ctypes.c_uint]
    if fn(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (errno.ENOSYS, errno.EINVAL, errno.ENOTSUP):
        return False
    raise OSError(err, os.strerror(err), str(b))


def _fsync_tree(folder: Path) -> None:
    for root, _dirs, names in os.walk(folder):
        for name in names:
            path = os.path.join(root, name)
            if not os.path.islink(path):
                fd = os.open(path, os.O_RDONLY)
                try:
                    os.fsync(fd)
                finally:
                    os.close(fd)
        _fsync_dir(Path(root))


def _fsync_dir(folder: Path) -> None:
    fd = os.open(folder, os.O_RDONLY | os.O_DIRECTORY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _remove(path: Path) -> None:
    """Remove a leftover folder; what cannot be removed now goes with the next run."""
    shutil.rmtree(path, ignore_errors=True)


@contextmanager
def _signals_deferred() -> Iterator[None]:
    """SIGINT and SIGTERM wait until the block ends (then take their usual course)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[int] = []
    sigs = [s for s in (signal.SIGINT, signal.SIGTERM) if signal.getsignal(s) is not None]
    previous = {s: signal.signal(s, lambda num, frame: caught.append(num)) for s in sigs}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
        for s in dict.fromkeys(caught):
            signal.raise_signal(s)
