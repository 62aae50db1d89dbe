"""The public functions of :mod:`texspace` (re-exported by ``__init__``).

Every function here converts its array-likes once, checks them, allocates
the result (or checks ``out=``) and hands C-contiguous buffers to the native
module :mod:`texspace._texspace`, which computes with the GIL released.

Conventions (SPEC §2, shared with the Rust crate and every other binding):

* edges ``d0 = c1 - c0``, ``d1 = c2 - c1``, ``q0 = p1 - p0``,
  ``q1 = p2 - p1`` (Eq. 2); ``n = q0 × q1``; ``Δ = d_s0·d_t1 - d_s1·d_t0``
  (Eq. 13), signed;
* the positional normal always maps to ``+u``: a mirrored UV layout
  (``Δ < 0``) gives a matrix with negative determinant;
* matrices are row-major; a direction transforms as ``L'' = M @ L``.

Precision: ``float32`` positions compute in ``float32``; anything else real
(``float64``, ``float16``, integers, lists of numbers) computes in
``float64``. The texture coordinates (and light directions or points) are
cast to the positions' dtype, so ``float64`` UVs with ``float32`` positions
compute in ``float32``. Input already C-contiguous in that dtype is used
without a copy.
"""

from __future__ import annotations

import dataclasses
import operator
from typing import Any, Literal, Optional, Tuple, Union, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

try:
    from . import _texspace as _native
except ImportError as e:  # pragma: no cover - a source checkout without the build
    raise ImportError(
        "texspace's native module texspace._texspace is missing: this looks like the source tree "
        "(python/texspace) rather than an installed package; run `pip install ./python` from the repository root"
    ) from e

__all__ = [
    "Analysis",
    "NormalScales",
    "ISOTROPY_TOLERANCE",
    "RULES",
    "STATUS_OK",
    "STATUS_DEGENERATE_POSITIONS",
    "STATUS_DEGENERATE_UVS",
    "STATUS_NON_FINITE",
    "STATUS_OUT_OF_RANGE",
    "analyze",
    "frames",
    "inverse_transpose_point_matrices",
    "lights",
    "mesh_lights",
    "point_matrices",
]

#: Relative tolerance of the isotropy test of Eq. 16–17 (see the Rust crate).
ISOTROPY_TOLERANCE: float = _native.ISOTROPY_TOLERANCE
#: The named normal-scale rules of SPEC §4, in the order of its table.
RULES: Tuple[str, ...] = tuple(_native.RULES)

#: Status codes (SPEC §6), one ``uint8`` per triangle. 1 and 2 combine (3).
STATUS_OK = 0
#: Positions collinear or coincident; the frame is the identity.
STATUS_DEGENERATE_POSITIONS = 1
#: Texture coordinates collinear or coincident; the frame is the orthonormal
#: frame of the triangle (rows ``q̂0``, ``n̂ × q̂0``, ``n̂``).
STATUS_DEGENERATE_UVS = 2
#: Some input value is not finite (never seen through this package: such
#: input raises ``ValueError`` instead).
STATUS_NON_FINITE = 4
#: Inputs finite, but the result overflowed or underflowed; identity.
STATUS_OUT_OF_RANGE = 8

Rule = Union[str, float]
Mode = Literal["direction", "vector"]
FloatArray = NDArray[np.floating[Any]]


# --------------------------------------------------------------- checking


def _array(x: Any, name: str) -> NDArray[Any]:
    if x is None or isinstance(x, (str, bytes, dict)):
        raise TypeError(f"{name} must be an array-like of numbers, got {type(x).__name__}")
    try:
        return np.asarray(x)
    except ValueError as e:  # ragged nested sequences
        raise ValueError(f"{name} could not be read as an array: {e}") from None
    except TypeError as e:
        raise TypeError(f"{name} must be an array-like of numbers: {e}") from None


def _float_dtype(a: NDArray[Any], name: str) -> "np.dtype[Any]":
    """The computing dtype for an array: float32 stays, other reals -> float64."""
    if a.dtype.kind not in "fiu":
        raise TypeError(f"{name} must hold real numbers (float or int), got dtype {a.dtype}")
    return np.dtype(np.float32) if a.dtype == np.float32 else np.dtype(np.float64)


def _floats(x: Any, name: str, shape: str, width: int, dtype: Optional["np.dtype[Any]"] = None) -> NDArray[Any]:
    a = _array(x, name)
    dt = dtype if dtype is not None else _float_dtype(a, name)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"{name} must hold real numbers (float or int), got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] != width:
        raise ValueError(f"{name} must have shape {shape}, got {a.shape}")
    result: NDArray[Any] = np.ascontiguousarray(a, dtype=dt)
    return result


def _index_error(t: int, c: int, index: int, vertices: int) -> ValueError:
    # The same wording as the native module's (crates/texspace-py/src/lib.rs).
    return ValueError(
        f"indices[{t}, {c}] = {index} is out of range: triangle {t}, corner {c} must index one of the "
        f"{vertices} vertices (0 <= index < {vertices})"
    )


def _indices(x: Any, vertices: int) -> NDArray[np.uint32]:
    a = _array(x, "indices")
    if a.size == 0 and a.dtype.kind in "fb":
        a = a.astype(np.uint32)
    if a.dtype.kind not in "iu":
        raise TypeError(f"indices must hold integers, got dtype {a.dtype}")
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"indices must have shape (T, 3), got {a.shape}")
    if a.dtype == np.uint32:
        return np.ascontiguousarray(a)  # the native module checks index < V
    bad = (a < 0) | (a >= vertices)
    if bad.any():
        first = int(np.flatnonzero(bad)[0])
        t, c = divmod(first, 3)
        raise _index_error(t, c, int(a[t, c]), vertices)
    return np.ascontiguousarray(a, dtype=np.uint32)


def _mesh(positions: Any, uvs: Any, indices: Any) -> Tuple[NDArray[Any], NDArray[Any], Optional[NDArray[np.uint32]], int]:
    p = _floats(positions, "positions", "(V, 3)", 3)
    c = _floats(uvs, "uvs", "(V, 2)", 2, p.dtype)
    v = p.shape[0]
    if c.shape[0] != v:
        raise ValueError(f"uvs must have shape (V, 2) = ({v}, 2), one per position, got {c.shape}")
    if indices is None:
        if v % 3:
            raise ValueError(
                f"without indices, positions holds consecutive vertex triples, so V must be a multiple of 3; got shape {p.shape}"
            )
        return p, c, None, v // 3
    ix = _indices(indices, v)
    return p, c, ix, ix.shape[0]


def _out(out: Any, shape: Tuple[int, ...], dtype: "np.dtype[Any]", name: str = "out") -> NDArray[Any]:
    if out is None:
        return np.empty(shape, dtype)
    ok = (
        isinstance(out, np.ndarray)
        and out.shape == shape
        and out.dtype == dtype
        and out.flags.c_contiguous
        and out.flags.writeable
    )
    if not ok:
        if isinstance(out, np.ndarray):
            got = f"a {out.dtype} array of shape {out.shape}"
            got += "" if out.flags.c_contiguous else ", not C-contiguous"
            got += "" if out.flags.writeable else ", read-only"
        else:
            got = type(out).__name__
        raise ValueError(f"{name} must be a writable C-contiguous {dtype} array of shape {shape}, got {got}")
    checked: NDArray[Any] = out
    return checked


def _mode(mode: Any) -> str:
    if not isinstance(mode, str):
        raise TypeError(f"mode must be 'direction' or 'vector', got {type(mode).__name__}")
    return mode


def _threads(threads: Any) -> Optional[int]:
    if threads is None:
        return None
    if _is_bool(threads):
        raise TypeError(f"threads must be an int or None, got {type(threads).__name__}")
    n = operator.index(threads)
    if n < 1:
        raise ValueError(f"threads must be at least 1 (or None for all cores), got {n}")
    return n


def _is_bool(x: Any) -> bool:
    return isinstance(x, (bool, np.bool_))


def _number(x: Any, name: str, what: str) -> float:
    """A real number argument: bools (``True`` would pass as 1) and strings refused."""
    if _is_bool(x) or isinstance(x, (str, bytes)) or x is None or not hasattr(x, "__float__"):
        raise TypeError(f"{name} must be {what}, got {type(x).__name__}")
    return float(x)


def _depth(depth: Any) -> float:
    d = _number(depth, "depth", "a positive number")
    if not (np.isfinite(d) and d > 0):
        raise ValueError(f"depth must be a positive finite number, got {d}")
    return d


def _rule(rule: Any) -> Rule:
    result: Rule = _native.normalize_rule(rule)
    return result


# --------------------------------------------------------------- frames


@overload
def frames(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = ...,
    *,
    rule: Rule = ...,
    depth: float = ...,
    mode: Mode = ...,
    out: Optional[FloatArray] = ...,
    threads: Optional[int] = ...,
    return_status: Literal[False] = ...,
) -> FloatArray: ...
@overload
def frames(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = ...,
    *,
    rule: Rule = ...,
    depth: float = ...,
    mode: Mode = ...,
    out: Optional[FloatArray] = ...,
    threads: Optional[int] = ...,
    return_status: Literal[True],
) -> Tuple[FloatArray, NDArray[np.uint8]]: ...
def frames(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = None,
    *,
    rule: Rule = "estimate",
    depth: float = 1.0,
    mode: Mode = "direction",
    out: Optional[FloatArray] = None,
    threads: Optional[int] = None,
    return_status: bool = False,
) -> Union[FloatArray, Tuple[FloatArray, NDArray[np.uint8]]]:
    """The texture frame of every triangle: ``M = (B⁻¹)ᵀ`` (Eq. 14) or ``B``.

    ``M``'s rows are ``∂p/∂s``, ``∂p/∂t`` and ``(b/a)·n̂``; it carries light
    and view directions into texture space like normals (the paper's
    matrix). ``mode="vector"`` gives ``B`` (Eq. 10), rows ``∇s``, ``∇t``,
    ``(a/b)·n̂``, which carries them like tangent vectors (SPEC §3).

    Parameters
    ----------
    positions : (V, 3) float
        Vertex positions. ``float32`` computes in ``float32``, anything else
        in ``float64``. Every value must be finite.
    uvs : (V, 2) float
        Texture coordinates ``(s, t)``, one per vertex, cast to the
        positions' dtype. Every value must be finite.
    indices : (T, 3) int, optional
        Vertex indices of each triangle, any integer dtype (checked to lie in
        ``[0, V)``). ``None``: consecutive vertex triples, ``T = V // 3``.
    rule : str or float
        The normal scale ``b/a`` (SPEC §4): ``"isotropic"``, ``"lower"``,
        ``"upper"``, ``"arithmetic"``, ``"geometric"``, ``"harmonic"``,
        ``"estimate"`` (default, Eq. 24) or a fixed positive number.
    depth : float
        A positive multiplier on ``b/a`` (bump depth control).
    mode : {"direction", "vector"}
        ``M`` (default) or ``B``.
    out : (T, 3, 3) float, optional
        A writable C-contiguous array of the computing dtype to fill and
        return (so repeated calls reuse memory).
    threads : int, optional
        Worker threads; ``None`` uses all cores, ``1`` the calling thread.
    return_status : bool
        Also return the per-triangle status.

    Returns
    -------
    frames : (T, 3, 3) float
        Row-major matrices; for a triangle whose status is not 0, the
        finite fallback of SPEC §6 (see ``STATUS_*``).
    status : (T,) uint8
        Only with ``return_status=True``: 0 ok, 1 degenerate positions,
        2 degenerate uvs, 3 both, 8 out of range.

    Raises
    ------
    TypeError
        An argument of the wrong type or dtype (e.g. complex, strings).
    ValueError
        A wrong shape, an index out of range, a NaN or infinity (naming the
        argument and the first offending row), a bad ``rule``, ``depth``,
        ``mode`` or ``out``.

    Examples
    --------
    SPEC §9: the texture is stretched 2× along x.

    >>> import numpy as np, texspace
    >>> p = [[0, 0, 0], [2, 0, 0], [0, 1, 0]]
    >>> c = [[0, 0], [1, 0], [0, 1]]
    >>> texspace.frames(p, c, rule="upper") + 0.0  # + 0.0: print n's -0.0 as 0.
    array([[[2., 0., 0.],
            [0., 1., 0.],
            [0., 0., 2.]]])
    >>> m, status = texspace.frames(p, c, [[0, 1, 2], [0, 1, 1]], return_status=True)
    >>> status  # the second triangle repeats a vertex: both degenerate (1 | 2)
    array([0, 3], dtype=uint8)
    >>> m[1]  # its fallback, the identity
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    >>> float(m[0, 2, 2])  # the estimate rule, sqrt((h + x)/2) = sqrt(2.5)
    1.5811388300841898
    """
    p, c, ix, t = _mesh(positions, uvs, indices)
    r = _rule(rule)
    m = _mode(mode)
    d = _depth(depth)
    n = _threads(threads)
    result = _out(out, (t, 3, 3), p.dtype)
    status = np.empty(t, np.uint8)
    _native.frames(p, c, ix, result, status, r, d, m, n)
    if return_status:
        return result, status
    return result


# --------------------------------------------------------------- lights


def lights(frames: ArrayLike, directions: ArrayLike, *, out: Optional[FloatArray] = None) -> FloatArray:
    """Unit texture-space directions of directional lights, per frame.

    ``out[t, i] = normalise(frames[t] @ directions[i])`` (SPEC §7); a zero
    result (a light along a null direction of a degenerate frame) is ``+u``.

    Parameters
    ----------
    frames : (T, 3, 3) float
        Frames from :func:`frames` (``M`` or ``B``). ``float32`` stays
        ``float32``; anything else computes in ``float64``.
    directions : (N, 3) float
        Positional-space light directions (need not be unit; non-zero and
        finite), cast to the frames' dtype.
    out : (T, N, 3) float, optional
        A writable C-contiguous array to fill and return.

    Returns
    -------
    (T, N, 3) float
        Unit vectors ``(lu, lv, lw)`` in texture space.

    Examples
    --------
    >>> import texspace
    >>> m = texspace.frames([[0, 0, 0], [2, 0, 0], [0, 1, 0]], [[0, 0], [1, 0], [0, 1]], rule="upper")
    >>> texspace.lights(m, [[1, 0, 1]]).round(4)
    array([[[0.7071, 0.    , 0.7071]]])
    """
    f = _array(frames, "frames")
    dt = _float_dtype(f, "frames")
    if f.ndim != 3 or f.shape[1:] != (3, 3):
        raise ValueError(f"frames must have shape (T, 3, 3), got {f.shape}")
    f = np.ascontiguousarray(f, dtype=dt)
    d = _floats(directions, "directions", "(N, 3)", 3, dt)
    result = _out(out, (f.shape[0], d.shape[0], 3), dt)
    _native.transform_lights(f, d, result)
    return result


@overload
def mesh_lights(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = ...,
    *,
    directions: Optional[ArrayLike] = ...,
    points: Optional[ArrayLike] = ...,
    rule: Rule = ...,
    depth: float = ...,
    mode: Mode = ...,
    out: Optional[FloatArray] = ...,
    threads: Optional[int] = ...,
    return_status: Literal[False] = ...,
) -> FloatArray: ...
@overload
def mesh_lights(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = ...,
    *,
    directions: Optional[ArrayLike] = ...,
    points: Optional[ArrayLike] = ...,
    rule: Rule = ...,
    depth: float = ...,
    mode: Mode = ...,
    out: Optional[FloatArray] = ...,
    threads: Optional[int] = ...,
    return_status: Literal[True],
) -> Tuple[FloatArray, NDArray[np.uint8]]: ...
def mesh_lights(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = None,
    *,
    directions: Optional[ArrayLike] = None,
    points: Optional[ArrayLike] = None,
    rule: Rule = "estimate",
    depth: float = 1.0,
    mode: Mode = "direction",
    out: Optional[FloatArray] = None,
    threads: Optional[int] = None,
    return_status: bool = False,
) -> Union[FloatArray, Tuple[FloatArray, NDArray[np.uint8]]]:
    """Unit texture-space light directions of a whole mesh, frames never stored.

    The fused form of ``lights(frames(...), directions)``: per triangle the
    Table 1 sequence (deferred row scaling below three lights, folded from
    three on), normalised. Give exactly one of ``directions`` (the same for
    every triangle) or ``points`` (light positions: the direction runs from
    each triangle's centroid to the light; a light at the centroid gives
    ``+u``).

    Parameters
    ----------
    positions, uvs, indices, rule, depth, mode, threads
        As for :func:`frames`.
    directions : (N, 3) float, optional
        Directional lights in positional space (non-zero, finite).
    points : (N, 3) float, optional
        Point-light positions (finite).
    out : (T, N, 3) float, optional
        A writable C-contiguous array of the computing dtype to fill.
    return_status : bool
        Also return the ``(T,) uint8`` status (see :func:`frames`).

    Returns
    -------
    (T, N, 3) float
        Unit directions; degenerate triangles use the fallback frame.

    Examples
    --------
    >>> import texspace
    >>> p = [[0, 0, 0], [2, 0, 0], [0, 1, 0]]
    >>> c = [[0, 0], [1, 0], [0, 1]]
    >>> texspace.mesh_lights(p, c, directions=[[0, 0, 1]], rule="upper")
    array([[[0., 0., 1.]]])
    >>> texspace.mesh_lights(p, c, points=[[2/3, 1/3, 5]]).round(6)  # above the centroid
    array([[[0., 0., 1.]]])
    """
    if (directions is None) == (points is None):
        raise TypeError("mesh_lights needs exactly one of directions= or points=")
    p, c, ix, t = _mesh(positions, uvs, indices)
    point = points is not None
    name = "points" if point else "directions"
    l = _floats(points if point else directions, name, "(N, 3)", 3, p.dtype)
    r = _rule(rule)
    m = _mode(mode)
    d = _depth(depth)
    n = _threads(threads)
    result = _out(out, (t, l.shape[0], 3), p.dtype)
    status = np.empty(t, np.uint8)
    _native.mesh_lights(p, c, ix, l, point, result, status, r, d, m, n)
    if return_status:
        return result, status
    return result


# --------------------------------------------------------------- affine


@overload
def point_matrices(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = ...,
    *,
    rule: Rule = ...,
    depth: float = ...,
    inverse_transpose: bool = ...,
    threads: Optional[int] = ...,
    out: Optional[FloatArray] = ...,
    return_status: Literal[False] = ...,
) -> FloatArray: ...
@overload
def point_matrices(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = ...,
    *,
    rule: Rule = ...,
    depth: float = ...,
    inverse_transpose: bool = ...,
    threads: Optional[int] = ...,
    out: Optional[FloatArray] = ...,
    return_status: Literal[True],
) -> Tuple[FloatArray, NDArray[np.uint8]]: ...
def point_matrices(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = None,
    *,
    rule: Rule = "estimate",
    depth: float = 1.0,
    inverse_transpose: bool = False,
    threads: Optional[int] = None,
    out: Optional[FloatArray] = None,
    return_status: bool = False,
) -> Union[FloatArray, Tuple[FloatArray, NDArray[np.uint8]]]:
    """The 4×4 affine map ``A`` of Eq. 5 per triangle, or ``(A⁻¹)ᵀ``.

    ``A = [B E; 0 1]`` maps homogeneous points to texture space
    ``(s, t, u, 1)``: ``A @ (p_i, 1) = (s_i, t_i, 0, 1)`` and
    ``A @ (p0 + b·n̂, 1) = (s0, t0, a, 1)``. With ``inverse_transpose=True``
    the result is ``(A⁻¹)ᵀ = [M 0; -Eᵀ M 1]`` (Eq. 8, 11), whose upper-left
    block is the frame ``M``. The GIL is released while it runs.

    Parameters
    ----------
    positions, uvs, indices, rule, depth
        As for :func:`frames`.
    inverse_transpose : bool
        Return ``(A⁻¹)ᵀ`` instead of ``A``.
    threads : int, optional
        Worker threads; ``None`` uses all cores, ``1`` the calling thread.
    out : (T, 4, 4) float, optional
        A writable C-contiguous array of the computing dtype to fill.
    return_status : bool
        Also return the ``(T,) uint8`` status.

    Returns
    -------
    (T, 4, 4) float
        Row-major matrices (for a degenerate triangle the block is the
        fallback frame of SPEC §6).

    Examples
    --------
    >>> import numpy as np, texspace
    >>> p = np.array([[0, 0, 0], [2, 0, 0], [0, 1, 0]], float) + [1, 1, 1]
    >>> a = texspace.point_matrices(p, [[0, 0], [1, 0], [0, 1]], rule="upper")[0]
    >>> a @ [3, 1, 1, 1]  # p1 maps to c1
    array([1., 0., 0., 1.])
    """
    p, c, ix, t = _mesh(positions, uvs, indices)
    r = _rule(rule)
    d = _depth(depth)
    n = _threads(threads)
    result = _out(out, (t, 4, 4), p.dtype)
    status = np.empty(t, np.uint8)
    _native.point_matrices(p, c, ix, result, status, r, d, bool(inverse_transpose), n)
    if return_status:
        return result, status
    return result


def inverse_transpose_point_matrices(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = None,
    *,
    rule: Rule = "estimate",
    depth: float = 1.0,
    threads: Optional[int] = None,
    out: Optional[FloatArray] = None,
) -> FloatArray:
    """``(A⁻¹)ᵀ`` per triangle: :func:`point_matrices` with ``inverse_transpose=True``.

    Returns
    -------
    (T, 4, 4) float

    Examples
    --------
    >>> import texspace
    >>> p = [[0, 0, 0], [2, 0, 0], [0, 1, 0]]
    >>> texspace.inverse_transpose_point_matrices(p, [[0, 0], [1, 0], [0, 1]], rule="upper")[0] + 0.0
    array([[2., 0., 0., 0.],
           [0., 1., 0., 0.],
           [0., 0., 2., 0.],
           [0., 0., 0., 1.]])
    """
    return point_matrices(
        positions, uvs, indices, rule=rule, depth=depth, inverse_transpose=True, threads=threads, out=out
    )


# --------------------------------------------------------------- analysis


@dataclasses.dataclass(frozen=True)
class NormalScales:
    """``b/a`` of every named rule (SPEC §4), each a ``(T,) float`` array."""

    #: ``|q0|/|d0|`` (Eq. 18).
    isotropic: FloatArray
    #: ``sqrt(l1)`` (Eq. 23).
    lower: FloatArray
    #: ``sqrt(l0)`` (Eq. 23).
    upper: FloatArray
    #: ``(sqrt(l0) + sqrt(l1))/2``.
    arithmetic: FloatArray
    #: ``(l0·l1)^(1/4)``.
    geometric: FloatArray
    #: ``2 sqrt(l0) sqrt(l1)/(sqrt(l0) + sqrt(l1))``.
    harmonic: FloatArray
    #: ``sqrt((h + x)/2)`` (Eq. 24).
    estimate: FloatArray

    def __getitem__(self, rule: str) -> FloatArray:
        """The array of a rule by name (``scales["estimate"]``)."""
        if rule not in RULES:
            raise KeyError(f"unknown rule {rule!r}: expected one of {', '.join(RULES)}")
        result: FloatArray = getattr(self, rule)
        return result


@dataclasses.dataclass(frozen=True)
class Analysis:
    """What each triangle's binding does (§3.3–3.5), one array entry per triangle.

    A frozen dataclass of NumPy arrays (``T`` triangles; floats in the
    computing dtype). For a triangle whose ``status`` is not 0 every number
    is 0, the axes are ``+s``/``+t`` (positional axes zero) and both flags
    are false.
    """

    #: ``(T,) float``: ``Δ`` (Eq. 13), signed, twice the texture-space area.
    delta: FloatArray
    #: ``(T,) float``: ``|n|``, twice the positional area.
    normal_length: FloatArray
    #: ``(T,) float``: ``h = |∂p/∂s|²`` (Eq. 21).
    h: FloatArray
    #: ``(T,) float``: ``x = |∂p/∂t|²`` (Eq. 21).
    x: FloatArray
    #: ``(T,) float``: ``r = ∂p/∂s · ∂p/∂t`` (Eq. 21).
    r: FloatArray
    #: ``(T,) float``: the larger eigenvalue of ``[[h, r], [r, x]]`` (Eq. 22).
    l0: FloatArray
    #: ``(T,) float``: the smaller eigenvalue.
    l1: FloatArray
    #: ``(T,) float``: ``sqrt(l0/l1) >= 1`` (1 = isotropic).
    anisotropy: FloatArray
    #: ``b/a`` of every rule.
    normal_scales: NormalScales
    #: ``(T, 2) float``: unit (s, t) direction of the eigenvector of ``l0``.
    major_axis: FloatArray
    #: ``(T, 2) float``: unit (s, t) direction of the eigenvector of ``l1``.
    minor_axis: FloatArray
    #: ``(T, 3) float``: the major axis in positional space, length ``sqrt(l0)``.
    major_axis_positional: FloatArray
    #: ``(T, 3) float``: the minor axis in positional space, length ``sqrt(l1)``.
    minor_axis_positional: FloatArray
    #: ``(T,) bool``: the division-free isotropy test of Eq. 16–17 passed.
    isotropic: NDArray[np.bool_]
    #: ``(T,) bool``: ``Δ < 0``, the UV layout is mirrored.
    mirrored: NDArray[np.bool_]
    #: ``(T,) uint8``: SPEC §6 status (see ``STATUS_*``).
    status: NDArray[np.uint8]

    def __len__(self) -> int:
        return int(self.status.shape[0])


def analyze(
    positions: ArrayLike,
    uvs: ArrayLike,
    indices: Optional[ArrayLike] = None,
    *,
    tol: float = ISOTROPY_TOLERANCE,
    threads: Optional[int] = None,
) -> Analysis:
    """The plane metric, eigenvalues, axes and every rule's ``b/a`` per triangle.

    Parameters
    ----------
    positions, uvs, indices, threads
        As for :func:`frames`.
    tol : float
        Relative tolerance of the isotropy test (Eq. 16–17).

    Returns
    -------
    Analysis
        A frozen dataclass of ``(T,)`` (axes ``(T, 2)``/``(T, 3)``) arrays.

    Examples
    --------
    >>> import texspace
    >>> a = texspace.analyze([[0, 0, 0], [2, 0, 0], [0, 1, 0]], [[0, 0], [1, 0], [0, 1]])
    >>> a.l0, a.l1, a.anisotropy
    (array([4.]), array([1.]), array([2.]))
    >>> a.normal_scales.harmonic.round(4), a.normal_scales["geometric"].round(4)
    (array([1.3333]), array([1.4142]))
    >>> a.isotropic, a.mirrored, a.status
    (array([False]), array([False]), array([0], dtype=uint8))
    """
    p, c, ix, _t = _mesh(positions, uvs, indices)
    tolerance = _number(tol, "tol", "a finite number >= 0")
    n = _threads(threads)
    d = _native.analyze(p, c, ix, tolerance, n)
    scales = NormalScales(**{r: d.pop("scale_" + r) for r in RULES})
    return Analysis(normal_scales=scales, **d)
