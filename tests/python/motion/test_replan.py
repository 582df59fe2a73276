"""Re-planning from a moving state through the Python API: plan_motion(twist=...,
acceleration=...), Motion.replan, Motion.stop_at, and limits on a tool point. The random
property test (1e5 states) is the C++ suite's ReplanProperty; these check the bindings and
the behaviour a user sees."""

import numpy as np
import pytest

import posemotion as pm
from posemotion.geometry import rodrigues


def limits(point=None, v=0.2):
    return pm.MotionLimits(
        linear_velocity=v,
        linear_acceleration=0.5,
        linear_jerk=2.0,
        angular_velocity=1.0,
        angular_acceleration=2.0,
        angular_jerk=10.0,
        point=point,
    )


def screw_motion(point=None):
    H_B = np.eye(4)
    H_E = np.eye(4)
    H_E[:3, :3] = rodrigues([0.0, 0.0, 1.0], 1.5)
    H_E[:3, 3] = [0.3, 0.2, 0.1]
    return pm.plan_motion(H_B, H_E, limits(point))


def point_kinematics(motion, t, r_tool):
    """Position and velocity of the point r_tool of the moving frame (world)."""
    H, tw, _, _ = motion.sample(t)
    r = H[..., :3, :3] @ r_tool
    return H[..., :3, 3] + r, tw[..., 3:] + np.cross(tw[..., :3], r)


def test_replan_is_continuous_and_ends_at_the_new_goal():
    m = screw_motion()
    t = 0.4 * m.duration
    # A goal further along the same screw (the pose estimate moved along the approach).
    xi = m.twist_log
    H_goal = pm.geometry.se3_exp(1.2 * xi) @ m.start_pose
    n = m.replan(t, H_goal)
    assert not n.starts_at_rest and m.starts_at_rest
    for a, b in zip(m.sample(t)[:3], n.sample(0.0)[:3]):
        assert np.allclose(a, b, atol=1e-12)
    assert np.allclose(n.pose(n.duration), H_goal, atol=1e-9)
    assert np.allclose(n.twist(n.duration), 0.0)
    # The same through plan_motion from the sampled state.
    H, tw, acc, _ = m.sample(t)
    n2 = pm.plan_motion(H, H_goal, m.limits, twist=tw, acceleration=acc)
    assert n2.duration == pytest.approx(n.duration, rel=1e-6)
    assert np.allclose(n2.twist(0.0), tw, atol=1e-12)


def test_replan_to_the_same_goal_keeps_the_arrival_time():
    H_E = np.eye(4)
    H_E[:3, 3] = [0.4, -0.1, 0.2]
    m = pm.plan_motion(np.eye(4), H_E, limits())
    for frac in (0.1, 0.5, 0.9):
        t = frac * m.duration
        assert m.replan(t, H_E).duration == pytest.approx(m.duration - t, rel=1e-9, abs=1e-9)


def test_stop_at_is_the_shortest_stop_and_beats_stop_and_go():
    m = screw_motion()
    t = 0.5 * m.duration
    stop = m.stop_at(t)
    assert np.allclose(stop.twist(stop.duration), 0.0) and np.allclose(stop.acceleration(stop.duration), 0.0)
    assert np.allclose(stop.twist(0.0), m.twist(t), atol=1e-12)
    # Along the path a little past where the motion was at t.
    V, A, J = m.profile_limits
    w = np.linalg.norm(m.twist(t)[:3])
    assert stop.duration <= w / min(A, np.sqrt(J * w)) + min(A, np.sqrt(J * w)) / J + 1e-9
    # Going back to the start: re-planning (reverse on the path) beats stop, then go.
    back = m.replan(t, m.start_pose)
    go = pm.plan_motion(stop.end_pose, m.start_pose, m.limits)
    assert back.duration < stop.duration + go.duration


def test_point_limits_bound_the_tool_tip():
    origin_only = screw_motion()
    # 0.4 m further from the screw axis than the origin (the start pose is the identity, so
    # tool and world axes agree): the tip moves on a wider helix and is faster.
    r = origin_only.screw.r
    tip = -0.4 * r / np.linalg.norm(r)
    with_tip = screw_motion(point=tip)
    assert np.allclose(with_tip.limits.point, tip)
    assert with_tip.duration > origin_only.duration
    t = np.linspace(0.0, with_tip.duration, 2001)
    _, v_tip = point_kinematics(with_tip, t, tip)
    assert np.max(np.linalg.norm(v_tip, axis=1)) <= 0.2 * (1 + 1e-9)
    _, v_tip_free = point_kinematics(origin_only, np.linspace(0.0, origin_only.duration, 2001), tip)
    assert np.max(np.linalg.norm(v_tip_free, axis=1)) > 0.2  # without the point limit the tip is too fast
    assert "point=" in repr(with_tip.limits)


def test_off_path_state_and_bad_input_raise_naming_the_argument():
    H_E = np.eye(4)
    H_E[:3, 3] = [1.0, 0.0, 0.0]
    with pytest.raises(ValueError, match="^twist: the moving state does not move along"):
        pm.plan_motion(np.eye(4), H_E, limits(), twist=[0, 0, 0, 0, 0.1, 0])
    with pytest.raises(ValueError, match="^acceleration:"):
        pm.plan_motion(np.eye(4), H_E, limits(), twist=[0, 0, 0, 0.1, 0, 0], acceleration=[0, 0, 0, 0, 0.1, 0])
    with pytest.raises(ValueError, match="twist"):
        pm.plan_motion(np.eye(4), H_E, limits(), twist=[0.0] * 5)
    with pytest.raises(ValueError, match="twist"):
        pm.plan_motion(np.eye(4), H_E, limits(), twist=[np.nan] * 6)
    with pytest.raises(ValueError, match="point"):
        limits(point=[0.0, np.inf, 0.0])
    with pytest.raises(ValueError, match="point"):
        limits(point=[0.0, 1.0])
    m = pm.plan_motion(np.eye(4), H_E, limits())
    with pytest.raises(ValueError, match="t: time is NaN"):
        m.stop_at(float("nan"))
    with pytest.raises(ValueError, match="H_goal"):
        m.replan(0.5, np.zeros((4, 4)))
    # A goal off the path, from a moving state: refused (stop first, then plan).
    H_off = np.eye(4)
    H_off[:3, 3] = [0.0, 1.0, 0.0]
    with pytest.raises(ValueError, match="twist"):
        m.replan(0.5 * m.duration, H_off)
