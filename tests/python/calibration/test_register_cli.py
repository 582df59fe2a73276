"""`posemotion register`: a rendered frame folder, and one-line errors (exit 2) for bad input."""

import json

import numpy as np
import pytest

from conftest import K_LINEMOD, SCENE_BOARD
from posemotion.app.cli import main
from posemotion.calibration.synthetic import BoardScene, orbit_poses
from posemotion.io import write_png
from posemotion.linemod import Detector


def _one_line_error(capsys, *needles):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("posemotion register: error:"), err
    for n in needles:
        assert n in lines[0], err


@pytest.fixture(scope="module")
def folder(aruco, cat_mesh, scene_board, tmp_path_factory):
    """rgb/, depth/, board.json and camera.json of 8 rendered frames."""
    root = tmp_path_factory.mktemp("frames")
    (root / "rgb").mkdir()
    (root / "depth").mkdir()
    scene = BoardScene(cat_mesh, scene_board, K_LINEMOD, seed=7)
    for i, T in enumerate(orbit_poses(8, elevation_deg=(45.0, 45.0), turns=0.25, seed=7)):
        f = scene.frame(T)
        write_png(root / "rgb" / f"{i:06d}.png", f.color)
        write_png(root / "depth" / f"{i:06d}.png", f.depth)
    (root / "board.json").write_text(json.dumps(SCENE_BOARD))
    K = K_LINEMOD
    (root / "camera.json").write_text(json.dumps({"fx": K[0, 0], "fy": K[1, 1], "cx": K[0, 2], "cy": K[1, 2]}))
    return root


def _args(root, out, *extra, setup=None):
    """The command line for the frames in ``root``, with the board and camera files of ``setup``."""
    setup = setup or root
    return ["register", str(root), "--board", str(setup / "board.json"), "--camera", str(setup / "camera.json"),
            "--output", str(out), "--quiet", *extra]  # fmt: skip


def test_register_writes_a_detector_and_a_report(folder, tmp_path, capsys):
    out = tmp_path / "det.pmd"
    assert main(_args(folder, out, "--t-low", "60", "--t-high", "90", "--json", str(tmp_path / "r.json"))) == 0
    printed = capsys.readouterr().out
    assert "sets from 8 frames" in printed and "predicted orientation error" in printed
    det = Detector.load(str(out))
    report = json.loads((tmp_path / "r.json").read_text())
    assert det.num_templates("object") == report["summary"]["sets_added"] >= 1
    assert len(report["frames"]) == 8 and report["frames"][0]["added"]
    assert np.allclose(report["T_board_obj"], np.diag([1.0, -1.0, -1.0, 1.0]))


def test_register_with_a_model_aligns_it_once(folder, cat_mesh, tmp_path, capsys):
    from posemotion.calibration import standing_placement, virtual_origin
    from posemotion.geometry import rigid_inverse, rotation_angle_deg

    model = tmp_path / "cat.ply"
    cat_mesh.save_ply(model, scale=0.001)  # millimetres, as --scale 0.001 expects
    out, report = tmp_path / "det.pmd", tmp_path / "r.json"
    assert main(_args(folder, out, "--model", str(model), "--t-low", "60", "--json", str(report))) == 0
    T = np.asarray(json.loads(report.read_text())["T_board_obj"])
    err = rigid_inverse(T) @ virtual_origin() @ standing_placement(cat_mesh)
    assert rotation_angle_deg(err[:3, :3], np.eye(3)) < 5.0 and np.linalg.norm(err[:3, 3]) < 0.005
    assert Detector.load(str(out)).num_templates("object") >= 1


def test_unknown_dictionary(folder, tmp_path, capsys):
    bad = tmp_path / "board.json"
    bad.write_text(json.dumps({**SCENE_BOARD, "dictionary": "6X6_77"}))
    args = _args(folder, tmp_path / "d.pmd")
    args[args.index("--board") + 1] = str(bad)
    assert main(args) == 2
    _one_line_error(capsys, "board.dictionary", "6X6_77")


def test_board_not_visible(folder, tmp_path, capsys):
    root = tmp_path / "blank"
    (root / "rgb").mkdir(parents=True)
    (root / "depth").mkdir()
    for i in range(2):
        write_png(root / "rgb" / f"{i}.png", np.full((480, 640, 3), 128, np.uint8))
        write_png(root / "depth" / f"{i}.png", np.full((480, 640), 800, np.uint16))
    assert main(_args(root, tmp_path / "d.pmd", setup=folder)) == 2
    _one_line_error(capsys, "board was not found in any of the 2 frames")


def test_placement_not_rigid(folder, tmp_path, capsys):
    p = tmp_path / "placement.json"
    p.write_text(json.dumps(np.diag([1.0, 1.0, 2.0, 1.0]).tolist()))
    assert main(_args(folder, tmp_path / "d.pmd", "--placement", str(p))) == 2
    _one_line_error(capsys, "T_board_obj")
    p.write_text(json.dumps([[1, 0, 0], [0, 1, 0], [0, 0, 1]]))
    assert main(_args(folder, tmp_path / "d.pmd", "--placement", str(p))) == 2
    _one_line_error(capsys, "4x4")


def test_frames_without_depth(folder, tmp_path, capsys):
    root = tmp_path / "nodepth"
    (root / "rgb").mkdir(parents=True)
    for p in sorted((folder / "rgb").iterdir())[:2]:
        (root / "rgb" / p.name).write_bytes(p.read_bytes())
    assert main(_args(root, tmp_path / "d.pmd", setup=folder)) == 2
    _one_line_error(capsys, "2 frames without depth", "the mask needs depth")


def test_thresholds_and_missing_folder(folder, tmp_path, capsys):
    assert main(_args(folder, tmp_path / "d.pmd", "--t-low", "95", "--t-high", "90")) == 2
    _one_line_error(capsys, "--t-low 95 must not exceed --t-high 90")
    assert main(_args(tmp_path / "nothing", tmp_path / "d.pmd", setup=folder)) == 2
    _one_line_error(capsys, "no such folder of frames")
