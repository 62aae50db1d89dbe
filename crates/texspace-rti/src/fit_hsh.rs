//! Fitting hemispherical harmonics (orders 2, 3, 4) to photographs, into an
//! HSH `.rti`.

use std::path::Path;

use image::Rgb32FImage;

use crate::basis::{Basis, HSH_TERMS};
use crate::error::{Result, RtiError};
use crate::fit::{check_photographs, BasisSolver};
use crate::lp::{read_lp_with, read_photographs};
use crate::rti::{Rti, RTI_HSH_BASIS_TYPE};
use crate::untrusted::{try_zeroed, Limits};

/// Fits an HSH of `order` (2, 3 or 4: 4, 9 or 16 terms) to photographs by
/// per-texel, per-channel linear least squares and quantises it to the
/// `.rti` layout.
///
/// The coefficients are in the photographs' 0..1 units (RTIViewer's
/// convention). Quantisation: for each term `k`, over all texels and
/// bands, `bias_k` is the smallest fitted value and `scale_k` the range
/// (0 when the range is empty), `byte = round(255 · (a − bias_k) /
/// scale_k)`; every reconstructed coefficient is within `scale_k / 510` of
/// the fitted one.
///
/// `lights`: one direction per image (normalised here), at least `order²`
/// and not degenerate for the basis; lights below the horizon are used
/// with the basis's θ clamp. `images`: RGB in 0..=1, all the same size.
pub fn fit_hsh(lights: &[[f32; 3]], images: &[Rgb32FImage], order: u32) -> Result<Rti> {
    let basis = Basis::hsh(order).ok_or_else(|| {
        RtiError::Fit(format!(
            "HSH order {order}: supported orders are 2, 3 and 4"
        ))
    })?;
    let (w, h) = check_photographs(lights, images)?;
    let solver = BasisSolver::new(basis, lights)?;
    let nt = basis.len();
    let n = w as usize * h as usize;
    let mem = Path::new("<memory>");
    let mut fitted: Vec<f32> = try_zeroed(n * 3 * nt, mem, "the fitted coefficients")?;
    let raws: Vec<&[f32]> = images.iter().map(|im| im.as_raw().as_slice()).collect();
    let mut samples = vec![0f32; raws.len()];
    let mut a = [0f64; HSH_TERMS];
    for t in 0..n {
        for c in 0..3 {
            for (s, r) in samples.iter_mut().zip(&raws) {
                *s = r[t * 3 + c];
            }
            solver.solve(&samples, &mut a);
            let o = (t * 3 + c) * nt;
            for k in 0..nt {
                fitted[o + k] = a[k] as f32;
            }
        }
    }
    let mut scale = vec![0f32; nt];
    let mut bias = vec![0f32; nt];
    for k in 0..nt {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for chunk in fitted.chunks_exact(nt) {
            lo = lo.min(chunk[k]);
            hi = hi.max(chunk[k]);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(RtiError::Fit("fitted coefficients are not finite".into()));
        }
        bias[k] = lo;
        scale[k] = hi - lo;
    }
    let mut coefficients: Vec<u8> = try_zeroed(n * 3 * nt, mem, "the coefficients")?;
    for (i, (q, &a)) in coefficients.iter_mut().zip(&fitted).enumerate() {
        let k = i % nt;
        if scale[k] > 0.0 {
            *q = (255.0 * (a - bias[k]) / scale[k]).round().clamp(0.0, 255.0) as u8;
        }
    }
    Ok(Rti {
        width: w,
        height: h,
        order,
        basis_type: RTI_HSH_BASIS_TYPE,
        scale,
        bias,
        coefficients,
        comments: vec![format!(" fitted by texspace {}", env!("CARGO_PKG_VERSION"))],
    })
}

/// Reads a `.lp` file and its photographs within [`Limits::from_env`] and
/// fits an HSH with [`fit_hsh`] (see [`read_lp_with`] and
/// [`read_photographs`] for what is refused).
pub fn fit_hsh_from_lp(lp: impl AsRef<Path>, order: u32) -> Result<Rti> {
    let lp = lp.as_ref();
    let limits = Limits::from_env_for(lp)?;
    let entries = read_lp_with(lp, &limits)?;
    let images = read_photographs(lp, &entries, &limits)?;
    let lights: Vec<[f32; 3]> = entries.iter().map(|e| e.light).collect();
    fit_hsh(&lights, &images, order)
}
