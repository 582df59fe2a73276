"""Type stubs of the private extension posemotion._core (keep in step with python/bindings).

One section per binding file; each area edits only its own section.
"""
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

# --- icp (bind_icp.cpp) ---

# --- pose (bind_pose.cpp) ---

# --- io (bind_io.cpp) ---

# --- image io (bind_image_io.cpp) ---
def read_color(path: str) -> npt.NDArray[np.uint8]: ...
def read_depth(path: str) -> npt.NDArray[np.uint16]: ...
def write_png(path: str, image: np.ndarray) -> None: ...
def read_opencv_yaml_matrix(path: str, key: str) -> npt.NDArray[np.float64]: ...
