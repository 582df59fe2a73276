"""`posemotion evaluate` and `posemotion train` with --workers / --scheduler: the same files
as the in-process run, and a one-line error saying what to install when Dask is missing."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

import posemotion as pm
from posemotion.app.cli import main

ROOT = Path(__file__).resolve().parents[3]
LMO = str(ROOT / "tests/data/lmo_sample")
MODELS = ROOT / "tests/data/lmo_sample/models"
HINT = 'pip install "posemotion[distributed]"'


def one_line_error(capsys, command, *needles):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith(f"posemotion {command}: error:"), err
    for n in needles:
        assert n in lines[0], err


def train_args(tmp_path, output):
    cam = tmp_path / "camera.json"
    cam.write_text(json.dumps({"fx": 572.4114, "fy": 573.57043, "cx": 325.2611, "cy": 242.04899}))
    return [
        "train",
        str(MODELS / "obj_000001.ply"),
        str(MODELS / "obj_000005.ply"),
        "--class-id",
        "ape",
        "can",
        "--output",
        str(output),
        "--views",
        "6",
        "--camera",
        str(cam),
    ]


@pytest.fixture
def without_dask(monkeypatch):
    """Importing distributed fails, as on an installation without the extra."""
    monkeypatch.setitem(sys.modules, "distributed", None)


@pytest.mark.parametrize(
    "command",
    [
        ["evaluate", LMO, "--estimator", "oracle", "--workers", "2"],
        ["evaluate", LMO, "--estimator", "oracle", "--scheduler", "tcp://localhost:8786"],
        "train",
    ],
)
def test_without_dask_the_engine_options_say_what_to_install(without_dask, tmp_path, capsys, command):
    if command == "train":
        command = [*train_args(tmp_path, tmp_path / "d.pmlm"), "--workers", "2"]
    assert main(command) == 2
    one_line_error(capsys, command[0], HINT)
    assert not (tmp_path / "d.pmlm").exists()


def test_without_dask_the_in_process_run_works(without_dask, tmp_path, capsys):
    assert main(["evaluate", LMO, "--estimator", "oracle", "--objects", "1", "--quiet"]) == 0
    assert "AR" in capsys.readouterr().out
    assert main(train_args(tmp_path, tmp_path / "d.pmlm")) == 0
    assert pm.linemod.Detector.load(str(tmp_path / "d.pmlm")).class_ids == ["ape", "can"]


@pytest.mark.parametrize(
    "extra, needle",
    [
        (["--workers", "0"], "--workers: expected a positive number"),
        (["--workers", "two"], "--workers: expected a number"),
        (["--workers", "2", "--scheduler", "tcp://localhost:8786"], "not allowed with argument"),
    ],
)
def test_bad_engine_options_are_usage_errors(capsys, extra, needle):
    assert main(["evaluate", LMO, "--estimator", "oracle", *extra]) == 2
    one_line_error(capsys, "evaluate", needle)


def test_train_needs_one_class_id_per_mesh(tmp_path, capsys):
    args = train_args(tmp_path, tmp_path / "d.pmlm")
    args.remove("can")
    assert main(args) == 2
    one_line_error(capsys, "train", "--class-id: expected one id per mesh (2), got 1")


def csv_without(path, column):
    rows = Path(path).read_text().splitlines()
    k = rows[0].split(",").index(column)
    return [",".join(c for i, c in enumerate(r.split(",")) if i != k) for r in rows]


def test_evaluate_on_a_scheduler_writes_the_serial_files(dask_client, tmp_path, capsys):
    address = dask_client.scheduler.address
    for name, extra in (("serial", []), ("dask", ["--scheduler", address])):
        args = ["evaluate", LMO, "--estimator", "oracle", "--objects", "1", "5", "--quiet"]
        args += ["--csv", str(tmp_path / f"{name}.csv"), "--bop-csv", str(tmp_path / f"{name}-bop.csv")]
        args += ["--frames", str(tmp_path / f"{name}.jsonl")]
        assert main([*args, *extra]) == 0
    capsys.readouterr()
    ms = "mean_time_per_frame_ms"
    assert csv_without(tmp_path / "dask.csv", ms) == csv_without(tmp_path / "serial.csv", ms)
    assert csv_without(tmp_path / "dask-bop.csv", "time") == csv_without(tmp_path / "serial-bop.csv", "time")
    assert len((tmp_path / "dask.jsonl").read_text().splitlines()) == 1 + 20


def test_train_on_a_local_cluster_writes_the_serial_detector(tmp_path, capsys):
    pytest.importorskip("distributed")
    assert main(train_args(tmp_path, tmp_path / "serial.pmlm")) == 0
    assert main([*train_args(tmp_path, tmp_path / "dask.pmlm"), "--workers", "1"]) == 0
    out = capsys.readouterr().out
    assert "templates; wrote" in out and "ape: " in out and "can: " in out
    assert (tmp_path / "dask.pmlm").read_bytes() == (tmp_path / "serial.pmlm").read_bytes()
