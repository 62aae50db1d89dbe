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


def test_scene_with_several_geometries() -> None:
    """A trimesh.Scene: every geometry, concatenated; local by default, node
    transforms with world=True (winding reversed under a mirroring one)."""
    a = textured()
    b = trimesh.Trimesh(P * 3 + 1, F[::-1], visual=trimesh.visual.TextureVisuals(uv=C[::-1].copy()), process=False)
    scene = trimesh.Scene()
    shift = np.eye(4)
    shift[:3, 3] = [5, 0, 0]
    mirror = np.diag([-1.0, 1.0, 1.0, 1.0])
    scene.add_geometry(a, geom_name="a", node_name="na", transform=shift)
    scene.add_geometry(b, geom_name="b", node_name="nb", transform=mirror)
    p, c, f = texspace.trimesh_arrays(scene)
    np.testing.assert_array_equal(p, np.concatenate([P, P * 3 + 1]))
    np.testing.assert_array_equal(c, np.concatenate([C, C[::-1]]))
    np.testing.assert_array_equal(f, np.concatenate([F, F[::-1] + 4]))
    m = texspace.from_trimesh(scene)
    np.testing.assert_array_equal(m[:2], texspace.frames(P, C, F))
    np.testing.assert_array_equal(m[2:], texspace.frames(P * 3 + 1, C[::-1], F[::-1]))
    # World space: positions moved by each node; the mirrored instance keeps
    # its normals pointing out (winding reversed), so its frames' third rows
    # are the mirror images of the local ones.
    pw, cw, fw = texspace.trimesh_arrays(scene, world=True)
    np.testing.assert_allclose(pw[:4], P + [5, 0, 0])
    np.testing.assert_allclose(pw[4:], (P * 3 + 1) * [-1, 1, 1])
    np.testing.assert_array_equal(fw[2:], F[::-1][:, ::-1] + 4)
    mw = texspace.from_trimesh(scene, world=True)
    np.testing.assert_allclose(mw[:2], m[:2], atol=1e-12)
    local_n = m[2:, 2] / np.linalg.norm(m[2:, 2], axis=1, keepdims=True)
    world_n = mw[2:, 2] / np.linalg.norm(mw[2:, 2], axis=1, keepdims=True)
    np.testing.assert_allclose(world_n, local_n * [-1, 1, 1], atol=1e-12)
    # A geometry without texture coordinates is named.
    scene.add_geometry(trimesh.Trimesh(P, F, process=False), geom_name="plain")
    with pytest.raises(ValueError, match="scene geometry 'plain' has no texture coordinates"):
        texspace.from_trimesh(scene)
