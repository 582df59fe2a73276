"""The report's turntable experiment (section 3.5.1, figures 3.14-3.16) on rendered views.

Template sets are registered at 0 and -10 degrees; the similarity of noisy observed views
with each set is recorded from -20 to +20 degrees and printed as mean and standard
deviation, with the angles where the recognised set switches. The model is the bundled
bearing housing unless ``--model`` names another (PLY/OBJ, ``--scale`` to metres).

    python examples/similarity_curve.py [--step DEG] [--observations N] [--output DIR]
"""

import argparse
import sys
import tempfile
from pathlib import Path

import posemotion as pm


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=None, help="mesh file (default: the bundled bearing housing)")
    ap.add_argument("--scale", type=float, default=0.001, help="model units to metres (default: mm)")
    ap.add_argument("--step", type=int, default=1, help="observed angle step, degrees")
    ap.add_argument("--observations", type=int, default=100, help="noisy frames per angle (report: about 100)")
    ap.add_argument("--output", default=None, help="folder for similarity_curve.png (default: a temporary folder)")
    ap.add_argument("--no-figure", action="store_true")
    args = ap.parse_args(argv)

    from posemotion import experiments  # the experiments component

    model = args.model or pm.datasets.BearingFrame().model_path
    mesh = pm.Mesh.load(model, scale=args.scale)
    curve = experiments.similarity_curve(
        None,
        mesh,
        registered_deg=(0.0, -10.0),
        observed_deg=range(-20, 21, args.step),
        observations=args.observations,
        name=Path(model).stem,
    )
    print(
        f"{'angle':>6s} "
        + " ".join(f"{'set ' + format(r, 'g') + ' deg':>16s}" for r in curve.registered)
        + "  recognised"
    )
    for i, x in enumerate(curve.x):
        cells = " ".join(f"{curve.mean[k, i]:8.2f} ± {curve.std[k, i]:5.2f}" for k in range(len(curve.registered)))
        print(f"{x:6.1f} {cells}  {curve.registered[curve.recognised[i]]:g}")
    print("recognised set switches at " + (", ".join(f"{s:g}" for s in curve.switch_x) or "no angle") + " deg")
    if not args.no_figure:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt

        out = Path(args.output or tempfile.mkdtemp(prefix="similarity-"))
        out.mkdir(parents=True, exist_ok=True)
        fig, ax = plt.subplots(figsize=(7, 4))
        experiments.plot_similarity_curve(curve, ax)
        ax.set_title(f"{Path(model).stem}: similarity against turntable angle (section 3.5.1)", fontsize=9)
        fig.tight_layout()
        fig.savefig(out / "similarity_curve.png", dpi=100)
        print(f"wrote {out / 'similarity_curve.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
