"""The operators: compute_frames, analyze, compare_tangents."""

from __future__ import annotations

from typing import Any, Iterable, List

import bpy
import numpy as np

from . import compute, mesh_data

RULE_ITEMS = [
    ("ESTIMATE", "Estimate", "b/a = sqrt((h + x)/2) (Eq. 24)"),
    ("LOWER", "Lower", "b/a = sqrt(l1), the smaller eigenvalue (Eq. 23)"),
    ("UPPER", "Upper", "b/a = sqrt(l0), the larger eigenvalue (Eq. 23)"),
    ("ARITHMETIC", "Arithmetic", "mean of sqrt(l0) and sqrt(l1)"),
    ("GEOMETRIC", "Geometric", "(l0·l1)^(1/4)"),
    ("HARMONIC", "Harmonic", "harmonic mean of sqrt(l0) and sqrt(l1)"),
    ("ISOTROPIC", "Isotropic", "|q0|/|d0| (Eq. 18)"),
]
MODE_ITEMS = [
    ("DIRECTION", "Direction", "M = (B⁻¹)ᵀ: rows ∂p/∂s, ∂p/∂t, (b/a)·n̂ (Eq. 14)"),
    ("VECTOR", "Vector", "B: rows ∇s, ∇t (per triangle only; refused for per-corner attributes)"),
]

#: Attribute name → (data type, domain), as documented.
ATTRIBUTES = {
    "texspace_dpds": ("FLOAT_VECTOR", "CORNER"),
    "texspace_dpdt": ("FLOAT_VECTOR", "CORNER"),
    "texspace_normal_scale": ("FLOAT", "CORNER"),
    "texspace_sign": ("INT", "CORNER"),
    "texspace_status": ("INT", "FACE"),
    "texspace_anisotropy": ("FLOAT", "FACE"),
    "texspace_anisotropy_color": ("FLOAT_COLOR", "CORNER"),
}


def _meshes(context: Any) -> List[Any]:
    objs = [o for o in context.selected_objects if o.type == "MESH"]
    active = context.active_object
    if not objs and active is not None and active.type == "MESH":
        objs = [active]
    return objs


class _ObjectMode:
    """Leave edit mode for the duration (mesh data is only current in object mode)."""

    def __init__(self, context: Any) -> None:
        self.context = context
        self.mode = context.mode

    def __enter__(self) -> None:
        if self.mode == "EDIT_MESH":
            bpy.ops.object.mode_set(mode="OBJECT")

    def __exit__(self, *exc: Any) -> None:
        if self.mode == "EDIT_MESH":
            bpy.ops.object.mode_set(mode="EDIT")


def write_frames(mesh: Any, rule: str, depth: float, mode: str, uv_map: str) -> compute.CornerFrames:
    m = mesh_data.read(mesh, uv_map)
    f = compute.corner_frames(m, rule.lower(), depth, mode.lower())
    w = mesh_data.write_attribute
    w(mesh, "texspace_dpds", "FLOAT_VECTOR", "CORNER", f.dpds)
    w(mesh, "texspace_dpdt", "FLOAT_VECTOR", "CORNER", f.dpdt)
    w(mesh, "texspace_normal_scale", "FLOAT", "CORNER", f.normal_scale)
    w(mesh, "texspace_sign", "INT", "CORNER", f.sign)
    w(mesh, "texspace_status", "INT", "FACE", f.face_status)
    w(mesh, "texspace_anisotropy", "FLOAT", "FACE", f.face_anisotropy)
    mesh_data.write_color(mesh, "texspace_anisotropy_color", f.corner_color)
    mesh.update()
    return f


class TEXSPACE_OT_compute_frames(bpy.types.Operator):
    """Per-corner texture frames (∂p/∂s, ∂p/∂t, b/a, mirror sign) and per-face status and anisotropy as mesh attributes"""

    bl_idname = "texspace.compute_frames"
    bl_label = "Compute Frames"
    bl_options = {"REGISTER", "UNDO"}

    rule: bpy.props.EnumProperty(name="Rule", items=RULE_ITEMS, default="ESTIMATE")  # type: ignore[valid-type]
    depth: bpy.props.FloatProperty(name="Depth", default=1.0, min=1e-6, description="Multiplier on b/a (bump depth)")  # type: ignore[valid-type]
    mode: bpy.props.EnumProperty(name="Mode", items=MODE_ITEMS, default="DIRECTION")  # type: ignore[valid-type]
    uv_map: bpy.props.StringProperty(name="UV Map", default="", description="UV map to use (empty: the active one)")  # type: ignore[valid-type]

    @classmethod
    def poll(cls, context: Any) -> bool:
        return bool(_meshes(context))

    def execute(self, context: Any) -> set:
        done = 0
        with _ObjectMode(context):
            for obj in _meshes(context):
                try:
                    f = write_frames(obj.data, self.rule, self.depth, self.mode, self.uv_map)
                except ValueError as e:
                    self.report({"ERROR"}, f"{obj.name}: {e}")
                    return {"CANCELLED"}
                bad = int(np.count_nonzero(f.face_status))
                if bad:
                    self.report({"WARNING"}, f"{obj.name}: {bad} face(s) with degenerate triangles (texspace_status ≠ 0)")
                done += 1
        self.report({"INFO"}, f"texspace frames written on {done} mesh(es)")
        return {"FINISHED"}


class TEXSPACE_OT_analyze(bpy.types.Operator):
    """The numbers of `texspace stats` for the active mesh, stored as its custom property texspace_stats"""

    bl_idname = "texspace.analyze"
    bl_label = "Analyze"
    bl_options = {"REGISTER", "UNDO"}

    uv_map: bpy.props.StringProperty(name="UV Map", default="")  # type: ignore[valid-type]

    @classmethod
    def poll(cls, context: Any) -> bool:
        o = context.active_object
        return o is not None and o.type == "MESH"

    def execute(self, context: Any) -> set:
        obj = context.active_object
        with _ObjectMode(context):
            try:
                s = compute.stats(mesh_data.read(obj.data, self.uv_map))
            except ValueError as e:
                self.report({"ERROR"}, f"{obj.name}: {e}")
                return {"CANCELLED"}
        obj["texspace_stats"] = s
        self.report({"INFO"}, f"{obj.name}: {compute.summary_line(s)}")
        return {"FINISHED"}


class TEXSPACE_OT_compare_tangents(bpy.types.Operator):
    """Angles between texspace's tangent direction and Blender's MikkTSpace tangents (Mesh.calc_tangents)"""

    bl_idname = "texspace.compare_tangents"
    bl_label = "Compare with MikkTSpace"
    bl_options = {"REGISTER"}

    uv_map: bpy.props.StringProperty(name="UV Map", default="")  # type: ignore[valid-type]

    @classmethod
    def poll(cls, context: Any) -> bool:
        o = context.active_object
        return o is not None and o.type == "MESH"

    def execute(self, context: Any) -> set:
        obj = context.active_object
        with _ObjectMode(context):
            try:
                r = compare_mesh(obj.data, self.uv_map)
            except (ValueError, RuntimeError) as e:
                self.report({"ERROR"}, f"{obj.name}: {e}")
                return {"CANCELLED"}
        obj["texspace_tangent_comparison"] = r
        a = r["angle_degrees"]
        self.report({"INFO"}, f"{obj.name}: angle to MikkTSpace p50 {a['p50']:.3f}° p95 {a['p95']:.3f}° max {a['p100']:.3f}°, sign agreement {100 * r['sign_agreement']:.2f} %")
        return {"FINISHED"}


def compare_mesh(mesh: Any, uv_map: str = "") -> dict:
    """texspace's per-corner ∂p/∂s against ``calc_tangents()`` on the same UV map."""
    m = mesh_data.read(mesh, uv_map)
    f = compute.corner_frames(m)
    mesh.calc_tangents(uvmap=m.uv_map)  # RuntimeError on n-gons (MikkTSpace needs tris/quads)
    try:
        n = len(mesh.loops)
        t = np.empty(n * 3, np.float32)
        mesh.loops.foreach_get("tangent", t)
        nb = np.empty(n * 3, np.float32)
        mesh.loops.foreach_get("normal", nb)
        s = np.empty(n, np.float32)
        mesh.loops.foreach_get("bitangent_sign", s)
    finally:
        mesh.free_tangents()
    r = compute.compare(f.dpds, f.sign, nb.reshape(n, 3), t.reshape(n, 3), s)
    r["uv_map"] = m.uv_map
    return r


CLASSES: Iterable[type] = (TEXSPACE_OT_compute_frames, TEXSPACE_OT_analyze, TEXSPACE_OT_compare_tangents)
