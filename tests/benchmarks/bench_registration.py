"""Templates registered from a rendered board sequence (no mesh) against mesh-trained ones.

For each LINEMOD object and pair of online-learning thresholds: an orbit of FRAMES rendered
RGB-D frames (Kinect-like noise, posemotion.render.sensor_noise) of the object standing on a
5 x 7 ArUco board, registered with Detector.learn(t_low, t_high), masks from the depth above the
board and the virtual origin as object frame; then as many template sets rendered from the mesh
(Fibonacci over the orbit's elevation band, and the registered sets' own views). TEST other
views of the same set-up (random azimuth and elevation in the band, 0.55-0.7 m) are estimated
with the same mesh-free pose step (orientation from the set + roll, position by eq. 3.26).
Columns: sets added / frames, covered solid angle (sr), the solid-angle model's predicted
error for those sets over it (deg), the median angle of a test view to the nearest registered
set, median rotation errors (deg) and their ratio registered / mesh, median position errors (mm).

    python tests/benchmarks/bench_registration.py [--frames 240] [--turns 3] [--test 50] [--objects 6 5] [--quick]
"""

import argparse
import time
from pathlib import Path

import numpy as np

from posemotion.calibration import Board, registration_experiment
from posemotion.io import Mesh

DATA = Path(__file__).resolve().parents[1] / "data" / "lmo_sample" / "models"
K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
BOARD = {"type": "aruco_grid", "dictionary": "6X6_100", "markers_x": 5, "markers_y": 7, "marker_length": 40,
         "separation": 10, "units": "mm", "origin_offset": "center", "platform_radius": 70}  # fmt: skip
NAMES = {1: "ape", 5: "can", 6: "cat", 8: "driller", 9: "duck", 10: "eggbox", 11: "glue", 12: "holepuncher"}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=240)
    ap.add_argument("--test", type=int, default=50)
    ap.add_argument("--turns", type=float, default=3.0)
    ap.add_argument("--objects", type=int, nargs="+", default=[6, 5])
    ap.add_argument("--thresholds", type=float, nargs="+", default=[80, 90, 70, 90], help="t_low t_high pairs")
    ap.add_argument("--quick", action="store_true", help="30 frames, 10 test views, one object and pair")
    args = ap.parse_args()
    if args.quick:
        args.frames, args.test, args.objects, args.thresholds = 30, 10, args.objects[:1], args.thresholds[:2]
    pairs = list(zip(args.thresholds[0::2], args.thresholds[1::2]))
    board = Board.from_dict(BOARD)
    print(f"{args.frames} frames on a {args.turns:g}-turn orbit (elevation 25-70 deg, 0.6 m), {args.test} test views")
    head = (
        f"{'object':>8s} {'t_low':>5s} {'t_high':>6s} {'sets/frames':>11s} {'sr':>5s} {'pred':>5s} {'near':>5s} "
        f"{'rot reg':>7s} {'rot fib':>7s} {'rot same':>8s} {'ratio':>5s} {'ratio same':>10s} "
        f"{'pos reg':>7s} {'pos fib':>7s} {'match':>5s} {'s':>5s}"
    )
    print(head)
    print("-" * len(head))
    for obj in args.objects:
        mesh = Mesh.load(DATA / f"obj_{obj:06d}.ply", scale=0.001)
        for t_low, t_high in pairs:
            t0 = time.perf_counter()
            r = registration_experiment(
                mesh, board, K, n_frames=args.frames, n_test=args.test, t_low=t_low, t_high=t_high,
                turns=args.turns, progress=False,
            )  # fmt: skip
            s = r.summary()
            print(
                f"{NAMES.get(obj, obj):>8s} {t_low:5.0f} {t_high:6.0f} {s['sets_added']:>5d}/{s['frames']:<5d} "
                f"{s['covered_solid_angle_sr']:5.2f} {s['predicted_error_deg']:5.1f} "
                f"{s['median_nearest_set_deg']:5.1f} "
                f"{s['median_rotation_deg_registered']:7.1f} {s['median_rotation_deg_mesh']:7.1f} "
                f"{s['median_rotation_deg_mesh_same_views']:8.1f} {s['ratio']:5.2f} {s['ratio_same_views']:10.2f} "
                f"{s['median_position_mm_registered']:7.1f} {s['median_position_mm_mesh']:7.1f} "
                f"{s['matched_registered']:5.2f} {time.perf_counter() - t0:5.0f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
