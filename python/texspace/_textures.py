"""Relightable textures (re-exported by ``__init__``): open any texture the
``texspace-rti`` crate opens (``.ptm``, HSH ``.rti``, relight/OpenLIME
layouts), read its coefficient planes, evaluate it under texture-space
lights, fit a PTM or an HSH from photographs, relight a mesh.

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

__all__ = ["Texture", "fit_hsh", "fit_ptm", "open_texture", "relight_mesh"]

PathLike = Union[str, "os.PathLike[str]"]


def _per_light(fn: Any, light: ArrayLike) -> NDArray[np.float32]:
    """``fn`` of one light ``(3,)``, or stacked over ``(K, 3)`` lights."""
    a = np.asarray(light, np.float64)
    if a.shape == (3,):
        r: NDArray[np.float32] = fn((float(a[0]), float(a[1]), float(a[2])))
        return r
    if a.ndim == 2 and a.shape[1] == 3:
        return np.stack([fn((float(r[0]), float(r[1]), float(r[2]))) for r in a])
    raise ValueError(f"light must have shape (3,) or (K, 3), got {a.shape}")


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

    def coefficients(self) -> NDArray[np.float32]:
        """``(H, W, C, terms) float32``: the basis coefficients of every
        texel, for every format (``.ptm``, ``.rti``, relight layouts).

        * Row 0 is the **top** of the image, column 0 its left.
        * ``C`` = 3 (R, G, B) for RGB textures, 1 (the luminance) for LRGB
          ones, whose per-texel colour is :meth:`base_color`.
        * ``terms`` = :attr:`terms`, in the order of :meth:`basis_weights`:
          PTM ``lu², lv², lu·lv, lu, lv, 1`` (HP's order; a relight layout's
          ``1, x, y, x², x·y, y²`` planes are reordered to it); HSH in
          RTIViewer's order (degree ``l`` = 0..order−1, within a degree the
          ``cos mφ`` terms from ``m = l`` down, the zonal one, then ``sin mφ``
          from ``m = 1`` up; hemispherical harmonics of Gautron et al. 2004
          with the argument ``2·cos θ − 1``, no Condon–Shortley sign and the
          two degree-2, ``|m| = 2`` terms negated, as RTIViewer and relight
          evaluate them).
        * The file's scale and bias **are applied**, and the values are in
          the photographs' 0..1 units: a ``.ptm`` coefficient is HP's
          ``(byte − bias)·scale / 255`` (:meth:`ptm_coefficients` keeps HP's
          0..255 units), an ``.rti`` one ``byte/255·scale + bias``, a relight
          plane ``(byte/255 − bias)·scale``.

        So ``evaluate(l) == clip(coefficients() @ basis_weights(l), 0, 1)``
        (RGB; LRGB multiplies the luminance by :meth:`base_color`), to
        float32 rounding.
        """
        r: NDArray[np.float32] = self._t.coefficients()
        return r

    def base_color(self) -> Optional[NDArray[np.float32]]:
        """``(H, W, 3) float32`` in 0..1: an LRGB texture's per-texel colour
        (row 0 the top); ``None`` for RGB textures."""
        r: Optional[NDArray[np.float32]] = self._t.base_color()
        return r

    def basis_weights(self, light: ArrayLike) -> NDArray[np.float32]:
        """``(terms,) float32``: the basis functions at a texture-space light
        ``(lu, lv, lw)`` (normalised here), in the term order of
        :meth:`coefficients`; or ``(K, terms)`` for ``(K, 3)`` lights. HSH
        clamps the light's angle from the normal at ``π/2 − 0.01``."""
        return _per_light(self._t.basis_weights, light)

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
        return _per_light(self._t.evaluate, light)

    def write_ptm(self, path: PathLike) -> None:
        """Write an uncompressed ``.ptm`` (PTM textures only)."""
        self._t.write_ptm(os.fspath(path))

    def write_rti(self, path: PathLike) -> None:
        """Write an HSH ``.rti`` (textures opened from an ``.rti`` or fitted by
        :func:`fit_hsh`: the same bytes, scales and biases)."""
        self._t.write_rti(os.fspath(path))

    def __repr__(self) -> str:
        return str(self._t.__repr__())


def open_texture(path: PathLike) -> Texture:
    """Open a ``.ptm`` (any of HP's four variants, JPEG ones included), an
    HSH ``.rti`` (RTIViewer / RTIBuilder, orders 2, 3, 4) or a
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
    light, img = _photographs(lights, images)
    return Texture(_native.fit_ptm_arrays(light, img, color_model))


def _photographs(lights: ArrayLike, images: ArrayLike) -> "tuple[list[tuple[float, float, float]], NDArray[np.float32]]":
    light = np.asarray(lights, np.float64)
    if light.ndim != 2 or light.shape[1] != 3:
        raise ValueError(f"lights must have shape (N, 3), got {light.shape}")
    img = np.ascontiguousarray(images, np.float32)
    if img.ndim != 4 or img.shape[3] != 3 or img.shape[0] != light.shape[0]:
        raise ValueError(f"images must have shape (N, H, W, 3) with N = {light.shape[0]}, got {img.shape}")
    if img.shape[1] == 0 or img.shape[2] == 0:
        raise ValueError(f"images must not be empty, got {img.shape}")
    return [(float(r[0]), float(r[1]), float(r[2])) for r in light], img


def fit_hsh(
    lights: Optional[ArrayLike] = None,
    images: Optional[ArrayLike] = None,
    *,
    lp: Optional[PathLike] = None,
    order: int = 3,
) -> Texture:
    """Fit hemispherical harmonics of ``order`` 2, 3 or 4 (4, 9 or 16 terms
    per channel, RGB) by per-texel least squares, quantised as an HSH
    ``.rti`` (per term: bias the smallest value, scale the range;
    :meth:`Texture.write_rti` saves it, the same file as
    ``texspace texture fit --basis hsh``).

    Either ``lights`` ``(N, 3)`` (texture-space directions, N ≥ order²) and
    ``images`` ``(N, H, W, 3)`` RGB in 0..1, or ``lp``: a ``.lp`` file
    listing photographs and their light directions.
    """
    if lp is not None:
        if lights is not None or images is not None:
            raise ValueError("give either lp or lights and images, not both")
        return Texture(_native.fit_hsh_lp(os.fspath(lp), int(order)))
    if lights is None or images is None:
        raise ValueError("give lights and images, or lp")
    light, img = _photographs(lights, images)
    return Texture(_native.fit_hsh_arrays(light, img, int(order)))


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
