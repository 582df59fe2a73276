"""The report's bottle-pouring example (section 4.4.1): six tool poses H0..H5.

Poses are H_world_tool in the robot base (shoulder) frame, metres, as printed in the
report (four digits, so H1 is orthonormal only to about 4e-5).
"""
from __future__ import annotations

import numpy as np

BOTTLE_POSES: dict[str, np.ndarray] = {
    "H0": np.array([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, -0.65], [0, 0, 0, 1]], dtype=float),
    "H1": np.array([[0.2334, 0, -0.9724, 0.632], [0, 1, 0, 0], [0.9724, 0, 0.2334, -0.1517], [0, 0, 0, 1]]),
    "H2": np.array([[1, 0, 0, 0.15], [0, 0, -1, 0.4], [0, 1, 0, -0.32], [0, 0, 0, 1]], dtype=float),
    "H3": np.array([[1, 0, 0, 0.15], [0, 0, -1, 0.46], [0, 1, 0, -0.32], [0, 0, 0, 1]], dtype=float),
    "H4": np.array([[1, 0, 0, 0.15], [0, 0, -1, 0.5], [0, 1, 0, -0.3], [0, 0, 0, 1]], dtype=float),
    "H5": np.array([[0, -1, 0, 0.15], [0, 0, -1, 0.5], [1, 0, 0, -0.3], [0, 0, 0, 1]], dtype=float),
}
