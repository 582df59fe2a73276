"""Hostile and mistaken input to the detector: huge zero-stride views, wrong class-id types,
unknown classes, impossible template poses, ids that could not be read back, and detector files
whose content is consistent with their checksum but not with what ``add_template`` accepts."""

from __future__ import annotations

import math
import struct
import zlib
from pathlib import Path

import numpy as np
import pytest

from posemotion import _core, linemod

K = np.array([[60.0, 0.0, 32.0], [0.0, 60.0, 24.0], [0.0, 0.0, 1.0]])


def _view(z: float = 0.8) -> np.ndarray:
    T = np.eye(4)
    T[2, 3] = z
    return T


@pytest.fixture(scope="module")
def frame():
    rng = np.random.default_rng(1)
    color = (rng.random((48, 64, 3)) * 255).astype(np.uint8)
    mask = np.zeros((48, 64), np.uint8)
    mask[10:38, 14:50] = 1
    depth = np.full((48, 64), 800, np.uint16)
    return color, mask, depth


@pytest.fixture()
def detector(frame):
    color, mask, depth = frame
    det = linemod.Detector(modalities=("color_gradient",), T=(2, 4), num_features=16)
    det.add_template("cup", color, mask, K=K, T_cam_obj=_view())
    return det


@pytest.mark.parametrize("name", ["color", "mask"])
def test_zero_stride_views_larger_than_the_budget_are_refused_before_any_copy(detector, frame, name):
    color, mask, _ = frame
    big = (40000, 40000)
    args = {
        "color": np.broadcast_to(color[:1, :1], (*big, 3)),
        "mask": np.broadcast_to(mask[:1, :1], big),
    }
    kwargs = {"color": color, "mask": mask}
    kwargs[name] = args[name]
    with pytest.raises(ValueError, match=rf"{name}: image of 40000 x 40000 pixels is larger than the budget"):
        detector.add_template("cup", kwargs["color"], kwargs["mask"])
    if name == "color":
        with pytest.raises(ValueError, match="color: image of 40000 x 40000"):
            detector.match(kwargs["color"])
    assert _core.MAX_IMAGE_PIXELS == 1 << 26


def test_an_image_within_the_budget_as_a_zero_stride_view_still_matches(detector, frame):
    color = frame[0]
    view = np.broadcast_to(color[:1, :1], color.shape)  # strides (0, 0, 1)
    assert view.strides[0] == 0
    assert isinstance(detector.match(view, threshold=0.0), list)


@pytest.mark.parametrize("class_ids", [[1], ["cup", 2.0], 7, [b"cup"]])
def test_class_ids_of_the_wrong_type_name_the_argument(detector, frame, class_ids):
    with pytest.raises(TypeError, match="class_ids: expected"):
        detector.match(frame[0], class_ids=class_ids)


def test_unknown_class_ids_are_an_error_not_an_empty_list(detector, frame):
    with pytest.raises(ValueError, match="class_ids: the detector has no class 'nope'"):
        detector.match(frame[0], class_ids=["cup", "nope"])
    assert all(m.class_id == "cup" for m in detector.match(frame[0], threshold=0.0, class_ids="cup"))


@pytest.mark.parametrize("z", [0.0, -0.5, -1e-9])
def test_a_template_pose_at_or_behind_the_camera_is_refused(detector, frame, z):
    color, mask, _ = frame
    with pytest.raises(ValueError, match=r"T_cam_obj: the object origin must lie in front of the camera \(z > 0\)"):
        detector.add_template("cup", color, mask, K=K, T_cam_obj=_view(z))
    with pytest.raises(ValueError, match="T_cam_obj: the object origin"):
        detector.learn("cup", color, mask, K=K, T_cam_obj=_view(z))


def test_class_ids_that_a_file_cannot_hold_are_refused_when_added(detector, frame):
    color, mask, _ = frame
    with pytest.raises(ValueError, match="class_id: is 5000 bytes long, at most 4096"):
        detector.add_template("x" * 5000, color, mask)
    with pytest.raises(ValueError, match="class_id: holds a NUL byte"):
        detector.add_template("a\0b", color, mask)
    with pytest.raises(ValueError, match="class_id: must not be empty"):
        detector.add_template("", color, mask)


def test_every_class_id_that_is_accepted_round_trips(detector, frame, tmp_path):
    color, mask, _ = frame
    longest = "é" * 2048  # 4096 bytes of UTF-8: the limit exactly
    detector.add_template(longest, color, mask)
    detector.add_template("tasse 🫖", color, mask)
    path = tmp_path / "d.pmd"
    detector.save(str(path))
    back = linemod.Detector.load(str(path))
    assert back.class_ids == ["cup", longest, "tasse 🫖"]


def test_load_refuses_a_directory_and_a_path_with_a_nul_byte(tmp_path):
    with pytest.raises(ValueError, match="is a directory, not a file"):
        linemod.Detector.load(str(tmp_path))
    with pytest.raises(ValueError, match="path: file name holds a NUL byte"):
        linemod.Detector.load(str(tmp_path / "a\0b.pmd"))
    with pytest.raises(ValueError, match="NUL byte"):
        linemod.Detector().save(str(tmp_path / "a\0b.pmd"))


def test_save_is_atomic_and_leaves_no_temporary_file(detector, tmp_path):
    path = tmp_path / "d.pmd"
    path.write_bytes(b"old content")
    detector.save(str(path))
    assert linemod.Detector.load(str(path)).num_templates() == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["d.pmd"]
    with pytest.raises(ValueError, match="is a directory"):
        detector.save(str(tmp_path))


def _rewrite(data: bytes, old: bytes, new: bytes) -> bytes:
    """``data`` with the single occurrence of ``old`` replaced and the payload CRC recomputed."""
    assert data.count(old) == 1, "the pattern must identify one field"
    out = bytearray(data.replace(old, new))
    struct.pack_into("<I", out, 20, zlib.crc32(bytes(out[24:])))
    return bytes(out)


@pytest.fixture()
def saved(detector, tmp_path):
    path = tmp_path / "d.pmd"
    detector.save(str(path))
    return path, path.read_bytes(), detector.template_info(0)


def _load_bytes(tmp_path: Path, data: bytes):
    path = tmp_path / "edited.pmd"
    path.write_bytes(data)
    return linemod.Detector.load(str(path))


def test_a_file_with_a_nan_feature_angle_is_refused_with_the_byte_offset(saved, tmp_path):
    _, data, info = saved
    t = info["templates"][0]
    old = struct.pack("<iiBfi", t["x"][0], t["y"][0], t["label"][0], t["angle"][0], t["depth_mm"][0])
    new = struct.pack("<iiBfi", t["x"][0], t["y"][0], t["label"][0], math.nan, t["depth_mm"][0])
    with pytest.raises(ValueError, match=r"non-finite feature angle at byte \d+"):
        _load_bytes(tmp_path, _rewrite(data, old, new))


def test_a_file_with_a_zero_focal_length_is_refused(saved, tmp_path):
    _, data, _ = saved
    old = struct.pack("<9d", *K.ravel())
    bad = K.copy()
    bad[0, 0] = 0.0
    with pytest.raises(ValueError, match=r"focal lengths .* must be positive.* at byte \d+"):
        _load_bytes(tmp_path, _rewrite(data, old, struct.pack("<9d", *bad.ravel())))


def test_a_file_with_a_scaled_rotation_is_refused(saved, tmp_path):
    _, data, _ = saved
    T = _view()
    scaled = T.copy()
    scaled[:3, :3] *= 2.0
    with pytest.raises(ValueError, match=r"rotation block is not orthonormal.* at byte \d+"):
        _load_bytes(tmp_path, _rewrite(data, struct.pack("<16d", *T.ravel()), struct.pack("<16d", *scaled.ravel())))


def test_a_file_with_a_pose_behind_the_camera_is_refused(saved, tmp_path):
    _, data, _ = saved
    T = _view()
    behind = _view(-0.8)
    with pytest.raises(ValueError, match=r"in front of the camera.* at byte \d+"):
        _load_bytes(tmp_path, _rewrite(data, struct.pack("<16d", *T.ravel()), struct.pack("<16d", *behind.ravel())))


def test_a_class_id_that_is_not_utf8_is_refused(saved, tmp_path):
    _, data, _ = saved
    with pytest.raises(ValueError, match=r"class_id is not valid UTF-8 \(at byte 1\)"):
        _load_bytes(tmp_path, _rewrite(data, struct.pack("<I", 3) + b"cup", struct.pack("<I", 3) + b"c\xffp"))


def test_the_edited_file_loads_when_the_edit_is_valid(saved, tmp_path):
    """The edits above fail because of their content, not because of how they are made."""
    _, data, _ = saved
    T = _view()
    moved = _view(0.9)
    det = _load_bytes(tmp_path, _rewrite(data, struct.pack("<16d", *T.ravel()), struct.pack("<16d", *moved.ravel())))
    np.testing.assert_allclose(det.template_info(0)["T_cam_obj"], moved)
