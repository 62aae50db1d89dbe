"""Stubs for the native module ``texspace._texspace`` (crates/texspace-py).

Private: use the functions of :mod:`texspace`, which convert and check their
arguments and allocate the outputs. These take C-contiguous arrays of one
precision (``float32`` or ``float64``, chosen by ``positions``/``frames``),
``uint32`` indices, and fill ``out``/``status`` in place.
"""

import os
from typing import Any, Dict, Optional, Sequence, Tuple, Union, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "Texture",
    "fit_ptm_arrays",
    "fit_ptm_lp",
    "fit_hsh_arrays",
    "fit_hsh_lp",
    "open_texture",
    "relight_mesh",
    "frames",
    "mesh_lights",
    "transform_lights",
    "point_matrices",
    "analyze",
    "normalize_rule",
    "vertex_frames",
    "mikktspace_tangents",
    "ISOTROPY_TOLERANCE",
    "RULES",
]

ISOTROPY_TOLERANCE: float
RULES: Tuple[str, ...]

def frames(
    positions: NDArray[np.floating[Any]],
    uvs: NDArray[np.floating[Any]],
    indices: Optional[NDArray[np.uint32]],
    out: NDArray[np.floating[Any]],
    status: NDArray[np.uint8],
    rule: Union[str, float],
    depth: float,
    mode: str,
    threads: Optional[int],
) -> None: ...
def mesh_lights(
    positions: NDArray[np.floating[Any]],
    uvs: NDArray[np.floating[Any]],
    indices: Optional[NDArray[np.uint32]],
    lights: NDArray[np.floating[Any]],
    point: bool,
    out: NDArray[np.floating[Any]],
    status: NDArray[np.uint8],
    rule: Union[str, float],
    depth: float,
    mode: str,
    threads: Optional[int],
) -> None: ...
def transform_lights(
    frames: NDArray[np.floating[Any]],
    directions: NDArray[np.floating[Any]],
    out: NDArray[np.floating[Any]],
) -> None: ...
def point_matrices(
    positions: NDArray[np.floating[Any]],
    uvs: NDArray[np.floating[Any]],
    indices: Optional[NDArray[np.uint32]],
    out: NDArray[np.floating[Any]],
    status: NDArray[np.uint8],
    rule: Union[str, float],
    depth: float,
    inverse_transpose: bool,
    threads: Optional[int],
) -> None: ...
def analyze(
    positions: NDArray[np.floating[Any]],
    uvs: NDArray[np.floating[Any]],
    indices: Optional[NDArray[np.uint32]],
    tol: float,
    threads: Optional[int],
) -> Dict[str, NDArray[Any]]: ...
def normalize_rule(rule: object) -> Union[str, float]: ...
def vertex_frames(
    positions: NDArray[np.floating[Any]],
    uvs: NDArray[np.floating[Any]],
    indices: Optional[NDArray[np.uint32]],
    normals: Optional[NDArray[np.floating[Any]]],
    rule: Union[str, float],
    depth: float,
    mode: str,
    threads: Optional[int],
) -> Dict[str, NDArray[Any]]: ...
def mikktspace_tangents(
    positions: NDArray[np.float32],
    normals: NDArray[np.float32],
    uvs: NDArray[np.float32],
    indices: Optional[NDArray[np.uint32]],
) -> Dict[str, NDArray[Any]]: ...
@final
class Texture:
    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    @property
    def basis(self) -> str: ...
    @property
    def terms(self) -> int: ...
    @property
    def color_model(self) -> str: ...
    @property
    def source(self) -> str: ...
    @property
    def listed_lights(self) -> NDArray[np.float32]: ...
    def ptm_coefficients(self) -> Optional[NDArray[np.float32]]: ...
    def ptm_rgb(self) -> Optional[NDArray[np.uint8]]: ...
    def coefficients(self) -> NDArray[np.float32]: ...
    def base_color(self) -> Optional[NDArray[np.float32]]: ...
    def basis_weights(self, light: Tuple[float, float, float]) -> NDArray[np.float32]: ...
    def evaluate(self, light: Tuple[float, float, float]) -> NDArray[np.float32]: ...
    def write_ptm(self, path: Union[str, "os.PathLike[str]"]) -> None: ...
    def write_rti(self, path: Union[str, "os.PathLike[str]"]) -> None: ...
def open_texture(path: Union[str, "os.PathLike[str]"]) -> Texture: ...
def fit_ptm_arrays(lights: Sequence[Tuple[float, float, float]], images: NDArray[np.float32], color_model: str) -> Texture: ...
def fit_ptm_lp(lp: Union[str, "os.PathLike[str]"], color_model: str) -> Texture: ...
def fit_hsh_arrays(lights: Sequence[Tuple[float, float, float]], images: NDArray[np.float32], order: int) -> Texture: ...
def fit_hsh_lp(lp: Union[str, "os.PathLike[str]"], order: int) -> Texture: ...
def relight_mesh(
    texture: Texture,
    positions: Sequence[Sequence[float]],
    uvs: Sequence[Sequence[float]],
    indices: Sequence[Sequence[int]],
    light: Tuple[float, float, float],
    eye: Tuple[float, float, float],
    target: Tuple[float, float, float],
    up: Tuple[float, float, float],
    fov_y_degrees: Optional[float],
    ortho_height: Optional[float],
    size: Tuple[int, int],
    samples: int,
    rule: Union[str, float],
    depth: float,
) -> Tuple[NDArray[np.float32], NDArray[np.float32]]: ...
