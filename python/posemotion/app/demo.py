"""``posemotion demo``: see the bearing housing, estimate its pose, plan a grasp, write set-points.

The steps on the bundled frame (`posemotion.datasets.BearingFrame`):

1. perception, one call: ``bearing.estimate_bearing_pose`` trains LINEMOD templates from
   the CAD model (cached after the first run), detects the part, takes the pose of the
   matched template and refines it with ICP against the depth image;
2. the pose is scored against the ground truth (`posemotion.evaluation.pose_errors`);
3. a pick-and-place task is planned in the robot base frame (`plan_demo_task`); with the
   optional ``[arm]`` extra (Pinocchio) a Franka Panda hung at the shoulder (`demo_arm`)
   tracks every set-point in joint space instead of the 65 cm reach sphere, and a step it
   cannot follow ends the demo with `TaskInfeasibleError` naming the step and the reason;
4. the set-points are sampled at 1 kHz and written with the pose and the figures, and the
   Panda's joint trajectory beside them (``joints.csv``, ``joints.json``, ``joint_profiles.png``).

Why these three acceptance measures: the frame's ground truth comes from an ArUco board.
It reprojects onto the part well, but its depth is about 37 mm off the sensor's (the
model's visible surface lies 37 mm in front of the measured depth), so the translation
error against it says little. The demo therefore checks the rotation (symmetry-aware, see
below), the mean reprojection distance of the model's points against the ground truth's,
and the median residual of the refined pose's rendered surface against the measured
depth. The housing is a body of revolution about its model y axis: a rotation about that
axis changes nothing that a camera (or a gripper) can see, so the acceptance uses the angle
between the estimated and the true model y axes, and the reprojection distance after the
spin about that axis that best matches the ground truth (a spin maps the model onto
itself but moves each of its points); the full rotation error and the plain
point-to-same-point reprojection distance are printed too.
"""

from __future__ import annotations

import json
import logging
import time
from contextlib import contextmanager
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Iterator, Optional, Union

import numpy as np

from .. import _core
from ..evaluation.datasets import BearingFrame
from ..evaluation.pose_errors import (
    MAX_DEPTH_RESIDUAL_MM,
    MAX_REPROJECTION_PX,
    MAX_ROTATION_DEG,
    PoseErrors,
    depth_residual_mm,
    pose_errors,
)
from ..geometry import rigid_inverse, rotation_angle, se3_exp, validate_pose
from ..io.files import write_atomically
from ..io.mesh import Mesh
from ..motion import MotionLimits, setpoints
from ..motion.tasks import ArmCheck, TaskSequence, Workspace, plan_pick_and_place
from . import bearing

#: The housing's axis of revolution in its model frame.
BEARING_AXIS = np.asarray(bearing.BEARING_REST_AXIS)


# ----------------------------------------------------------------------------- the robot cell


def _upright_base_from_camera(T_cam_obj: np.ndarray, position_base: np.ndarray) -> np.ndarray:
    """T_base_obj with the model's y axis vertical (base +z) and the camera behind (base -x)."""
    R, t = T_cam_obj[:3, :3], T_cam_obj[:3, 3]
    cam_in_obj = -R.T @ t
    up = BEARING_AXIS
    h = cam_in_obj - (cam_in_obj @ up) * up
    x_b = -h / np.linalg.norm(h)  # base x (forward) points away from the camera
    z_b = up
    y_b = np.cross(z_b, x_b)
    T = np.eye(4)
    T[:3, :3] = np.vstack([x_b, y_b, z_b])  # rows: base axes in object coordinates
    T[:3, 3] = position_base
    return T


#: Where the demo's virtual robot sees the part: standing upright on a table, 35 cm in
#: front of and 48 cm below the shoulder (0.59 m away, inside the report's 65 cm reach).
DEMO_OBJECT_POSITION = np.array([0.35, 0.0, -0.48])


def demo_camera_mounting(frame: Optional[BearingFrame] = None) -> np.ndarray:
    """T_base_cam of the demo's hand-to-eye camera (report section 3.2.3).

    The bundled frame was taken without a robot, so a plausible cell is placed around it:
    the part stands upright at `DEMO_OBJECT_POSITION` in the base (shoulder) frame (x
    forward, z up), and the camera is wherever the frame's ground-truth pose puts it
    relative to the part -- 61 cm away, looking down 40 degrees: about 12 cm behind and
    8 cm below the shoulder, as a Kinect on the robot's neck would be. This is what a
    hand-eye calibration would measure for that cell.
    """
    f = frame if frame is not None else BearingFrame()
    T_base_obj = _upright_base_from_camera(f.T_cam_obj, DEMO_OBJECT_POSITION)
    return validate_pose(T_base_obj @ rigid_inverse(f.T_cam_obj), "T_base_cam")


#: The tool's start pose: in front of the shoulder, tool z (the approach axis) pointing down.
DEMO_START_POSE = np.array(
    [[1.0, 0.0, 0.0, 0.25], [0.0, -1.0, 0.0, -0.15], [0.0, 0.0, -1.0, -0.30], [0.0, 0.0, 0.0, 1.0]]
)

#: Free motions (away from the part) and slow ones (near it and carrying it).
DEMO_LIMITS = MotionLimits(
    linear_velocity=0.2,
    linear_acceleration=0.5,
    linear_jerk=2.0,
    angular_velocity=1.0,
    angular_acceleration=2.0,
    angular_jerk=10.0,
)
DEMO_SLOW_LIMITS = MotionLimits(
    linear_velocity=0.05,
    linear_acceleration=0.2,
    linear_jerk=1.0,
    angular_velocity=0.5,
    angular_acceleration=1.0,
    angular_jerk=5.0,
)


def bearing_grasp(mesh: Mesh, T_base_obj: np.ndarray, H_base_tool_start: np.ndarray, steps: int = 72) -> np.ndarray:
    """T_obj_tool of a top-down grasp: tool z along the model's -y (into the part), the tool
    centre at the centre of the model's bounding box.

    The part is a body of revolution about its y axis, so any rotation of the tool about
    that axis grasps it equally well; the one closest to the start orientation is taken
    (the least wrist rotation), searched over ``steps`` angles.
    """
    lo, hi = mesh.bounds
    T = np.eye(4)
    T[:3, :3] = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # columns x, y, z of the tool
    T[:3, 3] = 0.5 * (lo + hi)
    R_start = np.asarray(H_base_tool_start, float)[:3, :3]
    best, best_angle = T, np.inf
    for phi in np.linspace(0.0, 2 * np.pi, int(steps), endpoint=False):
        spin = se3_exp(np.array([0.0, phi, 0.0, 0.0, 0.0, 0.0]))  # about the model's y axis
        cand = spin @ T
        angle = rotation_angle(T_base_obj[:3, :3] @ cand[:3, :3], R_start)
        if angle < best_angle:
            best, best_angle = cand, angle
    return best


def demo_arm():
    """The demo's arm: a Franka Panda hung upside down with its shoulder joint at the shoulder
    frame's origin (`posemotion.arm.hanging_at_shoulder`), tool at its fingertip centre.

    Raises ImportError (saying what to install) without the ``[arm]`` extra.
    """
    from .. import arm

    return arm.load("panda", H_world_base=arm.hanging_at_shoulder())


def plan_demo_task(
    T_cam_obj: np.ndarray,
    mesh: Mesh,
    T_base_cam: np.ndarray,
    *,
    rest: float = 1.0,
    workspace: Optional[Workspace] = Workspace(radius=0.65),
    arm: Optional[ArmCheck] = None,
) -> TaskSequence:
    """Pick the part, lift it 5 cm, move it 10 cm to the left, set it down and retreat.

    ``arm`` (e.g. `demo_arm`): every step is tracked in joint space; a step the arm cannot
    follow raises `posemotion.motion.tasks.TaskInfeasibleError`.
    """
    T_base_obj = T_base_cam @ T_cam_obj
    T_obj_tool = bearing_grasp(mesh, T_base_obj, DEMO_START_POSE)
    return plan_pick_and_place(
        T_base_cam,
        T_cam_obj,
        T_obj_tool,
        DEMO_START_POSE,
        place_offset_base=(0.0, 0.10, 0.0),
        clearance=0.10,
        lift_height=0.05,
        limits=DEMO_LIMITS,
        slow_limits=DEMO_SLOW_LIMITS,
        workspace=workspace,
        rest=rest,
        arm=arm,
    )


# ----------------------------------------------------------------------------- the demo


@dataclass
class DemoResult:
    output_dir: Path
    T_cam_obj: np.ndarray
    errors: PoseErrors
    files: dict
    duration_s: float
    #: the Panda's `posemotion.arm.FollowResult` (None without the ``[arm]`` extra)
    arm_result: Any = None


log = logging.getLogger(__name__)


class _Progress:
    """The demo's numbered steps and findings as log records (INFO, or DEBUG when quiet)."""

    def __init__(self, quiet: bool, total: int):
        self.level = logging.DEBUG if quiet else logging.INFO
        self.total, self.k = total, 0

    @contextmanager
    def step(self, what: str) -> Iterator[None]:
        self.k += 1
        t0 = time.perf_counter()
        log.log(self.level, "[%d/%d] %s ...", self.k, self.total, what)
        yield
        log.log(self.level, "      done in %.2f s", time.perf_counter() - t0)

    def say(self, text: str) -> None:
        log.log(self.level, "%s", text)


def _json_value(v):
    """Numbers and flags for JSON (NaN, which JSON lacks, becomes null)."""
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if isinstance(v, (int, np.integer)):
        return int(v)
    if isinstance(v, (float, np.floating)):
        return float(v) if np.isfinite(v) else None
    return v if isinstance(v, str) else str(v)


def _fmt(T: np.ndarray) -> str:
    return "\n".join("      " + " ".join(f"{v:+.4f}" for v in row) for row in T)


def run_demo(
    output_dir: Union[str, Path] = "posemotion-demo",
    *,
    T_cam_obj: Optional[np.ndarray] = None,
    cache_dir: Optional[Union[str, Path]] = None,
    rate: float = 1000.0,
    figures: bool = True,
    quiet: bool = False,
) -> DemoResult:
    """Run the demo; write ``setpoints.csv``, ``pose.json``, ``detection.png`` and
    ``setpoint_profiles.png`` into ``output_dir``, and with the ``[arm]`` extra the Panda's
    ``joints.csv`` (`posemotion.arm.JointTrajectory.write_csv`), ``joints.json`` (its placement
    and `posemotion.arm.Feasibility`) and ``joint_profiles.png``.

    ``T_cam_obj``: skip perception and use this pose (tests, or a pose from elsewhere);
    ``cache_dir``: where the trained templates are kept (default: the pipeline's).
    The steps and findings are logged to ``posemotion.app.demo`` at INFO (DEBUG with
    ``quiet``); ``posemotion demo`` shows them on stderr.
    """
    t_start = time.perf_counter()
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    prog = _Progress(quiet, 6 if T_cam_obj is None else 4)
    prog.say(f"posemotion {_core.__version__} demo -> {out}/")
    frame = BearingFrame()
    mesh = Mesh.load(frame.model_path, scale=0.001)
    hypothesis = None
    if T_cam_obj is None:
        with prog.step("LINEMOD templates from the CAD model (rendered once, then read from the cache)"):
            detector, _ = bearing.train_bearing_detector(cache_dir=cache_dir)
        with prog.step("detection, pose of the matched template, ICP refinement against the depth"):
            hypothesis = bearing.estimate_bearing_pose(frame=frame, detector=detector)
        T_est = np.asarray(hypothesis.T_cam_obj, float)
        source = "estimated (LINEMOD + ICP + support plane)"
    else:
        T_est = validate_pose(np.asarray(T_cam_obj, float), "T_cam_obj")
        source = "given"
    with prog.step("pose errors against the ground truth and the measured depth"):
        err = pose_errors(T_est, frame.T_cam_obj, mesh, frame.K, frame.depth)
    prog.say(f"      T_cam_obj ({source}):\n{_fmt(T_est)}")

    def verdict(ok):
        return "ok" if ok else "FAIL"

    prog.say(
        f"      rotation error, symmetry-aware (model y axes) {err.axis_rotation_deg:6.2f} deg  "
        f"(<= {MAX_ROTATION_DEG:g}: {verdict(err.axis_rotation_deg <= MAX_ROTATION_DEG)})"
    )
    prog.say(
        f"      rotation error, full                          {err.rotation_deg:6.2f} deg  "
        "(a spin about the part's axis of revolution is invisible)"
    )
    prog.say(
        f"      mean reprojection distance vs ground truth     {err.reprojection_px:6.2f} px   "
        f"(<= {MAX_REPROJECTION_PX:g}: {verdict(err.reprojection_px <= MAX_REPROJECTION_PX)}; "
        f"best spin about the axis)"
    )
    prog.say(f"      mean reprojection distance, same points        {err.reprojection_plain_px:6.2f} px")
    prog.say(
        f"      median depth residual vs the sensor            {err.depth_residual_mm:6.2f} mm   "
        f"(<= {MAX_DEPTH_RESIDUAL_MM:g}: {verdict(err.depth_residual_mm <= MAX_DEPTH_RESIDUAL_MM)}; "
        f"ground truth: {err.depth_residual_gt_mm:.1f} mm, its ArUco depth is off)"
    )
    prog.say(f"      translation error vs ground truth              {err.translation_mm:6.1f} mm")

    try:
        panda = demo_arm()
    except ImportError as exc:
        panda = None
        prog.say(f"      no joint-space check ({exc}); the task is checked against the 65 cm reach")
    what = "grasp task in the robot base frame (approach, grasp, lift, move, set down, retreat)"
    with prog.step(what + (", tracked by the Panda in joint space" if panda is not None else "")):
        T_base_cam = demo_camera_mounting(frame)
        if panda is None:
            task = plan_demo_task(T_est, mesh, T_base_cam)
        else:
            task = plan_demo_task(T_est, mesh, T_base_cam, workspace=None, arm=panda)
        seq = task.build()
        events = task.events(seq)
        times = task.step_times(seq)
    for s, m in zip(task.steps, seq.motions):
        t0, t1 = times[s.name]
        prog.say(f"      {s.name:16s} {m.kind:8s} {t0:6.2f} -> {t1:6.2f} s")
    for e in events:
        prog.say(f"      {e.name:16s} event    at {e.time:6.2f} s (after {e.after_step})")
    followed = task.arm_result
    if followed is not None:
        prog.say("      the Panda's joint trajectory against its limits:")
        prog.say("\n".join("      " + line for line in followed.feasibility.table().splitlines()))

    with prog.step(f"set-points at {rate:g} Hz, pose.json" + (", figures" if figures else "")):
        pts = setpoints.sample(seq, rate)
        files = {"setpoints": setpoints.write_csv(out / "setpoints.csv", pts)}
        T_base_obj = T_base_cam @ T_est
        info = {
            "posemotion": _core.__version__,
            "frame": "bearing_rgbd (bundled; see python/posemotion/data/bearing_rgbd/LICENSE.md)",
            "pose_source": source,
            "T_cam_obj": T_est.tolist(),
            "T_cam_obj_ground_truth": frame.T_cam_obj.tolist(),
            "errors": {k: _json_value(v) for k, v in asdict(err).items()},
            "acceptance": {
                "max_axis_rotation_deg": MAX_ROTATION_DEG,
                "max_reprojection_px": MAX_REPROJECTION_PX,
                "max_depth_residual_mm": MAX_DEPTH_RESIDUAL_MM,
                "passed": err.passes(),
            },
            "T_base_cam": T_base_cam.tolist(),
            "T_base_obj": T_base_obj.tolist(),
            "steps": [
                {
                    "name": s.name,
                    "kind": m.kind,
                    "start": times[s.name][0],
                    "end": times[s.name][1],
                    "limits": setpoints.limits_to_dict(s.limits),
                }
                for s, m in zip(task.steps, seq.motions)
            ],
            "events": [{"name": e.name, "after_step": e.after_step, "time": e.time} for e in events],
            "setpoints": {"file": "setpoints.csv", "rate_hz": rate, "samples": len(pts), "duration_s": seq.duration},
        }
        if hypothesis is not None:
            info["hypothesis"] = {
                k: _json_value(getattr(hypothesis, k))
                for k in ("class_id", "score", "template_id", "similarity", "refined", "icp_rmse", "icp_fitness")
                if hasattr(hypothesis, k)
            }
        files["pose"] = out / "pose.json"
        write_atomically(files["pose"], json.dumps(info, indent=2))
        if figures:
            from . import plots  # matplotlib is imported only when figures are asked for

            files["detection"] = plots.plot_detection(
                out / "detection.png",
                frame.color,
                frame.K,
                mesh.vertices,
                T_est,
                frame.T_cam_obj,
                title=f"estimate (yellow, axes x red y green z blue) and ground truth (magenta): "
                f"{err.axis_rotation_deg:.1f} deg, {err.reprojection_px:.1f} px, {err.depth_residual_mm:.1f} mm",
            )
            steps = [(s.name, *times[s.name], s.limits) for s in task.steps]
            files["profiles"] = plots.plot_setpoint_profiles(
                out / "setpoint_profiles.png",
                pts,
                steps,
                [(e.name, e.time) for e in events],
                title="bearing pick-and-place: set-point against its limits (dashed/dotted)",
            )
        if followed is not None and panda is not None:
            files.update(_write_joints(out, panda, followed, task, seq, events, figures))
    for f in files.values():
        prog.say(f"wrote {f}")
    total = time.perf_counter() - t_start
    prog.say(
        f"demo finished in {total:.1f} s" + ("" if err.passes() else "; the pose is outside the acceptance bounds")
    )
    return DemoResult(out, T_est, err, files, total, followed)


def _write_joints(out: Path, panda, followed, task: TaskSequence, seq, events, figures: bool) -> dict:
    """The Panda's joint trajectory (CSV), its placement and report (JSON) and the joint figure."""
    files = {"joints": followed.trajectory.write_csv(out / "joints.csv")}
    times = task.step_times(seq)
    info = {
        "arm": panda.name,
        "H_world_base": panda.H_world_base.tolist(),
        "tool_frame": panda.tool_frame,
        "joint_names": panda.joint_names,
        "limits": {
            "lower_rad": panda.limits.lower.tolist(),
            "upper_rad": panda.limits.upper.tolist(),
            "velocity_rad_s": panda.limits.velocity.tolist(),
            "acceleration_rad_s2": [_json_value(v) for v in panda.limits.acceleration],
        },
        "joints": {"file": "joints.csv", "samples": len(followed.trajectory)},
        "feasibility": followed.feasibility.to_dict(),
    }
    files["joints_report"] = out / "joints.json"
    files["joints_report"].write_text(json.dumps(info, indent=2))
    if figures:
        from .joint_plots import plot_joint_profiles

        files["joint_profiles"] = plot_joint_profiles(
            out / "joint_profiles.png",
            followed,
            panda.limits,
            [(s.name, *times[s.name]) for s in task.steps],
            [(e.name, e.time) for e in events],
            title="bearing pick-and-place: the Panda's joints against their limits (dashed)",
        )
    return files


__all__ = [
    "DemoResult",
    "PoseErrors",
    "bearing_grasp",
    "demo_arm",
    "demo_camera_mounting",
    "depth_residual_mm",
    "plan_demo_task",
    "pose_errors",
    "run_demo",
]
