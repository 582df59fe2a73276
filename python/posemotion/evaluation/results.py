"""Results of an evaluation: one row per annotated instance, summaries per object, recall
tables, CSV output and the estimates in the BOP results format.

Per object and over all instances (``"all"``): ADD(-S) and 2D-projection recall, median
errors, and BOP's average recalls AR_VSD, AR_MSSD, AR_MSPD with their mean AR (Hodan et
al., BOP challenge 2019/2020). The ``"all"`` row pools the instances of every object, as
BOP scores a data set (an object with more instances weighs more); its AR is the mean of the
three pooled AR_x. AR_VSD needs a depth image for every instance of the row; without it the
row's AR_VSD is NaN (``-`` in the table) and AR is the mean of AR_MSSD and AR_MSPD.
"""

from __future__ import annotations

import csv
import io
import math
import os
from dataclasses import asdict, dataclass, field
from typing import Dict, List, Optional, Tuple, Union

import numpy as np

from ..io.files import write_atomically
from . import metrics
from .bop_results import BopEstimate, write_bop_results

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
    time_s: float  # time of the estimator call on this frame (NaN when unknown)
    proj_2d_px: float = math.inf  # mean 2D projection error, pixels; inf when not found
    vsd: Tuple[float, ...] = ()  # VSD at each of BOP's taus; () without a depth image, all 1 when not found


@dataclass
class ObjectSummary:
    obj_id: Union[int, str]
    metric: str
    instances: int
    detection_recall: float
    recall_add: float  # fraction correct under ADD(-S) <= 10 % of the diameter
    recall_proj_2d: float  # fraction with a mean 2D projection error below 5 px
    median_rotation_error_deg: float
    median_translation_error_mm: float
    ar_vsd: float  # NaN when an instance has no depth image
    ar_mssd: float
    ar_mspd: float
    ar: float  # BOP's AR: mean of AR_VSD, AR_MSSD, AR_MSPD (of the last two without VSD)
    mean_time_per_frame_ms: float
    recall_proj_2d_loose: float = math.nan  # the same below 10 px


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
    estimates: List[BopEstimate] = field(default_factory=list)  # every hypothesis, for the BOP results file

    @property
    def vsd_computed(self) -> bool:
        """Whether every instance has VSD errors (every frame had a depth image)."""
        return bool(self.instances) and all(len(r.vsd) for r in self.instances)

    def _summary(self, label, rows: List[InstanceResult], frames: List[int]) -> ObjectSummary:
        n = len(rows)
        nan = float("nan")
        if n == 0:
            return ObjectSummary(label, "-", 0, nan, nan, nan, nan, nan, nan, nan, nan, nan, nan)
        mssd_rel = [r.mssd / self.diameters[r.obj_id] for r in rows]
        times = [self.frame_times_s[i] for i in frames]
        metrics_used = sorted({r.metric for r in rows})
        ar_vsd = metrics.vsd_average_recall([r.vsd for r in rows]) if all(len(r.vsd) for r in rows) else nan
        ar_mssd = metrics.average_recall(mssd_rel, metrics.BOP_MSSD_THRESHOLDS)
        ar_mspd = metrics.average_recall([r.mspd for r in rows], metrics.bop_mspd_thresholds(self.image_width))
        return ObjectSummary(
            obj_id=label,
            metric="/".join(metrics_used),
            instances=n,
            detection_recall=sum(r.detected for r in rows) / n,
            recall_add=sum(r.correct for r in rows) / n,
            recall_proj_2d=sum(r.proj_2d_px < metrics.PROJ_2D_THRESHOLD_PX for r in rows) / n,
            recall_proj_2d_loose=sum(r.proj_2d_px < metrics.PROJ_2D_LOOSE_THRESHOLD_PX for r in rows) / n,
            median_rotation_error_deg=_median([r.rotation_error_deg for r in rows]),
            median_translation_error_mm=_median([1000 * r.translation_error for r in rows]),
            ar_vsd=ar_vsd,
            ar_mssd=ar_mssd,
            ar_mspd=ar_mspd,
            ar=metrics.bop_average_recall(ar_vsd, ar_mssd, ar_mspd),
            mean_time_per_frame_ms=1000 * float(np.mean(times)) if times else nan,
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
            f"Proj {metrics.PROJ_2D_THRESHOLD_PX:g}px",
            f"Proj {metrics.PROJ_2D_LOOSE_THRESHOLD_PX:g}px",
            "med rot (deg)",
            "med trans (mm)",
            "AR VSD",
            "AR MSSD",
            "AR MSPD",
            "AR",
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
                f(s.recall_proj_2d, 3),
                f(s.recall_proj_2d_loose, 3),
                f(s.median_rotation_error_deg, 2),
                f(s.median_translation_error_mm, 1),
                f(s.ar_vsd, 3),
                f(s.ar_mssd, 3),
                f(s.ar_mspd, 3),
                f(s.ar, 3),
                f(s.mean_time_per_frame_ms, 1),
            ]
            for s in self.summaries()
        ]
        widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(head)]

        def line(cells):
            return "  ".join(c.rjust(w) for c, w in zip(cells, widths))

        if self.vsd_computed:
            note = "AR: mean of AR_VSD, AR_MSSD, AR_MSPD (BOP 2019/2020), pooled over the instances of each row"
        else:
            note = (
                "AR: mean of AR_MSSD and AR_MSPD only; VSD needs a depth image per frame, "
                "which this data set lacks (AR VSD '-')"
            )
        return "\n".join([line(head), line(["-" * w for w in widths]), *map(line, rows), note])

    def to_bop_csv(self, path: Union[str, "os.PathLike[str]"]) -> int:
        """Every hypothesis the estimator returned, in the BOP results format
        (:mod:`~posemotion.evaluation.bop_results`); returns the number of estimates."""
        return write_bop_results(path, self.estimates)

    def to_csv(self, path: Union[str, "os.PathLike[str]"], per_instance: bool = False) -> None:
        """The per-object table (or one row per instance, VSD as space-separated errors) as CSV."""
        rows = [asdict(r) for r in (self.instances if per_instance else self.summaries())]
        for r in rows:
            if "vsd" in r:
                r["vsd"] = " ".join(repr(float(v)) for v in r["vsd"])
        fields = list((InstanceResult if per_instance else ObjectSummary).__dataclass_fields__)
        buffer = io.StringIO(newline="")
        writer = csv.DictWriter(buffer, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
        write_atomically(path, buffer.getvalue())
