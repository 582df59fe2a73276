"""Registration on a short rendered orbit of the LINEMOD cat standing on a board."""

import numpy as np
import pytest

from conftest import K_LINEMOD
from posemotion.calibration import (
    RegisteredPoseEstimator,
    ViewCoverage,
    align_mesh,
    detect_board,
    object_mask,
    register_frames,
    virtual_origin,
)
from posemotion.calibration.synthetic import BoardScene, orbit_poses
from posemotion.geometry import rigid_inverse, rotation_angle_deg


@pytest.fixture(scope="module")
def scene(aruco, cat_mesh, scene_board):
    return BoardScene(cat_mesh, scene_board, K_LINEMOD, seed=3)


@pytest.fixture(scope="module")
def registered(scene, scene_board):
    seq = scene.frames(orbit_poses(30, distance=0.6, elevation_deg=(40.0, 50.0), turns=0.5, seed=3))
    reg = register_frames(seq, scene_board, K_LINEMOD, t_low=60.0, t_high=90.0, progress=False)
    return reg, seq


def test_every_frame_gets_the_true_pose(registered):
    reg, seq = registered
    assert len(reg.frames) == 30
    for f, truth in zip(reg.frames, seq.truth):
        assert f.T_cam_obj is not None, f.reason
        assert rotation_angle_deg(f.T_cam_obj[:3, :3], truth.T_cam_vo[:3, :3]) < 0.5
        assert np.linalg.norm(f.T_cam_obj[:3, 3] - truth.T_cam_vo[:3, 3]) < 0.004
        assert f.depth_scale == pytest.approx(1.0, abs=0.01)


def test_online_learning_adds_sets_between_the_thresholds(registered):
    reg, _ = registered
    assert reg.frames[0].added and "class empty" in reg.frames[0].reason
    added = [f for f in reg.frames[1:] if f.added]
    assert 2 <= len(added) + 1 == reg.sets_added == reg.detector.num_templates("object") < 30
    assert all(60.0 <= f.similarity < 90.0 for f in added)
    assert all(not (60.0 <= f.similarity < 90.0) for f in reg.frames[1:] if not f.added)
    info = reg.detector.template_info(reg.frames[0].template_id)
    assert np.allclose(info["T_cam_obj"], reg.frames[0].T_cam_obj)


def test_coverage_and_prediction(registered):
    reg, _ = registered
    s = reg.summary()
    assert s["sets_added"] == reg.sets_added and s["skipped"] == 0 and s["without_board"] == 0
    # A band of elevations 40-50 deg covered by caps of 10 deg: well under the hemisphere.
    assert 0.3 < s["covered_solid_angle_sr"] < 2.0
    assert 0.0 < s["predicted_error_deg"] < 45.0
    assert reg.coverage.predicted_error_deg(4 * reg.sets_added) < s["predicted_error_deg"]


def test_higher_t_high_never_adds_fewer(scene, scene_board, registered):
    reg, _ = registered
    poses = orbit_poses(30, distance=0.6, elevation_deg=(40.0, 50.0), turns=0.5, seed=3)
    only_first = register_frames(scene.frames(poses[:8]), scene_board, K_LINEMOD, t_low=0.0, t_high=0.0)
    assert only_first.sets_added == 1  # every later view is "known" at t_high = 0


def test_mask_from_depth_matches_the_object(scene, scene_board):
    f = scene.frame(orbit_poses(1, elevation_deg=(45.0, 45.0), seed=5)[0])
    det = detect_board(f.color, scene_board, K_LINEMOD, depth=f.depth)
    mask = object_mask(f.depth, K_LINEMOD, det, scene_board) > 0
    iou = (mask & f.mask).sum() / (mask | f.mask).sum()
    assert iou > 0.7
    assert not (mask & ~f.mask).sum() > 0.05 * mask.sum()  # hardly any board pixel


def test_mask_keeps_the_part_on_the_platform_centre(scene, scene_board):
    from posemotion.geometry import project

    T_cam_vo = orbit_poses(1, elevation_deg=(60.0, 60.0), seed=5)[0]
    T_cam_board = scene.T_cam_board(T_cam_vo)
    color, z = scene._plane(T_cam_board)  # the board alone, no object
    depth = np.round(z * 1000.0).astype(np.uint16)
    det = detect_board(color, scene_board, K_LINEMOD, depth=depth)
    centre, side = project(np.array([[0.0, 0, 0], [0.065, 0, 0]]), T_cam_board, K_LINEMOD).round().astype(int)
    depth[centre[1] - 8 : centre[1] + 8, centre[0] - 8 : centre[0] + 8] -= 30  # a small part at the centre
    depth[side[1] - 10 : side[1] + 10, side[0] - 10 : side[0] + 10] -= 30  # a larger one 65 mm beside it
    mask = object_mask(depth, K_LINEMOD, det, scene_board) > 0
    assert mask[centre[1], centre[0]] and not mask[side[1], side[0]]
    assert 100 < mask.sum() < 16 * 16


def test_pose_from_registered_sets(registered, scene):
    reg, seq = registered
    est = RegisteredPoseEstimator(reg.detector)
    T_true = seq.truth[0].T_cam_vo
    f = scene.frame(T_true)  # the view of the first set, with new noise
    h = est.estimate(f.color, f.depth, K_LINEMOD, threshold=70.0)[0]
    assert rotation_angle_deg(h.T_cam_obj[:3, :3], T_true[:3, :3]) < 5.0
    assert np.linalg.norm(h.T_cam_obj[:3, 3] - T_true[:3, 3]) < 0.015  # eq. 3.26
    assert h.similarity >= 70.0


def test_mesh_placement_masks_and_alignment(scene, scene_board, cat_mesh):
    T_board_model = virtual_origin() @ scene.T_vo_model
    poses = orbit_poses(3, elevation_deg=(45.0, 45.0), turns=0.2, seed=4)
    reg = register_frames(scene.frames(poses), scene_board, K_LINEMOD, T_board_obj=T_board_model, mesh=cat_mesh)
    assert reg.frames[0].added and np.allclose(reg.T_board_obj, T_board_model)
    # With the mesh the pose goes through PoseEstimator: checks and ICP refinement.
    f0 = scene.frame(poses[0])
    h = RegisteredPoseEstimator(reg.detector, cat_mesh).estimate(f0.color, f0.depth, K_LINEMOD, threshold=70.0)[0]
    assert h.refined and rotation_angle_deg(h.T_cam_obj[:3, :3], f0.T_cam_model[:3, :3]) < 3.0
    assert np.linalg.norm(h.T_cam_obj[:3, 3] - f0.T_cam_model[:3, 3]) < 0.005
    f = scene.frame(poses[0])
    det = detect_board(f.color, scene_board, K_LINEMOD, depth=f.depth)
    T = align_mesh(cat_mesh, det.T_cam_board, f.depth, object_mask(f.depth, K_LINEMOD, det, scene_board), K_LINEMOD)
    err = rigid_inverse(T) @ T_board_model
    assert rotation_angle_deg(err[:3, :3], np.eye(3)) < 5.0 and np.linalg.norm(err[:3, 3]) < 0.005


def test_frames_without_the_board_are_recorded_and_skipped(scene, scene_board):
    f = scene.frame(orbit_poses(1, seed=6)[0])
    blank = (np.full_like(f.color, 128), np.full_like(f.depth, 900))
    reg = register_frames([blank, (f.color, f.depth)], scene_board, K_LINEMOD)
    assert reg.frames[0].T_cam_obj is None and "board not found" in reg.frames[0].reason
    assert reg.frames[1].added and reg.summary()["without_board"] == 1 and reg.sets_added == 1


def test_bad_input(scene, scene_board):
    f = scene.frame(orbit_poses(1, seed=6)[0])
    with pytest.raises(ValueError, match="no depth image"):
        register_frames([("a", f.color, None)], scene_board, K_LINEMOD)
    with pytest.raises(ValueError, match="t_low"):
        register_frames([], scene_board, K_LINEMOD, t_low=95.0, t_high=90.0)
    with pytest.raises(ValueError, match="T_board_obj"):
        register_frames([], scene_board, K_LINEMOD, T_board_obj=np.diag([2.0, 1, 1, 1]))
    with pytest.raises(TypeError, match="board"):
        register_frames([], {"type": "aruco_grid"}, K_LINEMOD)
    with pytest.raises(ValueError, match="cap_deg"):
        ViewCoverage(cap_deg=0.0)
