"""Render speed (and depth agreement) benchmark; prints tables. Not collected by pytest.

    python tests/benchmarks/bench_render.py [--views 300] [--repeats 3]

Renders the LINEMOD "ape" (tests/data/lmo_sample/models/obj_000001.ply, 11,678 faces)
at 640x480 with the LINEMOD intrinsics from template-training viewpoints (a hemisphere
at 0.6 m and, for a larger footprint, 0.3 m), through every public path: pm.render full
frame (all five outputs read), full frame reading only depth and mask, cropped,
depth-only, and the threaded batch pm.render_many on 1 and 2 threads.

Reference, when installed (`pip install open3d`, the `bench` extra): Open3D's CPU
ray caster (RaycastingScene, Embree, nthreads=1) producing the same full-frame depth
image, timed in the same run; the ratio column is ours / Open3D. The depth agreement of the two is
printed as well (median, 99th percentile and max of |z_ours - z_open3d| on pixels both
hit, and the pixels that only one of them hits); Open3D's half-pixel convention is
compensated. No OpenGL/EGL renderer runs on these GPU-less machines.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

import posemotion as pm

ROOT = Path(__file__).resolve().parents[2]
K = np.array([[572.4114, 0, 325.2611], [0, 573.57043, 242.04899], [0, 0, 1]])
SIZE = (640, 480)
TARGET = 500.0  # renders/s per core (issue 5)


def best_rate(fn, n, repeats):
    """Best of `repeats`: (renders per wall-clock second, renders per CPU-second of this
    process). On a shared machine the CPU-time rate is the per-core figure."""
    wall = cpu = 0.0
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall = max(wall, n / (time.perf_counter() - t0))
        cpu = max(cpu, n / (time.process_time() - c0))
    return wall, cpu


def open3d_reference(mesh, views):
    try:
        import open3d as o3d
    except ImportError:
        return None
    scene = o3d.t.geometry.RaycastingScene()
    tmesh = o3d.t.geometry.TriangleMesh()
    tmesh.vertex.positions = o3d.core.Tensor(mesh.vertices.astype(np.float32))
    tmesh.triangle.indices = o3d.core.Tensor(mesh.faces.astype(np.int32))
    scene.add_triangles(tmesh)
    # Open3D's pinhole rays go through (u + 0.5, v + 0.5): its pixel centres are at half
    # integers, ours (and OpenCV's) at integers. Shift its principal point by +0.5 so
    # that both sample the same rays (measured: then the depths agree to 1e-7 m).
    K_o3d = K.copy()
    K_o3d[:2, 2] += 0.5
    K_t = o3d.core.Tensor(K_o3d)

    def depth(T):
        rays = scene.create_rays_pinhole(K_t, o3d.core.Tensor(T), SIZE[0], SIZE[1])
        t_hit = scene.cast_rays(rays, nthreads=1)["t_hit"].numpy()  # one core, as ours
        # t_hit is the ray parameter for rays of direction R^T K^-1 [u v 1] (unit z in the
        # camera), so it is the camera-frame z; inf where nothing is hit.
        return np.where(np.isfinite(t_hit), t_hit, 0.0).astype(np.float32)

    return depth


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--views", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()

    mesh = pm.Mesh.load(ROOT / "tests/data/lmo_sample/models/obj_000001.ply", scale=0.001)
    print(
        "wall/s: renders per wall-clock second; per CPU-s: renders per CPU-second of this process\n"
        "(the per-core rate, robust to other load); / target: per CPU-s over 500; / open3d: per CPU-s\n"
        "over Open3D's per CPU-s (depth only for Open3D, so the ratio favours it)"
    )
    print(
        f"mesh: {mesh}, closed {mesh.is_closed}, diameter {mesh.diameter * 1000:.1f} mm; image {SIZE[0]}x{SIZE[1]}; "
        f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} (shared machine)"
    )
    reference = open3d_reference(mesh, None)
    if reference is None:
        print("reference: open3d not installed (pip install open3d): no ratio column")

    for radius in (0.6, 0.3):
        n_dirs = max(1, args.views // 3)
        views = pm.sample_views(n=n_dirs, radius=radius, inplane=[-30, 0, 30])
        n = len(views)
        mean_px = np.mean([pm.render(mesh, T, K, crop=True, normals=False, color=False).mask.size for T in views[::10]])
        print(f"\nradius {radius} m: {n} views, mean crop {mean_px:.0f} px")

        def full_all():
            for T in views:
                r = pm.render(mesh, T, K, size=SIZE)
                r.depth, r.depth_mm, r.normals, r.color, r.mask  # noqa: B018 (materialise all)

        def full_depth_mask():
            for T in views:
                r = pm.render(mesh, T, K, size=SIZE)
                r.depth, r.mask  # noqa: B018

        cases = [
            ("render, full frame, all 5 outputs", 1, full_all),
            ("render, full frame, depth + mask read", 1, full_depth_mask),
            ("render, crop=True", 1, lambda: [pm.render(mesh, T, K, crop=True) for T in views]),
            (
                "render, crop, depth only",
                1,
                lambda: [pm.render(mesh, T, K, crop=True, normals=False, color=False) for T in views],
            ),
            (
                "render, crop, cull_back='auto'",
                1,
                lambda: [pm.render(mesh, T, K, crop=True, cull_back="auto") for T in views],
            ),
            ("render_many, 1 thread (crop)", 1, lambda: pm.render_many(mesh, views, K, threads=1)),
            ("render_many, 2 threads (crop)", 2, lambda: pm.render_many(mesh, views, K, threads=2)),
            (
                "render_many, 2 threads, cull 'auto'",
                2,
                lambda: pm.render_many(mesh, views, K, threads=2, cull_back="auto"),
            ),
        ]
        ref_cpu = None
        if reference is not None:
            ref_wall, ref_cpu = best_rate(lambda: [reference(T) for T in views], n, args.repeats)
        header = f"{'case':40s} {'wall/s':>8s} {'ms':>6s} {'per CPU-s':>10s} {'/ target':>9s}"
        if ref_cpu:
            header += f" {'/ open3d':>9s}"
        print(header)
        for name, _threads, fn in cases:
            wall, cpu = best_rate(fn, n, args.repeats)
            line = f"{name:40s} {wall:8.0f} {1000 / wall:6.2f} {cpu:10.0f} {cpu / TARGET:9.2f}"
            if ref_cpu:
                line += f" {cpu / ref_cpu:9.2f}"
            print(line)
        if ref_cpu:
            print(
                f"{'open3d RaycastingScene depth (reference)':40s} {ref_wall:8.0f} {1000 / ref_wall:6.2f} "
                f"{ref_cpu:10.0f} {'':9s} {1.0:9.2f}"
            )
            diffs, only_one, total = [], 0, 0
            for T in views:
                ours = pm.render(mesh, T, K, normals=False, color=False).depth
                theirs = reference(T)
                both = (ours > 0) & (theirs > 0)
                only_one += int(((ours > 0) ^ (theirs > 0)).sum())
                total += int(both.sum())
                diffs.append(np.abs(ours[both] - theirs[both]))
            d = np.concatenate(diffs) * 1000
            print(
                f"depth vs open3d over {n} views: median {np.median(d):.2e} mm, 99th pct "
                f"{np.percentile(d, 99):.2e} mm, max {d.max():.2e} mm; pixels hit by one only: "
                f"{only_one} of {total}"
            )


if __name__ == "__main__":
    main()
