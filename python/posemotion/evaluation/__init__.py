"""Evaluation against ground truth: data sets, pose-error metrics and the runner.

* :mod:`~posemotion.evaluation.datasets`: BOP scenes and the bundled bearing frame;
* :mod:`~posemotion.evaluation.metrics`: ADD(-S), MSSD, MSPD, recalls (BOP conventions);
* :mod:`~posemotion.evaluation.pose_errors`: a symmetry-aware error report of one pose
  against the ground truth and the measured depth;
* :func:`evaluate`: run an estimator over a data set and score every instance.
"""

from __future__ import annotations

from . import datasets, metrics, pose_errors
from .runner import (
    EvaluationResult,
    Hypothesis,
    InstanceResult,
    ObjectSummary,
    OracleEstimator,
    PoseEstimator,
    as_hypothesis,
    evaluate,
)

__all__ = [
    "EvaluationResult",
    "Hypothesis",
    "InstanceResult",
    "ObjectSummary",
    "OracleEstimator",
    "PoseEstimator",
    "as_hypothesis",
    "datasets",
    "evaluate",
    "metrics",
    "pose_errors",
]
