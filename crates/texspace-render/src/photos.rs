//! Photograph selection: light- (or view-) dependent texture mapping from a
//! set of photographs, each tagged with the direction it was lit (or seen)
//! from in texture space (the paper's §1; SPEC §7).

use crate::math::dot32;
use crate::{wrap, Fragment, Shader};
use image::Rgb32FImage;
use std::path::Path;

/// Which direction selects the photographs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PhotoKey {
    /// The texture-space light direction (light-dependent texture mapping).
    #[default]
    Light,
    /// The texture-space direction towards the camera (view-dependent).
    View,
}

/// How the photographs for a direction are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Selection {
    /// The one photograph whose direction is nearest (largest cosine; ties
    /// go to the lower index).
    #[default]
    Nearest,
    /// A blend of the nearest three: with cosines `c1 ≥ c2 ≥ c3 ≥ c4` of the
    /// four nearest, weights `wᵢ = (cᵢ − c4) / max(1 − cᵢ, 1e-6)`, normalised.
    /// Continuous as the direction moves (a photograph's weight reaches 0
    /// exactly when it stops being among the nearest three) and
    /// interpolating (at a photograph's own direction its weight dominates,
    /// ≥ 1 − 1e-5 of the total when the others are more than 0.5° away).
    /// With four or fewer photographs `c4 = −1`.
    BlendThree,
}

/// Photographs of the same texture under known unit directions `(lu, lv,
/// lw)` (the `.lp` convention: `lu` right, `lv` up the image, `lw` out).
#[derive(Clone, Debug)]
pub struct PhotoSet {
    photos: Vec<Rgb32FImage>,
    directions: Vec<[f32; 3]>,
    /// Nearest or a blend of three (default nearest).
    pub selection: Selection,
    /// Light or view (default light).
    pub key: PhotoKey,
}

impl PhotoSet {
    /// A set from photographs (RGB 0..=1, all the same size, top row first)
    /// and their directions (normalised here). Errors: no photographs, a
    /// count mismatch, differing sizes, or a zero / non-finite direction.
    pub fn new(photos: Vec<Rgb32FImage>, directions: Vec<[f32; 3]>) -> Result<PhotoSet, String> {
        if photos.is_empty() || photos.len() != directions.len() {
            return Err(format!("{} photographs with {} directions", photos.len(), directions.len()));
        }
        let size = photos[0].dimensions();
        if size.0 == 0 || size.1 == 0 {
            return Err("photographs are empty".into());
        }
        if let Some(j) = photos.iter().position(|p| p.dimensions() != size) {
            return Err(format!("photograph {j} is {:?}, photograph 0 is {size:?}", photos[j].dimensions()));
        }
        let mut dirs = Vec::with_capacity(directions.len());
        for (j, d) in directions.iter().enumerate() {
            if !d.iter().all(|c| c.is_finite()) {
                return Err(format!("photograph {j}: direction {d:?} is not finite"));
            }
            // The largest component divided out first: no overflow at 1e38.
            let m = d.iter().fold(0f32, |m, c| m.max(c.abs()));
            if m == 0.0 {
                return Err(format!("photograph {j}: zero light direction"));
            }
            let s = d.map(|c| c as f64 / m as f64);
            let l = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
            dirs.push(s.map(|c| (c / l) as f32));
        }
        Ok(PhotoSet { photos, directions: dirs, selection: Selection::Nearest, key: PhotoKey::Light })
    }

    /// Reads a `.lp` file and its photographs (PNG or JPEG) within
    /// [`texspace_rti::Limits::from_env`].
    pub fn from_lp(lp: impl AsRef<Path>) -> Result<PhotoSet, String> {
        let limits = texspace_rti::Limits::from_env()?;
        PhotoSet::from_lp_with(lp, &limits).map(|(set, _)| set)
    }

    /// Reads a `.lp` file and its photographs within `limits`
    /// ([`texspace_rti::read_lp_with`], [`texspace_rti::read_photographs`]:
    /// photographs only inside the `.lp`'s folder, regular files, sizes
    /// checked before decoding). Also returns the notes on how listed paths
    /// were resolved (absolute paths of another machine, by file name).
    pub fn from_lp_with(lp: impl AsRef<Path>, limits: &texspace_rti::Limits) -> Result<(PhotoSet, Vec<String>), String> {
        let lp = lp.as_ref();
        let entries = texspace_rti::read_lp_with(lp, limits).map_err(|e| e.to_string())?;
        let photos = texspace_rti::read_photographs(lp, &entries, limits).map_err(|e| e.to_string())?;
        let notes = entries.iter().filter_map(|e| e.note.clone()).collect();
        Ok((PhotoSet::new(photos, entries.iter().map(|e| e.light).collect())?, notes))
    }

    /// Number of photographs.
    pub fn len(&self) -> usize {
        self.photos.len()
    }

    /// True when there are none (never, for a constructed set).
    pub fn is_empty(&self) -> bool {
        self.photos.is_empty()
    }

    /// `(width, height)` of the photographs.
    pub fn size(&self) -> (u32, u32) {
        self.photos[0].dimensions()
    }

    /// The unit directions, one per photograph.
    pub fn directions(&self) -> &[[f32; 3]] {
        &self.directions
    }

    /// The photographs and weights (summing to 1) chosen for unit direction
    /// `d`; unused entries have weight 0.
    pub fn select(&self, d: [f32; 3]) -> [(usize, f32); 3] {
        // The four largest cosines, ties to the lower index.
        let mut best = [(usize::MAX, f32::NEG_INFINITY); 4];
        for (j, q) in self.directions.iter().enumerate() {
            let c = dot32(*q, d);
            if c > best[3].1 {
                let mut i = 3;
                while i > 0 && c > best[i - 1].1 {
                    best[i] = best[i - 1];
                    i -= 1;
                }
                best[i] = (j, c);
            }
        }
        match self.selection {
            Selection::Nearest => [(best[0].0, 1.0), (0, 0.0), (0, 0.0)],
            Selection::BlendThree => {
                let c4 = if best[3].0 == usize::MAX { -1.0 } else { best[3].1 };
                let mut w = [0f32; 3];
                for i in 0..3 {
                    if best[i].0 != usize::MAX {
                        w[i] = (best[i].1 - c4).max(0.0) / (1.0 - best[i].1).max(1e-6);
                    }
                }
                let sum: f32 = w.iter().sum();
                if !(sum > 0.0) {
                    return [(best[0].0, 1.0), (0, 0.0), (0, 0.0)];
                }
                [0, 1, 2].map(|i| (if best[i].0 == usize::MAX { 0 } else { best[i].0 }, w[i] / sum))
            }
        }
    }

    /// Bilinear sample of photograph `j` at `(s, t)`, `t = 0` the top edge,
    /// texel centres at `(x + ½)/W`, clamped at the edges.
    pub fn sample_photo(&self, j: usize, s: f32, t: f32) -> [f32; 3] {
        bilinear(&self.photos[j], s, t)
    }
}

/// Bilinear sample of an RGB image at `(s, t)` in 0..=1, `t = 0` the top.
pub(crate) fn bilinear(img: &Rgb32FImage, s: f32, t: f32) -> [f32; 3] {
    let (w, h) = img.dimensions();
    let fx = (s * w as f32 - 0.5).clamp(0.0, (w - 1) as f32);
    let fy = (t * h as f32 - 0.5).clamp(0.0, (h - 1) as f32);
    let (x0, y0) = (fx.floor() as u32, fy.floor() as u32);
    let (x1, y1) = ((x0 + 1).min(w - 1), (y0 + 1).min(h - 1));
    let (ax, ay) = (fx - x0 as f32, fy - y0 as f32);
    let p = |x, y| img.get_pixel(x, y).0;
    let (a, b, c, d) = (p(x0, y0), p(x1, y0), p(x0, y1), p(x1, y1));
    [0, 1, 2].map(|i| (a[i] * (1.0 - ax) + b[i] * ax) * (1.0 - ay) + (c[i] * (1.0 - ax) + d[i] * ax) * ay)
}

impl Shader for PhotoSet {
    /// The selected photograph(s) at `(u, 1 − v)` (repeating outside `[0, 1]`).
    fn shade(&self, f: &Fragment) -> [f32; 3] {
        let d = match self.key {
            PhotoKey::Light => f.light,
            PhotoKey::View => f.view,
        };
        let (s, t) = (wrap(f.uv[0]), 1.0 - wrap(f.uv[1]));
        let mut out = [0f32; 3];
        for (j, w) in self.select(d) {
            if w == 0.0 {
                continue;
            }
            let c = self.sample_photo(j, s, t);
            for i in 0..3 {
                out[i] += w * c[i];
            }
        }
        out
    }
    fn texel_grid(&self) -> [f32; 2] {
        let (w, h) = self.size();
        [w as f32, h as f32]
    }
}
