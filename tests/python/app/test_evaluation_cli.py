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
