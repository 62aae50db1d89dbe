"""Relightable textures (re-exported by ``__init__``): open any texture the
``texspace-rti`` crate opens, read its PTM coefficient planes, evaluate it
under texture-space lights, fit a PTM from photographs.

The light is a unit texture-space direction ``(lu, lv, lw)`` (SPEC §7):
``lu`` along the image's right, ``lv`` up the image, ``lw`` out of the
surface, as :func:`texspace.lights` gives per triangle. Images are arrays
``(H, W, 3)`` with row 0 the **top** of the image.
"""

from __future__ import annotations

import os
from typing import Any, Optional, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._api import _native

__all__ = ["Texture", "fit_ptm", "open_texture", "relight_mesh"]

PathLike = Union[str, "os.PathLike[str]"]


class Texture:
    """A relightable texture (PTM or hemispherical harmonics, RGB or LRGB)."""

    def __init__(self, native: Any) -> None:
        self._t = native

    @property
    def width(self) -> int:
        """Width in texels."""
        return int(self._t.width)

    @property
    def height(self) -> int:
        """Height in texels."""
        return int(self._t.height)

    @property
    def basis(self) -> str:
        """``"ptm"`` (6 terms) or ``"hsh"`` (hemispherical harmonics of order 2, 3 or 4: see ``terms``)."""
        return str(self._t.basis)

    @property
    def terms(self) -> int:
        """Basis terms per colour channel: PTM 6; HSH 4, 9 or 16 (orders 2, 3, 4)."""
        return int(self._t.terms)

    @property
    def color_model(self) -> str:
        """``"rgb"`` or ``"lrgb"``."""
        return str(self._t.color_model)

    @property
    def source(self) -> str:
        """The file or directory it was opened from (``"fit"`` when fitted from arrays)."""
        return str(self._t.source)

    @property
    def listed_lights(self) -> NDArray[np.float32]:
        """``(N, 3) float32``: the capture's lights a relight ``info.json`` lists (else empty)."""
        return np.asarray(self._t.listed_lights, np.float32).reshape(-1, 3)

    def ptm_coefficients(self) -> Optional[NDArray[np.float32]]:
        """``(H, W, 6·c) float32``: PTM coefficients ``a0..a5`` in HP's order
        (``lu², lv², lu·lv, lu, lv, 1``, intensity units 0..255), per channel
        for RGB (``c = 3``) or the luminance for LRGB (``c = 1``); ``None``
        for a texture that is not a PTM file (relight layouts, HSH)."""
        r: Optional[NDArray[np.float32]] = self._t.ptm_coefficients()
        return r

    def ptm_rgb(self) -> Optional[NDArray[np.uint8]]:
        """``(H, W, 3) uint8``: an LRGB PTM's per-texel colour; ``None`` otherwise."""
        r: Optional[NDArray[np.uint8]] = self._t.ptm_rgb()
        return r

    def evaluate(self, light: ArrayLike) -> NDArray[np.float32]:
        """``(H, W, 3) float32`` in 0..1: every texel under one light
        ``(lu, lv, lw)`` (normalised; ``lw < 0`` gives black), or
        ``(K, H, W, 3)`` for ``(K, 3)`` lights."""
        a = np.asarray(light, np.float64)
        if a.shape == (3,):
            r: NDArray[np.float32] = self._t.evaluate(tuple(float(x) for x in a))
            return r
        if a.ndim == 2 and a.shape[1] == 3:
            return np.stack([self._t.evaluate(tuple(float(x) for x in row)) for row in a])
        raise ValueError(f"light must have shape (3,) or (K, 3), got {a.shape}")

    def write_ptm(self, path: PathLike) -> None:
        """Write an uncompressed ``.ptm`` (PTM textures only)."""
        self._t.write_ptm(os.fspath(path))

    def __repr__(self) -> str:
        return str(self._t.__repr__())


def open_texture(path: PathLike) -> Texture:
    """Open a ``.ptm`` (any of HP's four variants, JPEG ones included) or a
    relight/OpenLIME directory (or its ``info.json``; PTM or HSH).

    Raises ``OSError`` when the file cannot be read, ``ValueError`` when it
    is malformed (the message names the file and what is wrong).
    """
    return Texture(_native.open_texture(os.fspath(path)))


def fit_ptm(
    lights: Optional[ArrayLike] = None,
    images: Optional[ArrayLike] = None,
    *,
    lp: Optional[PathLike] = None,
    color_model: str = "lrgb",
) -> Texture:
    """Fit a PTM by per-texel least squares (HP's biquadratic) and quantise it to 8 bits.

    Either ``lights`` ``(N, 3)`` (texture-space directions, N ≥ 6) and
    ``images`` ``(N, H, W, 3)`` RGB in 0..1, or ``lp``: a ``.lp`` file
    listing photographs and their light directions. ``color_model``:
    ``"lrgb"`` (default, as ``texspace ptm fit``) or ``"rgb"``.
    """
    if lp is not None:
        if lights is not None or images is not None:
            raise ValueError("give either lp or lights and images, not both")
        return Texture(_native.fit_ptm_lp(os.fspath(lp), color_model))
    if lights is None or images is None:
        raise ValueError("give lights and images, or lp")
    light = np.asarray(lights, np.float64)
    if light.ndim != 2 or light.shape[1] != 3:
        raise ValueError(f"lights must have shape (N, 3), got {light.shape}")
    img = np.ascontiguousarray(images, np.float32)
    if img.ndim != 4 or img.shape[3] != 3 or img.shape[0] != light.shape[0]:
        raise ValueError(f"images must have shape (N, H, W, 3) with N = {light.shape[0]}, got {img.shape}")
    if img.shape[1] == 0 or img.shape[2] == 0:
        raise ValueError(f"images must not be empty, got {img.shape}")
    return Texture(_native.fit_ptm_arrays([tuple(map(float, r)) for r in light], img, color_model))


def relight_mesh(
    texture: Texture,
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: ArrayLike,
    light: ArrayLike,
    *,
    eye: ArrayLike,
    target: ArrayLike = (0.0, 0.0, 0.0),
    up: ArrayLike = (0.0, 1.0, 0.0),
    fov_y_degrees: Optional[float] = None,
    ortho_height: Optional[float] = None,
    size: "tuple[int, int]" = (256, 256),
    samples: int = 1,
    rule: Union[str, float] = "estimate",
    depth: float = 1.0,
) -> "tuple[NDArray[np.float32], NDArray[np.float32]]":
    """Render a mesh with ``texture`` under a world-space directional
    ``light`` (towards the light), the light carried into each triangle's
    texture space by ``M`` (Eq. 14), with texspace's software rasterizer
    (``crates/texspace-render``, what ``texspace relight`` uses).

    ``uvs`` are V-up (OBJ, Blender; pass ``(u, 1 − v)`` for glTF's). Frames
    are computed on ``(u·W, v·H)`` texels (``W × H`` the texture's size), so
    a quad with the texture's aspect ratio is an isotropic binding. The
    camera looks from ``eye`` at ``target``; give ``fov_y_degrees``
    (perspective) or ``ortho_height`` (orthographic). ``size`` is
    ``(width, height)`` in pixels.

    Returns ``(color, coverage)``: ``(H, W, 3) float32`` RGB in 0..1 and
    ``(H, W) float32`` coverage, row 0 the top of the image.
    """
    p = np.asarray(positions, np.float32)
    c = np.asarray(uvs, np.float32)
    ix = np.asarray(indices)
    if p.ndim != 2 or p.shape[1] != 3:
        raise ValueError(f"positions must have shape (V, 3), got {p.shape}")
    if c.shape != (p.shape[0], 2):
        raise ValueError(f"uvs must have shape (V, 2) = ({p.shape[0]}, 2), got {c.shape}")
    if ix.ndim != 2 or ix.shape[1] != 3 or not np.issubdtype(ix.dtype, np.integer):
        raise ValueError(f"indices must be integers of shape (T, 3), got {ix.dtype} {ix.shape}")
    if ix.size and (ix.min() < 0 or ix.max() >= p.shape[0]):
        raise ValueError(f"indices must lie in [0, {p.shape[0]})")
    for name, a in (("positions", p), ("uvs", c)):
        if not np.isfinite(a).all():
            raise ValueError(f"{name} must be finite")
    vec = [tuple(float(x) for x in np.asarray(v, np.float64).reshape(3)) for v in (light, eye, target, up)]
    color, coverage = _native.relight_mesh(
        texture._t, p.tolist(), c.tolist(), ix.astype(np.int64).tolist(), *vec,
        fov_y_degrees, ortho_height, (int(size[0]), int(size[1])), int(samples), rule, depth,
    )
    return color, coverage
