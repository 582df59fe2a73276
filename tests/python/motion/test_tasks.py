"""Task sequences: the report's bottle example, pick-and-place from a detection, the workspace."""

import numpy as np
import pytest

import posemotion as pm
from posemotion.motion import tasks
from posemotion.motion.tasks import BOTTLE_POSES


def _within(part, limit, rel=1e-9):
    """(N, 3) vectors within a MotionLimits entry: a float bounds the norm, 3 values each axis."""
    bound = np.asarray(limit, dtype=float)
    if bound.ndim == 0:
        return bool(np.all(np.linalg.norm(part, axis=1) <= bound * (1 + rel)))
    return bool(np.all(np.abs(part) <= bound * (1 + rel)))


def test_bottle_sequence_passes_exactly_through_h0_to_h5():
    task = tasks.bottle_pouring_task()
    seq = task.build()
    names = ["H0", "H1", "H2", "H3", "H4", "H5"]
    ends = [seq.start_time] + [t0 + m.duration for t0, m in zip(seq.start_times, seq.motions)]
    for name, t in zip(names, ends):
        H = pm.validate_pose(BOTTLE_POSES[name], name)
        np.testing.assert_allclose(seq.pose(t), H, atol=1e-9, err_msg=name)
    assert [m.kind for m in seq.motions] == ["screw", "screw", "linear", "linear", "rotation"]


def test_bottle_sequence_respects_each_motions_limits():
    task = tasks.bottle_pouring_task()
    seq = task.build()
    for step, motion, t0 in zip(task.steps, seq.motions, seq.start_times):
        t = t0 + np.linspace(0.0, motion.duration, 4001)
        lim = step.limits
        for getter, lin, ang in [
            (seq.twist, lim.linear_velocity, lim.angular_velocity),
            (seq.acceleration, lim.linear_acceleration, lim.angular_acceleration),
            (seq.jerk, lim.linear_jerk, lim.angular_jerk),
        ]:
            x = getter(t)
            assert _within(x[:, :3], ang), step.name
            assert _within(x[:, 3:], lin), step.name
    # The report's peak values (section 4.4.2) show up in the sequence.
    w1 = np.linalg.norm(seq.twist(seq.start_times[0] + np.linspace(0, seq.motions[0].duration, 2001))[:, :3], axis=1)
    assert abs(w1.max() - 0.2 / 0.65) < 1e-3


def test_report_motion2_bulges_outside_the_65cm_reach():
    with pytest.raises(tasks.WorkspaceError, match="screw to pre-grasp"):
        tasks.bottle_pouring_task(workspace=tasks.Workspace(radius=0.65)).build()


def test_gripper_event_lengthens_the_rest_after_the_linear_approach():
    task = tasks.bottle_pouring_task(rest=2.0)
    seq = task.build()
    (event,) = task.events(seq)
    assert event.after_step == "linear approach"
    i = [s.name for s in task.steps].index("linear approach")
    gap = seq.start_times[i + 1] - (seq.start_times[i] + seq.motions[i].duration)
    assert gap == pytest.approx(3.0)  # 2 s rest + 1 s gripper
    # The set-point is held during the rest.
    t = np.linspace(event.time, seq.start_times[i + 1], 11)
    H = seq.pose(t)
    assert np.abs(H - H[0]).max() == 0.0


def _limits(v=0.1, w=0.5):
    return pm.MotionLimits(
        linear_velocity=v,
        linear_acceleration=0.3,
        linear_jerk=1.0,
        angular_velocity=w,
        angular_acceleration=1.0,
        angular_jerk=5.0,
    )


def test_pick_and_place_from_a_camera_detection():
    T_base_cam = np.eye(4)
    T_base_cam[:3, :3] = np.diag([1.0, -1.0, -1.0])  # camera z pointing down
    T_base_cam[:3, 3] = [0.35, 0.0, 0.6]  # looking down from 60 cm
    T_cam_obj = np.diag([1.0, -1.0, -1.0, 1.0])  # object upright: its z along base +z
    T_cam_obj[:3, 3] = [0.0, 0.05, 0.55]
    T_obj_tool = np.diag([1.0, -1.0, -1.0, 1.0])  # tool z pointing down into the object
    H_start = np.eye(4)
    H_start[:3, 3] = [0.2, 0.0, 0.3]
    task = tasks.plan_pick_and_place(
        T_base_cam, T_cam_obj, T_obj_tool, H_start, limits=_limits(), slow_limits=_limits(v=0.03, w=0.2)
    )
    seq = task.build()
    names = [s.name for s in task.steps]
    assert names == ["approach", "linear approach", "lift", "move", "set down", "retreat"]
    H_grasp = T_base_cam @ T_cam_obj @ T_obj_tool
    t_grasp = task.step_times(seq)["linear approach"][1]
    np.testing.assert_allclose(seq.pose(t_grasp), H_grasp, atol=1e-9)
    # The pre-grasp is 10 cm above the grasp (tool -z = up here), reached by a linear motion.
    H_pre = seq.pose(task.step_times(seq)["approach"][1])
    np.testing.assert_allclose(H_pre[:3, 3] - H_grasp[:3, 3], [0, 0, 0.10], atol=1e-9)
    assert seq.motions[1].kind == "linear"
    assert [e.name for e in task.events(seq)] == ["close gripper", "open gripper"]


def test_bad_task_input_raises_value_errors():
    lim = _limits()
    with pytest.raises(ValueError, match="orthonormal"):
        tasks.TaskSequence(np.diag([2.0, 1, 1, 1]), lim)
    task = tasks.TaskSequence(np.eye(4), lim, workspace=tasks.Workspace(radius=0.65))
    with pytest.raises(tasks.WorkspaceError, match="far"):
        far = np.eye(4)
        far[:3, 3] = [0.8, 0, 0]
        task.move_to("far", far)
    with pytest.raises(ValueError, match="gripper action needs a motion"):
        tasks.TaskSequence(np.eye(4), lim).grasp()
    with pytest.raises(ValueError, match="rest"):
        tasks.TaskSequence(np.eye(4), lim, rest=-1.0)
    with pytest.raises(ValueError, match="unique"):
        t = tasks.TaskSequence(np.eye(4), lim)
        t.lift(0.01, name="a").lift(0.01, name="a")
    with pytest.raises(ValueError, match="at least one motion"):
        tasks.TaskSequence(np.eye(4), lim).build()
    with pytest.raises(ValueError, match="radius"):
        tasks.Workspace(radius=-1)
