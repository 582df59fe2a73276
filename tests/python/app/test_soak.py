"""The short version of the soak test (tests/benchmarks/soak.py): repeated matching and
set-point sampling keep resident memory flat and give identical results, and repeated pose
estimates are identical with one and two threads."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

SOAK = Path(__file__).resolve().parents[2] / "benchmarks" / "soak.py"


@pytest.fixture(scope="module")
def soak():
    spec = importlib.util.spec_from_file_location("soak", SOAK)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_memory_curve_detects_a_trend_but_not_an_oscillation(soak):
    curve = soak.MemoryCurve(100, points=10)
    curve.samples = [(i, 100.0 + i) for i in range(0, 101, 10)]  # a leak of 1 MB per step
    assert curve.growth() > 0.3
    curve.samples = [(i, 100.0 + 20.0 * (i // 10 % 2)) for i in range(0, 101, 10)]  # a buffer freed and taken
    assert abs(curve.growth()) < 0.05
    assert curve.spread() == (100.0, 120.0)


def test_sampling_in_chunks_keeps_memory_flat_and_results_identical(soak):
    ok, report = soak.soak_sampler(2_000_000, chunk=100_000)
    assert ok, report


def test_repeated_matching_keeps_memory_flat_and_matches_identical(soak):
    ok, report = soak.soak_matcher(120, None)
    assert ok, report


def test_repeated_estimates_are_identical_with_one_and_two_threads(soak):
    ok, report = soak.soak_estimator(4, 2, None)
    assert "2/2 checks" in report, report
