"""`posemotion evaluate` with the debug oracle estimator."""

import csv
from pathlib import Path

from posemotion.app.cli import main

LMO = str(Path(__file__).resolve().parents[3] / "tests/data/lmo_sample")


def test_evaluate_oracle_prints_table_and_writes_csv(tmp_path, capsys):
    out_csv = tmp_path / "eval.csv"
    assert (
        main(["evaluate", LMO, "--estimator", "oracle", "--objects", "1", "11", "--csv", str(out_csv), "--quiet"]) == 0
    )
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].split()[:2] == ["object", "metric"]
    row11 = next(line.split() for line in lines if line.split()[:1] == ["11"])
    assert row11[1] == "ADD-S" and row11[2] == "13" and row11[4] == "1.000"
    rows = list(csv.DictReader(open(out_csv)))
    assert [r["obj_id"] for r in rows] == ["1", "11", "all"] and rows[2]["instances"] == "33"


def test_evaluate_errors_are_one_line(tmp_path, capsys):
    assert main(["evaluate", LMO, "--estimator", "nope"]) == 2
    assert "--estimator: expected 'linemod' or 'oracle'" in capsys.readouterr().err
    assert main(["evaluate", str(tmp_path), "--estimator", "oracle"]) == 2
    assert "not a BOP scene" in capsys.readouterr().err
    assert main(["evaluate", LMO, "--estimator", "oracle", "--objects", "4"]) == 2
    assert "objects: [4] not annotated" in capsys.readouterr().err
    assert main(["evaluate", LMO, "--threshold", "150"]) == 2
    assert "percentage in (0, 100]" in capsys.readouterr().err
    assert main(["evaluate", LMO, "--edge-refine", "-1", "--objects", "1", "--templates", "4", "--quiet"]) == 2
    assert "--edge-refine: expected an integer >= 0" in capsys.readouterr().err


def test_evaluate_known_instances_with_the_oracle(capsys):
    assert main(["evaluate", LMO, "--estimator", "oracle", "--known-instances", "--objects", "5", "--quiet"]) == 0
    table = capsys.readouterr().out.splitlines()
    row = next(line.split() for line in table if line.split()[:1] == ["5"])
    assert row[3] == "1.000"  # every instance found: the oracle answers only the frame's targets


def test_evaluate_writes_bop_results_and_scores_them_back(tmp_path, capsys):
    results = tmp_path / "posemotion_lmo-test.csv"
    args = ["evaluate", LMO, "--objects", "1", "11", "--quiet"]
    assert main([*args, "--estimator", "oracle", "--bop-csv", str(results)]) == 0
    out = capsys.readouterr().out
    table = out.split("wrote")[0]
    head = table.splitlines()[0]
    assert "AR VSD" in head and "AR MSSD" in head and "Proj 5px" in head
    assert "VSD needs a depth image" in table  # LINEMOD-Occluded's sample has no depth
    lines = results.read_text().splitlines()
    assert lines[0] == "scene_id,im_id,obj_id,score,R,t,time" and len(lines) == 1 + 150  # every hypothesis
    assert main([*args, "--results", str(results)]) == 0
    assert capsys.readouterr().out == table  # the same scores, the same times


def test_evaluate_bad_results_file_is_one_line(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("scene_id,im_id,obj_id,score,R,t,time\n2,3,1,0.5,1 0 0,0 0 500,1\n")
    assert main(["evaluate", LMO, "--results", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "line 2 R: expected 9 finite numbers" in err
    assert main(["evaluate", LMO, "--results", str(tmp_path / "missing.csv")]) == 2
    assert "missing.csv" in capsys.readouterr().err
