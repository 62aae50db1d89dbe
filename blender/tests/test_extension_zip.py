"""The extension zip that build_extension.sh makes installs in Blender
(Preferences → Get Extensions → Install from Disk, here through the same
operator), extracts its bundled texspace wheel and registers the operators."""

from __future__ import annotations

import os
import pathlib
import subprocess
import sys

import pytest

SCRIPT = r"""
import os, sys
import bpy
zipf = sys.argv[-1]
assert bpy.ops.extensions.package_install_files(filepath=zipf, repo="user_default", enable_on_install=True) == {"FINISHED"}
import addon_utils
assert "bl_ext.user_default.texspace" in {m.__name__ for m in addon_utils.modules()}
site = os.path.join(os.environ["BLENDER_USER_RESOURCES"], "extensions", ".local", "lib",
                    f"python{sys.version_info[0]}.{sys.version_info[1]}", "site-packages")
# The bundled wheel, not the test venv's copy, answers `import texspace`.
sys.path.insert(0, site)
for k in [k for k in sys.modules if k == "texspace" or k.startswith("texspace.")]:
    del sys.modules[k]
import texspace
assert texspace.__file__.startswith(site), texspace.__file__
bpy.ops.mesh.primitive_plane_add(size=2.0)
assert bpy.ops.texspace.compute_frames() == {"FINISHED"}
assert bpy.ops.texspace.analyze() == {"FINISHED"}
print("EXTENSION OK", bpy.context.active_object["texspace_stats"]["triangles"])
sys.stdout.flush()
os._exit(0)
"""


def test_extension_zip_installs_and_runs(tmp_path):
    z = os.environ.get("TEXSPACE_BLENDER_ZIP")
    if not z or not pathlib.Path(z).exists():
        pytest.skip("TEXSPACE_BLENDER_ZIP is not set to a built zip (tests.d/blender.sh builds one)")
    env = dict(os.environ, BLENDER_USER_RESOURCES=str(tmp_path / "user"))
    script = tmp_path / "install.py"
    script.write_text(SCRIPT)
    r = subprocess.run([sys.executable, str(script), z], env=env, capture_output=True, text=True, timeout=120)
    assert "EXTENSION OK 2" in r.stdout, r.stdout[-3000:] + r.stderr[-3000:]
