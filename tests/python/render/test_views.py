"""pm.sample_views: the poses, their conventions (up, elevation, in-plane) and errors."""

import math

import numpy as np
import pytest

import posemotion as pm


def test_issue_example_shape_and_rigidity():
    views = pm.sample_views(n=1000, radius=0.6, elevation=(0.0, 90.0), inplane=range(-45, 46, 15))
    assert views.shape == (1000 * 7, 4, 4) and views.dtype == np.float64
    R = views[:, :3, :3]
    np.testing.assert_allclose(R @ R.transpose(0, 2, 1), np.broadcast_to(np.eye(3), R.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(R), 1.0, atol=1e-12)
    # the object origin is on the optical axis at the radius
    np.testing.assert_allclose(views[:, :3, 3], np.broadcast_to([0, 0, 0.6], (7000, 3)), atol=1e-12)
    for T in views[::97]:
        pm.validate_pose(T)


def test_info_elevation_band_and_camera_positions():
    poses, info = pm.sample_views(n=300, radius=[0.4, 0.8], elevation=(20.0, 60.0), inplane=[0, 30], return_info=True)
    assert len(poses) == 300 * 2 * 2
    assert info.elevation_deg.min() >= 20.0 and info.elevation_deg.max() <= 60.0
    # camera centre in the object frame: -R^T t, at radius * direction
    centres = -np.einsum("nji,nj->ni", poses[:, :3, :3], poses[:, :3, 3])
    np.testing.assert_allclose(centres, info.radius[:, None] * info.directions[info.direction_index], atol=1e-12)
    np.testing.assert_array_equal(np.unique(info.inplane_deg), [0.0, 30.0])
    np.testing.assert_allclose(np.degrees(np.arcsin(centres[:, 2] / info.radius)), info.elevation_deg, atol=1e-9)


def test_object_up_is_image_up_and_inplane_turns_clockwise():
    poses = pm.sample_views(n=50, radius=0.5, elevation=(0.0, 80.0), inplane=[0.0, 20.0])
    K = np.array([[500.0, 0, 320], [0, 500, 240], [0, 0, 1]])

    def project(T, p):
        c = T[:3, :3] @ p + T[:3, 3]
        return (K @ (c / c[2]))[:2]

    for T0, T1 in zip(poses[0::2], poses[1::2]):
        top = project(T0, np.array([0, 0, 0.05]))
        assert abs(top[0] - 320) < 1e-9 and top[1] < 240  # +z straight up in the image
        a = np.radians(20.0)
        Rz = np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1]])
        np.testing.assert_allclose(T1[:3, :3], Rz @ T0[:3, :3], atol=1e-12)
        top1 = project(T1, np.array([0, 0, 0.05]))
        assert top1[0] > 320  # the top turned clockwise (to the right)


def test_icosahedron_sphere_and_hemisphere():
    full = pm.sample_views(None, method="icosahedron", subdivisions=2, elevation=(-90, 90))
    assert len(full) == 162
    top = pm.sample_views(None, method="icosahedron", subdivisions=2)
    bottom = pm.sample_views(None, method="icosahedron", subdivisions=2, elevation=(-90, 0))
    equator = pm.sample_views(None, method="icosahedron", subdivisions=2, elevation=(0, 0))
    assert len(top) + len(bottom) - len(equator) == 162
    assert len(pm.sample_views(None, method="icosahedron", subdivisions=3, elevation=(-90, 90))) == 642


def test_render_of_sampled_views_centres_the_object():
    mesh = pm.Mesh.load(pm.__path__[0] + "/data/bearing_rgbd/lagergehaeuse.ply", scale=0.001)
    K = np.array([[600.0, 0, 319.5], [0, 600, 239.5], [0, 0, 1]])
    for T in pm.sample_views(n=6, radius=0.5):
        r = pm.render(mesh, T, K, normals=False, color=False)
        ys, xs = np.nonzero(r.mask)
        assert len(xs) > 500
        assert abs(xs.mean() - 319.5) < 40 and abs(ys.mean() - 239.5) < 40


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(n=0), "n:"),
        (dict(n=10, radius=-0.5), "radius"),
        (dict(n=10, radius=[]), "radius"),
        (dict(n=10, elevation=(60, 10)), "elevation"),
        (dict(n=10, elevation=(0, 120)), "elevation"),
        (dict(n=10, elevation=5), "elevation"),
        (dict(n=10, inplane=[float("nan")]), "inplane"),
        (dict(n=10, method="grid"), "method"),
        (dict(n=10, method="icosahedron"), "n:"),
        (dict(n=None, method="icosahedron", subdivisions=12), "subdivisions"),
        (dict(n=10, subdivisions=2), "subdivisions"),
    ],
)
def test_bad_arguments(kwargs, message):
    with pytest.raises(ValueError, match=message):
        pm.sample_views(**kwargs)
