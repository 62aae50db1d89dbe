"""texspace: per-triangle transformation between positional and texture space.

After K. Wu, *The Transformation between Positional Space and Texture
Space*, HP Labs report HPL-1999-103 (1999). For every triangle of a mesh the
package computes the matrix ``M`` that carries light and view directions into
the triangle's texture space ``(s, t, u)``, with a chosen normal scale
``b/a``, and uses it to move lights there; it also gives the analysis of
each binding (metric, eigenvalues, axes, every rule's ``b/a``) and the 4×4
affine forms. The computation is the Rust crate ``texspace``; this package
is a thin NumPy layer over it (``texspace._texspace`` is private).

>>> import texspace
>>> texspace.frames([[0, 0, 0], [2, 0, 0], [0, 1, 0]], [[0, 0], [1, 0], [0, 1]], rule="lower") + 0.0
array([[[2., 0., 0.],
        [0., 1., 0.],
        [0., 0., 1.]]])
"""

from ._api import (
    ISOTROPY_TOLERANCE,
    RULES,
    STATUS_DEGENERATE_POSITIONS,
    STATUS_DEGENERATE_UVS,
    STATUS_NON_FINITE,
    STATUS_OK,
    STATUS_OUT_OF_RANGE,
    Analysis,
    NormalScales,
    analyze,
    frames,
    inverse_transpose_point_matrices,
    lights,
    mesh_lights,
    point_matrices,
)
from ._textures import Texture, fit_hsh, fit_ptm, open_texture, relight_mesh
from ._trimesh import from_trimesh, trimesh_arrays
from ._vertex import (
    VERTEX_BORROWED,
    VERTEX_FALLBACK,
    VERTEX_OK,
    VERTEX_SPLIT,
    MikkTSpaceTangents,
    VertexFrames,
    mikktspace_tangents,
    vertex_frames,
)

__version__ = "0.1.0"

__all__ = [
    "Analysis",
    "NormalScales",
    "ISOTROPY_TOLERANCE",
    "RULES",
    "STATUS_OK",
    "STATUS_DEGENERATE_POSITIONS",
    "STATUS_DEGENERATE_UVS",
    "STATUS_NON_FINITE",
    "STATUS_OUT_OF_RANGE",
    "analyze",
    "frames",
    "from_trimesh",
    "inverse_transpose_point_matrices",
    "lights",
    "mesh_lights",
    "point_matrices",
    "trimesh_arrays",
    "MikkTSpaceTangents",
    "VertexFrames",
    "VERTEX_OK",
    "VERTEX_BORROWED",
    "VERTEX_FALLBACK",
    "VERTEX_SPLIT",
    "mikktspace_tangents",
    "vertex_frames",
    "Texture",
    "fit_hsh",
    "fit_ptm",
    "open_texture",
    "relight_mesh",
]
