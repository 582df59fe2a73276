"""Set-points for the controller: a `MotionSequence` sampled at a fixed rate, as arrays or CSV.

The impedance controller of the report (appendix A) follows a moving set-point H(t) with
its twist; it runs at 1 kHz, so set-points are written at ``rate = 1000`` Hz by default.
CSV columns: ``t`` (seconds), ``H00 .. H33`` (the 4x4 pose, row-major, metres) and the
twist ``wx wy wz vx vy vz`` (world frame: angular velocity, then the linear velocity of
the set-point origin), as `MotionSequence.sample` returns them. Limits are read from JSON
with the keyword names of `posemotion.MotionLimits`.
"""

from __future__ import annotations

import io
import os
from dataclasses import dataclass
from pathlib import Path
from typing import List, Union

import numpy as np

from .. import _core
from ..io.files import load_json, write_atomically

PathLike = Union[str, "os.PathLike[str]"]

#: CSV header of `write_csv`.
CSV_COLUMNS: List[str] = ["t"] + [f"H{i}{j}" for i in range(4) for j in range(4)] + ["wx", "wy", "wz", "vx", "vy", "vz"]

LIMIT_KEYS = (
    "linear_velocity",
    "linear_acceleration",
    "linear_jerk",
    "angular_velocity",
    "angular_acceleration",
    "angular_jerk",
)


@dataclass(frozen=True, eq=False)
class SetPoints:
    """A sampled sequence: ``t`` (N,), ``H`` (N, 4, 4), ``twist``, ``acceleration``, ``jerk`` (N, 6)."""

    t: np.ndarray
    H: np.ndarray
    twist: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray

    def __len__(self) -> int:
        return len(self.t)


#: Most set-points ``sample`` produces in one call (10 million: 2.7 GB of arrays).
MAX_SETPOINTS = 10_000_000


def sample(seq: "_core.MotionSequence", rate: float = 1000.0) -> SetPoints:
    """Sample ``seq`` from its start to its end at ``rate`` Hz (both ends included), in one C++ pass."""
    if not isinstance(seq, _core.MotionSequence):
        raise ValueError(f"seq: expected a posemotion.MotionSequence, got {type(seq).__name__}")
    if isinstance(rate, bool) or not np.isfinite(rate) or rate <= 0:
        raise ValueError(f"rate: expected a positive number of samples per second, got {rate!r}")
    count = np.floor(seq.duration * rate + 1e-9) + 1
    if count > MAX_SETPOINTS:
        raise ValueError(
            f"rate: {rate:g} Hz over {seq.duration:g} s gives {count:.3g} set-points, more than "
            f"{MAX_SETPOINTS:,}; lower the rate, or sample chunks of times with seq.sample(t)"
        )
    n = int(count)
    t = seq.start_time + np.arange(n) / float(rate)
    if t[-1] < seq.end_time - 1e-12:  # the final pose is always written
        t = np.append(t, seq.end_time)
    H, twist, acc, jerk = seq.sample(t)
    return SetPoints(t, H, twist, acc, jerk)


def write_csv(path: PathLike, points: SetPoints) -> Path:
    """Write ``points`` as CSV (`CSV_COLUMNS`); returns the path."""
    table = np.column_stack([points.t, points.H.reshape(len(points.t), 16), points.twist])
    buffer = io.StringIO()
    # %.9g keeps nanometre / nano-radian resolution at these magnitudes.
    np.savetxt(buffer, table, delimiter=",", header=",".join(CSV_COLUMNS), comments="", fmt="%.9g")
    return write_atomically(path, buffer.getvalue())


def read_csv(path: PathLike) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(t, H, twist)`` from a file written by `write_csv`."""
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"{p}: no such file")
    with p.open() as f:
        header = f.readline().strip().split(",")
    if header != CSV_COLUMNS:
        raise ValueError(f"{p}: expected the header {','.join(CSV_COLUMNS)}")
    table = np.loadtxt(p, delimiter=",", skiprows=1, ndmin=2)
    return table[:, 0], table[:, 1:17].reshape(-1, 4, 4), table[:, 17:23]


def limits_from_dict(d: dict, where: str = "limits") -> "_core.MotionLimits":
    """`MotionLimits` from a dict with the six keyword names (a number or 3 numbers each)."""
    if not isinstance(d, dict):
        raise ValueError(f"{where}: expected an object with the keys {', '.join(LIMIT_KEYS)}")
    missing = [k for k in LIMIT_KEYS if k not in d]
    extra = [k for k in d if k not in LIMIT_KEYS]
    if missing or extra:
        raise ValueError(
            f"{where}: "
            + "; ".join(
                ([f"missing {', '.join(missing)}"] if missing else [])
                + ([f"unknown {', '.join(extra)}"] if extra else [])
            )
        )
    try:
        return _core.MotionLimits(**{k: d[k] for k in LIMIT_KEYS})
    except (TypeError, RuntimeError) as exc:  # wrong JSON types: name the entry
        raise ValueError(f"{where}: {exc}") from None
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


def limits_to_dict(lim: "_core.MotionLimits") -> dict:
    """The inverse of `limits_from_dict` (arrays become lists), for JSON."""
    out = {}
    for k in LIMIT_KEYS:
        v = getattr(lim, k)
        out[k] = np.asarray(v).tolist()
    return out


def load_limits(path: PathLike, count: int) -> List["_core.MotionLimits"]:
    """Limits for ``count`` motions from a JSON file: one object for all, or a list of ``count``."""
    data = load_json(path)
    if isinstance(data, dict):
        return [limits_from_dict(data, f"{path}")] * count
    if isinstance(data, list):
        if len(data) != count:
            raise ValueError(f"{path}: expected {count} limit objects (one per motion), got {len(data)}")
        return [limits_from_dict(d, f"{path}[{i}]") for i, d in enumerate(data)]
    raise ValueError(f"{path}: expected a limits object or a list of them")


def load_poses(path: PathLike) -> tuple[List[str], List[np.ndarray]]:
    """Named 4x4 poses from JSON: a list of 4x4 matrices (named ``P0, P1, ...``) or an object ``{name: 4x4}``."""
    data = load_json(path)
    if isinstance(data, dict):
        names, raw = list(data.keys()), list(data.values())
    elif isinstance(data, list):
        names, raw = [f"P{i}" for i in range(len(data))], data
    else:
        raise ValueError(f"{path}: expected a list of 4x4 poses or an object of named poses")
    if len(raw) < 2:
        raise ValueError(f"{path}: a motion needs at least 2 poses, got {len(raw)}")
    poses = []
    for name, H in zip(names, raw):
        try:
            A = np.asarray(H, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{path}: pose {name!r} is not a 4x4 matrix of numbers") from None
        if A.shape != (4, 4):
            raise ValueError(f"{path}: pose {name!r} has shape {A.shape}, expected 4x4")
        poses.append(_core.validate_pose(A, f"{path}: pose {name!r}"))
    return names, poses


def peak(values: np.ndarray, limit) -> float:
    """The largest value of ``values`` ((N, 3)) relative to ``limit`` (norm if a float, per axis if 3 values)."""
    bound = np.asarray(limit, dtype=float)
    if bound.ndim == 0:
        return float(np.linalg.norm(values, axis=1).max() / bound) if len(values) else 0.0
    return float((np.abs(values) / bound).max()) if len(values) else 0.0


__all__ = [
    "CSV_COLUMNS",
    "LIMIT_KEYS",
    "SetPoints",
    "limits_from_dict",
    "limits_to_dict",
    "load_limits",
    "load_poses",
    "peak",
    "read_csv",
    "sample",
    "write_csv",
]
