"""`Arm.follow`: the report's bottle example and the demo's task are tracked by a Panda; a task
out of reach or too fast is caught and names its step."""

import numpy as np
import pytest

import posemotion as pm
from posemotion import arm as pm_arm
from posemotion.motion import setpoints
from posemotion.motion.tasks import BOTTLE_POSES, TaskInfeasibleError, TaskSequence, bottle_pouring_task


@pytest.fixture(scope="module")
def bottle():
    panda = pm_arm.load("panda", H_world_base=pm_arm.BOTTLE_H_WORLD_BASE, T_frame_tool=pm_arm.T_TCP_REPORT_TOOL)
    task = bottle_pouring_task(arm=panda)
    seq = task.build()  # tracks it; raises when the Panda cannot
    return panda, task, seq, task.arm_result


def test_bottle_example_is_followed_with_every_margin(bottle):
    panda, task, seq, res = bottle
    f = res.feasibility
    assert f.ok, f.message
    assert f.max_position_error <= 1e-5 and f.max_rotation_error <= 1e-5
    assert np.all(f.limit_margin > 0) and np.all(f.peak_velocity < f.velocity_limit)
    assert np.all(f.peak_acceleration < f.acceleration_limit) and f.min_manipulability >= 0.01
    assert f.collision is None and f.collision_samples > len(res.t) // 20
    table = f.table()
    for name in panda.joint_names:
        assert name in table
    assert "tracking error" in table and "manipulability" in table and "result: ok" in table


def test_the_joint_trajectory_puts_the_tool_on_the_set_points(bottle):
    panda, task, seq, res = bottle
    pts = setpoints.sample(seq, 1000.0)
    np.testing.assert_allclose(res.t, pts.t)
    for k in range(0, len(pts), 1499):
        H = panda.fk(res.q[k])
        assert np.linalg.norm(H[:3, 3] - pts.H[k, :3, 3]) <= 1e-5
        # the joint velocity makes the set-point's twist ([w; v] of the tool origin, world frame)
        np.testing.assert_allclose(panda.jacobian(res.q[k]) @ res.qd[k], pts.twist[k], atol=2e-4)
    np.testing.assert_allclose(panda.fk(res.q[0]), BOTTLE_POSES["H0"], atol=1e-4)  # H0 has 4 printed digits


def test_self_motion_keeps_more_margin_than_plain_tracking(bottle):
    panda, task, seq, res = bottle
    plain = panda.follow(seq, res.q[0], null_space_gain=0.0, steps=[s.name for s in task.steps])
    assert plain.feasibility.max_position_error <= 1e-5
    assert np.allclose(plain.q[-1], plain.q[-2], atol=1e-9)  # at rest again at the end

    # normalised distance of the worst joint to its limits, and the least manipulability
    def worst(r):
        return (panda.limits.margin(r.q) / (panda.limits.upper - panda.limits.lower)).min()

    assert worst(res) > worst(plain) or res.feasibility.min_manipulability > plain.feasibility.min_manipulability


def test_demo_task_is_followed_by_the_panda_hung_at_the_shoulder():
    from posemotion.app import demo

    f = pm.datasets.BearingFrame()
    mesh = pm.Mesh.load(f.model_path, scale=0.001)
    task = demo.plan_demo_task(f.T_cam_obj, mesh, demo.demo_camera_mounting(f), workspace=None, arm=demo.demo_arm())
    rep = task.arm_result.feasibility
    assert rep.ok and rep.max_position_error <= 1e-5, rep.message


def _limits(v, a, j, w, alpha, jerk_w):
    return pm.MotionLimits(
        linear_velocity=v,
        linear_acceleration=a,
        linear_jerk=j,
        angular_velocity=w,
        angular_acceleration=alpha,
        angular_jerk=jerk_w,
    )


def _line_task(panda, offset, limits, name):
    H0 = panda.fk(np.array([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.8]))
    task = TaskSequence(H0, limits, workspace=None, rest=0.5, arm=panda)
    task.move_by(np.array([0.0, 0.05, 0.0]), "warm-up")
    task.move_by(np.asarray(offset), name)
    return task


def test_a_task_out_of_reach_is_caught_and_names_its_step(panda):
    lim = _limits(0.3, 1.0, 5.0, 1.0, 2.0, 10.0)
    task = _line_task(panda, [1.2, 0.0, 0.0], lim, "reach too far")
    with pytest.raises(TaskInfeasibleError, match=r"^the arm cannot follow the task: reach too far: "):
        task.build()
    f = task.arm_result.feasibility
    assert not f.ok and f.first_failure.step == "reach too far"
    # stretching out, the arm passes a singularity (joint speeds blow up), then loses the set-point
    kinds = {x.kind: x for x in f.failures}
    assert {"tracking", "singularity", "velocity"} <= set(kinds)
    assert kinds["singularity"].time <= kinds["tracking"].time and f.max_position_error > 0.1
    task.arm = None  # the same set-points without the check
    t0, t1 = task.step_times(task.build())["reach too far"]
    assert t0 <= f.first_failure.time <= t1


def test_a_task_too_fast_for_the_joints_is_caught_and_names_its_step(panda):
    fast = _limits(3.0, 30.0, 300.0, 3.0, 30.0, 300.0)  # 3 m/s, 30 m/s^2 at the tool
    task = _line_task(panda, [0.0, -0.3, 0.0], fast, "swing")
    with pytest.raises(
        TaskInfeasibleError, match=r"the arm cannot follow the task: (warm-up|swing): panda_joint\d needs"
    ):
        task.build()
    kinds = {x.kind for x in task.arm_result.feasibility.failures}
    assert kinds <= {"velocity", "acceleration"} and kinds
    assert task.arm_result.feasibility.max_position_error <= 1e-5  # tracked, but too fast


def test_set_points_and_bad_arguments(panda):
    H0 = panda.fk(panda.q_default)
    seq = pm.MotionSequence([H0, H0 @ _shift(0.0, 0.0, 0.03)], [_limits(0.1, 0.5, 2.0, 1.0, 2.0, 10.0)])
    pts = setpoints.sample(seq, 500.0)
    res = panda.follow(pts, panda.q_default, steps=[("down", 0.0, seq.duration)])
    assert res.ok and len(res.q) == len(pts) and res.feasibility.max_position_error <= 1e-5
    with pytest.raises(ValueError, match="target"):
        panda.follow([H0, H0])
    with pytest.raises(ValueError, match="q0"):
        panda.follow(seq, np.zeros(7))
    with pytest.raises(ValueError, match="steps"):
        panda.follow(seq, steps=["a", "b"])
    with pytest.raises(ValueError, match="position_tolerance"):
        panda.follow(seq, position_tolerance=-1.0)


def test_joint_trajectory_csv(tmp_path, panda):
    H0 = panda.fk(panda.q_default)
    seq = pm.MotionSequence([H0, H0 @ _shift(0.02, 0.0, 0.0)], [_limits(0.1, 0.5, 2.0, 1.0, 2.0, 10.0)])
    res = panda.follow(seq)
    p = res.trajectory.write_csv(tmp_path / "joints.csv")
    header = p.read_text().splitlines()[0].split(",")
    assert header[0] == "t" and header[1] == "q_panda_joint1" and header[-1] == "qdd_panda_joint7"
    table = np.loadtxt(p, delimiter=",", skiprows=1)
    np.testing.assert_allclose(table[:, 1:8], res.q, atol=1e-8)


def _shift(x, y, z):
    T = np.eye(4)
    T[:3, 3] = [x, y, z]
    return T


def test_step_clock_names_motions_and_rests():
    from posemotion.arm.feasibility import StepClock

    clock = StepClock([("approach", 0.0, 1.5), ("lift", 2.5, 3.0)])
    assert [clock.name(t) for t in (0.0, 1.5, 2.0, 2.5, 2.9, 3.5)] == [
        "approach",
        "approach",
        "rest after approach",
        "lift",
        "lift",
        "rest after lift",
    ]
    assert StepClock([]).name(1.0) == "set-points"
