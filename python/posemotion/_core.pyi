"""Type stubs of the private extension posemotion._core (keep in step with python/bindings).

One section per binding file; each area edits only its own section.
"""
from typing import Any, Sequence

import numpy as np
import numpy.typing as npt

__version__: str
PYBIND11_VERSION: int

# --- geometry (bind_geometry.cpp) ---
ORTHONORMAL_TOLERANCE: float

def skew(w: npt.ArrayLike) -> np.ndarray: ...
def vee(S: npt.ArrayLike) -> np.ndarray: ...
def validate_pose(H: npt.ArrayLike, name: str = "H") -> np.ndarray: ...
def rigid_inverse(H: npt.ArrayLike) -> np.ndarray: ...

# --- motion (bind_motion.cpp) ---

# --- linemod (bind_linemod.cpp) ---
class LinemodMatch:
    x: int
    y: int
    width: int
    height: int
    similarity: float
    raw: int
    class_id: str
    template_id: int

class LinemodLearnResult:
    added: bool
    template_id: int
    best_similarity: float
    reason: str

def linemod_color_name(label: int) -> str: ...

class LinemodDetector:
    def __init__(
        self,
        modalities: Sequence[str] = ("color_gradient",),
        T: Sequence[int] = (5, 8),
        num_features: int = 63,
        *,
        min_features: int = 0,
        weak_threshold: float = 10.0,
        strong_threshold: float = 55.0,
        max_depth_mm: int = 2000,
        depth_jump_mm: int = 50,
        opencv_parity: bool = False,
        num_threads: int = 1,
        nms_iou: float = 0.5,
    ) -> None: ...
    @property
    def modalities(self) -> list[str]: ...
    @property
    def T(self) -> list[int]: ...
    @property
    def num_features(self) -> int: ...
    @property
    def opencv_parity(self) -> bool: ...
    num_threads: int
    @property
    def class_ids(self) -> list[str]: ...
    def num_templates(self, class_id: str | None = None) -> int: ...
    def add_template(
        self,
        class_id: str,
        color: np.ndarray,
        mask: np.ndarray,
        depth: np.ndarray | None = None,
        K: npt.ArrayLike | None = None,
        T_cam_obj: npt.ArrayLike | None = None,
    ) -> int: ...
    def match(
        self,
        color: np.ndarray,
        depth: np.ndarray | None = None,
        K: npt.ArrayLike | None = None,
        threshold: float = 80.0,
        class_ids: str | Sequence[str] | None = None,
        nms: bool = True,
    ) -> list[LinemodMatch]: ...
    def similarity(
        self,
        template_id: int,
        color: np.ndarray,
        depth: np.ndarray | None = None,
        K: npt.ArrayLike | None = None,
        *,
        x: int,
        y: int,
    ) -> LinemodMatch: ...
    def learn(
        self,
        class_id: str,
        color: np.ndarray,
        mask: np.ndarray,
        depth: np.ndarray | None = None,
        K: npt.ArrayLike | None = None,
        t_low: float = 70.0,
        t_high: float = 90.0,
        T_cam_obj: npt.ArrayLike | None = None,
    ) -> LinemodLearnResult: ...
    def quantize(
        self, color: np.ndarray, depth: np.ndarray | None = None, K: npt.ArrayLike | None = None
    ) -> dict[str, np.ndarray]: ...
    def template_info(self, template_id: int) -> dict[str, Any]: ...
    def save(self, path: str) -> None: ...
    @staticmethod
    def load(path: str) -> LinemodDetector: ...
    def __len__(self) -> int: ...

# --- render (bind_render.cpp) ---

# --- icp (bind_icp.cpp) ---

# --- pose (bind_pose.cpp) ---

# --- io (bind_io.cpp) ---
