"""Reading small text files (JSON) with errors that name the file."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Union

__all__ = ["load_json"]


def load_json(path: Union[str, "os.PathLike[str]"]):
    """The parsed JSON of ``path``; ``ValueError`` naming the file when it is missing or malformed."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{p}: no such file")
    try:
        return json.loads(p.read_text(encoding="utf-8"))
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ValueError(f"{p}: malformed JSON ({exc})") from None
