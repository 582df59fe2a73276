"""The Stanford bunny scans of tests/data/bunny_icp for the ICP tests: bun.conf poses,
pose errors and the seeded starts of tests/benchmarks/icp_bench_common."""

from pathlib import Path

import numpy as np

DATA = Path(__file__).resolve().parents[2] / "data" / "bunny_icp"


def quat_to_matrix(qx, qy, qz, qw):
    w, x, y, z = np.array([qw, qx, qy, qz]) / np.linalg.norm([qw, qx, qy, qz])
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def T_common(scan):
    # bun.conf: x_common = R^T x + t (verified in tests/cpp/icp/test_bunny_icp.cpp).
    for line in (DATA / "bun.conf").read_text().splitlines():
        f = line.split()
        if len(f) == 9 and f[1] == scan:
            T = np.eye(4)
            T[:3, :3] = quat_to_matrix(*map(float, f[5:9])).T
            T[:3, 3] = list(map(float, f[2:5]))
            return T
    raise KeyError(scan)


def errors(T, T_gt):
    D = T[:3, :3] @ T_gt[:3, :3].T
    s = np.linalg.norm([D[2, 1] - D[1, 2], D[0, 2] - D[2, 0], D[1, 0] - D[0, 1]]) / 2
    return np.degrees(np.arctan2(s, (np.trace(D) - 1) / 2)), np.linalg.norm(T[:3, 3] - T_gt[:3, 3])


def perturbations(T_gt, source, angle, offset, count, seed):
    # The starts of tests/benchmarks/icp_bench_common.perturbations (same seed, same poses).
    rng = np.random.default_rng(seed)
    c = (source @ T_gt[:3, :3].T + T_gt[:3, 3]).mean(axis=0)
    out = []
    for _ in range(count):
        a = rng.normal(size=3)
        a /= np.linalg.norm(a)
        K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
        P = np.eye(4)
        P[:3, :3] = R
        P[:3, 3] = c - R @ c
        d = rng.normal(size=3)
        P[:3, 3] += offset * d / np.linalg.norm(d)
        out.append(P @ T_gt)
    return out
