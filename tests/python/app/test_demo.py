"""`posemotion demo`: pose errors, the robot cell, the output files; the real run when perception exists."""

import json
import logging
import struct

import numpy as np
import pytest

import posemotion as pm
from posemotion.app import demo
from posemotion.motion import setpoints
from posemotion.motion.tasks import TaskInfeasibleError, WorkspaceError


@pytest.fixture(scope="module")
def bearing():
    f = pm.datasets.BearingFrame()
    return f, pm.Mesh.load(f.model_path, scale=0.001)


def _spin(angle, axis=(0.0, 1.0, 0.0)):
    return pm.se3_exp(np.r_[np.asarray(axis) * angle, 0.0, 0.0, 0.0])


def _along_ray(T, d):
    T = T.copy()
    T[:3, 3] += d * T[:3, 3] / np.linalg.norm(T[:3, 3])
    return T


def test_ground_truth_scores_zero_and_its_depth_is_off_by_tens_of_mm(bearing):
    f, mesh = bearing
    e = demo.pose_errors(f.T_cam_obj, f.T_cam_obj, mesh, f.K, f.depth)
    assert e.rotation_deg == 0 and e.axis_rotation_deg < 1e-6 and e.reprojection_px == 0
    # The ArUco ground truth lies in front of the measured surface (issue 8: about 37 mm).
    assert 30 < e.depth_residual_mm == e.depth_residual_gt_mm < 50
    assert e.depth_pixels > 2000
    assert not e.passes()


def test_spin_about_the_axis_of_revolution_is_not_a_rotation_error(bearing):
    f, mesh = bearing
    e = demo.pose_errors(f.T_cam_obj @ _spin(np.radians(40)), f.T_cam_obj, mesh, f.K, f.depth)
    assert e.rotation_deg == pytest.approx(40, abs=1e-9)
    assert e.axis_rotation_deg < 1e-6
    # each point moves, but the spun model covers the same pixels
    assert e.reprojection_plain_px > 10 and e.reprojection_px < 0.1
    tilt = demo.pose_errors(f.T_cam_obj @ _spin(np.radians(2), (1.0, 0.0, 0.0)), f.T_cam_obj, mesh, f.K, f.depth)
    assert tilt.axis_rotation_deg == pytest.approx(2.0, abs=1e-9)
    assert 0 < tilt.reprojection_px < 5


def test_depth_residual_falls_when_the_pose_moves_onto_the_measured_surface(bearing):
    f, mesh = bearing
    res = [demo.depth_residual_mm(mesh, _along_ray(f.T_cam_obj, d), f.K, f.depth)[0] for d in (0.0, 0.02, 0.04)]
    assert res[0] > res[1] > res[2]
    # moving along the ray keeps the silhouette roughly in place but not exactly: pixels move
    shifted = demo.pose_errors(_along_ray(f.T_cam_obj, 0.01), f.T_cam_obj, mesh, f.K, f.depth)
    assert 0.2 < shifted.reprojection_px < 5 and shifted.translation_mm == pytest.approx(10.0)


def test_pose_errors_reject_bad_input(bearing):
    f, mesh = bearing
    with pytest.raises(ValueError, match="depth_mm"):
        demo.pose_errors(f.T_cam_obj, f.T_cam_obj, mesh, f.K, f.depth.astype(np.float32))
    with pytest.raises(ValueError, match="K"):
        demo.pose_errors(f.T_cam_obj, f.T_cam_obj, mesh, np.eye(2), f.depth)
    bad = f.T_cam_obj.copy()
    bad[0, 0] = 3.0
    with pytest.raises(ValueError, match="T_est"):
        demo.pose_errors(bad, f.T_cam_obj, mesh, f.K, f.depth)


def test_camera_mounting_puts_the_part_upright_in_reach_and_the_camera_behind(bearing):
    f, _ = bearing
    T_base_cam = demo.demo_camera_mounting(f)
    T_base_obj = T_base_cam @ f.T_cam_obj
    np.testing.assert_allclose(T_base_obj[:3, 1], [0, 0, 1], atol=1e-9)  # model y axis up
    np.testing.assert_allclose(T_base_obj[:3, 3], demo.DEMO_OBJECT_POSITION, atol=1e-9)
    assert np.linalg.norm(T_base_obj[:3, 3]) < 0.65
    cam = T_base_cam[:3, 3]
    assert cam[0] < 0 and abs(cam[1]) < 1e-9  # behind the shoulder, in the arm's plane
    assert np.linalg.norm(cam - T_base_obj[:3, 3]) == pytest.approx(0.613, abs=0.002)
    assert T_base_cam[2, 2] < -0.5  # optical axis looking down


def test_grasp_is_top_down_and_needs_the_least_wrist_rotation(bearing):
    f, mesh = bearing
    T_base_obj = demo.demo_camera_mounting(f) @ f.T_cam_obj
    T_obj_tool = demo.bearing_grasp(mesh, T_base_obj, demo.DEMO_START_POSE)
    H = T_base_obj @ T_obj_tool
    np.testing.assert_allclose(T_obj_tool[:3, 2], [0, -1, 0], atol=1e-12)  # tool z into the part
    np.testing.assert_allclose(H[:3, 2], [0, 0, -1], atol=1e-9)
    R = H[:3, :3].T @ demo.DEMO_START_POSE[:3, :3]
    assert np.degrees(np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))) <= 2.5 + 1e-9  # grid of 5 degrees


def test_task_out_of_reach_is_rejected(bearing):
    f, mesh = bearing
    far = _along_ray(f.T_cam_obj, 0.4)
    with pytest.raises(WorkspaceError, match="outside the workspace"):
        demo.plan_demo_task(far, mesh, demo.demo_camera_mounting(f)).build()


def _png_size(path):
    head = path.read_bytes()[:24]
    assert head[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", head[16:24])


def test_demo_with_a_given_pose_writes_setpoints_pose_and_figures(tmp_path, bearing, capsys, caplog):
    f, _ = bearing
    T = _along_ray(f.T_cam_obj @ _spin(0.3), 0.037)  # a pose on the measured surface
    with caplog.at_level(logging.INFO, logger="posemotion"):
        r = demo.run_demo(tmp_path, T_cam_obj=T)
    assert capsys.readouterr().out == ""  # the library logs, it does not print
    logged = "\n".join(rec.getMessage() for rec in caplog.records if rec.name == "posemotion.app.demo")
    assert "symmetry-aware" in logged and "median depth residual" in logged and "wrote" in logged
    assert set(p.name for p in tmp_path.iterdir()) == {
        "setpoints.csv",
        "pose.json",
        "detection.png",
        "setpoint_profiles.png",
        "joints.csv",  # the Panda's joint trajectory, its report and figure (the [arm] extra)
        "joints.json",
        "joint_profiles.png",
    }
    assert _png_size(tmp_path / "detection.png") == (640, 480)
    w, h = _png_size(tmp_path / "setpoint_profiles.png")
    assert w > 600 and h > 500
    info = json.loads((tmp_path / "pose.json").read_text())
    np.testing.assert_allclose(info["T_cam_obj"], T, atol=1e-12)
    np.testing.assert_allclose(info["T_cam_obj_ground_truth"], f.T_cam_obj)
    np.testing.assert_allclose(np.array(info["T_base_cam"]) @ T, info["T_base_obj"], atol=1e-12)
    assert info["errors"]["axis_rotation_deg"] < 1e-6 and info["errors"]["translation_mm"] == pytest.approx(37)
    assert [s["name"] for s in info["steps"]] == ["approach", "linear approach", "lift", "move", "set down", "retreat"]
    assert [e["name"] for e in info["events"]] == ["close gripper", "open gripper"]

    t, H, twist = setpoints.read_csv(tmp_path / "setpoints.csv")
    np.testing.assert_allclose(np.diff(t)[:-1], 1e-3, atol=1e-9)  # 1 kHz, then the final pose
    assert 0 < t[-1] - t[-2] <= 1e-3 + 1e-9
    assert len(t) == info["setpoints"]["samples"]
    np.testing.assert_allclose(H[0], demo.DEMO_START_POSE, atol=1e-9)
    # the tool closes on the part at the grasp pose: T_base_obj @ T_obj_tool at the close event
    close = info["events"][0]["time"]
    i = int(np.argmin(np.abs(t - close)))
    T_base_obj = np.array(info["T_base_obj"])
    grasp = demo.bearing_grasp(pm.Mesh.load(f.model_path, scale=0.001), T_base_obj, demo.DEMO_START_POSE)
    np.testing.assert_allclose(H[i], T_base_obj @ grasp, atol=1e-6)
    # every written set-point respects the limits of its step (norm limits here)
    for s in info["steps"]:
        sel = (t >= s["start"]) & (t <= s["end"])
        assert np.linalg.norm(twist[sel, 3:], axis=1).max() <= s["limits"]["linear_velocity"] * (1 + 1e-6)
        assert np.linalg.norm(twist[sel, :3], axis=1).max() <= s["limits"]["angular_velocity"] * (1 + 1e-6)
    assert (
        r.errors.depth_residual_mm < r.errors.depth_residual_gt_mm - 20
        and r.files["setpoints"] == tmp_path / "setpoints.csv"
    )
    # the Panda follows every set-point: one joint row per set-point, the tool on the set-point
    joints = np.loadtxt(tmp_path / "joints.csv", delimiter=",", skiprows=1)
    header = (tmp_path / "joints.csv").read_text().splitlines()[0].split(",")
    assert header[:2] == ["t", "q_panda_joint1"] and len(header) == 1 + 3 * 7
    np.testing.assert_allclose(joints[:, 0], t, atol=1e-9)
    panda = demo.demo_arm()
    for k in range(0, len(t), 997):
        np.testing.assert_allclose(panda.fk(joints[k, 1:8]), H[k], atol=1e-6)  # %.9g of the angles
    report = json.loads((tmp_path / "joints.json").read_text())
    assert report["feasibility"]["ok"] and report["feasibility"]["max_position_error_m"] <= 1e-5
    np.testing.assert_allclose(report["H_world_base"], pm.arm.hanging_at_shoulder())
    assert "panda_joint4" in logged and "result: ok" in logged
    w, h = _png_size(tmp_path / "joint_profiles.png")
    assert w > 600 and h > 600 and r.arm_result.ok


def test_demo_task_the_panda_cannot_follow_names_the_step(bearing):
    f, mesh = bearing
    slow_panda = demo.demo_arm().with_limits(velocity=0.05)  # rad/s: the approach is too fast for it
    with pytest.raises(TaskInfeasibleError, match=r"^the arm cannot follow the task: approach: panda_joint\d needs"):
        demo.plan_demo_task(f.T_cam_obj, mesh, demo.demo_camera_mounting(f), workspace=None, arm=slow_panda)


def test_demo_on_the_bearing_frame_meets_the_acceptance_figures(tmp_path, capsys):
    r = demo.run_demo(tmp_path / "out", figures=False)
    e = r.errors
    assert e.axis_rotation_deg <= 3.0, e
    assert e.reprojection_px <= 3.0, e
    assert e.depth_residual_mm <= 3.0, e
    assert (tmp_path / "out" / "setpoints.csv").is_file() and (tmp_path / "out" / "pose.json").is_file()
