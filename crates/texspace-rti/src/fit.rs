//! Fitting a PTM to photographs taken under known light directions.

// Small dense linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use std::path::Path;

use image::Rgb32FImage;

use crate::error::{Result, RtiError};
use crate::lp::{read_lp_with, read_photographs};
use crate::ptm::{Ptm, PtmColor, PtmFormat};
use crate::untrusted::Limits;

/// The linear least-squares operator of the PTM biquadratic for a fixed set
/// of light directions: `M = (AᵀA)⁻¹Aᵀ`, `A` having one row
/// `[lu², lv², lu·lv, lu, lv, 1]` per light. The normal equations are
/// solved once (Cholesky, in `f64`); [`PtmSolver::solve`] is then a 6×n
/// product per texel.
#[derive(Debug, Clone)]
pub struct PtmSolver {
    /// `m[j][k]` = `M[k][j]`: the weight of sample `j` in coefficient `k`.
    m: Vec<[f64; 6]>,
}

impl PtmSolver {
    /// Builds the operator.
    ///
    /// `lights`: at least six directions (normalised here; `lu`, `lv` are
    /// their first two components). Fails if they do not determine the six
    /// coefficients (`AᵀA` singular or nearly so).
    pub fn new(lights: &[[f32; 3]]) -> Result<Self> {
        if lights.len() < 6 {
            return Err(RtiError::Fit(format!(
                "{} light directions; a PTM needs at least 6",
                lights.len()
            )));
        }
        let rows: Vec<[f64; 6]> = lights
            .iter()
            .map(|l| {
                let (u, v) = match crate::lp::normalise_safely(*l) {
                    Some(d) if l.iter().all(|c| c.is_finite()) => (d[0] as f64, d[1] as f64),
                    _ => (f64::NAN, f64::NAN),
                };
                [u * u, v * v, u * v, u, v, 1.0]
            })
            .collect();
        if rows.iter().any(|r| r.iter().any(|x| !x.is_finite())) {
            return Err(RtiError::Fit(
                "a light direction is zero or not finite".into(),
            ));
        }
        let mut g = [[0f64; 6]; 6];
        for r in &rows {
            for i in 0..6 {
                for j in 0..6 {
                    g[i][j] += r[i] * r[j];
                }
            }
        }
        let l = cholesky(&g).ok_or_else(|| {
            RtiError::Fit(
                "light directions are degenerate: the normal equations are singular".into(),
            )
        })?;
        let m = rows.iter().map(|r| cholesky_solve(&l, r)).collect();
        Ok(PtmSolver { m })
    }

    /// Number of light directions (samples per texel).
    pub fn len(&self) -> usize {
        self.m.len()
    }

    /// Always false: a solver has at least six lights.
    pub fn is_empty(&self) -> bool {
        self.m.is_empty()
    }

    /// Least-squares coefficients `a0..a5` for one texel.
    ///
    /// `samples`: one value per light, in the order given to [`Self::new`].
    /// Panics if its length differs from [`Self::len`].
    pub fn solve(&self, samples: &[f32]) -> [f64; 6] {
        assert_eq!(samples.len(), self.m.len());
        let mut a = [0f64; 6];
        for (row, &b) in self.m.iter().zip(samples) {
            for k in 0..6 {
                a[k] += row[k] * b as f64;
            }
        }
        a
    }

    /// `Σ_j |M[k][j]|` per coefficient: if every sample is off by at most
    /// `e`, coefficient `k` is off by at most `e ·` this.
    pub fn noise_gain(&self) -> [f64; 6] {
        let mut g = [0f64; 6];
        for row in &self.m {
            for k in 0..6 {
                g[k] += row[k].abs();
            }
        }
        g
    }
}

fn cholesky(g: &[[f64; 6]; 6]) -> Option<[[f64; 6]; 6]> {
    let mut l = [[0f64; 6]; 6];
    let max_diag = (0..6).map(|i| g[i][i]).fold(0.0, f64::max);
    for i in 0..6 {
        for j in 0..=i {
            let mut s = g[i][j];
            for k in 0..j {
                s -= l[i][k] * l[j][k];
            }
            if i == j {
                if s.is_nan() || s <= 1e-10 * max_diag {
                    return None;
                }
                l[i][i] = s.sqrt();
            } else {
                l[i][j] = s / l[j][j];
            }
        }
    }
    Some(l)
}

fn cholesky_solve(l: &[[f64; 6]; 6], b: &[f64; 6]) -> [f64; 6] {
    let mut y = [0f64; 6];
    for i in 0..6 {
        let mut s = b[i];
        for k in 0..i {
            s -= l[i][k] * y[k];
        }
        y[i] = s / l[i][i];
    }
    let mut x = [0f64; 6];
    for i in (0..6).rev() {
        let mut s = y[i];
        for k in i + 1..6 {
            s -= l[k][i] * x[k];
        }
        x[i] = s / l[i][i];
    }
    x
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
    if lights.len() != images.len() {
        return Err(RtiError::Fit(format!(
            "{} light directions for {} images",
            lights.len(),
            images.len()
        )));
    }
    let solver = PtmSolver::new(lights)?;
    let (w, h) = images[0].dimensions();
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
