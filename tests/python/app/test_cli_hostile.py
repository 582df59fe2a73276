"""The command line under hostile and mistaken input: every failure is one line on stderr with
exit code 2 (the user's input) or 1 (an internal error, with a hint to report it), never a
traceback, and nothing is written that cannot be read back."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from posemotion.app import cli
from posemotion.app.cli import main

DATA = Path(__file__).resolve().parents[2] / "data" / "lmo_sample"
MESH = DATA / "models" / "obj_000005.ply"


def _one_line(capfd, command: str, *needles: str, kind: str = "error") -> str:
    err = capfd.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"posemotion {command}: {kind}:"), err
    assert "Traceback" not in err
    for n in needles:
        assert n in lines[0], err
    return lines[0]


@pytest.fixture()
def camera(tmp_path):
    path = tmp_path / "camera.json"
    path.write_text(json.dumps({"fx": 572.4, "fy": 573.6, "cx": 325.3, "cy": 242.0, "width": 640, "height": 480}))
    return path


def _train(camera, out, *extra):
    return main(
        [
            "-q",
            "train",
            str(MESH),
            "--class-id",
            "ape",
            "--camera",
            str(camera),
            "--scale",
            "0.001",
            "--output",
            str(out),
            *extra,
        ]
    )


def test_train_with_a_billion_views_is_refused_before_any_work(camera, tmp_path, capfd):
    assert _train(camera, tmp_path / "d.pmd", "--views", "1000000000") == 2
    _one_line(capfd, "train", "views are more than the budget")
    assert not (tmp_path / "d.pmd").exists()


@pytest.mark.parametrize(
    "patch, needle",
    [
        ({"width": None}, "width: expected an integer"),
        ({"width": True}, "width: expected an integer"),
        ({"height": 480.5}, "height: expected an integer"),
        ({"width": 100000, "height": 100000}, "larger than"),
        ({"fx": "wide"}, "must be numbers"),
        ({"fy": -1.0}, "must be positive"),
    ],
)
def test_a_bad_camera_file_names_the_field(camera, tmp_path, capfd, patch, needle):
    cam = json.loads(camera.read_text())
    cam.update(patch)
    camera.write_text(json.dumps(cam))
    assert _train(camera, tmp_path / "d.pmd", "--views", "4") == 2
    _one_line(capfd, "train", str(camera), needle)


def test_a_camera_file_with_only_a_width_is_refused(camera, capfd, tmp_path):
    cam = json.loads(camera.read_text())
    del cam["height"]
    camera.write_text(json.dumps(cam))
    assert _train(camera, tmp_path / "d.pmd", "--views", "4") == 2
    _one_line(capfd, "train", "both width and height")


def test_train_that_gives_no_template_fails_and_writes_nothing(tmp_path, capfd):
    out = tmp_path / "d.pmd"
    # the principal point far outside the image: the object is never in view
    code = main(
        [
            "-q",
            "train",
            str(MESH),
            "--class-id",
            "ape",
            "--fx",
            "500",
            "--fy",
            "500",
            "--cx",
            "-90000",
            "--cy",
            "240",
            "--scale",
            "0.001",
            "--views",
            "4",
            "--output",
            str(out),
        ]
    )
    assert code == 2
    _one_line(capfd, "train", "no view of 'ape' gave a template", "nothing written")
    assert not out.exists()


def _poses(tmp_path, translation_m: float) -> Path:
    H = np.eye(4)
    H[:3, 3] = [translation_m, 0.0, 0.0]
    path = tmp_path / "poses.json"
    path.write_text(json.dumps([np.eye(4).tolist(), H.tolist()]))
    return path


def test_plan_at_an_absurd_rate_is_refused(tmp_path, capfd):
    assert main(["plan", str(_poses(tmp_path, 0.2)), "--rate", "1e12", "--csv", str(tmp_path / "s.csv")]) == 2
    _one_line(capfd, "plan", "set-points, more than")
    assert not (tmp_path / "s.csv").exists()


def test_plan_over_an_absurd_distance_is_refused_not_allocated(tmp_path, capfd):
    assert main(["plan", str(_poses(tmp_path, 1e9)), "--csv", str(tmp_path / "s.csv")]) == 2
    _one_line(capfd, "plan", "set-points, more than")


def test_detect_with_a_directory_as_the_detector(tmp_path, capfd):
    color = tmp_path / "c.png"
    color.write_bytes(b"")
    assert main(["detect", str(tmp_path), str(color)]) == 2
    _one_line(capfd, "detect", "is a directory, not a file")


def test_a_corrupt_png_gives_our_one_line_only(tmp_path, capfd, camera):
    import posemotion as pm

    det = tmp_path / "d.pmd"
    assert _train(camera, det, "--views", "4") == 0
    capfd.readouterr()
    good = tmp_path / "good.png"
    pm.io.write_png(str(good), np.zeros((48, 64, 3), np.uint8))
    data = bytearray(good.read_bytes())
    data[-20] ^= 0xFF  # inside the image data: the chunk's CRC no longer matches
    bad = tmp_path / "bad.png"
    bad.write_bytes(bytes(data))
    assert main(["detect", str(det), str(bad)]) == 2
    line = _one_line(capfd, "detect", "corrupt PNG file", "CRC mismatch")
    assert "libpng" not in line


def test_an_internal_error_is_one_line_exit_1_with_a_hint(monkeypatch, capfd, tmp_path):
    def broken(args):
        raise RuntimeError("an invariant broke\nsecond line")

    monkeypatch.setattr(cli, "_cmd_plan", broken)
    assert main(["plan", str(_poses(tmp_path, 0.1))]) == 1
    line = _one_line(capfd, "plan", "RuntimeError: an invariant broke", "please report it", kind="internal error")
    assert "second line" not in line


@pytest.mark.parametrize(
    "argv, needle",
    [
        (["detect", "d.pmd", "c.png", "--max", "-3"], "--max: expected an integer >= 1"),
        (["detect", "d.pmd", "c.png", "--threshold", "150"], "--threshold: expected a percentage"),
        (["train", "m.ply", "--class-id", "a", "--output", "o.pmd", "--views", "0"], "--views: expected an integer"),
        (["train", "m.ply", "--class-id", "a", "--output", "o.pmd", "--size", "640", "-1"], "--size"),
        (["evaluate", "bearing", "--templates", "2.5"], "--templates: expected an integer"),
        (["evaluate", "bearing", "--radius", "0"], "--radius: expected a positive number"),
        (["evaluate", "bearing", "--inplane", "nan"], "--inplane: expected a finite number"),
        (["evaluate", "bearing", "--elevation", "0", "inf"], "--elevation: expected a finite number"),
        (["synthesize", "--scenes", "1", "--output", "o", "--min-visib-fract", "2"], "--min-visib-fract"),
        (["synthesize", "--scenes", "1", "--output", "o", "--distance", "-1", "2"], "--distance"),
    ],
)
def test_out_of_range_arguments_are_usage_errors(capfd, argv, needle):
    assert main(argv) == 2
    err = capfd.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_an_integral_float_count_is_read_as_an_integer_and_then_budgeted(camera, tmp_path, capfd):
    assert _train(camera, tmp_path / "d.pmd", "--views", "1e9") == 2
    _one_line(capfd, "train", "1000000000 views are more than the budget")
