//! SIMD lanes for the batch drivers.
//!
//! The per-triangle kernel ([`crate::kernel`]) is generic over
//! [`Scalar`](crate::Scalar); this module instantiates it on `f32` lane
//! vectors and runs it on a structure-of-arrays tile of as many triangles
//! as there are lanes: each tile's corners are gathered once into lane
//! order, the whole Table 1 sequence (guards included) runs lane-wise, and
//! the results are transposed back into the caller's row-major
//! `(T, 3, 3)` / `(T, N, 3)` layout. Lanes whose status is not OK (rare)
//! are recomputed by the scalar per-triangle entry points, which supply
//! the documented [`fallback_matrix`](crate::fallback_matrix).
//!
//! One small module per lane type, and one for what they share:
//!
//! * `tile` — the tile logic every width shares (statuses from lane bits,
//!   the checked gather, the scalar recomputation, streaming heads) and the
//!   generic drivers for lane types that bring only loads, stores and mask
//!   bits;
//! * `avx2` — 8 lanes (`F32x8`, AVX2), with its own register gather,
//!   transposes and streaming stores;
//! * `avx512` — 16 lanes (`F32x16`, AVX-512F/DQ), likewise;
//! * `neon` — 4 lanes (`float32x4_t`, AArch64), on the generic drivers;
//! * `simd128` — 4 lanes (`v128`, wasm32 built with `simd128`), on the
//!   generic drivers.
//!
//! The lane type is chosen at run time ([`Backend::Auto`]): AVX-512 when the
//! CPU has it, else AVX2; NEON on AArch64; SIMD128 in a wasm build with
//! that feature; else the portable scalar path (`f64` meshes, other
//! targets). All give bit-for-bit the same result: the lanes use the same
//! IEEE-754 operations in the same order (`vaddps`, `vmulps`, `vdivps`,
//! `vsqrtps` and their NEON and wasm forms are correctly rounded like the
//! scalar ones; no FMA, no approximate reciprocals), and the tests check
//! it (`tests/simd.rs`; under `qemu-aarch64` by `tests.d/arm.sh`).
//!
//! This is the only module of the crate with `unsafe` code: the intrinsics,
//! and pointer casts between `S` and `f32` guarded by a `TypeId` check.

use crate::frame::{FrameOptions, LightStrategy};
use crate::scalar::Real;
use crate::view::{BatchError, MeshView, Summary};
use core::any::TypeId;

/// `[f(0), f(1), f(2), f(3)]`, written out (an array `map` may stay out
/// of line): the 4-lane register gathers.
#[cfg(any(
    all(target_arch = "aarch64", target_feature = "neon"),
    all(target_arch = "wasm32", target_feature = "simd128")
))]
macro_rules! quad {
    (|$j:ident| $e:expr) => {
        [
            {
                let $j = 0;
                $e
            },
            {
                let $j = 1;
                $e
            },
            {
                let $j = 2;
                $e
            },
            {
                let $j = 3;
                $e
            },
        ]
    };
}

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
mod neon;
#[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
mod simd128;
#[cfg(any(
    target_arch = "x86_64",
    all(target_arch = "aarch64", target_feature = "neon"),
    all(target_arch = "wasm32", target_feature = "simd128")
))]
mod tile;

/// Which implementation a batch driver runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The fastest one this CPU supports for the element type (for `f32`:
    /// AVX-512, else AVX2 on x86-64; NEON on AArch64; SIMD128 in a wasm
    /// build with it; otherwise scalar).
    #[default]
    Auto,
    /// The portable scalar kernel, one triangle at a time.
    Scalar,
    /// Eight `f32` triangles per AVX2 vector. An error if the CPU lacks
    /// AVX2 or the element type is not `f32`.
    Avx2,
    /// Sixteen `f32` triangles per AVX-512 vector (AVX-512F and DQ). An
    /// error if the CPU lacks them or the element type is not `f32`.
    Avx512,
    /// Four `f32` triangles per AArch64 NEON vector. An error on other
    /// architectures or when the element type is not `f32`.
    Neon,
    /// Four `f32` triangles per WebAssembly SIMD128 vector. An error unless
    /// this is a wasm32 build with `simd128` enabled and the element type
    /// is `f32`.
    Simd128,
}

impl Backend {
    /// A short name for reports (`auto`, `scalar`, `avx2`, `avx512`,
    /// `neon`, `simd128`).
    pub fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Scalar => "scalar",
            Backend::Avx2 => "avx2",
            Backend::Avx512 => "avx512",
            Backend::Neon => "neon",
            Backend::Simd128 => "simd128",
        }
    }

    /// The instruction set, for messages.
    fn label(self) -> &'static str {
        match self {
            Backend::Avx2 => "AVX2",
            Backend::Avx512 => "AVX-512",
            Backend::Neon => "NEON",
            Backend::Simd128 => "WebAssembly SIMD128",
            Backend::Auto | Backend::Scalar => "scalar",
        }
    }

    /// Every backend that names one implementation (not `Auto`).
    pub const ALL: [Backend; 5] =
        [Backend::Scalar, Backend::Avx2, Backend::Avx512, Backend::Neon, Backend::Simd128];
}

impl core::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Backend::Auto),
            "scalar" => Ok(Backend::Scalar),
            "avx2" | "simd" => Ok(Backend::Avx2),
            "avx512" => Ok(Backend::Avx512),
            "neon" => Ok(Backend::Neon),
            "simd128" => Ok(Backend::Simd128),
            other => Err(format!(
                "unknown backend {other:?}: expected auto, scalar, avx2, avx512, neon or simd128"
            )),
        }
    }
}

/// True when this CPU can run the AVX2 lanes.
pub fn avx2_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// True when this CPU can run the AVX-512 lanes (AVX-512F and DQ, and AVX2
/// and POPCNT for the tails and the counts).
pub fn avx512_available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx512f")
            && std::is_x86_feature_detected!("avx512dq")
            && std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("popcnt")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// True when this build runs the NEON lanes (AArch64, where NEON is part
/// of the target).
pub fn neon_available() -> bool {
    cfg!(all(target_arch = "aarch64", target_feature = "neon"))
}

/// True when this build runs the SIMD128 lanes (wasm32 compiled with
/// `-C target-feature=+simd128`; an engine without SIMD128 refuses to load
/// such a module at all, so there is nothing to detect at run time).
pub fn simd128_available() -> bool {
    cfg!(all(target_arch = "wasm32", target_feature = "simd128"))
}

/// True when `b` can run element type `S` on this CPU (`Auto` always can).
pub fn available<S: Real>(b: Backend) -> bool {
    match b {
        Backend::Auto | Backend::Scalar => true,
        Backend::Avx2 => is_f32::<S>() && avx2_available(),
        Backend::Avx512 => is_f32::<S>() && avx512_available(),
        Backend::Neon => is_f32::<S>() && neon_available(),
        Backend::Simd128 => is_f32::<S>() && simd128_available(),
    }
}

/// The backend [`Backend::Auto`] picks for element type `S` on this CPU
/// (never `Auto`): AVX-512, else AVX2, else NEON, else SIMD128, else scalar.
pub fn resolve<S: Real>(b: Backend) -> Result<Backend, BatchError> {
    match b {
        Backend::Auto => Ok([Backend::Avx512, Backend::Avx2, Backend::Neon, Backend::Simd128]
            .into_iter()
            .find(|&b| available::<S>(b))
            .unwrap_or(Backend::Scalar)),
        b if available::<S>(b) => Ok(b),
        b => {
            let what = b.label();
            Err(BatchError::BadParameter(if is_f32::<S>() {
                format!("the {what} backend was requested but this CPU does not have {what}")
            } else {
                format!("the {what} backend runs f32 only, not {}", S::NAME)
            }))
        }
    }
}

/// The lane count of a backend (1 for scalar).
pub fn lanes(b: Backend) -> usize {
    match b {
        Backend::Avx2 => 8,
        Backend::Avx512 => 16,
        Backend::Neon | Backend::Simd128 => 4,
        _ => 1,
    }
}

fn is_f32<S: 'static>() -> bool {
    TypeId::of::<S>() == TypeId::of::<f32>()
}

/// `mesh` as an `f32` mesh, when `S` is `f32`.
pub(crate) fn mesh_f32<'a, S: Real>(m: &MeshView<'a, S>) -> Option<MeshView<'a, f32>> {
    if !is_f32::<S>() {
        return None;
    }
    // SAFETY: S is f32 (same TypeId), so [S; k] and [f32; k] are the same type.
    unsafe {
        Some(MeshView {
            positions: core::slice::from_raw_parts(m.positions.as_ptr().cast(), m.positions.len()),
            uvs: core::slice::from_raw_parts(m.uvs.as_ptr().cast(), m.uvs.len()),
            indices: m.indices,
        })
    }
}

/// A slice of `[S; 3]`-shaped items reinterpreted as `f32`, when `S` is `f32`.
pub(crate) fn slice_f32_mut<S: Real, A, B>(s: &mut [A]) -> Option<&mut [B]> {
    if !is_f32::<S>() || core::mem::size_of::<A>() != core::mem::size_of::<B>() {
        return None;
    }
    // SAFETY: only called with A = X<S>, B = X<f32> for an array shape X;
    // S is f32, so A and B are the same type.
    unsafe {
        Some(core::slice::from_raw_parts_mut(
            s.as_mut_ptr().cast(),
            s.len(),
        ))
    }
}

/// A slice reinterpreted as `f32`, when `S` is `f32`.
pub(crate) fn slice_f32<S: Real, A, B>(s: &[A]) -> Option<&[B]> {
    if !is_f32::<S>() || core::mem::size_of::<A>() != core::mem::size_of::<B>() {
        return None;
    }
    // SAFETY: as `slice_f32_mut`.
    unsafe { Some(core::slice::from_raw_parts(s.as_ptr().cast(), s.len())) }
}

/// Frames of triangles `first .. first + out.len()` on the lanes of
/// `backend` (not `Auto` or `Scalar`). The caller has checked the lengths
/// and resolved the backend.
#[allow(clippy::too_many_arguments)]
pub(crate) fn frames_chunk(
    backend: Backend,
    stream: bool,
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    out: &mut [[[f32; 3]; 3]],
    status: &mut [crate::Status],
) -> Result<Summary, BatchError> {
    assert!(out.len() == status.len());
    match backend {
        #[cfg(target_arch = "x86_64")]
        Backend::Avx512 => {
            assert!(avx512_available());
            // SAFETY: AVX-512F/DQ and AVX2 are available (checked above).
            unsafe { avx512::frames_chunk(stream, mesh, first, fo, out, status) }
        }
        #[cfg(target_arch = "x86_64")]
        Backend::Avx2 => {
            assert!(avx2_available());
            // SAFETY: AVX2 is available (checked above).
            unsafe { avx2::frames_chunk(stream, mesh, first, fo, out, status) }
        }
        #[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
        Backend::Neon => tile::frames_tiles::<neon::F32x4, 4>(mesh, first, fo, out, status),
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        Backend::Simd128 => tile::frames_tiles::<simd128::F32x4, 4>(mesh, first, fo, out, status),
        b => {
            let _ = (stream, mesh, first, fo);
            unreachable!("the {} backend is not resolved on this target", b.name())
        }
    }
}

/// Light directions of triangles `first .. first + status.len()` on the
/// lanes of `backend` (not `Auto` or `Scalar`). `list` are directions
/// (`point == false`) or positions; `out` has `status.len() · list.len()`
/// entries. Lengths and lights checked by the caller.
#[allow(clippy::too_many_arguments)]
pub(crate) fn lights_chunk(
    backend: Backend,
    stream: bool,
    mesh: &MeshView<f32>,
    first: usize,
    fo: &FrameOptions,
    list: &[[f32; 3]],
    point: bool,
    strategy: LightStrategy,
    out: &mut [[f32; 3]],
    status: &mut [crate::Status],
) -> Result<Summary, BatchError> {
    assert!(out.len() == status.len() * list.len());
    match backend {
        #[cfg(target_arch = "x86_64")]
        Backend::Avx512 => {
            assert!(avx512_available());
            // SAFETY: AVX-512F/DQ and AVX2 are available (checked above).
            unsafe { avx512::lights_chunk(stream, mesh, first, fo, list, point, strategy, out, status) }
        }
        #[cfg(target_arch = "x86_64")]
        Backend::Avx2 => {
            assert!(avx2_available());
            // SAFETY: AVX2 is available (checked above).
            unsafe { avx2::lights_chunk(stream, mesh, first, fo, list, point, strategy, out, status) }
        }
        #[cfg(all(target_arch = "aarch64", target_feature = "neon"))]
        Backend::Neon => {
            tile::lights_tiles::<neon::F32x4, 4>(mesh, first, fo, list, point, strategy, out, status)
        }
        #[cfg(all(target_arch = "wasm32", target_feature = "simd128"))]
        Backend::Simd128 => {
            tile::lights_tiles::<simd128::F32x4, 4>(mesh, first, fo, list, point, strategy, out, status)
        }
        b => {
            let _ = (stream, mesh, first, fo, list, point, strategy);
            unreachable!("the {} backend is not resolved on this target", b.name())
        }
    }
}
