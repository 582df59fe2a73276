"""Running an evaluation's frames: in-process one after the other, or as Dask tasks.

Either way every frame is estimated and scored by the same :class:`FrameJob` (so a frame's
score does not depend on where it ran), written to the frame log as soon as it is known,
and counted on the progress bar when it completes; frames already in the log are not run
again. A frame that raises is recorded with its scene and image id and the others go on;
the caller raises :class:`~.frame_log.FramesFailed` at the end.

On Dask (:mod:`posemotion._distributed`) the job, with the estimator and its trained
detector, the data set object and the scorer, is scattered to each worker once; a task is
the index of one frame, whose images the worker reads itself. The results come back in the
order they finish and are put in frame order by the caller.
"""

from __future__ import annotations

import functools
import logging
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from .._distributed import run_tasks
from .datasets import Frame
from .frame_log import FrameFailure, FrameLog, error_line
from .scoring import FrameScore, FrameScorer

__all__ = ["FrameJob", "FrameRun", "run_frames"]

log = logging.getLogger(__name__)

#: What a job asks per frame: the raw hypotheses and the seconds they took (NaN: unknown).
Source = Callable[[Frame], Tuple[Sequence[Any], float]]


class FrameJob:
    """Estimate and score one frame: ``job.run(frame) -> FrameScore``."""

    def __init__(self, dataset: Any, source: Source, scorer: FrameScorer):
        self.dataset = dataset
        self.source = source
        self.scorer = scorer

    def run(self, frame: Frame) -> FrameScore:
        raw, elapsed = self.source(frame)
        return self.scorer(frame, raw, elapsed)


def _frame_task(job: FrameJob, index: int) -> FrameScore:
    """One Dask task: the ``index``-th frame of the job's data set, read on the worker."""
    return job.run(job.dataset[index])


class FrameRun:
    """The outcome: ``order`` (image ids in data-set order), ``scores`` by image id (every
    scored frame, the log's included), ``failures`` in frame order."""

    def __init__(self) -> None:
        self.order: List[int] = []
        self.scores: Dict[int, FrameScore] = {}
        self.failures: List[FrameFailure] = []
        self.first_error: Optional[BaseException] = None  # of the first frame to fail


def _image_ids(dataset: Any) -> Optional[List[int]]:
    ids = getattr(dataset, "image_ids", None)
    return None if ids is None else [int(i) for i in ids]


def run_frames(job: FrameJob, scene_id: int, frames_log: Optional[FrameLog], bar: Any, client: Any = None) -> FrameRun:
    """Every frame of ``job.dataset`` not yet in ``frames_log``, in-process (``client`` None)
    or on the Dask client; ``bar.update()`` per completed frame (module doc)."""
    run = FrameRun()
    if frames_log is not None:
        run.scores.update(frames_log.read())
    dataset = job.dataset
    ids = _image_ids(dataset)
    indexable = hasattr(dataset, "__getitem__") and hasattr(dataset, "__len__")
    if client is not None and not indexable:
        raise ValueError(
            f"dataset: frames run on Dask are read by index; {type(dataset).__name__} has no len() and [index]"
        )
    if client is not None or (ids is not None and indexable and run.scores):
        if ids is None:  # an indexable data set without image_ids: read the ids from its frames
            ids = [int(dataset[i].image_id) for i in range(len(dataset))]
        run.order = ids
        todo = [i for i, image_id in enumerate(ids) if image_id not in run.scores]
        bar.update(len(ids) - len(todo))
        if client is None:
            for i in todo:
                _run_one(job, functools.partial(dataset.__getitem__, i), ids[i], scene_id, run, frames_log, bar)
        else:
            workers = len(client.scheduler_info().get("workers", {}))
            log.info("evaluating %d frames on Dask (%d workers now)", len(todo), workers)
            names = [f"posemotion-frame-{scene_id}-{ids[i]}" for i in todo]
            for k, score, exc in run_tasks(client, _frame_task, job, todo, names):
                _record(run, ids[todo[k]], scene_id, score, exc, frames_log, bar)
    else:
        for frame in dataset:
            run.order.append(int(frame.image_id))
            if frame.image_id in run.scores:
                bar.update()
                continue
            _run_one(job, functools.partial(_given, frame), int(frame.image_id), scene_id, run, frames_log, bar)
    position = {image_id: k for k, image_id in enumerate(run.order)}
    run.failures.sort(key=lambda f: position.get(f.image_id, 0))
    return run


def _given(frame: Frame) -> Frame:
    return frame


def _run_one(
    job: FrameJob,
    get_frame: Callable[[], Frame],
    image_id: int,
    scene_id: int,
    run: FrameRun,
    frames_log: Optional[FrameLog],
    bar: Any,
) -> None:
    try:
        score: Optional[FrameScore] = job.run(get_frame())
        exc: Optional[BaseException] = None
    except Exception as error:  # recorded with the frame's ids; the caller raises FramesFailed
        score, exc = None, error
    _record(run, image_id, scene_id, score, exc, frames_log, bar)


def _record(
    run: FrameRun,
    image_id: int,
    scene_id: int,
    score: Optional[FrameScore],
    exc: Optional[BaseException],
    frames_log: Optional[FrameLog],
    bar: Any,
) -> None:
    if exc is not None or score is None:
        failure = FrameFailure(int(scene_id), int(image_id), error_line(exc) if exc else "no result")
        log.warning("scene %d image %d failed: %s", failure.scene_id, failure.image_id, failure.error)
        log.debug("scene %d image %d: the traceback", scene_id, image_id, exc_info=exc)
        run.failures.append(failure)
        if run.first_error is None:
            run.first_error = exc
    else:
        run.scores[image_id] = score
        if frames_log is not None:
            frames_log.append(score)
    bar.update()
