"""Bindings of the pose primitives: roll, origin depth, pose from a match, 3-D NMS."""

import numpy as np
import pytest

from posemotion import _core


def test_roll_from_sign_flipped_orientations():
    rng = np.random.default_rng(3)
    t = rng.uniform(-np.pi, np.pi, 300)
    s = t + 0.12 + np.where(rng.random(300) < 0.5, np.pi, 0.0) + rng.normal(0, 0.01, 300)
    r = _core.estimate_inplane_roll(t, s)
    assert abs(r.theta - 0.12) < 0.005
    with pytest.raises(ValueError, match="scene_angles"):
        _core.estimate_inplane_roll(t, s[:10])


def test_pose_from_match_round_trip_at_training_place():
    K = np.array([[600.0, 0, 320], [0, 600, 240], [0, 0, 1]])
    T = np.eye(4)
    T[:3, 3] = [0, 0, 0.7]
    view = _core.TemplateView(T, K, np.array([300.0, 220.0]))
    out = _core.pose_from_match(view, 300.0, 220.0, K)
    np.testing.assert_allclose(out, T, atol=1e-12)
    with pytest.raises(ValueError, match="focal"):
        _core.pose_from_match(view, 0.0, 0.0, np.diag([0.0, 1.0, 1.0]))


def test_gradient_angles_reject_wrong_image():
    with pytest.raises(ValueError, match="color"):
        _core.gradient_angles_at(np.zeros((10, 10), np.uint8), np.array([[5, 5]]))
    img = np.zeros((40, 40, 3), np.uint8)
    img[:, 20:] = 200  # vertical edge: gradient along x
    a = _core.gradient_angles_at(img, np.array([[20, 20], [5, 5]]))
    assert abs(np.sin(a[0])) < 1e-6 and np.isnan(a[1])


def test_nms_3d_merges_same_class_only():
    P = np.array([[0, 0, 0.5], [0.01, 0, 0.5], [0.01, 0, 0.5]])
    kept = _core.nms_3d(P, [1.0, 2.0, 0.5], [0, 0, 1], [0.05])
    assert kept == [1, 2]


def test_gradient_angle_image_equals_the_per_pixel_angles():
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (37, 53, 3), dtype=np.uint8)
    A = _core.gradient_angle_image(img, 10.0)
    assert A.shape == (37, 53) and A.dtype == np.float64
    ys, xs = np.mgrid[0:37, 0:53]
    a = _core.gradient_angles_at(img, np.stack([xs.ravel(), ys.ravel()], 1)[::7], 10.0)  # windowed route
    np.testing.assert_array_equal(A.ravel()[::7], a)
    with pytest.raises(ValueError, match="color"):
        _core.gradient_angle_image(np.zeros((10, 10), np.uint8))
    with pytest.raises(ValueError, match="min_magnitude"):
        _core.gradient_angle_image(img, -1.0)


def _align_reference(A, xy, ang, pivot, corner, radius, iterations=6):
    """The estimator's former pure-Python corner + roll search (section 3.4.3)."""

    def at(c, theta):
        co, si = np.cos(theta), np.sin(theta)
        d = xy - pivot
        p = np.rint(pivot + np.stack([co * d[:, 0] - si * d[:, 1], si * d[:, 0] + co * d[:, 1]], 1) + c).astype(int)
        ok = (p[:, 0] >= 0) & (p[:, 1] >= 0) & (p[:, 0] < A.shape[1]) & (p[:, 1] < A.shape[0])
        sa = np.full(len(p), np.nan)
        sa[ok] = A[p[ok, 1], p[ok, 0]]
        return None if np.count_nonzero(np.isfinite(sa)) < 3 else _core.estimate_inplane_roll(ang, sa)

    best = (-1.0, corner, 0.0)
    for rad, centre in ((radius, corner), (1, None)) if radius > 0 else ((0, corner),):
        centre = best[1] if centre is None else centre
        for dy in range(-rad, rad + 1):
            for dx in range(-rad, rad + 1):
                c = centre + np.array([dx, dy], float)
                theta, r = 0.0, None
                for _ in range(iterations):
                    r = at(c, theta)
                    if r is None:
                        break
                    step, theta = r.theta - theta, r.theta
                    if abs(step) < 1e-3:
                        break
                q = -1.0 if r is None else r.resultant * r.inliers / len(xy)
                if q > best[0]:
                    best = (q, c, theta)
    return best


def test_align_corner_and_roll_equals_the_reference_search_on_a_real_frame():
    from pathlib import Path

    from posemotion.io import image as imageio

    img = imageio.read_color(Path(__file__).resolve().parents[2] / "data" / "lmo_sample" / "rgb" / "000003.png")
    A = _core.gradient_angle_image(img, 10.0)
    D = _core.gradient_doubled_image(img, 10.0)
    assert D.shape == A.shape + (2,) and D.dtype == np.float32
    np.testing.assert_array_equal(np.isnan(D[..., 0]), np.isnan(A))
    ok = np.isfinite(A)
    np.testing.assert_allclose(D[ok], np.stack([np.cos(2 * A[ok]), np.sin(2 * A[ok])], 1), atol=2e-7)
    rng = np.random.default_rng(4)
    for trial in range(6):
        xy = rng.uniform(0, 80, (40, 2))
        ang = rng.uniform(-np.pi, np.pi, 40)
        pivot = xy.mean(0)
        corner = rng.uniform(0, 500, 2).round() if trial else np.array([-30.0, 5.0])  # also off the image
        c, roll, q = _core.align_corner_and_roll(A, xy, ang, pivot, corner, 3, 6)
        q_ref, c_ref, roll_ref = _align_reference(A, xy, ang, pivot, corner, 3)
        # the search multiplies doubled-angle vectors where the reference differences angles
        assert q == pytest.approx(q_ref, abs=1e-12) and roll == pytest.approx(roll_ref, abs=1e-12)
        np.testing.assert_array_equal(c, c_ref)
        # the batched search on the doubled-angle image (single precision) gives the same
        cs, rolls, qs = _core.align_corners_and_rolls(D, [xy], [ang], pivot[None], corner[None], 3, 6)
        np.testing.assert_array_equal(cs[0], c_ref)
        assert rolls[0] == pytest.approx(roll_ref, abs=1e-6) and qs[0] == pytest.approx(q_ref, abs=1e-6)
    with pytest.raises(ValueError, match="feature_angles"):
        _core.align_corner_and_roll(A, xy, ang[:3], pivot, corner)
    with pytest.raises(ValueError, match="scene_angles"):
        _core.align_corner_and_roll(A[None], xy, ang, pivot, corner)
    with pytest.raises(ValueError, match="scene_orientations"):
        _core.align_corners_and_rolls(A[..., None], [xy], [ang], pivot[None], corner[None])
    with pytest.raises(ValueError, match="scene_orientations"):
        _core.align_corners_and_rolls(np.full(A.shape + (2,), "x"), [xy], [ang], pivot[None], corner[None])


def test_gradient_angles_name_a_wrong_dtype():
    for f in (
        lambda img: _core.gradient_angle_image(img),
        lambda img: _core.gradient_angles_at(img, np.array([[5, 5]])),
    ):
        with pytest.raises(ValueError, match="color: expected an HxWx3 uint8 image, got dtype float32"):
            f(np.zeros((10, 10, 3), np.float32))
    # a non-contiguous view is accepted (copied) and gives the same angles
    img = np.random.default_rng(0).integers(0, 256, (20, 30, 3), dtype=np.uint8)
    np.testing.assert_array_equal(
        _core.gradient_angle_image(img[:, ::-1].copy()), _core.gradient_angle_image(img[:, ::-1])
    )


def _color_reference(scene, r, samples=200):
    """The colour check written out in numpy: evenly spread silhouette pixels, OpenCV HSV."""
    ys, xs = np.nonzero(r.mask)
    if not len(xs):
        return 0.0
    n, m = len(xs), min(samples, len(xs))
    pick = np.arange(m) * (n - 1) // max(m - 1, 1)
    x0, y0 = r.offset
    hs, ss = _core.rgb_to_hue_saturation(np.ascontiguousarray(scene[ys[pick] + y0, xs[pick] + x0]))
    hm, sm = _core.rgb_to_hue_saturation(np.ascontiguousarray(r.color[ys[pick], xs[pick]]))
    grey_s, grey_m = ss < 0.25, sm < 0.25
    dh = np.abs((hs - hm + 180.0) % 360.0 - 180.0)
    return float(((grey_s & grey_m) | (~grey_s & ~grey_m & (dh < 30.0))).mean())


def _lmo_ape_in_frame_3():
    """(colour image, K, ape mesh in metres, its annotated T_cam_obj) of LM-O sample frame 3."""
    import json
    from pathlib import Path

    import posemotion as pm
    from posemotion.io import image as imageio

    data = Path(__file__).resolve().parents[2] / "data" / "lmo_sample"
    img = imageio.read_color(data / "rgb" / "000003.png")
    K = np.array(json.loads((data / "scene_camera.json").read_text())["3"]["cam_K"]).reshape(3, 3)
    gt = next(g for g in json.loads((data / "scene_gt.json").read_text())["3"] if g["obj_id"] == 1)
    mesh = pm.Mesh.load(data / "models" / "obj_000001.ply", scale=0.001)
    T0 = np.eye(4)
    T0[:3, :3] = np.reshape(gt["cam_R_m2c"], (3, 3))
    T0[:3, 3] = np.asarray(gt["cam_t_m2c"]) * 1e-3
    return img, K, mesh, T0


def test_batched_colour_check_equals_the_written_out_rule_on_a_real_frame():
    from posemotion.pose.scene import render_crop

    img, K, mesh, T0 = _lmo_ape_in_frame_3()
    rng = np.random.default_rng(2)
    poses = [T0]
    for _ in range(11):
        T = T0.copy()
        T[:3, 3] += rng.normal(0, 0.05, 3)
        poses.append(T)
    off_image = np.eye(4)
    off_image[:3, 3] = [5.0, 0.0, 1.0]
    poses.append(off_image)
    got = _core.color_agreements(mesh.renderer, np.array(poses), K, img, threads=2)
    want = [_color_reference(img, render_crop(mesh, T, K, (640, 480), color=True)) for T in poses]
    np.testing.assert_array_equal(got, want)
    assert len(set(got[:-1])) > 3 and got[-1] == 0.0  # the poses see different pixels; off the image: nothing
    np.testing.assert_array_equal(_core.color_agreements(mesh.renderer, np.array(poses), K, img, threads=1), got)
    with pytest.raises(ValueError, match="color"):
        _core.color_agreements(mesh.renderer, np.array(poses), K, img[..., 0])
    with pytest.raises(ValueError, match="samples"):
        _core.color_agreements(mesh.renderer, np.array(poses), K, img, samples=0)
    # at half resolution the samples move by a pixel or so: the agreement barely changes
    half = _core.color_agreements(mesh.renderer, np.array(poses), K, img, resolution=0.5)
    assert np.abs(half - got).mean() < 0.05 and half[-1] == 0.0
    for bad in (0.0, 1.5, float("nan")):
        with pytest.raises(ValueError, match="resolution"):
            _core.color_agreements(mesh.renderer, np.array(poses), K, img, resolution=bad)


def test_colour_sample_bank_agrees_with_rendering_every_hypothesis():
    """Hypotheses of a template set learnt at the true pose, moved across the image, rolled
    about the viewing ray and pushed back: the bank's samples (taken once) give about what a
    render at each hypothesis gives."""
    from posemotion.geometry import rodrigues

    img, K, mesh, T0 = _lmo_ape_in_frame_3()
    rng = np.random.default_rng(4)
    poses = [T0]
    for _ in range(15):
        R = np.eye(4)
        R[:3, :3] = rodrigues([0.0, 0.0, 1.0], rng.uniform(-0.8, 0.8))  # a roll about the optical axis
        T = R @ T0
        T[:3, 3] += [rng.normal(0, 0.05), rng.normal(0, 0.05), rng.uniform(0, 0.3)]
        poses.append(T)
    n = len(poses)
    bank = _core.ColorSampleBank(mesh.renderer)
    ids, T_train, K_train = np.zeros(n, np.int64), np.repeat(T0[None], n, 0), np.repeat(K[None], n, 0)
    got = bank.agreements(ids, T_train, K_train, np.array(poses), K, img, threads=2)
    want = _core.color_agreements(mesh.renderer, np.array(poses), K, img)
    assert len(bank) == 1 and got.shape == (n,)
    assert np.abs(got - want).max() < 0.1 and np.abs(got - want).mean() < 0.04, (got, want)
    assert np.corrcoef(got, want)[0, 1] > 0.9 and got.std() > 0.05  # it follows the pose, not a constant
    np.testing.assert_array_equal(bank.agreements(ids, T_train, K_train, np.array(poses), K, img, threads=1), got)
    with pytest.raises(ValueError, match="K_train"):
        bank.agreements(ids, T_train, K_train[:, :2], np.array(poses), K, img)
    with pytest.raises(ValueError, match="one of each per hypothesis"):
        bank.agreements(ids[:3], T_train, K_train, np.array(poses), K, img)
    with pytest.raises(ValueError, match="color"):
        bank.agreements(ids, T_train, K_train, np.array(poses), K, img[..., 0])
    with pytest.raises(ValueError, match="samples"):
        _core.ColorSampleBank(mesh.renderer, samples=0)
    with pytest.raises(ValueError, match="template_ids: expected an"):
        bank.agreements(ids + 0.5, T_train, K_train, np.array(poses), K, img)
    with pytest.raises(ValueError, match=r"K_train\[0\]: intrinsics"):
        bank.agreements(ids, T_train, np.full_like(K_train, np.inf), np.array(poses), K, img)
    with pytest.raises(ValueError, match="T_train: pose 0"):
        bank.agreements(ids, np.full_like(T_train, np.nan), K_train, np.array(poses), K, img)


def test_scene_alignment_is_the_absolute_cosine_to_the_scene_orientation():
    from posemotion.pose.scene import Scene

    rng = np.random.default_rng(6)
    img = rng.integers(0, 256, (60, 80, 3), dtype=np.uint8)
    scene = Scene(img, None, np.array([[500.0, 0, 40], [0, 500, 30], [0, 0, 1]]))
    A = _core.gradient_angle_image(img, 10.0)
    px = np.stack([rng.integers(-5, 85, 400), rng.integers(-5, 65, 400)], 1)
    theta = rng.uniform(-np.pi, np.pi, 400)
    got = scene.alignment_at(theta, px)
    inside = (px[:, 0] >= 0) & (px[:, 0] < 80) & (px[:, 1] >= 0) & (px[:, 1] < 60)
    want = np.full(400, np.nan)
    want[inside] = np.abs(np.cos(theta[inside] - A[px[inside, 1], px[inside, 0]]))
    np.testing.assert_array_equal(np.isnan(got), np.isnan(want))
    assert np.isfinite(want).sum() > 200
    np.testing.assert_allclose(got[np.isfinite(want)], want[np.isfinite(want)], atol=1e-3)


def test_depth_refinement_finds_a_displaced_ape_again_and_names_bad_input():
    """The LM-O ape rendered into a depth frame in front of a wall: displaced starts come back
    to the rendered pose; one call for many poses gives what one call each gives."""
    from posemotion.geometry import rodrigues, rotation_angle_deg
    from posemotion.render import render

    _, K, mesh, T0 = _lmo_ape_in_frame_3()
    r = render(mesh, T0, K, (640, 480), normals=False, color=False)
    depth = np.where(r.mask, r.depth_mm, np.uint16(1400)).astype(np.uint16)
    rng = np.random.default_rng(5)
    starts = []
    for _ in range(8):
        T = T0.copy()
        axis = rng.normal(size=3)
        T[:3, :3] = rodrigues(axis / np.linalg.norm(axis), np.radians(4.0)) @ T0[:3, :3]
        T[:3, 3] += rng.normal(0, 0.004, 3)
        starts.append(T)
    args = (mesh.renderer, mesh.renderer, np.array(starts), K, depth, 0.008, 0.01)
    got = _core.refine_depth(*args, max_turn_deg=45.0, threads=2)
    assert got["icp_accepted"].all() and (got["depth_fraction"] > 0.9).all(), got
    for T in got["T_cam_obj"]:
        assert np.linalg.norm(T[:3, 3] - T0[:3, 3]) < 2e-3 and rotation_angle_deg(T, T0) < 1.5
    one = [_core.refine_depth(*args[:2], T[None], *args[3:], max_turn_deg=45.0) for T in starts]
    np.testing.assert_array_equal(np.array([o["T_cam_obj"][0] for o in one]), got["T_cam_obj"])
    np.testing.assert_array_equal([o["depth_fraction"][0] for o in one], got["depth_fraction"])
    with pytest.raises(ValueError, match="depth: expected a non-empty HxW uint16"):
        _core.refine_depth(*args[:4], depth.astype(np.float32), 0.008, 0.01)
    with pytest.raises(ValueError, match="T_cam_obj"):
        _core.refine_depth(mesh.renderer, mesh.renderer, np.array(starts)[:, :3], K, depth, 0.008, 0.01)
    with pytest.raises(ValueError, match="tolerance"):
        _core.refine_depth(*args[:5], -1.0, 0.01)
    with pytest.raises(ValueError, match="gate_schedule"):
        _core.refine_depth(*args, gate_schedule=[1.0, float("nan")])
    with pytest.raises(ValueError, match="max_turn_deg"):
        _core.refine_depth(*args, max_turn_deg=0.0)
    with pytest.raises(ValueError, match="K"):
        _core.refine_depth(*args[:3], np.zeros((3, 3)), depth, 0.008, 0.01)
    bad = np.array(starts)
    bad[2, 0, 3] = np.nan
    with pytest.raises(ValueError, match="T_cam_obj"):
        _core.refine_depth(mesh.renderer, mesh.renderer, bad, K, depth, 0.008, 0.01)
    seen = _core.visible_model_points(mesh.renderer, T0, K, (640, 480), depth, 0.008, 500)
    assert seen.shape == (500, 3) and np.abs(seen).max() < 0.6 * mesh.diameter
    with pytest.raises(ValueError, match="depth: expected an HxW uint16 image"):
        _core.visible_model_points(mesh.renderer, T0, K, (320, 240), depth)
