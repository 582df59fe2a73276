"""Small helpers shared by every layer: argument checks with errors that name the argument,
an even subsample, and a terminal progress bar (tqdm). Nothing here knows about poses or images."""

from __future__ import annotations

import math
import numbers
import sys
from typing import Optional, TextIO

import numpy as np

__all__ = ["as_count", "as_floats", "as_positive", "progress_bar", "subsample_evenly"]


def as_count(value, name: str, minimum: int = 1) -> int:
    """``value`` as an int >= ``minimum`` (bools and non-integral numbers are rejected)."""
    ok = isinstance(value, (numbers.Integral, numbers.Real)) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or int(value) != value or value < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")
    return int(value)


def as_positive(value, name: str, unit: str = "") -> float:
    """``value`` as a finite float > 0; ``unit`` goes into the error text."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool)
    if not ok or not math.isfinite(value) or value <= 0:
        what = f"a positive number{' in ' + unit if unit else ''}"
        raise ValueError(f"{name}: expected {what}, got {value!r}")
    return float(value)


def as_floats(values, name: str) -> np.ndarray:
    """A non-empty 1-D float64 array of finite values from a number or a sequence."""
    if isinstance(values, numbers.Real) and not isinstance(values, bool):
        values = [values]
    try:
        arr = np.asarray(list(values), dtype=np.float64)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a sequence of numbers, got {values!r}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name}: needs at least one value")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: values must be finite, got {arr}")
    return arr


def subsample_evenly(items: np.ndarray, max_items: int) -> np.ndarray:
    """At most ``max_items`` rows of ``items``, evenly spread over its order (deterministic)."""
    if len(items) <= max_items:
        return items
    return items[np.linspace(0, len(items) - 1, max_items).astype(int)]


def progress_bar(total: int, label: str = "", stream: Optional[TextIO] = None, enabled: Optional[bool] = None):
    """A tqdm progress bar on ``stream`` (default stderr) with ``update(n)`` and ``close()``;
    ``enabled=None`` shows it only when the stream is a terminal."""
    from tqdm import tqdm

    stream = stream if stream is not None else sys.stderr
    if enabled is None:
        enabled = bool(getattr(stream, "isatty", lambda: False)())
    return tqdm(
        total=max(int(total), 0), desc=label, file=stream, disable=not enabled, mininterval=0.1, dynamic_ncols=True
    )
