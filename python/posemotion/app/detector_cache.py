"""Trained detectors cached on disk, keyed by everything that shapes their templates.

Training renders hundreds to thousands of views; the recipes train once and load the
detector from ``$POSEMOTION_CACHE`` (default ``~/.cache/posemotion``) afterwards. The key
hashes the training settings, the camera matrix and the bytes of every mesh file, so a
change of any of them trains anew. A corrupt cache file is trained over.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
from pathlib import Path
from typing import Callable, Optional, Sequence, Union

import numpy as np

from ..linemod import Detector

__all__ = ["cache_key", "cached_detector", "default_cache_dir"]

log = logging.getLogger(__name__)


def default_cache_dir() -> Path:
    """``$POSEMOTION_CACHE`` or ``~/.cache/posemotion``."""
    env = os.environ.get("POSEMOTION_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "posemotion"


def cache_key(settings: dict, K: np.ndarray, mesh_paths: Sequence[os.PathLike]) -> str:
    """16 hex digits of SHA-256 over the settings (as sorted JSON), K and the mesh files."""
    h = hashlib.sha256(json.dumps(settings, sort_keys=True).encode())
    h.update(np.asarray(K, dtype=np.float64).tobytes())
    for p in mesh_paths:
        h.update(Path(p).read_bytes())
    return h.hexdigest()[:16]


def cached_detector(
    name: str,
    settings: dict,
    K: np.ndarray,
    mesh_paths: Sequence[os.PathLike],
    train: Callable[[], Detector],
    cache_dir: Optional[Union[str, os.PathLike]] = None,
) -> Detector:
    """The detector cached as ``{name}-{key}.pmlm`` in ``cache_dir``, or ``train()``'s, saved there."""
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    path = cache / f"{name}-{cache_key(settings, K, mesh_paths)}.pmlm"
    if path.is_file():
        try:
            det = Detector.load(str(path))
            log.debug("templates read from the cache: %s", path)
            return det
        except ValueError as exc:  # corrupt or from an older format: train again below
            log.warning("cached templates unreadable, training again: %s", str(exc).splitlines()[0])
    else:
        log.info("no cached templates for %s; training (saved to %s)", name, path)
    det = train()
    cache.mkdir(parents=True, exist_ok=True)
    det.save(str(path))  # atomic: a temporary file renamed over the path
    return det
