"""The sidebar screenshot for the README (docs/blender-sidebar.png): Blender's
UI under Xvfb, spot (../shared/data) with compute_frames, analyze and
compare_tangents run, the View3D sidebar's "texspace" tab open.

Headless bpy has no UI, so this runs a Blender with one: Debian 12's
`blender` package (3.4, older than the extension's 4.2 minimum, so the mesh
is read with 3.4's API by the shim below; the computation is the
extension's and the package's, and gives the same numbers as in Blender
4.5). The tab is clicked by a simulated event.

    apt-get install blender xvfb xauth
    pip install --target SITE --no-deps target/blender-wheel/texspace-*.whl "numpy<2.3"
    TEXSPACE_SITE=SITE xvfb-run -a -s "-screen 0 1600x900x24" blender --factory-startup \
        --enable-event-simulate --python blender/tools/screenshot_sidebar.py -- docs/blender-sidebar.png
"""
import sys, os
ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.environ.get("TEXSPACE_SITE", ""))  # the texspace wheel and numpy for Blender's Python
sys.path.insert(0, os.path.join(ROOT, "blender"))
import bpy
import math
import traceback
bpy.context.preferences.view.show_splash = False
try:
    import texspace_blender
    texspace_blender.register()
except Exception:
    traceback.print_exc(); sys.stdout.flush(); os._exit(3)
out = sys.argv[-1]
SPOT = os.path.join(os.path.dirname(ROOT), "shared", "data", "meshes", "spot", "spot_triangulated.obj")
# Blender 3.4 (older than the extension's 4.2 minimum) lacks MeshUVLoopLayer.uv
# and Mesh.corner_normals: read the mesh with 3.4's API for this picture.
from texspace_blender import mesh_data
import numpy as np
def read34(mesh, uv_map=""):
    layer = mesh_data.uv_layer(mesh, uv_map)
    mesh.calc_loop_triangles()
    mesh.calc_normals_split()
    nv, nl, nt = len(mesh.vertices), len(mesh.loops), len(mesh.loop_triangles)
    co = np.empty(nv * 3, np.float32); mesh.vertices.foreach_get("co", co)
    cv = np.empty(nl, np.int32); mesh.loops.foreach_get("vertex_index", cv)
    uv = np.empty(nl * 2, np.float32); layer.data.foreach_get("uv", uv)
    nr = np.empty(nl * 3, np.float32); mesh.loops.foreach_get("normal", nr)
    tr = np.empty(nt * 3, np.int32); mesh.loop_triangles.foreach_get("loops", tr)
    tf = np.empty(nt, np.int32); mesh.loop_triangles.foreach_get("polygon_index", tf)
    return mesh_data.CornerMesh(positions=co.reshape(nv, 3)[cv], uvs=uv.reshape(nl, 2), normals=nr.reshape(nl, 3),
        triangles=tr.reshape(nt, 3).astype(np.uint32), triangle_faces=tf, corner_vertices=cv, faces=len(mesh.polygons), uv_map=layer.name)
mesh_data.read = read34
# A scene: spot with its frames, stats and tangent comparison, in Solid view coloured by the attribute.
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o, do_unlink=True)
bpy.ops.import_scene.obj(filepath=SPOT) if hasattr(bpy.ops.import_scene, "obj") else bpy.ops.wm.obj_import(filepath=SPOT)
obj = bpy.context.selected_objects[0]
bpy.context.view_layer.objects.active = obj
bpy.ops.object.shade_smooth()
try:
    print("compute", bpy.ops.texspace.compute_frames())
    print("analyze", bpy.ops.texspace.analyze())
except Exception:
    traceback.print_exc(); sys.stdout.flush(); os._exit(4)
try:
    print("compare", bpy.ops.texspace.compare_tangents())
except Exception:
    traceback.print_exc()

def setup():
  try:
    _setup()
  except Exception:
    traceback.print_exc(); sys.stdout.flush(); os._exit(5)

def _setup():
    for win in bpy.context.window_manager.windows:
        for area in win.screen.areas:
            if area.type == "VIEW_3D":
                sp = area.spaces[0]
                sp.show_region_ui = True
                sp.shading.type = "SOLID"
                sp.shading.color_type = "MATERIAL"
                for r in area.regions:
                    if r.type == "UI" and hasattr(r, "active_panel_category"):
                        r.active_panel_category = "texspace"
                from mathutils import Euler
                r3d = sp.region_3d
                r3d.view_rotation = Euler((math.radians(80), 0, math.radians(-35))).to_quaternion()
                r3d.view_location = (0, 0, 0.1)
                r3d.view_distance = 3.2
                global TAB
                ui = [r for r in area.regions if r.type == "UI"][0]
                # the sidebar's tabs run down its right edge; texspace's is the 4th
                TAB = (ui.x + ui.width - 12, ui.y + ui.height - 171)
    return None

def click():
    win = bpy.context.window_manager.windows[0]
    x, y = TAB
    win.event_simulate(type="MOUSEMOVE", value="NOTHING", x=x, y=y)
    win.event_simulate(type="LEFTMOUSE", value="PRESS", x=x, y=y)
    win.event_simulate(type="LEFTMOUSE", value="RELEASE", x=x, y=y)
    win.event_simulate(type="MOUSEMOVE", value="NOTHING", x=600, y=400)
    return None

def shoot():
    win = bpy.context.window_manager.windows[0]
    with bpy.context.temp_override(window=win):
        bpy.ops.screen.screenshot(filepath=out)
    print("SHOT", out)
    os._exit(0)

bpy.app.timers.register(setup, first_interval=1.0)
bpy.app.timers.register(click, first_interval=3.0)
bpy.app.timers.register(shoot, first_interval=7.0)
