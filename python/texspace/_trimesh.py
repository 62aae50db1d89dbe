"""trimesh input (re-exported by ``__init__``): the arrays of a
``trimesh.Trimesh`` or of every geometry of a ``trimesh.Scene``. trimesh is
imported only when these are called.
"""

from __future__ import annotations

from typing import Any, List, Tuple

import numpy as np
from numpy.typing import NDArray

from ._api import frames

__all__ = ["from_trimesh", "trimesh_arrays"]


def _import_trimesh() -> Any:
    try:
        import trimesh
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("texspace.from_trimesh needs trimesh (pip install trimesh)") from e
    return trimesh


def _one(mesh: Any, what: str) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]:
    uv = getattr(mesh.visual, "uv", None)
    if uv is None:
        raise ValueError(
            f"{what} has no texture coordinates (its visual is {type(mesh.visual).__name__} "
            "without uv): load a textured file, or set mesh.visual = trimesh.visual.TextureVisuals(uv=...)"
        )
    vertices = np.asarray(mesh.vertices, dtype=np.float64)
    uvs = np.asarray(uv, dtype=np.float64)
    if uvs.shape != (vertices.shape[0], 2):
        raise ValueError(f"{what}: visual.uv must have shape (V, 2) = ({vertices.shape[0]}, 2), got {uvs.shape}")
    return vertices, uvs, np.asarray(mesh.faces, dtype=np.int64).reshape(-1, 3)


def trimesh_arrays(mesh: Any, *, world: bool = False) -> Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[Any]]:
    """``(positions, uvs, indices)`` of a ``trimesh.Trimesh`` or ``trimesh.Scene`` with texture coordinates.

    A ``Trimesh`` gives ``mesh.vertices`` ``(V, 3)``, ``mesh.visual.uv``
    ``(V, 2)`` and ``mesh.faces`` ``(T, 3)``, as plain arrays for the other
    functions, e.g.
    ``texspace.mesh_lights(*texspace.trimesh_arrays(mesh), directions=d)``.

    A ``Scene`` with several geometries gives them all, concatenated (each
    geometry's indices offset by the vertices before it). By default
    (``world=False``, like the command line) each geometry appears once, in
    its own local space, in ``scene.geometry`` order. With ``world=True``
    each instance of a geometry in the scene graph appears (in
    ``scene.graph.nodes_geometry`` order) with its node's world transform
    applied to the positions, and its triangles' winding reversed where the
    transform mirrors (negative determinant), so the normals keep pointing
    out.

    Raises
    ------
    ImportError
        trimesh is not installed.
    TypeError
        ``mesh`` is neither a ``trimesh.Trimesh`` nor a ``trimesh.Scene``,
        or a scene geometry is not a ``Trimesh`` (a path or a point cloud).
    ValueError
        A mesh has no texture coordinates, or not one per vertex (the
        message names the scene geometry); a scene has no geometry.
    """
    trimesh = _import_trimesh()
    if isinstance(mesh, trimesh.Trimesh):
        return _one(mesh, "mesh")
    if not isinstance(mesh, trimesh.Scene):
        raise TypeError(f"mesh must be a trimesh.Trimesh or trimesh.Scene, got {type(mesh).__name__}")
    parts: List[Tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.int64]]] = []
    if world:
        items = []
        for node in mesh.graph.nodes_geometry:
            transform, name = mesh.graph[node]
            items.append((name, np.asarray(transform, dtype=np.float64), f"scene geometry {name!r} (node {node!r})"))
    else:
        items = [(name, None, f"scene geometry {name!r}") for name in mesh.geometry]
    if not items:
        raise ValueError("the scene has no geometry")
    for name, transform, what in items:
        g = mesh.geometry[name]
        if not isinstance(g, trimesh.Trimesh):
            raise TypeError(f"{what} is a {type(g).__name__}, not a trimesh.Trimesh with texture coordinates")
        v, c, f = _one(g, what)
        if transform is not None:
            v = v @ transform[:3, :3].T + transform[:3, 3]
            if np.linalg.det(transform[:3, :3]) < 0:
                f = f[:, ::-1]
        parts.append((v, c, f))
    offsets = np.cumsum([0] + [p[0].shape[0] for p in parts[:-1]])
    vertices = np.concatenate([p[0] for p in parts])
    uvs = np.concatenate([p[1] for p in parts])
    faces = np.concatenate([p[2] + o for p, o in zip(parts, offsets)])
    return vertices, uvs, faces


def from_trimesh(mesh: Any, *, world: bool = False, **kw: Any) -> Any:
    """:func:`frames` of a ``trimesh.Trimesh`` or ``Scene``: ``frames(*trimesh_arrays(mesh, world=world), **kw)``.

    Keyword arguments go to :func:`frames` (``rule``, ``depth``, ``mode``,
    ``out``, ``threads``, ``return_status``). For a scene the triangles are
    those of every geometry, in the order :func:`trimesh_arrays` gives.
    Errors as :func:`trimesh_arrays`.

    Returns
    -------
    (T, 3, 3) float64
        (and the ``(T,) uint8`` status with ``return_status=True``).

    Examples
    --------
    >>> import trimesh, texspace
    >>> mesh = trimesh.Trimesh([[0, 0, 0], [2, 0, 0], [0, 1, 0]], [[0, 1, 2]],
    ...                        visual=trimesh.visual.TextureVisuals(uv=[[0, 0], [1, 0], [0, 1]]), process=False)
    >>> texspace.from_trimesh(mesh, rule="lower")[0] + 0.0
    array([[2., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    """
    return frames(*trimesh_arrays(mesh, world=world), **kw)
