"""The pose estimator's settings: one validated dataclass (every error names its field)."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field
from typing import Dict, Mapping, Optional, Sequence

import numpy as np

__all__ = ["EstimatorSettings"]


def _integer(name: str, value, minimum: int) -> None:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or int(value) < minimum:
        raise ValueError(f"{name}: expected an integer >= {minimum}, got {value!r}")


def _fraction(name: str, value) -> None:
    if not (isinstance(value, numbers.Real) and 0 <= float(value) <= 1):
        raise ValueError(f"{name}: expected a fraction in [0, 1], got {value!r}")


def _positive(name: str, value, what: str) -> None:
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)
    if not (ok and float(value) > 0):
        raise ValueError(f"{name}: expected {what}, got {value!r}")


@dataclass(frozen=True)
class EstimatorSettings:
    """What :class:`~posemotion.pose.PoseEstimator` does at each stage.

    Detection: ``threshold`` (LINEMOD similarity, percent), ``max_matches`` matches turned
    into hypotheses, ``max_align`` of them get the corner and roll search (section 3.4.3).
    Checks: ``depth_tolerance`` (metres; default 10 % of the object diameter, at least
    8 mm), ``min_depth_fraction``, ``min_color_fraction``; ``score_checks`` multiplies the
    similarity by the check fractions (else they only gate). ``nms_radius``: 3-D NMS
    radius as a fraction of the diameter. ``edge_refine``: the best k hypotheses get the
    dense edge search (0: off). Depth refinement: ``max_refine`` hypotheses,
    ``icp_max_distance`` (metres; default 10 % of the diameter, at least 1 cm),
    ``refine_points`` model points, ICP rejected beyond ``max_icp_rotation_deg``.
    Known instances with depth: matches down to the similarity ``verify_threshold`` (percent;
    or ``threshold`` if lower: the verification, not the similarity, rejects false ones);
    each class's best ``n + verify_candidates`` seeds are screened by the verification (with
    the depth tolerance widened ``verify_screen_tolerance`` times: an unrefined seed need
    only be within ICP's reach), its best ``n + verify_refine`` refined coarsely (ICP may
    turn them by up to ``verify_max_icp_rotation_deg``: the verification, not the turn,
    judges the result) and verified again, and the best ``n + verify_fine`` of those
    refined fully and verified; with ``verify_flips``, each class's best ``n`` are also
    tried turned by half a turn about each axis of the model frame (refined and verified
    alike) before the best ``n`` are kept.
    Support plane: ``support_plane`` with ``rest_axes`` ({class_id: axis in the object
    frame}), skipped beyond ``max_support_tilt_deg``.
    """

    threshold: float = 80.0
    depth_tolerance: Optional[float] = None
    min_depth_fraction: float = 0.5
    min_color_fraction: float = 0.4
    nms_radius: float = 0.3
    max_matches: int = 200
    max_refine: int = 5
    icp_max_distance: Optional[float] = None
    refine_points: int = 1000
    max_icp_rotation_deg: float = 10.0
    score_checks: bool = True
    edge_refine: int = 0
    max_align: int = 10
    support_plane: bool = False
    rest_axes: Mapping[str, Sequence[float]] = field(default_factory=dict)
    max_support_tilt_deg: float = 15.0
    verify_candidates: int = 64
    verify_refine: int = 8
    verify_max_icp_rotation_deg: float = 45.0
    verify_screen_tolerance: float = 3.0
    verify_threshold: float = 75.0
    verify_flips: bool = True
    verify_fine: int = 2

    def __post_init__(self):
        for name in ("threshold", "verify_threshold"):
            value = getattr(self, name)
            if not (isinstance(value, numbers.Real) and not isinstance(value, bool) and 0 <= float(value) <= 100):
                raise ValueError(f"{name}: expected a percentage in [0, 100], got {value!r}")
        _fraction("min_depth_fraction", self.min_depth_fraction)
        _fraction("min_color_fraction", self.min_color_fraction)
        _positive("nms_radius", self.nms_radius, "a positive fraction of the diameter")
        for name, lo in (
            ("max_matches", 1),
            ("max_align", 1),
            ("max_refine", 0),
            ("edge_refine", 0),
            ("refine_points", 10),
            ("verify_candidates", 0),
            ("verify_refine", 0),
            ("verify_fine", 0),
        ):
            _integer(name, getattr(self, name), lo)
        for name in ("depth_tolerance", "icp_max_distance"):
            if getattr(self, name) is not None:
                _positive(name, getattr(self, name), "a positive distance in metres")
        _positive("max_icp_rotation_deg", self.max_icp_rotation_deg, "a positive angle in degrees")
        _positive("max_support_tilt_deg", self.max_support_tilt_deg, "a positive angle in degrees")
        _positive("verify_max_icp_rotation_deg", self.verify_max_icp_rotation_deg, "a positive angle in degrees")
        _positive("verify_screen_tolerance", self.verify_screen_tolerance, "a positive multiple of the tolerance")
        axes: Dict[str, np.ndarray] = {}
        for cid, a in dict(self.rest_axes or {}).items():
            v = np.asarray(a, dtype=np.float64).ravel()
            if v.shape != (3,) or not np.all(np.isfinite(v)) or np.linalg.norm(v) < 1e-9:
                raise ValueError(f"rest_axes: entry {cid!r} must be a finite non-zero 3-vector, got {a!r}")
            axes[cid] = v / np.linalg.norm(v)
        if self.support_plane and not axes:
            raise ValueError("support_plane: needs rest_axes ({class_id: axis in the object frame})")
        # frozen: normalised values are set through object.__setattr__
        object.__setattr__(self, "rest_axes", axes)
        for name in (
            "threshold",
            "min_depth_fraction",
            "min_color_fraction",
            "nms_radius",
            "max_icp_rotation_deg",
            "max_support_tilt_deg",
            "verify_max_icp_rotation_deg",
            "verify_screen_tolerance",
            "verify_threshold",
        ):
            object.__setattr__(self, name, float(getattr(self, name)))
        integers = ("max_matches", "max_align", "max_refine", "edge_refine", "refine_points")
        for name in integers + ("verify_candidates", "verify_refine", "verify_fine"):
            object.__setattr__(self, name, int(getattr(self, name)))
        object.__setattr__(self, "score_checks", bool(self.score_checks))
        object.__setattr__(self, "support_plane", bool(self.support_plane))
        if not isinstance(self.verify_flips, (bool, np.bool_)):
            raise ValueError(f"verify_flips: expected True or False, got {self.verify_flips!r}")
        object.__setattr__(self, "verify_flips", bool(self.verify_flips))

    def depth_tolerance_for(self, diameter: float) -> float:
        """Depth-check tolerance (metres) for an object of ``diameter`` metres."""
        if self.depth_tolerance is not None:
            return float(self.depth_tolerance)
        return max(0.008, 0.1 * diameter)

    def icp_distance_for(self, diameter: float) -> float:
        """ICP correspondence gate (metres) for an object of ``diameter`` metres."""
        if self.icp_max_distance is not None:
            return float(self.icp_max_distance)
        return max(0.01, 0.1 * diameter)
