"""Type stubs of the private extension posemotion._core (keep in step with python/bindings).

One section per binding file; each area edits only its own section.
"""
from typing import Any, Dict, List, Optional, Sequence, Tuple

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

# --- render (bind_render.cpp) ---
RENDER_DEFAULT_GREY: int
RENDER_AMBIENT: float

class Renderer:
    def __init__(self, mesh: Mesh) -> None: ...
    @property
    def face_count(self) -> int: ...
    def render(self, T_cam_obj: npt.ArrayLike, K: npt.ArrayLike, size: Tuple[int, int], znear: float = 0.01,
               cull_back: bool = False, shade: bool = True, normals: bool = True,
               color: bool = True) -> Dict[str, Any]: ...
    def render_many(self, T_cam_obj: npt.ArrayLike, K: npt.ArrayLike, size: Tuple[int, int],
                    znear: float = 0.01, cull_back: bool = False, shade: bool = True, normals: bool = True,
                    color: bool = True, threads: int = 0) -> List[Dict[str, Any]]: ...

def icosphere_directions(subdivisions: int) -> np.ndarray: ...
def look_at_origin(position: npt.ArrayLike, inplane: float = 0.0) -> np.ndarray: ...
def sample_views(method: str, n: int, subdivisions: int, min_elevation: float, max_elevation: float,
                 radii: Sequence[float], inplane: Sequence[float]) -> Dict[str, np.ndarray]: ...

# --- icp (bind_icp.cpp) ---

# --- pose (bind_pose.cpp) ---

# --- io (bind_io.cpp) ---
class Mesh:
    def __init__(self, vertices: npt.ArrayLike, faces: npt.ArrayLike, normals: Optional[npt.ArrayLike] = None,
                 colors: Optional[npt.ArrayLike] = None) -> None: ...
    @staticmethod
    def load(path: str, scale: float = 1.0) -> Mesh: ...
    @property
    def vertices(self) -> np.ndarray: ...
    @property
    def faces(self) -> np.ndarray: ...
    @property
    def normals(self) -> Optional[np.ndarray]: ...
    @property
    def colors(self) -> Optional[np.ndarray]: ...
    def diameter(self) -> float: ...
    def save_ply(self, path: str, binary: bool = True, scale: float = 1.0) -> None: ...
