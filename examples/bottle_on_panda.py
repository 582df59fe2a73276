"""The report's bottle-pouring example tracked by a Franka Panda in joint space.

The Panda stands where it can follow the whole task (`posemotion.arm.BOTTLE_H_WORLD_BASE`:
hung at the shoulder it cannot reach H0 and H1), with the report's tool frame on its gripper
(`posemotion.arm.T_TCP_REPORT_TOOL`). Prints the margin of every joint to its limits, the
peak joint speed and acceleration against the Panda's limits, the tracking error, the least
manipulability and the self-collision check, and writes ``bottle_joints.csv`` and
``bottle_joint_profiles.png``. Exit code 1 when the Panda cannot follow the task.

    python examples/bottle_on_panda.py [--output DIR] [--rate HZ] [--no-figure]
"""

import argparse
import sys
import tempfile
from pathlib import Path

from posemotion import arm
from posemotion.motion.tasks import TaskInfeasibleError, bottle_pouring_task


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--output", default=None, help="folder for the CSV and the figure (default: a temporary one)")
    ap.add_argument("--rate", type=float, default=1000.0, help="set-points per second (default: %(default)s)")
    ap.add_argument("--no-figure", action="store_true")
    args = ap.parse_args(argv)
    out = Path(args.output or tempfile.mkdtemp(prefix="bottle-panda-"))
    out.mkdir(parents=True, exist_ok=True)
    panda = arm.load("panda", H_world_base=arm.BOTTLE_H_WORLD_BASE, T_frame_tool=arm.T_TCP_REPORT_TOOL)
    task = bottle_pouring_task()
    seq = task.build()
    names = [s.name for s in task.steps]
    result = panda.follow(seq, rate=args.rate, steps=names)
    report = result.feasibility
    print(f"Panda at H_world_base =\n{arm.BOTTLE_H_WORLD_BASE}")
    print(f"{len(result.t)} set-points at {args.rate:g} Hz over {seq.duration:.2f} s")
    print(report.table())
    print(f"wrote {result.trajectory.write_csv(out / 'bottle_joints.csv')}")
    if not args.no_figure:
        from posemotion.app.joint_plots import plot_joint_profiles

        times = task.step_times(seq)
        path = plot_joint_profiles(
            out / "bottle_joint_profiles.png",
            result,
            panda.limits,
            [(n, *times[n]) for n in names],
            [(e.name, e.time) for e in task.events(seq)],
            title="report's bottle example on a Panda: joints against their limits (dashed)",
        )
        print(f"wrote {path}")
    if not report.ok:
        print(TaskInfeasibleError(report.message), file=sys.stderr)
        return 1
    print("the Panda follows every set-point within its limits")
    return 0


if __name__ == "__main__":
    sys.exit(main())
