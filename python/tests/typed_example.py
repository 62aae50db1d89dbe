"""A small program using the public API, type-checked by ``mypy --strict``
(test_typing.py) against the package's annotations and stubs. Not a test
module itself (pytest collects only test_*.py); it also runs as a script."""

from __future__ import annotations

from typing import Any, Tuple

import numpy as np
from numpy.typing import NDArray

import texspace


def relight(positions: NDArray[np.float64], uvs: NDArray[np.float64], faces: NDArray[np.int64]) -> Tuple[NDArray[np.floating[Any]], int]:
    frames, status = texspace.frames(positions, uvs, faces, rule="geometric", depth=2.0, return_status=True)
    ok: int = int(np.count_nonzero(status == texspace.STATUS_OK))
    lights = texspace.lights(frames, np.array([[0.0, 0.0, 1.0]]))
    fused = texspace.mesh_lights(positions, uvs, faces, points=[[0.0, 0.0, 5.0]], mode="vector", threads=1)
    assert fused.shape == lights.shape
    return lights, ok


def describe(positions: NDArray[np.float32], uvs: NDArray[np.float32]) -> float:
    analysis: texspace.Analysis = texspace.analyze(positions, uvs)
    scales: texspace.NormalScales = analysis.normal_scales
    a: NDArray[np.floating[Any]] = texspace.point_matrices(positions, uvs, rule=0.5)
    it: NDArray[np.floating[Any]] = texspace.inverse_transpose_point_matrices(positions, uvs)
    m: NDArray[np.floating[Any]] = texspace.frames(positions, uvs, out=np.empty((len(analysis), 3, 3), np.float32))
    assert a.shape == it.shape and m.shape[0] == len(analysis)
    rules: Tuple[str, ...] = texspace.RULES
    return float(scales[rules[0]].sum() + analysis.anisotropy.max())


def per_vertex(positions: NDArray[np.float64], uvs: NDArray[np.float64], faces: NDArray[np.int64]) -> int:
    v: texspace.VertexFrames = texspace.vertex_frames(positions, uvs, faces, normals=None, rule="upper", threads=1)
    normals = np.tile([0.0, 0.0, 1.0], (len(positions), 1))
    t: texspace.MikkTSpaceTangents = texspace.mikktspace_tangents(positions, normals, uvs, faces)
    split: NDArray[np.bool_] = (v.status & texspace.VERTEX_SPLIT) != 0
    assert v.frames[v.indices].shape == (len(faces), 3, 3, 3) and t.tangents[t.indices].shape == (len(faces), 3, 4)
    return int(np.count_nonzero(split)) + len(v) + len(t) + int(v.signs.sum()) + int(v.remap.max())


if __name__ == "__main__":
    p = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0]], dtype=np.float64)
    c = np.array([[0, 0], [1, 0], [0, 1]], dtype=np.float64)
    print(relight(p, c, np.array([[0, 1, 2]], dtype=np.int64)))
    print(describe(p.astype(np.float32), c.astype(np.float32)))
    print(per_vertex(p, c, np.array([[0, 1, 2]], dtype=np.int64)))
