"""The frame log of an evaluation: each frame's score written as soon as it is known, so an
interrupted or partly failed run keeps its work and a re-run with the same log resumes.

A JSON-lines file. The first line holds the evaluation's settings
(``{"posemotion_frames": 1, "settings": {...}}``: scene, objects, thresholds, VSD, known
instances, estimator or results file); every other line is one frame's
:class:`~.scoring.FrameScore` (instances, estimates with ``T_cam_obj`` row-major in metres,
the estimator's seconds). Numbers are written with Python's shortest round-trip text, so a
frame read back scores exactly as it did when it was computed. A re-run with other settings
is refused (use another file); the log does not know the estimator, so use a new file for
another one. A last line cut short (the process was killed while writing) is dropped.
"""

from __future__ import annotations

import json
import logging
import os
from dataclasses import asdict
from pathlib import Path
from typing import Any, Dict, List, NamedTuple, Optional, Union

import numpy as np

from .bop_results import BopEstimate
from .results import InstanceResult
from .scoring import FrameScore

__all__ = ["FRAME_LOG_VERSION", "FrameFailure", "FrameLog", "FramesFailed"]

log = logging.getLogger(__name__)

PathLike = Union[str, "os.PathLike[str]"]

FRAME_LOG_VERSION = 1


class FrameFailure(NamedTuple):
    """A frame whose estimate or score raised: where, and the error as one line."""

    scene_id: int
    image_id: int
    error: str


class FramesFailed(ValueError):
    """Frames failed while the others were evaluated (and written to the frame log, if any).

    ``failures``: a :class:`FrameFailure` per failed frame, in frame order; ``completed``:
    the number of frames that were scored. The message names the first failure's scene and
    image and its error."""

    def __init__(self, failures: List[FrameFailure], completed: int, frames_log: Optional[Path] = None):
        self.failures = list(failures)
        self.completed = int(completed)
        self.frames_log = frames_log
        first = self.failures[0]
        kept = f"kept in {frames_log}; re-run to resume" if frames_log else "give a frame log to keep them"
        super().__init__(
            f"scene {first.scene_id} image {first.image_id}: {first.error} ({len(self.failures)} frames failed, "
            f"{self.completed} evaluated: {kept})"
        )


def error_line(exc: BaseException) -> str:
    """An exception as one line: the message, with the type unless it is a ValueError."""
    msg = str(exc).splitlines()[0] if str(exc) else ""
    kind = type(exc).__name__
    return msg if isinstance(exc, ValueError) and msg else f"{kind}: {msg}" if msg else kind


def _floats(values) -> List[float]:
    return [float(v) for v in np.asarray(values, dtype=np.float64).ravel()]


def _instance_record(r: InstanceResult) -> Dict[str, Any]:
    d = asdict(r)
    for key in ("found", "detected", "correct"):
        d[key] = bool(d[key])
    for key in ("image_id", "obj_id"):
        d[key] = int(d[key])
    for key in ("add_error", "rotation_error_deg", "translation_error", "mssd", "mspd", "score", "time_s"):
        d[key] = float(d[key])
    d["proj_2d_px"] = float(d["proj_2d_px"])
    d["visib_fract"] = None if d["visib_fract"] is None else float(d["visib_fract"])
    d["vsd"] = [float(v) for v in d["vsd"]]
    return d


def _frame_record(score: FrameScore) -> Dict[str, Any]:
    return {
        "image_id": int(score.image_id),
        "time_s": float(score.time_s),
        "width": int(score.width),
        "objects": [int(o) for o in score.objects],
        "vsd_time_s": float(score.vsd_time_s),
        "vsd_pairs": int(score.vsd_pairs),
        "instances": [_instance_record(r) for r in score.instances],
        "estimates": [
            {
                "scene_id": int(e.scene_id),
                "im_id": int(e.im_id),
                "obj_id": int(e.obj_id),
                "score": float(e.score),
                "T_cam_obj": _floats(e.T_cam_obj),
                "time_s": float(e.time_s),
            }
            for e in score.estimates
        ],
    }


def _frame_from_record(d: Dict[str, Any]) -> FrameScore:
    instances = []
    for r in d["instances"]:
        r = dict(r)
        r["vsd"] = tuple(float(v) for v in r["vsd"])
        instances.append(InstanceResult(**r))
    estimates = [
        BopEstimate(
            int(e["scene_id"]),
            int(e["im_id"]),
            int(e["obj_id"]),
            float(e["score"]),
            np.asarray(e["T_cam_obj"], dtype=np.float64).reshape(4, 4),
            float(e["time_s"]),
        )
        for e in d["estimates"]
    ]
    return FrameScore(
        int(d["image_id"]),
        float(d["time_s"]),
        int(d["width"]),
        instances,
        estimates,
        [int(o) for o in d["objects"]],
        float(d["vsd_time_s"]),
        int(d["vsd_pairs"]),
    )


class FrameLog:
    """A frame log (module doc) at ``path``: :meth:`read` what is there, :meth:`append` a frame.

    ``settings``: a JSON-able dict describing the evaluation; a log written with other
    settings raises ``ValueError`` naming the first that differs."""

    def __init__(self, path: PathLike, settings: Dict[str, Any]):
        self.path = Path(path)
        self.settings = json.loads(json.dumps(settings))  # as it reads back: lists, not tuples

    def read(self) -> Dict[int, FrameScore]:
        """The frames already in the log, by image id (empty for a missing or empty file);
        writes the settings line when the file is new."""
        if self.path.is_dir():
            raise ValueError(f"frames: {self.path} is a folder, expected a file")
        done: Dict[int, FrameScore] = {}
        text = self.path.read_text(encoding="utf-8") if self.path.is_file() else ""
        if not text.strip():
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with open(self.path, "w", encoding="utf-8") as fh:
                fh.write(json.dumps({"posemotion_frames": FRAME_LOG_VERSION, "settings": self.settings}) + "\n")
            return done
        lines = text.split("\n")
        complete = text.endswith("\n")
        try:
            head = json.loads(lines[0])
        except json.JSONDecodeError:
            raise ValueError(f"frames: {self.path} is not a posemotion frame log (line 1 is not JSON)") from None
        if not isinstance(head, dict) or head.get("posemotion_frames") != FRAME_LOG_VERSION:
            raise ValueError(f"frames: {self.path} is not a posemotion frame log (version {FRAME_LOG_VERSION})")
        if len(lines) == 1:
            raise ValueError(f"frames: {self.path} is not a posemotion frame log (no line ends)")
        theirs = head.get("settings", {})
        for key in sorted(set(theirs) | set(self.settings)):
            if theirs.get(key) != self.settings.get(key):
                raise ValueError(
                    f"frames: {self.path} was written with {key}={theirs.get(key)!r}, this evaluation has "
                    f"{self.settings.get(key)!r}; give another file or remove it"
                )
        if not complete:  # every record ends with a newline: the last line was cut short
            log.warning("frames: %s: the last line is cut short (an interrupted write); dropped", self.path)
            with open(self.path, "w", encoding="utf-8") as fh:
                fh.write(text[: text.rfind("\n") + 1])
        for number, line in enumerate(lines[1:-1], start=2):
            if not line.strip():
                continue
            try:
                score = _frame_from_record(json.loads(line))
            except (json.JSONDecodeError, KeyError, TypeError, ValueError) as exc:
                raise ValueError(f"frames: {self.path}: line {number} is not a frame record ({exc})") from None
            done[score.image_id] = score
        log.info("frames: %d frames read back from %s", len(done), self.path)
        return done

    def append(self, score: FrameScore) -> None:
        """Write one frame's score (flushed, so a killed run keeps it)."""
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(json.dumps(_frame_record(score)) + "\n")
            fh.flush()
