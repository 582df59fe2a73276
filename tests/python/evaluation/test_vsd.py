"""VSD on hand-made scenes: rendered boxes and a cylinder whose errors are known (exact pose,
no overlap, occlusion, missing depth, a misalignment along the ray), invariance under the
object's symmetries beside MSSD/MSPD, and the cropped computation against a full-frame
reference written from BOP's definition."""

import numpy as np
import pytest
from _scenes import BOX, BOX_DIAMETER, SIZE, K, box_mesh, cylinder_mesh, depth_of, pose, rot

import posemotion as pm
from posemotion.evaluation import metrics as M
from posemotion.evaluation import vsd as V
from posemotion.render import render

T_GT = pose(rot([1, 0.3, 0], 35) @ rot([0, 0, 1], 20), (0.02, -0.01, 0.6))


def test_exact_pose_is_zero_and_a_pose_without_overlap_is_one():
    depth = depth_of(BOX, T_GT)
    np.testing.assert_array_equal(V.vsd(T_GT, T_GT, BOX, K, depth, BOX_DIAMETER), np.zeros(10))
    far_left = T_GT.copy()
    far_left[0, 3] -= 0.2  # 19 cm sideways at 0.6 m: the silhouettes do not touch
    np.testing.assert_array_equal(V.vsd(far_left, T_GT, BOX, K, depth, BOX_DIAMETER), np.ones(10))
    # Outside the image altogether: still every pixel of the truth is unexplained.
    behind = pose(t=(0.0, 0.0, -1.0))
    np.testing.assert_array_equal(V.vsd(behind, T_GT, BOX, K, depth, BOX_DIAMETER), np.ones(10))


def test_a_shift_along_the_ray_fails_below_its_size_and_passes_above():
    """A fronto-parallel plate moved 10 % of its diameter away (the test depth is missing, so
    everything counts as visible): at tau = 0.05 every pixel is misaligned; from tau = 0.15
    only the pixels the farther, smaller silhouette leaves uncovered cost."""
    plate = box_mesh(0.1, 0.1, 0.002)
    d = float(np.linalg.norm([0.1, 0.1, 0.002]))
    T_gt = pose(t=(0.0, 0.0, 0.5))
    T_est = pose(t=(0.0, 0.0, 0.5 + 0.1 * d))
    e = V.vsd(T_est, T_gt, plate, K, np.zeros((480, 640), np.uint16), d)
    m_gt = render(plate, T_gt, K, SIZE).mask > 0
    m_est = render(plate, T_est, K, SIZE).mask > 0
    assert np.all(m_gt[m_est])  # the farther silhouette lies inside the nearer one
    uncovered = (m_gt.sum() - m_est.sum()) / m_gt.sum()
    assert 0.03 < uncovered < 0.1  # the silhouette shrinks by 0.5 / (0.5 + 0.1 d) per side
    np.testing.assert_allclose(e[:2], [1.0, 1.0])  # |D_est - D_gt| ~ 0.1 d (and up to 0.1003 d off-axis)
    np.testing.assert_allclose(e[2:], uncovered, atol=1e-12)


def test_occlusion_counts_only_the_visible_surface_and_hiding_is_not_rewarded():
    depth = depth_of(BOX, T_GT).copy()
    u_centre = int(round(K[0, 0] * T_GT[0, 3] / T_GT[2, 3] + K[0, 2]))
    depth[:, :u_centre] = 300  # an occluder 30 cm in front covers the left half of the box
    np.testing.assert_array_equal(V.vsd(T_GT, T_GT, BOX, K, depth, BOX_DIAMETER), np.zeros(10))
    # An estimate moved to the left behind the occluder: invisible, so nothing of the truth's
    # visible right half is explained.
    hidden = T_GT.copy()
    hidden[0, 3] -= 0.1
    assert V.vsd(hidden, T_GT, BOX, K, depth, BOX_DIAMETER).min() == 1.0
    # Nothing of the object visible (a wall in front of it): no surface to compare, error 1 as in BOP.
    wall = np.full_like(depth, 300)
    np.testing.assert_array_equal(V.vsd(T_GT, T_GT, BOX, K, wall, BOX_DIAMETER), np.ones(10))
    # With a missing depth image everything is visible: the same estimate overlaps nothing.
    np.testing.assert_array_equal(V.vsd(hidden, T_GT, BOX, K, np.zeros_like(depth), BOX_DIAMETER), np.ones(10))


def test_symmetric_box_vsd_zero_mssd_mspd_zero_only_with_the_symmetry():
    depth = depth_of(BOX, T_GT)
    S = pose(rot([0, 0, 1], 90))  # maps the square box onto itself
    T_est = T_GT @ S
    e = V.vsd(T_est, T_GT, BOX, K, depth, BOX_DIAMETER)
    assert e.max() < 0.005  # same surface: at most a few pixels differ on the silhouette's edge
    X = BOX.vertices
    syms = [S, S @ S, S @ S @ S]
    assert M.mssd(T_est, T_GT, X) > 0.05 and M.mspd(T_est, T_GT, X, K) > 30
    assert M.mssd(T_est, T_GT, X, syms) == pytest.approx(0.0, abs=1e-12)
    assert M.mspd(T_est, T_GT, X, K, syms) == pytest.approx(0.0, abs=1e-9)
    # A turn that is no symmetry of the box is seen by VSD.
    assert V.vsd(T_GT @ pose(rot([0, 0, 1], 30)), T_GT, BOX, K, depth, BOX_DIAMETER).min() > 0.1


def test_cylinder_spin_is_invisible_to_vsd():
    cyl = cylinder_mesh(0.03, 0.1)
    d = float(np.hypot(0.06, 0.1))
    T_gt = pose(rot([1, 0, 0], 60), (0.0, 0.02, 0.5))
    depth = depth_of(cyl, T_gt)
    spun = T_gt @ pose(rot([0, 0, 1], 5 * 360 / 64))
    assert V.vsd(spun, T_gt, cyl, K, depth, d).max() < 0.005
    info = pm.datasets.ModelInfo(1, d, symmetries_continuous=[(np.array([0, 0, 1.0]), np.zeros(3))])
    X = cyl.vertices
    assert M.mssd(spun, T_gt, X) > 0.01  # the rim moves 2 r sin(14 deg) = 1.5 cm
    assert M.mssd(spun, T_gt, X, info.symmetry_transforms()) < 0.01 * d
    tilted = T_gt @ pose(rot([1, 0, 0], 25))
    assert V.vsd(tilted, T_gt, cyl, K, depth, d)[0] > 0.5  # a tilt is seen


def reference_vsd(T_est, T_gt, mesh, depth_mm, diameter, taus, delta_mm=15.0):
    """BOP's vsd() (bop_toolkit pose_error.py, visibility 'bop19', step cost) on full frames."""
    d_est = render(mesh, T_est, K, SIZE, normals=False, color=False).depth.astype(float) * 1e3
    d_gt = render(mesh, T_gt, K, SIZE, normals=False, color=False).depth.astype(float) * 1e3
    v, u = np.mgrid[0:480, 0:640].astype(float)
    # K has no skew: the ray of pixel (u, v) at depth 1 is ((u - cx) / fx, (v - cy) / fy, 1).
    factor = np.sqrt(((u - K[0, 2]) / K[0, 0]) ** 2 + ((v - K[1, 2]) / K[1, 1]) ** 2 + 1)
    dist_test, dist_est, dist_gt = depth_mm * factor, d_est * factor, d_gt * factor
    visib_gt = (dist_gt > 0) & ((dist_gt - dist_test <= delta_mm) | (depth_mm == 0))
    visib_est = (dist_est > 0) & ((dist_est - dist_test <= delta_mm) | (depth_mm == 0))
    visib_est |= visib_gt & (dist_est > 0)
    inter, union = visib_gt & visib_est, visib_gt | visib_est
    if union.sum() == 0:
        return np.ones(len(taus))
    dists = np.abs(dist_gt[inter] - dist_est[inter]) / (1e3 * diameter)
    return np.array([((dists >= tau).sum() + union.sum() - inter.sum()) / union.sum() for tau in taus])


@pytest.mark.parametrize("seed", range(4))
def test_cropped_vsd_equals_the_full_frame_reference(seed):
    rng = np.random.default_rng(seed)
    mesh = cylinder_mesh(0.03, 0.1) if seed % 2 else BOX
    d = float(np.linalg.norm(mesh.vertices.max(axis=0) - mesh.vertices.min(axis=0)))
    T_gt = pose(rot(rng.normal(size=3), rng.uniform(0, 180)), (rng.uniform(-0.05, 0.05), 0.0, 0.55))
    T_est = T_gt @ pose(rot(rng.normal(size=3), rng.uniform(2, 20)), rng.normal(scale=0.01, size=3))
    # A noisy sensor with holes and an occluder.
    depth = depth_of(mesh, T_gt).astype(float)
    depth[depth > 0] += rng.normal(scale=4.0, size=int((depth > 0).sum()))
    depth[rng.random(depth.shape) < 0.05] = 0
    depth[:, 300:330] = 420
    depth = np.clip(np.rint(depth), 0, 65535).astype(np.uint16)
    taus = V.BOP_VSD_TAUS
    got = V.vsd(T_est, T_gt, mesh, K, depth, d, taus)
    want = reference_vsd(T_est, T_gt, mesh, depth, d, taus)
    assert 0 < want.min() and want.max() < 1  # a case with partial agreement
    np.testing.assert_allclose(got, want, atol=2e-3)  # a few edge pixels may raster differently in the crop


def test_bad_input_names_the_argument():
    depth = np.zeros((480, 640), np.uint16)
    with pytest.raises(ValueError, match="depth_mm"):
        V.vsd(T_GT, T_GT, BOX, K, np.zeros((4, 4, 3)), BOX_DIAMETER)
    with pytest.raises(ValueError, match="diameter"):
        V.vsd(T_GT, T_GT, BOX, K, depth, 0.0)
    with pytest.raises(ValueError, match="taus"):
        V.vsd(T_GT, T_GT, BOX, K, depth, BOX_DIAMETER, taus=[-0.1])
    with pytest.raises(ValueError, match="mesh"):
        V.vsd(T_GT, T_GT, BOX.vertices, K, depth, BOX_DIAMETER)
    with pytest.raises(ValueError, match="T_est"):
        V.vsd(np.eye(3), T_GT, BOX, K, depth, BOX_DIAMETER)
