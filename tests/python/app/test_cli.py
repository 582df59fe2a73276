"""The `posemotion` command line: train, detect, plan, demo (evaluate: test_evaluation_cli.py)."""

import json

import numpy as np
import pytest

import posemotion as pm
from posemotion.app.cli import main
from posemotion.motion import setpoints
from posemotion.motion.tasks import BOTTLE_LIMITS, BOTTLE_POSES

SUBCOMMANDS = ["train", "detect", "plan", "evaluate", "demo", "register"]


def _one_line_error(capsys, command, *needles):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"posemotion {command}: error:"), err
    for n in needles:
        assert n in lines[0], err
    return lines[0]


@pytest.mark.parametrize("command", SUBCOMMANDS)
def test_every_subcommand_has_help(command, capsys):
    assert main([command, "--help"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"usage: posemotion {command}") and "--" in out


def test_top_level_help_lists_the_subcommands(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    for c in SUBCOMMANDS:
        assert c in out


def test_usage_errors_are_one_line_exit_2(capsys):
    assert main(["plan"]) == 2  # missing POSES.json
    _one_line_error(capsys, "plan", "POSES.json")
    assert main(["nosuch"]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
    assert main(["plan", "p.json", "--rate", "-5"]) == 2
    _one_line_error(capsys, "plan", "positive")


# ----------------------------------------------------------------------------- plan


def _bottle_files(tmp_path):
    poses = tmp_path / "poses.json"
    poses.write_text(json.dumps({k: v.tolist() for k, v in BOTTLE_POSES.items()}))
    limits = tmp_path / "limits.json"
    limits.write_text(json.dumps([setpoints.limits_to_dict(lim) for lim in BOTTLE_LIMITS.values()]))
    return poses, limits


def test_plan_writes_setpoints_through_the_poses(tmp_path, capsys):
    poses, limits = _bottle_files(tmp_path)
    csv, js = tmp_path / "sp.csv", tmp_path / "plan.json"
    assert (
        main(
            [
                "plan",
                str(poses),
                "--limits",
                str(limits),
                "--rest",
                "1",
                "--rate",
                "200",
                "--csv",
                str(csv),
                "--json",
                str(js),
            ]
        )
        == 0
    )
    out = capsys.readouterr().out
    assert "H0->H1" in out and "rotation" in out
    summary = json.loads(js.read_text())
    assert [m["kind"] for m in summary["motions"]] == ["screw", "screw", "linear", "linear", "rotation"]
    assert summary["motions"][0]["peak_angular_velocity"] == pytest.approx(0.2 / 0.65, abs=1e-3)
    t, H, twist = setpoints.read_csv(csv)
    np.testing.assert_allclose(np.diff(t)[:-1], 1 / 200, atol=1e-9)
    assert t[-1] == pytest.approx(summary["duration"])
    ends = [m["end"] for m in summary["motions"]]
    for name, te in zip(["H1", "H2", "H3", "H4", "H5"], ends):
        i = int(np.argmin(np.abs(t - te)))
        if abs(t[i] - te) < 1e-9:
            np.testing.assert_allclose(H[i], pm.validate_pose(BOTTLE_POSES[name]), atol=1e-8)
    np.testing.assert_allclose(H[-1], BOTTLE_POSES["H5"], atol=1e-8)
    # a rest of 1 s between motions
    assert summary["motions"][1]["start"] - summary["motions"][0]["end"] == pytest.approx(1.0)


def test_plan_with_one_limits_object_and_a_pose_list(tmp_path, capsys):
    poses = tmp_path / "poses.json"
    poses.write_text(json.dumps([BOTTLE_POSES["H2"].tolist(), BOTTLE_POSES["H3"].tolist()]))
    limits = tmp_path / "limits.json"
    limits.write_text(json.dumps(setpoints.limits_to_dict(BOTTLE_LIMITS["linear approach"])))
    assert main(["plan", str(poses), "--limits", str(limits), "--csv", str(tmp_path / "a.csv")]) == 0
    assert "P0->P1" in capsys.readouterr().out
    t, H, twist = setpoints.read_csv(tmp_path / "a.csv")
    assert np.linalg.norm(twist[:, 3:], axis=1).max() == pytest.approx(0.05, rel=1e-6)


def test_plan_rejects_a_path_outside_the_reach(tmp_path, capsys):
    poses, limits = _bottle_files(tmp_path)
    assert main(["plan", str(poses), "--limits", str(limits), "--reach", "0.65"]) == 2
    _one_line_error(capsys, "plan", "H2", "leaves the workspace")


@pytest.mark.parametrize(
    "poses, limits, needle",
    [
        ("missing", None, "no such file"),
        ("{not json", None, "malformed JSON"),
        ([[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]], None, "at least 2 poses"),
        ([np.eye(4).tolist(), [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]], None, "P1"),
        ([np.eye(4).tolist(), np.eye(3).tolist()], None, "shape (3, 3)"),
        ([np.eye(4).tolist(), np.eye(4).tolist()], {"linear_velocity": 1}, "missing"),
        ([np.eye(4).tolist(), np.eye(4).tolist()], [{}, {}], "expected 1 limit objects"),
        (
            [np.eye(4).tolist(), np.eye(4).tolist()],
            dict(setpoints.limits_to_dict(BOTTLE_LIMITS["pour"]), linear_jerk=-1.0),
            "linear_jerk",
        ),
    ],
)
def test_plan_bad_input_is_one_line_exit_2(tmp_path, capsys, poses, limits, needle):
    p = tmp_path / "poses.json"
    if poses != "missing":
        p.write_text(poses if isinstance(poses, str) else json.dumps(poses))
    args = ["plan", str(p)]
    if limits is not None:
        (tmp_path / "lim.json").write_text(json.dumps(limits))
        args += ["--limits", str(tmp_path / "lim.json")]
    assert main(args) == 2
    _one_line_error(capsys, "plan", needle)


# ----------------------------------------------------------------------------- detect


@pytest.fixture(scope="module")
def bearing_detector(tmp_path_factory):
    """A one-template detector of the bearing housing rendered at its ground-truth pose."""
    f = pm.datasets.BearingFrame()
    mesh = pm.Mesh.load(f.model_path, scale=0.001)
    r = pm.render(mesh, f.T_cam_obj, f.K, (640, 480))
    det = pm.linemod.Detector(modalities=("color_gradient",))
    det.add_template("bearing", r.color, r.mask, K=f.K, T_cam_obj=f.T_cam_obj)
    folder = tmp_path_factory.mktemp("det")
    det.save(str(folder / "bearing.pmd"))
    cam = folder / "camera.json"
    cam.write_text(
        json.dumps({"fx": f.K[0, 0], "fy": f.K[1, 1], "cx": f.K[0, 2], "cy": f.K[1, 2], "width": 640, "height": 480})
    )
    x0, y0, w, h = r.bbox
    return folder / "bearing.pmd", cam, (x0, y0, w, h), f


def test_detect_finds_the_bearing_and_writes_json(tmp_path, bearing_detector, capsys):
    det, cam, (x0, y0, w, h), f = bearing_detector
    out = tmp_path / "matches.json"
    color = f.path / "img0.png"
    assert main(["detect", str(det), str(color), "--camera", str(cam), "--threshold", "60", "--json", str(out)]) == 0
    assert "bearing" in capsys.readouterr().out
    best = json.loads(out.read_text())["matches"][0]
    assert best["class_id"] == "bearing" and best["similarity"] >= 60
    # the match box lies on the rendered silhouette's box (the template was cut from it)
    assert abs(best["x"] - x0) <= 8 and abs(best["y"] - y0) <= 8
    np.testing.assert_allclose(best["template_T_cam_obj"], f.T_cam_obj, atol=1e-12)


def test_detect_bad_input_is_one_line_exit_2(tmp_path, bearing_detector, capsys):
    det, cam, _, f = bearing_detector
    color = str(f.path / "img0.png")
    bad = tmp_path / "bad.pmd"
    bad.write_bytes(b"not a detector")
    assert main(["detect", str(bad), color]) == 2
    _one_line_error(capsys, "detect", "bad.pmd")
    assert main(["detect", str(det), str(tmp_path / "none.png")]) == 2
    _one_line_error(capsys, "detect", "none.png")
    assert main(["detect", str(det), color, "--depth", str(f.path / "depth0.png")]) == 2
    _one_line_error(capsys, "detect", "--camera")
    (tmp_path / "cam.json").write_text(json.dumps({"fx": 500}))
    assert main(["detect", str(det), color, "--camera", str(tmp_path / "cam.json")]) == 2
    _one_line_error(capsys, "detect", "missing fy")


# ----------------------------------------------------------------------------- train


def test_train_bad_input_is_one_line_exit_2(tmp_path, capsys):
    f = pm.datasets.BearingFrame()
    assert main(["train", str(f.model_path), "--class-id", "b", "--output", str(tmp_path / "d.pmd")]) == 2
    _one_line_error(capsys, "train", "intrinsics")
    assert (
        main(
            [
                "train",
                str(tmp_path / "none.ply"),
                "--class-id",
                "b",
                "--output",
                str(tmp_path / "d.pmd"),
                "--fx",
                "500",
                "--fy",
                "500",
                "--cx",
                "320",
                "--cy",
                "240",
            ]
        )
        == 2
    )
    _one_line_error(capsys, "train", "none.ply")
    assert main(["train", str(f.model_path), "--output", "x"]) == 2  # --class-id is required
    _one_line_error(capsys, "train", "--class-id")


def test_train_writes_a_detector_that_detect_reads(tmp_path, capsys):
    f = pm.datasets.BearingFrame()
    cam = tmp_path / "camera.json"
    cam.write_text(json.dumps({"fx": f.K[0, 0], "fy": f.K[1, 1], "cx": f.K[0, 2], "cy": f.K[1, 2]}))
    det = tmp_path / "bearing.pmd"
    assert (
        main(
            [
                "train",
                str(f.model_path),
                "--class-id",
                "bearing",
                "--output",
                str(det),
                "--views",
                "12",
                "--radius",
                "0.6",
                "--camera",
                str(cam),
                "--modalities",
                "color_gradient",
            ]
        )
        == 0
    )
    assert "templates; wrote" in capsys.readouterr().out
    loaded = pm.linemod.Detector.load(str(det))
    assert loaded.class_ids == ["bearing"] and 0 < loaded.num_templates("bearing") <= 12
    assert main(["detect", str(det), str(f.path / "img0.png"), "--threshold", "50"]) == 0


# ----------------------------------------------------------------------------- demo


def test_demo_bad_input_is_one_line_exit_2(tmp_path, capsys):
    assert main(["demo", "--rate", "0"]) == 2
    _one_line_error(capsys, "demo", "--rate")
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main(["demo", "--output", str(blocker / "sub")]) == 2  # a file where the folder should go
    _one_line_error(capsys, "demo")


def test_demo_command_writes_its_files(tmp_path, capsys):
    assert main(["demo", "--output", str(tmp_path), "--quiet"]) == 0
    for name in ("setpoints.csv", "pose.json", "detection.png", "setpoint_profiles.png"):
        assert (tmp_path / name).is_file(), name


def test_detect_with_a_model_estimates_poses(tmp_path, bearing_detector, capsys):
    det, cam, _, f = bearing_detector
    out = tmp_path / "poses.json"
    assert (
        main(
            [
                "detect",
                str(det),
                str(f.path / "img0.png"),
                "--depth",
                str(f.path / "depth0.png"),
                "--camera",
                str(cam),
                "--threshold",
                "60",
                "--model",
                f"bearing={f.model_path}",
                "--json",
                str(out),
            ]
        )
        == 0
    )
    poses = json.loads(out.read_text())["poses"]
    assert poses and poses[0]["class_id"] == "bearing"
    T = np.array(poses[0]["T_cam_obj"])
    # the template was rendered at the ground truth: the estimate lies near it (the GT depth is ~4 cm off)
    assert np.linalg.norm(T[:3, 3] - f.T_cam_obj[:3, 3]) < 0.08
    assert main(["detect", str(det), str(f.path / "img0.png"), "--camera", str(cam), "--model", "nomesh"]) == 2
    _one_line_error(capsys, "detect", "CLASS_ID=MESH")


def _panda_line_poses(tmp_path, far):
    """Two poses of the Panda's tool (base frame): 5 cm down from a posture in reach, then ``far`` metres out."""
    pytest.importorskip("pinocchio")
    from posemotion import arm

    H0 = arm.load("panda").fk([0.0, -0.3, 0.0, -2.2, 0.0, 1.9, 0.8])
    H1, H2 = H0.copy(), H0.copy()
    H1[2, 3] -= 0.05
    H2[:3, 3] = H1[:3, 3] + [far, 0.0, 0.0]
    poses = tmp_path / "poses.json"
    poses.write_text(json.dumps({"start": H0.tolist(), "down": H1.tolist(), "out": H2.tolist()}))
    return poses


def test_plan_with_an_arm_writes_its_joint_trajectory(tmp_path, capsys):
    poses = _panda_line_poses(tmp_path, 0.1)
    joints = tmp_path / "joints.csv"
    assert main(["plan", str(poses), "--rest", "0.5", "--arm", "panda", "--joints", str(joints)]) == 0
    out = capsys.readouterr().out
    assert "panda_joint7" in out and "result: ok" in out
    assert joints.read_text().startswith("t,q_panda_joint1")


def test_plan_with_an_arm_names_the_motion_it_cannot_follow(tmp_path, capsys):
    poses = _panda_line_poses(tmp_path, 1.0)
    assert main(["plan", str(poses), "--rest", "0.5", "--arm", "panda"]) == 2
    _one_line_error(capsys, "plan", "the arm cannot follow the task: out:")
    assert main(["plan", str(poses), "--joints", str(tmp_path / "j.csv")]) == 2
    _one_line_error(capsys, "plan", "--joints needs --arm")
