"""Detector.save_opencv / load_opencv: cv::linemod's YAML layout, checked against cv2.linemod.

The cv2 side runs in a subprocess (_cv2_linemod.py): the opencv-contrib-python wheel bundles its
own OpenCV next to the system OpenCV that posemotion's extension links. Those tests are skipped
where the wheel (the ``test`` extra) is missing. POSEMOTION_CV2_PYTHON names another interpreter
for the cv2 side (one with another opencv-contrib-python version); it needs only cv2 and numpy.
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from posemotion import linemod
from posemotion.io import image as imageio

ROOT = Path(__file__).resolve().parents[3]
BEARING = ROOT / "python" / "posemotion" / "data" / "bearing_rgbd" / "img0.png"
LMO = ROOT / "tests" / "data" / "lmo_sample" / "rgb" / "000003.png"
LMO_OTHER = ROOT / "tests" / "data" / "lmo_sample" / "rgb" / "000494.png"
K = np.array([[572.4114, 0, 325.2611], [0, 573.57043, 242.04899], [0, 0, 1]])
CV2_SIDE = Path(__file__).with_name("_cv2_linemod.py")
CV2_PYTHON = os.environ.get("POSEMOTION_CV2_PYTHON", sys.executable)
FRAMES = [BEARING, LMO, LMO_OTHER]
THRESHOLDS = [65.0, 80.0]
# Ellipse masks (cx, cy, ax, ay) over real frames, two classes interleaved so that global and
# per-class template ids differ.
VIEWS = [("bearing", BEARING, (260, 220, 70, 60)), ("lmo part", LMO, (200, 220, 55, 45))]
TEMPLATES = [
    (cls, frame, (cx + 50 * k, cy + 10 * k, ax, ay)) for k in range(3) for cls, frame, (cx, cy, ax, ay) in VIEWS
]


def ellipse(shape, cx, cy, ax, ay) -> np.ndarray:
    yy, xx = np.mgrid[: shape[0], : shape[1]]
    return ((xx - cx) / ax) ** 2 + ((yy - cy) / ay) ** 2 <= 1.0


def trained() -> linemod.Detector:
    det = linemod.Detector(opencv_parity=True)
    pose = np.eye(4)
    for k, (cls, frame, box) in enumerate(TEMPLATES):
        color = imageio.read_color(frame)
        pose[:3, 3] = [0.1 * k, -0.02, 0.7]
        if cls == "bearing":
            det.add_template(cls, color, ellipse(color.shape, *box), K=K, T_cam_obj=pose)
        else:
            det.add_template(cls, color, ellipse(color.shape, *box))
    return det


def cv2_side(request: dict, tmp_path: Path) -> dict:
    path = tmp_path / f"request_{request['mode']}.json"
    path.write_text(json.dumps(request))
    done = subprocess.run([CV2_PYTHON, str(CV2_SIDE), str(path)], capture_output=True, text=True, timeout=300)
    if done.returncode != 0:
        raise AssertionError(f"the cv2 side failed:\n{done.stderr}")
    return json.loads(done.stdout)


@pytest.fixture(scope="module")
def cv2_version(tmp_path_factory) -> str:
    """cv2.linemod's version, probed in a subprocess; skips where opencv-contrib-python is missing."""
    if CV2_PYTHON == sys.executable and importlib.util.find_spec("cv2") is None:
        pytest.skip("cv2 not installed (opencv-contrib-python, in the test extra)")
    try:
        return cv2_side({"mode": "probe"}, tmp_path_factory.mktemp("probe"))["version"]
    except AssertionError as e:
        pytest.skip(f"cv2.linemod not usable (opencv-contrib-python, in the test extra): {e}")


def our_matches(det: linemod.Detector, frames=FRAMES) -> list[set[tuple]]:
    """Per frame and threshold, every match as (class, per-class template id, x, y, similarity)."""
    per_class = {}
    counts: dict[str, int] = {}
    for tid in range(det.num_templates()):
        cls = det.template_info(tid)["class_id"]
        per_class[tid] = counts.get(cls, 0)
        counts[cls] = per_class[tid] + 1
    out = []
    for frame in frames:
        color = imageio.read_color(frame)
        for threshold in THRESHOLDS:
            found = det.match(color, threshold=threshold, nms=False)
            out.append({(m.class_id, per_class[m.template_id], m.x, m.y, m.similarity) for m in found})
    return out


def their_matches(answer: dict) -> list[set[tuple]]:
    # OpenCV has no NMS and may report a match twice (its duplicate removal only looks at
    # neighbours after sorting): compared as sets.
    return [{tuple(m) for m in ms} for ms in answer["matches"]]


def assert_same_matches(ours: list[set[tuple]], theirs: list[set[tuple]]) -> int:
    assert len(ours) == len(theirs) == len(FRAMES) * len(THRESHOLDS)
    for k, (a, b) in enumerate(zip(ours, theirs)):
        where = f"{FRAMES[k // len(THRESHOLDS)].name} threshold {THRESHOLDS[k % len(THRESHOLDS)]}"
        assert a == b, f"{where}: only posemotion {sorted(a - b)[:5]}, only cv2 {sorted(b - a)[:5]}"
    compared = sum(len(a) for a in ours)
    assert compared > 100, "too few matches to be a comparison"
    return compared


def request(mode: str, directory: Path, **more) -> dict:
    return {"mode": mode, "dir": str(directory), "frames": [str(f) for f in FRAMES], "thresholds": THRESHOLDS, **more}


def test_cv2_reads_our_templates_and_finds_the_same_matches(cv2_version, tmp_path):
    det = trained()
    det.save_opencv(str(tmp_path / "det"))
    answer = cv2_side(request("read", tmp_path / "det"), tmp_path)
    assert answer["class_ids"] == ["bearing", "lmo part"]
    # The same features, template for template (OpenCV numbers the templates per class).
    seen = {"bearing": 0, "lmo part": 0}
    for tid in range(det.num_templates()):
        info = det.template_info(tid)
        theirs = answer["templates"][info["class_id"]][seen[info["class_id"]]]
        seen[info["class_id"]] += 1
        assert len(theirs) == len(info["templates"]) == 2
        for t, mine in zip(theirs, info["templates"]):
            assert (t["width"], t["height"], t["pyramid_level"]) == (mine["width"], mine["height"], mine["level"])
            assert t["features"] == np.stack([mine["x"], mine["y"], mine["label"]], axis=1).tolist()
    assert_same_matches(our_matches(det), their_matches(answer))


def test_we_read_cv2s_templates_and_find_the_same_matches(cv2_version, tmp_path):
    directory = tmp_path / "from_cv2"
    directory.mkdir()
    templates = []
    for k, (cls, frame, box) in enumerate(TEMPLATES):  # the very masks trained() uses
        np.save(tmp_path / f"mask{k}.npy", ellipse(imageio.read_color(frame).shape, *box))
        templates.append({"class_id": cls, "frame": str(frame), "mask": str(tmp_path / f"mask{k}.npy")})
    answer = cv2_side(request("train", directory, templates=templates), tmp_path)
    det = linemod.Detector.load_opencv(str(directory))
    assert det.opencv_parity and det.T == [5, 8] and det.num_features == 63
    assert det.class_ids == ["bearing", "lmo part"] and len(det) == len(TEMPLATES)
    info = det.template_info(0)
    assert info["T_cam_obj"] is None and info["K"] is None and info["offset"] == (0, 0)
    assert_same_matches(our_matches(det), their_matches(answer))
    # OpenCV trains what parity mode trains: the same features as a posemotion detector's.
    ours = trained()
    for cls in ("bearing", "lmo part"):
        mine = [t for t in range(len(ours)) if ours.template_info(t)["class_id"] == cls]
        back = [t for t in range(len(det)) if det.template_info(t)["class_id"] == cls]
        for a, b in zip(mine, back):
            for ta, tb in zip(ours.template_info(a)["templates"], det.template_info(b)["templates"]):
                for key in ("x", "y", "label"):
                    np.testing.assert_array_equal(ta[key], tb[key])


def test_round_trip_keeps_poses_ids_and_matches(tmp_path):
    det = trained()
    det.save_opencv(str(tmp_path / "det"))
    assert sorted(p.name for p in (tmp_path / "det").iterdir()) == [
        "detector.yml",
        "templates_bearing.yml",
        "templates_lmo part.yml",
    ]
    back = linemod.Detector.load_opencv(str(tmp_path / "det"))
    assert back.class_ids == det.class_ids and len(back) == len(det)
    for tid in range(len(det)):
        a, b = det.template_info(tid), back.template_info(tid)
        for key in ("class_id", "offset", "width", "height"):
            assert a[key] == b[key]
        for key in ("T_cam_obj", "K"):
            assert (a[key] is None and b[key] is None) or np.array_equal(a[key], b[key])
        for ta, tb in zip(a["templates"], b["templates"]):
            for key in ("x", "y", "label", "angle", "depth_mm"):
                np.testing.assert_array_equal(ta[key], tb[key])
    assert det.template_info(0)["T_cam_obj"] is not None
    assert our_matches(back, [BEARING]) == our_matches(det, [BEARING])


def test_refuses_what_opencv_cannot_represent(tmp_path):
    color = imageio.read_color(BEARING)
    mask = ellipse(color.shape, 320, 240, 90, 80)
    with pytest.raises(ValueError, match="parity"):
        linemod.Detector().save_opencv(str(tmp_path / "a"))
    with pytest.raises(ValueError, match="color_names has no cv::linemod counterpart"):
        linemod.Detector(modalities=("color_gradient", "color_names"), opencv_parity=True).save_opencv(str(tmp_path))
    with pytest.raises(ValueError, match="depth_normal cannot be saved for OpenCV"):
        linemod.Detector(modalities=("color_gradient", "depth_normal"), opencv_parity=True).save_opencv(str(tmp_path))
    det = linemod.Detector(opencv_parity=True)
    det.add_template("a/b", color, mask)
    with pytest.raises(ValueError, match="cannot be part of a file name"):
        det.save_opencv(str(tmp_path / "b"))
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


def edit(path: Path, old: str, new: str) -> None:
    text = path.read_text()
    assert old in text, f"no {old!r} in {path.name}"
    path.write_text(text.replace(old, new, 1))


DET, CLS = "detector.yml", "templates_bearing.yml"


@pytest.mark.parametrize(
    ("file", "old", "new", "message"),
    [
        (DET, "ColorGradient", "Colour", r"detector\.yml: modalities\[0\]: unknown modality 'Colour'"),
        (DET, "ColorGradient", "DepthNormal", r"detector\.yml: modalities\[0\]: modality DepthNormal"),
        (DET, "T: [ 5, 8 ]", "T: [ 5 ]", r"detector\.yml: T: expected 2\.\.2 entries, got 1"),
        (DET, "pyramid_levels: 2", "pyramid_levels: x", r"detector\.yml: pyramid_levels: expected an integer"),
        (DET, "T: [ 5, 8 ]", "T: [ 5, 8", r"detector\.yml: not a valid YAML file"),
        (CLS, "- [ ", "- [ 0, 0, 9 ] #", r"templates_bearing\.yml: .*features\[0\] label: 9 out of range 0\.\.7"),
        (CLS, "- [ ", "- [ 0, 99999, 1 ] #", r"templates_bearing\.yml: .*features\[0\] y: 99999 out of range"),
        (CLS, "- [ ", "- [ 0, 0.5, 1 ] #", r"templates_bearing\.yml: .*features\[0\] y: expected an integer"),
        (CLS, "class_id: bearing", "class_id: 7", r"templates_bearing\.yml: class_id: expected a string"),
    ],
)
def test_malformed_files_raise_value_error_naming_file_and_entry(tmp_path, file, old, new, message):
    trained().save_opencv(str(tmp_path))
    edit(tmp_path / file, old, new)
    with pytest.raises(ValueError, match=message):
        linemod.Detector.load_opencv(str(tmp_path))


def test_missing_directory_and_files(tmp_path):
    with pytest.raises(ValueError, match="is not a directory"):
        linemod.Detector.load_opencv(str(tmp_path / "nowhere"))
    with pytest.raises(ValueError, match=r"detector\.yml: no such file"):
        linemod.Detector.load_opencv(str(tmp_path))
    trained().save_opencv(str(tmp_path))
    (tmp_path / "templates_lmo part.yml").unlink()
    with pytest.raises(ValueError, match=r"templates_lmo part\.yml: no such file"):
        linemod.Detector.load_opencv(str(tmp_path))
