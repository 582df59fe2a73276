"""The BOP results CSV: the format (header, R row-major, t in millimetres, time in seconds or
-1), the round trip, a file written by another tool, and one-line errors naming the line."""

import math

import numpy as np
import pytest
from _scenes import pose, rot

from posemotion.evaluation import bop_results as B


def test_results_csv_format_and_round_trip(tmp_path):
    T = pose(rot([0.2, 1, 0.4], 70), (0.012, -0.034, 0.8765))
    estimates = [
        B.BopEstimate(2, 3, 5, 0.875, T, 0.25),
        B.BopEstimate(2, 3, 11, 0.5, pose(t=(0, 0, 1.0)), 0.25),
        B.BopEstimate(7, 61, 1, -1.5, np.eye(4) @ pose(t=(0.1, 0.2, 0.3)), math.nan),  # time unknown
    ]
    path = tmp_path / "method_lmo-test.csv"
    assert B.write_bop_results(path, estimates) == 3
    lines = path.read_text().splitlines()
    assert lines[0] == "scene_id,im_id,obj_id,score,R,t,time"
    fields = lines[1].split(",")
    assert fields[:4] == ["2", "3", "5", "0.875"] and fields[6] == "0.25"
    np.testing.assert_array_equal([float(v) for v in fields[4].split()], T[:3, :3].ravel())  # row-major
    np.testing.assert_allclose([float(v) for v in fields[5].split()], [12.0, -34.0, 876.5])  # millimetres
    assert lines[3].split(",")[6] == "-1.0"
    back = B.read_bop_results(path)
    assert [(e.scene_id, e.im_id, e.obj_id, e.score) for e in back] == [
        (2, 3, 5, 0.875),
        (2, 3, 11, 0.5),
        (7, 61, 1, -1.5),
    ]
    for a, b in zip(estimates, back):
        np.testing.assert_allclose(b.T_cam_obj, a.T_cam_obj, atol=1e-15)
    assert back[0].time_s == 0.25 and math.isnan(back[2].time_s)


def test_reads_a_file_written_by_another_method(tmp_path):
    # As the BOP toolkit writes it: numbers with few digits, no trailing newline, no header optional.
    text = (
        "scene_id,im_id,obj_id,score,R,t,time\n"
        "48,1,2,0.9,0.0 -1.0 0.0 1.0 0.0 0.0 0.0 0.0 1.0,10.5 -20 700,1.2\n"
        "48,1,3,0.1,1 0 0 0 1 0 0 0 1,0 0 500,1.2"
    )
    path = tmp_path / "other.csv"
    path.write_text(text)
    est = B.read_bop_results(path)
    assert len(est) == 2 and est[0].obj_id == 2 and est[0].time_s == 1.2
    np.testing.assert_allclose(est[0].T_cam_obj[:3, 3], [0.0105, -0.02, 0.7])
    np.testing.assert_allclose(est[0].T_cam_obj[:3, :3], [[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    path.write_text(text.split("\n", 1)[1])  # no header
    assert len(B.read_bop_results(path)) == 2


@pytest.mark.parametrize(
    "line, message",
    [
        ("1,2,3,0.5,1 0 0 0 1 0 0 0 1,0 0 500", "line 2: expected 7 comma-separated fields"),
        ("1,2,x,0.5,1 0 0 0 1 0 0 0 1,0 0 500,1", "line 2 obj_id: expected an integer"),
        ("1,2,3,0.5,1 0 0 0 1 0 0 0,0 0 500,1", "line 2 R: expected 9 finite numbers"),
        ("1,2,3,0.5,2 0 0 0 1 0 0 0 1,0 0 500,1", "line 2 R: not a rotation"),
        ("1,2,3,0.5,1 0 0 0 1 0 0 0 1,0 0 nan,1", "line 2 t: expected 3 finite numbers"),
    ],
)
def test_bad_results_lines_name_the_file_and_line(tmp_path, line, message):
    path = tmp_path / "bad.csv"
    path.write_text(B.BOP_RESULTS_HEADER + "\n" + line + "\n")
    with pytest.raises(ValueError, match=message):
        B.read_bop_results(path)


def test_a_binary_file_is_refused_naming_it(tmp_path):
    path = tmp_path / "results.csv"
    path.write_bytes(bytes(range(128, 256)) * 4)
    with pytest.raises(ValueError, match=r"results\.csv: not a text file"):
        B.read_bop_results(path)
