"""texspace.vertex_frames against an independent NumPy computation of the
pooling rule (issue 11 item 3), and texspace.mikktspace_tangents against
the reference MikkTSpace (the npm ``mikktspace`` package, when node and npm
are available) and against the Khronos NormalTangentMirrorTest.glb's own
TANGENT (when ../shared/data is present)."""

from __future__ import annotations

import json
import shutil
import subprocess
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple

import numpy as np
import pytest
import texspace

from _glb import read_glb, shared_meshes

# ------------------------------------------------------------ reference


def reference_vertex_frames(p: np.ndarray, c: np.ndarray, ix: np.ndarray, normals: Optional[np.ndarray] = None) -> np.ndarray:
    """The frame at every corner ``(T, 3, 3, 3)``: the per-triangle ``M``
    (texspace.frames, itself checked against the paper's 4×4 form) averaged
    over the corner's fan, each triangle weighted by its corner angle.
    Corners pool when their vertices have bit-equal position, uv (and
    normal) and their triangles are joined by a chain of triangles sharing
    an edge through the vertex, of one sign of Δ, with unit normals at most
    90° apart. Written from the rule, in plain loops."""
    m = texspace.frames(p, c, ix)
    t = len(ix)
    key: Dict[Tuple[bytes, ...], int] = {}
    vkey = []
    for v in range(len(p)):
        k = (p[v].tobytes(), c[v].tobytes()) + ((normals[v].tobytes(),) if normals is not None else ())
        vkey.append(key.setdefault(k, len(key)))
    sign = []
    unit_n = []
    for tri in range(t):
        a, b, cc = c[ix[tri]]
        d0, d1 = b - a, cc - b
        sign.append(d0[0] * d1[1] - d1[0] * d0[1] < 0)
        unit_n.append(m[tri, 2] / np.linalg.norm(m[tri, 2]))
    parent = list(range(3 * t))

    def find(x: int) -> int:
        while parent[x] != x:
            x = parent[x]
        return x

    for ta in range(t):
        for tb in range(ta + 1, t):
            if sign[ta] != sign[tb] or unit_n[ta] @ unit_n[tb] < -1e-4:
                continue
            ka = [vkey[v] for v in ix[ta]]
            kb = [vkey[v] for v in ix[tb]]
            shared = set(ka) & set(kb)
            if len(shared) < 2:
                continue  # no common edge
            for k in shared:
                parent[find(3 * ta + ka.index(k))] = find(3 * tb + kb.index(k))
    acc: Dict[int, List[Any]] = {}
    for tri in range(t):
        q = p[ix[tri]]
        for k in range(3):
            e1, e2 = q[(k + 1) % 3] - q[k], q[(k + 2) % 3] - q[k]
            w = np.arctan2(np.linalg.norm(np.cross(e1, e2)), e1 @ e2)
            a = acc.setdefault(find(3 * tri + k), [0.0, np.zeros(3), np.zeros(3), np.zeros(3), 0.0])
            a[0] += w
            a[1] += w * m[tri, 0]
            a[2] += w * m[tri, 1]
            a[3] += w * unit_n[tri]
            a[4] += w * np.linalg.norm(m[tri, 2])
    out = np.zeros((t, 3, 3, 3))
    for tri in range(t):
        for k in range(3):
            w, s, tt, n, ba = acc[find(3 * tri + k)]
            out[tri, k] = [s / w, tt / w, n / np.linalg.norm(n) * (ba / w)]
    return out


def check_against_reference(p: Any, c: Any, ix: Any, normals: Any = None) -> texspace.VertexFrames:
    p, c, ix = np.asarray(p, float), np.asarray(c, float), np.asarray(ix)
    n = None if normals is None else np.asarray(normals, float)
    v = texspace.vertex_frames(p, c, ix, normals=n)
    want = reference_vertex_frames(p, c, ix, n)
    got = v.frames[v.indices]
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(v.remap[v.indices], ix)  # each corner copies its own vertex
    m = texspace.frames(p, c, ix)
    det_sign = np.sign(np.linalg.det(m))
    np.testing.assert_array_equal(v.signs[v.indices], np.repeat(det_sign[:, None], 3, 1))
    # One output vertex per (input vertex, fan): corners with equal frames
    # of one input vertex share it, others do not.
    for a in range(len(v)):
        for b in range(a + 1, len(v)):
            if v.remap[a] == v.remap[b]:
                assert not np.array_equal(v.frames[a], v.frames[b]) or v.signs[a] != v.signs[b]
    return v


# ------------------------------------------------------------ meshes


def grid(n: int = 4, mirror_at: float = 0.5) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    xs, ys = np.meshgrid(np.linspace(0, 1, n + 1), np.linspace(0, 1, n + 1))
    p = np.stack([xs.ravel(), ys.ravel(), 0.3 * np.sin(3 * xs.ravel()) * ys.ravel()], 1)
    u = np.where(xs.ravel() < mirror_at, xs.ravel(), 2 * mirror_at - xs.ravel())  # mirrored half
    c = np.stack([2 * u, ys.ravel() ** 2 + 0.1 * xs.ravel()], 1)
    ix = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            ix += [[a, a + 1, a + n + 2], [a, a + n + 2, a + n + 1]]
    return p, c, np.array(ix)


def test_grid_with_a_mirrored_half() -> None:
    v = check_against_reference(*grid())
    assert (v.status & texspace.VERTEX_SPLIT).any(), "the mirror line splits vertices"
    assert set(v.signs.tolist()) == {-1, 1}


def test_bow_tie_is_two_fans() -> None:
    p = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [-1, 0, 0], [-1, -1, 0]]
    c = [[0, 0], [1, 0], [1, 1], [1, 0], [1, 1]]
    v = check_against_reference(p, c, [[0, 1, 2], [0, 3, 4]])
    assert v.remap.tolist().count(0) == 2


def test_twins_in_distant_triangles_are_not_pooled() -> None:
    p = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 0, 0], [-1, 0, 0], [-1, -0.2, 0]]
    c = [[0, 0], [1, 0], [1, 1], [0, 0], [1, 0], [1, 0.2]]
    v = check_against_reference(p, c, [[0, 1, 2], [3, 4, 5]])
    m = texspace.frames(np.array(p, float), np.array(c, float), [[0, 1, 2], [3, 4, 5]])
    np.testing.assert_allclose(v.frames[v.indices[1, 0]], m[1])


@pytest.mark.parametrize("degrees", [30, 120])
def test_fold(degrees: float) -> None:
    a = np.radians(degrees)
    p = [[0, 0, 0], [0, 1, 0], [1, 0, 0], [np.cos(a), 0, np.sin(a)]]
    c = [[0, 0], [0, 1], [1, 0], [-1, 0]]
    v = check_against_reference(p, c, [[0, 2, 1], [0, 1, 3]])
    assert len(v) == (6 if degrees == 30 else 4)  # a 150° fold between the normals is a hard edge


def test_normal_split() -> None:
    p = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [-1, 0.5, 0.2], [0, 0, 0], [0, 1, 0]]
    c = [[0, 0], [1, 0], [0, 1], [-1, 0.6], [0, 0], [0, 1]]
    ix = [[0, 1, 2], [4, 5, 3]]
    welded = check_against_reference(p, c, ix)
    assert np.array_equal(welded.frames[welded.indices[0, 0]], welded.frames[welded.indices[1, 0]])
    normals = [[0, 0, 1]] * 4 + [[0.3, 0, 0.95]] * 2
    split = check_against_reference(p, c, ix, normals)
    assert not np.array_equal(split.frames[split.indices[0, 0]], split.frames[split.indices[1, 0]])


def test_random_meshes() -> None:
    rng = np.random.default_rng(7)
    for _ in range(5):
        p, c, ix = grid(5, mirror_at=rng.uniform(0.2, 0.8))
        p = p + rng.normal(scale=0.02, size=p.shape)
        c = c + rng.normal(scale=0.01, size=c.shape)
        check_against_reference(p, c, ix)


def test_float32_and_errors() -> None:
    p, c, ix = grid(3)
    v32 = texspace.vertex_frames(p.astype(np.float32), c, ix)
    v64 = texspace.vertex_frames(p, c, ix)
    assert v32.frames.dtype == np.float32
    np.testing.assert_array_equal(v32.remap, v64.remap)
    np.testing.assert_allclose(v32.frames, v64.frames, rtol=1e-4, atol=1e-5)
    assert v64.indices.dtype == np.uint32 and v64.signs.dtype == np.int8 and v64.status.dtype == np.uint8
    with pytest.raises(ValueError, match='mode must be "direction" for per-vertex frames'):
        texspace.vertex_frames(p, c, ix, mode="vector")
    with pytest.raises(ValueError, match=r"normals must have shape \(V, 3\) = \(16, 3\)"):
        texspace.vertex_frames(p, c, ix, normals=np.zeros((3, 3)))
    bad = np.zeros_like(p)
    bad[2, 1] = np.nan
    with pytest.raises(ValueError, match="normals row 2 is not finite"):
        texspace.vertex_frames(p, c, ix, normals=bad)
    with pytest.raises(ValueError, match=r"indices\[0, 1\] = 99 is out of range"):
        texspace.vertex_frames(p, c, [[0, 99, 1]])


# ------------------------------------------------------------ MikkTSpace


def per_corner(t: texspace.MikkTSpaceTangents) -> np.ndarray:
    return t.tangents[t.indices].reshape(-1, 4)


def agreement(got: np.ndarray, want: np.ndarray, what: str) -> None:
    """The issue's bounds: 99th percentile angle ≤ 0.1°, w equal on ≥ 99.9 %."""
    cos = np.einsum("ij,ij->i", got[:, :3], want[:, :3]) / (
        np.linalg.norm(got[:, :3], axis=1) * np.linalg.norm(want[:, :3], axis=1)
    )
    angle = np.degrees(np.arccos(np.clip(cos, -1, 1)))
    w_equal = float(np.mean(got[:, 3] == want[:, 3]))
    p99 = float(np.percentile(angle, 99))
    print(f"{what}: {len(got)} corners, angle p99 {p99:.2e}° max {angle.max():.2e}°, w equal {100 * w_equal:.3f} %")
    assert p99 <= 0.1, f"{what}: 99th percentile angle {p99}°"
    assert w_equal >= 0.999, f"{what}: w equal on {100 * w_equal} % of corners"


def khronos(name: str) -> Dict[str, np.ndarray]:
    d = shared_meshes()
    if d is None or not (d / "khronos" / name).is_file():
        pytest.skip(f"../shared/data/meshes/khronos/{name} is absent (set TEXSPACE_SHARED)")
    prims = read_glb(d / "khronos" / name)
    assert len(prims) == 1
    return prims[0]


def test_mikktspace_reproduces_the_files_own_tangents() -> None:
    """NormalTangentMirrorTest.glb carries MikkTSpace tangents (glTF's
    convention); computed again from its positions, normals and uvs."""
    g = khronos("NormalTangentMirrorTest.glb")
    t = texspace.mikktspace_tangents(g["POSITION"], g["NORMAL"], g["TEXCOORD_0"], g["indices"])
    np.testing.assert_array_equal(t.remap[t.indices], g["indices"])
    agreement(per_corner(t), g["TANGENT"][g["indices"]].reshape(-1, 4), "NormalTangentMirrorTest TANGENT")
    assert set(np.unique(t.tangents[:, 3]).tolist()) == {-1.0, 1.0}


def test_mikktspace_reindexing_and_errors() -> None:
    p, c, ix = grid(3)
    n = np.tile([0.0, 0.0, 1.0], (len(p), 1))
    t = texspace.mikktspace_tangents(p, n, c, ix)
    assert t.tangents.dtype == np.float32 and t.tangents.shape == (len(t), 4)
    np.testing.assert_array_equal(t.remap[t.indices], ix)
    np.testing.assert_allclose(np.linalg.norm(t.tangents[:, :3], axis=1), 1, rtol=1e-5)
    # Mirrored corners get the other w; a vertex on the mirror line is split.
    assert set(t.tangents[:, 3].tolist()) == {-1.0, 1.0}
    assert len(t) > len(p)
    soup = texspace.mikktspace_tangents(p[ix.ravel()], n[ix.ravel()], c[ix.ravel()])
    np.testing.assert_array_equal(per_corner(soup), per_corner(t))  # MikkTSpace welds by value itself
    with pytest.raises(ValueError, match=r"normals must have shape \(V, 3\) = \(16, 3\)"):
        texspace.mikktspace_tangents(p, n[:3], c, ix)
    with pytest.raises(ValueError, match=r"indices\[1, 2\] = 16 is out of range"):
        texspace.mikktspace_tangents(p, n, c, [[0, 1, 2], [0, 1, 16]])


NODE_SCRIPT = """
const fs = require('fs');
const { generateTangents } = require('mikktspace');
const [,, pos, nor, uv, out] = process.argv;
const f32 = (p) => { const b = fs.readFileSync(p); return new Float32Array(b.buffer, b.byteOffset, b.length / 4); };
const t = generateTangents(f32(pos), f32(nor), f32(uv));
fs.writeFileSync(out, Buffer.from(t.buffer, t.byteOffset, t.byteLength));
"""


@pytest.fixture(scope="module")
def npm_mikktspace() -> Any:
    """A runner of the npm ``mikktspace`` package (the reference C code in
    wasm), installed under a temporary prefix; skipped without node/npm or
    without the registry."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("node and npm are needed for the reference MikkTSpace (npm package mikktspace)")
    prefix = Path(tempfile.mkdtemp(prefix="texspace-mikk-"))
    try:
        r = subprocess.run([npm, "install", "--silent", "--no-audit", "--no-fund", "--prefix", str(prefix), "mikktspace@1"], capture_output=True, text=True, timeout=180)
    except subprocess.TimeoutExpired:
        shutil.rmtree(prefix, ignore_errors=True)
        pytest.skip("npm install mikktspace timed out (no registry?)")
    if r.returncode != 0:
        shutil.rmtree(prefix, ignore_errors=True)
        pytest.skip(f"npm install mikktspace failed (no registry?): {r.stderr.strip()[:300]}")
    (prefix / "run.js").write_text(NODE_SCRIPT)

    def run(p: np.ndarray, n: np.ndarray, c: np.ndarray) -> np.ndarray:
        files = [prefix / f for f in ("p.bin", "n.bin", "c.bin", "t.bin")]
        for f, a in zip(files, (p, n, c)):
            f.write_bytes(np.ascontiguousarray(a, np.float32).tobytes())
        subprocess.run([node, str(prefix / "run.js"), *map(str, files)], check=True, cwd=prefix, timeout=120)
        return np.frombuffer(files[3].read_bytes(), np.float32).reshape(-1, 4).copy()

    yield run
    shutil.rmtree(prefix, ignore_errors=True)


def meshes_for_reference() -> List[Tuple[str, np.ndarray, np.ndarray, np.ndarray, np.ndarray]]:
    out = []
    p, c, ix = grid(6, 0.4)
    rng = np.random.default_rng(3)
    n = rng.normal(scale=0.2, size=p.shape) + [0, 0, 1]
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    out.append(("grid", p, n, c, ix))
    d = shared_meshes()
    for name in ("NormalTangentMirrorTest.glb", "NormalTangentTest.glb"):
        if d is not None and (d / "khronos" / name).is_file():
            g = read_glb(d / "khronos" / name)[0]
            out.append((name, g["POSITION"], g["NORMAL"], g["TEXCOORD_0"], g["indices"]))
        else:
            print(f"SKIP {name}: ../shared/data is absent")
    return out


def test_mikktspace_equals_the_reference_implementation(npm_mikktspace: Any) -> None:
    for name, p, n, c, ix in meshes_for_reference():
        corners = np.asarray(ix).ravel()
        want = npm_mikktspace(p[corners], n[corners], c[corners])
        want[:, 3] *= -1  # glTF's convention, as three.js applies it to this package's output
        got = per_corner(texspace.mikktspace_tangents(p, n, c, ix))
        agreement(got, want, f"{name} vs npm mikktspace")
        print(f"{name}: bit-identical on {100 * np.mean(np.all(got == want, axis=1)):.2f} % of corners")
