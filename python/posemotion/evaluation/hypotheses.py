"""What an estimator returns and how it is read: the estimator protocol, :class:`Hypothesis`,
:func:`as_hypothesis` (dicts, tuples and objects with ``obj_id``/``class_id``,
``T_cam_obj``, ``score``), and :class:`OracleEstimator`, which returns the ground truth."""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from typing import Any, Callable, Dict, Iterable, List, Optional, Protocol, Sequence, runtime_checkable

import numpy as np

from ..geometry import validate_pose
from .datasets import Frame

__all__ = ["Hypothesis", "OracleEstimator", "PoseEstimator", "as_hypothesis"]


@runtime_checkable
class PoseEstimator(Protocol):
    """What ``evaluate`` runs: hypotheses for one RGB(-D) frame.

    Each hypothesis has ``obj_id`` (or ``class_id``: an int, or a string ending in the
    object number such as ``"obj_000005"``), ``T_cam_obj`` (4x4, metres) and ``score``
    (higher is better). A plain callable ``f(color, depth, K)`` works as well. For
    ``evaluate(..., known_instances=True)`` it also takes ``targets={obj_id: count}``.
    """

    def estimate(self, color: np.ndarray, depth: Optional[np.ndarray], K: np.ndarray) -> Sequence[Any]: ...


@dataclass(frozen=True, eq=False)
class Hypothesis:
    obj_id: int
    T_cam_obj: np.ndarray
    score: float = 1.0


def _object_id(value: Any, where: str) -> int:
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return int(value)
    if isinstance(value, str):
        digits = value[len(value.rstrip("0123456789")) :]
        if digits:
            return int(digits)
    raise ValueError(f"{where}: object id {value!r} is neither an integer nor a name ending in digits")


def as_hypothesis(h: Any, where: str = "hypothesis") -> Hypothesis:
    """Normalise an estimator's output: a Hypothesis-like object, a dict or (obj_id, T, score)."""
    obj: Any
    T: Any
    if isinstance(h, Hypothesis):
        obj, T, score = h.obj_id, h.T_cam_obj, h.score
    elif isinstance(h, dict):
        key = "obj_id" if "obj_id" in h else "class_id"
        if key not in h or "T_cam_obj" not in h:
            raise ValueError(f"{where}: expected keys obj_id (or class_id) and T_cam_obj")
        obj, T, score = h[key], h["T_cam_obj"], h.get("score", 1.0)
    elif isinstance(h, (tuple, list)) and len(h) in (2, 3):
        obj, T, score = h[0], h[1], (h[2] if len(h) == 3 else 1.0)
    else:
        obj = getattr(h, "obj_id", getattr(h, "class_id", None))
        T = getattr(h, "T_cam_obj", None)
        score = getattr(h, "score", 1.0)
        if obj is None or T is None:
            raise ValueError(f"{where}: {type(h).__name__} has no obj_id/class_id or T_cam_obj")
    T = np.asarray(T, dtype=float)
    if T.shape != (4, 4):
        raise ValueError(f"{where}: T_cam_obj must be 4x4, got shape {T.shape}")
    score = float(score)
    if not math.isfinite(score):
        raise ValueError(f"{where}: score must be finite, got {score}")
    return Hypothesis(_object_id(obj, where), validate_pose(T, f"{where} T_cam_obj"), score)


def _estimate_fn(estimator) -> Callable[..., Sequence[Any]]:
    if hasattr(estimator, "estimate") and callable(estimator.estimate):
        return estimator.estimate
    if callable(estimator):
        return estimator
    raise ValueError(f"estimator: {type(estimator).__name__} has no estimate(color, depth, K) and is not callable")


def _frame_key(color: np.ndarray) -> str:
    return hashlib.blake2b(np.ascontiguousarray(color).tobytes(), digest_size=16).hexdigest()


class OracleEstimator:
    """Returns the ground truth of a data set, optionally perturbed: for tests and debugging.

    Frames are recognised by their colour image. ``perturb(image_id, obj_id, T_gt)`` may
    return a different pose, or ``None`` to drop that object.
    """

    def __init__(
        self, dataset: Iterable[Frame], perturb: Optional[Callable[[int, int, np.ndarray], Optional[np.ndarray]]] = None
    ):
        self._gt: Dict[str, Frame] = {}
        for frame in dataset:
            self._gt[_frame_key(frame.color)] = Frame(frame.image_id, np.empty(0), None, frame.K, frame.gt)
        self.perturb = perturb

    def estimate(self, color: np.ndarray, depth: Optional[np.ndarray], K: np.ndarray, targets=None) -> List[Hypothesis]:
        """The frame's ground truth (only the objects of ``targets={obj_id: count}`` if given)."""
        frame = self._gt.get(_frame_key(color))
        if frame is None:
            return []
        out = []
        for gt in frame.gt:
            if targets is not None and gt.obj_id not in targets:
                continue
            T = gt.T_cam_obj if self.perturb is None else self.perturb(frame.image_id, gt.obj_id, gt.T_cam_obj)
            if T is not None:
                out.append(Hypothesis(gt.obj_id, T, 1.0))
        return out
