//! SIMD lanes for the batch drivers.
//!
//! The per-triangle kernel ([`crate::kernel`]) is generic over
//! [`Scalar`](crate::Scalar); this module instantiates it on an 8-lane `f32` vector
//! (`F32x8`, AVX2 through `core::arch`) and a 16-lane one (`F32x16`,
//! AVX-512F/DQ) and runs it on a structure-of-arrays tile of eight or
//! sixteen triangles: each tile's corners are
//! gathered once into lane order, the whole Table 1 sequence (guards
//! included) runs lane-wise, and the results are transposed back into the
//! caller's row-major `(T, 3, 3)` / `(T, N, 3)` layout. Lanes whose status is
//! not OK (rare) are recomputed by the scalar per-triangle entry points, which
//! supply the documented [`fallback_matrix`](crate::fallback_matrix).
//!
//! The lane type is chosen at run time ([`Backend::Auto`]): AVX-512 when the
//! CPU has it, else AVX2, else the portable scalar path (other
//! architectures, `f64` meshes). All give bit-for-bit the same result: the
//! lanes use the same
//! IEEE-754 operations in the same order (`vaddps`, `vmulps`, `vdivps`,
//! `vsqrtps` are correctly rounded like their scalar forms; no FMA, no
//! approximate reciprocals), and the tests check it.
//!
//! This is the only module of the crate with `unsafe` code: the intrinsics,
//! and pointer casts between `S` and `f32` guarded by a `TypeId` check.

use crate::frame::{FrameOptions, LightStrategy};
use crate::scalar::Real;
use crate::view::{BatchError, MeshView, Summary};
use core::any::TypeId;

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(target_arch = "x86_64")]
mod tile;

/// Which implementation a batch driver runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Backend {
    /// The fastest one this CPU supports for the element type (AVX2 for
    /// `f32` on x86-64 when detected, otherwise scalar).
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
}

impl Backend {
    /// A short name for reports (`auto`, `scalar`, `avx2`, `avx512`).
    pub fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Scalar => "scalar",
            Backend::Avx2 => "avx2",
            Backend::Avx512 => "avx512",
        }
    }

    /// Every backend that names one implementation (not `Auto`).
    pub const ALL: [Backend; 3] = [Backend::Scalar, Backend::Avx2, Backend::Avx512];
}

impl core::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "auto" => Ok(Backend::Auto),
            "scalar" => Ok(Backend::Scalar),
            "avx2" | "simd" => Ok(Backend::Avx2),
            "avx512" => Ok(Backend::Avx512),
            other => Err(format!(
                "unknown backend {other:?}: expected auto, scalar, avx2 or avx512"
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

/// True when `b` can run element type `S` on this CPU (`Auto` always can).
pub fn available<S: Real>(b: Backend) -> bool {
    match b {
        Backend::Auto | Backend::Scalar => true,
        Backend::Avx2 => is_f32::<S>() && avx2_available(),
        Backend::Avx512 => is_f32::<S>() && avx512_available(),
    }
}

/// The backend [`Backend::Auto`] picks for element type `S` on this CPU
/// (never `Auto`): AVX-512, else AVX2, else scalar.
pub fn resolve<S: Real>(b: Backend) -> Result<Backend, BatchError> {
    match b {
        Backend::Auto => Ok([Backend::Avx512, Backend::Avx2]
            .into_iter()
            .find(|&b| available::<S>(b))
            .unwrap_or(Backend::Scalar)),
        b if available::<S>(b) => Ok(b),
        b => {
            let what = if b == Backend::Avx2 { "AVX2" } else { "AVX-512" };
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
/// `backend` (AVX2 or AVX-512). The caller has checked the lengths and
/// resolved the backend.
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
    #[cfg(target_arch = "x86_64")]
    {
        assert!(out.len() == status.len());
        if backend == Backend::Avx512 {
            assert!(avx512_available());
            // SAFETY: AVX-512F/DQ and AVX2 are available (checked above).
            return unsafe { avx512::frames_chunk(stream, mesh, first, fo, out, status) };
        }
        assert!(backend == Backend::Avx2 && avx2_available());
        // SAFETY: AVX2 is available (checked above).
        unsafe { avx2::frames_chunk(stream, mesh, first, fo, out, status) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (backend, stream, mesh, first, fo, out, status);
        unreachable!("the AVX2 backend is only resolved on x86-64")
    }
}

/// Light directions of triangles `first .. first + status.len()` on the
/// lanes of `backend` (AVX2 or AVX-512). `list` are directions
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
    #[cfg(target_arch = "x86_64")]
    {
        assert!(out.len() == status.len() * list.len());
        if backend == Backend::Avx512 {
            assert!(avx512_available());
            // SAFETY: AVX-512F/DQ and AVX2 are available (checked above).
            return unsafe {
                avx512::lights_chunk(stream, mesh, first, fo, list, point, strategy, out, status)
            };
        }
        assert!(backend == Backend::Avx2 && avx2_available());
        // SAFETY: AVX2 is available (checked above).
        unsafe { avx2::lights_chunk(stream, mesh, first, fo, list, point, strategy, out, status) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (backend, stream, mesh, first, fo, list, point, strategy, out, status);
        unreachable!("the AVX2 backend is only resolved on x86-64")
    }
}
