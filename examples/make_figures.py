"""Regenerate the README's figures in examples/figures/ (run after a change to perception or planning).

    python examples/make_figures.py [--output examples/figures]

Runs ``posemotion demo`` (full perception) and the bottle example, and keeps small PNGs:
``demo_detection.png`` (cropped around the part), ``demo_setpoint_profiles.png`` and
``bottle_profiles.png`` (and with the ``[arm]`` extra ``demo_joint_profiles.png``).
"""

import argparse
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import posemotion as pm
from posemotion.app import demo, plots

HERE = Path(__file__).resolve().parent


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", default=str(HERE / "figures"))
    args = ap.parse_args(argv)
    out = Path(args.output)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        r = demo.run_demo(Path(tmp) / "demo")
        f = pm.datasets.BearingFrame()
        mesh = pm.Mesh.load(f.model_path, scale=0.001)
        e = r.errors
        plots.plot_detection(
            out / "demo_detection.png",
            f.color,
            f.K,
            mesh.vertices,
            r.T_cam_obj,
            f.T_cam_obj,
            margin=60,
            title=f"{e.axis_rotation_deg:.1f} deg, {e.reprojection_px:.1f} px, {e.depth_residual_mm:.1f} mm",
        )
        shutil.copy(r.files["profiles"], out / "demo_setpoint_profiles.png")
        if "joint_profiles" in r.files:  # the [arm] extra: the Panda's joints against their limits
            shutil.copy(r.files["joint_profiles"], out / "demo_joint_profiles.png")
        subprocess.run(
            [sys.executable, str(HERE / "grasp_bottle.py"), "--output", tmp], check=True, stdout=subprocess.DEVNULL
        )
        shutil.copy(Path(tmp) / "bottle_profiles.png", out / "bottle_profiles.png")
    for p in sorted(out.glob("*.png")):
        print(f"{p} ({p.stat().st_size // 1024} KB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
