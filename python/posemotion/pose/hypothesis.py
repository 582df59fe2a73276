"""The result of pose estimation: one hypothesis per detected object instance."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

__all__ = ["PoseHypothesis"]


@dataclass(eq=False)
class PoseHypothesis:
    """One pose estimate: ``T_cam_obj`` 4x4 in metres, ``score`` in [0, 1].

    ``similarity``: LINEMOD percent. ``depth_fraction``, ``color_fraction``: the checks'
    agreement (NaN when not applied). ``roll``: residual in-plane roll theta_p, radians
    (eq. 3.6-3.9). ``refined``: the depth refinement ran; ``icp_accepted``: its ICP step was
    kept; ``icp_rmse`` (metres) and ``icp_fitness`` (fraction of model points with a
    correspondence; NaN without refinement). ``edge_score``: after the dense edge search or the
    verification (its edge agreement over the unoccluded part), else NaN.
    ``support_tilt_deg``: the support-plane correction, NaN when not applied.
    ``match``: the LINEMOD match.
    """

    class_id: str
    T_cam_obj: np.ndarray
    score: float
    template_id: int
    similarity: float = float("nan")
    depth_fraction: float = float("nan")
    color_fraction: float = float("nan")
    roll: float = 0.0
    refined: bool = False
    icp_rmse: float = float("nan")
    icp_fitness: float = float("nan")
    icp_accepted: bool = False
    edge_score: float = float("nan")
    support_tilt_deg: float = float("nan")
    match: object = None

    def copy(self) -> "PoseHypothesis":
        """A copy with its own pose matrix (the match is shared)."""
        c = dataclasses.replace(self)
        c.T_cam_obj = self.T_cam_obj.copy()
        return c

    def __repr__(self) -> str:
        t = self.T_cam_obj[:3, 3]
        return (
            f"PoseHypothesis(class_id={self.class_id!r}, score={self.score:.3f}, template_id={self.template_id}, "
            f"t=[{t[0]:.3f}, {t[1]:.3f}, {t[2]:.3f}], refined={self.refined})"
        )
