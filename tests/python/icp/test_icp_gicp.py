"""Generalized ICP (method="gicp") through the Python API: the PCL bun0/bun4 pair, covariances
given or estimated, and bad input."""

import numpy as np
import pytest
from bunny_data import DATA, T_common, errors, perturbations  # tests/python/bunny_data.py

import posemotion as pm


@pytest.fixture(scope="module")
def pair():
    b0 = pm.read_point_cloud(str(DATA / "bun0.pcd")).points
    b4 = pm.read_point_cloud(str(DATA / "bun4.pcd")).points
    T_file = np.loadtxt(DATA / "bun0_to_bun4_groundtruth.txt")
    T_conf = np.linalg.inv(T_common("bun045.ply")) @ T_common("bun000.ply")
    return b0, b4, T_file, T_conf


def test_pcl_pair_within_quarter_degree_and_half_millimetre_of_bun_conf(pair):
    # Issue 7: bun0 -> bun4 from 5 starts 10 deg + 1 cm away. The truth is bun.conf's
    # T_bun045_bun000 (the file's matrix is 0.78 deg off it, see tests/data/README.md).
    b0, b4, T_file, T_conf = pair
    for T0 in perturbations(T_file, b0, np.radians(10), 0.01, 5, seed=11):
        res = pm.icp(
            b0,
            b4,
            T0,
            method="gicp",
            max_iterations=100,
            max_distance=0.01,
            covariance_neighbours=5,
            rotation_tolerance=1e-8,
            translation_tolerance=1e-8,
        )
        rot, trans = errors(res.T_target_source, T_conf)
        assert rot < 0.25 and trans < 0.0005, (rot, trans, res)
        assert res.converged and res.fitness > 0.7, res


def test_estimated_covariances_are_planes_and_given_ones_are_used(pair):
    b0, b4, T_file, _ = pair
    cs, ct = pm.estimate_covariances(b0, 5), pm.estimate_covariances(b4, 5)
    assert cs.shape == (len(b0), 3, 3) and cs.dtype == np.float64
    w = np.linalg.eigvalsh(cs)
    np.testing.assert_allclose(w, np.broadcast_to([1e-3, 1.0, 1.0], w.shape), atol=1e-9)
    # The smallest eigenvector is the PCA normal of the same neighbourhood.
    n = pm.estimate_normals(b0, 5)
    np.testing.assert_allclose(np.einsum("ni,nij,nj->n", n, cs, n), 1e-3, atol=1e-9)
    a = pm.icp(b0, b4, T_file, method="gicp", max_distance=0.01, covariance_neighbours=5)
    b = pm.icp(b0, b4, T_file, method="gicp", max_distance=0.01, source_covariances=cs, target_covariances=ct)
    np.testing.assert_array_equal(a.T_target_source, b.T_target_source)
    c = pm.icp(
        b0,
        b4,
        T_file,
        method="gicp",
        max_distance=0.01,
        source_covariances=cs,
        target_covariances=np.broadcast_to(np.eye(3), ct.shape),
    )
    assert not np.array_equal(a.T_target_source, c.T_target_source)


def test_exact_recovery_on_synthetic_data():
    tgt = pm.voxel_downsample(pm.read_point_cloud(str(DATA / "bun000.ply")).points, 0.003)
    a = np.array([1.0, -2.0, 0.5]) / np.linalg.norm([1.0, -2.0, 0.5])
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    T = np.eye(4)
    T[:3, :3] = np.eye(3) + np.sin(0.12) * K + (1 - np.cos(0.12)) * K @ K
    T[:3, 3] = [0.004, 0.003, -0.002]
    src = (tgt - T[:3, 3]) @ T[:3, :3]  # src = T^-1 tgt
    res = pm.icp(src, tgt, np.eye(4), method="gicp", max_iterations=50, max_distance=0.02)
    rot, trans = errors(res.T_target_source, T)
    assert res.converged and rot < 1e-4 and trans < 1e-6, (rot, trans, res)
    assert res.fitness == 1.0 and res.rmse < 1e-6


def test_bad_input_is_a_value_error_naming_the_argument(pair):
    b0, b4, T_file, _ = pair
    cov = pm.estimate_covariances(b0, 5)
    with pytest.raises(ValueError, match="method:.*'gicp'"):
        pm.icp(b0, b4, T_file, method="generalized")
    with pytest.raises(ValueError, match=r"source_covariances: expected an \(N, 3, 3\) array"):
        pm.icp(b0, b4, T_file, method="gicp", source_covariances=np.zeros((len(b0), 3)))
    with pytest.raises(ValueError, match="target_covariances: expected 3.. 3x3 covariances"):
        pm.icp(b0, b4, T_file, method="gicp", target_covariances=cov)
    bad = cov.copy()
    bad[2, 0, 1] += 1.0
    with pytest.raises(ValueError, match="source_covariances: covariance 2 is not symmetric"):
        pm.icp(b0, b4, T_file, method="gicp", source_covariances=bad)
    bad = cov.copy()
    bad[3] = -np.eye(3)
    with pytest.raises(ValueError, match="source_covariances: covariance 3 is not positive definite"):
        pm.icp(b0, b4, T_file, method="gicp", source_covariances=bad)
    bad[3, 0, 0] = np.nan
    with pytest.raises(ValueError, match="source_covariances: covariance 3 is not finite"):
        pm.icp(b0, b4, T_file, method="gicp", source_covariances=bad)
    with pytest.raises(ValueError, match="source_covariances: expected a numeric array"):
        pm.icp(b0, b4, T_file, method="gicp", source_covariances=np.full((len(b0), 3, 3), "x"))
    with pytest.raises(ValueError, match="covariance_neighbours:"):
        pm.icp(b0, b4, T_file, method="gicp", covariance_neighbours=2)
    with pytest.raises(ValueError, match="covariance_epsilon:"):
        pm.icp(b0, b4, T_file, method="gicp", covariance_epsilon=-1.0)
    with pytest.raises(ValueError, match="covariance_neighbours:"):
        pm.estimate_covariances(b0, 2)
    with pytest.raises(ValueError, match="points: point 1 is not finite"):
        pm.estimate_covariances(np.array([[0, 0, 0], [np.nan, 0, 0], [1, 0, 0], [0, 1, 0.0]]), 3)
    K = np.array([[500.0, 0, 5], [0, 500.0, 5], [0, 0, 1]])
    with pytest.raises(ValueError, match="method: 'gicp' is not available for projective ICP"):
        pm.icp_projective(b0, np.ones((10, 10), np.float32), K, np.eye(4), method="gicp")
    far = T_file.copy()
    far[0, 3] += 1.0
    res = pm.icp(b0, b4, far, method="gicp")
    assert not res.converged and res.reason.startswith("too few correspondences")


def test_multiscale_gicp_on_the_full_scans():
    # icp_multiscale passes method="gicp" through and estimates covariances at each level
    # (it must not ask for normals it does not use).
    src = pm.read_point_cloud(str(DATA / "bun045.ply")).points
    tgt = pm.read_point_cloud(str(DATA / "bun000.ply")).points
    T_gt = np.linalg.inv(T_common("bun000.ply")) @ T_common("bun045.ply")
    T0 = perturbations(T_gt, src, np.radians(10), 0.01, 1, seed=3)[0]
    res = pm.icp_multiscale(
        src,
        tgt,
        T0,
        voxel_sizes=(0.004, 0.002),
        max_distances=(0.02, 0.01),
        max_iterations=(30, 30),
        method="gicp",
        covariance_neighbours=10,
    )
    rot, trans = errors(res.T_target_source, T_gt)
    assert rot < 0.25 and trans < 0.0005 and res.converged, (rot, trans, res)
