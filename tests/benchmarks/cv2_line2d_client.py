"""The posemotion side of the OpenCV LINE-2D rows of bench_lmo_known.py and bench_generated.py:
the parity detector's template ids as cv2.linemod numbers them, and one run of
cv2_line2d_match.py in its own process (``POSEMOTION_CV2_PYTHON`` chooses its interpreter)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Dict, Sequence, Tuple

HERE = Path(__file__).resolve().parent


def opencv_template_ids(det) -> Dict[Tuple[str, int], int]:
    """{(class_id, cv2's per-class template index): posemotion template id}."""
    out: Dict[Tuple[str, int], int] = {}
    counts: Dict[str, int] = {}
    for tid in range(det.num_templates()):
        cls = det.template_info(tid)["class_id"]
        out[(cls, counts.get(cls, 0))] = tid
        counts[cls] = counts.get(cls, 0) + 1
    return out


def match_line2d(folder: Path, threshold: float, frames: Sequence[Tuple[str, Sequence[str]]], work: Path) -> dict:
    """cv2.linemod's matches of the detector saved in ``folder`` on each (colour image path,
    class ids) of ``frames``: cv2_line2d_match.py's answer (``version``, ``frames``)."""
    request = {
        "dir": str(folder),
        "threshold": threshold,
        "frames": [{"path": str(p), "class_ids": sorted(ids)} for p, ids in frames],
    }
    req = Path(work) / "request.json"
    req.write_text(json.dumps(request))
    python = os.environ.get("POSEMOTION_CV2_PYTHON", sys.executable)
    run = subprocess.run([python, str(HERE / "cv2_line2d_match.py"), str(req)], capture_output=True, text=True)
    if run.returncode != 0:
        raise SystemExit(f"cv2 side failed: {run.stderr.strip().splitlines()[-1:]}")
    return json.loads(run.stdout)
