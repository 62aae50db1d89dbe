"""Blender mesh data as NumPy arrays, read with ``foreach_get``.

texspace works on a triangle list over vertices that each carry one
position and one texture coordinate. Blender stores texture coordinates
per *corner* (loop), so the arrays here are per corner: corner ``l`` has
the position of its vertex, its UV and its (split) normal, and each of
Blender's loop triangles (the triangulation Blender itself renders and
exports) is a triple of corner indices. texspace's per-vertex pooling then
welds corners with bit-equal position, UV and normal within one fan, which
is how the glTF writer splits vertices at seams, mirrors and hard edges.

Blender's UVs are **V-up** (v = 0 at the bottom of the image, as in OBJ),
so they are passed to texspace as they are; glTF's V-down coordinates are
``(u, 1 - v)`` of these. No per-element Python loop touches the data.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Optional

import numpy as np


class MeshDataError(ValueError):
    """The mesh cannot be analysed (no UV map, no faces, ...)."""


@dataclasses.dataclass(frozen=True)
class CornerMesh:
    """A mesh's loop triangles over its corners."""

    #: ``(L, 3) float32``: the position of each corner's vertex (object space).
    positions: np.ndarray
    #: ``(L, 2) float32``: each corner's UV, V-up as Blender stores it.
    uvs: np.ndarray
    #: ``(L, 3) float32``: each corner's normal (Blender's split normals).
    normals: np.ndarray
    #: ``(T, 3) uint32``: the corners of each loop triangle.
    triangles: np.ndarray
    #: ``(T,) int32``: the face each loop triangle belongs to.
    triangle_faces: np.ndarray
    #: ``(L,) int32``: the vertex of each corner.
    corner_vertices: np.ndarray
    #: Number of faces.
    faces: int
    #: The UV map's name.
    uv_map: str


def uv_layer(mesh: Any, name: str = "") -> Any:
    """The named UV map, or the active one for ``""``."""
    if name:
        layer = mesh.uv_layers.get(name)
        if layer is None:
            names = ", ".join(repr(u.name) for u in mesh.uv_layers) or "none"
            raise MeshDataError(f"mesh {mesh.name!r} has no UV map {name!r} (it has {names})")
        return layer
    layer = mesh.uv_layers.active
    if layer is None:
        raise MeshDataError(f"mesh {mesh.name!r} has no UV map: unwrap it first (UV → Unwrap)")
    return layer


def read(mesh: Any, uv_map: str = "") -> CornerMesh:
    """Read ``mesh`` (a ``bpy.types.Mesh`` in object mode) as corner arrays."""
    layer = uv_layer(mesh, uv_map)
    mesh.calc_loop_triangles()
    n_vert = len(mesh.vertices)
    n_loop = len(mesh.loops)
    n_tri = len(mesh.loop_triangles)
    if n_tri == 0:
        raise MeshDataError(f"mesh {mesh.name!r} has no faces")

    co = np.empty(n_vert * 3, np.float32)
    mesh.vertices.foreach_get("co", co)
    corner_vertices = np.empty(n_loop, np.int32)
    mesh.loops.foreach_get("vertex_index", corner_vertices)
    uv = np.empty(n_loop * 2, np.float32)
    layer.uv.foreach_get("vector", uv)
    normals = np.empty(n_loop * 3, np.float32)
    mesh.corner_normals.foreach_get("vector", normals)
    tris = np.empty(n_tri * 3, np.int32)
    mesh.loop_triangles.foreach_get("loops", tris)
    tri_faces = np.empty(n_tri, np.int32)
    mesh.loop_triangles.foreach_get("polygon_index", tri_faces)

    positions = co.reshape(n_vert, 3)[corner_vertices]
    return CornerMesh(
        positions=positions,
        uvs=uv.reshape(n_loop, 2),
        normals=normals.reshape(n_loop, 3),
        triangles=tris.reshape(n_tri, 3).astype(np.uint32),
        triangle_faces=tri_faces,
        corner_vertices=corner_vertices,
        faces=len(mesh.polygons),
        uv_map=layer.name,
    )


def face_max(values: np.ndarray, triangle_faces: np.ndarray, faces: int, initial: Optional[float] = 0) -> np.ndarray:
    """The largest of each face's triangles' ``values`` (unbuffered scatter)."""
    out = np.full(faces, initial, values.dtype)
    np.maximum.at(out, triangle_faces, values)
    return out


def write_attribute(mesh: Any, name: str, kind: str, domain: str, values: np.ndarray) -> None:
    """Create (or replace) an attribute and fill it with ``foreach_set``."""
    old = mesh.attributes.get(name)
    if old is not None and (old.data_type != kind or old.domain != domain):
        mesh.attributes.remove(old)
        old = None
    attr = old if old is not None else mesh.attributes.new(name, kind, domain)
    field = {"FLOAT_VECTOR": "vector", "FLOAT": "value", "INT": "value", "FLOAT_COLOR": "color"}[kind]
    dtype = np.int32 if kind == "INT" else np.float32
    attr.data.foreach_set(field, np.ascontiguousarray(values, dtype).ravel())


def write_color(mesh: Any, name: str, rgba: np.ndarray) -> None:
    """A CORNER colour attribute, made the active and render colour."""
    old = mesh.color_attributes.get(name)
    if old is not None and (old.data_type != "FLOAT_COLOR" or old.domain != "CORNER"):
        mesh.color_attributes.remove(old)
        old = None
    attr = old if old is not None else mesh.color_attributes.new(name, "FLOAT_COLOR", "CORNER")
    attr.data.foreach_set("color", np.ascontiguousarray(rgba, np.float32).ravel())
    mesh.color_attributes.active_color = attr
    mesh.color_attributes.render_color_index = mesh.color_attributes.find(name)
