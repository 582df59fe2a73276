"""ICP and point-set helpers through the Python API (posemotion.icp)."""

import numpy as np
import pytest
from bunny_data import DATA, T_common, errors  # tests/python/bunny_data.py

import posemotion as pm


def perturb(T_gt, source, angle, offset, rng):
    c = (source @ T_gt[:3, :3].T + T_gt[:3, 3]).mean(axis=0)
    a = rng.normal(size=3)
    a /= np.linalg.norm(a)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    d = rng.normal(size=3)
    P = np.eye(4)
    P[:3, :3] = R
    P[:3, 3] = c - R @ c + offset * d / np.linalg.norm(d)
    return P @ T_gt


@pytest.fixture(scope="module")
def bunny():
    src = pm.read_point_cloud(str(DATA / "bun045.ply")).points
    tgt = pm.read_point_cloud(str(DATA / "bun000.ply")).points
    T_gt = np.linalg.inv(T_common("bun000.ply")) @ T_common("bun045.ply")
    return src, tgt, pm.estimate_normals(tgt, 20), T_gt


def test_bun045_onto_bun000_within_quarter_degree_and_half_millimetre(bunny):
    src, tgt, tn, T_gt = bunny
    rng = np.random.default_rng(2024)
    for _ in range(5):
        T0 = perturb(T_gt, src, np.radians(10), 0.01, rng)
        res = pm.icp(
            src, tgt, T_init=T0, method="point_to_plane", target_normals=tn, max_iterations=50, max_distance=0.01
        )
        rot, trans = errors(res.T_target_source, T_gt)
        assert rot < 0.25 and trans < 0.0005, (rot, trans, res)
        assert res.converged and res.iterations <= 50
        assert 0.8 < res.fitness <= 1.0 and 0 < res.rmse < 0.002


def test_result_maps_source_into_target_frame(bunny):
    # Direction check (PCL #3695): applying T_target_source to the source must bring it onto the target.
    src, tgt, tn, T_gt = bunny
    res = pm.icp(src[::4], tgt, T_init=T_gt, target_normals=tn, max_distance=0.005)
    moved = src[::4] @ res.T_target_source[:3, :3].T + res.T_target_source[:3, 3]
    back = pm.icp(moved, tgt, T_init=np.eye(4), target_normals=tn, max_distance=0.005)
    assert errors(back.T_target_source, np.eye(4))[0] < 0.05


def test_symmetric_and_point_to_point_and_multiscale(bunny):
    src, tgt, tn, T_gt = bunny
    T0 = perturb(T_gt, src, np.radians(10), 0.01, np.random.default_rng(1))
    sym = pm.icp(src, tgt, T0, method="symmetric", target_normals=tn, max_distance=0.01)
    assert errors(sym.T_target_source, T_gt)[0] < 0.25
    p2p = pm.icp(src, tgt, T0, method="point_to_point", max_distance=0.01, max_iterations=100)
    assert errors(p2p.T_target_source, T_gt)[0] < 2.0  # point-to-point is the slow, inexact one
    T_far = perturb(T_gt, src, np.radians(30), 0.01, np.random.default_rng(3))
    ms = pm.icp_multiscale(
        src, tgt, T_far, voxel_sizes=(0.006, 0.003, 0.0), max_distances=(0.04, 0.015, 0.01), max_iterations=(40, 30, 30)
    )
    rot, trans = errors(ms.T_target_source, T_gt)
    assert rot < 0.25 and trans < 0.0005, (rot, trans)


def test_pcl_pair_direction_and_accuracy():
    b0 = pm.read_point_cloud(str(DATA / "bun0.pcd"))
    b4 = pm.read_point_cloud(str(DATA / "bun4.pcd"))
    assert b0.normals is not None and b0.normals.shape == (397, 3) and b4.normals is None
    T_file = np.loadtxt(DATA / "bun0_to_bun4_groundtruth.txt")  # = T_bun4_bun0
    T_conf = np.linalg.inv(T_common("bun045.ply")) @ T_common("bun000.ply")
    res = pm.icp(
        b0.points,
        b4.points,
        perturb(T_file, b0.points, np.radians(10), 0.01, np.random.default_rng(0)),
        method="symmetric",
        max_distance=0.01,
        normal_neighbours=10,
    )
    assert errors(res.T_target_source, T_conf)[0] < 0.5
    assert errors(res.T_target_source, T_file)[0] < 1.5


def test_convergence_flag_is_honest(bunny):
    src, tgt, tn, T_gt = bunny
    T0 = perturb(T_gt, src, np.radians(10), 0.01, np.random.default_rng(5))
    res = pm.icp(src, tgt, T0, target_normals=tn, max_iterations=2, max_distance=0.01)
    assert not res.converged and res.reason == "max_iterations reached" and res.iterations == 2
    far = np.eye(4)
    far[0, 3] = 1.0
    res = pm.icp(src, tgt, far, target_normals=tn)
    assert not res.converged and res.reason.startswith("too few correspondences")


def test_depth_to_points_and_normals():
    K = np.array([[100.0, 0, 2], [0, 200.0, 1], [0, 0, 1]])
    depth = np.zeros((4, 5), np.uint16)
    depth[1, 2] = 1000
    depth[3, 4] = 2500
    pts = pm.depth_to_points(depth, K, depth_scale=0.001)
    np.testing.assert_allclose(pts, [[0, 0, 1.0], [0.05, 0.025, 2.5]], atol=1e-12)
    org = pm.depth_to_points(depth, K, organized=True)
    assert org.shape == (4, 5, 3) and np.isnan(org[0, 0]).all()
    metres = pm.depth_to_points(depth.astype(np.float32) / 1000, K)  # float32: metres, scale ignored
    np.testing.assert_allclose(metres, pts, atol=1e-6)
    flat = np.full((20, 30), 800, np.uint16)
    n = pm.estimate_normals(flat, K=np.array([[500.0, 0, 15], [0, 500.0, 10], [0, 0, 1]]))
    assert n.shape == (20, 30, 3)
    np.testing.assert_allclose(n[5, 5], [0, 0, -1], atol=1e-9)
    assert np.isnan(n[0, 0]).all()
    xy = np.stack(np.meshgrid(np.linspace(0, 0.1, 10), np.linspace(0, 0.1, 10)), -1).reshape(-1, 2)
    plane = np.column_stack([xy, np.full(100, 1.0)])
    nk = pm.estimate_normals(plane, k=8)
    np.testing.assert_allclose(nk, np.tile([0, 0, -1.0], (100, 1)), atol=1e-9)


def test_voxel_downsample_and_reader(tmp_path):
    pts = np.array([[0.01, 0.01, 0.01], [0.03, 0.03, 0.03], [0.15, 0, 0]])
    np.testing.assert_allclose(pm.voxel_downsample(pts, 0.1), [[0.02, 0.02, 0.02], [0.15, 0, 0]])
    nrm = np.tile([0, 0, 1.0], (3, 1))
    d, dn = pm.voxel_downsample(pts, 0.1, normals=nrm)
    assert d.shape == dn.shape == (2, 3)
    cloud = pm.read_point_cloud(str(DATA / "bun000.ply"))
    assert cloud.points.shape == (40256, 3) and cloud.normals is None and cloud.colors is None
    bad = tmp_path / "bad.ply"
    bad.write_text(
        "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
        "property float z\nend_header\n1 2 3\n"
    )
    with pytest.raises(ValueError, match="bad.ply"):
        pm.read_point_cloud(str(bad))
    with pytest.raises(ValueError, match="unsupported"):
        pm.read_point_cloud(str(DATA / "bun.conf"))


def test_projective_icp_recovers_pose_from_depth():
    # A depth image of a box-like scene: a tilted plane plus a bump, rendered analytically.
    K = np.array([[525.0, 0, 159.5], [0, 525.0, 119.5], [0, 0, 1]])
    v, u = np.mgrid[0:240, 0:320]
    x = (u - 159.5) / 525.0
    y = (v - 119.5) / 525.0
    z = (
        0.8
        + 0.3 * x
        + 0.05 * np.exp(-((x - 0.05) ** 2 + (y + 0.03) ** 2) / 0.002)
        + 0.04 * np.exp(-((x + 0.1) ** 2 + (y - 0.08) ** 2) / 0.001)
    )
    depth = z.astype(np.float32)
    scene = pm.depth_to_points(depth, K)
    T_true = np.eye(4)
    src = scene[::7]
    a = np.radians(3)
    R = np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])
    T0 = np.eye(4)
    T0[:3, :3] = R
    T0[:3, 3] = [0.005, -0.004, 0.003]
    res = pm.icp_projective(src, depth, K, T0, window=2, max_iterations=40, max_distance=0.03)
    rot, trans = errors(res.T_target_source, T_true)
    assert rot < 0.3 and trans < 0.002, (rot, trans, res)
    # passes: one call with shrinking gates is the same as successive calls
    T, its = T0, 0
    for f in (1.0, 0.5, 0.25):
        step = pm.icp_projective(src, depth, K, T, window=2, max_iterations=2, max_distance=0.03 * f)
        T, its = step.T_target_source, its + step.iterations
    joint = pm.icp_projective(src, depth, K, T0, window=2, max_iterations=2, max_distance=0.03, passes=[1, 0.5, 0.25])
    np.testing.assert_allclose(joint.T_target_source, T, atol=1e-9)
    assert joint.iterations == its and its > 2  # more than one pass ran
    for bad in ([], [1.0, -0.5], [[1.0]], ["a"]):
        with pytest.raises(ValueError, match="passes"):
            pm.icp_projective(src, depth, K, T0, passes=bad)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda s, t: pm.icp(np.empty((0, 3)), t), "source: empty"),
        (lambda s, t: pm.icp(s, np.empty((0, 3))), "target: empty"),
        (lambda s, t: pm.icp(np.where(np.arange(len(s))[:, None] == 3, np.nan, s), t), "source: point 3"),
        (lambda s, t: pm.icp(s[:, :2], t), r"source: expected an \(N, 3\)"),
        (lambda s, t: pm.icp(s, t, T_init=np.eye(3)), "T_init: expected a 4x4"),
        (lambda s, t: pm.icp(s, t, T_init=np.diag([2.0, 1, 1, 1])), "T_init"),
        (lambda s, t: pm.icp(s, t, method="magic"), "method"),
        (lambda s, t: pm.icp(s, t, max_distance=-1), "max_distance"),
        (lambda s, t: pm.icp(s, t, target_normals=np.ones((2, 3))), "target_normals"),
        (lambda s, t: pm.icp(s, t, kernel="l3"), "kernel"),
        (lambda s, t: pm.icp(s, t, num_threads=-2), "num_threads"),
        (lambda s, t: pm.icp(s.astype(str), t), "source: expected a numeric"),
        (lambda s, t: pm.depth_to_points(np.zeros((4, 4), np.uint8), np.eye(3)), "depth: expected dtype"),
        (lambda s, t: pm.depth_to_points(np.zeros((4, 4, 3), np.uint16), np.eye(3)), "depth: expected a non-empty HxW"),
        (lambda s, t: pm.depth_to_points(np.zeros((4, 4), np.uint16), np.zeros((3, 3))), "K:"),
        (lambda s, t: pm.depth_to_points(np.zeros((4, 4), np.uint16), np.eye(3), depth_scale=0), "depth_scale"),
        (lambda s, t: pm.estimate_normals(s, k=1), "k:"),
        (lambda s, t: pm.estimate_normals(np.zeros((5,))), "points_or_depth"),
        (lambda s, t: pm.voxel_downsample(s, -0.1), "voxel_size"),
        (lambda s, t: pm.icp_projective(s, np.zeros((4, 4), np.uint16), np.eye(3), np.eye(4), window=-1), "window"),
    ],
)
def test_bad_input_raises_value_error_naming_the_argument(call, match):
    rng = np.random.default_rng(0)
    s = rng.normal(size=(50, 3)) * 0.01
    t = s + 0.001
    with pytest.raises(ValueError, match=match):
        call(s, t)


def test_normal_angle_rejection(bunny):
    src, tgt, tn, T_gt = bunny
    sub = src[::8]
    sn = pm.estimate_normals(sub, 20)
    # bun045's own normals face its scanner; mapped into bun000's frame they agree with the target's.
    ok = pm.icp(
        sub, tgt, T_gt, target_normals=tn, source_normals=sn, max_normal_angle=np.radians(45), max_distance=0.01
    )
    assert ok.converged and ok.fitness > 0.7
    # Flipped source normals disagree (almost) everywhere: nearly every correspondence is rejected.
    flipped = pm.icp(
        sub, tgt, T_gt, target_normals=tn, source_normals=-sn, max_normal_angle=np.radians(45), max_distance=0.01
    )
    assert flipped.fitness < 0.1 * ok.fitness
