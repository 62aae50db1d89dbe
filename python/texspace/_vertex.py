"""Per-vertex results (re-exported by ``__init__``): texspace's own
per-vertex frames and MikkTSpace tangents. Both re-index the mesh, since a
vertex whose corners get different results (a mirror boundary, separate
fans, a hard edge) is split: each result carries ``remap`` (the input vertex
each output vertex copies) and ``indices`` (the triangles over the output
vertices, in input order).
"""

from __future__ import annotations

import dataclasses
from typing import Any, Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _api
from ._api import FloatArray, Mode, Rule, _native

__all__ = [
    "MikkTSpaceTangents",
    "VERTEX_BORROWED",
    "VERTEX_FALLBACK",
    "VERTEX_OK",
    "VERTEX_SPLIT",
    "VertexFrames",
    "mikktspace_tangents",
    "vertex_frames",
]

#: Per-vertex status bits (``VertexFrames.status``): 0 is ok.
VERTEX_OK = 0
#: Some incident triangles were degenerate; the frame comes from the others.
VERTEX_BORROWED = 1
#: Every incident triangle was degenerate: the mean of their fallback frames.
VERTEX_FALLBACK = 2
#: A copy of an input vertex used by several fans (both signs of ``Δ``,
#: triangles not adjacent around it, or a hard edge).
VERTEX_SPLIT = 4


@dataclasses.dataclass(frozen=True)
class VertexFrames:
    """texspace's per-vertex frames of a re-indexed mesh (``V′`` output vertices)."""

    #: ``(V′, 3, 3) float``: rows ``∂p/∂s``, ``∂p/∂t``, ``(b/a)·n̂``, each the
    #: corner-angle-weighted mean over the vertex's fan (unnormalised rows).
    frames: FloatArray
    #: ``(V′,) uint32``: the input vertex each output vertex copies.
    remap: NDArray[np.uint32]
    #: ``(T, 3) uint32``: the triangles, in input order, over the output vertices.
    indices: NDArray[np.uint32]
    #: ``(V′,) int8``: the sign of ``Δ`` of the vertex's fan (+1, or -1 mirrored).
    signs: NDArray[np.int8]
    #: ``(V′,) uint8``: bits ``VERTEX_BORROWED`` (1), ``VERTEX_FALLBACK`` (2),
    #: ``VERTEX_SPLIT`` (4); 0 ok.
    status: NDArray[np.uint8]

    def __len__(self) -> int:
        return int(self.remap.shape[0])


@dataclasses.dataclass(frozen=True)
class MikkTSpaceTangents:
    """MikkTSpace tangents of a re-indexed mesh (``V′`` output vertices)."""

    #: ``(V′, 4) float32``: unit tangent ``xyz`` and handedness ``w = ±1`` in
    #: glTF's convention (bitangent ``cross(normal, xyz)·w``).
    tangents: NDArray[np.float32]
    #: ``(V′,) uint32``: the input vertex each output vertex copies.
    remap: NDArray[np.uint32]
    #: ``(T, 3) uint32``: the triangles, in input order, over the output vertices.
    indices: NDArray[np.uint32]

    def __len__(self) -> int:
        return int(self.remap.shape[0])


def vertex_frames(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = None,
    *,
    normals: Optional[ArrayLike] = None,
    rule: Rule = "estimate",
    depth: float = 1.0,
    mode: Mode = "direction",
    threads: Optional[int] = None,
) -> VertexFrames:
    """texspace's own per-vertex frames: the rows of ``M`` averaged per vertex fan.

    Each output vertex gets the rows of every incident triangle's ``M``
    (Eq. 14), weighted by the triangle's corner angle at the vertex
    (MikkTSpace's weight, on the unnormalised rows so the paper's scale is
    kept). Corners pool only as MikkTSpace groups them: corners of one input
    vertex, or of vertices with bit-equal position and uv (and normal, when
    ``normals`` is given), within one fan of triangles joined by edges
    through the vertex, of one sign of ``Δ``, and not across triangles whose
    normals are more than 90° apart. A vertex in several fans is split, so
    the mesh is re-indexed.

    Parameters
    ----------
    positions, uvs, indices, rule, depth, threads
        As for :func:`texspace.frames`.
    normals : (V, 3) float, optional
        The mesh's vertex normals: vertices with equal position and uv but
        different normals (a hard edge) are then kept apart.
    mode : {"direction"}
        Per-vertex frames average the rows of ``M``; ``"vector"`` raises
        ``ValueError`` (the rows of ``B`` are gradients, per triangle only).

    Returns
    -------
    VertexFrames
        ``frames``, ``remap``, ``indices``, ``signs``, ``status``.

    Examples
    --------
    A square folded along its diagonal, its second half mirrored in UV:

    >>> import texspace
    >>> p = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]
    >>> c = [[0, 0], [1, 0], [1, 1], [2, 0]]
    >>> v = texspace.vertex_frames(p, c, [[0, 1, 2], [0, 2, 3]])
    >>> v.remap, v.signs
    (array([0, 0, 1, 2, 2, 3], dtype=uint32), array([ 1, -1,  1,  1, -1, -1], dtype=int8))
    >>> v.indices
    array([[0, 2, 3],
           [1, 4, 5]], dtype=uint32)
    """
    p, c, ix, _t = _api._mesh(positions, uvs, indices)
    n = None if normals is None else _api._floats(normals, "normals", "(V, 3)", 3, p.dtype)
    if n is not None and n.shape[0] != p.shape[0]:
        raise ValueError(f"normals must have shape (V, 3) = ({p.shape[0]}, 3), one per position, got {n.shape}")
    r = _api._rule(rule)
    m = _api._mode(mode)
    d = _api._depth(depth)
    k = _api._threads(threads)
    out = _native.vertex_frames(p, c, ix, n, r, d, m, k)
    return VertexFrames(**out)


def mikktspace_tangents(
    positions: ArrayLike,
    normals: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = None,
) -> MikkTSpaceTangents:
    """MikkTSpace tangents, the ones glTF assumes and normal-map bakers use.

    Computed by the ``bevy_mikktspace`` crate (a port of Mikkelsen's
    reference C code, byte-identical to it on x86) in ``float32``, as the
    reference does, on the texture coordinates as given, in glTF's
    convention: ``uvs`` are glTF's (V pointing down the image, as stored in
    a ``.gltf``/``.glb``) and ``w`` is such that glTF's bitangent
    ``cross(normal, xyz)·w`` matches normal maps baked by Blender, Substance
    or xNormal (the reference's sign negated, as three.js does for glTF).
    For OBJ/PLY-style V-up coordinates pass ``(u, 1 - v)``.

    Corners that MikkTSpace gives different tangents split their vertex, so
    the mesh is re-indexed.

    Parameters
    ----------
    positions : (V, 3) float
    normals : (V, 3) float
        Unit vertex normals (the file's).
    uvs : (V, 2) float
        Texture coordinates in glTF's convention.
    indices : (T, 3) int, optional
        As for :func:`texspace.frames`.

    Returns
    -------
    MikkTSpaceTangents
        ``tangents`` ``(V′, 4)``, ``remap``, ``indices``.

    Examples
    --------
    >>> import texspace
    >>> p = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]
    >>> t = texspace.mikktspace_tangents(p, [[0, 0, 1]] * 3, [[0, 1], [1, 1], [0, 0]])
    >>> t.tangents
    array([[1., 0., 0., 1.],
           [1., 0., 0., 1.],
           [1., 0., 0., 1.]], dtype=float32)
    """
    f32 = np.dtype(np.float32)
    p = _api._floats(positions, "positions", "(V, 3)", 3, f32)
    n = _api._floats(normals, "normals", "(V, 3)", 3, f32)
    p, c, ix, _t = _api._mesh(p, uvs, indices)
    if n.shape[0] != p.shape[0]:
        raise ValueError(f"normals must have shape (V, 3) = ({p.shape[0]}, 3), one per position, got {n.shape}")
    out: Any = _native.mikktspace_tangents(p, n, c, ix)
    return MikkTSpaceTangents(**out)
