"""Basin of convergence of ICP: success rate (final error within 1 deg and 2 mm of the
bun.conf pose) against the initial rotation error, 0-90 deg in 10 deg steps, for
posemotion (point-to-plane, symmetric, generalized ICP), Open3D, PCL (and small_gicp's
PLANE_ICP and GICP when installed), on the same inputs.

Inputs: bun045 -> bun000 voxel-downsampled to 2.5 mm (~4.7k points), target normals
from 20 neighbours shared by all libraries (the GICP runs use covariances from 20 neighbours,
estimated once per library outside the timed calls), initial poses = the true pose rotated
about random axes through the source centroid (the same axes for every library),
100 iterations at most, 2 cm correspondence cut, one thread.

    .venv/bin/python tests/benchmarks/bench_icp_basin.py [--axes 50]
"""

from __future__ import annotations

import argparse
import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
os.environ.setdefault("OMP_NUM_THREADS", "1")

import icp_bench_common as c


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--axes", type=int, default=50, help="random axes per angle (default 50)")
    args = ap.parse_args()
    src, tgt, tn, sn, T_gt = c.bunny_pair(0.0025)
    libraries = [
        "posemotion point_to_plane",
        "posemotion symmetric",
        "posemotion gicp",
        "PCL ICPWithNormals",
        "PCL ICPWithNormals symmetric",
    ]
    if c.open3d_available():
        libraries.append("Open3D point-to-plane")
    if c.small_gicp_available():
        libraries += ["small_gicp PLANE_ICP", "small_gicp GICP"]
    runners = c.basin_runners(src, tgt, tn, sn, libraries)
    print(
        f"ICP basin of convergence: bun045 -> bun000, {len(src)}/{len(tgt)} points, {args.axes} axes per "
        f"angle, success = within 1 deg and 2 mm, {c.BASIN_ITERATIONS} iterations max, "
        f"{c.BASIN_MAX_DISTANCE * 100:.0f} cm cut"
    )
    header = f"{'library':<30}" + "".join(f"{a:>6d}" for a in c.BASIN_ANGLES_DEG) + f"{'ms/reg':>9}{'wall s':>8}"
    print(header)
    for name, run in runners.items():
        t0 = time.time()
        rates, ms = c.basin_study(run, src, T_gt, args.axes)
        print(
            f"{name:<30}" + "".join(f"{100 * r:6.0f}" for r in rates) + f"{ms:9.1f}{time.time() - t0:8.1f}", flush=True
        )
    print("(success rate in percent per initial rotation error in degrees)")


if __name__ == "__main__":
    main()
