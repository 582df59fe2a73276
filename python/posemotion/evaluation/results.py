"""Results of an evaluation: one row per annotated instance, summaries per object, recall
tables and CSV output."""

from __future__ import annotations

import csv
import math
import os
from dataclasses import asdict, dataclass, field
from typing import Dict, List, Optional, Union

import numpy as np

from . import metrics

__all__ = ["EvaluationResult", "InstanceResult", "ObjectSummary"]


@dataclass
class InstanceResult:
    """The score of one annotated object instance."""

    image_id: int
    obj_id: int
    found: bool  # a hypothesis of this object was assigned
    detected: bool  # ... and its origin projects into the annotated object box
    metric: str  # "ADD" or "ADD-S"
    add_error: float  # metres (ADD or ADD-S); inf when not found
    correct: bool  # add_error <= threshold * diameter
    rotation_error_deg: float  # nan when not found; the smallest over the model's symmetries
    translation_error: float  # metres, nan when not found
    mssd: float  # metres, inf when not found
    mspd: float  # pixels, inf when not found
    score: float  # nan when not found
    visib_fract: Optional[float]
    time_s: float  # time of the estimator call on this frame


@dataclass
class ObjectSummary:
    obj_id: Union[int, str]
    metric: str
    instances: int
    detection_recall: float
    recall_add: float  # fraction correct under ADD(-S) <= 10 % of the diameter
    median_rotation_error_deg: float
    median_translation_error_mm: float
    ar_mssd: float
    ar_mspd: float
    mean_time_per_frame_ms: float


def _median(values: List[float]) -> float:
    v = [x for x in values if math.isfinite(x)]
    return float(np.median(v)) if v else float("nan")


@dataclass
class EvaluationResult:
    instances: List[InstanceResult]
    frame_times_s: Dict[int, float]
    diameters: Dict[int, float]
    image_width: int = 640
    add_threshold: float = 0.1
    frames_per_object: Dict[int, List[int]] = field(default_factory=dict)

    def _summary(self, label, rows: List[InstanceResult], frames: List[int]) -> ObjectSummary:
        n = len(rows)
        if n == 0:
            nan = float("nan")
            return ObjectSummary(label, "-", 0, nan, nan, nan, nan, nan, nan, nan)
        mssd_rel = [r.mssd / self.diameters[r.obj_id] for r in rows]
        times = [self.frame_times_s[i] for i in frames]
        metrics_used = sorted({r.metric for r in rows})
        return ObjectSummary(
            obj_id=label,
            metric="/".join(metrics_used),
            instances=n,
            detection_recall=sum(r.detected for r in rows) / n,
            recall_add=sum(r.correct for r in rows) / n,
            median_rotation_error_deg=_median([r.rotation_error_deg for r in rows]),
            median_translation_error_mm=_median([1000 * r.translation_error for r in rows]),
            ar_mssd=metrics.average_recall(mssd_rel, metrics.BOP_MSSD_THRESHOLDS),
            ar_mspd=metrics.average_recall([r.mspd for r in rows], metrics.bop_mspd_thresholds(self.image_width)),
            mean_time_per_frame_ms=1000 * float(np.mean(times)) if times else float("nan"),
        )

    def summaries(self) -> List[ObjectSummary]:
        """One summary per object, then ``"all"`` over every instance."""
        out = []
        for obj in sorted({r.obj_id for r in self.instances} | set(self.frames_per_object)):
            rows = [r for r in self.instances if r.obj_id == obj]
            out.append(self._summary(obj, rows, self.frames_per_object.get(obj, [])))
        out.append(self._summary("all", self.instances, sorted(self.frame_times_s)))
        return out

    def summary(self, obj_id: Union[int, str]) -> ObjectSummary:
        for s in self.summaries():
            if s.obj_id == obj_id:
                return s
        raise ValueError(f"obj_id: {obj_id} was not evaluated")

    def recall_table(self, metric: str = "mssd") -> metrics.RecallTable:
        """BOP recall per object over the standard thresholds (``"mssd"`` or ``"mspd"``)."""
        if metric not in ("mssd", "mspd"):
            raise ValueError(f"metric: expected 'mssd' or 'mspd', got {metric!r}")
        errors: Dict[int, List[float]] = {}
        for r in self.instances:
            errors.setdefault(r.obj_id, []).append(getattr(r, metric))
        if metric == "mssd":
            return metrics.recall_table(errors, metrics.BOP_MSSD_THRESHOLDS, self.diameters, "MSSD")
        return metrics.recall_table(errors, metrics.bop_mspd_thresholds(self.image_width), None, "MSPD (px)")

    def table(self) -> str:
        """The per-object table as text."""
        head = [
            "object",
            "metric",
            "n",
            "detected",
            f"ADD {self.add_threshold:.0%}",
            "med rot (deg)",
            "med trans (mm)",
            "AR MSSD",
            "AR MSPD",
            "ms/frame",
        ]

        def f(x, d):
            return "-" if not math.isfinite(x) else f"{x:.{d}f}"

        rows = [
            [
                str(s.obj_id),
                s.metric,
                str(s.instances),
                f(s.detection_recall, 3),
                f(s.recall_add, 3),
                f(s.median_rotation_error_deg, 2),
                f(s.median_translation_error_mm, 1),
                f(s.ar_mssd, 3),
                f(s.ar_mspd, 3),
                f(s.mean_time_per_frame_ms, 1),
            ]
            for s in self.summaries()
        ]
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]

        def line(cells):
            return "  ".join(c.rjust(w) for c, w in zip(cells, widths))

        return "\n".join([line(head), line(["-" * w for w in widths]), *map(line, rows)])

    def to_csv(self, path: Union[str, "os.PathLike[str]"], per_instance: bool = False) -> None:
        """The per-object table (or one row per instance) as CSV."""
        rows = [asdict(r) for r in (self.instances if per_instance else self.summaries())]
        fields = list((InstanceResult if per_instance else ObjectSummary).__dataclass_fields__)
        with open(path, "w", newline="", encoding="utf-8") as fh:
            writer = csv.DictWriter(fh, fieldnames=fields)
            writer.writeheader()
            writer.writerows(rows)
