"""Meshes for the tests: Blender's primitives and imported files."""

from __future__ import annotations

import bpy
import numpy as np


def only(obj):
    bpy.ops.object.select_all(action="DESELECT")
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj
    return obj


def plane():
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    return only(bpy.context.active_object)


def grid(n: int = 3):
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=n, y_subdivisions=n, size=2.0)
    return only(bpy.context.active_object)


def uv_sphere(smooth: bool = True):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=32, ring_count=16)
    o = only(bpy.context.active_object)
    if smooth:
        bpy.ops.object.shade_smooth()
    return o


def suzanne(smooth: bool = True):
    bpy.ops.mesh.primitive_monkey_add(calc_uvs=True)
    o = only(bpy.context.active_object)
    if smooth:
        bpy.ops.object.shade_smooth()
    return o


def imported(path, kind: str):
    before = set(bpy.data.objects)
    if kind == "gltf":
        bpy.ops.import_scene.gltf(filepath=str(path))
    else:
        bpy.ops.wm.obj_import(filepath=str(path))
    new = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
    assert new, f"nothing imported from {path}"
    return only(new[0])


def uvs(mesh) -> np.ndarray:
    a = np.empty(len(mesh.loops) * 2, np.float32)
    mesh.uv_layers.active.uv.foreach_get("vector", a)
    return a.reshape(-1, 2)


def set_uvs(mesh, a: np.ndarray) -> None:
    mesh.uv_layers.active.uv.foreach_set("vector", np.ascontiguousarray(a, np.float32).ravel())
    mesh.update()


def attribute(mesh, name: str) -> np.ndarray:
    a = mesh.attributes[name]
    width = {"FLOAT_VECTOR": 3, "FLOAT_COLOR": 4}.get(a.data_type, 1)
    field = {"FLOAT_VECTOR": "vector", "FLOAT_COLOR": "color"}.get(a.data_type, "value")
    dtype = np.int32 if a.data_type == "INT" else np.float32
    out = np.empty(len(a.data) * width, dtype)
    a.data.foreach_get(field, out)
    return out.reshape(len(a.data), width) if width > 1 else out
