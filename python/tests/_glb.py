"""A minimal reader of binary glTF (.glb) for the tests: the float and
index accessors of each primitive (no sparse accessors, no external
buffers), to compare against a file's own TANGENT. Independent of the
package and of trimesh."""

from __future__ import annotations

import json
import os
import struct
from pathlib import Path
from typing import Any, Dict, List, Optional

import numpy as np

COMPONENTS = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32, 5126: np.float32}
WIDTH = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4}


def shared_meshes() -> Optional[Path]:
    """``../shared/data/meshes`` beside the repository (``$TEXSPACE_SHARED``), or None."""
    root = Path(os.environ.get("TEXSPACE_SHARED", Path(__file__).resolve().parents[2] / ".." / "shared"))
    d = root / "data" / "meshes"
    return d if d.is_dir() else None


def read_glb(path: Path) -> List[Dict[str, np.ndarray]]:
    """Every primitive as a dict of attribute arrays (and ``indices``)."""
    data = path.read_bytes()
    magic, _version, _length = struct.unpack_from("<III", data, 0)
    assert magic == 0x46546C67, f"{path} is not a GLB"
    offset, doc, binary = 12, None, b""
    while offset < len(data):
        n, kind = struct.unpack_from("<II", data, offset)
        chunk = data[offset + 8 : offset + 8 + n]
        if kind == 0x4E4F534A:
            doc = json.loads(chunk)
        elif kind == 0x004E4942:
            binary = chunk
        offset += 8 + n
    assert doc is not None
    gltf: Dict[str, Any] = doc

    def accessor(i: int) -> np.ndarray:
        a = gltf["accessors"][i]
        view = gltf["bufferViews"][a["bufferView"]]
        dtype = np.dtype(COMPONENTS[a["componentType"]])
        width = WIDTH[a["type"]]
        start = view.get("byteOffset", 0) + a.get("byteOffset", 0)
        stride = view.get("byteStride", dtype.itemsize * width)
        rows = [np.frombuffer(binary, dtype, width, start + k * stride) for k in range(a["count"])]
        out = np.array(rows, dtype).reshape(a["count"], width)
        return out if width > 1 else out.ravel()

    prims = []
    for mesh in gltf["meshes"]:
        for prim in mesh["primitives"]:
            d = {name: accessor(i) for name, i in prim["attributes"].items()}
            if "indices" in prim:
                d["indices"] = accessor(prim["indices"]).astype(np.int64).reshape(-1, 3)
            prims.append(d)
    return prims
