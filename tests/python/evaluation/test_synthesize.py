"""posemotion.evaluation.datasets.synthesize_scenes: BOP scenes over real backgrounds that
the BOP loader reads back, with ground truth that matches the images."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion.evaluation.datasets import Background, find_support_plane, open_dataset, synthesize_scenes
from posemotion.geometry import project
from posemotion.render import NoiseModel

LMO = Path(__file__).resolve().parents[2] / "data" / "lmo_sample" / "models"


@pytest.fixture(scope="module")
def meshes():
    return {i: pm.Mesh.load(LMO / f"obj_{i:06d}.ply", scale=0.001) for i in (1, 5, 6, 8)}


def floor_background(height=0.5, pitch_deg=35.0, size=(640, 480), occluder=None, gray=128) -> Background:
    """A flat floor seen by a camera ``height`` metres above it, pitched down; ``occluder``
    (x0, y0, x1, y1) is a rectangle of the frame where a surface 0.3 m away hides everything."""
    W, H = size
    K = np.array([[525.0, 0.0, W / 2 - 0.5], [0.0, 525.0, H / 2 - 0.5], [0.0, 0.0, 1.0]])
    a = math.radians(pitch_deg)
    up = np.array([0.0, -math.cos(a), -math.sin(a)])  # the floor's normal in the camera frame
    v, u = np.mgrid[0:H, 0:W]
    rays = np.stack([(u - K[0, 2]) / K[0, 0], (v - K[1, 2]) / K[1, 1], np.ones((H, W))], -1)
    along = rays @ up
    z = np.where(along < 0, -height / np.minimum(along, -1e-9), 0.0)
    depth = np.rint(z * 1000).astype(np.uint16)
    if occluder is not None:
        x0, y0, x1, y1 = occluder
        depth[y0:y1, x0:x1] = 300
    color = np.full((H, W, 3), gray, np.uint8)
    return Background("floor", color, depth, K)


def model_in_camera(mesh, T):
    return mesh.vertices @ T[:3, :3].T + T[:3, 3]


def read_mask(path: Path) -> np.ndarray:
    return pm.io.read_color(path)[..., 0] > 0


def test_round_trip_through_the_bop_loader(tmp_path, meshes):
    scenes = synthesize_scenes(meshes, 2, output=tmp_path / "ds", images_per_scene=2, seed=3)
    assert [p.name for p in scenes] == ["000000", "000001"]
    backgrounds = pm.datasets.bundled_backgrounds()
    assert len(backgrounds) == 8
    for s, scene_dir in enumerate(scenes):
        ds = open_dataset(scene_dir)
        assert len(ds) == 2 and ds.depth_dir is not None
        assert set(ds.objects) <= set(meshes)
        for frame in ds:
            assert frame.color.shape == (480, 640, 3) and frame.depth.dtype == np.uint16
            np.testing.assert_allclose(frame.K, backgrounds[s].K)
            assert frame.gt and all(g.visib_fract >= 0.1 for g in frame.gt)
        for obj_id in ds.objects:
            info = ds.models_info[obj_id]
            assert info.diameter == pytest.approx(meshes[obj_id].diameter, rel=1e-9)
            np.testing.assert_allclose(info.min_corner, meshes[obj_id].bounds[0], atol=1e-9)
            np.testing.assert_allclose(ds.model_points(obj_id), meshes[obj_id].vertices, atol=1e-6)
    camera = json.loads((tmp_path / "ds" / "camera.json").read_text())
    assert camera["depth_scale"] == 1.0 and camera["width"] == 640


def test_ground_truth_poses_reproject_onto_the_masks(tmp_path, meshes):
    bg = floor_background()
    (scene,) = synthesize_scenes(meshes, 1, output=tmp_path, backgrounds=[bg], images_per_scene=2, seed=1)
    ds = open_dataset(scene)
    checked = 0
    for frame in ds:
        for k, g in enumerate(frame.gt):
            mask = read_mask(scene / "mask" / f"{frame.image_id:06d}_{k:06d}.png")
            r = pm.render(meshes[g.obj_id], g.T_cam_obj, frame.K, (640, 480), normals=False, color=False)
            assert np.array_equal(r.mask > 0, mask)  # the stored silhouette is the pose's render
            uv = project(meshes[g.obj_id].vertices, g.T_cam_obj, frame.K)
            px = np.rint(uv).astype(int)
            inside = (px[:, 0] >= 0) & (px[:, 0] < 640) & (px[:, 1] >= 0) & (px[:, 1] < 480)
            grown = pm._core.dilate_mask(mask, 1)
            assert grown[px[inside, 1], px[inside, 0]].mean() > 0.99
            checked += 1
    assert checked >= 2


def test_objects_rest_on_the_fitted_plane_of_a_real_background(tmp_path, meshes):
    bg = pm.datasets.bundled_backgrounds()[0]  # PCL Kinect frame of a floor
    (scene,) = synthesize_scenes(meshes, 1, output=tmp_path, backgrounds=[bg], images_per_scene=3, seed=2)
    plane = find_support_plane(bg)
    # the plane is the measured floor: most measured points near the objects lie on it
    assert -plane.normal[1] > 0.5
    for frame in open_dataset(scene):
        for g in frame.gt:
            h = plane.distance(model_in_camera(meshes[g.obj_id], g.T_cam_obj))
            assert abs(h.min()) < 0.002  # the lowest vertex touches the plane
            assert h.max() > 0.02  # and the object stands above it, not in it
            uv = project(g.T_cam_obj[:3, 3][None], np.eye(4), frame.K)[0]
            x, y = int(round(uv[0])), int(round(uv[1]))
            ring = plane.inliers[max(0, y - 60) : y + 60, max(0, x - 60) : x + 60]
            assert ring.mean() > 0.2  # the floor around the object is measured on that plane


def test_visible_fraction_is_the_ratio_of_the_masks(tmp_path, meshes):
    bg = floor_background()
    (scene,) = synthesize_scenes(
        meshes, 1, output=tmp_path, backgrounds=[bg], images_per_scene=3, objects_per_image=3, spread=0.05, seed=4
    )
    info = json.loads((scene / "scene_gt_info.json").read_text())
    for image_id, entries in info.items():
        depth = pm.io.read_depth(scene / "depth" / f"{int(image_id):06d}.png")
        for k, e in enumerate(entries):
            name = f"{int(image_id):06d}_{k:06d}.png"
            mask, visib = read_mask(scene / "mask" / name), read_mask(scene / "mask_visib" / name)
            assert not np.any(visib & ~mask)
            assert e["px_count_visib"] == visib.sum()
            assert e["px_count_valid"] == np.count_nonzero(depth[mask] > 0)
            assert e["visib_fract"] == pytest.approx(e["px_count_visib"] / e["px_count_all"])
            x, y, w, h = e["bbox_obj"]
            if x >= 0 and y >= 0 and x + w < 640 and y + h < 480:  # silhouette inside the image
                assert e["px_count_all"] == mask.sum()
                assert e["visib_fract"] == pytest.approx(visib.sum() / mask.sum())
            ys, xs = np.nonzero(visib)
            assert e["bbox_visib"] == [xs.min(), ys.min(), xs.max() - xs.min(), ys.max() - ys.min()]


def test_a_nearer_object_hides_a_farther_one_and_the_background_hides_objects(tmp_path, meshes):
    bg = floor_background(occluder=(260, 0, 380, 480))  # a post 0.3 m away in the middle of the frame
    (scene,) = synthesize_scenes(
        meshes,
        1,
        output=tmp_path,
        backgrounds=[bg],
        images_per_scene=6,
        objects_per_image=3,
        spread=0.05,
        min_visib_fract=0.0,
        seed=5,
    )
    overlaps = behind_post = 0
    for frame in open_dataset(scene):
        depths, visib = [], []
        for k, g in enumerate(frame.gt):
            r = pm.render(meshes[g.obj_id], g.T_cam_obj, frame.K, (640, 480), normals=False, color=False)
            depths.append(np.where(r.mask > 0, r.depth, np.inf))
            visib.append(read_mask(scene / "mask_visib" / f"{frame.image_id:06d}_{k:06d}.png"))
            behind_post += int(np.isfinite(depths[-1][:, 260:380]).sum())
            assert not visib[-1][:, 260:380].any()  # nothing shows through the post
        for i in range(len(depths)):
            for j in range(len(depths)):
                both = np.isfinite(depths[i]) & np.isfinite(depths[j]) & (depths[i] < depths[j])
                both[:, 260:380] = False
                overlaps += int(both.sum())
                assert not np.any(visib[j] & both)  # j is behind i there
                assert np.all(visib[i][both])
    assert overlaps > 100 and behind_post > 100  # the scenes did test occlusion


def test_the_same_seed_writes_the_same_files(tmp_path, meshes):
    bg = floor_background(size=(320, 240))
    kw = dict(backgrounds=[bg], images_per_scene=2, objects_per_image=(1, 3))
    synthesize_scenes(meshes, 2, output=tmp_path / "a", seed=7, **kw)
    synthesize_scenes(meshes, 2, output=tmp_path / "b", seed=7, **kw)
    synthesize_scenes(meshes, 1, output=tmp_path / "c", seed=7, **kw)
    synthesize_scenes(meshes, 1, output=tmp_path / "d", seed=8, **kw)
    files = sorted(p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*") if p.is_file())
    assert len(files) > 10
    for f in files:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes(), f
        if f.parts[0] == "000000":  # a scene does not depend on how many follow
            assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "c" / f).read_bytes(), f
    rgb = Path("000000") / "rgb" / "000000.png"
    assert (tmp_path / "a" / rgb).read_bytes() != (tmp_path / "d" / rgb).read_bytes()


def flat_tile(side=0.3, thickness=0.02) -> pm.Mesh:
    """A box lying flat (z up), untextured."""
    x, z = side / 2, thickness
    v = np.array([[sx * x, sy * x, sz * z] for sz in (0, 1) for sy in (-1, 1) for sx in (-1, 1)], float)
    faces = [[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4]]
    faces += [[2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]]
    return pm.Mesh(v, np.array(faces))


def test_depth_noise_grows_with_distance_as_the_model(tmp_path):
    noise = NoiseModel(edge_dropout=0.0, dark_dropout=0.0, specular_dropout=0.0)
    tile = {1: flat_tile()}
    stds, models = [], []
    for k, distance in enumerate([(0.65, 0.7), (1.6, 1.7)]):
        (scene,) = synthesize_scenes(
            tile,
            1,
            output=tmp_path / str(k),
            backgrounds=[floor_background()],
            images_per_scene=2,
            objects_per_image=1,
            distance=distance,
            rest_axes={1: [(0.0, 0.0, 1.0)]},
            noise=noise,
            seed=k,
        )
        residuals, sigmas = [], []
        for frame in open_dataset(scene):
            (g,) = frame.gt
            r = pm.render(tile[1], g.T_cam_obj, frame.K, (640, 480), normals=False, color=False)
            inner = ~pm._core.dilate_mask(r.mask == 0, 3)  # away from the outline
            measured = frame.depth[inner].astype(float) * 1e-3
            residuals.append(measured - r.depth[inner])
            sigmas.append(noise.sigma_z(r.depth[inner]))
        res, sig = np.concatenate(residuals), np.concatenate(sigmas)
        assert len(res) > 2000
        assert np.std(res / sig) == pytest.approx(1.0, abs=0.1)  # quantisation adds < 1 %
        stds.append(np.std(res))
        models.append(np.sqrt(np.mean(sig**2)))
    assert stds[1] / stds[0] == pytest.approx(models[1] / models[0], rel=0.15)
    assert stds[1] > 1.5 * stds[0]


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n=0), "n:"),
        (dict(meshes={}), "meshes"),
        (dict(meshes={0: None}), "meshes"),
        (dict(images_per_scene=1.5), "images_per_scene"),
        (dict(objects_per_image=(3, 1)), "objects_per_image"),
        (dict(objects_per_image=0), "objects_per_image"),
        (dict(distance=(-1.0, 2.0)), "distance"),
        (dict(distance=(5.0, 6.0)), "distance"),  # the floor is not seen that far
        (dict(spread=0.0), "spread"),
        (dict(min_visib_fract=1.5), "min_visib_fract"),
        (dict(brightness="bright"), "brightness"),
        (dict(white_balance=(1.2, 0.8)), "white_balance"),
        (dict(ambient=(0.5, 1.5)), "ambient"),
        (dict(light_angle_deg=120.0), "light_angle_deg"),
        (dict(noise="kinect"), "noise"),
        (dict(rest_axes={1: [(0.0, 0.0, 0.0)]}), "rest_axes"),
        (dict(rest_axes={99: [(0.0, 0.0, 1.0)]}), "rest_axes"),
        (dict(symmetries={1: {"axis": 1}}), "symmetries"),
        (dict(symmetries={1: {"symmetries_discrete": [[1, 2]]}}), "symmetries"),
        (dict(seed=-1), "seed"),
        (dict(backgrounds=[]), "backgrounds"),
        (dict(backgrounds=["floor.png"]), "backgrounds"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(tmp_path, meshes, kwargs, match):
    args = dict(meshes={1: meshes[1]}, n=1, output=tmp_path / "out", backgrounds=[floor_background(size=(320, 240))])
    args.update(kwargs)
    with pytest.raises(ValueError, match=match):
        synthesize_scenes(**args)
    assert not (tmp_path / "out").exists()  # nothing written


def test_a_non_empty_output_folder_is_refused_unless_overwrite(tmp_path, meshes):
    (tmp_path / "keep.txt").write_text("x")
    kw = dict(backgrounds=[floor_background(size=(320, 240))], images_per_scene=1)
    with pytest.raises(ValueError, match="output"):
        synthesize_scenes({1: meshes[1]}, 1, output=tmp_path, **kw)
    synthesize_scenes({1: meshes[1]}, 1, output=tmp_path, overwrite=True, **kw)
    assert (tmp_path / "000000" / "scene_gt.json").is_file()


def test_symmetries_go_into_models_info(tmp_path, meshes):
    sym = {"symmetries_continuous": [{"axis": [0, 0, 1], "offset": [0, 0, 0]}]}
    synthesize_scenes(
        {1: meshes[1]},
        1,
        output=tmp_path,
        backgrounds=[floor_background(size=(320, 240))],
        images_per_scene=1,
        symmetries={1: sym},
    )
    info = open_dataset(tmp_path / "000000").models_info[1]
    assert info.is_symmetric and len(info.symmetries_continuous) == 1
