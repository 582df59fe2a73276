"""`posemotion.arm.Arm`: loading through Pinocchio, frames, Jacobian, limits, self-collision."""

import subprocess
import sys

import numpy as np
import pytest

import posemotion as pm
from posemotion import arm as pm_arm


def _rotation(axis, angle, p=(0.0, 0.0, 0.0)):
    H = pm.se3_exp(np.r_[np.asarray(axis, float) / np.linalg.norm(axis) * angle, 0.0, 0.0, 0.0])
    H[:3, 3] = p
    return H


def test_panda_has_seven_joints_with_the_urdf_limits_and_franka_accelerations(panda):
    assert panda.dof == 7 and panda.joint_names == [f"panda_joint{i}" for i in range(1, 8)]
    np.testing.assert_allclose(panda.limits.lower[[1, 3, 5]], [-1.7628, -3.0718, -0.0175])
    np.testing.assert_allclose(panda.limits.upper[[1, 3, 5]], [1.7628, -0.0698, 3.7525])
    np.testing.assert_allclose(panda.limits.velocity, [2.175] * 4 + [2.61] * 3)
    np.testing.assert_allclose(panda.limits.acceleration, [15, 7.5, 10, 12.5, 15, 20, 20])
    # the SRDF's default posture, and a tool 10.34 cm beyond the flange along its z axis
    np.testing.assert_allclose(panda.q_default, [0, -0.785398, 0, -2.35619, 0, 1.5707, 0.785398])
    assert not panda.collisions(panda.q_default)


def test_srdf_removes_the_pairs_that_never_collide():
    files = pm_arm.robot_files("panda")
    with_srdf = pm_arm.Arm.from_urdf(files.urdf, "panda_hand_tcp", files.srdf, package_dirs=[files.package_dir])
    without = pm_arm.Arm.from_urdf(files.urdf, "panda_hand_tcp", package_dirs=[files.package_dir])
    assert 0 < len(with_srdf.geometry.collisionPairs) < len(without.geometry.collisionPairs)
    # adjacent links touch at every posture: without the SRDF they are reported
    assert without.collisions(without.q_default) and not with_srdf.collisions(with_srdf.q_default)


def test_jacobian_matches_finite_differences_of_the_placed_tool(panda):
    H_world_base = _rotation([0.3, -1.0, 0.4], 2.1, (0.2, -0.1, 0.5))
    T_frame_tool = _rotation([1.0, 1.0, 0.0], 0.7, (0.01, 0.02, 0.05))
    arm = panda.placed(H_world_base).with_tool(T_frame_tool)
    q = np.array([0.3, -0.4, 0.5, -1.9, 0.4, 1.8, -0.6])
    np.testing.assert_allclose(arm.fk(q), H_world_base @ panda.fk(q) @ T_frame_tool, atol=1e-12)
    J, h = arm.jacobian(q), 1e-6
    for i in range(7):
        dq = np.zeros(7)
        dq[i] = h
        A, B = arm.fk(q + dq), arm.fk(q - dq)
        v = (A[:3, 3] - B[:3, 3]) / (2 * h)  # velocity of the tool origin, world frame
        w = pm.vee((A[:3, :3] - B[:3, :3]) / (2 * h) @ arm.fk(q)[:3, :3].T)  # world angular velocity
        np.testing.assert_allclose(J[:, i], np.r_[w, v], atol=1e-7)
    assert arm.manipulability(q) == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)))


def test_limits_can_be_overridden_and_bad_values_are_refused(panda):
    slow = panda.with_limits(velocity=1.0, acceleration=[5.0] * 7, lower=np.full(7, -1.0))
    np.testing.assert_allclose(slow.limits.velocity, 1.0)
    np.testing.assert_allclose(slow.limits.lower, -1.0)
    np.testing.assert_allclose(slow.limits.upper, panda.limits.upper)  # unchanged
    assert np.all(slow.q_default >= -1.0)
    np.testing.assert_allclose(panda.limits.velocity[0], 2.175)  # the original arm keeps its limits
    with pytest.raises(ValueError, match="velocity"):
        panda.with_limits(velocity=[1.0, 2.0])
    with pytest.raises(ValueError, match="acceleration"):
        panda.with_limits(acceleration=0.0)
    with pytest.raises(ValueError, match="lower, upper"):
        panda.with_limits(lower=3.0)


def test_self_collision_is_found_by_the_collision_model(panda):
    rng = np.random.default_rng(3)
    hits = [q for q in panda.random_q(rng, 200) if panda.in_collision(q)]
    assert hits, "some random postures of the Panda fold it into itself"
    pairs = panda.collisions(hits[0])
    assert pairs and all(isinstance(a, str) and isinstance(b, str) for a, b in pairs)


def test_other_arms_of_example_robot_data_load(panda):
    kinova, ur5 = pm_arm.load("kinova"), pm_arm.load("ur5")
    assert kinova.dof == 6 and ur5.dof == 6
    # the Kinova's continuous joints are read as revolute ones of one turn each way
    np.testing.assert_allclose(kinova.limits.upper[0], 2 * np.pi)
    assert np.isinf(ur5.limits.acceleration).all()  # unknown: reported, not checked
    q = ur5.random_q(np.random.default_rng(0))
    r = ur5.ik(ur5.fk(q))
    assert r.success and r.position_error <= 1e-6


def test_bad_arguments_raise_value_errors_naming_them(panda, tmp_path):
    with pytest.raises(ValueError, match="path"):
        pm_arm.Arm.from_urdf(tmp_path / "none.urdf", "tool")
    files = pm_arm.robot_files("panda")
    with pytest.raises(ValueError, match="tool_frame"):
        pm_arm.Arm.from_urdf(files.urdf, "no_such_frame", files.srdf, package_dirs=[files.package_dir])
    with pytest.raises(ValueError, match="name"):
        pm_arm.load("no_such_robot")
    with pytest.raises(ValueError, match="q"):
        panda.fk([0.0] * 6)
    with pytest.raises(ValueError, match="H_world_base"):
        panda.placed(np.ones((4, 4)))


def test_without_pinocchio_the_import_error_says_what_to_install():
    code = (
        "import sys; sys.modules['pinocchio'] = None\n"
        "import posemotion as pm\n"
        "try:\n    pm.arm\nexcept ImportError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert "pip install 'posemotion[arm]'" in out and "pin" in out
