"""Each script in examples/ runs (fast options) and does what it says."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import posemotion as pm
from posemotion.motion import setpoints

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def _run(script, *args, timeout=300):
    return subprocess.run(
        [sys.executable, str(EXAMPLES / script), *map(str, args)], capture_output=True, text=True, timeout=timeout
    )


def test_grasp_bottle_passes_through_h0_h5_within_the_limits(tmp_path):
    r = _run("grasp_bottle.py", "--output", tmp_path, "--rate", "500")
    assert r.returncode == 0, r.stderr
    assert "all checks passed" in r.stdout
    for name in ("screw to side", "screw to pre-grasp", "linear approach", "lift", "pour"):
        assert name in r.stdout
    assert (tmp_path / "bottle_profiles.png").stat().st_size > 10_000
    t, H, twist = setpoints.read_csv(tmp_path / "bottle_setpoints.csv")
    np.testing.assert_allclose(H[0], pm.validate_pose(pm.tasks.BOTTLE_POSES["H0"]), atol=1e-9)
    np.testing.assert_allclose(H[-1], pm.tasks.BOTTLE_POSES["H5"], atol=1e-8)
    # the report's motion 5 pours at 0.3 rad/s about y, turning about the tool origin (H4 = H5 position)
    pour = np.linalg.norm(H[:, :3, 3] - pm.tasks.BOTTLE_POSES["H5"][:3, 3], axis=1) < 1e-9
    assert np.abs(twist[pour, 1]).max() == pytest.approx(0.3, rel=1e-3)
    assert np.abs(twist[pour, 3:]).max() < 1e-6  # (the lift arriving at H4 is within 1e-9 m)


def test_detect_and_grasp_from_a_pose_file(tmp_path):
    f = pm.datasets.BearingFrame()
    pose = tmp_path / "T.json"
    pose.write_text(json.dumps(f.T_cam_obj.tolist()))
    r = _run("detect_and_grasp.py", "--pose", pose, "--output", tmp_path, "--rate", "100")
    assert r.returncode == 0, r.stderr
    assert "linear approach" in r.stdout and "reprojection 0.00 px" in r.stdout
    t, H, _ = setpoints.read_csv(tmp_path / "setpoints.csv")
    np.testing.assert_allclose(np.diff(t)[:-1], 0.01, atol=1e-9)


def test_detect_and_grasp_with_perception(tmp_path):
    r = _run("detect_and_grasp.py", "--output", tmp_path, "--rate", "100")
    assert r.returncode == 0, r.stderr
    assert "detected" in r.stdout and (tmp_path / "setpoints.csv").is_file()


def test_similarity_curve_runs(tmp_path):
    r = _run("similarity_curve.py", "--step", "10", "--observations", "2", "--output", tmp_path)
    assert r.returncode == 0, r.stderr
    rows = [line.split() for line in r.stdout.splitlines() if line.strip()[:1] in "-0123456789"]
    assert [float(row[0]) for row in rows] == [-20.0, -10.0, 0.0, 10.0, 20.0]
    # at the registered angle 0 the set registered at 0 is recognised
    assert rows[2][-1] == "0"
    assert (tmp_path / "similarity_curve.png").is_file()


def test_examples_bad_option_exits_2():
    r = _run("grasp_bottle.py", "--rate", "x")
    assert r.returncode == 2 and "--rate" in r.stderr


def test_bottle_on_panda_prints_every_margin(tmp_path):
    pytest.importorskip("pinocchio")
    r = _run("bottle_on_panda.py", "--output", tmp_path, "--rate", "250")
    assert r.returncode == 0, r.stderr
    for j in range(1, 8):
        assert f"panda_joint{j}" in r.stdout
    assert "tracking error" in r.stdout and "result: ok" in r.stdout and "within its limits" in r.stdout
    assert (tmp_path / "bottle_joint_profiles.png").stat().st_size > 10_000
    assert (tmp_path / "bottle_joints.csv").read_text().startswith("t,q_panda_joint1")
