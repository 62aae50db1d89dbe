"""The sidebar panel: View3D → N panel → "texspace"."""

from __future__ import annotations

from typing import Any

import bpy


class TEXSPACE_PT_sidebar(bpy.types.Panel):
    bl_label = "texspace"
    bl_idname = "TEXSPACE_PT_sidebar"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "texspace"

    def draw(self, context: Any) -> None:
        layout = self.layout
        col = layout.column(align=True)
        col.operator("texspace.compute_frames", icon="ORIENTATION_NORMAL")
        col.operator("texspace.analyze", icon="VIEWZOOM")
        col.operator("texspace.compare_tangents", icon="ARROW_LEFTRIGHT")
        col.operator("texspace.relight_material", icon="LIGHT_SUN")
        obj = context.active_object
        if obj is None or obj.type != "MESH":
            layout.label(text="Select a mesh")
            return
        s = obj.get("texspace_stats")
        if s is not None:
            box = layout.box()
            box.label(text=f"{s['triangles']} triangles", icon="MESH_DATA")
            box.label(text=f"mirrored {s['mirrored']}  degenerate {s['degenerate']}")
            box.label(text=f"isotropic {s['isotropic']} ({100 * s['isotropic_fraction']:.1f} %)")
            a = s["anisotropy"]
            box.label(text=f"anisotropy p50 {a['p50']:.3f}  p95 {a['p95']:.3f}  max {a['p100']:.3f}")
            b = s["normal_scale"]["estimate"]
            box.label(text=f"b/a p5 {b['p5']:.3f}  p50 {b['p50']:.3f}  p95 {b['p95']:.3f}")
        c = obj.get("texspace_tangent_comparison")
        if c is not None:
            box = layout.box()
            g = c["angle_degrees"]
            box.label(text="vs MikkTSpace (calc_tangents)")
            box.label(text=f"angle p50 {g['p50']:.2f}°  p95 {g['p95']:.2f}°  max {g['p100']:.2f}°")
            box.label(text=f"sign agreement {100 * c['sign_agreement']:.2f} %")


CLASSES = (TEXSPACE_PT_sidebar,)
