"""Board descriptions: validation naming the field, geometry against OpenCV's GridBoard."""

import json

import numpy as np
import pytest

from posemotion.calibration import Board, _aruco, load_board

BEARING = {
    "type": "aruco_grid",
    "dictionary": "6X6_100",
    "markers_x": 5,
    "markers_y": 7,
    "marker_length": 120,
    "separation": 20,
    "units": "mm",
    "scale": 0.283,
    "origin_offset": [96, 136, 0],
}


def test_lengths_are_scaled_and_in_metres():
    b = Board.from_dict(BEARING)
    assert b.marker_length == pytest.approx(0.03396)
    assert b.separation == pytest.approx(0.00566)
    assert b.origin_offset == pytest.approx((0.096, 0.136, 0.0))  # the offset is not scaled
    w, h = b.size
    assert (w, h) == pytest.approx((680 * 0.283e-3, 960 * 0.283e-3))
    assert b.platform_radius == pytest.approx(min(w, h) / 3)


def test_center_origin_and_round_trip(scene_board):
    b = scene_board
    assert b.origin_offset == pytest.approx((0.12, 0.17, 0.0))
    assert Board.from_dict(b.to_dict()) == b
    ids, corners = b.marker_corners()
    assert ids.tolist() == list(range(35))
    # The centre of the board is the origin: the corners are symmetric about it.
    assert np.allclose(corners.reshape(-1, 3).mean(0), 0.0, atol=1e-12)


@pytest.mark.parametrize(
    "change, field",
    [
        ({"type": "chessboard"}, "board.type"),
        ({"dictionary": "6X6_99"}, "board.dictionary"),
        ({"dictionary": 6}, "board.dictionary"),
        ({"markers_x": 0}, "board.markers_x"),
        ({"markers_y": 2.5}, "board.markers_y"),
        ({"marker_length": -1}, "board.marker_length"),
        ({"separation": "20"}, "board.separation"),
        ({"units": "inch"}, "board.units"),
        ({"scale": 0}, "board.scale"),
        ({"origin_offset": [1, 2]}, "board.origin_offset"),
        ({"origin_offset": "middle"}, "board.origin_offset"),
        ({"first_id": -1}, "board.first_id"),
        ({"colour": "red"}, "board.colour"),
        ({"markers_x": 20}, "board.markers_x"),  # 140 markers do not fit 6X6_100
        ({"square_length": 30}, "board.square_length"),
    ],
)
def test_bad_fields_are_named(change, field):
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        Board.from_dict({**BEARING, **change})


def test_missing_field_is_named():
    d = dict(BEARING)
    del d["separation"]
    with pytest.raises(ValueError, match=r"board\.separation: missing"):
        Board.from_dict(d)


def test_charuco_fields():
    b = Board.from_dict({"type": "charuco", "dictionary": "DICT_4X4_50", "markers_x": 5, "markers_y": 4,
                         "marker_length": 15, "square_length": 20, "units": "mm"})  # fmt: skip
    assert b.dictionary == "4X4_50" and b.size == pytest.approx((0.1, 0.08))
    with pytest.raises(ValueError, match=r"board\.marker_length"):
        Board.from_dict({**b.to_dict(), "marker_length": 0.03})
    with pytest.raises(ValueError, match=r"board\.separation"):
        Board.from_dict({**b.to_dict(), "separation": 0.01})


def test_load_board_names_the_file(tmp_path):
    p = tmp_path / "board.json"
    p.write_text(json.dumps({**BEARING, "dictionary": "9X9_1"}))
    with pytest.raises(ValueError, match=r"board\.json: board\.dictionary: unknown"):
        load_board(p)
    p.write_text("{not json")
    with pytest.raises(ValueError, match="not a JSON board description"):
        load_board(p)
    with pytest.raises(ValueError, match="no such board file"):
        load_board(tmp_path / "missing.json")
    p.write_text(json.dumps(BEARING))
    assert load_board(p) == Board.from_dict(BEARING)


def test_marker_corners_match_opencv(aruco):
    b = Board.from_dict({**BEARING, "origin_offset": [0, 0, 0]})
    cvb = b.cv_board()
    if not hasattr(cvb, "getObjPoints"):
        pytest.skip("OpenCV < 4.7: another board frame convention")
    ids, corners = b.marker_corners()
    assert np.asarray(cvb.getIds()).ravel().tolist() == ids.tolist()
    assert np.allclose(np.asarray(cvb.getObjPoints(), np.float64), corners, atol=1e-6)


def test_first_id_shifts_the_markers(aruco):
    b = Board.from_dict({**BEARING, "first_id": 40})
    assert b.marker_corners()[0].tolist() == list(range(40, 75))
    assert np.asarray(b.cv_board().getIds()).ravel().tolist() == list(range(40, 75))
    with pytest.raises(ValueError, match=r"board\.first_id"):
        Board.from_dict({"type": "charuco", "dictionary": "4X4_50", "markers_x": 5, "markers_y": 4,
                         "marker_length": 15, "square_length": 20, "units": "mm", "first_id": 3})  # fmt: skip


def test_board_image_has_the_printed_size(aruco, scene_board):
    b = scene_board
    img = b.image(1000.0, margin_m=0.01)
    assert img.dtype == np.uint8 and img.shape == (340 + 20, 240 + 20)
    assert img[:10].min() == 255 and img.min() == 0  # white margin, black markers
    with pytest.raises(ValueError, match="pixels_per_metre"):
        b.image(0)


def test_missing_aruco_is_an_import_error_naming_the_package(monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "cv2", None)
    with pytest.raises(ImportError, match="pip install"):
        _aruco.cv2_aruco()
