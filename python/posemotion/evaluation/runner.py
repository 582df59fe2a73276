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

Where frames run (:mod:`posemotion._distributed`): by default in the calling process, one
after the other; ``workers=N`` starts a local Dask cluster of N worker processes,
``scheduler="tcp://host:8786"`` (or a ``distributed.Client``) uses an existing one. On Dask
the estimator (with its detector), the data set and the scorer are shipped to every worker
once; each frame is a task, read and scored on its worker, and the results are assembled in
frame order: the same instances, estimates and tables as in-process (only the measured
times differ, as between any two runs). The estimator must then pickle (``PoseEstimator``,
the command line's estimator and plain functions do) and the data set be indexable
(``len`` and ``[i]``). ``frames=PATH`` keeps a frame log (:mod:`~.frame_log`): each frame's
score is written when it completes, and a re-run with the same file evaluates only the
frames missing from it. A frame that raises does not stop the others: when all have run,
:class:`~.frame_log.FramesFailed` names the failed frames' scene and image ids.
"""

from __future__ import annotations

import inspect
import logging
import math
import os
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

from .._distributed import check_engine, dask_client
from .._util import progress_bar
from .bop_results import BopEstimate, scene_id_of
from .datasets import Frame
from .frame_log import FrameLog, FramesFailed
from .frame_runner import FrameJob, run_frames
from .hypotheses import Hypothesis, OracleEstimator, PoseEstimator, _estimate_fn, _object_id
from .results import EvaluationResult, InstanceResult, ObjectSummary
from .scoring import FrameScorer
from .vsd import BOP_VSD_DELTA_MM

__all__ = [
    "PoseEstimator",
    "Hypothesis",
    "InstanceResult",
    "ObjectSummary",
    "EvaluationResult",
    "FramesFailed",
    "evaluate",
    "evaluate_results",
    "OracleEstimator",
]

log = logging.getLogger(__name__)

PathLike = Union[str, "os.PathLike[str]"]


class _EstimatorSource:
    """Runs the estimator on a frame and times the call (picklable, for Dask workers)."""

    def __init__(self, estimate: Callable[..., Sequence[Any]], known_instances: bool, wanted: Optional[set]):
        self.estimate = estimate
        self.known_instances = known_instances
        self.wanted = wanted

    def __call__(self, frame: Frame) -> Tuple[Sequence[Any], float]:
        start = time.perf_counter()
        if self.known_instances:
            targets: Dict[int, int] = {}
            for gt in frame.gt:
                if self.wanted is None or gt.obj_id in self.wanted:
                    targets[gt.obj_id] = targets.get(gt.obj_id, 0) + 1
            raw = self.estimate(frame.color, frame.depth, frame.K, targets=targets) if targets else []
        else:
            raw = self.estimate(frame.color, frame.depth, frame.K)
        elapsed = time.perf_counter() - start
        log.debug("image %d: estimated in %.1f ms", frame.image_id, 1e3 * elapsed)
        return raw, elapsed


class _Replay:
    """The estimates of a results file for a frame, with the file's time (NaN: unknown)."""

    def __init__(self, by_image: Dict[int, List[BopEstimate]]):
        self.by_image = by_image

    def __call__(self, frame: Frame) -> Tuple[Sequence[Any], float]:
        mine = self.by_image.get(frame.image_id, [])
        times = [e.time_s for e in mine if math.isfinite(e.time_s)]
        hyps = [Hypothesis(e.obj_id, e.T_cam_obj, e.score) for e in mine]
        return hyps, (times[0] if times else math.nan)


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
    *,
    frames: Optional[PathLike] = None,
    workers: Optional[int] = None,
    scheduler: Any = None,
) -> EvaluationResult:
    """Run ``estimator`` on every frame of ``dataset`` and score it (see the module doc).

    ``objects`` restricts the evaluation to those object ids; ``progress`` shows a bar on
    stderr (``None``: only on a terminal) that counts completed frames; instances with a
    visible fraction below ``min_visib_fract`` are skipped (BOP uses 0.1); model points are
    sub-sampled deterministically to ``max_model_points`` for the point-based metrics;
    ``compute_vsd`` renders VSD on frames with depth (two renders per instance).

    ``known_instances``: BOP's task since 2019. The estimator is told which objects each
    frame shows and how often: ``estimate(color, depth, K, targets={obj_id: count})`` over
    the annotated instances of the evaluated objects (a frame without any is skipped).

    ``frames``: a frame log to write and resume from; ``workers`` / ``scheduler``: run the
    frames on Dask (module doc; needs ``pip install "posemotion[distributed]"``).
    """
    estimate = _estimate_fn(estimator)
    if known_instances and not _takes_targets(estimate):
        raise ValueError("estimator: known_instances needs estimate(color, depth, K, targets={obj_id: count})")
    wanted = None if objects is None else {_object_id(o, "objects") for o in objects}
    source = _EstimatorSource(estimate, bool(known_instances), wanted)
    return _score(
        dataset,
        source,
        objects,
        progress,
        add_threshold,
        min_visib_fract,
        max_model_points,
        stream,
        compute_vsd,
        {"source": "estimator", "known_instances": bool(known_instances)},
        frames,
        workers,
        scheduler,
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
    *,
    frames: Optional[PathLike] = None,
    workers: Optional[int] = None,
    scheduler: Any = None,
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
    return _score(
        dataset,
        _Replay(by_image),
        objects,
        progress,
        add_threshold,
        min_visib_fract,
        max_model_points,
        stream,
        compute_vsd,
        {"source": "results", "results_scene": int(scene)},
        frames,
        workers,
        scheduler,
    )


def _score(
    dataset: Iterable[Frame],
    source: Callable[[Frame], Tuple[Sequence[Any], float]],
    objects: Optional[Sequence[int]],
    progress: Optional[bool],
    add_threshold: float,
    min_visib_fract: float,
    max_model_points: int,
    stream: Optional[TextIO],
    compute_vsd: bool,
    log_settings: Dict[str, Any],
    frames: Optional[PathLike],
    workers: Optional[int],
    scheduler: Any,
) -> EvaluationResult:
    if not (isinstance(max_model_points, (int, np.integer)) and max_model_points > 0):
        raise ValueError(f"max_model_points: expected a positive integer, got {max_model_points!r}")
    if not (0 < add_threshold < 10):
        raise ValueError(f"add_threshold: expected a fraction of the diameter, got {add_threshold}")
    if not (0 <= min_visib_fract <= 1):
        raise ValueError(f"min_visib_fract: expected a fraction in [0, 1], got {min_visib_fract}")
    check_engine(workers, scheduler)
    info = dataset.models_info  # type: ignore[attr-defined]
    known = getattr(dataset, "objects", sorted(info))
    if objects is not None:
        objects = [_object_id(o, "objects") for o in objects]
        unknown = [o for o in objects if o not in known]
        if unknown:
            raise ValueError(f"objects: {unknown} not annotated in the data set (it has {list(known)})")
    selected = set(objects) if objects is not None else set(known)
    scene_id = scene_id_of(dataset)
    scorer = FrameScorer(dataset, selected, scene_id, add_threshold, min_visib_fract, max_model_points, compute_vsd)
    frames_log = None
    if frames is not None:
        settings = {
            "scene_id": int(scene_id),
            "objects": sorted(int(o) for o in selected),
            "add_threshold": float(add_threshold),
            "min_visib_fract": float(min_visib_fract),
            "max_model_points": int(max_model_points),
            "compute_vsd": bool(compute_vsd),
            **log_settings,
        }
        frames_log = FrameLog(frames, settings)
    bar = progress_bar(len(dataset), "evaluate", stream=stream, enabled=progress)  # type: ignore[arg-type]
    try:
        with dask_client(workers, scheduler) as client:
            run = run_frames(FrameJob(dataset, source, scorer), scene_id, frames_log, bar, client)
    finally:
        bar.close()
    if run.failures:
        done = sum(1 for i in run.order if i in run.scores)
        raise FramesFailed(run.failures, done, frames_log.path if frames_log else None) from run.first_error

    instances: List[InstanceResult] = []
    estimates: List[BopEstimate] = []
    frame_times: Dict[int, float] = {}
    frames_per_object: Dict[int, List[int]] = {o: [] for o in selected}
    width = 640
    vsd_time_s = 0.0
    vsd_pairs = 0
    for image_id in run.order:
        score = run.scores[image_id]
        width = score.width
        frame_times[image_id] = score.time_s
        instances += score.instances
        estimates += score.estimates
        for obj in score.objects:
            frames_per_object[obj].append(image_id)
        vsd_time_s += score.vsd_time_s
        vsd_pairs += score.vsd_pairs
    if vsd_pairs:
        log.info(
            "VSD: %d pose pairs rendered (delta %g mm), %.1f ms per pair",
            vsd_pairs,
            BOP_VSD_DELTA_MM,
            1e3 * vsd_time_s / vsd_pairs,
        )
    diameters = {obj: info[obj].diameter for obj in selected if obj in info}
    return EvaluationResult(
        instances,
        frame_times,
        diameters,
        width,
        add_threshold,
        {o: f for o, f in frames_per_object.items()},
        estimates,
    )
