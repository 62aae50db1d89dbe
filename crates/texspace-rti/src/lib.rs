//! Relightable textures for texspace: HP polynomial texture maps (`.ptm`),
//! the relight/OpenLIME web layout (PTM and hemispherical harmonics),
//! RTIViewer's HSH `.rti`, evaluation under a texture-space light, and
//! PTM and HSH fitting.
//!
//! The light that texspace moves into texture space (SPEC §7) is what
//! [`RelightableTexture::evaluate`] takes: a unit vector `(lu, lv, lw)` with
//! `lu` along the texture's `u` (image right), `lv` along `v` (image up) and
//! `lw` along the surface normal.
//!
//! * [`Ptm`]: read `PTM_FORMAT_RGB`, `PTM_FORMAT_LRGB`, `PTM_FORMAT_JPEG_RGB`,
//!   `PTM_FORMAT_JPEG_LRGB`; write the two uncompressed variants exactly
//!   and the two JPEG ones ([`PtmJpegOptions`]).
//! * [`Rti`]: read and write HSH `.rti` files, orders 2, 3, 4.
//! * [`RelightableTexture`]: one type for all sources, with
//!   [`evaluate`](RelightableTexture::evaluate),
//!   [`sample`](RelightableTexture::sample) and
//!   [`relight_image`](RelightableTexture::relight_image).
//! * [`refit_ptm`], [`refit_hsh`], [`relight_layout`], [`relit_difference`]:
//!   conversion between formats (approximating ones measured).
//! * [`fit_ptm`], [`fit_ptm_from_lp`], [`fit_hsh`], [`fit_hsh_from_lp`],
//!   [`read_lp`], [`PtmSolver`], [`BasisSolver`]: fitting.
//!
//! Errors are [`RtiError`]; malformed input gives an `Err`, never a panic.
//! Files from elsewhere are read within [`Limits`] (sizes checked before
//! allocating, referenced files only inside the referring file's folder):
//! see the `_with` readers and the README's "Relightable files you did not
//! make".

// `x % n == 0` kept over `is_multiple_of` (Rust 1.87) for the workspace's
// rust-version 1.75.
#![allow(clippy::manual_is_multiple_of)]

mod basis;
mod convert;
mod error;
mod fit;
mod fit_hsh;
mod lp;
mod ptm;
mod ptm_jpeg;
mod rti;
mod texture;
mod untrusted;

pub use basis::{hsh_weights, ptm_light_from_lu_lv, Basis, HSH_TERMS};
pub use convert::{
    check_lights, refit_hsh, refit_lights, refit_ptm, relight_layout, relit_difference,
};
pub use error::{Result, RtiError};
pub use fit::{fit_ptm, fit_ptm_from_lp, BasisSolver, PtmSolver};
pub use fit_hsh::{fit_hsh, fit_hsh_from_lp};
pub use lp::{photograph_dimensions, read_lp, read_lp_with, read_photographs, LpEntry};
pub use ptm::{Ptm, PtmColor, PtmFormat, PtmJpegHeader};
pub use ptm_jpeg::PtmJpegOptions;
pub use rti::{Rti, RTI_HSH_BASIS_TYPE, RTI_MAGIC};
pub use texture::{ColorModel, RelightableTexture};
pub use untrusted::{Limits, DEFAULT_MAX_PIXELS};
