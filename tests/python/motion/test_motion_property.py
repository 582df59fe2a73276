"""Seeded randomized property test of motions through the Python API (the heavy one, 1e5
cases by default, is the C++ test test_motion --gtest_filter=MotionProperty*). Size:
POSEMOTION_PY_PROPERTY_CASES (default 300). Per case, with poses whose relative angle is
0, within 1e-12 of 0 or pi, pi or uniform, and limits over 6 decades (norm or per axis):
end pose within 1e-9 m / 1e-9 rad, sampled velocity/acceleration/jerk within every limit
(1e-9 relative), and twist/acceleration/jerk equal to numpy finite differences of the
sampled poses/twists/accelerations (vectorised sampling)."""

import os

import numpy as np

import posemotion as pm

CASES = int(os.environ.get("POSEMOTION_PY_PROPERTY_CASES", "300"))


def random_rotation(rng, angle):
    axis = rng.normal(size=3)
    return pm.rodrigues(axis / np.linalg.norm(axis), angle)


def random_limit(rng):
    scale = 10.0 ** rng.uniform(-3, 3)
    return float(scale) if rng.random() < 0.5 else tuple(scale * 10.0 ** rng.uniform(0, 1, 3))


def random_case(rng):
    angle = rng.choice(
        [0.0, rng.uniform(0, 2e-12), np.pi - rng.uniform(0, 1e-12), np.pi, rng.uniform(0, np.pi), rng.uniform(0, np.pi)]
    )
    H_a = np.eye(4)
    H_a[:3, :3] = random_rotation(rng, rng.uniform(0, np.pi))
    H_a[:3, 3] = rng.uniform(-1, 1, 3)
    H_b = np.eye(4)
    H_b[:3, :3] = random_rotation(rng, angle) @ H_a[:3, :3]
    H_b[:3, 3] = H_a[:3, 3] + (0 if rng.random() < 0.2 else rng.uniform(-1, 1, 3))
    names = [
        "linear_velocity",
        "linear_acceleration",
        "linear_jerk",
        "angular_velocity",
        "angular_acceleration",
        "angular_jerk",
    ]
    raw = {n: random_limit(rng) for n in names}
    return H_a, H_b, raw


def within(x, bound):
    if isinstance(bound, float):
        return np.linalg.norm(x, axis=-1).max() <= bound * (1 + 1e-9)
    return (np.abs(x) <= np.asarray(bound) * (1 + 1e-9)).all()


def test_random_motions():
    rng = np.random.default_rng(20261213)
    for k in range(CASES):
        H_a, H_b, raw = random_case(rng)
        m = pm.plan_motion(H_a, H_b, pm.MotionLimits(**raw))
        H_end = pm.validate_pose(H_b)
        T = m.duration
        end = m.pose(T)
        assert np.linalg.norm(end[:3, 3] - H_end[:3, 3]) <= 1e-9, k
        assert np.linalg.norm(pm.so3_log(end[:3, :3] @ H_end[:3, :3].T)) <= 1e-9, k
        t = np.sort(np.concatenate([rng.uniform(0, T, 400), m.profile.switch_times]))
        tw, acc, jerk = m.twist(t), m.acceleration(t), m.jerk(t)
        assert within(tw[:, :3], raw["angular_velocity"]) and within(tw[:, 3:], raw["linear_velocity"]), k
        assert within(acc[:, :3], raw["angular_acceleration"]) and within(acc[:, 3:], raw["linear_acceleration"]), k
        assert within(jerk[:, :3], raw["angular_jerk"]) and within(jerk[:, 3:], raw["linear_jerk"]), k
        if T == 0:
            continue
        # Central differences inside every non-empty segment of the profile.
        sw = np.asarray(m.profile.switch_times)
        seg = np.diff(sw)
        h = 1e-4 * seg[seg > 0].min()
        centres = sw[:-1][seg > 0] + 0.5 * seg[seg > 0]
        Hp, Hm = m.pose(centres + h), m.pose(centres - h)
        v_fd = (Hp[:, :3, 3] - Hm[:, :3, 3]) / (2 * h)
        w_fd = np.array([pm.so3_log(a[:3, :3] @ b[:3, :3].T) for a, b in zip(Hp, Hm)]) / (2 * h)
        a_fd = (m.twist(centres + h) - m.twist(centres - h)) / (2 * h)
        j_fd = (m.acceleration(centres + h) - m.acceleration(centres - h)) / (2 * h)
        V, A, J = m.profile.v_max, m.profile.a_max, m.profile.j_max
        rho = np.linalg.norm(m.screw.r) if m.kind != "linear" else 0.0
        L = np.hypot(rho, m.screw.pitch) if m.kind != "linear" else 1.0
        rounding = 1e-15 * (T + 10) / h  # time-argument and value rounding amplified by 1/h
        for fd, exact, scale in (
            (w_fd, m.twist(centres)[:, :3], V),
            (v_fd, m.twist(centres)[:, 3:], V * L),
            (a_fd, m.acceleration(centres), A * L + V * V * rho + A),
            (j_fd, m.jerk(centres), J * L + rho * (V**3 + 3 * V * A) + J),
        ):
            err = np.abs(fd - exact).max()
            assert err <= 1e-6 * scale + rounding * (scale + 1), (k, m.kind, err, scale)
