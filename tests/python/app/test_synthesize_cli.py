"""`posemotion synthesize`: BOP scenes from a models folder that `posemotion evaluate` reads."""

import json
from pathlib import Path

from posemotion.app.cli import main

MODELS = str(Path(__file__).resolve().parents[2] / "data" / "lmo_sample" / "models")


def test_synthesize_then_evaluate_the_scene(tmp_path, capsys):
    out = tmp_path / "synthetic"
    argv = ["synthesize", MODELS, "--scenes", "1", "--images", "2", "--objects", "1", "10", "--output", str(out)]
    assert main(argv + ["--quiet"]) == 0
    assert "1 scenes of 2 images" in capsys.readouterr().out
    info = json.loads((out / "models" / "models_info.json").read_text())
    assert sorted(info) == ["1", "10"] and "symmetries_discrete" in info["10"]  # copied from LM-O's models_info
    assert main(["evaluate", str(out / "000000"), "--estimator", "oracle", "--quiet"]) == 0
    assert capsys.readouterr().out.splitlines()[0].split()[:2] == ["object", "metric"]


def test_synthesize_errors_are_one_line(tmp_path, capsys):
    assert main(["synthesize", str(tmp_path), "--scenes", "1", "--output", str(tmp_path / "o")]) == 2
    assert "no obj_<id>.ply model" in capsys.readouterr().err
    assert main(["synthesize", MODELS, "--scenes", "0", "--output", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert (
        err.startswith("posemotion synthesize: error: argument --scenes: expected an integer >= 1")
        and len(err.splitlines()) == 1
    )
    assert main(["synthesize", MODELS, "--scenes", "1", "--objects", "4", "--output", str(tmp_path / "o")]) == 2
    assert "--objects: no model for [4]" in capsys.readouterr().err
