"""texspace.from_trimesh / trimesh_arrays (skipped without trimesh)."""

from __future__ import annotations

import numpy as np
import pytest
import texspace

trimesh = pytest.importorskip("trimesh", reason="trimesh is not installed")

P = np.array([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
C = np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, 1.0]])
F = np.array([[0, 1, 2], [0, 1, 3]])


def textured() -> "trimesh.Trimesh":
    return trimesh.Trimesh(P, F, visual=trimesh.visual.TextureVisuals(uv=C), process=False)


def test_from_trimesh_equals_arrays() -> None:
    mesh = textured()
    np.testing.assert_array_equal(texspace.from_trimesh(mesh), texspace.frames(P, C, F))
    m, status = texspace.from_trimesh(mesh, rule="upper", mode="vector", return_status=True)
    np.testing.assert_array_equal(m, texspace.frames(P, C, F, rule="upper", mode="vector"))
    assert status.tolist() == [0, 0]
    p, c, f = texspace.trimesh_arrays(mesh)
    d = texspace.mesh_lights(p, c, f, directions=[[0, 0, 1]])
    assert d.shape == (2, 1, 3)


def test_from_trimesh_through_obj_file(tmp_path: "pytest.TempPathFactory") -> None:
    pytest.importorskip("PIL", reason="trimesh loads textured OBJ files with Pillow")
    path = tmp_path / "tri.obj"  # type: ignore[operator]
    path.write_text("v 0 0 0\nv 2 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    mesh = trimesh.load(str(path), force="mesh", process=False)
    m = texspace.from_trimesh(mesh, rule="upper")
    np.testing.assert_allclose(m[0], np.diag([2.0, 1.0, 2.0]), atol=1e-12)


def test_mesh_without_uvs() -> None:
    mesh = trimesh.Trimesh(P, F, process=False)
    with pytest.raises(ValueError, match="mesh has no texture coordinates"):
        texspace.from_trimesh(mesh)
    mesh = trimesh.Trimesh(P, F, visual=trimesh.visual.TextureVisuals(uv=None), process=False)
    with pytest.raises(ValueError, match="mesh has no texture coordinates"):
        texspace.from_trimesh(mesh)


def test_not_a_trimesh() -> None:
    with pytest.raises(ValueError, match="the scene has no geometry"):
        texspace.from_trimesh(trimesh.Scene())
    with pytest.raises(TypeError, match="mesh must be a trimesh.Trimesh or trimesh.Scene, got dict"):
        texspace.from_trimesh({"vertices": P})
