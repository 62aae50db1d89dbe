//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::path::PathBuf;

/// The shared data folder `ptm/`: `$TEXSPACE_SHARED/data/ptm`, else
/// `CARGO_MANIFEST_DIR/../../../shared/data/ptm`. `None` (with a printed
/// reason) when it is absent, so tests pass on a fresh clone without it.
pub fn ptm_data(test: &str) -> Option<PathBuf> {
    let shared = match std::env::var_os("TEXSPACE_SHARED") {
        Some(s) => PathBuf::from(s),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    };
    let dir = shared.join("data/ptm");
    if dir.is_dir() {
        Some(dir)
    } else {
        println!(
            "SKIP {test}: shared data not found at {} (set TEXSPACE_SHARED to the shared/ folder)",
            dir.display()
        );
        None
    }
}

/// A fresh, empty scratch directory under the system temp dir.
pub fn scratch_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("texspace-rti-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("create scratch dir");
    d
}

/// Small deterministic PRNG (xorshift64*) for tests.
pub struct Rng(pub u64);

impl Rng {
    pub fn next_u64(&mut self) -> u64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        x.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    /// Uniform in 0..n (n > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * ((self.next_u64() >> 40) as f32 / (1u64 << 24) as f32)
    }
}

/// Mean absolute difference of two 8-bit images, in 0..1 units.
pub fn mean_abs_diff(a: &image::RgbImage, b: &image::RgbImage) -> f64 {
    assert_eq!(a.dimensions(), b.dimensions());
    let s: u64 = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(x, y)| (*x as i32 - *y as i32).unsigned_abs() as u64)
        .sum();
    s as f64 / a.as_raw().len() as f64 / 255.0
}

/// A Lambertian relief (bumps and a ridge, varying albedo) rendered under
/// `light`, 8-bit like a photograph.
pub fn render_relief(w: u32, h: u32, light: [f32; 3]) -> image::Rgb32FImage {
    image::Rgb32FImage::from_fn(w, h, |x, y| {
        let u = x as f32 / w as f32 * 2.0 - 1.0;
        let v = 1.0 - y as f32 / h as f32 * 2.0;
        // Height z = 0.25·exp(−4(u²+v²)) + 0.1·sin(3u + 2v): its gradient.
        let g = 0.25 * (-4.0 * (u * u + v * v)).exp();
        let (zu, zv) = (
            -8.0 * u * g + 0.3 * (3.0 * u + 2.0 * v).cos(),
            -8.0 * v * g + 0.2 * (3.0 * u + 2.0 * v).cos(),
        );
        let n = [-zu, -zv, 1.0];
        let nl = (n[0] * n[0] + n[1] * n[1] + 1.0).sqrt();
        let d = ((n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / nl).max(0.0);
        let albedo = [
            0.55 + 0.3 * u.abs(),
            0.6 - 0.2 * v,
            0.45 + 0.25 * (u * v).abs(),
        ];
        image::Rgb(albedo.map(|a| ((a * d).clamp(0.0, 1.0) * 255.0).round() / 255.0))
    })
}

/// A dome: rings at 15°…75° elevation plus the zenith.
pub fn dome() -> Vec<[f32; 3]> {
    let mut l = vec![[0.0, 0.0, 1.0]];
    for (ring, &el) in [15f32, 30.0, 45.0, 60.0, 75.0].iter().enumerate() {
        let n = [16, 14, 12, 8, 5][ring];
        for i in 0..n {
            let az = (i as f32 + 0.5 * ring as f32) / n as f32 * std::f32::consts::TAU;
            let (e, a) = (el.to_radians(), az);
            l.push([e.cos() * a.cos(), e.cos() * a.sin(), e.sin()]);
        }
    }
    l
}
