"""ICP and the point-set helpers take Open3D and trimesh point clouds as well as arrays."""

import numpy as np
import pytest
from bunny_data import DATA, T_common

import posemotion as pm
from posemotion.io.interop import cloud_points_and_normals, is_open3d_cloud

o3d = pytest.importorskip("open3d")


@pytest.fixture(scope="module")
def scans():
    src = pm.read_point_cloud(str(DATA / "bun045.ply")).points
    tgt = pm.read_point_cloud(str(DATA / "bun000.ply")).points
    T_gt = np.linalg.inv(T_common("bun000.ply")) @ T_common("bun045.ply")
    return src, tgt, T_gt


def _legacy(points, normals=None):
    cloud = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(points))
    if normals is not None:
        cloud.normals = o3d.utility.Vector3dVector(normals)
    return cloud


def test_open3d_clouds_give_the_same_registration_as_arrays(scans):
    src, tgt, T_gt = scans
    normals = pm.estimate_normals(tgt, 20)
    ref = pm.icp(src, tgt, T_gt, target_normals=normals, max_distance=0.01)
    got = pm.icp(_legacy(src), _legacy(tgt, normals), T_gt, max_distance=0.01)  # the cloud's normals
    np.testing.assert_array_equal(got.T_target_source, ref.T_target_source)
    assert (got.iterations, got.rmse) == (ref.iterations, ref.rmse)
    # without normals on the cloud, they are estimated as for a bare array
    bare = pm.icp(_legacy(src), _legacy(tgt), T_gt, max_distance=0.01)
    np.testing.assert_array_equal(bare.T_target_source, pm.icp(src, tgt, T_gt, max_distance=0.01).T_target_source)


def test_explicit_normals_win_over_the_clouds(scans):
    src, tgt, T_gt = scans
    normals = pm.estimate_normals(tgt, 20)
    flipped = _legacy(tgt, -normals)  # point-to-plane residuals do not depend on the sign
    a = pm.icp(src, flipped, T_gt, target_normals=normals, max_distance=0.01, method="symmetric")
    b = pm.icp(src, tgt, T_gt, target_normals=normals, max_distance=0.01, method="symmetric")
    np.testing.assert_array_equal(a.T_target_source, b.T_target_source)


def test_tensor_clouds_and_the_helpers(scans):
    src, tgt, _ = scans
    tcloud = o3d.t.geometry.PointCloud(o3d.core.Tensor(tgt.astype(np.float32)))
    assert is_open3d_cloud(tcloud) and is_open3d_cloud(_legacy(tgt))
    pts, normals = cloud_points_and_normals(tcloud, "target")
    assert pts.dtype == np.float64 and normals is None
    np.testing.assert_array_equal(pts, tgt.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(pm.voxel_downsample(_legacy(tgt), 0.005), pm.voxel_downsample(tgt, 0.005))
    np.testing.assert_array_equal(pm.estimate_normals(_legacy(tgt), 10), pm.estimate_normals(tgt, 10))
    np.testing.assert_array_equal(pm.estimate_covariances(_legacy(src)), pm.estimate_covariances(src))
    res = pm.icp_multiscale(_legacy(src), _legacy(tgt, pm.estimate_normals(tgt, 20)), np.eye(4))
    assert res.fitness > 0.5


def test_other_open3d_geometry_is_refused():
    mesh = o3d.geometry.TriangleMesh.create_box()
    with pytest.raises(ValueError, match="source: expected an Open3D PointCloud"):
        pm.icp(mesh, np.zeros((10, 3)))


def test_trimesh_point_clouds(scans):
    trimesh = pytest.importorskip("trimesh")
    src, tgt, T_gt = scans
    ref = pm.icp(src, tgt, T_gt, max_distance=0.01)
    got = pm.icp(trimesh.PointCloud(src), trimesh.PointCloud(tgt), T_gt, max_distance=0.01)
    np.testing.assert_array_equal(got.T_target_source, ref.T_target_source)
