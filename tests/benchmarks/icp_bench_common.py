"""Shared inputs and per-library runners of the ICP benchmark and basin study.

Every library gets the same points, the same target normals (PCA over 20 neighbours,
computed once by posemotion; small_gicp estimates its own, it cannot take them), the
same initial poses T_target_source, iteration limit and correspondence cut.
Inputs: the Stanford bunny scans of tests/data/bunny_icp, bun045 (source) onto bun000
(target). Ground truth from bun.conf: x_common = R^T x + t (R from qx qy qz qw), so
T_common_scan = [R^T, t] and T_bun000_bun045 = T_common_000^-1 T_common_045.
"""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

import posemotion as pm

REPO = Path(__file__).resolve().parents[2]
DATA = REPO / "tests" / "data" / "bunny_icp"
PCL_BUILD = REPO / "build" / "bench_icp_pcl"


def quat_to_matrix(qx, qy, qz, qw):
    q = np.array([qw, qx, qy, qz], float)
    w, x, y, z = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def T_common_scan(scan: str) -> np.ndarray:
    for line in (DATA / "bun.conf").read_text().splitlines():
        f = line.split()
        if len(f) == 9 and f[0] == "bmesh" and f[1] == scan:
            T = np.eye(4)
            T[:3, :3] = quat_to_matrix(*map(float, f[5:9])).T
            T[:3, 3] = list(map(float, f[2:5]))
            return T
    raise KeyError(scan)


def bunny_pair(voxel: float = 0.0):
    """(source, target, target_normals, source_normals, T_gt) for bun045 -> bun000."""
    src = pm.read_point_cloud(str(DATA / "bun045.ply")).points
    tgt = pm.read_point_cloud(str(DATA / "bun000.ply")).points
    if voxel > 0:
        src, tgt = pm.voxel_downsample(src, voxel), pm.voxel_downsample(tgt, voxel)
    T_gt = np.linalg.inv(T_common_scan("bun000.ply")) @ T_common_scan("bun045.ply")
    return src, tgt, pm.estimate_normals(tgt, 20), pm.estimate_normals(src, 20), T_gt


def rotation_about(axis, angle, center):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    R = np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K
    P = np.eye(4)
    P[:3, :3] = R
    P[:3, 3] = center - R @ center
    return P


def perturbations(T_gt, source, angle_rad, offset, count, seed):
    """T_gt rotated by angle_rad about random axes through the source centroid (in the
    target frame), then shifted by `offset` metres in random directions."""
    rng = np.random.default_rng(seed)
    c = (source @ T_gt[:3, :3].T + T_gt[:3, 3]).mean(axis=0)
    out = []
    for _ in range(count):
        P = rotation_about(rng.normal(size=3), angle_rad, c)
        d = rng.normal(size=3)
        P[:3, 3] += offset * d / np.linalg.norm(d)
        out.append(P @ T_gt)
    return out


def pose_error(T, T_gt):
    """(rotation error in degrees, translation error in metres)."""
    D = T[:3, :3] @ T_gt[:3, :3].T
    s = np.linalg.norm([D[2, 1] - D[1, 2], D[0, 2] - D[2, 0], D[1, 0] - D[0, 1]]) / 2
    return np.degrees(np.arctan2(s, (np.trace(D) - 1) / 2)), float(np.linalg.norm(T[:3, 3] - T_gt[:3, 3]))


# --- runners: each returns a list of (T_target_source, milliseconds) per initial pose ---


def run_posemotion(src, tgt, tn, inits, iters, dist, threads, tol=1e-6, method="point_to_plane", sn=None, **options):
    """With method="gicp" the normals are not used and every call estimates the covariances
    of both clouds (options["covariance_neighbours"], default 20) inside the timed region."""
    out = []
    if method == "gicp":
        tn = sn = None
    for T0 in inits:
        t0 = time.perf_counter()
        r = pm.icp(
            src,
            tgt,
            T0,
            method=method,
            target_normals=tn,
            max_iterations=iters,
            max_distance=dist,
            num_threads=threads,
            rotation_tolerance=tol,
            translation_tolerance=tol,
            source_normals=sn,
            **options,
        )
        out.append((r.T_target_source, 1000 * (time.perf_counter() - t0)))
    return out


def open3d_available():
    try:
        import open3d  # noqa: F401

        return True
    except Exception:
        return False


def run_open3d(src, tgt, tn, inits, iters, dist, converge=True):
    import open3d as o3d

    reg = o3d.pipelines.registration
    s = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(src))
    t = o3d.geometry.PointCloud(o3d.utility.Vector3dVector(tgt))
    t.normals = o3d.utility.Vector3dVector(tn)
    eps = 1e-6 if converge else 0.0
    crit = reg.ICPConvergenceCriteria(relative_fitness=eps, relative_rmse=eps, max_iteration=iters)
    out = []
    for T0 in inits:
        t0 = time.perf_counter()
        r = reg.registration_icp(s, t, dist, T0, reg.TransformationEstimationPointToPlane(), crit)
        out.append((np.asarray(r.transformation), 1000 * (time.perf_counter() - t0)))
    return out


def small_gicp_available():
    try:
        import small_gicp  # noqa: F401

        return True
    except Exception:
        return False


def run_small_gicp(src, tgt, inits, iters, dist, threads, converge=True):
    import small_gicp

    s = small_gicp.PointCloud(src)
    t = small_gicp.PointCloud(tgt)
    tree_for_normals = small_gicp.KdTree(t, num_threads=threads)
    small_gicp.estimate_normals(t, tree_for_normals, num_neighbors=20, num_threads=threads)
    out = []
    for T0 in inits:
        t0 = time.perf_counter()
        tree = small_gicp.KdTree(t, num_threads=threads)  # counted: the others build theirs too
        r = small_gicp.align(
            t,
            s,
            tree,
            T0,
            registration_type="PLANE_ICP",
            max_correspondence_distance=dist,
            num_threads=threads,
            max_iterations=iters,
            rotation_epsilon=1e-6 if converge else 0.0,
            translation_epsilon=1e-6 if converge else 0.0,
        )
        out.append((np.asarray(r.T_target_source), 1000 * (time.perf_counter() - t0)))
    return out


def run_small_gicp_gicp(src, tgt, inits, iters, dist, threads, k=20, converge=True, tol=1e-6, covariances_once=False):
    """small_gicp's GICP; like run_posemotion(method="gicp") every call builds the KD-trees
    and estimates both clouds' covariances (k neighbours) inside the timed region, unless
    covariances_once (then they are estimated once, outside it; the target tree is still
    built per call, as in run_small_gicp)."""
    import small_gicp

    out = []
    eps = tol if converge else 0.0

    def prepare():
        s, t = small_gicp.PointCloud(src), small_gicp.PointCloud(tgt)
        s_tree = small_gicp.KdTree(s, num_threads=threads)
        t_tree = small_gicp.KdTree(t, num_threads=threads)
        small_gicp.estimate_covariances(s, s_tree, num_neighbors=k, num_threads=threads)
        small_gicp.estimate_covariances(t, t_tree, num_neighbors=k, num_threads=threads)
        return s, t, t_tree

    if covariances_once:
        s, t, _ = prepare()
    for T0 in inits:
        t0 = time.perf_counter()
        if covariances_once:
            t_tree = small_gicp.KdTree(t, num_threads=threads)
        else:
            s, t, t_tree = prepare()
        r = small_gicp.align(
            t,
            s,
            t_tree,
            T0,
            registration_type="GICP",
            max_correspondence_distance=dist,
            num_threads=threads,
            max_iterations=iters,
            rotation_epsilon=eps,
            translation_epsilon=eps,
        )
        out.append((np.asarray(r.T_target_source), 1000 * (time.perf_counter() - t0)))
    return out


def pcl_binary():
    """Path of bench_icp_pcl, configured and built into build/bench_icp_pcl on first use."""
    exe = PCL_BUILD / "bench_icp_pcl"
    if not exe.exists():
        env = dict(os.environ, CMAKE_POLICY_VERSION_MINIMUM="3.5")
        cmake = shutil.which("cmake") or "cmake"
        subprocess.run(
            [
                cmake,
                "-S",
                str(REPO / "tests/benchmarks/bench_icp_pcl"),
                "-B",
                str(PCL_BUILD),
                "-DCMAKE_BUILD_TYPE=Release",
            ],
            check=True,
            env=env,
            stdout=subprocess.DEVNULL,
        )
        subprocess.run([cmake, "--build", str(PCL_BUILD), "-j2"], check=True, env=env, stdout=subprocess.DEVNULL)
    return exe


def _write_cloud(path, P, N):
    with open(path, "wb") as f:
        f.write(struct.pack("<q", len(P)))
        f.write(np.ascontiguousarray(np.hstack([P, N]), dtype="<f8").tobytes())


def run_pcl(src, sn, tgt, tn, inits, iters, dist, method="point_to_plane", eps=1e-8):
    exe = pcl_binary()
    with tempfile.TemporaryDirectory() as d:
        _write_cloud(f"{d}/s.bin", src, sn)
        _write_cloud(f"{d}/t.bin", tgt, tn)
        with open(f"{d}/p.bin", "wb") as f:
            f.write(struct.pack("<q", len(inits)))
            f.write(np.ascontiguousarray(np.array(inits), dtype="<f8").tobytes())
        text = subprocess.run(
            [str(exe), f"{d}/s.bin", f"{d}/t.bin", f"{d}/p.bin", method, str(iters), str(dist), str(eps)],
            check=True,
            capture_output=True,
            text=True,
        ).stdout
    out = []
    for line in text.splitlines():
        v = line.split()
        out.append((np.array(list(map(float, v[:16]))).reshape(4, 4), float(v[16])))
    return out


# --- basin of convergence ---

BASIN_ANGLES_DEG = tuple(range(0, 91, 10))
BASIN_MAX_DISTANCE = 0.02  # m; the same cut for every library
BASIN_ITERATIONS = 100


def success(T, T_gt, max_rot_deg=1.0, max_trans=0.002):
    rot, trans = pose_error(T, T_gt)
    return rot < max_rot_deg and trans < max_trans


def basin_study(runner, src, T_gt, axes, angles_deg=BASIN_ANGLES_DEG, seed=0):
    """Success rate per initial rotation error: for each angle, `axes` random axes through
    the source centroid (pure rotation, the same axes for every library given the seed).
    `runner(inits)` returns [(T, ms), ...]. Returns (rates, median ms per registration)."""
    rates, times = [], []
    for a in angles_deg:
        inits = perturbations(T_gt, src, np.radians(a), 0.0, axes, seed=seed + a)
        res = runner(inits)
        rates.append(float(np.mean([success(T, T_gt) for T, _ in res])))
        times += [ms for _, ms in res]
    return rates, float(np.median(times))


def basin_runners(src, tgt, tn, sn, libraries, threads=1):
    """Runner per library name, all with BASIN_MAX_DISTANCE and BASIN_ITERATIONS."""
    d, it = BASIN_MAX_DISTANCE, BASIN_ITERATIONS
    cov = {}  # GICP covariances (20 neighbours), estimated once, outside the timed calls

    def run_gicp(inits):
        if not cov:
            cov["source_covariances"] = pm.estimate_covariances(src, 20, num_threads=threads)
            cov["target_covariances"] = pm.estimate_covariances(tgt, 20, num_threads=threads)
        return run_posemotion(src, tgt, tn, inits, it, d, threads, method="gicp", **cov)

    table = {
        "posemotion point_to_plane": lambda I: run_posemotion(src, tgt, tn, I, it, d, threads),
        "posemotion symmetric": lambda I: run_posemotion(src, tgt, tn, I, it, d, threads, method="symmetric", sn=sn),
        "Open3D point-to-plane": lambda I: run_open3d(src, tgt, tn, I, it, d),
        "PCL ICPWithNormals": lambda I: run_pcl(src, sn, tgt, tn, I, it, d),
        "PCL ICPWithNormals symmetric": lambda I: run_pcl(src, sn, tgt, tn, I, it, d, method="symmetric"),
        "small_gicp PLANE_ICP": lambda I: run_small_gicp(src, tgt, I, it, d, threads),
        "posemotion gicp": run_gicp,
        "small_gicp GICP": lambda I: run_small_gicp_gicp(src, tgt, I, it, d, threads, covariances_once=True),
    }
    return {name: table[name] for name in libraries}
