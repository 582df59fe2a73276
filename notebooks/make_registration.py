"""Generates registration.ipynb (run: python notebooks/make_registration.py).

The notebook registers template sets from a rendered RGB-D orbit of a LINEMOD object standing
on an ArUco board (`posemotion.calibration`, report section 3.4.1) without using the mesh, and
draws the covered view hemisphere, the similarity through the sequence against t_low and
t_high, and the orientation error the solid-angle model predicts for the registered sets
against the measured one. Set POSEMOTION_REGISTRATION_FRAMES / _TEST for a longer run
(defaults 40 and 12, so that the notebook runs in well under a minute).
"""

from pathlib import Path

import nbformat
from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

cells = [
    new_markdown_cell(
        "# Templates from real frames on a calibration board (report section 3.4.1)\n\n"
        "The object stands on a platform with a calibration field; the board gives the camera pose in every "
        "frame, and that pose is stored with each template set registered. Online learning decides which "
        "frames add a set: the detector's best similarity at the object's mask must lie in [t_low, t_high) "
        "(below: the view is too unlike the known ones to trust, above: it is already known).\n\n"
        "Here the frames are rendered (`posemotion.calibration.synthetic`: the board printed by OpenCV's "
        "aruco module, the LINEMOD cat standing on it, Kinect-like noise), but registration uses no mesh: "
        "the object frame is a virtual origin at the platform centre (z up) and the mask is the depth above "
        "the board plane inside the platform region. `tests/benchmarks/bench_registration.py` runs the "
        "full-size comparison (240 frames on a 3-turn orbit, 50 test views). Figures go to `notebooks/figures/`."
    ),
    new_code_cell(
        "import os, time\n"
        "from pathlib import Path\n"
        "import numpy as np\n"
        "import matplotlib\n"
        "matplotlib.use('Agg')\n"
        "import matplotlib.pyplot as plt\n"
        "import posemotion as pm\n"
        "from posemotion import calibration as cal\n"
        "FIG = Path(os.environ.get('POSEMOTION_FIGURES_DIR', 'figures')); FIG.mkdir(exist_ok=True)\n"
        "ROOT = Path('..').resolve()\n"
        "N_FRAMES = int(os.environ.get('POSEMOTION_REGISTRATION_FRAMES', '40'))\n"
        "N_TEST = int(os.environ.get('POSEMOTION_REGISTRATION_TEST', '12'))\n"
        "K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])\n"
        "board = cal.Board.from_dict({'type': 'aruco_grid', 'dictionary': '6X6_100', 'markers_x': 5, 'markers_y': 7,\n"
        "                             'marker_length': 40, 'separation': 10, 'units': 'mm',\n"
        "                             'origin_offset': 'center', 'platform_radius': 70})\n"
        "mesh = pm.Mesh.load(ROOT / 'tests/data/lmo_sample/models/obj_000006.ply', scale=0.001)  # cat\n"
        "T_LOW, T_HIGH = 70.0, 90.0\n"
        "ELEVATION = (30.0, 60.0)"
    ),
    new_markdown_cell(
        "## One frame: the board pose, its plane and the mask from depth\n\n"
        "`detect_board` gives `T_cam_board` (and with depth the plane and the board's metric scale: 1 here, "
        "the board is printed at its described size); `object_mask` keeps the depth points above the plane "
        "within the platform radius."
    ),
    new_code_cell(
        "scene = cal.synthetic.BoardScene(mesh, board, K, seed=0)\n"
        "f = scene.frame(cal.synthetic.orbit_poses(1, elevation_deg=(45.0, 45.0))[0])\n"
        "det = cal.detect_board(f.color, board, K, depth=f.depth)\n"
        "mask = cal.object_mask(f.depth, K, det, board)\n"
        "iou = ((mask > 0) & f.mask).sum() / ((mask > 0) | f.mask).sum()\n"
        "print(f'{len(det.marker_ids)} markers, reprojection {det.reprojection_error_px:.2f} px, '\n"
        "      f'depth scale {det.depth_scale:.4f}, mask IoU with the true silhouette {iou:.2f}')\n"
        "axes = pm.geometry.project(np.array([[0, 0, 0], [0.05, 0, 0], [0, 0.05, 0], [0, 0, 0.05]]),\n"
        "                  det.T_cam_board @ cal.virtual_origin(), K)\n"
        "fig, axs = plt.subplots(1, 2, figsize=(11, 4))\n"
        "axs[0].imshow(f.color)\n"
        "for k, c in zip((1, 2, 3), ('r', 'g', 'b')):\n"
        "    axs[0].plot(*axes[[0, k]].T, c, lw=2)\n"
        "axs[0].set_title('frame with the virtual origin (x red, y green, z blue)')\n"
        "axs[1].imshow(f.color); axs[1].imshow(np.ma.masked_equal(mask, 0), alpha=0.6, cmap='autumn')\n"
        "axs[1].set_title('mask: depth above the board in the platform region')\n"
        "for ax in axs: ax.axis('off')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'registration_frame.png', dpi=90)"
    ),
    new_markdown_cell(
        "## Registration and test\n\n"
        "`registration_experiment` renders an orbit of `N_FRAMES` frames, registers them, trains the same "
        "number of sets from the mesh (Fibonacci views over the band, and the registered sets' own views) "
        "and estimates the pose of `N_TEST` other views with each detector by the same mesh-free step "
        "(orientation from the set and the roll, position by eq. 3.26)."
    ),
    new_code_cell(
        "t0 = time.perf_counter()\n"
        "res = cal.registration_experiment(mesh, board, K, n_frames=N_FRAMES, n_test=N_TEST, t_low=T_LOW,\n"
        "                                  t_high=T_HIGH, elevation_deg=ELEVATION, turns=1.0, progress=False)\n"
        "s = res.summary()\n"
        "print(f'{time.perf_counter() - t0:.1f} s')\n"
        "for k, v in s.items():\n"
        "    print(f'{k:>36s}: {v:.3f}' if isinstance(v, float) else f'{k:>36s}: {v}')"
    ),
    new_markdown_cell(
        "## Similarity through the sequence\n\n"
        "The best similarity of the sets registered so far at each frame's mask (the first frame is added "
        "to the empty class). Frames in [t_low, t_high) add a set."
    ),
    new_code_cell(
        "frames = res.registration.frames\n"
        "i = np.array([fr.index for fr in frames]); sim = np.array([fr.similarity for fr in frames])\n"
        "added = np.array([fr.added for fr in frames])\n"
        "fig, ax = plt.subplots(figsize=(9, 3.6))\n"
        "ax.plot(i, sim, '-', color='0.6', lw=1)\n"
        "ax.plot(i[added], sim[added], 'o', color='C2', label=f'set added ({added.sum()})')\n"
        "ax.plot(i[~added], sim[~added], 'x', color='C3', label=f'not added ({(~added).sum()})')\n"
        "ax.axhline(T_LOW, color='k', ls='--', lw=1); ax.axhline(T_HIGH, color='k', ls=':', lw=1)\n"
        "ax.text(i[-1], T_LOW, ' t_low', va='center'); ax.text(i[-1], T_HIGH, ' t_high', va='center')\n"
        "ax.set_xlabel('frame'); ax.set_ylabel('best similarity before the frame [%]')\n"
        "ax.set_title('online learning through the orbit'); ax.legend(fontsize=8, loc='lower left'); ax.grid(alpha=0.3)\n"
        "fig.tight_layout(); fig.savefig(FIG / 'registration_similarity.png', dpi=100)"
    ),
    new_markdown_cell(
        "## Coverage of the view hemisphere\n\n"
        "The view direction (object to camera) of every registered set, on the hemisphere above the board "
        "(azimuth around, elevation outwards from the pole). The shaded samples lie within the coverage cap "
        "(10 degrees) of a set; their share of 2 pi is the covered solid angle."
    ),
    new_code_cell(
        "cov = res.registration.coverage\n"
        "samples = cal.hemisphere_samples(); inside = cov.covered()\n"
        "def polar(d):\n"
        "    return np.arctan2(d[:, 1], d[:, 0]), 90.0 - np.degrees(np.arcsin(np.clip(d[:, 2], -1, 1)))\n"
        "path = np.array([fr.T_cam_obj for fr in frames if fr.T_cam_obj is not None])\n"
        "fig = plt.figure(figsize=(5.5, 5.5)); ax = fig.add_subplot(projection='polar')\n"
        "ax.scatter(*polar(samples[inside]), s=2, color='C0', alpha=0.25, label='covered')\n"
        "ax.plot(*polar(pm.views.view_directions(path)), '-', color='0.5', lw=0.8, label='camera path')\n"
        "ax.scatter(*polar(cov.directions), s=18, color='C3', label=f'{len(cov)} registered sets')\n"
        "ax.set_rmax(90); ax.set_rticks([30, 60, 90]); ax.set_yticklabels(['60', '30', '0 deg'])\n"
        "ax.set_title(f'{cov.solid_angle:.2f} sr of 2 pi covered'); ax.legend(fontsize=7, loc='lower right')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'registration_coverage.png', dpi=100)"
    ),
    new_markdown_cell(
        "## Predicted against measured accuracy\n\n"
        "The solid-angle model (eq. 3.25) over the covered solid angle Omega predicts a largest orientation "
        "error arccos(1 - Omega / (2 pi N)) for N sets. Measured: the rotation error of the pose from the "
        "best-matching set (with its roll) on the test views, for the registered sets and for as many sets "
        "rendered from the mesh; and the angle from each test view to the nearest registered set, the "
        "sampling error the model describes. Test views outside the covered band raise the measured error: "
        "the model counts only the covered part."
    ),
    new_code_cell(
        "pred = s['predicted_error_deg']\n"
        "fig, ax = plt.subplots(figsize=(8, 4))\n"
        "for errs, label, c in ((res.nearest_set_deg, 'nearest registered set', 'C0'),\n"
        "                       (res.rotation_deg_registered, 'registered (no mesh)', 'C3'),\n"
        "                       (res.rotation_deg_mesh, 'mesh-trained, same count', 'C2'),\n"
        "                       (res.rotation_deg_mesh_same, 'mesh-trained, same views', 'C1')):\n"
        "    e = np.sort(errs[np.isfinite(errs)])\n"
        "    ax.step(e, np.arange(1, len(e) + 1) / len(errs), where='post', color=c, label=f'{label}: median {np.median(e):.1f} deg')\n"
        "ax.axvline(pred, color='k', ls='--', label=f'predicted (eq. 3.25 over {s[\"covered_solid_angle_sr\"]:.2f} sr): {pred:.1f} deg')\n"
        "ax.set_xscale('log'); ax.set_xlabel('error [deg]'); ax.set_ylabel('fraction of test views')\n"
        'ax.set_title(f\'{s["sets_added"]} sets from {s["frames"]} frames, {s["test_views"]} test views\')\n'
        "ax.grid(alpha=0.3, which='both'); ax.legend(fontsize=7, loc='upper left')\n"
        "fig.tight_layout(); fig.savefig(FIG / 'registration_accuracy.png', dpi=100)"
    ),
]

nb = new_notebook(
    cells=cells, metadata={"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"}}
)
nbformat.write(nb, Path(__file__).with_name("registration.ipynb"))
