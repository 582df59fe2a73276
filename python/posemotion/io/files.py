"""Reading small text files (JSON) with errors that name the file, and writing any file
atomically."""

from __future__ import annotations

import json
import os
import tempfile
from pathlib import Path
from typing import Union

__all__ = ["load_json", "write_atomically"]

PathLike = Union[str, "os.PathLike[str]"]


def write_atomically(path: PathLike, data: Union[str, bytes]) -> Path:
    """Write ``data`` (text as UTF-8, or bytes) to ``path`` through a temporary file in the
    same directory, flushed to the disk and renamed over ``path``: a reader sees the old file
    or the whole new one, never a partial write. Creates missing parent directories; returns
    the path. ``ValueError`` for a path with a NUL byte or one that is a directory."""
    p = Path(path)
    if "\0" in str(p):
        raise ValueError(f"path: file name {str(p)!r} holds a NUL byte")
    if p.is_dir():
        raise ValueError(f"{p}: is a directory, not a file")
    payload = data.encode("utf-8") if isinstance(data, str) else bytes(data)
    p.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(payload)
            fh.flush()
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, p)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return p


def load_json(path: Union[str, "os.PathLike[str]"]):
    """The parsed JSON of ``path``; ``ValueError`` naming the file when it is missing or malformed."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{p}: no such file")
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{p}: malformed JSON ({exc})") from None
