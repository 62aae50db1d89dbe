"""Renders the relight material on Blender's default plane in Eevee (Blender
4.5's BLENDER_EEVEE_NEXT), in a process of its own: Eevee needs an OpenGL
context, which a machine without a display or GPU may not give, and a
failure there must not take the test process with it.

    python eevee_render.py TEXTURE OUT_DIR SIZE lx,ly,lz [lx,ly,lz ...]

writes OUT_DIR/eevee-K.exr per light and prints EEVEE_OK.
"""

import os
import pathlib
import sys

import bpy

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))
import texspace_blender  # noqa: E402
from _scenes import plane  # noqa: E402

texture, out, size = sys.argv[1], pathlib.Path(sys.argv[2]), int(sys.argv[3])
lights = [tuple(float(c) for c in a.split(",")) for a in sys.argv[4:]]
texspace_blender.register()
bpy.ops.wm.read_factory_settings(use_empty=True)
o = plane()
assert bpy.ops.texspace.relight_material(filepath=texture) == {"FINISHED"}
group = next(n for n in o.data.materials[0].node_tree.nodes if n.type == "GROUP")
bpy.ops.object.camera_add(location=(0, 0, 10), rotation=(0, 0, 0))
s = bpy.context.scene
s.camera = bpy.context.active_object
s.camera.data.type = "ORTHO"
s.camera.data.ortho_scale = 2.0
s.render.engine = "BLENDER_EEVEE_NEXT"
s.eevee.taa_render_samples = 1  # one sample at each pixel's centre (software OpenGL is slow)
s.render.filter_size = 0.01
s.render.resolution_x = s.render.resolution_y = size
s.render.resolution_percentage = 100
s.render.image_settings.file_format = "OPEN_EXR"
s.render.image_settings.color_depth = "32"
s.world = bpy.data.worlds.new("w")
s.world.color = (0, 0, 0)
for k, light in enumerate(lights):
    group.inputs["Light Direction"].default_value = light
    s.render.filepath = str(out / f"eevee-{k}.exr")
    bpy.ops.render.render(write_still=True)
print("EEVEE_OK")
sys.stdout.flush()
# Blender's exit under Mesa's software EGL can hang for minutes (seen with
# bpy 4.5.17 and Mesa 22.3): the files are written, leave at once.
os._exit(0)
