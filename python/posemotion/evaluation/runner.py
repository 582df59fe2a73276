"""Evaluation runner: run a pose estimator over a data set and score it per object.

``evaluate(dataset, estimator)`` runs ``estimator.estimate(color, depth, K)`` on every
frame (timing each call), matches the returned hypotheses to the ground truth (per object,
highest score first) and scores every annotated instance with the metrics of
``posemotion.metrics``: ADD, or ADD-S for objects whose ``models_info`` lists symmetries,
with the 10 %-of-diameter criterion (Hinterstoisser et al., ACCV 2012); rotation and
translation errors; BOP's MSSD and MSPD with their average recalls (Hodan et al., 2020).
A missed instance counts as wrong (infinite error) in every recall; the medians are over
the instances that received an estimate.

The data set is anything iterable over :class:`posemotion.datasets.Frame` with
``models_info`` and ``model_points(obj_id)`` (``BopScene``, ``BearingFrame``).
"""

from __future__ import annotations

import hashlib
import logging
import math
import time
from dataclasses import dataclass
from typing import Any, Callable, Dict, Iterable, List, Optional, Protocol, Sequence, TextIO, Union, runtime_checkable

import numpy as np

from .._util import progress_bar, subsample_evenly
from ..geometry import project, validate_pose
from . import metrics
from .datasets import Frame
from .results import EvaluationResult, InstanceResult, ObjectSummary

__all__ = [
    "PoseEstimator",
    "Hypothesis",
    "InstanceResult",
    "ObjectSummary",
    "EvaluationResult",
    "evaluate",
    "OracleEstimator",
]

log = logging.getLogger(__name__)


@runtime_checkable
class PoseEstimator(Protocol):
    """What ``evaluate`` runs: hypotheses for one RGB(-D) frame.

    Each hypothesis has ``obj_id`` (or ``class_id``: an int, or a string ending in the
    object number such as ``"obj_000005"``), ``T_cam_obj`` (4x4, metres) and ``score``
    (higher is better). A plain callable ``f(color, depth, K)`` works as well.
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


def _estimate_fn(estimator) -> Callable[[np.ndarray, Optional[np.ndarray], np.ndarray], Sequence[Any]]:
    if hasattr(estimator, "estimate") and callable(estimator.estimate):
        return estimator.estimate
    if callable(estimator):
        return estimator
    raise ValueError(f"estimator: {type(estimator).__name__} has no estimate(color, depth, K) and is not callable")


def _origin_in_box(T: np.ndarray, K: np.ndarray, box) -> bool:
    if box is None:
        return True  # no box annotated: a hypothesis of the right object counts
    if T[2, 3] <= 0:
        return False
    u, v = project(np.zeros((1, 3)), T, K)[0]
    x, y, w, h = box
    return x <= u <= x + w and y <= v <= y + h


def evaluate(
    dataset: Iterable[Frame],
    estimator: Union[PoseEstimator, Callable[..., Sequence[Any]]],
    objects: Optional[Sequence[int]] = None,
    progress: Optional[bool] = None,
    add_threshold: float = 0.1,
    min_visib_fract: float = 0.0,
    max_model_points: int = 2000,
    stream: Optional[TextIO] = None,
) -> EvaluationResult:
    """Run ``estimator`` on every frame of ``dataset`` and score it (see the module doc).

    ``objects`` restricts the evaluation to those object ids; ``progress`` shows a bar on
    stderr (``None``: only on a terminal); instances with a visible fraction below
    ``min_visib_fract`` are skipped (BOP uses 0.1); model points are sub-sampled
    deterministically to ``max_model_points`` for the point-based metrics.
    """
    estimate = _estimate_fn(estimator)
    if not (isinstance(max_model_points, (int, np.integer)) and max_model_points > 0):
        raise ValueError(f"max_model_points: expected a positive integer, got {max_model_points!r}")
    if not (0 < add_threshold < 10):
        raise ValueError(f"add_threshold: expected a fraction of the diameter, got {add_threshold}")
    if not (0 <= min_visib_fract <= 1):
        raise ValueError(f"min_visib_fract: expected a fraction in [0, 1], got {min_visib_fract}")
    info = dataset.models_info  # type: ignore[attr-defined]
    known = getattr(dataset, "objects", sorted(info))
    if objects is not None:
        objects = [_object_id(o, "objects") for o in objects]
        unknown = [o for o in objects if o not in known]
        if unknown:
            raise ValueError(f"objects: {unknown} not annotated in the data set (it has {list(known)})")
    selected = set(objects) if objects is not None else set(known)
    points: Dict[int, np.ndarray] = {}
    symmetries: Dict[int, np.ndarray] = {}
    diameters: Dict[int, float] = {}

    def model(obj: int):
        if obj not in points:
            if obj not in info:
                raise ValueError(f"dataset: object {obj} has no entry in models_info")
            points[obj] = subsample_evenly(dataset.model_points(obj), int(max_model_points))  # type: ignore[attr-defined]
            symmetries[obj] = info[obj].symmetry_transforms()
            diameters[obj] = info[obj].diameter
        return points[obj], symmetries[obj], info[obj]

    bar = progress_bar(len(dataset), "evaluate", stream=stream, enabled=progress)  # type: ignore[arg-type]
    instances: List[InstanceResult] = []
    frame_times: Dict[int, float] = {}
    frames_per_object: Dict[int, List[int]] = {o: [] for o in selected}
    width = 640
    try:
        for frame in dataset:
            width = frame.color.shape[1]
            start = time.perf_counter()
            raw = estimate(frame.color, frame.depth, frame.K)
            elapsed = time.perf_counter() - start
            frame_times[frame.image_id] = elapsed
            log.debug("image %d: estimated in %.1f ms", frame.image_id, 1e3 * elapsed)
            if raw is None:
                raw = []
            try:
                raw = list(raw)
            except TypeError:
                raise ValueError(f"estimator: returned {type(raw).__name__}, expected a list of hypotheses") from None
            hyps = [as_hypothesis(h, f"estimator: image {frame.image_id}, hypothesis {i}") for i, h in enumerate(raw)]
            hyps.sort(key=lambda h: -h.score)
            used = [False] * len(hyps)
            seen = set()
            for gt in frame.gt:
                if gt.obj_id not in selected:
                    continue
                if gt.visib_fract is not None and gt.visib_fract < min_visib_fract:
                    continue
                if gt.obj_id not in seen:
                    frames_per_object[gt.obj_id].append(frame.image_id)
                    seen.add(gt.obj_id)
                X, syms, obj_info = model(gt.obj_id)
                metric = "ADD-S" if obj_info.is_symmetric else "ADD"
                pick = next((i for i, h in enumerate(hyps) if not used[i] and h.obj_id == gt.obj_id), None)
                if pick is None:
                    instances.append(
                        InstanceResult(
                            frame.image_id,
                            gt.obj_id,
                            False,
                            False,
                            metric,
                            math.inf,
                            False,
                            math.nan,
                            math.nan,
                            math.inf,
                            math.inf,
                            math.nan,
                            gt.visib_fract,
                            elapsed,
                        )
                    )
                    continue
                used[pick] = True
                T = hyps[pick].T_cam_obj
                err = (metrics.add_s if obj_info.is_symmetric else metrics.add)(T, gt.T_cam_obj, X)
                instances.append(
                    InstanceResult(
                        image_id=frame.image_id,
                        obj_id=gt.obj_id,
                        found=True,
                        detected=_origin_in_box(T, frame.K, gt.bbox_obj),
                        metric=metric,
                        add_error=err,
                        correct=metrics.add_correct(err, obj_info.diameter, add_threshold),
                        # Symmetric objects: the smallest error over the model's symmetries (a spin
                        # about an axis of revolution is invisible).
                        rotation_error_deg=min(metrics.rotation_error_deg(T @ S, gt.T_cam_obj) for S in syms),
                        translation_error=metrics.translation_error(T, gt.T_cam_obj),
                        mssd=metrics.mssd(T, gt.T_cam_obj, X, syms),
                        mspd=metrics.mspd(T, gt.T_cam_obj, X, frame.K, syms),
                        score=hyps[pick].score,
                        visib_fract=gt.visib_fract,
                        time_s=elapsed,
                    )
                )
            bar.update()
    finally:
        bar.close()
    for obj in selected:
        if obj in info:
            diameters.setdefault(obj, info[obj].diameter)
    return EvaluationResult(
        instances, frame_times, diameters, width, add_threshold, {o: f for o, f in frames_per_object.items()}
    )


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

    def estimate(self, color: np.ndarray, depth: Optional[np.ndarray], K: np.ndarray) -> List[Hypothesis]:
        frame = self._gt.get(_frame_key(color))
        if frame is None:
            return []
        out = []
        for gt in frame.gt:
            T = gt.T_cam_obj if self.perturb is None else self.perturb(frame.image_id, gt.obj_id, gt.T_cam_obj)
            if T is not None:
                out.append(Hypothesis(gt.obj_id, T, 1.0))
        return out
