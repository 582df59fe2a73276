"""Pose estimates in the BOP results format (BOP challenge 2019 onwards), written and read.

One CSV file, the header ``scene_id,im_id,obj_id,score,R,t,time`` and one line per estimate:

* ``scene_id``, ``im_id``, ``obj_id``: integers;
* ``score``: the estimate's confidence (higher is better);
* ``R``: the rotation of ``T_cam_obj`` as 9 numbers, row-major, separated by spaces;
* ``t``: its translation in **millimetres**, 3 numbers separated by spaces;
* ``time``: seconds the method took on the whole image (the same on every line of an
  image), ``-1`` when unknown.

This is the format of the BOP toolkit (``bop_toolkit_lib/inout.py``, ``save_bop_results``
and ``load_bop_results``; https://bop.felk.cvut.cz/challenges/). In memory the estimates are
:class:`BopEstimate` with ``T_cam_obj`` in metres and ``time_s`` NaN when unknown.
"""

from __future__ import annotations

import logging
import math
import os
from dataclasses import dataclass
from typing import Iterable, List, Union

import numpy as np

from ..geometry import project_to_so3, validate_pose
from ..io.files import write_atomically

__all__ = ["BOP_RESULTS_HEADER", "BopEstimate", "read_bop_results", "scene_id_of", "write_bop_results"]

log = logging.getLogger(__name__)

PathLike = Union[str, "os.PathLike[str]"]

#: The header line of a BOP results file.
BOP_RESULTS_HEADER = "scene_id,im_id,obj_id,score,R,t,time"

MM_PER_M = 1000.0

#: Rotations in results files written with few digits are orthonormal only roughly; closer
#: than this they are projected onto SO(3) on reading, further off they are refused.
ROTATION_TOLERANCE = 1e-2


@dataclass(frozen=True, eq=False)
class BopEstimate:
    """One pose estimate of a results file."""

    scene_id: int
    im_id: int
    obj_id: int
    score: float
    T_cam_obj: np.ndarray  # 4x4, metres
    time_s: float = math.nan  # seconds for the whole image; NaN when unknown


def _number(x: float) -> str:
    return repr(float(x))  # shortest text that reads back to the same float


def write_bop_results(path: PathLike, estimates: Iterable[BopEstimate]) -> int:
    """Write ``estimates`` to ``path`` in the BOP format (see the module doc); returns the
    number of lines written after the header."""
    lines = [BOP_RESULTS_HEADER]
    for e in estimates:
        T = np.asarray(e.T_cam_obj, dtype=float)
        if T.shape != (4, 4) or not np.all(np.isfinite(T)):
            raise ValueError(f"estimates: image {e.im_id}, object {e.obj_id}: T_cam_obj is not a finite 4x4 pose")
        R = " ".join(_number(v) for v in T[:3, :3].ravel())  # row-major
        t = " ".join(_number(v) for v in T[:3, 3] * MM_PER_M)
        time_s = -1.0 if not math.isfinite(e.time_s) else float(e.time_s)
        lines.append(f"{int(e.scene_id)},{int(e.im_id)},{int(e.obj_id)},{_number(e.score)},{R},{t},{_number(time_s)}")
    write_atomically(path, "\n".join(lines) + "\n")
    log.info("wrote %d estimates to %s", len(lines) - 1, path)
    return len(lines) - 1


def _floats(text: str, count: int, where: str) -> np.ndarray:
    try:
        values = np.array([float(v) for v in text.split()])
    except ValueError:
        raise ValueError(f"{where}: expected {count} numbers separated by spaces, got {text.strip()!r}") from None
    if values.size != count or not np.all(np.isfinite(values)):
        raise ValueError(f"{where}: expected {count} finite numbers, got {values.size}")
    return values


def _int(text: str, where: str) -> int:
    try:
        return int(text.strip())
    except ValueError:
        raise ValueError(f"{where}: expected an integer, got {text.strip()!r}") from None


def read_bop_results(path: PathLike) -> List[BopEstimate]:
    """The estimates of a BOP results file (the header is optional, blank lines are
    skipped). Problems raise ``ValueError`` naming the file and the line."""
    out: List[BopEstimate] = []
    try:
        with open(path, "rb") as fh:
            text = fh.read().decode("utf-8")
    except UnicodeDecodeError:
        raise ValueError(f"{path}: not a text file (not UTF-8), expected BOP results CSV") from None
    for number, line in enumerate(text.split("\n"), start=1):
        if not line.strip() or (number == 1 and line.strip() == BOP_RESULTS_HEADER):
            continue
        where = f"{path}: line {number}"
        fields = line.rstrip("\r\n").split(",")
        if len(fields) != 7:
            raise ValueError(f"{where}: expected 7 comma-separated fields, got {len(fields)} ({BOP_RESULTS_HEADER})")
        ids = [_int(f, f"{where} {name}") for f, name in zip(fields[:3], ("scene_id", "im_id", "obj_id"))]
        score = _floats(fields[3], 1, where + " score")[0]
        R = _floats(fields[4], 9, where + " R").reshape(3, 3)
        if float(np.abs(R.T @ R - np.eye(3)).max()) > ROTATION_TOLERANCE or np.linalg.det(R) <= 0:
            raise ValueError(f"{where} R: not a rotation matrix")
        T = np.eye(4)
        T[:3, :3] = project_to_so3(R)
        T[:3, 3] = _floats(fields[5], 3, where + " t") / MM_PER_M
        time_s = _floats(fields[6], 1, where + " time")[0]
        time_s = float(time_s) if time_s >= 0 else math.nan
        out.append(BopEstimate(ids[0], ids[1], ids[2], float(score), validate_pose(T, where), time_s))
    log.debug("read %d estimates from %s", len(out), path)
    return out


def scene_id_of(dataset) -> int:
    """The BOP scene id of a data set: the number its scene folder is named by (``000002``),
    else 0 (a folder such as ``lmo_sample``, or a data set that is no BOP scene)."""
    folder = getattr(dataset, "scene_dir", None)
    name = os.path.basename(os.fspath(folder)) if folder is not None else ""
    return int(name) if name.isdigit() else 0
