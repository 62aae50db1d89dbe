"""Render a relit scan-like mesh for the README: spot (../shared/data,
Keenan Crane, public domain) with a relightable texture through
relight_material, in Cycles (CPU), under two values of "Light Direction",
side by side. The texture: the HP tablet PTM (../shared/data/ptm,
tablet1.ptm) by default, or TEXTURE (a .ptm, .rti or relight layout).

    target/blender-venv/bin/python blender/tools/render_relight.py [TEXTURE] OUT.png
"""

import math
import os
import pathlib
import sys

import bpy
import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "blender"))
import texspace_blender  # noqa: E402

DATA = ROOT.parent / "shared" / "data"
out = sys.argv[-1]
texture = sys.argv[-2] if len(sys.argv) > 2 else str(DATA / "ptm" / "hp-tablet" / "tablet1.ptm")
texspace_blender.register()
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.wm.obj_import(filepath=str(DATA / "meshes" / "spot" / "spot_triangulated.obj"))
obj = bpy.context.selected_objects[0]
obj.rotation_euler = (math.radians(90), 0, math.radians(-120))
bpy.context.view_layer.objects.active = obj
bpy.ops.object.shade_smooth()
bpy.ops.texspace.compute_frames()
bpy.ops.texspace.relight_material(filepath=texture)
group = next(n for n in obj.data.materials[0].node_tree.nodes if n.type == "GROUP")

bpy.ops.object.camera_add(location=(0, -3.6, 0.5), rotation=(math.radians(85), 0, 0))
s = bpy.context.scene
s.camera = bpy.context.active_object
s.render.engine = "CYCLES"
s.cycles.device = "CPU"
s.cycles.samples = 16
s.render.resolution_x, s.render.resolution_y = 400, 300
s.render.film_transparent = False
s.view_settings.view_transform = "Standard"
s.world = bpy.data.worlds.new("w")
s.world.color = (0.02, 0.02, 0.02)
halves = []
for k, light in enumerate([(-1.0, -0.6, 0.5), (1.0, -0.6, 0.5)]):
    group.inputs["Light Direction"].default_value = light
    s.render.filepath = f"/tmp/relight-{os.getpid()}-{k}.png"
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(s.render.filepath)
    px = np.empty(400 * 300 * 4, np.float32)
    img.pixels.foreach_get(px)
    halves.append(px.reshape(300, 400, 4))
both = np.concatenate(halves, axis=1)
img = bpy.data.images.new("both", 800, 300, alpha=True)
img.pixels.foreach_set(both.ravel())
img.filepath_raw = os.path.abspath(out)
img.file_format = "PNG"
img.save()
print("wrote", out)
os._exit(0)
