"""Render the anisotropy colours that compute_frames writes (Cycles, CPU),
for the README: spot (../shared/data, Keenan Crane, public domain) when
present, else Suzanne.

    target/blender-venv/bin/python blender/tools/render_anisotropy.py OUT.png

Headless Blender (the bpy module) has no window to screenshot, so this is a
render of what the viewport shows in Solid → Attribute colour mode: the
texspace_anisotropy_color corner attribute through an emission shader.
"""

import math
import os
import pathlib
import sys

import bpy

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "blender"))
import texspace_blender  # noqa: E402

out = sys.argv[-1]
texspace_blender.register()
bpy.ops.wm.read_factory_settings(use_empty=True)
spot = ROOT.parent / "shared" / "data" / "meshes" / "spot" / "spot_triangulated.obj"
if spot.exists():
    bpy.ops.wm.obj_import(filepath=str(spot))
    obj = bpy.context.selected_objects[0]
    obj.rotation_euler = (math.radians(90), 0, math.radians(-120))
else:
    bpy.ops.mesh.primitive_monkey_add(calc_uvs=True)
    obj = bpy.context.active_object
bpy.context.view_layer.objects.active = obj
obj.select_set(True)
bpy.ops.object.shade_smooth()
bpy.ops.texspace.compute_frames()

mat = bpy.data.materials.new("anisotropy")
mat.use_nodes = True
nt = mat.node_tree
nt.nodes.clear()
attr = nt.nodes.new("ShaderNodeAttribute")
attr.attribute_name = "texspace_anisotropy_color"
emit = nt.nodes.new("ShaderNodeEmission")
outn = nt.nodes.new("ShaderNodeOutputMaterial")
nt.links.new(attr.outputs["Color"], emit.inputs["Color"])
nt.links.new(emit.outputs["Emission"], outn.inputs["Surface"])
obj.data.materials.clear()
obj.data.materials.append(mat)

bpy.ops.object.camera_add(location=(0, -3.6, 0.5), rotation=(math.radians(85), 0, 0))
cam = bpy.context.active_object
bpy.context.scene.camera = cam
s = bpy.context.scene
s.render.engine = "CYCLES"
s.cycles.device = "CPU"
s.cycles.samples = 16
s.render.resolution_x = 480
s.render.resolution_y = 360
s.render.film_transparent = True
s.view_settings.view_transform = "Standard"
s.render.filepath = os.path.abspath(out)
bpy.ops.render.render(write_still=True)
print("wrote", out)
os._exit(0)
