"""Training several objects into one detector, in-process or as Dask tasks.

``train_objects(detector, {class_id: mesh, ...}, K, size, views)`` trains the objects one
after the other with :func:`~.train.train_object`, or, with ``workers=N`` or
``scheduler=ADDRESS`` (:mod:`posemotion._distributed`), one Dask task per object: each
task trains its object into an empty detector with the settings of ``detector`` (what the
tasks share, that empty detector, ``K`` and the views, is scattered to the workers once)
and sends it back; the parts are merged into ``detector`` in the order the objects were
given (``Detector.merge``). A template set depends only on the detector's settings, the
mesh, the camera and the view, so the merged detector is the one the in-process run gives,
byte for byte in its saved file.
"""

from __future__ import annotations

import logging
from typing import Any, List, Mapping, Optional, Sequence, TextIO, Tuple, Union

from .._distributed import dask_client, run_tasks, worker_threads
from .._util import progress_bar
from ..io.mesh import Mesh
from .train import TrainResult, check_training_args, train_object

__all__ = ["train_objects"]

log = logging.getLogger(__name__)


class _Shared:
    """What every object's task needs: the empty detector to copy, the camera and the views."""

    def __init__(self, detector, K, size, views, batch: int, threads: int):
        self.detector = detector
        self.K = K
        self.size = size
        self.views = views
        self.batch = batch
        self.threads = threads


def _train_task(shared: _Shared, item: Tuple[str, Mesh]):
    """One Dask task: ``item``'s object trained into a fresh detector, returned with its result."""
    class_id, mesh = item
    part = shared.detector.copy(templates=False)
    threads = shared.threads or worker_threads(0)  # 0: the worker's threads, not every core
    result = train_object(
        part, mesh, class_id, shared.K, shared.size, shared.views, batch=shared.batch, threads=threads, progress=False
    )
    return part, result


def _objects(objects) -> List[Tuple[str, Mesh]]:
    items = list(objects.items()) if isinstance(objects, Mapping) else list(objects)
    if not items:
        raise ValueError("objects: expected at least one (class_id, mesh)")
    out = []
    for k, item in enumerate(items):
        if not (isinstance(item, tuple) and len(item) == 2):
            raise ValueError(f"objects: entry {k} is not a (class_id, mesh) pair")
        class_id, mesh = item
        if not isinstance(class_id, str) or not class_id:
            raise ValueError(f"objects: entry {k} has class_id {class_id!r}, expected a non-empty string")
        if not isinstance(mesh, Mesh):
            raise ValueError(f"objects: {class_id!r} has a {type(mesh).__name__}, expected a posemotion.Mesh")
        out.append((class_id, mesh))
    names = [c for c, _ in out]
    twice = sorted({c for c in names if names.count(c) > 1})
    if twice:
        raise ValueError(f"objects: class ids given twice: {twice}")
    return out


def train_objects(
    detector,
    objects: Union[Mapping[str, Mesh], Sequence[Tuple[str, Mesh]]],
    K,
    size: Sequence[int] = (640, 480),
    views=None,
    *,
    batch: int = 128,
    threads: int = 0,
    progress: Optional[bool] = None,
    stream: Optional[TextIO] = None,
    workers: Optional[int] = None,
    scheduler: Any = None,
) -> List[TrainResult]:
    """Train every object of ``objects`` (``{class_id: Mesh}`` or ``(class_id, Mesh)`` pairs)
    into ``detector`` over the same ``views``; returns one :class:`TrainResult` per object,
    in order, with the template ids the sets have in ``detector``.

    ``K``, ``size``, ``views``, ``batch`` and ``threads`` are as in
    :func:`~.train.train_object` (on a Dask worker ``threads=0`` means the worker's threads).
    ``workers`` / ``scheduler``: one Dask task per object (module doc; needs
    ``pip install "posemotion[distributed]"``); ``progress`` then counts trained objects.
    When a task fails, ``detector`` is left as it was and the error names the object.
    """
    items = _objects(objects)
    with dask_client(workers, scheduler) as client:
        if client is None:
            return [
                train_object(
                    detector, mesh, cid, K, size, views, batch=batch, threads=threads, progress=progress, stream=stream
                )
                for cid, mesh in items
            ]
        # train_object's checks here, before anything is shipped
        for cid, mesh in items:
            K, V = check_training_args(detector, mesh, cid, K, views, batch, threads)
        if not hasattr(detector, "merge"):
            raise ValueError(f"detector: expected a posemotion.linemod.Detector, got {type(detector).__name__}")
        size = (int(size[0]), int(size[1]))
        shared = _Shared(detector.copy(templates=False), K, size, V, batch, threads)
        parts: List[Any] = [None] * len(items)
        errors: List[Tuple[int, BaseException]] = []
        bar = progress_bar(len(items), "train", stream=stream, enabled=progress)
        try:
            names = [f"posemotion-train-{cid}" for cid, _ in items]
            for k, part, exc in run_tasks(client, _train_task, shared, items, names):
                if exc is not None:
                    errors.append((k, exc))
                else:
                    parts[k] = part
                bar.update()
        finally:
            bar.close()
    if errors:
        k, exc = min(errors, key=lambda e: e[0])
        raise ValueError(f"objects: training {items[k][0]!r} failed: {str(exc).splitlines()[0]}") from exc
    results = []
    for (cid, _), (part, result) in zip(items, parts):
        offset = detector.num_templates()
        detector.merge(part)
        result.template_ids = [offset + t for t in result.template_ids]
        log.debug("%s: %d template sets merged (ids from %d)", cid, result.added, offset)
        results.append(result)
    return results
