"""Writing files atomically: a reader never sees a half-written file, and a failed write
leaves nothing behind (the old file, if any, stays as it was)."""

from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO, Iterator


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
