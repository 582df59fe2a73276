"""Robot files shipped by the PyPI package ``example-robot-data`` and the arms made from them.

The package installs its URDF, SRDF and mesh files under a shared prefix
(``.../cmeel.prefix/share/example-robot-data/robots``) and no Python module, so the files
are found through the distribution's file list. Mesh paths in those URDFs read
``package://example-robot-data/robots/...``: the package directory handed to Pinocchio is the
``share`` folder above ``example-robot-data``.

Joint acceleration limits are not part of URDF. The Panda's are Franka's published joint
limits (rad/s^2); for the other arms none is known here, so their accelerations are reported
but not checked unless limits are given (`Arm.with_limits`).
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Dict, Optional, Tuple

import numpy as np

from ._pin import INSTALL_HINT


@dataclass(frozen=True)
class RobotFiles:
    """Where one robot of ``example-robot-data`` lives: URDF, SRDF and the package folder for meshes."""

    urdf: Path
    srdf: Optional[Path]
    package_dir: Path


@dataclass(frozen=True)
class RobotSpec:
    """A known arm: its files (relative to the robots folder), tool frame and the limits URDF lacks."""

    urdf: str
    srdf: Optional[str]
    tool_frame: str
    acceleration: Optional[Tuple[float, ...]] = None


#: Arms of ``example-robot-data`` that `load` knows. The Panda's accelerations are Franka's
#: joint limits [15, 7.5, 10, 12.5, 15, 20, 20] rad/s^2.
ROBOTS: Dict[str, RobotSpec] = {
    "panda": RobotSpec(
        "panda_description/urdf/panda.urdf",
        "panda_description/srdf/panda.srdf",
        "panda_hand_tcp",
        (15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0),
    ),
    "kinova": RobotSpec(
        "kinova_description/robots/kinova.urdf", "kinova_description/srdf/kinova.srdf", "j2s6s200_end_effector"
    ),
    "ur5": RobotSpec("ur_description/urdf/ur5_robot.urdf", "ur_description/srdf/ur5.srdf", "tool0"),
}


def robots_dir() -> Path:
    """The ``robots`` folder installed by ``example-robot-data``."""
    try:
        files = metadata.files("example-robot-data") or []
    except metadata.PackageNotFoundError:
        raise ImportError(f"the robot files are missing: {INSTALL_HINT}") from None
    for f in files:
        if str(f).endswith(".urdf") and "example-robot-data" in Path(str(f)).parts:
            for folder in Path(str(f.locate())).parents:
                if folder.name == "robots" and folder.parent.name == "example-robot-data":
                    return folder
    raise ImportError(f"example-robot-data is installed but ships no robots folder; {INSTALL_HINT}")


def robot_files(name: str) -> RobotFiles:
    """The files of the arm ``name`` (one of `ROBOTS`)."""
    spec = _spec(name)
    root = robots_dir()
    urdf = root / spec.urdf
    if not urdf.is_file():
        raise ImportError(f"example-robot-data has no {spec.urdf}; {INSTALL_HINT}")
    srdf = root / spec.srdf if spec.srdf else None
    return RobotFiles(urdf, srdf if srdf is not None and srdf.is_file() else None, root.parent.parent)


def _spec(name: str) -> RobotSpec:
    if not isinstance(name, str) or name.lower() not in ROBOTS:
        raise ValueError(f"name: expected one of {', '.join(ROBOTS)}, got {name!r}")
    return ROBOTS[name.lower()]


def acceleration_limits(name: str) -> Optional[np.ndarray]:
    """The known joint acceleration limits of ``name`` (rad/s^2), or None."""
    acc = _spec(name).acceleration
    return None if acc is None else np.asarray(acc, dtype=float)


__all__ = ["ROBOTS", "RobotFiles", "RobotSpec", "acceleration_limits", "robot_files", "robots_dir"]
