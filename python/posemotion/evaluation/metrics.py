"""Pose-error metrics: rotation and translation error, ADD, ADD-S, 2D projection, MSSD, MSPD,
recall and BOP's average recall.

Units: metres and degrees (MSPD in pixels). Every pose passes ``posemotion.validate_pose``
(4x4 rigid, rotation projected onto SO(3)); model points must be a finite ``(N, 3)``
array in the object frame (metres); ``K`` a 3x3 pinhole matrix. Bad input raises
``ValueError`` naming the argument.

Definitions:

* ADD (Hinterstoisser et al., ACCV 2012): mean over model points x of
  ``|| T_est x - T_gt x ||``; the pose counts as correct when ADD <= 0.1 * diameter.
* ADD-S (same paper, for symmetric objects): mean over x of the distance from
  ``T_est x`` to the *closest* point of ``T_gt X``.
* 2D projection error (Brachmann et al., CVPR 2016): mean over x of the pixel distance
  between the projections of ``T_est x`` and ``T_gt x``; correct below 5 px.
* MSSD and MSPD (Hodan et al., "BOP challenge 2019/2020", ECCV workshops 2020):
  ``min over symmetries S of max over x`` of the 3D distance ``|| T_est x - T_gt S x ||``
  (MSSD) or the 2D distance of the projections with ``K`` (MSPD, pixels). The identity is
  always one of the symmetries.
* Recall at a threshold is the fraction of errors strictly below it (BOP convention;
  a missing estimate is an infinite error). BOP's average recall is the mean recall over
  its thresholds: 0.05..0.5 of the diameter for MSSD, 5..50 px (times width/640) for MSPD,
  and for VSD (:mod:`~posemotion.evaluation.vsd`) the mean over the 10 x 10 pairs of a
  misalignment tolerance tau and a correctness threshold theta, both 0.05..0.5.
* BOP's AR of a data set is the mean of AR_VSD, AR_MSSD and AR_MSPD, each a recall over all
  instances of all objects (an object with more instances weighs more); without depth
  images VSD is not computable and :func:`bop_average_recall` averages what is given.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Dict, Iterable, Mapping, Optional, Sequence, Union

import numpy as np

from .. import _core
from .._util import subsample_evenly
from ..geometry import project, rigid_inverse, rotation_angle_deg, transform_points, validate_intrinsics, validate_pose

__all__ = [
    "rotation_error_deg",
    "translation_error",
    "add",
    "add_s",
    "proj_2d",
    "mssd",
    "mspd",
    "add_correct",
    "recall",
    "average_recall",
    "vsd_recalls",
    "vsd_average_recall",
    "bop_average_recall",
    "recall_table",
    "RecallTable",
    "BOP_MSSD_THRESHOLDS",
    "BOP_VSD_THRESHOLDS",
    "PROJ_2D_THRESHOLD_PX",
    "PROJ_2D_LOOSE_THRESHOLD_PX",
    "bop_mspd_thresholds",
]

#: MSSD thresholds of the BOP challenge, as fractions of the object diameter.
BOP_MSSD_THRESHOLDS = np.arange(1, 11) * 0.05

#: VSD correctness thresholds theta of the BOP challenge (VSD is a fraction of pixels).
BOP_VSD_THRESHOLDS = np.arange(1, 11) * 0.05

#: The 2D projection criterion: mean reprojection error below 5 pixels (Brachmann et al. 2016).
PROJ_2D_THRESHOLD_PX = 5.0
#: A looser 2D projection criterion (10 pixels), often quoted for RGB-only methods in clutter.
PROJ_2D_LOOSE_THRESHOLD_PX = 10.0


def bop_mspd_thresholds(image_width: int = 640) -> np.ndarray:
    """MSPD thresholds of the BOP challenge in pixels: 5, 10, ..., 50 times width / 640."""
    if not image_width > 0:
        raise ValueError(f"image_width: expected a positive width, got {image_width}")
    return np.arange(1, 11) * 5.0 * image_width / 640.0


# ----------------------------------------------------------------------------- validation


def _pose(T, name: str) -> np.ndarray:
    arr = np.asarray(T, dtype=float)
    if arr.shape != (4, 4):
        raise ValueError(f"{name}: expected a 4x4 pose, got shape {arr.shape}")
    return validate_pose(arr, name)


def _points(points, name: str = "points") -> np.ndarray:
    try:
        arr = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected an (N, 3) array of numbers") from None
    if arr.ndim != 2 or arr.shape[1] != 3:
        raise ValueError(f"{name}: expected an (N, 3) array, got shape {arr.shape}")
    if arr.shape[0] == 0:
        raise ValueError(f"{name}: no points")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}: contains NaN or infinite values")
    return arr


def _symmetries(symmetries) -> np.ndarray:
    """(M, 4, 4) rigid transforms, the identity first."""
    eye = np.eye(4)[None]
    if symmetries is None:
        return eye
    arr = np.asarray(symmetries, dtype=float)
    if arr.size == 0:
        return eye
    if arr.shape == (4, 4):
        arr = arr[None]
    if arr.ndim != 3 or arr.shape[1:] != (4, 4):
        raise ValueError(f"symmetries: expected a list of 4x4 transforms, got shape {arr.shape}")
    checked = np.stack([validate_pose(S, f"symmetries[{i}]") for i, S in enumerate(arr)])
    return np.concatenate([eye, checked])


# ----------------------------------------------------------------------------- pose errors


def rotation_error_deg(T_est, T_gt) -> float:
    """Angle of ``R_est^T R_gt`` in degrees, in [0, 180] (``geometry.rotation_angle``)."""
    return rotation_angle_deg(_pose(T_est, "T_est"), _pose(T_gt, "T_gt"))


def translation_error(T_est, T_gt) -> float:
    """Euclidean distance between the two translations (metres)."""
    return float(np.linalg.norm(_pose(T_est, "T_est")[:3, 3] - _pose(T_gt, "T_gt")[:3, 3]))


def add(T_est, T_gt, points) -> float:
    """Average distance of model points (ADD), metres."""
    X = _points(points)
    diff = transform_points(_pose(T_est, "T_est"), X) - transform_points(_pose(T_gt, "T_gt"), X)
    return float(np.linalg.norm(diff, axis=1).mean())


def add_s(T_est, T_gt, points, max_points: Optional[int] = None) -> float:
    """Average closest-point distance (ADD-S), metres.

    Nearest neighbours come from a k-d tree (``_core.nearest_distances``), so every model
    point counts. ``max_points`` limits the points to an even subsample (the same points
    serve as queries and as targets, so a perfect estimate still scores exactly 0).
    """
    X = _points(points)
    if max_points is not None:
        if isinstance(max_points, bool) or not isinstance(max_points, (int, np.integer)) or max_points <= 0:
            raise ValueError(f"max_points: expected a positive integer, got {max_points!r}")
        X = subsample_evenly(X, int(max_points))
    # Both sets in the ground-truth object frame: distances are invariant under T_gt.
    Q = transform_points(rigid_inverse(_pose(T_gt, "T_gt")) @ _pose(T_est, "T_est"), X)
    return float(_core.nearest_distances(Q, X).mean())


def proj_2d(T_est, T_gt, points, K) -> float:
    """Mean pixel distance between the projections of the model points at the two poses
    (Brachmann et al., CVPR 2016). Raises ``ValueError`` when a point lies at or behind the
    camera under ``T_gt``; ``inf`` when that happens under the estimate."""
    X = _points(points)
    Km = validate_intrinsics(K)
    T_gt_checked = _pose(T_gt, "T_gt")
    if np.any(transform_points(T_gt_checked, X)[:, 2] <= 0):
        raise ValueError("T_gt: model points lie at or behind the camera (z <= 0); cannot project")
    T = _pose(T_est, "T_est")
    if np.any(transform_points(T, X)[:, 2] <= 0):
        return float("inf")
    return float(np.linalg.norm(project(X, T, Km) - project(X, T_gt_checked, Km), axis=1).mean())


def mssd(T_est, T_gt, points, symmetries=None) -> float:
    """Maximum symmetry-aware surface distance (BOP), metres."""
    X = _points(points)
    # In the ground-truth frame: || T_est x - T_gt S x || = || T_gt^-1 T_est x - S x ||.
    Q = transform_points(rigid_inverse(_pose(T_gt, "T_gt")) @ _pose(T_est, "T_est"), X)
    S = _symmetries(symmetries)
    SX = np.matmul(X[None], S[:, :3, :3].transpose(0, 2, 1)) + S[:, None, :3, 3]  # (M, N, 3)
    SX -= Q[None]
    return float(np.sqrt(np.einsum("mni,mni->mn", SX, SX).max(axis=1).min()))


def mspd(T_est, T_gt, points, K, symmetries=None) -> float:
    """Maximum symmetry-aware projection distance (BOP), pixels.

    Raises ``ValueError`` when a model point lies at or behind the camera under the
    ground-truth pose; returns ``inf`` when that happens under the estimate (its
    projection is undefined, the estimate is wrong).
    """
    X = _points(points)
    Km = validate_intrinsics(K)
    gt_poses = _pose(T_gt, "T_gt")[None] @ _symmetries(symmetries)
    gt = np.einsum("mij,nj->mni", gt_poses[:, :3, :3], X) + gt_poses[:, None, :3, 3]
    if np.any(gt[..., 2] <= 0):
        raise ValueError("T_gt: model points lie at or behind the camera (z <= 0); cannot project")
    T = _pose(T_est, "T_est")
    if np.any(transform_points(T, X)[:, 2] <= 0):
        return float("inf")
    uv_est = project(X, T, Km)
    uv_gt = np.stack([project(X, G, Km) for G in gt_poses])
    return float(np.linalg.norm(uv_gt - uv_est[None], axis=2).max(axis=1).min())


# ----------------------------------------------------------------------------- recall


def add_correct(err, diameter, threshold: float = 0.1):
    """ADD/ADD-S criterion: ``err <= threshold * diameter`` (Hinterstoisser et al. 2012).

    ``err`` may be a number or an array (``inf``/``nan`` count as not correct); returns a
    bool or a bool array.
    """
    d = float(diameter)
    if not (np.isfinite(d) and d > 0):
        raise ValueError(f"diameter: expected a positive finite number, got {diameter}")
    if not (np.isfinite(threshold) and threshold > 0):
        raise ValueError(f"threshold: expected a positive fraction, got {threshold}")
    e = np.asarray(err, dtype=float)
    ok = np.nan_to_num(e, nan=np.inf) <= threshold * d
    return bool(ok) if ok.ndim == 0 else ok


def _errors(errors, name: str = "errors") -> np.ndarray:
    e = np.asarray(errors, dtype=float).ravel()
    if np.any(e < 0):
        raise ValueError(f"{name}: errors must be non-negative")
    return np.nan_to_num(e, nan=np.inf)


def recall(errors, thresholds) -> np.ndarray:
    """Fraction of ``errors`` strictly below each threshold (empty errors: recall 0)."""
    e = _errors(errors)
    t = np.atleast_1d(np.asarray(thresholds, dtype=float))
    if t.ndim != 1 or t.size == 0 or np.any(~np.isfinite(t)) or np.any(t <= 0):
        raise ValueError(f"thresholds: expected positive finite numbers, got {t.tolist()}")
    if e.size == 0:
        return np.zeros(t.size)
    return (e[None, :] < t[:, None]).mean(axis=1)


def average_recall(errors, thresholds) -> float:
    """BOP's average recall: the mean of ``recall(errors, thresholds)``."""
    return float(recall(errors, thresholds).mean())


def vsd_recalls(errors, thresholds=BOP_VSD_THRESHOLDS) -> np.ndarray:
    """Recall of VSD errors ``(N instances, T taus)`` at each correctness threshold theta:
    a ``(T, len(thresholds))`` array, entry ``[i, j]`` the fraction of instances whose
    error at tau ``i`` is strictly below theta ``j`` (no instances: recall 0)."""
    e = np.asarray(errors, dtype=float)
    if e.ndim != 2:
        raise ValueError(f"errors: expected an (instances, taus) array, got shape {e.shape}")
    if np.any(e < 0):
        raise ValueError("errors: errors must be non-negative")
    return np.stack([recall(e[:, i], thresholds) for i in range(e.shape[1])]) if e.shape[1] else np.zeros((0, 0))


def vsd_average_recall(errors, thresholds=BOP_VSD_THRESHOLDS) -> float:
    """BOP's AR_VSD: the mean of :func:`vsd_recalls` over every (tau, theta) pair."""
    r = vsd_recalls(errors, thresholds)
    if r.size == 0:
        raise ValueError("errors: no misalignment tolerance (zero columns)")
    return float(r.mean())


def bop_average_recall(ar_vsd: Optional[float], ar_mssd: float, ar_mspd: float) -> float:
    """BOP's AR: the mean of AR_VSD, AR_MSSD and AR_MSPD (Hodan et al. 2020). ``ar_vsd`` None
    or NaN (no depth images) averages AR_MSSD and AR_MSPD only."""
    parts = [ar_mssd, ar_mspd]
    if ar_vsd is not None and np.isfinite(ar_vsd):
        parts.append(ar_vsd)
    return float(np.mean(parts))


@dataclass
class RecallTable:
    """Recall per object at each threshold (absolute units, or fractions of the diameter)."""

    thresholds: np.ndarray
    recalls: Dict[int, np.ndarray]
    counts: Dict[int, int]
    relative_to_diameter: bool
    metric: str = "error"

    def average_recall(self) -> Dict[int, float]:
        return {k: float(v.mean()) for k, v in self.recalls.items()}

    def overall(self) -> np.ndarray:
        """Recall over all instances of all objects (weighted by instance count)."""
        n = sum(self.counts.values())
        if n == 0:
            return np.zeros(len(self.thresholds))
        total = np.zeros(len(self.thresholds))
        for k in self.recalls:
            total += self.recalls[k] * self.counts[k]
        return total / n

    def to_text(self) -> str:
        unit = "xd" if self.relative_to_diameter else ""
        head = ["object", "n"] + [f"<{t:g}{unit}" for t in self.thresholds] + ["AR"]
        rows = [
            [str(k), str(self.counts[k])] + [f"{r:.3f}" for r in v] + [f"{v.mean():.3f}"]
            for k, v in sorted(self.recalls.items())
        ]
        allr = self.overall()
        rows.append(["all", str(sum(self.counts.values()))] + [f"{r:.3f}" for r in allr] + [f"{allr.mean():.3f}"])
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]

        def fmt(cells):
            return "  ".join(c.rjust(w) for c, w in zip(cells, widths))

        return "\n".join([f"recall of {self.metric}", fmt(head), *map(fmt, rows)])


def recall_table(
    errors: Mapping[int, Iterable[float]],
    thresholds: Union[Sequence[float], np.ndarray] = BOP_MSSD_THRESHOLDS,
    diameters: Optional[Mapping[int, float]] = None,
    metric: str = "error",
) -> RecallTable:
    """Recall per object over ``thresholds``.

    ``errors`` maps an object id to its per-instance errors (``inf`` for a missed
    instance). With ``diameters`` the thresholds are fractions of each object's diameter
    (BOP's MSSD convention); otherwise they are absolute (pixels for MSPD). Recall counts
    errors strictly below a threshold, as BOP does; ``add_correct`` is the inclusive ADD test.
    """
    t = np.atleast_1d(np.asarray(thresholds, dtype=float))
    recalls, counts = {}, {}
    for obj, errs in errors.items():
        e = _errors(list(errs), f"errors[{obj}]")
        scale = 1.0
        if diameters is not None:
            if obj not in diameters:
                raise ValueError(f"diameters: no diameter for object {obj}")
            scale = float(diameters[obj])
            if not (np.isfinite(scale) and scale > 0):
                raise ValueError(f"diameters[{obj}]: expected a positive number, got {scale}")
        recalls[obj] = recall(e, t * scale)
        counts[obj] = int(e.size)
    return RecallTable(t, recalls, counts, diameters is not None, metric)
