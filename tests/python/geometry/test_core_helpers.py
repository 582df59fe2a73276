"""The thin C++ helpers of _core that replace numpy code: projection, rotation angles,
hue/saturation, mask dilation and nearest distances."""

import numpy as np
import pytest

from posemotion import _core

K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])


def _rot(axis, angle):
    return _core.rodrigues(np.asarray(axis, float) / np.linalg.norm(axis), angle)


def test_project_then_backproject_round_trip():
    rng = np.random.default_rng(0)
    T = np.eye(4)
    T[:3, :3] = _rot([0.3, -1.0, 0.2], 0.6)
    T[:3, 3] = [0.02, -0.01, 0.7]
    P = rng.uniform(-0.1, 0.1, (100, 3))
    uv = _core.project_points(P, T, K)
    assert uv.shape == (100, 2) and uv.dtype == np.float64
    cam = P @ T[:3, :3].T + T[:3, 3]
    np.testing.assert_allclose(uv[:, 0], K[0, 0] * cam[:, 0] / cam[:, 2] + K[0, 2], rtol=1e-12)
    back = _core.backproject_pixels(uv, cam[:, 2], K)
    np.testing.assert_allclose(back, cam, atol=1e-12)
    behind = _core.project_points([[0, 0, -1.0], [0, 0, 0]], np.eye(4), K)
    assert np.isnan(behind).all()


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: _core.project_points(np.zeros((3, 2)), np.eye(4), K), r"points: expected an \(N, 3\)"),
        (lambda: _core.project_points([[0, 0, np.nan]], np.eye(4), K), "points: expected finite"),
        (lambda: _core.project_points(np.zeros((1, 3)), np.eye(3), K), "T_cam_obj: expected a 4x4"),
        (lambda: _core.project_points(np.zeros((1, 3)), np.eye(4), np.diag([-1.0, 1, 1])), "K: focal"),
        (lambda: _core.backproject_pixels(np.zeros((2, 2)), np.ones(3), K), r"z: expected an \(N,\)"),
        (lambda: _core.backproject_pixels(np.zeros((1, 2)), [np.inf], K), "z: expected finite"),
        (lambda: _core.rotation_angle(np.eye(2), np.eye(3)), "R_a: expected a 3x3 rotation or a 4x4 pose"),
        (lambda: _core.rotation_angle(np.eye(3), 2 * np.eye(3)), "R_b"),
        (lambda: _core.rotation_angles(np.eye(3), np.eye(3)), r"R_a: expected an \(N, 3, 3\)"),
        (lambda: _core.rotation_angles(np.stack([np.eye(3), -np.eye(3)]), np.eye(3)), r"R_a\[1\]"),
        (lambda: _core.rotation_angles(np.stack([np.eye(3)] * 2), np.stack([np.eye(3)] * 3)), "R_b: expected 2"),
        (lambda: _core.rgb_to_hue_saturation(np.zeros((4, 3))), r"rgb: expected an \(N, 3\) uint8"),
        (lambda: _core.dilate_mask(np.zeros((4, 4), np.float32), 1), "mask: expected an HxW bool or uint8"),
        (lambda: _core.dilate_mask(np.zeros((4, 4), bool), -1), "radius"),
        (lambda: _core.max_filter(np.zeros((4, 4), np.float32), 1), "image: expected an HxW float64"),
        (lambda: _core.max_filter(np.zeros((4, 4, 1)), 1), "image: expected an HxW float64"),
        (lambda: _core.max_filter(np.zeros((4, 4)), -2), "radius"),
        (lambda: _core.nearest_distances(np.zeros((4, 2)), np.zeros((4, 3))), "query"),
    ],
)
def test_bad_input_raises_value_error(call, message):
    with pytest.raises(ValueError, match=message):
        call()


def test_rotation_angle_accepts_rotations_and_poses_and_is_accurate_near_zero_and_pi():
    Ra = _rot([1, 2, 3], 0.4)
    for angle in (1e-9, 1e-4, 1.0, np.pi - 1e-7, np.pi):
        Rb = Ra @ _rot([-0.2, 0.9, 0.1], angle)
        H = np.eye(4)
        H[:3, :3] = Rb
        H[:3, 3] = [1, 2, 3]
        assert _core.rotation_angle(Ra, Rb) == pytest.approx(angle, rel=1e-6, abs=1e-12)
        assert _core.rotation_angle(Ra, H) == pytest.approx(angle, rel=1e-6, abs=1e-12)
    rng = np.random.default_rng(1)
    angles = rng.uniform(0, np.pi, 50)
    Ra_n = np.stack([_rot(rng.normal(size=3), a) for a in rng.uniform(0, np.pi, 50)])
    Rb_n = np.stack([R @ _rot(rng.normal(size=3), a) for R, a in zip(Ra_n, angles)])
    np.testing.assert_allclose(_core.rotation_angles(Ra_n, Rb_n), angles, atol=1e-10)
    one = _core.rotation_angles(Ra_n, np.eye(3))
    np.testing.assert_allclose(one, [_core.rotation_angle(R, np.eye(3)) for R in Ra_n], atol=1e-15)
    assert _core.rotation_angles(np.zeros((0, 3, 3)), np.eye(3)).shape == (0,)


def test_hue_saturation_match_the_numpy_formula_on_the_16_cubed_grid():
    levels = np.arange(16) * 17
    rgb = np.stack(np.meshgrid(levels, levels, levels, indexing="ij"), -1).reshape(-1, 3).astype(np.uint8)
    hue, sat = _core.rgb_to_hue_saturation(rgb)
    assert hue.dtype == np.float64 and sat.dtype == np.float64 and hue.shape == (len(rgb),)
    assert (hue >= 0).all() and (hue < 360).all() and (sat >= 0).all() and (sat <= 1).all()
    # The numpy version this replaces.
    c = rgb.astype(np.float64) / 255.0
    r, g, b = c[:, 0], c[:, 1], c[:, 2]
    mx, mn = c.max(1), c.min(1)
    delta = mx - mn
    ref_sat = np.where(mx > 0, delta / np.where(mx > 0, mx, 1), 0.0)
    d = np.where(delta > 0, delta, 1)
    ref_hue = np.where(
        mx == r, 60 * (((g - b) / d) % 6), np.where(mx == g, 60 * ((b - r) / d + 2), 60 * ((r - g) / d + 4))
    )
    np.testing.assert_allclose(sat, ref_sat, atol=1e-4)
    chroma = delta > 0
    diff = np.abs(hue[chroma] - ref_hue[chroma]) % 360
    assert np.minimum(diff, 360 - diff).max() < 1e-4
    assert (hue[~chroma] == 0).all()
    empty = _core.rgb_to_hue_saturation(np.zeros((0, 3), np.uint8))
    assert empty[0].shape == (0,) and empty[1].shape == (0,)


def _dilate_reference(mask, r):
    H, W = mask.shape
    out = np.zeros_like(mask)
    for y, x in zip(*np.nonzero(mask)):
        out[max(0, y - r) : min(H, y + r + 1), max(0, x - r) : min(W, x + r + 1)] = True
    return out


def test_dilate_mask_is_a_square_dilation_with_false_outside():
    rng = np.random.default_rng(2)
    mask = rng.random((37, 53)) < 0.02
    mask[0, 0] = mask[-1, 20] = True
    for r in (1, 2, 5, 100):
        out = _core.dilate_mask(mask, r)
        assert out.dtype == np.bool_ and out.shape == mask.shape
        np.testing.assert_array_equal(out, _dilate_reference(mask, r))
    as_u8 = mask.astype(np.uint8) * 7
    np.testing.assert_array_equal(_core.dilate_mask(as_u8, 3), _dilate_reference(mask, 3))
    same = _core.dilate_mask(mask, 0)
    np.testing.assert_array_equal(same, mask)
    assert same is not mask
    assert not _core.dilate_mask(np.zeros((5, 5), bool), 2).any()
    assert _core.dilate_mask(np.zeros((0, 4), bool), 2).shape == (0, 4)


def test_nearest_distances_match_brute_force():
    rng = np.random.default_rng(3)
    P = rng.uniform(-1, 1, (500, 3))
    Q = rng.uniform(-1.5, 1.5, (200, 3))
    brute = np.sqrt(((Q[:, None, :] - P[None, :, :]) ** 2).sum(-1)).min(1)
    for threads in (0, 1, 2):
        np.testing.assert_allclose(_core.nearest_distances(Q, P, num_threads=threads), brute, atol=1e-14)
    assert np.isinf(_core.nearest_distances(Q[:3], np.zeros((0, 3)))).all()


def test_thread_counts_up_to_the_maximum_are_capped_to_the_work_and_beyond_it_refused():
    P = np.random.default_rng(9).normal(size=(300, 3))
    np.testing.assert_array_equal(_core.nearest_distances(P, P, num_threads=_core.MAX_THREADS), np.zeros(300))
    assert _core.icp(P, P, np.eye(4), num_threads=_core.MAX_THREADS).converged
    for bad in (_core.MAX_THREADS + 1, 100000, -1):
        with pytest.raises(ValueError, match=r"num_threads: expected 0 \(one per core\) to 1024"):
            _core.nearest_distances(P, P, num_threads=bad)
        with pytest.raises(ValueError, match="num_threads"):
            _core.icp(P, P, np.eye(4), num_threads=bad)
        with pytest.raises(ValueError, match="num_threads"):
            _core.estimate_normals_knn(P, num_threads=bad)
        with pytest.raises(ValueError, match="num_threads"):
            _core.estimate_covariances(P, num_threads=bad)


def test_max_filter_is_the_maximum_over_the_square_and_ignores_outside_pixels():
    rng = np.random.default_rng(2)
    a = rng.normal(size=(23, 31))
    for r in (0, 1, 3):
        want = np.full_like(a, -np.inf)
        for dy in range(-r, r + 1):
            for dx in range(-r, r + 1):
                shifted = np.full_like(a, -np.inf)
                ys, xs = slice(max(dy, 0), a.shape[0] + min(dy, 0)), slice(max(dx, 0), a.shape[1] + min(dx, 0))
                yd, xd = slice(max(-dy, 0), a.shape[0] + min(-dy, 0)), slice(max(-dx, 0), a.shape[1] + min(-dx, 0))
                shifted[yd, xd] = a[ys, xs]
                want = np.maximum(want, shifted)
        np.testing.assert_array_equal(_core.max_filter(a, r), want)
    assert _core.max_filter(np.zeros((0, 5)), 2).shape == (0, 5)
