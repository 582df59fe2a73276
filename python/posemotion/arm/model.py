"""`ArmModel`: a serial arm from URDF (and SRDF) through Pinocchio, placed in the task's world frame.

Everything kinematic is Pinocchio's: the model and the collision geometry come from its URDF
loaders, the collision pairs from the SRDF (`pinocchio.removeCollisionPairs`), poses and
Jacobians from its forward kinematics, self-collision from its collision model (Coal). The
arm keeps one joint angle per joint: joints that do not move the tool (a gripper's fingers)
are locked at their SRDF ``default`` value (else at zero) with `pinocchio.buildReducedModel`,
and continuous joints are read as revolute ones bounded to one turn each way (+-2 pi).

Frames: ``H_world_base`` places the robot's base (its URDF root) in the task's world frame
(for the tasks of `posemotion.motion.tasks`, the shoulder frame); ``T_frame_tool`` puts the
tool frame on the URDF's ``tool_frame``. Twists and Jacobians follow the set-points'
convention: ``[angular velocity; linear velocity of the tool origin]`` in world axes.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._checks import as_pose
from ._pin import pin
from .limits import JointLimits

PathLike = Union[str, "os.PathLike[str]"]

#: Name of the frame that `Arm` adds for the tool.
TOOL_FRAME = "posemotion_tool"


def _urdf_text(path: Path) -> str:
    """The URDF with continuous joints made revolute (+-2 pi), so that q holds one angle per joint."""
    tree = ET.parse(path)
    for joint in tree.getroot().iter("joint"):
        if joint.get("type") == "continuous":
            joint.set("type", "revolute")
            lim = joint.find("limit")
            if lim is None:
                lim = ET.SubElement(joint, "limit", effort="0", velocity="0")
            lim.set("lower", repr(-2 * np.pi))
            lim.set("upper", repr(2 * np.pi))
    return ET.tostring(tree.getroot(), encoding="unicode")


class ArmModel:
    """A serial arm: Pinocchio model, collision model, tool frame, base placement and joint limits.

    `posemotion.arm.Arm` adds inverse kinematics and tracking; build one with `Arm.from_urdf`
    or `posemotion.arm.load`. Joint vectors ``q`` hold one angle
    (rad) per joint, in `joint_names` order.
    """

    def __init__(
        self,
        model: "pin.Model",
        geometry: "Optional[pin.GeometryModel]",
        tool_frame: str,
        *,
        limits: JointLimits,
        T_frame_tool: Optional[np.ndarray] = None,
        H_world_base: Optional[np.ndarray] = None,
        q_default: Optional[np.ndarray] = None,
        name: str = "",
    ):
        if model.nq != model.nv:
            raise ValueError("model: every joint must have one coordinate (revolute or prismatic)")
        if not model.existFrame(tool_frame):
            raise ValueError(f"tool_frame: the model has no frame {tool_frame!r}")
        self.name = name or model.name
        self._source_model = model  # without the tool frame, for the copies of `_copy`
        self.model = pin.Model(model)
        self.tool_frame = tool_frame
        self.T_frame_tool = np.eye(4) if T_frame_tool is None else as_pose(T_frame_tool, "T_frame_tool")
        parent = self.model.frames[self.model.getFrameId(tool_frame)]
        placement = parent.placement * pin.SE3(self.T_frame_tool)
        self._tool = self.model.addFrame(
            pin.Frame(
                TOOL_FRAME, parent.parentJoint, self.model.getFrameId(tool_frame), placement, pin.FrameType.OP_FRAME
            )
        )
        self.data = self.model.createData()
        self.geometry = geometry
        self.geometry_data = pin.GeometryData(geometry) if geometry is not None else None
        self.H_world_base = np.eye(4) if H_world_base is None else as_pose(H_world_base, "H_world_base")
        self._H_base_world = np.linalg.inv(self.H_world_base)
        self._R_world_base = self.H_world_base[:3, :3].copy()
        if len(limits) != self.model.nq:
            raise ValueError(f"limits: expected {self.model.nq} joints, got {len(limits)}")
        self.limits = limits
        self.q_default = (
            np.clip(0.5 * (limits.lower + limits.upper), limits.lower, limits.upper)
            if q_default is None
            else self.check_q(q_default, "q_default")
        )

    # -- construction ----------------------------------------------------------------------------
    @classmethod
    def from_urdf(
        cls,
        path: PathLike,
        tool_frame: str,
        srdf: Optional[PathLike] = None,
        *,
        package_dirs: Optional[Sequence[PathLike]] = None,
        T_frame_tool: Optional[np.ndarray] = None,
        H_world_base: Optional[np.ndarray] = None,
        acceleration: Optional[npt.ArrayLike] = None,
        name: str = "",
    ):
        """Load an arm from ``path`` (URDF) with its tool at ``tool_frame``.

        ``srdf``: the robot's SRDF; its ``disable_collisions`` pairs are removed from the
        self-collision check and its ``default`` state is the default posture. Without it every
        pair of bodies is checked. ``package_dirs``: folders that ``package://`` mesh paths are
        relative to (default: the URDF's grandparent folder's parent, as ROS packages lie).
        Position and velocity limits come from the URDF; ``acceleration`` (rad/s^2, a number
        or one per joint) from the caller, else unchecked. Override any with `with_limits`.
        """
        p = Path(path)
        if not p.is_file():
            raise ValueError(f"path: no such URDF file {p}")
        dirs = [str(d) for d in package_dirs] if package_dirs is not None else [str(p.resolve().parents[2])]
        text = _urdf_text(p)
        full = pin.buildModelFromXML(text)
        geom = pin.buildGeomFromUrdfString(full, text, pin.GeometryType.COLLISION, package_dirs=dirs)
        geom.addAllCollisionPairs()
        q_ref = pin.neutral(full)
        if srdf is not None:
            s = Path(srdf)
            if not s.is_file():
                raise ValueError(f"srdf: no such file {s}")
            pin.removeCollisionPairs(full, geom, str(s))
            pin.loadReferenceConfigurations(full, str(s), False)
            if "default" in full.referenceConfigurations:
                q_ref = np.array(full.referenceConfigurations["default"], dtype=float)
        if not full.existFrame(tool_frame):
            raise ValueError(f"tool_frame: {p.name} has no frame {tool_frame!r}")
        # Lock every joint that does not carry the tool (a gripper's fingers).
        chain = set(full.supports[full.frames[full.getFrameId(tool_frame)].parentJoint])
        lock = [j for j in range(1, full.njoints) if j not in chain]
        if lock:
            model, geom = pin.buildReducedModel(full, geom, lock, q_ref)
        else:
            model = full
        keep = [full.idx_qs[j] for j in sorted(chain) if j > 0]
        q_default = np.clip(q_ref[keep], model.lowerPositionLimit, model.upperPositionLimit)
        n = model.nq
        limits = JointLimits(
            np.array(model.lowerPositionLimit, float),
            np.array(model.upperPositionLimit, float),
            np.array(model.velocityLimit, float),
            np.full(n, np.inf) if acceleration is None else np.asarray(acceleration, dtype=float),
        )
        if not np.all(limits.velocity > 0):
            raise ValueError(f"path: {p.name} gives a velocity limit <= 0; pass limits with Arm.with_limits")
        return cls(
            model,
            geom,
            tool_frame,
            limits=limits,
            T_frame_tool=T_frame_tool,
            H_world_base=H_world_base,
            q_default=q_default,
            name=name or p.stem,
        )

    def _copy(self, **changes):
        kw: dict = dict(
            limits=self.limits,
            T_frame_tool=self.T_frame_tool,
            H_world_base=self.H_world_base,
            q_default=self.q_default,
            name=self.name,
        )
        kw.update(changes)
        return type(self)(self._source_model, self.geometry, self.tool_frame, **kw)

    def with_limits(
        self,
        *,
        lower: Optional[npt.ArrayLike] = None,
        upper: Optional[npt.ArrayLike] = None,
        velocity: Optional[npt.ArrayLike] = None,
        acceleration: Optional[npt.ArrayLike] = None,
    ):
        """The same arm with some joint limits replaced (a number applies to every joint)."""
        lim = self.limits.overridden(lower=lower, upper=upper, velocity=velocity, acceleration=acceleration)
        return self._copy(limits=lim, q_default=np.clip(self.q_default, lim.lower, lim.upper))

    def placed(self, H_world_base: np.ndarray):
        """The same arm with its base at ``H_world_base`` (4x4, metres)."""
        return self._copy(H_world_base=as_pose(H_world_base, "H_world_base"))

    def with_tool(self, T_frame_tool: np.ndarray):
        """The same arm with the tool frame at ``T_frame_tool`` on the URDF's tool frame."""
        return self._copy(T_frame_tool=as_pose(T_frame_tool, "T_frame_tool"))

    # -- basics ------------------------------------------------------------------------------------
    @property
    def dof(self) -> int:
        """Number of joints."""
        return int(self.model.nq)

    @property
    def joint_names(self) -> List[str]:
        return [str(n) for n in list(self.model.names)[1:]]

    def check_q(self, q: npt.ArrayLike, name: str = "q") -> np.ndarray:
        """``q`` as a float vector of `dof` finite angles, else ValueError naming ``name``."""
        try:
            v = np.asarray(q, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected {self.dof} joint angles") from None
        if v.shape != (self.dof,) or not np.all(np.isfinite(v)):
            raise ValueError(f"{name}: expected {self.dof} finite joint angles (rad), got shape {v.shape}")
        return v.copy()

    def random_q(self, rng: np.random.Generator, count: Optional[int] = None) -> np.ndarray:
        """Joint angles drawn uniformly within the position limits ((n,) or (count, n))."""
        size = (self.dof,) if count is None else (int(count), self.dof)
        return rng.uniform(self.limits.lower, self.limits.upper, size=size)

    # -- kinematics (Pinocchio) ------------------------------------------------------------------
    def _tool_in_base(self, q: np.ndarray) -> "pin.SE3":
        pin.framesForwardKinematics(self.model, self.data, q)
        return self.data.oMf[self._tool]

    def fk(self, q: npt.ArrayLike) -> np.ndarray:
        """H_world_tool (4x4, metres) at joint angles ``q``."""
        return self.H_world_base @ self._tool_in_base(self.check_q(q)).homogeneous

    def jacobian(self, q: npt.ArrayLike) -> np.ndarray:
        """The tool's 6 x n Jacobian: rows ``[angular; linear velocity of the tool origin]``, world axes."""
        pin.computeJointJacobians(self.model, self.data, self.check_q(q))
        pin.updateFramePlacement(self.model, self.data, self._tool)
        J = pin.getFrameJacobian(self.model, self.data, self._tool, pin.ReferenceFrame.LOCAL_WORLD_ALIGNED)
        R = self._R_world_base
        return np.vstack([R @ J[3:], R @ J[:3]])

    def _local_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Pinocchio's LOCAL tool Jacobian ([linear; angular] in the tool frame); also updates the poses."""
        pin.computeJointJacobians(self.model, self.data, q)  # also the joints' placements
        pin.updateFramePlacement(self.model, self.data, self._tool)
        return pin.getFrameJacobian(self.model, self.data, self._tool, pin.ReferenceFrame.LOCAL)

    def manipulability(self, q: npt.ArrayLike) -> float:
        """Yoshikawa's measure sqrt(det(J J^T)) of the tool Jacobian (0 at a singularity)."""
        return _manipulability(self.jacobian(q))

    def to_base(self, H_world_tool: np.ndarray) -> np.ndarray:
        """A world pose in the base frame."""
        return self._H_base_world @ H_world_tool

    # -- self-collision (Pinocchio / Coal) ---------------------------------------------------------
    def collisions(self, q: npt.ArrayLike) -> List[Tuple[str, str]]:
        """The pairs of bodies (geometry names) that touch at ``q``; empty when collision-free."""
        if self.geometry is None or self.geometry_data is None:
            return []
        pin.computeCollisions(self.model, self.data, self.geometry, self.geometry_data, self.check_q(q), False)
        out = []
        for k, res in enumerate(self.geometry_data.collisionResults):
            if res.isCollision():
                pair = self.geometry.collisionPairs[k]
                objs = self.geometry.geometryObjects
                out.append((str(objs[pair.first].name), str(objs[pair.second].name)))
        return out

    def in_collision(self, q: npt.ArrayLike) -> bool:
        """True when any checked pair of bodies touches at ``q`` (stops at the first one)."""
        if self.geometry is None or self.geometry_data is None:
            return False
        return bool(
            pin.computeCollisions(self.model, self.data, self.geometry, self.geometry_data, self.check_q(q), True)
        )

    def __repr__(self) -> str:
        return f"Arm({self.name!r}, {self.dof} joints, tool {self.tool_frame!r})"


def _manipulability(J: np.ndarray) -> float:
    return float(np.sqrt(max(np.linalg.det(J @ J.T), 0.0)))


__all__ = ["TOOL_FRAME", "ArmModel"]
