"""pm.render / pm.render_many: contract, exactness on a plane, real BOP ground truth, errors."""

import json
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm

ROOT = Path(__file__).resolve().parents[3]
LMO = ROOT / "tests/data/lmo_sample"
K_LM = np.array([[572.4114, 0, 325.2611], [0, 573.57043, 242.04899], [0, 0, 1]])


@pytest.fixture(scope="module")
def ape():
    return pm.Mesh.load(LMO / "models/obj_000001.ply", scale=0.001)


def pose(t, R=np.eye(3)):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def test_output_contract(ape):
    r = pm.render(ape, pose([0, 0, 0.5]), K_LM, size=(640, 480))
    assert r.depth.shape == (480, 640) and r.depth.dtype == np.float32
    assert r.depth_mm.dtype == np.uint16 and r.mask.dtype == np.uint8
    assert r.normals.shape == (480, 640, 3) and r.normals.dtype == np.float32
    assert r.color.shape == (480, 640, 3) and r.color.dtype == np.uint8
    inside = r.mask == 255
    assert set(np.unique(r.mask)) == {0, 255}
    np.testing.assert_array_equal(inside, r.depth > 0)
    np.testing.assert_array_equal(r.depth_mm[inside], np.round(r.depth[inside] * 1000).astype(np.uint16))
    assert np.all(r.normals[~inside] == 0) and np.all(r.color[~inside] == 0)
    np.testing.assert_allclose(np.linalg.norm(r.normals[inside], axis=1), 1.0, atol=1e-5)
    # visible normals face the camera (negative z component, mostly)
    assert np.mean(r.normals[inside][:, 2] < 0) > 0.95
    # depth range: the model is 46 mm deep around z = 0.5 m
    assert 0.45 < r.depth[inside].min() < r.depth[inside].max() < 0.55
    assert r.offset == (0, 0)


def test_crop_is_the_bbox_of_the_full_render(ape):
    T = pose([0.03, -0.02, 0.6])
    full = pm.render(ape, T, K_LM)
    crop = pm.render(ape, T, K_LM, crop=True)
    x0, y0, w, h = crop.bbox
    assert crop.offset == (x0, y0) and crop.depth.shape == (h, w)
    ys, xs = np.nonzero(full.mask)
    assert (x0, y0, w, h) == (xs.min(), ys.min(), xs.max() - xs.min() + 1, ys.max() - ys.min() + 1)
    for name in ("depth", "depth_mm", "mask", "normals", "color"):
        np.testing.assert_array_equal(getattr(full, name)[y0 : y0 + h, x0 : x0 + w], getattr(crop, name))


def test_tilted_plane_depth_is_exact():
    plane = pm.Mesh([[-0.2, -0.2, 0], [0.2, -0.2, 0], [0.2, 0.2, 0], [-0.2, 0.2, 0]], [[0, 1, 2], [0, 2, 3]])
    c, s = np.cos(0.6), np.sin(0.6)
    R = np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    t = np.array([0.01, 0.02, 0.7])
    r = pm.render(plane, pose(t, R), K_LM)
    v, u = np.nonzero(r.mask)
    rays = np.linalg.solve(K_LM, np.stack([u, v, np.ones_like(u)]).astype(float))
    n = R[:, 2]
    z = (n @ t) / (n @ rays)
    assert np.abs(r.depth[v, u] - z).max() < 0.5e-3
    assert np.abs(r.depth[v, u] - z).max() < 1e-5
    np.testing.assert_allclose(r.normals[v, u], np.broadcast_to(-n if n @ t > 0 else n, (len(u), 3)), atol=1e-5)


def test_bop_ground_truth_masks(ape):
    """Rendered masks of the real LINEMOD-Occluded poses match BOP's px_count_all and bbox_obj."""
    gt = json.loads((LMO / "scene_gt.json").read_text())
    info = json.loads((LMO / "scene_gt_info.json").read_text())
    meshes = {}
    checked = 0
    for frame in list(gt)[:4]:
        for obj, inf in zip(gt[frame], info[frame]):
            x, y, w, h = inf["bbox_obj"]
            if x < 0 or y < 0 or x + w > 640 or y + h > 480:
                continue  # BOP counts the pixels of a larger canvas for objects cut by the border
            mesh = meshes.setdefault(obj["obj_id"], pm.Mesh.load(LMO / f"models/obj_{obj['obj_id']:06d}.ply", 0.001))
            # Some of BOP's printed rotations are orthonormal only to 2e-3, beyond
            # validate_pose's tolerance: project them onto SO(3) first.
            U, _, Vt = np.linalg.svd(np.array(obj["cam_R_m2c"]).reshape(3, 3))
            T = pose(np.array(obj["cam_t_m2c"]) * 1e-3, U @ Vt)
            r = pm.render(mesh, T, K_LM, crop=True, normals=False, color=False)
            count = int((r.mask == 255).sum())
            # measured: within 0.6 % (BOP renders with OpenGL; its boxes sit about 1 px up-left
            # of ours, consistent with a half-pixel difference in the pixel-centre convention)
            assert count == pytest.approx(inf["px_count_all"], rel=0.01), (frame, obj["obj_id"])
            np.testing.assert_allclose(r.bbox, inf["bbox_obj"], atol=2)
            checked += 1
    assert checked >= 20


def test_render_many_equals_render_and_is_thread_independent(ape):
    views = pm.sample_views(n=8, radius=0.5, inplane=[-20, 20])
    one = pm.render_many(ape, views, K_LM, threads=1)
    two = pm.render_many(ape, views, K_LM, threads=2)
    assert len(one) == len(views)
    for T, a, b in zip(views, one, two):
        single = pm.render(ape, T, K_LM, crop=True)
        for name in ("depth", "depth_mm", "mask", "normals", "color"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
            np.testing.assert_array_equal(getattr(a, name), getattr(single, name))
        assert a.bbox == single.bbox and a.mask.sum() > 0
    assert pm.render_many(ape, np.zeros((0, 4, 4)), K_LM) == []
    full = pm.render_many(ape, views[:2], K_LM, crop=False, normals=False)
    assert full[0].depth.shape == (480, 640) and full[0].normals is None


def test_unlit_colours_are_the_vertex_colours(ape):
    r = pm.render(ape, pose([0, 0, 0.5]), K_LM, shade=False)
    lit = pm.render(ape, pose([0, 0, 0.5]), K_LM)
    inside = r.mask == 255
    lo, hi = ape.colors.min(axis=0), ape.colors.max(axis=0)
    assert np.all(r.color[inside] >= lo) and np.all(r.color[inside] <= hi)
    assert np.all(lit.color[inside].astype(int) <= r.color[inside].astype(int) + 1)


def test_auto_culling_is_exact_on_closed_models(ape):
    bowl = pm.Mesh.load(LMO / "models/obj_000005.ply", scale=0.001)  # open seams
    assert ape.is_closed and ape.volume > 0 and not bowl.is_closed
    assert ape.renderer.closed_outward and not bowl.renderer.closed_outward
    for T in pm.sample_views(n=6, radius=0.4):
        a = pm.render(ape, T, K_LM, cull_back="auto")
        b = pm.render(ape, T, K_LM)
        np.testing.assert_array_equal(a.depth, b.depth)
        np.testing.assert_array_equal(a.color, b.color)
    with pytest.raises(ValueError, match="cull_back"):
        pm.render(ape, np.eye(4), K_LM, cull_back="yes")


def test_nothing_visible():
    plane = pm.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    r = pm.render(plane, pose([0, 0, -1]), K_LM, crop=True)
    assert r.depth.shape == (0, 0) and r.bbox[2:] == (0, 0)
    assert pm.render(plane, pose([0, 0, -1]), K_LM).mask.sum() == 0


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda m: pm.render(m, np.eye(3), K_LM), "T_cam_obj: expected a 4x4"),
        (lambda m: pm.render(m, np.diag([2.0, 1, 1, 1]), K_LM), "T_cam_obj: rotation block"),
        (lambda m: pm.render(m, pose([0, 0, np.nan]), K_LM), "T_cam_obj: pose contains NaN"),
        (lambda m: pm.render(m, np.eye(4), np.eye(4)), "K: expected a 3x3"),
        (lambda m: pm.render(m, np.eye(4), np.diag([-1.0, 1, 1])), "K: focal"),
        (lambda m: pm.render(m, np.eye(4), K_LM, size=(0, 480)), "size"),
        (lambda m: pm.render(m, np.eye(4), K_LM, size=640), "size"),
        (lambda m: pm.render(m, np.eye(4), K_LM, znear=-1), "znear"),
        (lambda m: pm.render("mesh.ply", np.eye(4), K_LM), "mesh: expected a posemotion.Mesh"),
        (lambda m: pm.render_many(m, np.eye(4), K_LM), r"T_cam_obj: expected an \(N, 4, 4\)"),
        (lambda m: pm.render_many(m, np.stack([np.eye(4), np.diag([1, 1, -1.0, 1])]), K_LM), r"T_cam_obj\[1\]"),
        (lambda m: pm.render_many(m, np.eye(4)[None], K_LM, threads=-1), "threads"),
    ],
)
def test_bad_input_raises_value_error(ape, call, message):
    with pytest.raises(ValueError, match=message):
        call(ape)
