"""Hand-made scenes for the VSD and BOP-scoring tests: a box and a cylinder mesh, a camera,
poses, and a small BOP scene folder with depth rendered at the ground truth."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

import posemotion as pm
from posemotion.io import write_png
from posemotion.render import render

K = np.array([[572.4114, 0.0, 325.2611], [0.0, 573.57043, 242.04899], [0.0, 0.0, 1.0]])
SIZE = (640, 480)


def box_mesh(sx, sy, sz):
    """A closed box centred at the origin, faces wound outwards (metres)."""
    v = np.array([[x, y, z] for x in (-sx / 2, sx / 2) for y in (-sy / 2, sy / 2) for z in (-sz / 2, sz / 2)])
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = [t for a, b, c, d in quads for t in ((a, b, c), (a, c, d))]
    return pm.Mesh(v, np.array(faces))


def cylinder_mesh(radius, height, sides=64):
    """A closed prism of ``sides`` sides about z: exactly symmetric under turns of 360/sides degrees."""
    ang = 2 * np.pi * np.arange(sides) / sides
    ring = np.c_[radius * np.cos(ang), radius * np.sin(ang)]
    v = np.concatenate([np.c_[ring, np.full(sides, -height / 2)], np.c_[ring, np.full(sides, height / 2)]])
    v = np.concatenate([v, [[0, 0, -height / 2], [0, 0, height / 2]]])
    faces = []
    for i in range(sides):
        j = (i + 1) % sides
        faces += [(i, j, sides + j), (i, sides + j, sides + i)]
        faces += [(2 * sides, j, i), (2 * sides + 1, sides + i, sides + j)]
    return pm.Mesh(v, np.array(faces))


def pose(R=np.eye(3), t=(0.0, 0.0, 0.0)):
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = t
    return T


def rot(axis, deg):
    a = np.asarray(axis, float)
    return pm.rodrigues(a / np.linalg.norm(a), np.radians(deg))


def depth_of(mesh, T):
    """The test depth: the model rendered at ``T`` (uint16 mm), as a perfect sensor sees it."""
    return render(mesh, T, K, SIZE, normals=False, color=False).depth_mm


BOX = box_mesh(0.08, 0.08, 0.04)  # square in x-y: symmetric under 90 degree turns about z
BOX_DIAMETER = float(np.linalg.norm([0.08, 0.08, 0.04]))


def write_scene(root: Path, with_depth: bool = True):
    """A one-object BOP scene ``root/000003`` of 3 frames: the box of test_vsd (mm on disk),
    rendered at the ground truth into rgb/ and depth/."""
    models = root / "models"
    models.mkdir(parents=True)
    BOX.save_ply(models / "obj_000001.ply", scale=0.001)  # millimetres, as BOP ships models
    diameter_mm = 1000 * float(np.linalg.norm([0.08, 0.08, 0.04]))
    info = {"1": {"diameter": diameter_mm, "symmetries_discrete": [list((pose(rot([0, 0, 1], 180))).ravel())]}}
    (models / "models_info.json").write_text(json.dumps(info))
    scene = root / "000003"
    (scene / "rgb").mkdir(parents=True)
    if with_depth:
        (scene / "depth").mkdir()
    gts, cams = {}, {}
    for i in range(3):
        T = pose(rot([1, 0.2 * i, 0.1], 30 + 10 * i), (0.03 * (i - 1), 0.0, 0.6 + 0.05 * i))
        r = render(BOX, T, K, SIZE)
        write_png(scene / "rgb" / f"{i:06d}.png", r.color)
        if with_depth:
            write_png(scene / "depth" / f"{i:06d}.png", r.depth_mm)
        gts[str(i)] = [{"obj_id": 1, "cam_R_m2c": T[:3, :3].ravel().tolist(), "cam_t_m2c": (1000 * T[:3, 3]).tolist()}]
        cams[str(i)] = {"cam_K": K.ravel().tolist(), "depth_scale": 1.0}
    (scene / "scene_gt.json").write_text(json.dumps(gts))
    (scene / "scene_camera.json").write_text(json.dumps(cams))
    return scene
