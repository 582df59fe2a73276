"""Evaluation against ground truth: data sets, pose-error metrics and the runner.

* :mod:`~posemotion.evaluation.datasets`: BOP scenes and the bundled bearing frame;
* :mod:`~posemotion.evaluation.metrics`: ADD(-S), 2D projection, MSSD, MSPD, recalls and
  BOP's average recall (BOP conventions);
* :mod:`~posemotion.evaluation.vsd`: BOP's Visible Surface Discrepancy, rendered;
* :mod:`~posemotion.evaluation.bop_results`: estimates in the BOP results CSV, written and read;
* :mod:`~posemotion.evaluation.pose_errors`: a symmetry-aware error report of one pose
  against the ground truth and the measured depth;
* :func:`evaluate`: run an estimator over a data set and score every instance;
  :func:`evaluate_results`: score estimates made elsewhere (a BOP results file); both run
  in-process or on Dask (``workers=N``, ``scheduler=ADDRESS``) and keep a frame log
  (:mod:`~posemotion.evaluation.frame_log`) to resume from.
"""

from __future__ import annotations

from . import bop_results, datasets, frame_log, metrics, pose_errors, vsd
from .bop_results import BopEstimate, read_bop_results, write_bop_results
from .hypotheses import as_hypothesis
from .runner import (
    EvaluationResult,
    FramesFailed,
    Hypothesis,
    InstanceResult,
    ObjectSummary,
    OracleEstimator,
    PoseEstimator,
    evaluate,
    evaluate_results,
)

__all__ = [
    "BopEstimate",
    "EvaluationResult",
    "FramesFailed",
    "Hypothesis",
    "InstanceResult",
    "ObjectSummary",
    "OracleEstimator",
    "PoseEstimator",
    "as_hypothesis",
    "datasets",
    "bop_results",
    "evaluate",
    "evaluate_results",
    "frame_log",
    "metrics",
    "pose_errors",
    "read_bop_results",
    "vsd",
    "write_bop_results",
]
