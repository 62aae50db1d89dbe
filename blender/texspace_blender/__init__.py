"""texspace for Blender: the texture-space frames of HPL-1999-103 (Wu 1999)
as mesh attributes, UV-layout statistics and a comparison with Blender's
MikkTSpace tangents, computed by the texspace Python package (bundled as a
wheel in the extension zip).

Blender's UVs are V-up (v = 0 at the bottom of the image, as in OBJ); they
are given to texspace as stored, so ∂p/∂t points up the image and a mirror
sign of +1 agrees with MikkTSpace's ``bitangent_sign`` of +1.
"""

from __future__ import annotations

import bpy

from . import operators, panel, relight

_CLASSES = (*operators.CLASSES, *relight.CLASSES, *panel.CLASSES)


def register() -> None:
    for c in _CLASSES:
        bpy.utils.register_class(c)


def unregister() -> None:
    for c in reversed(_CLASSES):
        bpy.utils.unregister_class(c)
