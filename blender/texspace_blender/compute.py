"""What the operators compute, from :mod:`.mesh_data` arrays, with the
texspace Python package only (no second implementation here). No ``bpy``:
this module is NumPy in, NumPy out.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Dict, Optional

import numpy as np
import texspace

from .mesh_data import CornerMesh, face_max

#: Percentiles of ``texspace stats`` (nearest rank).
PERCENTILES = (0, 1, 5, 25, 50, 75, 95, 99, 100)

#: Colour of a face whose triangles are degenerate (status not 0).
DEGENERATE_COLOR = (1.0, 0.0, 1.0, 1.0)


@dataclasses.dataclass(frozen=True)
class CornerFrames:
    """Per-corner and per-face results of ``compute_frames``."""

    dpds: np.ndarray  # (L, 3) float32
    dpdt: np.ndarray  # (L, 3) float32
    normal_scale: np.ndarray  # (L,) float32, b/a
    sign: np.ndarray  # (L,) int32, ±1
    face_status: np.ndarray  # (F,) int32, worst status of the face's triangles
    face_anisotropy: np.ndarray  # (F,) float32, largest of its triangles
    corner_color: np.ndarray  # (L, 4) float32


def _f64(m: CornerMesh) -> Any:
    return m.positions.astype(np.float64), m.uvs.astype(np.float64)


def corner_frames(m: CornerMesh, rule: str = "estimate", depth: float = 1.0, mode: str = "direction") -> CornerFrames:
    """texspace's per-vertex frames, scattered back onto Blender's corners."""
    if mode != "direction":
        raise ValueError(
            "mode 'VECTOR' gives the rows of B (gradients ∇s, ∇t), which exist per triangle only; "
            "the per-corner attributes texspace_dpds/texspace_dpdt are rows of M: use mode 'DIRECTION'"
        )
    p, c = _f64(m)
    vf = texspace.vertex_frames(p, c, m.triangles, normals=m.normals, rule=rule, depth=depth, mode="direction")
    corners = m.triangles.ravel()
    out = vf.indices.ravel()
    n_corner = m.positions.shape[0]
    frames = np.zeros((n_corner, 3, 3))
    frames[corners] = vf.frames[out]
    sign = np.ones(n_corner, np.int32)
    sign[corners] = vf.signs[out]
    _, status = texspace.frames(p, c, m.triangles, rule=rule, depth=depth, return_status=True)
    aniso = texspace.analyze(p, c, m.triangles).anisotropy
    face_status = face_max(status.astype(np.int32), m.triangle_faces, m.faces)
    face_aniso = face_max(aniso.astype(np.float32), m.triangle_faces, m.faces)
    # Every corner of a face gets the face's colour (one index per corner).
    corner_face = np.empty(n_corner, np.int32)
    corner_face[corners] = np.repeat(m.triangle_faces, 3)
    colors = anisotropy_colors(face_aniso, face_status)[corner_face]
    return CornerFrames(
        dpds=frames[:, 0, :].astype(np.float32),
        dpdt=frames[:, 1, :].astype(np.float32),
        normal_scale=np.linalg.norm(frames[:, 2, :], axis=1).astype(np.float32),
        sign=sign,
        face_status=face_status,
        face_anisotropy=face_aniso,
        corner_color=colors,
    )


def anisotropy_colors(anisotropy: np.ndarray, status: np.ndarray) -> np.ndarray:
    """Linear RGBA: green at 1 (isotropic), yellow at 2, red at 4 and more;
    magenta where the face is degenerate."""
    x = np.clip(np.log2(np.maximum(anisotropy, 1.0)) / 2.0, 0.0, 1.0)
    rgba = np.empty((anisotropy.shape[0], 4), np.float32)
    rgba[:, 0] = np.clip(2.0 * x, 0.0, 1.0)
    rgba[:, 1] = np.clip(2.0 - 2.0 * x, 0.0, 1.0)
    rgba[:, 2] = 0.05
    rgba[:, 3] = 1.0
    rgba[status != 0] = DEGENERATE_COLOR
    return rgba


def percentiles(values: np.ndarray) -> Dict[str, float]:
    """Nearest-rank percentiles as ``texspace stats`` reports them."""
    v = np.sort(np.asarray(values, np.float64))
    if v.size == 0:
        return {f"p{q}": 0.0 for q in PERCENTILES}
    # Rust's f64::round is half away from zero; the argument is >= 0.
    idx = np.floor(np.array(PERCENTILES) / 100.0 * (v.size - 1) + 0.5).astype(np.int64)
    return {f"p{q}": float(v[min(i, v.size - 1)]) for q, i in zip(PERCENTILES, idx)}


def stats(m: CornerMesh) -> Dict[str, Any]:
    """The numbers of ``texspace stats`` for the mesh (V-up UVs, as Blender's)."""
    p, c = _f64(m)
    a = texspace.analyze(p, c, m.triangles)
    ok = a.status == 0
    n_ok = int(ok.sum())
    mirrored = int((a.mirrored & ok).sum())
    isotropic = int((a.isotropic & ok).sum())
    st = a.status
    return {
        "triangles": int(st.shape[0]),
        "faces": int(m.faces),
        "uv_map": m.uv_map,
        "v_convention": "up",
        "ok": n_ok,
        "degenerate": int(st.shape[0] - n_ok),
        "status": {
            "degenerate_positions": int((st == texspace.STATUS_DEGENERATE_POSITIONS).sum()),
            "degenerate_uvs": int((st == texspace.STATUS_DEGENERATE_UVS).sum()),
            "degenerate_both": int((st == 3).sum()),
            "non_finite": int((st == texspace.STATUS_NON_FINITE).sum()),
            "out_of_range": int((st == texspace.STATUS_OUT_OF_RANGE).sum()),
        },
        "mirrored": mirrored,
        "mirrored_fraction": mirrored / n_ok if n_ok else 0.0,
        "isotropic": isotropic,
        "isotropic_fraction": isotropic / n_ok if n_ok else 0.0,
        "anisotropy": percentiles(a.anisotropy[ok]),
        "normal_scale": {r: percentiles(a.normal_scales[r][ok]) for r in texspace.RULES},
    }


def tangent_angles(dpds: np.ndarray, normals: np.ndarray, tangents: np.ndarray) -> np.ndarray:
    """Degrees between texspace's tangent direction (∂p/∂s projected onto
    the plane of the corner normal) and the given unit tangents, per corner;
    NaN where ∂p/∂s is parallel to the normal or zero."""
    n = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-30)
    t = dpds - np.sum(dpds * n, axis=1, keepdims=True) * n
    length = np.linalg.norm(t, axis=1)
    good = length > 1e-12
    t = t / np.where(good, length, 1.0)[:, None]
    cos = np.clip(np.sum(t * tangents, axis=1), -1.0, 1.0)
    angle = np.degrees(np.arccos(cos))
    return np.where(good, angle, np.nan)


def compare(dpds: np.ndarray, sign: np.ndarray, normals: np.ndarray, tangents: np.ndarray, bitangent_sign: np.ndarray) -> Dict[str, Any]:
    """Angle percentiles (degrees) and sign agreement against MikkTSpace."""
    ang = tangent_angles(dpds.astype(np.float64), normals.astype(np.float64), tangents.astype(np.float64))
    good = ~np.isnan(ang)
    result: Dict[str, Any] = {"corners": int(ang.shape[0]), "compared": int(good.sum())}
    result["angle_degrees"] = percentiles(ang[good])
    result["sign_agreement"] = float(np.mean(np.sign(bitangent_sign) == np.sign(sign))) if sign.size else 1.0
    return result


def summary_line(s: Optional[Dict[str, Any]]) -> str:
    if not s:
        return ""
    a = s["anisotropy"]
    return f"{s['triangles']} triangles, {s['mirrored']} mirrored, {s['degenerate']} degenerate, anisotropy p50 {a['p50']:.3f} p95 {a['p95']:.3f}"
