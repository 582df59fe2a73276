"""Scoring one frame: its hypotheses matched to its ground truth, every instance scored.

:class:`FrameScorer` holds what scoring needs besides the frame (the data set's models, the
selected objects, the thresholds) and fills its caches of model points and meshes on first
use, in whichever process it runs: in the caller's for an in-process evaluation, once per
worker on Dask (the scorer is scattered there once; its caches are not shipped). A frame's
:class:`FrameScore` is the same wherever it was computed, so the runner can assemble
frames scored anywhere, in any order, or read back from a frame log.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Set, Tuple

import numpy as np

from .._util import subsample_evenly
from ..geometry import project
from ..io.mesh import Mesh
from . import metrics
from .bop_results import BopEstimate
from .datasets import Frame
from .hypotheses import as_hypothesis
from .results import InstanceResult
from .vsd import BOP_VSD_TAUS, vsd

__all__ = ["FrameScore", "FrameScorer"]

log = logging.getLogger(__name__)

MM = 1e-3  # metres per millimetre (BOP's models are in millimetres)


@dataclass
class FrameScore:
    """Everything one frame adds to an :class:`~.results.EvaluationResult`."""

    image_id: int
    time_s: float  # seconds the estimator took on the frame (NaN: unknown)
    width: int  # image width, pixels (BOP's MSPD thresholds scale with it)
    instances: List[InstanceResult] = field(default_factory=list)
    estimates: List[BopEstimate] = field(default_factory=list)
    objects: List[int] = field(default_factory=list)  # evaluated objects with an instance here
    vsd_time_s: float = 0.0  # seconds spent rendering VSD on the frame
    vsd_pairs: int = 0  # pose pairs VSD was computed for


def _origin_in_box(T: np.ndarray, K: np.ndarray, box) -> bool:
    if box is None:
        return True  # no box annotated: a hypothesis of the right object counts
    if T[2, 3] <= 0:
        return False
    u, v = project(np.zeros((1, 3)), T, K)[0]
    x, y, w, h = box
    return x <= u <= x + w and y <= v <= y + h


def _model_mesh(dataset: Any, obj: int) -> Optional[Mesh]:
    """The data set's mesh of an object in metres (BOP meshes are in millimetres), or None."""
    where = getattr(dataset, "model_path", None)
    if where is None:
        return None
    path = where(obj) if callable(where) else where
    return Mesh.load(path, scale=MM)


class FrameScorer:
    """``scorer(frame, raw_hypotheses, time_s) -> FrameScore`` (the module doc); the matching
    and metrics are those of :func:`~posemotion.evaluation.runner.evaluate`."""

    def __init__(
        self,
        dataset: Any,
        selected: Set[int],
        scene_id: int,
        add_threshold: float,
        min_visib_fract: float,
        max_model_points: int,
        compute_vsd: bool,
    ):
        self.dataset = dataset
        self.info = dataset.models_info
        self.selected = set(selected)
        self.scene_id = int(scene_id)
        self.add_threshold = float(add_threshold)
        self.min_visib_fract = float(min_visib_fract)
        self.max_model_points = int(max_model_points)
        self.compute_vsd = bool(compute_vsd)
        self._clear_caches()

    def _clear_caches(self) -> None:
        self._points: Dict[int, np.ndarray] = {}
        self._symmetries: Dict[int, np.ndarray] = {}
        self._meshes: Dict[int, Optional[Mesh]] = {}

    def __getstate__(self) -> Dict[str, Any]:
        state = dict(self.__dict__)
        for cache in ("_points", "_symmetries", "_meshes"):
            state.pop(cache)
        return state

    def __setstate__(self, state: Dict[str, Any]) -> None:
        self.__dict__.update(state)
        self._clear_caches()

    def model(self, obj: int):
        """Sub-sampled model points (metres), symmetry transforms and ``ModelInfo`` of ``obj``."""
        if obj not in self._points:
            if obj not in self.info:
                raise ValueError(f"dataset: object {obj} has no entry in models_info")
            self._points[obj] = subsample_evenly(self.dataset.model_points(obj), self.max_model_points)
            self._symmetries[obj] = self.info[obj].symmetry_transforms()
        return self._points[obj], self._symmetries[obj], self.info[obj]

    def mesh(self, obj: int) -> Optional[Mesh]:
        if obj not in self._meshes:
            self._meshes[obj] = _model_mesh(self.dataset, obj)
            if self._meshes[obj] is None:
                log.warning("object %d: the data set has no mesh; VSD not computed", obj)
        return self._meshes[obj]

    def __call__(self, frame: Frame, raw: Optional[Sequence[Any]], elapsed: float) -> FrameScore:
        out = FrameScore(int(frame.image_id), float(elapsed), int(frame.color.shape[1]))
        if raw is None:
            raw = []
        try:
            raw = list(raw)
        except TypeError:
            raise ValueError(f"estimator: returned {type(raw).__name__}, expected a list of hypotheses") from None
        hyps = [as_hypothesis(h, f"estimator: image {frame.image_id}, hypothesis {i}") for i, h in enumerate(raw)]
        out.estimates = [
            BopEstimate(self.scene_id, frame.image_id, h.obj_id, h.score, h.T_cam_obj, elapsed) for h in hyps
        ]
        hyps.sort(key=lambda h: -h.score)
        used = [False] * len(hyps)
        with_vsd = self.compute_vsd and frame.depth is not None
        for gt in frame.gt:
            if gt.obj_id not in self.selected:
                continue
            if gt.visib_fract is not None and gt.visib_fract < self.min_visib_fract:
                continue
            if gt.obj_id not in out.objects:
                out.objects.append(gt.obj_id)
            X, syms, obj_info = self.model(gt.obj_id)
            mesh = self.mesh(gt.obj_id) if with_vsd else None
            metric = "ADD-S" if obj_info.is_symmetric else "ADD"
            pick = next((i for i, h in enumerate(hyps) if not used[i] and h.obj_id == gt.obj_id), None)
            if pick is None:
                out.instances.append(_missed(frame.image_id, gt, metric, elapsed, mesh is not None))
                continue
            used[pick] = True
            T = hyps[pick].T_cam_obj
            err = (metrics.add_s if obj_info.is_symmetric else metrics.add)(T, gt.T_cam_obj, X)
            vsd_errors: Tuple[float, ...] = ()
            if mesh is not None and frame.depth is not None:
                start = time.perf_counter()
                vsd_errors = tuple(
                    float(v) for v in vsd(T, gt.T_cam_obj, mesh, frame.K, frame.depth, obj_info.diameter, BOP_VSD_TAUS)
                )
                out.vsd_time_s += time.perf_counter() - start
                out.vsd_pairs += 1
            out.instances.append(
                InstanceResult(
                    image_id=frame.image_id,
                    obj_id=gt.obj_id,
                    found=True,
                    detected=_origin_in_box(T, frame.K, gt.bbox_obj),
                    metric=metric,
                    add_error=err,
                    correct=metrics.add_correct(err, obj_info.diameter, self.add_threshold),
                    # Symmetric objects: the smallest error over the model's symmetries (a spin
                    # about an axis of revolution is invisible).
                    rotation_error_deg=min(metrics.rotation_error_deg(T @ S, gt.T_cam_obj) for S in syms),
                    translation_error=metrics.translation_error(T, gt.T_cam_obj),
                    mssd=metrics.mssd(T, gt.T_cam_obj, X, syms),
                    mspd=metrics.mspd(T, gt.T_cam_obj, X, frame.K, syms),
                    score=hyps[pick].score,
                    visib_fract=gt.visib_fract,
                    time_s=elapsed,
                    proj_2d_px=metrics.proj_2d(T, gt.T_cam_obj, X, frame.K),
                    vsd=vsd_errors,
                )
            )
        return out


def _missed(image_id: int, gt: Any, metric: str, elapsed: float, with_vsd: bool) -> InstanceResult:
    """An annotated instance no hypothesis was assigned to: wrong under every metric."""
    return InstanceResult(
        image_id,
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
        math.inf,
        tuple([1.0] * len(BOP_VSD_TAUS)) if with_vsd else (),
    )
