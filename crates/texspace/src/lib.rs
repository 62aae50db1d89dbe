//! # texspace
//!
//! The transformation between a triangle's positional space and its texture
//! space, after K. Wu, *The Transformation between Positional Space and
//! Texture Space*, HP Labs report HPL-1999-103 (1999), and its use to carry
//! light and view directions into texture space.
//!
//! Conventions (fixed, shared by every front end):
//! * edges `d0 = c1 − c0`, `d1 = c2 − c1`, `q0 = p1 − p0`, `q1 = p2 − p1` (Eq. 2);
//! * `n = q0 × q1`; `Δ = d_s0·d_t1 − d_s1·d_t0` (Eq. 13), signed;
//! * the positional normal always maps to `+u`: a mirrored UV layout
//!   (`Δ < 0`) gives a matrix with negative determinant;
//! * matrices are row-major; a direction transforms as `L'' = M·L`.
//!
//! The per-triangle computation ([`kernel`]) is written once over the
//! [`Scalar`] trait and instantiated for `f32`, `f64` and the
//! operation-counting [`count::Counted`], which reproduces the paper's
//! Table 1. [`texture_frame`] and [`texture_lights`] are the per-triangle
//! entry points; [`batch`] runs whole meshes on threads; [`analysis`] gives
//! the plane metric, eigenvalues, axes and every rule's `b/a`; [`affine`]
//! the 4×4 forms; [`reference`](mod@reference) the paper's general 4×4 formulation.
//!
//! ```
//! use texspace::{texture_frame, FrameOptions, NormalScale};
//! // SPEC §9: the texture is stretched 2× along x.
//! let p = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
//! let c = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
//! let opts = FrameOptions { rule: NormalScale::Upper, ..Default::default() };
//! let f = texture_frame::<f64>(&p, &c, &opts);
//! assert_eq!(f.matrix, [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 2.0]]);
//! ```

// `unsafe` is confined to `simd` (the AVX2 intrinsics, chosen at run time),
// to one pointer of the per-vertex driver (`vertex_reduce::States`: each
// thread writes only the key states its part owns), to the driver's key
// states, which stay uninitialised until a key's first corner writes one
// whole (`vertex_fast::add`, and the read in `vertex_reduce::write_vertices`,
// both behind the key's `SEEN` flag), and to the call of the per-vertex
// records' AVX2 instance (`vertex_records::reduce`, after the CPU is
// checked).
#![deny(unsafe_code)]
#![warn(missing_docs)]

pub mod affine;
mod adjacency;
pub mod analysis;
pub mod batch;
pub mod count;
mod fan;
mod frame;
pub mod kernel;
mod par;
pub mod reference;
mod rule;
pub mod scalar;
#[allow(unsafe_code)]
pub mod simd;
pub mod vertex;
mod vertex_fans;
mod vertex_fast;
mod vertex_records;
mod vertex_reduce;
mod view;

pub use analysis::{analyze, analyze_scales, is_isotropic, BindingScales, NormalScales, TriangleAnalysis, ISOTROPY_TOLERANCE};
pub use batch::{BatchError, BatchOptions, Lights, MeshView, Stores, Summary};
pub use frame::{
    fallback_matrix, identity, texture_frame, texture_lights, texture_lights_with, Frame,
    FrameOptions, LightStrategy, Mode, Status,
};
pub use rule::{NormalScale, ParseRuleError};
pub use scalar::{Real, Scalar};
pub use simd::Backend;
pub use vertex::{VConvention, VertexFrames, VertexStatus};
