"""Every operator on Blender's primitives and on imported files; analyze's
texspace_stats against `texspace stats --json` on the same mesh exported to
glTF by Blender; texspace's tangents against Blender's calc_tangents()."""

from __future__ import annotations

import json
import subprocess

import bpy
import numpy as np
import pytest
from conftest import cli, shared

from _scenes import imported, plane, set_uvs, suzanne, uv_sphere, uvs

PRIMITIVES = {"plane": plane, "uv_sphere": uv_sphere, "suzanne": suzanne}
FILES = {
    "gltf": ("meshes/khronos/NormalTangentTest.glb", "gltf"),
    "obj": ("meshes/spot/spot_triangulated.obj", "obj"),
}


def make(name):
    if name in PRIMITIVES:
        return PRIMITIVES[name]()
    rel, kind = FILES[name]
    return imported(shared(rel), kind)


def run_all(o):
    assert bpy.ops.texspace.compute_frames() == {"FINISHED"}
    assert bpy.ops.texspace.analyze() == {"FINISHED"}
    assert bpy.ops.texspace.compare_tangents() == {"FINISHED"}
    return o["texspace_stats"].to_dict(), o["texspace_tangent_comparison"].to_dict()


@pytest.mark.parametrize("name", [*PRIMITIVES, *FILES])
def test_every_operator_runs(name):
    o = make(name)
    s, c = run_all(o)
    o.data.calc_loop_triangles()
    assert s["triangles"] == len(o.data.loop_triangles)
    assert c["corners"] == len(o.data.loops)
    assert 0 <= s["mirrored"] <= s["ok"] <= s["triangles"]


def test_obj_import_keeps_spot_mirrored_region():
    # SOURCES.md: spot has 177 mirrored triangles in its V-up OBJ coordinates.
    # Blender's importer keeps V-up, so texspace sees the same 177.
    o = make("obj")
    bpy.ops.texspace.analyze()
    assert o["texspace_stats"]["mirrored"] == 177


def _close(a, b, rtol, path):
    if isinstance(a, dict):
        for k in a.keys() & b.keys():
            _close(a[k], b[k], rtol, f"{path}.{k}")
    elif isinstance(a, float) or isinstance(b, float):
        assert a == pytest.approx(b, rel=rtol, abs=1e-9), path
    else:
        assert a == b, path


@pytest.mark.parametrize("name", ["uv_sphere", "suzanne", "obj", "gltf"])
def test_stats_equal_cli_on_gltf_export(name, tmp_path):
    exe = cli()
    o = make(name)
    # The export stores glTF's V-down 1 − v in float32, and --flip-v takes
    # 1 − (that) back: v moves by up to an ulp, which moves the stretched
    # slivers' anisotropy by up to 0.5 % (spot). On UVs on a 2⁻²⁰ grid both
    # subtractions are exact, so both sides see the same numbers.
    set_uvs(o.data, np.round(uvs(o.data).astype(np.float64) * 2.0**20) / 2.0**20)
    bpy.ops.texspace.analyze()
    mine = o["texspace_stats"].to_dict()
    glb = tmp_path / "mesh.glb"
    bpy.ops.export_scene.gltf(filepath=str(glb), use_selection=True, export_format="GLB", export_materials="NONE", export_animations=False)
    # The file stores glTF's V-down (u, 1 − v); --flip-v reads it back V-up,
    # Blender's convention, so "mirrored" counts the same triangles.
    out = subprocess.run([str(exe), "stats", "--json", "--flip-v", str(glb)], check=True, capture_output=True, text=True)
    theirs = json.loads(out.stdout)
    shared_keys = mine.keys() & theirs.keys()
    assert {"triangles", "mirrored", "isotropic", "anisotropy", "normal_scale", "status"} <= shared_keys
    assert mine["degenerate"] == theirs["triangles"] - theirs["status"]["ok"]
    # Counts exactly; floats to 1e-12 relative (both compute in f64 from the
    # same float32 numbers; only the summation order may differ).
    for k in sorted(shared_keys):
        _close(mine[k], theirs[k], 1e-12, k)


# Bound (degrees) on the angle between texspace's tangent direction (∂p/∂s in
# the plane of the corner normal) and Blender's MikkTSpace tangent, on smooth
# meshes, at the 95th percentile and at worst. Both average per-triangle
# tangents over the same fans with MikkTSpace's corner-angle weights;
# MikkTSpace normalises each triangle's tangent first, texspace keeps the
# paper's scale, so they differ where a fan's triangles are stretched
# unequally (measured: UV sphere p95 0.30°, max 0.30°, the pole fans;
# Suzanne p50 1.6°, p95 12.7°, and up to 159° at a few vertices where its UV
# layout pinches, so that the fan's ∂p/∂s point apart and the two weightings
# pick different means; spot, smoothed, p50 0.09°, p95 2.6°, max 62°). The bounds: (p50, p95, max or None).
TANGENT_BOUNDS = {"uv_sphere": (0.2, 0.35, 0.35), "suzanne": (2.0, 15.0, None), "obj": (0.2, 3.0, None)}


@pytest.mark.parametrize("name", list(TANGENT_BOUNDS))
def test_tangents_agree_with_calc_tangents(name):
    o = make(name)
    bpy.ops.object.shade_smooth()  # spot's OBJ has no normals: flat on import
    bpy.ops.texspace.compare_tangents()
    c = o["texspace_tangent_comparison"].to_dict()
    p50, p95, worst = TANGENT_BOUNDS[name]
    print(name, c)
    assert c["compared"] == c["corners"]
    assert c["angle_degrees"]["p50"] <= p50
    assert c["angle_degrees"]["p95"] <= p95
    if worst is not None:
        assert c["angle_degrees"]["p100"] <= worst
    assert c["sign_agreement"] >= 0.99


def test_sidebar_panel_is_registered():
    panel = bpy.types.TEXSPACE_PT_sidebar
    assert (panel.bl_space_type, panel.bl_region_type, panel.bl_category, panel.bl_label) == ("VIEW_3D", "UI", "texspace", "texspace")
