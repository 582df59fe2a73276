"""posemotion.imageio: real files, round trips, and a ValueError for every bad input."""

from pathlib import Path

import numpy as np
import pytest

import posemotion as pm

ROOT = Path(__file__).resolve().parents[3]
LMO_RGB = ROOT / "tests/data/lmo_sample/rgb/000003.png"
DEPTH = ROOT / "tests/data/linemod_rgbd_frames/0000_dep.png"
BEARING = ROOT / "python/posemotion/data/bearing_rgbd"


def test_read_color_is_rgb_uint8():
    rgb = pm.imageio.read_color(LMO_RGB)
    assert rgb.shape == (480, 640, 3) and rgb.dtype == np.uint8
    assert rgb.flags["C_CONTIGUOUS"]


def test_color_round_trip_keeps_rgb_order(tmp_path):
    img = np.zeros((5, 7, 3), np.uint8)
    img[2, 3] = (250, 20, 5)  # red
    img[4, 6] = (0, 0, 255)  # blue
    pm.imageio.write_png(tmp_path / "x.png", img)
    back = pm.imageio.read_color(str(tmp_path / "x.png"))
    np.testing.assert_array_equal(back, img)
    # A non-contiguous view is written as the same picture.
    pm.imageio.write_png(tmp_path / "flip.png", img[:, ::-1])
    np.testing.assert_array_equal(pm.imageio.read_color(tmp_path / "flip.png"), img[:, ::-1])


def test_depth_round_trip_and_real_depth(tmp_path):
    depth = (np.arange(6 * 9, dtype=np.uint16).reshape(6, 9) * 1201).astype(np.uint16)
    pm.imageio.write_png(tmp_path / "d.png", depth)
    np.testing.assert_array_equal(pm.imageio.read_depth(tmp_path / "d.png"), depth)
    real = pm.imageio.read_depth(DEPTH)
    assert real.shape == (480, 640) and real.dtype == np.uint16
    assert 300 < int(real.max()) < 10000  # millimetres of a table-top scene


def test_read_arrays_survive_after_many_reads():
    # The arrays own their OpenCV buffers: values must stay valid after later reads.
    first = pm.imageio.read_depth(DEPTH)
    copy = first.copy()
    for _ in range(5):
        pm.imageio.read_depth(BEARING / "depth0.png")
    np.testing.assert_array_equal(first, copy)


@pytest.mark.parametrize(
    "func, path, message",
    [
        ("read_color", "missing.png", "no such file"),
        ("read_depth", "missing.png", "no such file"),
        ("read_depth", LMO_RGB, "use read_color"),
        ("read_color", DEPTH, "use read_depth"),
    ],
)
def test_read_errors(tmp_path, func, path, message):
    path = tmp_path / path if isinstance(path, str) else path
    with pytest.raises(ValueError, match=message):
        getattr(pm.imageio, func)(path)


def test_corrupt_file_and_bad_path_type(tmp_path):
    (tmp_path / "bad.png").write_bytes(b"\x89PNG\r\n\x1a\n garbage")
    with pytest.raises(ValueError, match="bad.png"):
        pm.imageio.read_color(tmp_path / "bad.png")
    with pytest.raises(ValueError, match="path: expected a file path"):
        pm.imageio.read_color(3)


@pytest.mark.parametrize(
    "image, message",
    [
        (np.zeros((4, 4), np.float32), "float32"),
        (np.zeros((4, 4, 3), np.uint16), "uint16 array of shape \\(4, 4, 3\\)"),
        (np.zeros((4, 4, 4), np.uint8), "HxWx3"),
        (np.zeros((0, 4), np.uint8), "empty"),
        (np.zeros(4, np.uint8), "HxW"),
        ([[1, 2]], "numpy array"),
    ],
)
def test_write_png_rejects_bad_images(tmp_path, image, message):
    with pytest.raises(ValueError, match=message):
        pm.imageio.write_png(tmp_path / "x.png", image)


def test_opencv_yaml_of_the_bearing_frame():
    R = pm.imageio.read_opencv_yaml_matrix(BEARING / "pose0.yml", "rotMat")
    assert R.shape == (3, 3)
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-6)
    p = pm.imageio.read_opencv_yaml_matrix(BEARING / "pose0.yml", "position")
    np.testing.assert_allclose(p, [[1.1237216590527055, 39.25938017126893, 612.6593052358743]])
    fx = pm.imageio.read_opencv_yaml_matrix(BEARING / "linemod_settings.yml", "camera fy")
    assert fx.shape == (1, 1) and fx[0, 0] == pytest.approx(1045.69141)
    with pytest.raises(ValueError, match="no entry 'camera fz'"):
        pm.imageio.read_opencv_yaml_matrix(BEARING / "linemod_settings.yml", "camera fz")
    with pytest.raises(ValueError, match="not numeric"):
        pm.imageio.read_opencv_yaml_matrix(BEARING / "linemod_settings.yml", "model folder")
