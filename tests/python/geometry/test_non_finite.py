"""SE(3) entry points refuse NaN, infinity and non-rigid matrices with a ValueError naming the argument."""

import numpy as np
import pytest

import posemotion as pm

NAN, INF = float("nan"), float("inf")


def _with(shape, value, base=None):
    a = np.zeros(shape) if base is None else np.array(base, dtype=float)
    a.flat[0] = value
    return a


@pytest.mark.parametrize("bad", [NAN, INF, -INF])
@pytest.mark.parametrize(
    "call, name",
    [
        (lambda b: pm.se3_exp(_with(6, b)), "xi"),
        (lambda b: pm.skew(_with(3, b)), "w"),
        (lambda b: pm.vee(_with((3, 3), b)), "S"),
        (lambda b: pm.project_to_so3(_with((3, 3), b, np.eye(3))), "M"),
        (lambda b: pm.rigid_inverse(_with((4, 4), b, np.eye(4))), "H"),
        (lambda b: pm.rodrigues(_with(3, b, [0.0, 0.0, 1.0]), 0.5), "axis"),
        (lambda b: pm.rodrigues([0.0, 0.0, 1.0], b), "angle"),
    ],
)
def test_non_finite_input_names_the_argument(call, name, bad):
    with pytest.raises(ValueError, match=f"^{name}: "):
        call(bad)


def test_rigid_inverse_refuses_a_scaled_rotation_and_inverts_a_rigid_one():
    with pytest.raises(ValueError, match="H: rotation block is not orthonormal"):
        pm.rigid_inverse(np.diag([2.0, 1.0, 1.0, 1.0]))
    H = pm.se3_exp([0.1, -0.2, 0.3, 0.5, 0.0, -1.0])
    np.testing.assert_allclose(pm.rigid_inverse(H) @ H, np.eye(4), atol=1e-12)


def test_finite_input_gives_the_same_results_as_before():
    w = np.array([0.3, -0.1, 0.2])
    np.testing.assert_array_equal(pm.vee(pm.skew(w)), w)
    M = pm.rodrigues([0.0, 0.0, 1.0], 0.4) + 1e-4
    R = pm.project_to_so3(M)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)


@pytest.mark.parametrize("flag", [True, np.True_])
def test_motion_limits_refuse_a_bool(flag):
    kw = dict(
        linear_velocity=0.1,
        linear_acceleration=0.2,
        linear_jerk=1.0,
        angular_velocity=0.3,
        angular_acceleration=0.4,
        angular_jerk=2.0,
    )
    kw["angular_velocity"] = flag
    with pytest.raises(ValueError, match="angular_velocity: expected a numeric array, got dtype bool"):
        pm.MotionLimits(**kw)
