"""compute_frames on hand-derived cases: the attributes' values, names,
domains, types and lengths, and Blender's V-up UV convention."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from _scenes import attribute, grid, plane, set_uvs, suzanne, uv_sphere, uvs

DOCUMENTED = {
    "texspace_dpds": ("FLOAT_VECTOR", "CORNER"),
    "texspace_dpdt": ("FLOAT_VECTOR", "CORNER"),
    "texspace_normal_scale": ("FLOAT", "CORNER"),
    "texspace_sign": ("INT", "CORNER"),
    "texspace_status": ("INT", "FACE"),
    "texspace_anisotropy": ("FLOAT", "FACE"),
    "texspace_anisotropy_color": ("FLOAT_COLOR", "CORNER"),
}


def run(**kw):
    assert bpy.ops.texspace.compute_frames(**kw) == {"FINISHED"}


def test_default_plane_is_two_units_per_texture_unit_and_v_up():
    o = plane()
    run()
    me = o.data
    dpds, dpdt = attribute(me, "texspace_dpds"), attribute(me, "texspace_dpdt")
    # The 2×2 plane carries the unit UV square: ∂p/∂s = 2 x̂. Blender's UVs
    # are V-up (the corner at y = +1 has v = 1), so ∂p/∂t = +2 ŷ; read as
    # V-down (glTF) it would be −2 ŷ and the layout would be mirrored.
    np.testing.assert_allclose(dpds, np.tile([2.0, 0, 0], (4, 1)), atol=1e-6)
    np.testing.assert_allclose(dpdt, np.tile([0, 2.0, 0], (4, 1)), atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(dpds, axis=1), 2.0, rtol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(dpdt, axis=1), 2.0, rtol=1e-6)
    assert (attribute(me, "texspace_sign") == 1).all()
    assert (attribute(me, "texspace_status") == 0).all()
    np.testing.assert_allclose(attribute(me, "texspace_anisotropy"), 1.0, rtol=1e-6)
    # Isotropic: every rule gives b/a = |∂p/∂s| = 2 (Eq. 18, 24).
    np.testing.assert_allclose(attribute(me, "texspace_normal_scale"), 2.0, rtol=1e-6)


def test_v_up_matches_blender_mikktspace_handedness():
    # calc_tangents() runs MikkTSpace on Blender's UVs: its tangent is +x and
    # bitangent_sign +1 on the default plane, as texspace's ∂p/∂s and sign.
    o = plane()
    run()
    me = o.data
    me.calc_tangents()
    t = np.empty(len(me.loops) * 3, np.float32)
    me.loops.foreach_get("tangent", t)
    s = np.empty(len(me.loops), np.float32)
    me.loops.foreach_get("bitangent_sign", s)
    np.testing.assert_allclose(t.reshape(-1, 3), np.tile([1.0, 0, 0], (4, 1)), atol=1e-6)
    assert (s == attribute(me, "texspace_sign")).all()


def test_uv_scaled_two_along_u_halves_dpds():
    o = plane()
    set_uvs(o.data, uvs(o.data) * [2.0, 1.0])
    run()
    np.testing.assert_allclose(np.linalg.norm(attribute(o.data, "texspace_dpds"), axis=1), 1.0, rtol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(attribute(o.data, "texspace_dpdt"), axis=1), 2.0, rtol=1e-6)
    np.testing.assert_allclose(attribute(o.data, "texspace_anisotropy"), 2.0, rtol=1e-6)
    # estimate rule, Eq. 24: sqrt((h + x)/2) = sqrt((1 + 4)/2)
    np.testing.assert_allclose(attribute(o.data, "texspace_normal_scale"), np.sqrt(2.5), rtol=1e-6)


def test_depth_multiplies_normal_scale():
    o = plane()
    run(depth=3.0, rule="LOWER")
    np.testing.assert_allclose(attribute(o.data, "texspace_normal_scale"), 6.0, rtol=1e-6)


@pytest.mark.parametrize("axis", [0, 1])
def test_mirrored_uvs_give_sign_minus_one(axis):
    o = plane()
    c = uvs(o.data)
    c[:, axis] = 1.0 - c[:, axis]
    set_uvs(o.data, c)
    run()
    me = o.data
    assert (attribute(me, "texspace_sign") == -1).all()
    me.calc_tangents()
    s = np.empty(len(me.loops), np.float32)
    me.loops.foreach_get("bitangent_sign", s)
    assert (s == -1).all(), "Blender's MikkTSpace agrees that the layout is mirrored"


def test_collapsed_face_uvs_give_that_face_a_status():
    o = grid(4)
    me = o.data
    c = uvs(me)
    f = me.polygons[4]
    c[list(f.loop_indices)] = c[f.loop_start]
    set_uvs(me, c)
    bpy.ops.texspace.compute_frames()  # FINISHED, with a warning
    status = attribute(me, "texspace_status")
    assert status[4] == 2  # STATUS_DEGENERATE_UVS of both its triangles
    assert (np.delete(status, 4) == 0).all()
    col = attribute(me, "texspace_anisotropy_color")
    assert np.allclose(col[list(f.loop_indices)], [1, 0, 1, 1])
    for name in ("texspace_dpds", "texspace_dpdt", "texspace_normal_scale"):
        assert np.isfinite(attribute(me, name)).all()


@pytest.mark.parametrize("make", [plane, uv_sphere, suzanne], ids=["plane", "uv_sphere", "suzanne"])
def test_every_attribute_has_documented_name_domain_type_length(make):
    o = make()
    run()
    me = o.data
    for name, (kind, domain) in DOCUMENTED.items():
        a = me.attributes.get(name)
        assert a is not None, name
        assert (a.data_type, a.domain) == (kind, domain), name
        n = len(me.loops) if domain == "CORNER" else len(me.polygons)
        assert len(a.data) == n, name
        assert np.isfinite(attribute(me, name)).all(), name
    assert me.color_attributes.active_color.name == "texspace_anisotropy_color"
    assert set(np.unique(attribute(me, "texspace_sign"))) <= {-1, 1}
    # Running again replaces the attributes instead of adding copies.
    run(rule="UPPER")
    assert sum(a.name.startswith("texspace_") for a in me.attributes) == len(DOCUMENTED)


def test_face_anisotropy_is_the_largest_of_its_triangles():
    # A quad whose two triangles are stretched differently: u of one corner moved.
    o = plane()
    me = o.data
    c = uvs(me)
    c[2] = c[2] + [0.5, 0.0]
    set_uvs(me, c)
    run()
    import texspace
    from texspace_blender import mesh_data

    m = mesh_data.read(me)
    a = texspace.analyze(m.positions.astype(float), m.uvs.astype(float), m.triangles).anisotropy
    assert a.shape == (2,) and abs(a[0] - a[1]) > 0.1
    np.testing.assert_allclose(attribute(me, "texspace_anisotropy"), [a.max()], rtol=1e-6)


def test_named_uv_map_and_errors():
    o = plane()
    me = o.data
    second = me.uv_layers.new(name="stretched")
    c = uvs(me) * [2.0, 1.0]
    second.uv.foreach_set("vector", c.astype(np.float32).ravel())
    run(uv_map="stretched")
    np.testing.assert_allclose(np.linalg.norm(attribute(me, "texspace_dpds"), axis=1), 1.0, rtol=1e-6)
    with pytest.raises(RuntimeError, match="no UV map 'nope'"):
        bpy.ops.texspace.compute_frames(uv_map="nope")
    with pytest.raises(RuntimeError, match="VECTOR"):
        bpy.ops.texspace.compute_frames(mode="VECTOR")


def test_selected_objects_all_get_attributes():
    a = plane()
    b = uv_sphere()
    a.select_set(True)
    run()
    assert "texspace_dpds" in a.data.attributes and "texspace_dpds" in b.data.attributes


def test_edit_mode_is_left_for_the_computation_and_restored():
    o = uv_sphere()
    bpy.ops.object.mode_set(mode="EDIT")
    run()
    assert bpy.context.mode == "EDIT_MESH"
    bpy.ops.object.mode_set(mode="OBJECT")
    assert len(o.data.attributes["texspace_dpds"].data) == len(o.data.loops)
