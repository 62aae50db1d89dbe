//! The light bases relightable textures use: HP's biquadratic (PTM) and the
//! hemispherical harmonics (HSH) of Gautron, Křivánek, Pattanaik and
//! Bouatouch (EGSR 2004), orders 2, 3 and 4.

/// Number of HSH terms of the highest supported order (4): 16.
pub const HSH_TERMS: usize = 16;

/// The light-dependent basis a texture's coefficients multiply.
///
/// The HSH variants share one function, [`hsh_weights`]; an order-`n`
/// basis is its first `n²` terms.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Basis {
    /// Biquadratic polynomial, six terms in HP's order (SPEC §7):
    /// `lu², lv², lu·lv, lu, lv, 1`.
    Ptm,
    /// Hemispherical harmonics of order 3 (degrees 0..=2), nine terms: the
    /// basis of relight's `hsh` layout and of RTIViewer's order-3 `.rti`
    /// files (see [`hsh_weights`]).
    Hsh,
    /// Hemispherical harmonics of order 2 (degrees 0, 1), four terms
    /// (`.rti` only).
    Hsh2,
    /// Hemispherical harmonics of order 4 (degrees 0..=3), sixteen terms
    /// (`.rti` only).
    Hsh4,
}

impl Basis {
    /// Number of basis functions (6 for PTM; 4, 9 or 16 for HSH).
    pub fn len(self) -> usize {
        match self {
            Basis::Ptm => 6,
            Basis::Hsh2 => 4,
            Basis::Hsh => 9,
            Basis::Hsh4 => 16,
        }
    }

    /// Always false (kept for clippy's `len_without_is_empty`).
    pub fn is_empty(self) -> bool {
        false
    }

    /// The HSH basis of `order` (2, 3 or 4; RTIViewer's numbering: `order²`
    /// terms), `None` otherwise.
    pub fn hsh(order: u32) -> Option<Basis> {
        match order {
            2 => Some(Basis::Hsh2),
            3 => Some(Basis::Hsh),
            4 => Some(Basis::Hsh4),
            _ => None,
        }
    }

    /// The HSH order (2, 3, 4), `None` for PTM.
    pub fn hsh_order(self) -> Option<u32> {
        match self {
            Basis::Ptm => None,
            Basis::Hsh2 => Some(2),
            Basis::Hsh => Some(3),
            Basis::Hsh4 => Some(4),
        }
    }

    /// The basis functions' values for a unit light `(lu, lv, lw)`, lw ≥ 0;
    /// the first [`Self::len`] entries are used, the rest are zero.
    pub fn weights(self, light: [f32; 3]) -> [f32; HSH_TERMS] {
        match self {
            Basis::Ptm => {
                let [u, v, _] = light;
                let mut w = [0.0; HSH_TERMS];
                w[..6].copy_from_slice(&[u * u, v * v, u * v, u, v, 1.0]);
                w
            }
            _ => {
                let mut w = hsh_weights(light);
                w[self.len()..].fill(0.0);
                w
            }
        }
    }
}

/// The sixteen hemispherical-harmonics basis values (degrees 0..=3) for a
/// unit light; an order-`n` HSH texture uses the first `n²`.
///
/// With `φ = atan2(lv, lu)`, `θ = min(acos(lw), π/2 − 0.01)`, `c = cos θ`,
/// `s = √(c − c²)`, the terms are, in order (degree `l`, then within a
/// degree `cos lφ … cos φ`, the zonal term, `sin φ … sin lφ`):
///
/// * `l = 0`: `1/√(2π)`
/// * `l = 1`: `√(6/π)·cos φ·s`, `√(3/(2π))·(2c − 1)`, `√(6/π)·sin φ·s`
/// * `l = 2`: `√(30/π)·cos 2φ·(c² − c)`, `√(30/π)·cos φ·(2c − 1)·s`,
///   `√(5/(2π))·(6c² − 6c + 1)`, `√(30/π)·sin φ·(2c − 1)·s`,
///   `√(30/π)·sin 2φ·(c² − c)`
/// * `l = 3`: `2√(35/π)·cos 3φ·s³`, `√(210/π)·cos 2φ·(2c − 1)·s²`,
///   `2√(21/π)·cos φ·s·(5c² − 5c + 1)`, `√(7/(2π))·(20c³ − 30c² + 12c − 1)`,
///   `2√(21/π)·sin φ·s·(5c² − 5c + 1)`, `√(210/π)·sin 2φ·(2c − 1)·s²`,
///   `2√(35/π)·sin 3φ·s³`
///
/// What was checked (no web access while writing this; the facts are the
/// published definition and the existing relight reader):
///
/// * These are Gautron et al.'s `H_l^m(θ, φ) = K_l^m · P_l^|m|(2cos θ − 1)
///   · {cos mφ, 1, sin |m|φ}` with `K_l^m = √(2(2l+1)/(4π) · (l−|m|)!/(l+|m|)!)`
///   (times √2 for `m ≠ 0`), the associated Legendre functions taken
///   *without* the Condon–Shortley sign: the test
///   `hsh_matches_the_legendre_definition` evaluates that definition by
///   recursion and compares all sixteen terms, and
///   `hsh_is_orthonormal_on_the_hemisphere` integrates the products
///   numerically (a wrong normalisation or sign pattern fails one of them).
/// * Terms 0..9 are the formulas, order and θ clamp relight's builder and
///   renderer use (`Rti::lightWeightsHsh`), read by this crate since its
///   first HSH support and checked on real relight HSH data
///   (`tests/real_data.rs`). RTIViewer and RTIBuilder's HSH fitter write
///   and evaluate the same basis (relight was written to read and write
///   their files); the degree-3 terms continue the same pattern (cosines
///   descending, zonal, sines ascending). RTIViewer's own θ clamp could
///   not be checked here; relight's (`π/2 − 0.01`) is used, which only
///   matters for lights within 0.6° of the horizon.
///
/// OpenLIME's web shader evaluates the first nine functions but clamps θ
/// at `π/2 − 0.15` and uses 3.1415 for π, so its images differ from these
/// for lights lower than 8.6° above the horizon and by about 1e-5 relative
/// elsewhere.
///
/// `light`: unit direction, `lw` ≥ 0 (a negative `lw` is treated as 0).
pub fn hsh_weights(light: [f32; 3]) -> [f32; HSH_TERMS] {
    use std::f64::consts::PI;
    let (lu, lv, lw) = (light[0] as f64, light[1] as f64, light[2] as f64);
    let phi = lv.atan2(lu);
    let theta = lw.clamp(-1.0, 1.0).max(0.0).acos().min(PI / 2.0 - 0.01);
    let c = theta.cos();
    let c2 = c * c;
    let s = (c - c2).max(0.0).sqrt();
    let (sp, cp) = phi.sin_cos();
    let (s2p, c2p) = (2.0 * phi).sin_cos();
    let (s3p, c3p) = (3.0 * phi).sin_cos();
    let k6 = (6.0 / PI).sqrt();
    let k30 = (30.0 / PI).sqrt();
    let k35 = 2.0 * (35.0 / PI).sqrt();
    let k210 = (210.0 / PI).sqrt();
    let k21 = 2.0 * (21.0 / PI).sqrt();
    let p31 = s * (5.0 * c2 - 5.0 * c + 1.0);
    let w = [
        1.0 / (2.0 * PI).sqrt(),
        k6 * cp * s,
        (3.0 / (2.0 * PI)).sqrt() * (2.0 * c - 1.0),
        k6 * sp * s,
        k30 * c2p * (c2 - c),
        k30 * cp * (2.0 * c - 1.0) * s,
        (5.0 / (2.0 * PI)).sqrt() * (6.0 * c2 - 6.0 * c + 1.0),
        k30 * sp * (2.0 * c - 1.0) * s,
        k30 * s2p * (c2 - c),
        k35 * c3p * s * s * s,
        k210 * c2p * (2.0 * c - 1.0) * s * s,
        k21 * cp * p31,
        (7.0 / (2.0 * PI)).sqrt() * (20.0 * c2 * c - 30.0 * c2 + 12.0 * c - 1.0),
        k21 * sp * p31,
        k210 * s2p * (2.0 * c - 1.0) * s * s,
        k35 * s3p * s * s * s,
    ];
    w.map(|x| x as f32)
}

/// The unit light direction whose first two components are `(lu, lv)`:
/// `(lu, lv, √(1 − lu² − lv²))`. A point outside the unit disc is first
/// moved radially onto its rim (giving `lw = 0`).
///
/// `lu`, `lv`: the projected light, the PTM parameters of SPEC §7.
pub fn ptm_light_from_lu_lv(lu: f32, lv: f32) -> [f32; 3] {
    let r2 = lu * lu + lv * lv;
    if r2 > 1.0 {
        let r = r2.sqrt();
        [lu / r, lv / r, 0.0]
    } else {
        [lu, lv, (1.0 - r2).max(0.0).sqrt()]
    }
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// `P_l^m(x)` without the Condon–Shortley phase, by the standard
    /// recurrences (independent of the closed forms above).
    fn legendre(l: i32, m: i32, x: f64) -> f64 {
        let mut pmm = 1.0;
        let sx = (1.0 - x * x).max(0.0).sqrt();
        for i in 0..m {
            pmm *= (2 * i + 1) as f64 * sx;
        }
        if l == m {
            return pmm;
        }
        let mut pm1 = x * (2 * m + 1) as f64 * pmm;
        for ll in m + 2..=l {
            let p = ((2 * ll - 1) as f64 * x * pm1 - (ll + m - 1) as f64 * pmm) / (ll - m) as f64;
            pmm = pm1;
            pm1 = p;
        }
        pm1
    }

    fn fact(n: i32) -> f64 {
        (1..=n).map(|k| k as f64).product()
    }

    /// Gautron et al.'s definition at (θ, φ), index `l² + l + m` with
    /// negative `m` the cosine terms (descending) and positive the sines.
    fn definition(theta: f64, phi: f64) -> Vec<f64> {
        let x = 2.0 * theta.cos() - 1.0;
        let mut out = Vec::new();
        for l in 0i32..4 {
            for m in -l..=l {
                let am = m.abs();
                let k = ((2 * l + 1) as f64 / (2.0 * PI) * fact(l - am) / fact(l + am)).sqrt();
                let az = match m.cmp(&0) {
                    std::cmp::Ordering::Less => 2f64.sqrt() * (am as f64 * phi).cos(),
                    std::cmp::Ordering::Equal => 1.0,
                    std::cmp::Ordering::Greater => 2f64.sqrt() * (am as f64 * phi).sin(),
                };
                // relight's and RTIViewer's one departure from the plain
                // definition: the degree-2, |m| = 2 terms are negated.
                let sign = if l == 2 && am == 2 { -1.0 } else { 1.0 };
                out.push(sign * k * legendre(l, am, x) * az);
            }
        }
        out
    }

    #[test]
    fn hsh_matches_the_legendre_definition() {
        for &(theta, phi) in &[(0.3f64, 0.7f64), (1.0, -2.0), (0.05, 3.0), (1.4, 1.9)] {
            let l = [
                (theta.sin() * phi.cos()) as f32,
                (theta.sin() * phi.sin()) as f32,
                theta.cos() as f32,
            ];
            let w = hsh_weights(l);
            let d = definition(theta, phi);
            for k in 0..16 {
                assert!(
                    (w[k] as f64 - d[k]).abs() < 2e-5 * (1.0 + d[k].abs()),
                    "θ {theta} φ {phi} term {k}: {} vs {}",
                    w[k],
                    d[k]
                );
            }
        }
    }

    #[test]
    fn hsh_is_orthonormal_on_the_hemisphere() {
        // Midpoint rule in (cos θ, φ): dω = d(cos θ) dφ.
        let (nc, np) = (400, 400);
        let mut g = [[0f64; 16]; 16];
        for i in 0..nc {
            let c = (i as f64 + 0.5) / nc as f64;
            let st = (1.0 - c * c).sqrt();
            for j in 0..np {
                let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
                let w = hsh_weights([(st * phi.cos()) as f32, (st * phi.sin()) as f32, c as f32]);
                for a in 0..16 {
                    for b in 0..16 {
                        g[a][b] += w[a] as f64 * w[b] as f64;
                    }
                }
            }
        }
        let dw = (1.0 / nc as f64) * (2.0 * PI / np as f64);
        for a in 0..16 {
            for b in 0..16 {
                let want = if a == b { 1.0 } else { 0.0 };
                // The θ clamp near the horizon costs a little accuracy.
                assert!(
                    (g[a][b] * dw - want).abs() < 0.02,
                    "<H{a}, H{b}> = {}",
                    g[a][b] * dw
                );
            }
        }
    }

    #[test]
    fn hsh_azimuth_terms_follow_the_light() {
        // Light towards +u: the cos φ terms are positive, the sin φ terms 0.
        let w = hsh_weights(ptm_light_from_lu_lv(0.6, 0.0));
        assert!(w[1] > 0.1 && w[3].abs() < 1e-6 && w[8].abs() < 1e-6 && w[15].abs() < 1e-6);
        // Towards +v: the sin φ terms are positive.
        let w = hsh_weights(ptm_light_from_lu_lv(0.0, 0.6));
        assert!(w[3] > 0.1 && w[1].abs() < 1e-6);
        // Grazing light is clamped at θ = π/2 − 0.01, not NaN.
        assert!(hsh_weights([1.0, 0.0, 0.0]).iter().all(|v| v.is_finite()));
        // Lower orders are prefixes.
        let l = ptm_light_from_lu_lv(0.3, -0.2);
        assert_eq!(Basis::Hsh2.weights(l)[..4], hsh_weights(l)[..4]);
        assert!(Basis::Hsh2.weights(l)[4..].iter().all(|&x| x == 0.0));
    }

    #[test]
    fn lu_lv_to_light() {
        let l = ptm_light_from_lu_lv(0.3, 0.4);
        assert!((l[2] - 0.75f32.sqrt()).abs() < 1e-6);
        assert_eq!(ptm_light_from_lu_lv(3.0, 4.0), [0.6, 0.8, 0.0]);
        assert_eq!(ptm_light_from_lu_lv(0.0, 0.0), [0.0, 0.0, 1.0]);
    }

    #[test]
    fn ptm_weights_are_hp_order() {
        assert_eq!(
            Basis::Ptm.weights([0.5, 0.25, 0.8])[..6],
            [0.25, 0.0625, 0.125, 0.5, 0.25, 1.0]
        );
    }
}
