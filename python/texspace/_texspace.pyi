"""Stubs for the native module ``texspace._texspace`` (crates/texspace-py).

Private: use the functions of :mod:`texspace`, which convert and check their
arguments and allocate the outputs. These take C-contiguous arrays of one
precision (``float32`` or ``float64``, chosen by ``positions``/``frames``),
``uint32`` indices, and fill ``out``/``status`` in place.
"""

from typing import Any, Dict, Optional, Tuple, Union

import numpy as np
from numpy.typing import NDArray

__all__ = [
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
