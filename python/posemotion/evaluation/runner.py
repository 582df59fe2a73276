"""Evaluation runner: run a pose estimator over a data set and score it per object.

``evaluate(dataset, estimator)`` runs ``estimator.estimate(color, depth, K)`` on every
frame (timing each call), matches the returned hypotheses to the ground truth (per object,
highest score first) and scores every annotated instance with the metrics of
``posemotion.metrics``: ADD, or ADD-S for objects whose ``models_info`` lists symmetries,
with the 10 %-of-diameter criterion (Hinterstoisser et al., ACCV 2012); rotation and
translation errors; BOP's MSSD and MSPD with their average recalls (Hodan et al., 2020).
A missed instance counts as wrong (infinite error) in every recall; the medians are over
the instances that received an estimate.

On frames with a depth image every instance also gets BOP's VSD at the 10 misalignment
tolerances (:mod:`~posemotion.evaluation.vsd`; the model mesh comes from the data set's
``model_path``), and the 2D projection error (Brachmann et al., CVPR 2016) beside ADD(-S).

Matching: per image and object, the hypotheses are taken highest score first, one per
annotated instance in annotation order; so, as in BOP, only the best-scored ``n`` estimates
of an object with ``n`` instances count. (BOP's toolkit assigns them to instances by the
error under each threshold; for objects with one instance per image, as in LINEMOD-Occluded,
the two agree.)

:func:`evaluate_results` scores estimates read from a BOP results file
(:func:`~posemotion.evaluation.bop_results.read_bop_results`) in the same way, with the
times the file gives.

The data set is anything iterable over :class:`posemotion.datasets.Frame` with
``models_info`` and ``model_points(obj_id)`` (``BopScene``, ``BearingFrame``).
"""

from __future__ import annotations

import inspect
import logging
import math
import time
from typing import (
    Any,
    Callable,
    Dict,
    Iterable,
    List,
    Optional,
    Sequence,
    TextIO,
    Tuple,
    Union,
)

import numpy as np

from .._util import progress_bar, subsample_evenly
from ..geometry import project
from ..io.mesh import Mesh
from . import metrics
from .bop_results import BopEstimate, scene_id_of
from .datasets import Frame
from .hypotheses import Hypothesis, OracleEstimator, PoseEstimator, _estimate_fn, _object_id, as_hypothesis
from .results import EvaluationResult, InstanceResult, ObjectSummary
from .vsd import BOP_VSD_DELTA_MM, BOP_VSD_TAUS, vsd

__all__ = [
    "PoseEstimator",
    "Hypothesis",
    "InstanceResult",
    "ObjectSummary",
    "EvaluationResult",
    "evaluate",
    "evaluate_results",
    "OracleEstimator",
]

MM = 1e-3  # metres per millimetre (BOP's models are in millimetres)

log = logging.getLogger(__name__)


def _origin_in_box(T: np.ndarray, K: np.ndarray, box) -> bool:
    if box is None:
        return True  # no box annotated: a hypothesis of the right object counts
    if T[2, 3] <= 0:
        return False
    u, v = project(np.zeros((1, 3)), T, K)[0]
    x, y, w, h = box
    return x <= u <= x + w and y <= v <= y + h


#: What the scorer gets per frame: the raw hypotheses and the seconds they took (NaN: unknown).
_Source = Callable[[Frame], Tuple[Sequence[Any], float]]


def evaluate(
    dataset: Iterable[Frame],
    estimator: Union[PoseEstimator, Callable[..., Sequence[Any]]],
    objects: Optional[Sequence[int]] = None,
    progress: Optional[bool] = None,
    add_threshold: float = 0.1,
    min_visib_fract: float = 0.0,
    max_model_points: int = 2000,
    stream: Optional[TextIO] = None,
    compute_vsd: bool = True,
    known_instances: bool = False,
) -> EvaluationResult:
    """Run ``estimator`` on every frame of ``dataset`` and score it (see the module doc).

    ``objects`` restricts the evaluation to those object ids; ``progress`` shows a bar on
    stderr (``None``: only on a terminal); instances with a visible fraction below
    ``min_visib_fract`` are skipped (BOP uses 0.1); model points are sub-sampled
    deterministically to ``max_model_points`` for the point-based metrics; ``compute_vsd``
    renders VSD on frames with depth (two renders per instance).

    ``known_instances``: BOP's task since 2019. The estimator is told which objects each
    frame shows and how often: ``estimate(color, depth, K, targets={obj_id: count})`` over
    the annotated instances of the evaluated objects (a frame without any is skipped).
    """
    estimate = _estimate_fn(estimator)
    if known_instances and not _takes_targets(estimate):
        raise ValueError("estimator: known_instances needs estimate(color, depth, K, targets={obj_id: count})")
    wanted = None if objects is None else {_object_id(o, "objects") for o in objects}

    def run(frame: Frame) -> Tuple[Sequence[Any], float]:
        start = time.perf_counter()
        if known_instances:
            targets: Dict[int, int] = {}
            for gt in frame.gt:
                if wanted is None or gt.obj_id in wanted:
                    targets[gt.obj_id] = targets.get(gt.obj_id, 0) + 1
            raw = estimate(frame.color, frame.depth, frame.K, targets=targets) if targets else []
        else:
            raw = estimate(frame.color, frame.depth, frame.K)
        elapsed = time.perf_counter() - start
        log.debug("image %d: estimated in %.1f ms", frame.image_id, 1e3 * elapsed)
        return raw, elapsed

    return _score(
        dataset, run, objects, progress, add_threshold, min_visib_fract, max_model_points, stream, compute_vsd
    )


def _takes_targets(fn: Callable[..., Any]) -> bool:
    try:
        params = inspect.signature(fn).parameters.values()
    except (TypeError, ValueError):  # no signature to read (a compiled callable): let it try
        return True
    return any(p.name == "targets" or p.kind is inspect.Parameter.VAR_KEYWORD for p in params)


def evaluate_results(
    dataset: Iterable[Frame],
    estimates: Sequence[BopEstimate],
    objects: Optional[Sequence[int]] = None,
    progress: Optional[bool] = None,
    add_threshold: float = 0.1,
    min_visib_fract: float = 0.0,
    max_model_points: int = 2000,
    stream: Optional[TextIO] = None,
    compute_vsd: bool = True,
) -> EvaluationResult:
    """Score estimates made elsewhere (e.g. read from a BOP results file) on ``dataset``.

    The estimates of the data set's scene are used (:func:`~.bop_results.scene_id_of`; when
    every estimate has one scene id, that one); an image without estimates counts as missed.
    Frame times are the file's (NaN where it says -1). The other arguments are as in
    :func:`evaluate`.
    """
    scenes = sorted({int(e.scene_id) for e in estimates})
    scene = scene_id_of(dataset)
    if len(scenes) == 1 and scenes[0] != scene:
        log.info("results: every estimate is of scene %d; scoring them on %s", scenes[0], dataset)
        scene = scenes[0]
    elif scenes and scene not in scenes:
        raise ValueError(f"results: no estimate of scene {scene} (the file has scenes {scenes})")
    by_image: Dict[int, List[BopEstimate]] = {}
    for e in estimates:
        if int(e.scene_id) == scene:
            by_image.setdefault(int(e.im_id), []).append(e)
    images = set(getattr(dataset, "image_ids", by_image))
    unknown = sorted(set(by_image) - images)
    if unknown:
        log.warning("results: %d image ids are not in the data set (e.g. %d); ignored", len(unknown), unknown[0])

    def replay(frame: Frame) -> Tuple[Sequence[Any], float]:
        mine = by_image.get(frame.image_id, [])
        times = [e.time_s for e in mine if math.isfinite(e.time_s)]
        hyps = [Hypothesis(e.obj_id, e.T_cam_obj, e.score) for e in mine]
        return hyps, (times[0] if times else math.nan)

    return _score(
        dataset, replay, objects, progress, add_threshold, min_visib_fract, max_model_points, stream, compute_vsd
    )


def _model_mesh(dataset: Any, obj: int) -> Optional[Mesh]:
    """The data set's mesh of an object in metres (BOP meshes are in millimetres), or None."""
    where = getattr(dataset, "model_path", None)
    if where is None:
        return None
    path = where(obj) if callable(where) else where
    return Mesh.load(path, scale=MM)


def _score(
    dataset: Iterable[Frame],
    source: _Source,
    objects: Optional[Sequence[int]],
    progress: Optional[bool],
    add_threshold: float,
    min_visib_fract: float,
    max_model_points: int,
    stream: Optional[TextIO],
    compute_vsd: bool,
) -> EvaluationResult:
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
    scene_id = scene_id_of(dataset)
    points: Dict[int, np.ndarray] = {}
    symmetries: Dict[int, np.ndarray] = {}
    diameters: Dict[int, float] = {}
    meshes: Dict[int, Optional[Mesh]] = {}

    def model(obj: int):
        if obj not in points:
            if obj not in info:
                raise ValueError(f"dataset: object {obj} has no entry in models_info")
            points[obj] = subsample_evenly(dataset.model_points(obj), int(max_model_points))  # type: ignore[attr-defined]
            symmetries[obj] = info[obj].symmetry_transforms()
            diameters[obj] = info[obj].diameter
        return points[obj], symmetries[obj], info[obj]

    def mesh_of(obj: int) -> Optional[Mesh]:
        if obj not in meshes:
            meshes[obj] = _model_mesh(dataset, obj)
            if meshes[obj] is None:
                log.warning("object %d: the data set has no mesh; VSD not computed", obj)
        return meshes[obj]

    bar = progress_bar(len(dataset), "evaluate", stream=stream, enabled=progress)  # type: ignore[arg-type]
    instances: List[InstanceResult] = []
    estimates: List[BopEstimate] = []
    frame_times: Dict[int, float] = {}
    frames_per_object: Dict[int, List[int]] = {o: [] for o in selected}
    width = 640
    vsd_time_s = 0.0
    vsd_pairs = 0
    try:
        for frame in dataset:
            width = frame.color.shape[1]
            raw, elapsed = source(frame)
            frame_times[frame.image_id] = elapsed
            if raw is None:
                raw = []
            try:
                raw = list(raw)
            except TypeError:
                raise ValueError(f"estimator: returned {type(raw).__name__}, expected a list of hypotheses") from None
            hyps = [as_hypothesis(h, f"estimator: image {frame.image_id}, hypothesis {i}") for i, h in enumerate(raw)]
            estimates += [BopEstimate(scene_id, frame.image_id, h.obj_id, h.score, h.T_cam_obj, elapsed) for h in hyps]
            hyps.sort(key=lambda h: -h.score)
            used = [False] * len(hyps)
            seen = set()
            with_vsd = compute_vsd and frame.depth is not None
            for gt in frame.gt:
                if gt.obj_id not in selected:
                    continue
                if gt.visib_fract is not None and gt.visib_fract < min_visib_fract:
                    continue
                if gt.obj_id not in seen:
                    frames_per_object[gt.obj_id].append(frame.image_id)
                    seen.add(gt.obj_id)
                X, syms, obj_info = model(gt.obj_id)
                mesh = mesh_of(gt.obj_id) if with_vsd else None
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
                            math.inf,
                            tuple([1.0] * len(BOP_VSD_TAUS)) if mesh is not None else (),
                        )
                    )
                    continue
                used[pick] = True
                T = hyps[pick].T_cam_obj
                err = (metrics.add_s if obj_info.is_symmetric else metrics.add)(T, gt.T_cam_obj, X)
                vsd_errors: Tuple[float, ...] = ()
                if mesh is not None and frame.depth is not None:
                    start = time.perf_counter()
                    vsd_errors = tuple(
                        float(v)
                        for v in vsd(T, gt.T_cam_obj, mesh, frame.K, frame.depth, obj_info.diameter, BOP_VSD_TAUS)
                    )
                    vsd_time_s += time.perf_counter() - start
                    vsd_pairs += 1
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
                        proj_2d_px=metrics.proj_2d(T, gt.T_cam_obj, X, frame.K),
                        vsd=vsd_errors,
                    )
                )
            bar.update()
    finally:
        bar.close()
    if vsd_pairs:
        log.info(
            "VSD: %d pose pairs rendered (delta %g mm), %.1f ms per pair",
            vsd_pairs,
            BOP_VSD_DELTA_MM,
            1e3 * vsd_time_s / vsd_pairs,
        )
    for obj in selected:
        if obj in info:
            diameters.setdefault(obj, info[obj].diameter)
    return EvaluationResult(
        instances,
        frame_times,
        diameters,
        width,
        add_threshold,
        {o: f for o, f in frames_per_object.items()},
        estimates,
    )
