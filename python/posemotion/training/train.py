"""Model-based training: one LINEMOD template set per rendered view of a mesh (report 3.4).

``train_object(detector, mesh, class_id, K, size, views)`` renders every pose of ``views``
(``(N, 4, 4)`` ``T_cam_obj``, e.g. from :func:`posemotion.sample_views`) with the mesh's
vertex colours and the renderer's headlight shading (what the colour-gradient and
colour-name modalities see), and adds a template set with that pose to ``detector``. The
pose is stored *inside* the template set (``det.template_info(tid)["T_cam_obj"]``), so ids
and poses can never get out of step, also after ``save``/``load``; a view that yields too
few features (object seen edge-on, too small) is skipped and reported, never silently
shifting the poses of the views after it (a known bug of the ROS implementation, which kept
poses in a separate list).

Rendering and feature extraction run in C++ (``cpp/training/train_views``) on all cores with
the GIL released: each thread renders a view and trains its template set, and the sets are
appended in view order, so the detector gets the same templates whatever the thread count.
Python only hands over batches of ``batch`` views (for the progress bar).
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, TextIO, Tuple

import numpy as np

from .. import _core
from .._util import progress_bar
from ..io.mesh import Mesh

__all__ = ["TrainResult", "check_training_args", "train_object", "PAD_PX"]

log = logging.getLogger(__name__)

# Rendered crops are padded with this many background pixels so that the silhouette's
# gradients (the strongest features of a texture-less object) see the background: Sobel on
# a tight crop would replicate the object's border pixels instead.
PAD_PX = 6


@dataclass
class TrainResult:
    """What ``train_object`` did: ``template_ids[i]`` is the id of view ``view_index[i]``;
    ``skipped`` lists ``(view index, reason)`` of the views that gave no template set."""

    class_id: str
    template_ids: List[int] = field(default_factory=list)
    view_index: List[int] = field(default_factory=list)
    skipped: List[Tuple[int, str]] = field(default_factory=list)
    seconds: float = 0.0

    @property
    def added(self) -> int:
        return len(self.template_ids)

    @property
    def rate(self) -> float:
        """Template sets added per second of wall time."""
        return self.added / self.seconds if self.seconds > 0 else float("nan")

    def __repr__(self) -> str:
        return (
            f"TrainResult(class_id={self.class_id!r}, added={self.added}, skipped={len(self.skipped)}, "
            f"seconds={self.seconds:.2f}, rate={self.rate:.0f}/s)"
        )


def _check_views(views) -> np.ndarray:
    V = np.asarray(views, dtype=np.float64)
    if V.ndim == 2 and V.shape == (4, 4):
        V = V[None]
    if V.ndim != 3 or V.shape[1:] != (4, 4):
        raise ValueError(f"views: expected an (N, 4, 4) array of T_cam_obj, got shape {V.shape}")
    if len(V) == 0:
        raise ValueError("views: empty (no pose to train)")
    if not np.all(np.isfinite(V)):
        raise ValueError("views: poses contain NaN or infinity")
    if np.any(V[:, 2, 3] <= 0):
        bad = int(np.argmax(V[:, 2, 3] <= 0))
        raise ValueError(f"views: pose {bad} puts the object origin behind the camera (z <= 0)")
    return V


def check_training_args(detector, mesh, class_id, K, views, batch, threads) -> Tuple[np.ndarray, np.ndarray]:
    """The checks of :func:`train_object` on its arguments (ValueError naming the argument);
    returns ``K`` and the views as float64 arrays."""
    if not isinstance(mesh, Mesh):
        raise ValueError(f"mesh: expected a posemotion.Mesh, got {type(mesh).__name__}")
    if not isinstance(class_id, str) or not class_id:
        raise ValueError(f"class_id: expected a non-empty string, got {class_id!r}")
    if not hasattr(detector, "add_template"):
        raise ValueError(f"detector: expected a posemotion.linemod.Detector, got {type(detector).__name__}")
    if views is None:
        raise ValueError("views: required (e.g. posemotion.sample_views(...))")
    K = np.asarray(K, dtype=np.float64)
    if K.shape != (3, 3) or not np.all(np.isfinite(K)) or K[0, 0] <= 0 or K[1, 1] <= 0:
        raise ValueError(f"K: expected a finite 3x3 camera matrix with positive focal lengths, got {K!r}")
    if isinstance(batch, bool) or int(batch) != batch or batch < 1:
        raise ValueError(f"batch: expected a positive integer, got {batch!r}")
    if isinstance(threads, bool) or int(threads) != threads or threads < 0:
        raise ValueError(f"threads: expected a non-negative integer (0: all cores), got {threads!r}")
    V = _check_views(views)
    for i, T in enumerate(V):  # every pose, before the first batch adds anything
        _core.validate_pose(T, f"views[{i}]")
    return K, V


def train_object(
    detector,
    mesh: Mesh,
    class_id: str,
    K,
    size: Sequence[int] = (640, 480),
    views=None,
    *,
    batch: int = 128,
    threads: int = 0,
    progress: Optional[bool] = None,
    stream: Optional[TextIO] = None,
) -> TrainResult:
    """Render ``mesh`` at every pose of ``views`` and add one template set per view to
    ``detector`` (a :class:`posemotion.linemod.Detector`) under ``class_id``.

    ``K``: 3x3 intrinsics of the rendering camera (normally the one that will see the
    object), ``size = (width, height)``. The depth image (uint16 mm) is passed as well, so
    the ``depth_normal`` modality works and every feature stores its depth (eq. 3.26).
    Views that yield too few features are skipped (see ``TrainResult.skipped``).
    ``threads``: render + feature threads (0: all cores); the templates do not depend on it.
    ``batch``: views per C++ call (the progress bar advances between calls).
    ``progress``: a bar on stderr (``None``: only on a terminal).
    """
    import time

    K, V = check_training_args(detector, mesh, class_id, K, views, batch, threads)
    size = (int(size[0]), int(size[1]))
    result = TrainResult(class_id)
    bar = progress_bar(len(V), f"train {class_id}", stream=stream, enabled=progress)
    start = time.perf_counter()

    threads = int(threads)
    for lo in range(0, len(V), batch):
        ids, reasons = _core.train_views(
            detector,
            mesh.renderer,
            class_id,
            K,
            size,
            V[lo : lo + batch],
            threads=threads,
            pad_px=PAD_PX,
            auto_cull=True,
        )
        for j, (tid, reason) in enumerate(zip(ids, reasons)):
            if tid < 0:
                result.skipped.append((lo + j, reason))
            else:
                result.template_ids.append(int(tid))
                result.view_index.append(lo + j)
        bar.update(len(ids))
    bar.close()
    result.seconds = time.perf_counter() - start
    log.debug(
        "%s: %d templates from %d views in %.2f s (%d skipped)",
        class_id,
        len(result.template_ids),
        len(V),
        result.seconds,
        len(result.skipped),
    )
    return result
