"""From files to set-points: an RGB-D frame and a CAD model -> pose -> grasp task -> setpoints.csv.

The frame folder is laid out like the bundled ``bearing_rgbd`` (``img0.png``, ``depth0.png``
in mm, ``linemod_settings.yml`` with the intrinsics, ``pose0.yml`` with a reference pose,
the model ``lagergehaeuse.ply`` in mm). The pose comes from the LINEMOD + ICP pipeline
(`posemotion.pipelines`), or from ``--pose T.json`` (a 4x4 T_cam_obj in metres estimated
elsewhere). The camera is mounted as in ``posemotion demo`` (`demo_camera_mounting`).

    python examples/detect_and_grasp.py [--data DIR] [--pose T.json] [--output DIR] [--rate HZ]
"""

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion.app import demo
from posemotion.motion import setpoints


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=None, help="frame folder (default: the bundled bearing frame)")
    ap.add_argument("--pose", default=None, help="JSON file with a 4x4 T_cam_obj (skips perception)")
    ap.add_argument("--output", default=None, help="output folder (default: a temporary folder)")
    ap.add_argument("--rate", type=float, default=1000.0, help="set-points per second")
    args = ap.parse_args(argv)
    out = Path(args.output or tempfile.mkdtemp(prefix="detect-grasp-"))
    out.mkdir(parents=True, exist_ok=True)

    frame = pm.datasets.BearingFrame(args.data)
    mesh = pm.Mesh.load(frame.model_path, scale=0.001)
    print(
        f"frame {frame.path}: colour {frame.color.shape}, depth {frame.depth.shape}, "
        f"model {len(mesh.vertices)} vertices"
    )
    if args.pose:
        T_cam_obj = pm.validate_pose(np.asarray(json.loads(Path(args.pose).read_text()), float), args.pose)
        print(f"pose read from {args.pose}")
    else:
        from posemotion.app import bearing

        detector, _ = bearing.train_bearing_detector()
        hyp = bearing.estimate_bearing_pose(frame=frame, detector=detector)
        T_cam_obj = np.asarray(hyp.T_cam_obj, float)
        print(f"detected {hyp.class_id!r} (template {hyp.template_id}, score {hyp.score:.1f})")
    err = demo.pose_errors(T_cam_obj, frame.T_cam_obj, mesh, frame.K, frame.depth)
    print(
        f"against the reference: axis rotation {err.axis_rotation_deg:.2f} deg, reprojection "
        f"{err.reprojection_px:.2f} px; median depth residual {err.depth_residual_mm:.1f} mm"
    )

    T_base_cam = demo.demo_camera_mounting(frame)
    task = demo.plan_demo_task(T_cam_obj, mesh, T_base_cam)
    seq = task.build()
    for step, motion in zip(task.steps, seq.motions):
        print(
            f"  {step.name:16s} {motion.kind:8s} {motion.duration:6.2f} s -> tool at "
            f"{np.round(step.H_base_tool[:3, 3], 3).tolist()} m"
        )
    pts = setpoints.sample(seq, args.rate)
    csv = setpoints.write_csv(out / "setpoints.csv", pts)
    print(f"wrote {csv} ({len(pts)} set-points over {seq.duration:.2f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
