"""Generates similarity_curves.ipynb (run: python notebooks/make_similarity_curves.py).

The notebook repeats the turntable experiment of the report's section 3.5 (figures
3.14-3.16) on rendered, noisy views of bundled meshes, and the experiments recommended in
section 3.6.2 (similarity against distance, roll and modality combinations). All the
machinery is `posemotion.experiments`; the notebook only chooses the objects and draws.
Set POSEMOTION_SIMILARITY_OBSERVATIONS for more noisy frames per angle (default 100 for
the turntable curves, a quarter of it for the other experiments, to keep the notebook fast).
"""

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

cells = [
    new_markdown_cell(
        "# LINEMOD similarity against orientation (report section 3.5) and the experiments of 3.6.2\n\n"
        "The report puts a Kinect 40 cm above a turntable, 100 cm from the object, looking down; registers "
        "one template set at 0 degrees (and in a second run at -10 degrees); and records the similarity of "
        "the observed view from -20 to +20 degrees in 1-degree steps, about 100 frames per degree, plotted "
        "as the mean with 2-sigma error bars (figures 3.14-3.16: washing brush, Rubik's cube, rolling pin).\n\n"
        "Here the scene is rendered (`posemotion.experiments`, see its module doc): the bundled LINEMOD "
        "meshes (ape, driller, glue; millimetres, vertex colours) and the bearing housing, on a plain table "
        "plane, LINEMOD Kinect intrinsics, 640x480. Every observed angle is rendered once and then "
        "copied with Kinect-like noise (`NoiseModel`: axial depth noise of Nguyen et al. 2012, "
        "sigma_z = 1.2 mm + 1.9 mm/m^2 (z - 0.4 m)^2, rounded to mm, dropout at depth edges; colour "
        "Gaussian noise of 2.5 DN and a global gain N(1, 0.05) per frame for the illumination). The "
        "similarity of a frame with a template set is the best `Match.similarity` (percent of the set's "
        "maximum score) in a window around the object, as the detector reports it (positions on its grid of "
        "T = 5 pixels; a per-pixel search reads up to ~5 points higher, `tests/benchmarks/bench_experiments.py`). Modalities: colour gradients and depth normals "
        "unless stated. Figures go to `notebooks/figures/`."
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
        "OBS = int(os.environ.get('POSEMOTION_SIMILARITY_OBSERVATIONS', '100'))\n"
        "OBS_SMALL = max(5, OBS // 4)\n"
        "meshes = {\n"
        "    'ape (obj_000001)': pm.Mesh.load(ROOT / 'tests/data/lmo_sample/models/obj_000001.ply', scale=0.001),\n"
        "    'driller (obj_000008)': pm.Mesh.load(ROOT / 'tests/data/lmo_sample/models/obj_000008.ply', scale=0.001),\n"
        "    'glue (obj_000011)': pm.Mesh.load(ROOT / 'tests/data/lmo_sample/models/obj_000011.ply', scale=0.001),\n"
        "    'bearing housing': pm.Mesh.load(ROOT / 'python/posemotion/data/bearing_rgbd/lagergehaeuse.ply', scale=0.001),\n"
        "}\n"
        "for k, m in meshes.items():\n"
        "    print(f'{k:22s} diameter {m.diameter * 1000:6.1f} mm, {len(m.faces)} faces, colours: {m.colors is not None}')"
    ),
    new_markdown_cell(
        "## The noise model\n"
        "Axial depth noise against depth (Nguyen et al. 2012), and the measured standard deviation of the "
        "model's output on a flat 1 m patch (rounding to whole millimetres adds 1/12 mm^2 of variance)."
    ),
    new_code_cell(
        "noise = ex.NoiseModel()\n"
        "z = np.linspace(0.5, 2.0, 100)\n"
        "rng = np.random.default_rng(0)\n"
        "zs = np.array([0.6, 1.0, 1.4, 1.8])\n"
        "measured = [noise.depth(np.full((64, 64), zi, np.float32), 20, rng).std() for zi in zs]\n"
        "fig, ax = plt.subplots(figsize=(5, 3.2))\n"
        "ax.plot(z, noise.sigma_z(z) * 1000, label='model sigma_z(z)')\n"
        "ax.plot(zs, measured, 'o', label='measured (mm-quantised output)')\n"
        "ax.set_xlabel('depth z [m]'); ax.set_ylabel('axial noise std [mm]'); ax.grid(alpha=0.3); ax.legend()\n"
        "ax.set_title('Kinect depth noise model (Nguyen et al. 2012)')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'similarity_noise_model.png', dpi=110)\n"
        "for zi, s in zip(zs, measured):\n"
        "    print(f'z = {zi:.1f} m: model {noise.sigma_z(zi) * 1000:.2f} mm, measured {s:.2f} mm')"
    ),
    new_markdown_cell(
        "## Turntable: template sets at 0 and -10 degrees (figures 3.14-3.16)\n"
        "Blue: the set registered at 0 degrees; orange: at -10 degrees. Error bars are 2 standard "
        "deviations over the noisy frames; dashed lines mark where the recognised set (the one with the "
        "higher mean similarity) switches."
    ),
    new_code_cell(
        "t0 = time.perf_counter()\n"
        "curves = {}\n"
        "for i, (name, mesh) in enumerate(meshes.items()):\n"
        "    curves[name] = ex.similarity_curve(None, mesh, registered_deg=(0.0, -10.0), observed_deg=range(-20, 21),\n"
        "                                       observations=OBS if i == 0 else OBS_SMALL, seed=i, name=name)\n"
        "print(f'{time.perf_counter() - t0:.1f} s for {len(curves)} objects')\n"
        "fig, axs = plt.subplots(2, 2, figsize=(12, 7.5), sharex=True)\n"
        "for ax, (name, c) in zip(axs.ravel(), curves.items()):\n"
        "    ex.plot_similarity_curve(c, ax)\n"
        "    ax.set_title(f'{name}: {c.samples.shape[2]} frames per degree')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'similarity_turntable.png', dpi=110)\n"
        "print(f'{\"object\":22s} {\"set\":>5s} ' + ' '.join(f'{a:>+12d}' for a in (-20, -10, 0, 10, 20)) + '   switches [deg]')\n"
        "for name, c in curves.items():\n"
        "    for k, r in enumerate(c.registered):\n"
        "        vals = ' '.join('{:6.1f}±{:4.1f}'.format(*c.at(a, k)) for a in (-20, -10, 0, 10, 20))\n"
        "        print(f'{name:22s} {r:+5.0f} {vals}   {c.switch_angles_deg.tolist() if k == 0 else \"\"}')"
    ),
    new_markdown_cell(
        "## Clutter: the same driller on a real LM-O frame\n"
        "The plain table is replaced by the colour of a real LINEMOD-Occluded frame "
        "(`tests/data/lmo_sample/rgb/000003.png`, full of other objects); depth stays the table plane. "
        "The template sets are registered on the same frame and their features lie on the object, so the "
        "clutter only changes the gradients at the silhouette: the curves barely move (numbers below)."
    ),
    new_code_cell(
        "frame = pm.imageio.read_color(ROOT / 'tests/data/lmo_sample/rgb/000003.png')\n"
        "clutter = ex.similarity_curve(None, meshes['driller (obj_000008)'], observed_deg=range(-20, 21),\n"
        "                              observations=OBS_SMALL, background=frame, seed=7, name='driller on LM-O frame')\n"
        "fig, axs = plt.subplots(1, 2, figsize=(12, 3.8), sharey=True)\n"
        "ex.plot_similarity_curve(curves['driller (obj_000008)'], axs[0]); axs[0].set_title('driller, plain table')\n"
        "ex.plot_similarity_curve(clutter, axs[1]); axs[1].set_title('driller, real LM-O frame behind it')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'similarity_clutter.png', dpi=110)\n"
        "for k, r in enumerate(clutter.registered):\n"
        "    print(f'set {r:+.0f}: ' + ' '.join('{:+d}: {:.1f}'.format(a, clutter.at(a, k)[0]) for a in (-20, -10, 0, 10, 20)))\n"
        "print('switches [deg]:', clutter.switch_angles_deg)"
    ),
    new_markdown_cell(
        "## Similarity against distance (section 3.6.2)\n"
        "One set registered at 1 m; the camera moves along the same line of sight from 0.6 to 1.8 m, so "
        "only the scale and the depth noise change. LINEMOD's features are not scale invariant in position, "
        "so the similarity falls away from the registered distance."
    ),
    new_code_cell(
        "name = 'ape (obj_000001)'\n"
        "dist = ex.similarity_vs_distance(None, meshes[name], registered_m=(1.0,), observations=OBS_SMALL, name=name)\n"
        "dist_drv = ex.similarity_vs_distance(None, meshes['driller (obj_000008)'], registered_m=(1.0,),\n"
        "                                     observations=OBS_SMALL, name='driller (obj_000008)')\n"
        "fig, ax = plt.subplots(figsize=(6.5, 3.8))\n"
        "ex.plot_similarity_curve(dist, ax, labels=['ape, registered at 1 m'])\n"
        "ex.plot_similarity_curve(dist_drv, ax, labels=['driller, registered at 1 m'])\n"
        "ax.set_title('similarity against camera distance')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'similarity_distance.png', dpi=110)\n"
        "for c in (dist, dist_drv):\n"
        "    print(c.object_name, ' '.join(f'{d:.1f} m: {m:.1f}' for d, m in zip(c.x, c.mean[0])))"
    ),
    new_markdown_cell(
        "## Similarity against roll about the principal axis (section 3.6.2)\n"
        "One set registered at roll 0; the camera turns about its optical axis. The gradient orientations "
        "of the observed view turn with it, so the similarity falls with |roll| (LINEMOD's in-plane "
        "tolerance is set by the orientation quantisation: 8 bins over 180 degrees)."
    ),
    new_code_cell(
        "roll = ex.similarity_vs_roll(None, meshes[name], registered_deg=(0.0,), observed_deg=range(-30, 31, 2),\n"
        "                             observations=OBS_SMALL, name=name)\n"
        "roll_drv = ex.similarity_vs_roll(None, meshes['driller (obj_000008)'], registered_deg=(0.0,),\n"
        "                                 observed_deg=range(-30, 31, 2), observations=OBS_SMALL, name='driller')\n"
        "fig, ax = plt.subplots(figsize=(6.5, 3.8))\n"
        "ex.plot_similarity_curve(roll, ax, labels=['ape, registered at roll 0'])\n"
        "ex.plot_similarity_curve(roll_drv, ax, labels=['driller, registered at roll 0'])\n"
        "ax.set_title('similarity against camera roll')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'similarity_roll.png', dpi=110)\n"
        "for c in (roll, roll_drv):\n"
        "    print(c.object_name, ' '.join(f'{r:+.0f}: {m:.1f}' for r, m in zip(c.x[::5], c.mean[0][::5])))"
    ),
    new_markdown_cell(
        "## Illumination (section 3.5.2)\n"
        "The report found that daylight changes, even a doubling of the illumination, did not change the "
        "similarity. Here the registered view is observed under a global brightness gain (colour "
        "saturating at 255), per modality: gradient orientations do not depend on the gain, colour names "
        "do once colours saturate or darken."
    ),
    new_code_cell(
        "light = {}\n"
        "for mods in [('color_gradient',), ('depth_normal',), ('color_names',), ('color_gradient', 'depth_normal')]:\n"
        "    light[mods] = ex.similarity_vs_illumination(None, meshes['driller (obj_000008)'], observations=OBS_SMALL,\n"
        "                                                modalities=mods, name='driller')\n"
        "fig, ax = plt.subplots(figsize=(6.5, 3.8))\n"
        "for mods, c in light.items():\n"
        "    ax.errorbar(c.x, c.mean[0], yerr=2 * c.std[0], fmt='o-', ms=3, lw=1, capsize=2,\n"
        "                label=' + '.join(mods))\n"
        "ax.axvline(1.0, color='k', ls=':', lw=1)\n"
        "ax.set_xlabel('illumination gain [-] (registered at 1)'); ax.set_ylabel('similarity [%] (mean, ±2σ)')\n"
        "ax.set_title('driller: similarity against brightness'); ax.grid(alpha=0.3); ax.legend(fontsize=7)\n"
        "fig.tight_layout(); fig.savefig(FIG / 'similarity_illumination.png', dpi=110)\n"
        "for mods, c in light.items():\n"
        "    print(f'{\" + \".join(mods):32s} ' + ' '.join(f'{g:.1f}: {m:5.1f}' for g, m in zip(c.x, c.mean[0])))"
    ),
    new_markdown_cell(
        "## Every combination of modalities (section 3.6.2)\n"
        "The turntable curve of the set registered at 0 degrees for each non-empty subset of the three "
        "modalities (colour gradients, depth normals, colour names). A modality suits orientation "
        "estimation when its curve is narrow (it discriminates orientation) and its noise small."
    ),
    new_code_cell(
        "combos = ex.modality_combinations(None, meshes[name], registered_deg=(0.0,), observed_deg=range(-20, 21, 2),\n"
        "                                  observations=OBS_SMALL, name=name)\n"
        "short = {'color_gradient': 'gradients', 'depth_normal': 'normals', 'color_names': 'colour names'}\n"
        "fig, ax = plt.subplots(figsize=(8, 4.5))\n"
        "for subset, c in combos.items():\n"
        "    label = ' + '.join(short[m] for m in subset)\n"
        "    ax.errorbar(c.x, c.mean[0], yerr=2 * c.std[0], fmt='o-', ms=3, lw=1, capsize=2, label=label)\n"
        "ax.set_xlabel('turntable angle [deg]'); ax.set_ylabel('similarity [%] (mean, ±2σ)')\n"
        "ax.set_title(f'{name}: modality combinations, set registered at 0 deg'); ax.grid(alpha=0.3); ax.legend(fontsize=7)\n"
        "fig.tight_layout(); fig.savefig(FIG / 'similarity_modalities.png', dpi=110)\n"
        'print(f\'{"modalities":40s} {"at 0":>6s} {"at ±10":>7s} {"at ±20":>7s} {"2σ at 0":>8s}\')\n'
        "for subset, c in combos.items():\n"
        "    m0 = c.at(0)[0]; m10 = 0.5 * (c.at(-10)[0] + c.at(10)[0]); m20 = 0.5 * (c.at(-20)[0] + c.at(20)[0])\n"
        "    print(f'{\" + \".join(short[m] for m in subset):40s} {m0:6.1f} {m10:7.1f} {m20:7.1f} {2 * c.at(0)[1]:8.2f}')"
    ),
]

nb = new_notebook(
    cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}
)
nbformat.write(nb, Path(__file__).with_name("similarity_curves.ipynb"))
