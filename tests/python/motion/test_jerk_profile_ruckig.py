"""The 1-DoF profile from a moving state is time-optimal: on random states (p0, v0, a0) that
are not at rest, its duration and its position, velocity and acceleration along the way
equal Ruckig's (an independent time-optimal jerk-limited solver, PyPI `ruckig`) to 1e-9.

States are safe (|v0| <= V, |a0| <= A and the acceleration can be brought to zero within
V): from any other state no profile keeps the limits, and Ruckig's recovery from one is a
different, documented choice. A share of the states sits on a bound (v0 = +-V, a0 = +-A,
v0 = 0 or a0 = 0). Targets are at least 1e-4 away in scale units, above Ruckig's own
position precision (1e-8 absolute)."""

import os

import numpy as np
import pytest

from posemotion.motion import plan_profile_stop, plan_profile_to_rest

ruckig = pytest.importorskip("ruckig")

CASES = int(os.environ.get("POSEMOTION_RUCKIG_CASES", "10000"))


def random_safe_states(rng, n):
    """(v0, a0, target, V, A, J) with p0 = 0, limits over 3 decades."""
    out = []
    while len(out) < n:
        V, A, J = 10.0 ** rng.uniform(-1.5, 1.5, 3)
        v, a = rng.uniform(-V, V), rng.uniform(-A, A)
        kind = rng.integers(5)
        if kind == 1:
            v = rng.choice([-V, V])
        elif kind == 2:
            a = rng.choice([-A, A])
        elif kind == 3:
            v = 0.0
        elif kind == 4:
            a = 0.0
        v_stop = v + a * abs(a) / (2 * J)
        if abs(v) > V or abs(v_stop) > V * (1 - 1e-9):
            continue
        scale = V * V / A + A * V / J + v * v / A
        target = rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-4, 1) * scale
        out.append((float(v), float(a), float(target), float(V), float(A), float(J)))
    return out


def ruckig_profile(otg, inp, traj, v, a, target, V, A, J):
    inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [v], [a]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [target], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A], [J]
    result = otg.calculate(inp, traj)
    assert result == ruckig.Result.Working, (result, v, a, target, V, A, J)
    return traj


def test_moving_state_profiles_equal_ruckig():
    rng = np.random.default_rng(20261216)
    otg, inp, traj = ruckig.Ruckig(1), ruckig.InputParameter(1), ruckig.Trajectory(1)
    worst_t = worst_state = 0.0
    reversals = 0
    for v, a, target, V, A, J in random_safe_states(rng, CASES):
        ours = plan_profile_to_rest(0.0, v, a, target, V, A, J)
        ref = ruckig_profile(otg, inp, traj, v, a, target, V, A, J)
        dt = abs(ours.duration - ref.duration) / max(1.0, ref.duration)
        assert dt < 1e-9, (v, a, target, V, A, J, ours.duration, ref.duration)
        worst_t = max(worst_t, dt)
        times = ref.duration * np.array([0.1, 0.3, 0.5, 0.7, 0.9])
        p, vel, acc = ours.position(times), ours.velocity(times), ours.acceleration(times)
        for i, t in enumerate(times):
            rp, rv, ra = (x[0] for x in ref.at_time(t))
            err = max(
                abs(p[i] - rp) / max(1.0, abs(target)), abs(vel[i] - rv) / max(1.0, V), abs(acc[i] - ra) / max(1.0, A)
            )
            assert err < 1e-9, (v, a, target, V, A, J, t, (p[i], vel[i], acc[i]), (rp, rv, ra))
            worst_state = max(worst_state, err)
        reversals += bool(np.any(np.sign(ours.velocity(times)) * np.sign(target) < 0))
    # The sample covers moving away from the target (reversals) often.
    assert reversals > CASES // 20
    print(f"worst duration difference {worst_t:.2e}, worst state difference {worst_state:.2e}, {reversals} reversals")


def test_stop_equals_ruckig_velocity_interface():
    """The shortest stop is Ruckig's time-optimal velocity control to (0, 0)."""
    rng = np.random.default_rng(7)
    otg, inp, traj = ruckig.Ruckig(1), ruckig.InputParameter(1), ruckig.Trajectory(1)
    inp.control_interface = ruckig.ControlInterface.Velocity
    for v, a, _, V, A, J in random_safe_states(rng, 2000):
        inp.current_position, inp.current_velocity, inp.current_acceleration = [0.0], [v], [a]
        inp.target_velocity, inp.target_acceleration = [0.0], [0.0]
        inp.max_velocity, inp.max_acceleration, inp.max_jerk = [V], [A], [J]
        assert otg.calculate(inp, traj) == ruckig.Result.Working
        ours = plan_profile_stop(0.0, v, a, V, A, J)
        assert abs(ours.duration - traj.duration) < 1e-9 * max(1.0, traj.duration), (v, a, V, A, J)
        end = traj.at_time(traj.duration)[0][0]
        assert abs(ours.position(ours.duration) - end) < 1e-9 * max(1.0, abs(end))


def test_bad_input_names_the_argument():
    with pytest.raises(ValueError, match="v0"):
        plan_profile_to_rest(0.0, float("nan"), 0.0, 1.0, 1.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="velocity bound"):
        plan_profile_to_rest(0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0)
    with pytest.raises(ValueError, match="t: time is NaN"):
        plan_profile_stop(0.0, 1.0, 0.0, 1.0, 1.0, 1.0).position(float("nan"))
