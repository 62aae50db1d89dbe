"""Headless Blender (the ``bpy`` module from PyPI) with the extension registered.

Run by tests.d/blender.sh in a venv holding bpy and the texspace package.
"""

from __future__ import annotations

import os
import pathlib
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "data"
sys.path.insert(0, str(ROOT / "blender"))

bpy = pytest.importorskip("bpy", reason="bpy (Blender as a Python module) is not installed")

import texspace_blender  # noqa: E402


@pytest.fixture(scope="session", autouse=True)
def registered():
    texspace_blender.register()
    yield
    texspace_blender.unregister()


@pytest.fixture(autouse=True)
def empty_scene():
    """Every test starts from a scene without objects or meshes."""
    bpy.ops.object.select_all(action="SELECT") if bpy.context.view_layer.objects else None
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o, do_unlink=True)
    for m in list(bpy.data.meshes):
        bpy.data.meshes.remove(m)
    yield


def shared(rel: str) -> pathlib.Path:
    p = SHARED / rel
    if not p.exists():
        pytest.skip(f"{p} is absent (../shared/data is not checked out beside the repository)")
    return p


def cli() -> pathlib.Path:
    p = pathlib.Path(os.environ.get("TEXSPACE_CLI", ROOT / "target" / "debug" / "texspace"))
    if not p.exists():
        pytest.skip(f"the texspace CLI {p} is not built (cargo build -p texspace-cli)")
    return p
