"""Registration from a rendered board sequence against templates rendered from the mesh.

:func:`registration_experiment` renders an orbit of frames of a mesh standing on a board
(:mod:`~posemotion.calibration.synthetic`), registers them with online learning and no mesh
(virtual origin, depth masks), trains the same number of template sets from the mesh twice
(rendered without the board: from Fibonacci views over the orbit's elevation band at its
distance, and from the very views of the registered sets) and estimates the pose with all
three on other views of the same set-up with the same mesh-free pose step
(:class:`~posemotion.calibration.RegisteredPoseEstimator`: orientation from the set and the
roll, position by eq. 3.26). Rotation errors are angles of ``R_est^T R_true``;
they do not depend on which object frame (virtual origin or model) a detector uses, since
the two differ by a constant rotation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Optional, Tuple

import numpy as np

from ..geometry import rotation_angle_deg
from ..io.mesh import Mesh
from ..linemod import Detector
from ..render import sample_views
from ..training import train_object
from .board import Board
from .estimate import RegisteredPoseEstimator
from .register import Registration, register_frames
from .synthetic import BoardScene, orbit_poses, random_poses

__all__ = ["ExperimentResult", "registration_experiment"]

MODALITIES = ("color_gradient", "depth_normal")


@dataclass
class ExperimentResult:
    """Per-test-view errors (degrees, metres; NaN where nothing matched) of the registered and
    the mesh-trained detectors, and the registration itself."""

    registration: Registration
    n_frames: int
    rotation_deg_registered: np.ndarray
    rotation_deg_mesh: np.ndarray  # Fibonacci views
    rotation_deg_mesh_same: np.ndarray  # the registered sets' views
    position_m_registered: np.ndarray
    position_m_mesh: np.ndarray
    position_m_mesh_same: np.ndarray
    nearest_set_deg: np.ndarray  # angle of each test view's direction to the nearest registered set's
    extra: dict = field(default_factory=dict)

    @staticmethod
    def _median(a: np.ndarray) -> float:
        a = a[np.isfinite(a)]
        return float(np.median(a)) if len(a) else float("nan")

    def summary(self) -> dict:
        r, m = self._median(self.rotation_deg_registered), self._median(self.rotation_deg_mesh)
        m2 = self._median(self.rotation_deg_mesh_same)
        s = self.registration.summary()
        return {
            "frames": self.n_frames,
            "sets_added": s["sets_added"],
            "covered_solid_angle_sr": s["covered_solid_angle_sr"],
            "predicted_error_deg": s["predicted_error_deg"],
            "test_views": len(self.rotation_deg_registered),
            "matched_registered": float(np.isfinite(self.rotation_deg_registered).mean()),
            "matched_mesh": float(np.isfinite(self.rotation_deg_mesh).mean()),
            "median_rotation_deg_registered": r,
            "median_rotation_deg_mesh": m,
            "median_rotation_deg_mesh_same_views": m2,
            "ratio": r / m if m > 0 else float("nan"),
            "ratio_same_views": r / m2 if m2 > 0 else float("nan"),
            "median_position_mm_registered": 1000.0 * self._median(self.position_m_registered),
            "median_position_mm_mesh": 1000.0 * self._median(self.position_m_mesh),
            "median_position_mm_mesh_same_views": 1000.0 * self._median(self.position_m_mesh_same),
            "median_nearest_set_deg": self._median(self.nearest_set_deg),
        }


def _errors(estimator: RegisteredPoseEstimator, frames, truth_key: str, K, threshold: float):
    rot, pos = [], []
    for f in frames:
        T_true = getattr(f, truth_key)
        hyps = estimator.estimate(f.color, f.depth, K, threshold=threshold, max_hypotheses=1)
        if not hyps:
            rot.append(float("nan"))
            pos.append(float("nan"))
            continue
        T = hyps[0].T_cam_obj
        rot.append(rotation_angle_deg(T[:3, :3], T_true[:3, :3]))
        pos.append(float(np.linalg.norm(T[:3, 3] - T_true[:3, 3])))
    return np.array(rot), np.array(pos)


def registration_experiment(
    mesh: Mesh,
    board: Board,
    K,
    *,
    n_frames: int = 120,
    n_test: int = 50,
    t_low: float = 80.0,
    t_high: float = 90.0,
    distance: float = 0.6,
    elevation_deg: Tuple[float, float] = (25.0, 70.0),
    turns: float = 3.0,
    threshold: float = 50.0,
    seed: int = 0,
    progress: Optional[bool] = None,
) -> ExperimentResult:
    """Run the comparison of the module doc; ``threshold`` (percent) is the match threshold
    at test time."""
    scene = BoardScene(mesh, board, K, seed=seed)
    seq = scene.frames(orbit_poses(n_frames, distance, elevation_deg, turns, seed=seed))
    det = Detector(modalities=MODALITIES)
    reg = register_frames(seq, board, K, detector=det, t_low=t_low, t_high=t_high, progress=progress)
    n = max(reg.sets_added, 1)
    det_mesh = Detector(modalities=MODALITIES)
    views = sample_views(n, radius=distance, elevation=elevation_deg) @ scene.T_vo_model
    train_object(det_mesh, mesh, "object", K, scene.size, views, progress=progress)
    det_same = Detector(modalities=MODALITIES)
    same = np.array([f.T_cam_obj for f in reg.frames if f.added]).reshape(-1, 4, 4) @ scene.T_vo_model
    train_object(det_same, mesh, "object", K, scene.size, same, progress=progress)
    test_scene = BoardScene(mesh, board, K, seed=seed + 1)
    test = [test_scene.frame(T) for T in random_poses(n_test, elevation_deg=elevation_deg, seed=seed + 1)]
    rot_r, pos_r = _errors(RegisteredPoseEstimator(det), test, "T_cam_vo", K, threshold)
    rot_m, pos_m = _errors(RegisteredPoseEstimator(det_mesh), test, "T_cam_model", K, threshold)
    rot_s, pos_s = _errors(RegisteredPoseEstimator(det_same), test, "T_cam_model", K, threshold)
    dirs = reg.coverage.directions
    nearest = np.full(n_test, float("nan"))
    if len(dirs):
        for i, f in enumerate(test):
            d = -f.T_cam_vo[:3, :3].T @ f.T_cam_vo[:3, 3]
            d /= np.linalg.norm(d)
            nearest[i] = math.degrees(math.acos(float(np.clip((dirs @ d).max(), -1.0, 1.0))))
    return ExperimentResult(
        reg,
        n_frames,
        rot_r,
        rot_m,
        rot_s,
        pos_r,
        pos_m,
        pos_s,
        nearest,
        {"mesh_sets": det_mesh.num_templates("object")},
    )
