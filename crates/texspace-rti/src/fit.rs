//! Fitting a PTM to photographs taken under known light directions, and
//! the least-squares operator every basis's fitting shares.

// Small dense linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use std::path::Path;

use image::Rgb32FImage;

use crate::basis::Basis;
use crate::error::{Result, RtiError};
use crate::lp::{read_lp_with, read_photographs};
use crate::ptm::{Ptm, PtmColor, PtmFormat};
use crate::untrusted::Limits;

/// The linear least-squares operator of a light basis for a fixed set of
/// light directions: `M = (AᵀA)⁻¹Aᵀ`, `A` having one row of basis values
/// ([`Basis::weights`]) per light. The normal equations are solved once
/// (Cholesky, in `f64`); [`BasisSolver::solve`] is then an `n × lights`
/// product per texel.
#[derive(Debug, Clone)]
pub struct BasisSolver {
    basis: Basis,
    /// `m[j · n + k]` = `M[k][j]`: the weight of sample `j` in coefficient `k`.
    m: Vec<f64>,
}

impl BasisSolver {
    /// Builds the operator.
    ///
    /// `lights`: at least as many directions as the basis has terms
    /// (normalised here). Fails if they do not determine the coefficients
    /// (`AᵀA` singular or nearly so), or one is zero or not finite.
    pub fn new(basis: Basis, lights: &[[f32; 3]]) -> Result<Self> {
        let n = basis.len();
        let name = match basis.hsh_order() {
            None => "a PTM".to_string(),
            Some(o) => format!("an order-{o} HSH"),
        };
        if lights.len() < n {
            return Err(RtiError::Fit(format!(
                "{} light directions; {name} needs at least {n}",
                lights.len()
            )));
        }
        let mut rows = Vec::with_capacity(lights.len() * n);
        for l in lights {
            match crate::lp::normalise_safely(*l) {
                Some(d) if l.iter().all(|c| c.is_finite()) => {
                    rows.extend(basis.weights(d)[..n].iter().map(|&w| w as f64))
                }
                _ => {
                    return Err(RtiError::Fit(
                        "a light direction is zero or not finite".into(),
                    ))
                }
            }
        }
        let mut g = vec![0f64; n * n];
        for r in rows.chunks_exact(n) {
            for i in 0..n {
                for j in 0..n {
                    g[i * n + j] += r[i] * r[j];
                }
            }
        }
        let l = cholesky(&g, n).ok_or_else(|| {
            RtiError::Fit(format!(
                "light directions are degenerate for {name}: the normal equations are singular"
            ))
        })?;
        let mut m = Vec::with_capacity(rows.len());
        for r in rows.chunks_exact(n) {
            m.extend(cholesky_solve(&l, r, n));
        }
        Ok(BasisSolver { basis, m })
    }

    /// The basis fitted.
    pub fn basis(&self) -> Basis {
        self.basis
    }

    /// Number of light directions (samples per texel).
    pub fn len(&self) -> usize {
        self.m.len() / self.basis.len()
    }

    /// Always false: a solver has at least one light.
    pub fn is_empty(&self) -> bool {
        self.m.is_empty()
    }

    /// Least-squares coefficients for one texel into `out` (its first
    /// [`Basis::len`] entries).
    ///
    /// `samples`: one value per light, in the order given to [`Self::new`].
    /// Panics if its length differs from [`Self::len`] or `out` is shorter
    /// than the basis.
    pub fn solve(&self, samples: &[f32], out: &mut [f64]) {
        let n = self.basis.len();
        assert_eq!(samples.len(), self.len());
        let out = &mut out[..n];
        out.fill(0.0);
        for (row, &b) in self.m.chunks_exact(n).zip(samples) {
            for k in 0..n {
                out[k] += row[k] * b as f64;
            }
        }
    }
}

/// [`BasisSolver`] for the PTM biquadratic `[lu², lv², lu·lv, lu, lv, 1]`.
#[derive(Debug, Clone)]
pub struct PtmSolver(BasisSolver);

impl PtmSolver {
    /// Builds the operator.
    ///
    /// `lights`: at least six directions (normalised here; `lu`, `lv` are
    /// their first two components). Fails if they do not determine the six
    /// coefficients (`AᵀA` singular or nearly so).
    pub fn new(lights: &[[f32; 3]]) -> Result<Self> {
        BasisSolver::new(Basis::Ptm, lights).map(PtmSolver)
    }

    /// Number of light directions (samples per texel).
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Always false: a solver has at least six lights.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Least-squares coefficients `a0..a5` for one texel.
    ///
    /// `samples`: one value per light, in the order given to [`Self::new`].
    /// Panics if its length differs from [`Self::len`].
    pub fn solve(&self, samples: &[f32]) -> [f64; 6] {
        let mut a = [0f64; 6];
        self.0.solve(samples, &mut a);
        a
    }

    /// `Σ_j |M[k][j]|` per coefficient: if every sample is off by at most
    /// `e`, coefficient `k` is off by at most `e ·` this.
    pub fn noise_gain(&self) -> [f64; 6] {
        let mut g = [0f64; 6];
        for row in self.0.m.chunks_exact(6) {
            for k in 0..6 {
                g[k] += row[k].abs();
            }
        }
        g
    }
}

/// Lower-triangular `L` with `L·Lᵀ = g` (`n × n`, row-major), or `None`
/// when `g` is not safely positive definite.
fn cholesky(g: &[f64], n: usize) -> Option<Vec<f64>> {
    let mut l = vec![0f64; n * n];
    let max_diag = (0..n).map(|i| g[i * n + i]).fold(0.0, f64::max);
    for i in 0..n {
        for j in 0..=i {
            let mut s = g[i * n + j];
            for k in 0..j {
                s -= l[i * n + k] * l[j * n + k];
            }
            if i == j {
                if s.is_nan() || s <= 1e-10 * max_diag {
                    return None;
                }
                l[i * n + i] = s.sqrt();
            } else {
                l[i * n + j] = s / l[j * n + j];
            }
        }
    }
    Some(l)
}

fn cholesky_solve(l: &[f64], b: &[f64], n: usize) -> Vec<f64> {
    let mut y = vec![0f64; n];
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i * n + k] * y[k];
        }
        y[i] = s / l[i * n + i];
    }
    let mut x = vec![0f64; n];
    for i in (0..n).rev() {
        let mut s = y[i];
        for k in i + 1..n {
            s -= l[k * n + i] * x[k];
        }
        x[i] = s / l[i * n + i];
    }
    x
}

/// Checks that `lights` and `images` pair up and the images share one
/// non-empty size; returns it.
pub(crate) fn check_photographs(lights: &[[f32; 3]], images: &[Rgb32FImage]) -> Result<(u32, u32)> {
    if lights.len() != images.len() {
        return Err(RtiError::Fit(format!(
            "{} light directions for {} images",
            lights.len(),
            images.len()
        )));
    }
    let Some(first) = images.first() else {
        return Err(RtiError::Fit("no photographs".into()));
    };
    let (w, h) = first.dimensions();
    if w == 0 || h == 0 {
        return Err(RtiError::Fit("images are empty".into()));
    }
    if let Some((j, im)) = images
        .iter()
        .enumerate()
        .find(|(_, im)| im.dimensions() != (w, h))
    {
        return Err(RtiError::Fit(format!(
            "image {j} is {}×{}, image 0 is {w}×{h}",
            im.width(),
            im.height()
        )));
    }
    Ok((w, h))
}

/// Fits a PTM to photographs by per-texel linear least squares and quantises
/// it to 8 bits.
///
/// * RGB: one biquadratic per channel, fitted to the channel value.
/// * LRGB: the luminance `Y = max(r, g, b)` of each photograph is fitted
///   (the maximum keeps the normalised colour within 0..=1 so it fits a
///   byte), and the texel colour is `Σ_j pixel_j / Σ_j Y_j` per channel
///   (the least-squares colour for a fixed luminance shape), stored as
///   `round(255·c)`. A texel black in every photograph gets colour 0.
///
/// Coefficients are in the file's units (`a_i` for intensities 0..255).
/// Quantisation: for each coefficient `i`, over all texels (and channels),
/// the range `[lo, hi]` of the fitted values widened to include 0, then
/// `scale_i = (hi − lo)/254` (1 when the range is empty) and
/// `bias_i = round(−lo/scale_i)` (in 0..=254), and
/// `raw = clamp(round(a/scale_i + bias_i), 0, 255)`. The margin of one step
/// means no value is clamped, so every reconstructed coefficient is within
/// `scale_i / 2` of the fitted one.
///
/// `lights`: one direction per image (normalised here), at least six, not
/// degenerate. `images`: RGB in 0..=1, all the same size. `color`: the
/// colour model to produce. The result's `format` is the uncompressed one.
pub fn fit_ptm(lights: &[[f32; 3]], images: &[Rgb32FImage], color: PtmColor) -> Result<Ptm> {
    let (w, h) = check_photographs(lights, images)?;
    let solver = PtmSolver::new(lights)?;
    let n = w as usize * h as usize;
    let raws: Vec<&[f32]> = images.iter().map(|im| im.as_raw().as_slice()).collect();
    let nl = raws.len();
    let nch = if color == PtmColor::Rgb { 3 } else { 1 };
    let mut fitted = vec![0f32; n * nch * 6];
    let mut rgb = vec![0u8; if color == PtmColor::Lrgb { n * 3 } else { 0 }];
    let mut samples = vec![0f32; nl];
    for t in 0..n {
        match color {
            PtmColor::Rgb => {
                for c in 0..3 {
                    for (s, r) in samples.iter_mut().zip(&raws) {
                        *s = 255.0 * r[t * 3 + c];
                    }
                    let a = solver.solve(&samples);
                    for k in 0..6 {
                        fitted[(t * 3 + c) * 6 + k] = a[k] as f32;
                    }
                }
            }
            PtmColor::Lrgb => {
                let mut sum = [0f64; 3];
                let mut ysum = 0f64;
                for (s, r) in samples.iter_mut().zip(&raws) {
                    let p = &r[t * 3..t * 3 + 3];
                    let y = p[0].max(p[1]).max(p[2]);
                    *s = 255.0 * y;
                    ysum += y as f64;
                    for c in 0..3 {
                        sum[c] += p[c] as f64;
                    }
                }
                let a = solver.solve(&samples);
                for k in 0..6 {
                    fitted[t * 6 + k] = a[k] as f32;
                }
                for c in 0..3 {
                    let v = if ysum > 0.0 { sum[c] / ysum } else { 0.0 };
                    rgb[t * 3 + c] = (255.0 * v).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
    }
    let mut scale = [1f32; 6];
    let mut bias = [0i32; 6];
    for k in 0..6 {
        let (mut lo, mut hi) = (0f32, 0f32);
        for chunk in fitted.chunks_exact(6) {
            lo = lo.min(chunk[k]);
            hi = hi.max(chunk[k]);
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(RtiError::Fit("fitted coefficients are not finite".into()));
        }
        if hi > lo {
            scale[k] = (hi - lo) / 254.0;
            bias[k] = (-lo / scale[k]).round().clamp(0.0, 254.0) as i32;
        }
    }
    let coefficients = fitted
        .chunks_exact(6)
        .flat_map(|chunk| {
            (0..6).map(move |k| {
                (chunk[k] / scale[k] + bias[k] as f32)
                    .round()
                    .clamp(0.0, 255.0) as u8
            })
        })
        .collect();
    Ok(Ptm {
        width: w,
        height: h,
        color,
        scale,
        bias,
        coefficients,
        rgb,
        format: match color {
            PtmColor::Rgb => PtmFormat::Rgb,
            PtmColor::Lrgb => PtmFormat::Lrgb,
        },
        jpeg: None,
    })
}

/// Reads a `.lp` file and its photographs (any format the `image` crate is
/// built with here: PNG, JPEG) within [`Limits::from_env`] and fits a PTM
/// with [`fit_ptm`] (see [`read_lp_with`] and [`read_photographs`] for what
/// is refused).
///
/// `lp`: the `.lp` file. `color`: RGB or LRGB output. All photographs are
/// held in memory as `f32` RGB while fitting.
pub fn fit_ptm_from_lp(lp: impl AsRef<Path>, color: PtmColor) -> Result<Ptm> {
    let lp = lp.as_ref();
    let limits = Limits::from_env_for(lp)?;
    let entries = read_lp_with(lp, &limits)?;
    let images = read_photographs(lp, &entries, &limits)?;
    let lights: Vec<[f32; 3]> = entries.iter().map(|e| e.light).collect();
    fit_ptm(&lights, &images, color)
}
