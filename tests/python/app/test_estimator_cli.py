"""`posemotion evaluate` with the LINEMOD pose estimator (small template budget: a smoke test;
the real-frame figures come from tests/benchmarks/bench_pose_lmo.py)."""

from pathlib import Path

from posemotion.app.cli import main

LMO = str(Path(__file__).resolve().parents[2] / "data" / "lmo_sample")


def test_evaluate_linemod_trains_caches_and_scores(tmp_path, capsys):
    args = ["evaluate", LMO, "--objects", "1", "--templates", "60", "--cache", str(tmp_path), "--quiet"]
    assert main(args) == 0
    out = capsys.readouterr().out
    assert "obj" in out or "1" in out
    cached = list(tmp_path.glob("bop-*.pmlm"))
    assert len(cached) == 1
    stamp = cached[0].stat().st_mtime_ns
    assert main(args) == 0  # second run loads the cache
    assert cached[0].stat().st_mtime_ns == stamp


def test_evaluate_rejects_bad_templates(tmp_path, capsys):
    assert main(["evaluate", LMO, "--objects", "1", "--templates", "0", "--cache", str(tmp_path)]) == 2
    assert "templates" in capsys.readouterr().err


def test_evaluate_splits_templates_over_distances(tmp_path, capsys):
    args = [
        "evaluate",
        LMO,
        "--objects",
        "1",
        "--templates",
        "40",
        "--radius",
        "0.8",
        "1.1",
        "--cache",
        str(tmp_path),
        "--quiet",
    ]
    assert main(args) == 0
    capsys.readouterr()
    assert main(["evaluate", LMO, "--objects", "1", "--radius", "-1", "--cache", str(tmp_path)]) == 2
    assert "radius" in capsys.readouterr().err


def test_evaluate_takes_inplane_angles_and_an_elevation_band(tmp_path, capsys):
    base = ["evaluate", LMO, "--objects", "1", "--templates", "8", "--radius", "0.9", "--cache", str(tmp_path)]
    assert main(base + ["--inplane", "-20", "20", "--elevation", "0", "90", "--quiet"]) == 0
    capsys.readouterr()
    assert len(list(tmp_path.glob("bop-*.pmlm"))) == 1
    assert main(base + ["--elevation", "60", "10"]) == 2
    assert "elevation: expected -90 <= min < max <= 90" in capsys.readouterr().err
