"""Result files: boxes and a JSON header in one .npz archive, written atomically and read
back with every part checked (``FeasibleSet.save/load``, ``GlobalLSQResult.save/load``)."""

from __future__ import annotations

import json
import os
import zipfile
import zlib
from typing import BinaryIO, Sequence

import numpy as np

from .._metadata import installed_version
from .. import checks
from ..io.output_set import atomic_file

_UNREADABLE = (EOFError, OSError, zlib.error, zipfile.BadZipFile, zipfile.LargeZipFile,
               KeyError, TypeError, NotImplementedError, MemoryError)


def write_npz(path: str | os.PathLike, meta: dict, **arrays: np.ndarray) -> None:
    """The arrays and ``meta`` (with boundfit's version) as a compressed .npz, atomically
    (a temporary file, then a rename: a reader never sees it half written)."""
    from ..io.json_text import to_json       # strict JSON (null, never Infinity); io imports paving
    meta = dict(meta, boundfit_version=installed_version())
    with atomic_file(path) as f:
        np.savez_compressed(f, **arrays, meta=np.array(to_json(meta)))


def read_npz(f: BinaryIO, members: Sequence[str]) -> tuple[dict, dict[str, np.ndarray]]:
    """The metadata and the arrays of an open .npz file holding exactly ``members`` (one of
    them "meta"); ValueError if unreadable or otherwise."""
    head = f.read(6)
    f.seek(0)
    if not head:
        raise ValueError("the file is empty")
    if head.startswith(b"\x93NUMPY"):
        raise ValueError("a single .npy array, not an .npz archive")
    if not head.startswith(b"PK"):
        raise ValueError("not an .npz (zip) archive")
    try:
        with np.load(f, allow_pickle=False) as npz:
            names = set(npz.files)
            arrays = {k: npz[k] for k in members if k in names}
    except (ValueError, *_UNREADABLE) as exc:
        raise ValueError(f"unreadable ({type(exc).__name__}: {exc})") from None
    missing, extra = sorted(set(members) - names), sorted(names - set(members))
    if missing or extra:
        raise ValueError(f"it holds the arrays {sorted(names)}: "
                         + (f"{missing} missing" if missing else f"{extra} unexpected"))
    raw = sorted(k for k, v in arrays.items() if not isinstance(v, np.ndarray))
    if raw:                              # a member stored without .npy: bytes, not an array
        raise ValueError(f"{raw[0]!r} is not a .npy array")
    return _json_object(arrays.pop("meta")), arrays


def _json_object(arr: np.ndarray) -> dict:
    """The JSON object stored as a 0-d string array."""
    if arr.dtype.kind != "U" or arr.shape != ():
        raise ValueError(f"meta is a {arr.dtype} array of shape {arr.shape}, not a JSON text")
    try:
        meta = json.loads(str(arr))
    except json.JSONDecodeError as exc:
        raise ValueError(f"meta is not JSON ({exc})") from None
    except RecursionError:
        raise ValueError("meta is JSON nested too deeply") from None
    if not isinstance(meta, dict):
        raise ValueError("meta is not a JSON object")
    return meta


def finite_real(meta: dict, key: str, lo: float, lo_allowed: bool) -> float:
    """meta[key], checked (:func:`boundfit.checks.real_number`): a finite number >= lo
    (> lo unless ``lo_allowed``)."""
    return checks.real_number(key, meta[key], lo, strict=not lo_allowed)
