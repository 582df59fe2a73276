"""The 1-DoF soft motion profile is time-optimal: its duration equals Ruckig's (an
independent time-optimal jerk-limited solver, PyPI `ruckig`) for rest-to-rest moves with
identical limits, to 1e-9 relative, on 1e4 random (D, V, A, J) over 6 decades each."""

import os

import numpy as np
import pytest

import posemotion as pm

ruckig = pytest.importorskip("ruckig")

CASES = int(os.environ.get("POSEMOTION_RUCKIG_CASES", "10000"))


def ruckig_duration(otg, inp, traj, D, V, A, J):
    inp.current_position = [0.0]
    inp.current_velocity = [0.0]
    inp.current_acceleration = [0.0]
    inp.target_position = [D]
    inp.target_velocity = [0.0]
    inp.target_acceleration = [0.0]
    inp.max_velocity = [V]
    inp.max_acceleration = [A]
    inp.max_jerk = [J]
    result = otg.calculate(inp, traj)
    assert result == ruckig.Result.Working, result
    return traj.duration


def test_duration_equals_ruckig_time_optimal():
    rng = np.random.default_rng(20261213)
    otg = ruckig.Ruckig(1)
    inp = ruckig.InputParameter(1)
    traj = ruckig.Trajectory(1)
    # Distances and limits over 6 decades each.
    D, V, A, J = (10.0 ** rng.uniform(-3, 3, CASES) for _ in range(4))
    worst = 0.0
    cases_seen = set()
    for d, v, a, j in zip(D, V, A, J):
        ours = pm.SoftMotionProfile(d, v, a, j)
        ref = ruckig_duration(otg, inp, traj, d, v, a, j)
        rel = abs(ours.duration - ref) / ref
        worst = max(worst, rel)
        assert rel < 1e-9, (d, v, a, j, ours.duration, ref)
        cases_seen.add((ours.t_v > 0, ours.t_a > 0))
    # All three cases of algorithm 3 were exercised.
    # (t_v > 0, t_a > 0): cruise with constant acceleration, no cruise with constant
    # acceleration (case 2), and neither (case 3) all occur.
    assert {(True, True), (False, True), (False, False)} <= cases_seen
    print(f"worst relative duration difference to Ruckig: {worst:.2e}")


def test_report_algorithm3_typo_would_not_be_time_optimal():
    # Case 2 with the report's A^2/(4J) under the root gives a different duration than the
    # time-optimal one (Ruckig), the corrected form matches it.
    d, v, a, j = 1.0, 1.0, 0.5, 2.0
    otg, inp, traj = ruckig.Ruckig(1), ruckig.InputParameter(1), ruckig.Trajectory(1)
    ref = ruckig_duration(otg, inp, traj, d, v, a, j)
    t_j = a / j
    typo = 4 * t_j + 2 * (np.sqrt(a * a / (4 * j) + d / a) - 1.5 * t_j)
    assert abs(pm.SoftMotionProfile(d, v, a, j).duration - ref) < 1e-9 * ref
    assert abs(typo - ref) > 1e-3
