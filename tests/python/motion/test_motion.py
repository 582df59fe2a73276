"""Motion set-points through the Python API (issue 3): the report's validation example
(section 4.4.1), the API's shapes and conventions, sequences (appendix A) and errors."""

import numpy as np
import pytest

import posemotion as pm
from posemotion.motion.tasks import BOTTLE_POSES as P


def limits(v=0.2, w=1.0, a=0.5, j=2.0, aw=2.0, jw=10.0):
    return pm.MotionLimits(
        linear_velocity=v,
        linear_acceleration=a,
        linear_jerk=j,
        angular_velocity=w,
        angular_acceleration=aw,
        angular_jerk=jw,
    )


def dense(m, n=20001):
    return np.linspace(0.0, m.duration, n)


def assert_starts_and_ends_at(m, H_a, H_b):
    np.testing.assert_allclose(m.pose(0.0), pm.validate_pose(H_a), atol=1e-15)
    np.testing.assert_allclose(m.pose(m.duration), pm.validate_pose(H_b), atol=1e-12)


# --- the report's validation example ------------------------------------------------


def test_motion1_screw_pitch0_r065_peaks_at_03077():
    m = pm.plan_motion(P["H0"], P["H1"], limits(v=0.2, w=1.0))
    assert m.kind == "screw"
    assert m.screw.pitch == pytest.approx(0.0, abs=5e-4)
    assert np.linalg.norm(m.screw.r) == pytest.approx(0.65, abs=5e-4)
    w = np.linalg.norm(m.twist(dense(m))[:, :3], axis=1)
    v = np.linalg.norm(m.twist(dense(m))[:, 3:], axis=1)
    assert w.max() == pytest.approx(0.3077, abs=5e-5)  # eq. 4.88
    assert w.max() == pytest.approx(0.2 / np.linalg.norm(m.screw.r), rel=1e-9)
    assert v.max() <= 0.2 * (1 + 1e-12)
    assert_starts_and_ends_at(m, P["H0"], P["H1"])
    # The rotation is about y (report figure 4.13: axis (0, -1, 0)).
    np.testing.assert_allclose(m.screw.axis, [0, -1, 0], atol=1e-12)


def test_motion2_screw_negative_pitch_peaks_at_05():
    m = pm.plan_motion(P["H1"], P["H2"], limits(v=2.0, w=0.5, a=5.0, j=20.0))
    assert m.kind == "screw"
    assert m.screw.pitch == pytest.approx(-0.1018, abs=5e-5)  # signed (eq. 4.23)
    assert np.linalg.norm(m.screw.r) == pytest.approx(0.371, abs=5e-4)
    tw = m.twist(dense(m))
    assert np.linalg.norm(tw[:, :3], axis=1).max() == pytest.approx(0.5, rel=1e-12)
    assert np.linalg.norm(tw[:, 3:], axis=1).max() < 2.0
    # The angle is "a little over pi/2" (report, figure 4.17).
    assert np.pi / 2 < m.screw.angle < 2 * np.pi / 3
    assert_starts_and_ends_at(m, P["H1"], P["H2"])


def test_motion3_linear():
    m = pm.plan_motion(P["H2"], P["H3"], limits(v=0.1))
    assert m.kind == "linear"
    assert m.length == pytest.approx(0.06, abs=1e-15)
    assert_starts_and_ends_at(m, P["H2"], P["H3"])


def test_motion4_per_axis_velocity_z_at_limit():
    m = pm.plan_motion(P["H3"], P["H4"], limits(v=(0.03, 0.06, 0.02)))
    assert m.kind == "linear"
    v = m.twist(dense(m))[:, 3:]
    assert np.linalg.norm(v, axis=1).max() == pytest.approx(0.0447, abs=5e-5)
    assert np.abs(v[:, 2]).max() == pytest.approx(0.02, rel=1e-12)
    assert np.abs(v[:, 1]).max() < 0.06
    assert_starts_and_ends_at(m, P["H3"], P["H4"])


def test_motion5_pure_rotation_per_axis_peaks_at_03():
    m = pm.plan_motion(P["H4"], P["H5"], limits(w=(0.2, 0.3, 0.4)))
    assert m.kind == "rotation"
    tw = m.twist(dense(m))
    assert np.linalg.norm(tw[:, :3], axis=1).max() == pytest.approx(0.3, rel=1e-12)
    assert np.abs(tw[:, 3:]).max() == 0.0
    np.testing.assert_allclose(m.pose(dense(m, 101))[:, :3, 3], np.tile(P["H4"][:3, 3], (101, 1)), atol=1e-15)
    assert_starts_and_ends_at(m, P["H4"], P["H5"])


def test_report_screw_construction_matches_log_and_path_is_the_exponential():
    for a, b in (("H0", "H1"), ("H1", "H2")):
        m = pm.plan_motion(P[a], P[b], limits())
        s = m.screw
        # eq. 4.19-4.30 evaluated here independently from the C++ (which uses se3_log).
        H_a, H_b = pm.validate_pose(P[a]), pm.validate_pose(P[b])
        d = H_b[:3, 3] - H_a[:3, 3]
        d_r = d - (d @ s.axis) * s.axis
        d_c_hat = np.cross(s.axis, d_r) / np.linalg.norm(np.cross(s.axis, d_r))
        r = np.linalg.norm(d_r) / 2 / np.tan(s.angle / 2) * d_c_hat + d_r / 2
        np.testing.assert_allclose(s.r, r, atol=1e-12)
        assert s.pitch == pytest.approx((d @ s.axis) / s.angle, abs=1e-12)
        np.testing.assert_allclose(s.r90, np.cross(s.axis, s.r), atol=1e-15)
        # H(t) = exp(s(t) log(H_b H_a^-1)) H_a, s = profile position / angle.
        t = dense(m, 11)
        s_t = m.profile.position(t) / s.angle
        ref = np.array([pm.se3_exp(si * m.twist_log) @ H_a for si in s_t])
        np.testing.assert_allclose(m.pose(t), ref, atol=1e-14)
        # r(phi) (eq. 4.32) is the vector from the set-point to the axis all along.
        for ti, si in zip(t, s_t):
            p = m.pose(ti)[:3, 3]
            to_axis = s.axis_point - p
            to_axis -= (to_axis @ s.axis) * s.axis
            np.testing.assert_allclose(s.r_at(si * s.angle), to_axis, atol=1e-12)


# --- API shapes and conventions ------------------------------------------------------


def test_shapes_scalar_and_vector():
    m = pm.plan_motion(P["H0"], P["H1"], limits())
    assert m.pose(0.3).shape == (4, 4)
    assert m.twist(0.3).shape == (6,)
    t = np.linspace(0, m.duration, 7)
    for f, shape in ((m.pose, (7, 4, 4)), (m.twist, (7, 6)), (m.acceleration, (7, 6)), (m.jerk, (7, 6))):
        out = f(t)
        assert out.shape == shape
        np.testing.assert_array_equal(out[3], f(float(t[3])))
    H, tw, acc, jerk = m.sample(t)
    np.testing.assert_array_equal(H, m.pose(t))
    np.testing.assert_array_equal(tw, m.twist(t))
    np.testing.assert_array_equal(acc, m.acceleration(t))
    np.testing.assert_array_equal(jerk, m.jerk(t))
    assert m.sample(0.3)[0].shape == (4, 4)
    p = pm.SoftMotionProfile(1.0, 1.0, 0.5, 2.0)
    assert isinstance(p.position(0.2), float)
    assert p.velocity(np.array([0.1, 0.2])).shape == (2,)
    assert p.duration == pytest.approx(4 * p.t_j + 2 * p.t_a + p.t_v)


def test_twist_is_velocity_of_the_set_point_origin_in_world_frame():
    # Pure rotation about an axis through the tool: the origin stays put, so the linear
    # part is zero (a spatial twist would report -w x p instead).
    m = pm.plan_motion(P["H4"], P["H5"], limits())
    tw = m.twist(m.duration / 2)
    assert np.linalg.norm(tw[3:]) == 0.0
    assert np.linalg.norm(tw[:3]) > 0.1
    # Screw: v = r(t) x w + lambda w (eq. 4.33).
    m = pm.plan_motion(P["H1"], P["H2"], limits())
    t = m.duration * 0.37
    phi = m.profile.position(t)
    w = m.twist(t)[:3]
    np.testing.assert_allclose(m.twist(t)[3:], np.cross(m.screw.r_at(phi), w) + m.screw.pitch * w, atol=1e-15)


def test_times_outside_are_clamped_and_nan_raises():
    m = pm.plan_motion(P["H0"], P["H1"], limits())
    np.testing.assert_array_equal(m.pose(-5.0), m.pose(0.0))
    np.testing.assert_array_equal(m.pose(m.duration + 5), m.pose(m.duration))
    assert not m.twist(m.duration + 1).any() and not m.jerk(-1.0).any()
    with pytest.raises(ValueError, match="NaN"):
        m.pose(np.nan)
    with pytest.raises(ValueError, match="NaN"):
        m.twist(np.array([0.0, np.nan]))
    with pytest.raises(ValueError, match="1-D"):
        m.pose(np.zeros((2, 2)))


def test_no_motion():
    H = pm.validate_pose(P["H1"])
    H2 = H.copy()
    H2[0, 3] += 1e-13
    m = pm.plan_motion(H, H2, limits())
    assert m.kind == "none" and m.duration == 0.0
    np.testing.assert_array_equal(m.pose(3.0), H)
    assert not m.twist(np.linspace(0, 1, 3)).any()


def test_limits_accessors():
    lim = limits(v=(0.1, 0.2, 0.3))
    np.testing.assert_array_equal(lim.linear_velocity, [0.1, 0.2, 0.3])
    assert lim.angular_velocity == 1.0


# --- errors -------------------------------------------------------------------------------


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf, (1.0, 0.0, 1.0), (1.0, np.nan, 1.0)])
def test_bad_limit_values(bad):
    with pytest.raises(ValueError, match="linear_jerk"):
        limits(j=bad)


@pytest.mark.parametrize("bad", [(1.0, 2.0), np.ones((3, 1)), "fast"])
def test_bad_limit_shapes(bad):
    with pytest.raises(ValueError, match="angular_acceleration"):
        limits(aw=bad)


def test_bad_poses():
    H = np.eye(4)
    with pytest.raises(ValueError, match="H_start.*4x4"):
        pm.plan_motion(np.eye(3), H, limits())
    bad = np.eye(4)
    bad[:3, :3] *= 1.01
    with pytest.raises(ValueError, match="H_end.*orthonormal"):
        pm.plan_motion(H, bad, limits())
    bad = np.eye(4)
    bad[3] = [0, 0, 1, 1]
    with pytest.raises(ValueError, match="H_end.*last row"):
        pm.plan_motion(H, bad, limits())
    bad = np.eye(4)
    bad[0, 3] = np.nan
    with pytest.raises(ValueError, match="H_start.*NaN"):
        pm.plan_motion(bad, H, limits())
    with pytest.raises(ValueError):
        pm.SoftMotionProfile(1.0, -1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="distance"):
        pm.SoftMotionProfile(-1.0, 1.0, 1.0, 1.0)


# --- sequences (appendix A) ----------------------------------------------------------


def test_sequence_start_times_rests_and_continuity():
    poses = [P[f"H{i}"] for i in range(6)]
    per_path = [
        limits(v=0.2, w=1.0),
        limits(v=2.0, w=0.5, a=5.0, j=20.0),
        limits(v=0.1),
        limits(v=(0.03, 0.06, 0.02)),
        limits(w=(0.2, 0.3, 0.4)),
    ]
    seq = pm.MotionSequence(poses, per_path, rest=2.0, start_time=1.0)
    assert [m.kind for m in seq.motions] == ["screw", "screw", "linear", "linear", "rotation"]
    ts = seq.start_times
    assert ts[0] == 1.0
    for n in range(1, 5):  # eq. 5.6
        assert ts[n] == pytest.approx(ts[n - 1] + seq.motions[n - 1].duration + 2.0, rel=1e-15)
    assert seq.duration == pytest.approx(ts[-1] + seq.motions[-1].duration - 1.0)
    # Constant during the rests, at the validated poses.
    for n in range(1, 5):
        t_rest = np.linspace(ts[n] - 2.0, ts[n], 9)
        H = seq.pose(t_rest)
        np.testing.assert_allclose(H, np.broadcast_to(pm.validate_pose(poses[n]), H.shape), atol=1e-12)
        assert not seq.twist(t_rest[1:-1]).any()
    # Continuous: no jump anywhere on a dense grid (steps bounded by the limits).
    t = np.linspace(seq.start_time, seq.end_time, 200001)
    H = seq.pose(t)
    step = np.linalg.norm(np.diff(H[:, :3, 3], axis=0), axis=1).max()
    assert step < 2.0 * (t[1] - t[0]) * 1.01
    np.testing.assert_allclose(seq.pose(seq.end_time + 10), pm.validate_pose(poses[-1]), atol=1e-12)
    np.testing.assert_allclose(seq.pose(0.0), poses[0], atol=1e-15)


def test_sequence_errors():
    with pytest.raises(ValueError, match="poses"):
        pm.MotionSequence([P["H0"]], limits())
    with pytest.raises(ValueError, match="limits"):
        pm.MotionSequence([P["H0"], P["H1"], P["H2"]], [limits()] * 3)
    with pytest.raises(ValueError, match="rest"):
        pm.MotionSequence([P["H0"], P["H1"], P["H2"]], limits(), rest=-1.0)
    bad = np.eye(4)
    bad[0, 0] = 2
    with pytest.raises(ValueError, match=r"motion 1 .*H_end"):
        pm.MotionSequence([P["H0"], P["H1"], bad], limits())


def test_screw_duration_is_certified_near_optimal():
    # Motion 1 with the report's velocity limits: the centripetal acceleration (0.06 m/s^2
    # at 0.3077 rad/s) costs little; no profile within the limits is faster than the bound.
    m = pm.plan_motion(P["H0"], P["H1"], limits())
    assert m.duration_lower_bound <= m.duration <= 1.01 * m.duration_lower_bound
    lin = pm.plan_motion(P["H3"], P["H4"], limits())
    assert lin.duration_lower_bound == lin.duration  # linear motions are exactly time-optimal
