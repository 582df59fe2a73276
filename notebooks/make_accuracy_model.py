"""Generates accuracy_model.ipynb (run: python notebooks/make_accuracy_model.py).

The notebook draws the report's solid-angle accuracy model (section 3.4.3, eqs. 3.21 and
3.25) and compares it with the orientation error measured with LINEMOD on rendered
views (`posemotion.experiments.measured_orientation_error`). Set
POSEMOTION_ACCURACY_TEST_VIEWS for more test views per template count (default 40).
"""

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

cells = [
    new_markdown_cell(
        "# Orientation accuracy against the number of template sets (report section 3.4.3)\n\n"
        "The report's model: N template sets spread uniformly over the hemisphere (2 pi sr) each own a "
        "cap of 2 pi / N sr; a cap of half apex angle e has solid angle 2 pi (1 - cos e), so "
        "N = ceil(1 / (1 - cos e)) (eq. 3.21, written for the half angle) and the orientation error of a "
        "view matched to its nearest template set is at most e = arccos(1 - 1/N) (eq. 3.25; the report's "
        "typos are discussed in `posemotion.accuracy`).\n\n"
        "Measured: a LINEMOD detector (colour gradients + depth normals) trained on N Fibonacci view "
        "directions over the upper hemisphere (in-plane angle fixed, so N counts view directions as in the "
        "model; 0.6 m) is shown random other views (uniform over the hemisphere); the error is the angle "
        "between the test view direction and that of the best-matching template set. The *nearest* error "
        "is the angle to the nearest template direction: what a perfect matcher would reach, i.e. the "
        "sampling error the model describes. Figures go to `notebooks/figures/`."
    ),
    new_code_cell(
        "import os, time\n"
        "from pathlib import Path\n"
        "import numpy as np\n"
        "import matplotlib\n"
        "matplotlib.use('Agg')\n"
        "import matplotlib.pyplot as plt\n"
        "import posemotion as pm\n"
        "from posemotion import experiments as ex\n"
        "FIG = Path(os.environ.get('POSEMOTION_FIGURES_DIR', 'figures')); FIG.mkdir(exist_ok=True)\n"
        "ROOT = Path('..').resolve()\n"
        "N_TEST = int(os.environ.get('POSEMOTION_ACCURACY_TEST_VIEWS', '40'))\n"
        "mesh = pm.Mesh.load(ROOT / 'tests/data/lmo_sample/models/obj_000001.ply', scale=0.001)  # ape"
    ),
    new_markdown_cell("## The model: N(theta) and theta(N)"),
    new_code_cell(
        "n = np.unique(np.logspace(1, 4, 200).astype(int))\n"
        "theta = np.array([pm.accuracy.accuracy_for_templates(int(k)) for k in n])\n"
        "e = np.radians(np.linspace(1, 30, 200))\n"
        "N = np.array([pm.accuracy.templates_for_accuracy(x) for x in e])\n"
        "fig, axs = plt.subplots(1, 2, figsize=(11, 3.8))\n"
        "axs[0].loglog(n, np.degrees(theta)); axs[0].set_xlabel('number of template sets N [-]')\n"
        "axs[0].set_ylabel('orientation error theta_error [deg]'); axs[0].set_title('theta(N), eq. 3.25')\n"
        "axs[1].semilogy(np.degrees(e), N); axs[1].set_xlabel('orientation error theta_error [deg]')\n"
        "axs[1].set_ylabel('template sets N [-]'); axs[1].set_title('N(theta), eq. 3.21')\n"
        "for ax in axs: ax.grid(alpha=0.3, which='both')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'accuracy_model_curves.png', dpi=110)\n"
        "for k in (30, 100, 300, 1000, 3000):\n"
        "    print(f'N = {k:5d}: theta_error = {np.degrees(pm.accuracy.accuracy_for_templates(k)):.2f} deg')\n"
        "for d in (1, 2, 5, 10):\n"
        "    print(f'theta_error = {d:2d} deg: N = {pm.accuracy.templates_for_accuracy(np.radians(d))}')"
    ),
    new_markdown_cell(
        "## Predicted against measured\n"
        "The model bounds the error of the nearest template for an ideal tiling of the sphere by caps. On a "
        "Fibonacci spiral the caps are not circles: over the whole hemisphere the largest nearest-template "
        "angle reaches about 1.6 times the model's bound (`tests/python/test_accuracy.py`; a few random test "
        "views rarely hit those worst spots), the mean is below it. LINEMOD's best match is not always the nearest template "
        "(its similarity is flat near the registered view, section 3.5), which adds error on top."
    ),
    new_code_cell(
        "t0 = time.perf_counter()\n"
        "results = [ex.measured_orientation_error(mesh, k, n_test=N_TEST, seed=k) for k in (30, 100, 300, 1000)]\n"
        "print(f'{time.perf_counter() - t0:.1f} s, {N_TEST} test views per N')\n"
        "rows = [r.summary() for r in results]\n"
        'print(f\'{"N":>5s} {"model":>7s} | {"nearest: mean":>13s} {"median":>7s} {"max":>6s} | \'\n'
        '      f\'{"matched: mean":>13s} {"median":>7s} {"max":>6s} | {"rotation mean":>13s} {"found":>6s}\')\n'
        "for s in rows:\n"
        '    print(f\'{s["n"]:5d} {s["predicted_deg"]:7.2f} | {s["nearest_mean_deg"]:13.2f} {s["nearest_median_deg"]:7.2f} \'\n'
        '          f\'{s["nearest_max_deg"]:6.2f} | {s["matched_mean_deg"]:13.2f} {s["matched_median_deg"]:7.2f} \'\n'
        '          f\'{s["matched_max_deg"]:6.2f} | {s["rotation_mean_deg"]:13.2f} {s["found_fraction"]:6.2f}\')\n'
        "ns = np.array([s['n'] for s in rows])\n"
        "fig, ax = plt.subplots(figsize=(7.5, 4.5))\n"
        "ax.loglog(n, np.degrees(theta), 'k-', label='model arccos(1 - 1/N) (eq. 3.25)')\n"
        "ax.loglog(ns, [s['nearest_mean_deg'] for s in rows], 's--', color='C0', label='nearest template: mean')\n"
        "ax.loglog(ns, [s['nearest_max_deg'] for s in rows], 'v:', color='C0', label='nearest template: max')\n"
        "ax.loglog(ns, [s['matched_mean_deg'] for s in rows], 'o-', color='C3', label='LINEMOD best match: mean')\n"
        "ax.loglog(ns, [s['matched_median_deg'] for s in rows], 'd-', color='C1', label='LINEMOD best match: median')\n"
        "ax.loglog(ns, [s['matched_max_deg'] for s in rows], '^:', color='C3', label='LINEMOD best match: max')\n"
        "ax.set_xlabel('number of template sets N (view directions) [-]'); ax.set_ylabel('view-direction error [deg]')\n"
        "ax.set_title(f'predicted vs measured orientation error ({N_TEST} random views per N)')\n"
        "ax.grid(alpha=0.3, which='both'); ax.legend(fontsize=7)\n"
        "fig.tight_layout(); fig.savefig(FIG / 'accuracy_model_measured.png', dpi=110)"
    ),
]

nb = new_notebook(
    cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}
)
nbformat.write(nb, Path(__file__).with_name("accuracy_model.ipynb"))
