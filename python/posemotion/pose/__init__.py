"""6-DoF pose estimation from LINEMOD matches (report section 3.4; C++: ``cpp/pose``).

:class:`PoseEstimator` orchestrates the stages, each an object of its own module:
``checks`` (feature depth, colour, score), ``edges`` (dense edge search), ``refine``
(depth refinement with ICP), ``support_plane`` (objects resting on a table). Settings are
one validated :class:`EstimatorSettings`.
"""

from __future__ import annotations

from . import support_plane
from .checks import HypothesisChecks, color_agreement
from .edges import EdgeSearch
from .estimator import PoseEstimator
from .hypothesis import PoseHypothesis
from .refine import DepthRefinement
from .scene import Scene
from .settings import EstimatorSettings
from .support_plane import SupportPlaneRefinement
from .templates import TemplateGeometry, template_geometry

__all__ = [
    "DepthRefinement",
    "EdgeSearch",
    "EstimatorSettings",
    "HypothesisChecks",
    "PoseEstimator",
    "PoseHypothesis",
    "Scene",
    "SupportPlaneRefinement",
    "TemplateGeometry",
    "color_agreement",
    "support_plane",
    "template_geometry",
]
