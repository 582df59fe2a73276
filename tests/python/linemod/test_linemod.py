"""posemotion.linemod: the Python face of the LINEMOD detector, on the repository's real frames."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from posemotion import linemod
from posemotion.io import image as imageio

ROOT = Path(__file__).resolve().parents[3]
LINEMOD = ROOT / "tests" / "data" / "linemod_rgbd_frames"
BEARING = ROOT / "python" / "posemotion" / "data" / "bearing_rgbd"
K = np.array([[572.4114, 0, 325.2611], [0, 573.57043, 242.04899], [0, 0, 1]])


def rgb(path: Path) -> np.ndarray:
    return imageio.read_color(path)


def depth(path: Path) -> np.ndarray:
    return imageio.read_depth(path)


def ellipse(shape, cx, cy, ax, ay) -> np.ndarray:
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    return ((xx - cx) / ax) ** 2 + ((yy - cy) / ay) ** 2 <= 1.0


@pytest.fixture(scope="module")
def bearing():
    return rgb(BEARING / "img0.png")


def test_finds_the_trained_view_and_scores_consistently(bearing):
    det = linemod.Detector(modalities=("color_gradient",), T=(5, 8), num_features=63)
    tid = det.add_template("bearing", bearing, ellipse(bearing.shape, 320, 240, 90, 80))
    assert tid == 0 and det.num_templates() == 1 and det.class_ids == ["bearing"]
    info = det.template_info(tid)
    matches = det.match(bearing, threshold=80.0)
    assert matches, "the trained view must be found in its own image"
    m = matches[0]
    assert isinstance(m, linemod.Match)
    assert abs(m.x - info["offset"][0]) <= 3 and abs(m.y - info["offset"][1]) <= 3
    assert m.similarity > 95.0 and m.class_id == "bearing" and m.template_id == tid
    assert (m.width, m.height) == (info["width"], info["height"])
    s = det.similarity(tid, bearing, x=m.x, y=m.y)
    assert s.raw == m.raw and s.similarity == pytest.approx(m.similarity)
    assert m.similarity == pytest.approx(100.0 * m.raw / (8 * len(info["templates"][0]["x"])))
    # An unrelated frame scores lower than the image it was trained on.
    other = rgb(ROOT / "tests" / "data" / "lmo_sample" / "rgb" / "000003.png")
    assert det.similarity(tid, other, x=m.x, y=m.y).similarity < m.similarity - 20


def test_rgbd_three_modalities_and_template_info():
    color, dep = rgb(LINEMOD / "train_rgb.png"), depth(LINEMOD / "train_dep.png")
    mask = imageio.read_color(LINEMOD / "train_mask.png")[..., 0] > 0
    det = linemod.Detector(modalities=linemod.MODALITIES, T=(5, 8), num_features=50)
    pose = np.eye(4)
    pose[2, 3] = 0.9
    tid = det.add_template("obj", color, mask, depth=dep, K=K, T_cam_obj=pose)
    info = det.template_info(tid)
    assert np.allclose(info["T_cam_obj"], pose) and np.allclose(info["K"], K)
    levels = info["templates"]
    assert [t["modality"] for t in levels] == list(linemod.MODALITIES) * 2
    grad = levels[0]
    assert len(grad["x"]) == 50 and grad["angle"].dtype == np.float32
    assert np.all(np.abs(grad["angle"]) <= np.pi + 1e-6)
    assert np.all(levels[1]["depth_mm"] > 0), "depth at normal features"
    matches = det.match(color, depth=dep, K=K, threshold=90.0)
    assert matches and matches[0].similarity > 95.0
    q = det.quantize(color, depth=dep, K=K)
    assert set(q) == set(linemod.MODALITIES)
    for img in q.values():
        assert img.shape == mask.shape and img.dtype == np.uint16
    assert linemod.color_name(3) == "red"


def test_bad_input_raises_value_error_naming_the_argument(bearing):
    det = linemod.Detector()
    mask = ellipse(bearing.shape, 320, 240, 90, 80)
    with pytest.raises(ValueError, match="color"):
        det.match(bearing.astype(np.float32))
    with pytest.raises(ValueError, match="color"):
        det.match(bearing[:, :, 0])
    with pytest.raises(ValueError, match="mask"):
        det.add_template("c", bearing, mask[:100])
    with pytest.raises(ValueError, match="mask"):
        det.add_template("c", bearing, np.zeros(mask.shape, bool))
    with pytest.raises(ValueError, match="mask: only"):
        det.add_template("c", bearing, ellipse(bearing.shape, 10, 10, 2, 2))
    with pytest.raises(ValueError, match="modalities"):
        linemod.Detector(modalities=("color_gradient", "sonar"))
    with pytest.raises(ValueError, match="T"):
        linemod.Detector(T=(5, 0))
    rgbd = linemod.Detector(modalities=("color_gradient", "depth_normal"))
    dep = depth(BEARING / "depth0.png")
    with pytest.raises(ValueError, match="K"):
        rgbd.match(bearing, depth=dep, K=np.eye(2))
    with pytest.raises(ValueError, match="K"):
        rgbd.match(bearing, depth=dep, K=np.diag([-500.0, 500.0, 1.0]))
    with pytest.raises(ValueError, match="depth"):
        rgbd.match(bearing, depth=dep.astype(np.float32), K=K)
    with pytest.raises(ValueError, match="depth"):
        rgbd.match(bearing, K=K)
    with pytest.raises(ValueError, match="T_cam_obj"):
        det.add_template("c", bearing, mask, T_cam_obj=np.diag([1.0, 1.0, -1.0, 1.0]))
    with pytest.raises(ValueError, match="template_id"):
        det.similarity(5, bearing, x=0, y=0)


def test_save_load_round_trip_and_corrupt_files(bearing, tmp_path):
    det = linemod.Detector(num_features=80)
    for k in range(3):
        det.add_template("bearing", bearing, ellipse(bearing.shape, 280 + 40 * k, 240, 90, 80))
    path = tmp_path / "det.pmlm"
    det.save(str(path))
    back = linemod.Detector.load(str(path))
    assert back.num_features == 80 and back.num_templates("bearing") == 3
    a, b = det.match(bearing, threshold=70.0), back.match(bearing, threshold=70.0)
    assert [(m.x, m.y, m.raw, m.template_id) for m in a] == [(m.x, m.y, m.raw, m.template_id) for m in b]
    data = path.read_bytes()
    rng = np.random.default_rng(7)
    for k in range(60):
        bad = bytearray(data)
        if k % 2:
            bad = bad[: int(rng.integers(0, len(data)))]
        else:
            i = int(rng.integers(0, len(data)))
            bad[i] ^= 1 << int(rng.integers(0, 8))
        p = tmp_path / f"bad{k}.pmlm"
        p.write_bytes(bytes(bad))
        with pytest.raises(ValueError):
            linemod.Detector.load(str(p))


def test_online_learning_reports_why(bearing):
    det = linemod.Detector()
    mask = ellipse(bearing.shape, 320, 240, 90, 80)
    r = det.learn("bearing", bearing, mask, t_low=60.0, t_high=90.0)
    assert r.added and r.template_id == 0 and r.reason.startswith("class empty")
    r = det.learn("bearing", bearing, mask, t_low=60.0, t_high=90.0)
    assert not r.added and r.template_id == -1 and "above t_high" in r.reason and r.best_similarity > 90


def test_threads_and_any_image_size(bearing):
    det = linemod.Detector(num_threads=2)
    # Nearest-neighbour upscale to an odd size (721 x 481).
    rows = np.minimum((np.arange(481) * bearing.shape[0] / 481).astype(int), bearing.shape[0] - 1)
    cols = np.minimum((np.arange(721) * bearing.shape[1] / 721).astype(int), bearing.shape[1] - 1)
    big = np.ascontiguousarray(bearing[rows][:, cols])
    det.add_template("bearing", big, ellipse(big.shape, 360, 240, 100, 80))
    m2 = det.match(big, threshold=80.0)
    det.num_threads = 1
    m1 = det.match(big, threshold=80.0)
    assert m1 and [(m.x, m.y, m.raw) for m in m1] == [(m.x, m.y, m.raw) for m in m2]
