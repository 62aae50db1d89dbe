"""relight_material: a relightable texture (``.ptm``, HSH ``.rti`` or a
relight/OpenLIME layout) as a Blender material whose node group
"texspace relight" carries a world-space light into each pixel's texture
space with the frames of compute_frames (M = [∂p/∂s; ∂p/∂t; (b/a)·n̂],
Eq. 14) and evaluates the texture's basis there: HP's biquadratic (SPEC §7)
or the hemispherical harmonics of orders 2–4 (``basis_nodes``).

The coefficients come from ``texspace.open_texture(...).coefficients()``
(the Python package; scale and bias applied, 0..1 units) and are packed
into the .blend as float images: image ``k`` holds basis term ``k`` per
channel (an LRGB texture's luminance term in all three), and an LRGB
texture has one more image, its per-texel colour, so that
``colour = clamp((Σ_k w_k(L)·image_k) ⊙ colour image)`` — texspace-rti's
evaluation. A light below the surface (``lw ≤ 0``) gives black.
"""

from __future__ import annotations

import os
from typing import Any, List

import bpy
import numpy as np
import texspace

from . import basis_nodes, operators

GROUP = "texspace relight"


def _image(name: str, rgb: np.ndarray) -> Any:
    """A packed float image from ``(H, W, 3)`` rows top first."""
    h, w, _ = rgb.shape
    img = bpy.data.images.new(name, w, h, alpha=True, float_buffer=True)
    img.colorspace_settings.name = "Non-Color"
    img.use_half_precision = False  # Eevee: 32-bit float textures, as Cycles reads them
    rgba = np.ones((h, w, 4), np.float32)
    rgba[..., :3] = rgb[::-1]  # Blender's rows are bottom first (V-up)
    img.pixels.foreach_set(rgba.ravel())
    img.pack()
    return img


def pack_planes(t: Any, stem: str) -> List[Any]:
    """One float image per basis term (rows flipped to Blender's bottom
    first), plus the colour image for LRGB."""
    a = t.coefficients()  # (H, W, C, terms)
    planes = [np.repeat(a[..., :, k], 3 // a.shape[2], -1) for k in range(t.terms)]
    imgs = [_image(f"{stem} a{k}", p.astype(np.float32)) for k, p in enumerate(planes)]
    if t.color_model == "lrgb":
        imgs.append(_image(f"{stem} colour", t.base_color().astype(np.float32)))
    return imgs


def _math(nt: Any, op: str, a: Any, b: Any = None, x: int = 0, y: int = 0) -> Any:
    n = nt.nodes.new("ShaderNodeMath")
    n.operation = op
    n.location = (x, y)
    nt.links.new(a, n.inputs[0])
    if b is not None:
        if isinstance(b, (int, float)):
            n.inputs[1].default_value = b
        else:
            nt.links.new(b, n.inputs[1])
    return n.outputs[0]


def _vmath(nt: Any, op: str, a: Any, b: Any = None, x: int = 0, y: int = 0) -> Any:
    n = nt.nodes.new("ShaderNodeVectorMath")
    n.operation = op
    n.location = (x, y)
    nt.links.new(a, n.inputs[0])
    if b is not None:
        if isinstance(b, tuple):
            n.inputs[1].default_value = b
        elif op == "SCALE":
            if isinstance(b, (int, float)):
                n.inputs["Scale"].default_value = float(b)
            else:
                nt.links.new(b, n.inputs["Scale"])
        else:
            nt.links.new(b, n.inputs[1])
    return n.outputs["Value" if op == "DOT_PRODUCT" else "Vector"]


def _attribute(nt: Any, name: str, y: int) -> Any:
    n = nt.nodes.new("ShaderNodeAttribute")
    n.attribute_type = "GEOMETRY"
    n.attribute_name = name
    n.location = (-900, y)
    return n


def build_group(images: List[Any], uv_map: str, basis: str, terms: int) -> Any:
    g = bpy.data.node_groups.new(GROUP, "ShaderNodeTree")
    g.interface.new_socket("Light Direction", in_out="INPUT", socket_type="NodeSocketVector")
    g.interface.new_socket("Color", in_out="OUTPUT", socket_type="NodeSocketColor")
    g.interface.new_socket("Texture Light", in_out="OUTPUT", socket_type="NodeSocketVector")
    nt = g
    gin = nt.nodes.new("NodeGroupInput")
    gin.location = (-1300, 0)
    gout = nt.nodes.new("NodeGroupOutput")
    gout.location = (1400, 0)
    # World light → object space (the attributes are object-space rows).
    vt = nt.nodes.new("ShaderNodeVectorTransform")
    vt.vector_type, vt.convert_from, vt.convert_to = "VECTOR", "WORLD", "OBJECT"
    vt.location = (-1100, 200)
    nt.links.new(gin.outputs["Light Direction"], vt.inputs[0])
    lo = vt.outputs[0]
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    geo.location = (-1300, -300)
    nn = nt.nodes.new("ShaderNodeVectorTransform")
    nn.vector_type, nn.convert_from, nn.convert_to = "NORMAL", "WORLD", "OBJECT"
    nn.location = (-1100, -300)
    nt.links.new(geo.outputs["Normal"], nn.inputs[0])
    n_hat = _vmath(nt, "NORMALIZE", nn.outputs[0], x=-900, y=-300)
    dpds = _attribute(nt, "texspace_dpds", 300).outputs["Vector"]
    dpdt = _attribute(nt, "texspace_dpdt", 100).outputs["Vector"]
    ba = _attribute(nt, "texspace_normal_scale", -100).outputs["Fac"]
    # (lu, lv, lw) = normalise(M·L), M's rows ∂p/∂s, ∂p/∂t, (b/a)·n̂ (Eq. 14).
    lu = _vmath(nt, "DOT_PRODUCT", dpds, lo, -700, 300)
    lv = _vmath(nt, "DOT_PRODUCT", dpdt, lo, -700, 100)
    lw = _math(nt, "MULTIPLY", _vmath(nt, "DOT_PRODUCT", n_hat, lo, -700, -200), ba, -550, -100)
    comb = nt.nodes.new("ShaderNodeCombineXYZ")
    comb.location = (-450, 100)
    for i, s in enumerate((lu, lv, lw)):
        nt.links.new(s, comb.inputs[i])
    lt = _vmath(nt, "NORMALIZE", comb.outputs[0], x=-300, y=100)
    nt.links.new(lt, gout.inputs["Texture Light"])
    sep = nt.nodes.new("ShaderNodeSeparateXYZ")
    sep.location = (-150, 100)
    nt.links.new(lt, sep.inputs[0])
    u, v, w = sep.outputs
    b = basis_nodes.Builder(nt, -150, -500)
    weights = basis_nodes.ptm_weights(b, u, v, w) if basis == "ptm" else basis_nodes.hsh_weights(b, u, v, w, terms)
    x0 = max(200, b.x + 200)
    uv = nt.nodes.new("ShaderNodeUVMap")
    uv.uv_map = uv_map
    uv.location = (0, -300)
    acc = None
    for k, img in enumerate(images):
        tex = nt.nodes.new("ShaderNodeTexImage")
        tex.image = img
        tex.interpolation = "Linear"
        tex.extension = "EXTEND"
        tex.location = (x0, 500 - 250 * k)
        tex.hide = True
        nt.links.new(uv.outputs["UV"], tex.inputs["Vector"])
        col = tex.outputs["Color"]
        if k == terms:  # LRGB's colour image
            acc = _vmath(nt, "MULTIPLY", acc, col, x0 + 500, -300)
            continue
        term = _vmath(nt, "SCALE", col, weights[k], x0 + 300, 500 - 250 * k)
        acc = term if acc is None else _vmath(nt, "ADD", acc, term, x0 + 400, 500 - 250 * k)
    lit = _math(nt, "GREATER_THAN", w, 0.0, x0 + 500, 0)
    acc = _vmath(nt, "SCALE", acc, lit, x0 + 650, -100)
    acc = _vmath(nt, "MAXIMUM", acc, (0.0, 0.0, 0.0), x0 + 800, -100)
    acc = _vmath(nt, "MINIMUM", acc, (1.0, 1.0, 1.0), x0 + 950, -100)
    gout.location = (x0 + 1100, 0)
    nt.links.new(acc, gout.inputs["Color"])
    return g


def make_material(obj: Any, filepath: str, light=(0.0, 0.0, 1.0)) -> Any:
    t = texspace.open_texture(filepath)
    mesh = obj.data
    if mesh.attributes.get("texspace_dpds") is None:
        operators.write_frames(mesh, "ESTIMATE", 1.0, "DIRECTION", "")
    stem = os.path.basename(os.path.normpath(filepath))
    if stem == "info.json":  # a relight layout: named by its folder
        stem = os.path.basename(os.path.dirname(os.path.abspath(filepath))) or stem
    images = pack_planes(t, stem)
    group = build_group(images, mesh.uv_layers.active.name, t.basis, t.terms)
    mat = bpy.data.materials.new(f"texspace relight {stem}")
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    node = nt.nodes.new("ShaderNodeGroup")
    node.node_tree = group
    node.inputs["Light Direction"].default_value = light
    emit = nt.nodes.new("ShaderNodeEmission")
    emit.location = (250, 0)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.location = (450, 0)
    nt.links.new(node.outputs["Color"], emit.inputs["Color"])
    nt.links.new(emit.outputs["Emission"], out.inputs["Surface"])
    mesh.materials.clear()
    mesh.materials.append(mat)
    return mat


class TEXSPACE_OT_relight_material(bpy.types.Operator):
    """Give the active mesh a material that relights a .ptm, .rti or relight-layout texture by the group input "Light Direction" (world space)"""

    bl_idname = "texspace.relight_material"
    bl_label = "Relight Material"
    bl_options = {"REGISTER", "UNDO"}

    filepath: bpy.props.StringProperty(name="Texture", subtype="FILE_PATH")  # type: ignore[valid-type]

    @classmethod
    def poll(cls, context: Any) -> bool:
        o = context.active_object
        return o is not None and o.type == "MESH"

    def invoke(self, context: Any, event: Any) -> set:
        context.window_manager.fileselect_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context: Any) -> set:
        obj = context.active_object
        try:
            with operators._ObjectMode(context):
                mat = make_material(obj, bpy.path.abspath(self.filepath))
        except (OSError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self.report({"INFO"}, f"{obj.name}: material {mat.name!r}")
        return {"FINISHED"}


CLASSES = (TEXSPACE_OT_relight_material,)
