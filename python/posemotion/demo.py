"""``posemotion demo``: the main job on bundled data.

At this stage of the project the demo checks what exists: it validates the six
poses of the report's bottle-pouring example (section 4.4.1) and writes them to the
output folder. Later stages run the full pipeline (detect, estimate, refine, plan).
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from . import __version__, validate_pose
from .report_example import BOTTLE_POSES


def run_demo(output_dir: str | Path = "posemotion-demo") -> int:
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    print(f"posemotion {__version__} demo -> {out}/")
    poses = {}
    for name, H in BOTTLE_POSES.items():
        H_valid = validate_pose(H, name)
        err = float(np.abs(H_valid[:3, :3].T @ H_valid[:3, :3] - np.eye(3)).max())
        print(f"  {name}: rigid (|R^T R - I| after projection = {err:.1e})")
        poses[name] = H_valid.tolist()
    (out / "poses.json").write_text(json.dumps({"H_world_tool": poses}, indent=2))
    print(f"wrote {out / 'poses.json'}")
    return 0
