"""The report's LINEMOD experiments on rendered views (sections 3.4.2-3.4.3, 3.5, 3.6.2).

* :mod:`~posemotion.experiments.similarity`: similarity against turntable angle, camera
  distance, roll, illumination and modality combinations (section 3.5, figures 3.14-3.16);
* :mod:`~posemotion.experiments.orientation`: measured orientation error against the number
  of template sets, beside the solid-angle model (eq. 3.25);
* :mod:`~posemotion.experiments.turntable` and :mod:`~posemotion.experiments.noise`: the
  rendered scene and its Kinect-like noise.
"""

from __future__ import annotations

from .detector_settings import DEFAULT_MODALITIES
from .noise import NoiseModel
from .orientation import (
    AccuracyRow,
    OrientationErrors,
    measured_orientation_error,
    synthetic_accuracy,
    synthetic_accuracy_stages,
)
from .similarity import (
    SimilarityCurve,
    modality_combinations,
    plot_similarity_curve,
    similarity_curve,
    similarity_vs_distance,
    similarity_vs_illumination,
    similarity_vs_roll,
)
from .turntable import LINEMOD_KINECT_K, TABLE_COLOR, turntable_pose

__all__ = [
    "DEFAULT_MODALITIES",
    "LINEMOD_KINECT_K",
    "TABLE_COLOR",
    "AccuracyRow",
    "NoiseModel",
    "OrientationErrors",
    "SimilarityCurve",
    "measured_orientation_error",
    "modality_combinations",
    "plot_similarity_curve",
    "similarity_curve",
    "similarity_vs_distance",
    "similarity_vs_illumination",
    "similarity_vs_roll",
    "synthetic_accuracy",
    "synthetic_accuracy_stages",
    "turntable_pose",
]
