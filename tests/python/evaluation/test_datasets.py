"""posemotion.datasets: the LINEMOD-Occluded sample (BOP format, no depth), a synthetic
BOP scene with depth, and the bundled bearing frame."""

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm

ROOT = Path(__file__).resolve().parents[3]
LMO = ROOT / "tests/data/lmo_sample"


@pytest.fixture(scope="module")
def lmo():
    return pm.datasets.BopScene(LMO)


def test_lmo_frames_have_rgb_no_depth_and_intrinsics(lmo):
    assert len(lmo) == 20
    assert lmo.image_ids[:3] == [3, 61, 102]
    frame = lmo[0]
    assert frame.image_id == 3 and frame.depth is None
    assert frame.color.shape == (480, 640, 3) and frame.color.dtype == np.uint8
    np.testing.assert_allclose(frame.K, [[572.4114, 0, 325.2611], [0, 573.57043, 242.04899], [0, 0, 1]])
    assert lmo[-1].image_id == 1144
    assert [f.image_id for f in lmo] == lmo.image_ids
    with pytest.raises(IndexError):
        lmo[20]


def test_lmo_ground_truth_in_metres(lmo):
    gt = lmo.frame(3).gt
    assert [g.obj_id for g in gt] == [1, 5, 6, 8, 9, 10, 11, 12]
    g = gt[0]
    # scene_gt.json: cam_t_m2c [161.68945982, -113.74032768, 1112.83112737] mm, cam_R_m2c row-major.
    np.testing.assert_allclose(g.T_cam_obj[:3, 3], [0.16168945982, -0.11374032768, 1.11283112737], atol=1e-12)
    np.testing.assert_allclose(g.T_cam_obj[0, :3], [0.87547542, 0.47867615, -0.06858282], atol=5e-4)
    np.testing.assert_allclose(g.T_cam_obj[:3, :3].T @ g.T_cam_obj[:3, :3], np.eye(3), atol=1e-12)
    assert g.bbox_visib == (401, 164, 20, 33) and g.bbox_obj == (388, 164, 34, 45)
    assert g.visib_fract == pytest.approx(0.19964507542147295)
    # The pose projects the model's origin inside the annotated box of the whole object.
    K = lmo.frame(3).K
    for g in gt:
        u, v, w = K @ g.T_cam_obj[:3, 3]
        x, y, bw, bh = g.bbox_obj
        assert x <= u / w <= x + bw and y <= v / w <= y + bh, g.obj_id


def test_lmo_models_info_and_points(lmo):
    info = lmo.models_info
    assert sorted(info) == [1, 5, 6, 8, 9, 10, 11, 12]
    assert info[1].diameter == pytest.approx(0.102099)
    assert info[10].is_symmetric and info[11].is_symmetric and not info[1].is_symmetric
    S = info[10].symmetries_discrete[0]
    np.testing.assert_allclose(S[:3, 3], [0.232611e-3, 0.694388e-3, -0.0792063e-3])
    assert info[10].symmetry_transforms().shape == (2, 4, 4)
    X = lmo.model_points(1)
    assert X.shape == (5841, 3)
    np.testing.assert_allclose(X.min(axis=0), info[1].min_corner, atol=1e-6)
    assert pm.Mesh.load(lmo.model_path(1), scale=0.001).diameter == pytest.approx(info[1].diameter, abs=1e-4)
    assert lmo.model_path(5).name == "obj_000005.ply"
    with pytest.raises(ValueError, match="no model"):
        lmo.model_path(2)


def make_scene(tmp_path, depth_scale=0.1, with_depth=True):
    """A two-frame BOP scene with depth, one object, a scene_camera.json and no camera.json."""
    scene = tmp_path / "test" / "000007"
    (scene / "rgb").mkdir(parents=True)
    (tmp_path / "models").mkdir()
    shutil.copy(LMO / "models/models_info.json", tmp_path / "models/models_info.json")
    gt, cam = {}, {}
    for image_id in (4, 2):
        color = np.full((6, 8, 3), image_id * 10, np.uint8)
        pm.imageio.write_png(scene / "rgb" / f"{image_id:06d}.png", color)
        if with_depth:
            (scene / "depth").mkdir(exist_ok=True)
            pm.imageio.write_png(scene / "depth" / f"{image_id:06d}.png", np.full((6, 8), 10000 + image_id, np.uint16))
        gt[str(image_id)] = [
            {"cam_R_m2c": [1, 0, 0, 0, 0, -1, 0, 1, 0], "cam_t_m2c": [10, 20, 500 + image_id], "obj_id": 1}
        ]
        cam[str(image_id)] = {"cam_K": [500, 0, 4, 0, 501, 3, 0, 0, 1], "depth_scale": depth_scale}
    (scene / "scene_gt.json").write_text(json.dumps(gt))
    (scene / "scene_camera.json").write_text(json.dumps(cam))
    return tmp_path / "test"


def test_bop_scene_with_depth_scaled_to_millimetres(tmp_path):
    split = make_scene(tmp_path, depth_scale=0.1)
    ds = pm.datasets.BopScene(split)  # the one scene in the split folder
    assert ds.scene_dir.name == "000007" and ds.image_ids == [2, 4]
    frame = ds[1]
    assert frame.image_id == 4 and frame.color[0, 0, 0] == 40
    assert frame.depth.dtype == np.uint16 and frame.depth[0, 0] == 1000  # 10004 * 0.1 mm, rounded
    np.testing.assert_allclose(frame.K, [[500, 0, 4], [0, 501, 3], [0, 0, 1]])
    np.testing.assert_allclose(frame.gt[0].T_cam_obj[:3, 3], [0.01, 0.02, 0.504])
    assert frame.gt[0].bbox_visib is None and frame.gt[0].visib_fract is None  # no scene_gt_info.json
    assert ds.models_info[1].diameter == pytest.approx(0.102099)  # models/ two levels up
    assert pm.datasets.BopScene(split, scene_id=7).scene_dir == ds.scene_dir


def test_bop_errors_name_the_file(tmp_path):
    split = make_scene(tmp_path)
    scene = split / "000007"
    with pytest.raises(ValueError, match="no scene 000003"):
        pm.datasets.BopScene(split, scene_id=3)
    with pytest.raises(ValueError, match="not a folder"):
        pm.datasets.BopScene(tmp_path / "nothing")
    with pytest.raises(ValueError, match="not a BOP scene"):
        pm.datasets.BopScene(tmp_path / "models")
    (scene / "scene_gt.json").write_text('{"2": [{"cam_R_m2c": [1, 0, 0], "cam_t_m2c": [0, 0, 1], "obj_id": 1}]}')
    ds = pm.datasets.BopScene(scene)
    with pytest.raises(ValueError, match="scene_gt.json: image 2, instance 0 cam_R_m2c: expected 9"):
        ds[0]
    (scene / "scene_gt.json").write_text(
        '{"2": [{"cam_R_m2c": [2, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 1], "obj_id": 1}]}'
    )
    with pytest.raises(ValueError, match="not a rotation"):
        pm.datasets.BopScene(scene)[0]
    (scene / "scene_gt.json").write_text('{"2": [')
    with pytest.raises(ValueError, match="scene_gt.json: malformed JSON"):
        pm.datasets.BopScene(scene)
    (scene / "scene_gt.json").write_text(
        '{"2": [{"cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 1], "obj_id": 1}]}'
    )
    (scene / "depth" / "000002.png").write_bytes(b"not a png")
    with pytest.raises(ValueError, match="000002.png"):
        pm.datasets.BopScene(scene)[0]
    (scene / "scene_camera.json").unlink()
    with pytest.raises(ValueError, match="intrinsics unknown"):
        pm.datasets.BopScene(scene)


def test_read_ply_vertices_ascii_and_binary(tmp_path):
    X = np.array([[1.0, 2.0, 3.0], [-4.5, 5.25, 6.0]])
    header = (
        "ply\nformat {fmt} 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
        "property uchar red\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n"
    )
    (tmp_path / "a.ply").write_text(header.format(fmt="ascii") + "1 2 3 7\n-4.5 5.25 6 8\n")
    np.testing.assert_array_equal(pm.datasets.read_ply_vertices(tmp_path / "a.ply"), X)
    rec = np.zeros(2, dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("red", "u1")])
    rec["x"], rec["y"], rec["z"] = X.T
    (tmp_path / "b.ply").write_bytes(header.format(fmt="binary_little_endian").encode() + rec.tobytes())
    np.testing.assert_array_equal(pm.datasets.read_ply_vertices(tmp_path / "b.ply"), X)
    (tmp_path / "c.ply").write_bytes(header.format(fmt="binary_little_endian").encode() + rec.tobytes()[:10])
    with pytest.raises(ValueError, match="c.ply"):
        pm.datasets.read_ply_vertices(tmp_path / "c.ply")
    (tmp_path / "d.ply").write_text("solid stl\n")
    with pytest.raises(ValueError, match="d.ply"):
        pm.datasets.read_ply_vertices(tmp_path / "d.ply")


def test_bearing_frame():
    b = pm.datasets.BearingFrame()
    np.testing.assert_allclose(b.K, [[1044.87, 0, 320], [0, 1045.69141, 240], [0, 0, 1]])
    assert b.dist_coeffs.shape == (5,) and b.dist_coeffs[1] == pytest.approx(0.20942424424199252)
    assert b.color.shape == (480, 640, 3) and b.depth.dtype == np.uint16
    np.testing.assert_allclose(b.T_cam_obj[:3, 3], [1.1237216590527055e-3, 39.25938017126893e-3, 0.6126593052358743])
    assert b.model_path.name == "lagergehaeuse.ply"
    assert len(b) == 1 and [f.gt[0].obj_id for f in b] == [1]
    # The object's origin projects into the image where the measured depth is about the
    # ground truth's (the ArUco pose is ~37 mm in front of the sensor's surface).
    u, v, w = b.K @ b.T_cam_obj[:3, 3]
    u, v = int(round(u / w)), int(round(v / w))
    assert 0 <= u < 640 and 0 <= v < 480
    patch = b.depth[v - 10 : v + 11, u - 10 : u + 11].astype(float)
    measured = np.median(patch[patch > 0])
    assert abs(measured - 1000 * b.T_cam_obj[2, 3]) < 80
    assert b.models_info[1].diameter == pytest.approx(0.0546, abs=5e-4)
