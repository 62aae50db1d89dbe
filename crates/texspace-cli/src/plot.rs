//! PNG pictures for `texspace stats --plot DIR`: a histogram of anisotropy,
//! the UV layout and an orthographic view of the mesh, coloured by
//! anisotropy and by status. A small software rasteriser; text in the
//! public-domain 8×8 bitmap font of the `font8x8` crate.

use crate::output::Outputs;
use crate::stats::TriangleFacts;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use texspace_mesh::Mesh;

type Rgb = [u8; 3];
const WHITE: Rgb = [255, 255, 255];
const BLACK: Rgb = [0, 0, 0];
const GREY: Rgb = [110, 110, 110];
const LIGHT: Rgb = [225, 225, 225];

/// Status colours: ok, mirrored, degenerate, near-degenerate UV.
pub const OK_COLOUR: Rgb = [95, 150, 210];
pub const MIRRORED_COLOUR: Rgb = [240, 140, 30];
pub const DEGENERATE_COLOUR: Rgb = [215, 25, 30];
pub const NEAR_DEGENERATE_COLOUR: Rgb = [190, 40, 200];

struct Canvas {
    w: usize,
    h: usize,
    px: Vec<Rgb>,
}

impl Canvas {
    fn new(w: usize, h: usize) -> Canvas {
        Canvas { w, h, px: vec![WHITE; w * h] }
    }
    fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            self.px[y as usize * self.w + x as usize] = c;
        }
    }
    fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        for y in y0.min(y1)..y0.max(y1) {
            for x in x0.min(x1)..x0.max(x1) {
                self.set(x, y, c);
            }
        }
    }
    fn frame(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        self.line(x0 as f64, y0 as f64, x1 as f64, y0 as f64, c);
        self.line(x1 as f64, y0 as f64, x1 as f64, y1 as f64, c);
        self.line(x1 as f64, y1 as f64, x0 as f64, y1 as f64, c);
        self.line(x0 as f64, y1 as f64, x0 as f64, y0 as f64, c);
    }
    fn line(&mut self, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb) {
        let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as i64).clamp(1, 100_000);
        for i in 0..=n {
            let t = i as f64 / n as f64;
            self.set((x0 + (x1 - x0) * t).round() as i64, (y0 + (y1 - y0) * t).round() as i64, c);
        }
    }
    /// Text at (x, y) (top left), `s` pixels per font pixel.
    fn text(&mut self, x: i64, y: i64, s: i64, str: &str, c: Rgb) {
        let mut cx = x;
        for ch in str.chars() {
            let code = ch as usize;
            let glyph = if code < 128 { font8x8::legacy::BASIC_LEGACY[code] } else { font8x8::legacy::BASIC_LEGACY[b'?' as usize] };
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits >> col & 1 == 1 {
                        self.rect(cx + col * s, y + row as i64 * s, cx + (col + 1) * s, y + (row as i64 + 1) * s, c);
                    }
                }
            }
            cx += 8 * s;
        }
    }
    fn text_width(str: &str, s: i64) -> i64 {
        str.chars().count() as i64 * 8 * s
    }
    fn text_centered(&mut self, cx: i64, y: i64, s: i64, str: &str, c: Rgb) {
        self.text(cx - Self::text_width(str, s) / 2, y, s, str, c);
    }
    /// Text kept inside the canvas (moved in, never clipped).
    fn text_inside(&mut self, x: i64, y: i64, s: i64, str: &str, c: Rgb) {
        let w = Self::text_width(str, s);
        let x = x.min(self.w as i64 - w - 2).max(2);
        let y = y.min(self.h as i64 - 8 * s - 2).max(2);
        self.text(x, y, s, str, c);
    }
    /// Fill a triangle (pixel centres inside, both windings); with a depth
    /// buffer, keep the nearest (largest z). `hatch`: only diagonal
    /// stripes, half the pixels, so that what lies under stays visible.
    fn triangle(&mut self, v: [[f64; 3]; 3], c: Rgb, depth: Option<&mut Vec<f64>>, hatch: bool) {
        let (xs, ys) = (v.map(|p| p[0]), v.map(|p| p[1]));
        let x0 = xs.iter().cloned().fold(f64::INFINITY, f64::min).floor().max(0.0) as i64;
        let x1 = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max).ceil().min(self.w as f64 - 1.0) as i64;
        let y0 = ys.iter().cloned().fold(f64::INFINITY, f64::min).floor().max(0.0) as i64;
        let y1 = ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max).ceil().min(self.h as f64 - 1.0) as i64;
        let area = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[2][0] - v[0][0]) * (v[1][1] - v[0][1]);
        let mut depth = depth;
        if area.abs() < 1e-12 || x1 < x0 || y1 < y0 {
            // Too thin to cover a pixel centre: draw its outline so it shows.
            if depth.is_none() {
                for k in 0..3 {
                    let (a, b) = (v[k], v[(k + 1) % 3]);
                    self.line(a[0], a[1], b[0], b[1], c);
                }
            }
            return;
        }
        let mut covered = false;
        for y in y0..=y1 {
            for x in x0..=x1 {
                let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
                let e = |a: [f64; 3], b: [f64; 3]| (b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]);
                let (w0, w1, w2) = (e(v[1], v[2]) / area, e(v[2], v[0]) / area, e(v[0], v[1]) / area);
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 || (hatch && (x + y).rem_euclid(6) >= 3) {
                    continue;
                }
                covered = true;
                let i = y as usize * self.w + x as usize;
                if let Some(d) = depth.as_deref_mut() {
                    let z = w0 * v[0][2] + w1 * v[1][2] + w2 * v[2][2];
                    if z <= d[i] {
                        continue;
                    }
                    d[i] = z;
                }
                self.px[i] = c;
            }
        }
        if !covered && depth.is_none() {
            let m = [(xs[0] + xs[1] + xs[2]) / 3.0, (ys[0] + ys[1] + ys[2]) / 3.0];
            self.set(m[0] as i64, m[1] as i64, c);
        }
    }
    fn png(&self) -> Result<Vec<u8>> {
        use image::ImageEncoder;
        let raw: Vec<u8> = self.px.iter().flatten().copied().collect();
        let mut out = Vec::new();
        image::codecs::png::PngEncoder::new_with_quality(
            &mut out,
            image::codecs::png::CompressionType::Best,
            image::codecs::png::FilterType::Adaptive,
        )
        .write_image(&raw, self.w as u32, self.h as u32, image::ExtendedColorType::Rgb8)
        .context("encoding PNG")?;
        Ok(out)
    }
}

/// A perceptually ordered colour map (dark blue → teal → green → yellow),
/// `t` in [0, 1].
pub fn colormap(t: f64) -> Rgb {
    const STOPS: [(f64, [f64; 3]); 6] = [
        (0.0, [48.0, 18.0, 110.0]),
        (0.2, [59.0, 82.0, 139.0]),
        (0.4, [38.0, 130.0, 142.0]),
        (0.6, [31.0, 168.0, 125.0]),
        (0.8, [122.0, 209.0, 81.0]),
        (1.0, [253.0, 231.0, 37.0]),
    ];
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 1.0 };
    for w in STOPS.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let u = (t - t0) / (t1 - t0);
            return [0, 1, 2].map(|k| (c0[k] + (c1[k] - c0[k]) * u).round() as u8);
        }
    }
    [253, 231, 37]
}

/// The anisotropy colour scale: log from 1 to `top`.
struct AnisoScale {
    top: f64,
}
impl AnisoScale {
    fn of(f: &TriangleFacts) -> AnisoScale {
        let mut v: Vec<f64> = f.analysis.iter().filter(|a| a.status.is_ok()).map(|a| a.anisotropy).collect();
        let p = crate::stats::percentiles(&mut v);
        // 99th percentile, at least 2, rounded up to a 1-2-5 step.
        AnisoScale { top: nice_up(p[7].max(2.0)) }
    }
    fn t(&self, a: f64) -> f64 {
        a.max(1.0).ln() / self.top.ln()
    }
}

fn nice_up(x: f64) -> f64 {
    let e = 10f64.powf(x.log10().floor());
    for m in [1.0, 2.0, 5.0, 10.0] {
        if m * e >= x * 0.999_999 {
            return m * e;
        }
    }
    10.0 * e
}

fn label(x: f64) -> String {
    if x >= 1000.0 {
        let k = x / 1000.0;
        if k.fract() == 0.0 || k >= 10.0 {
            format!("{k:.0}k")
        } else {
            format!("{k:.1}k")
        }
    } else if x >= 10.0 || x.fract() == 0.0 {
        format!("{x:.0}")
    } else {
        format!("{x:.1}")
    }
}

/// 1-2-5 ticks from 1 to `top` inclusive.
fn ticks125(top: f64) -> Vec<f64> {
    let mut t = Vec::new();
    let mut e = 1.0;
    while e <= top * 1.000_001 {
        for m in [1.0, 2.0, 5.0] {
            if m * e <= top * 1.000_001 {
                t.push(m * e);
            }
        }
        e *= 10.0;
    }
    t
}

/// Status colour of a triangle.
fn status_colour(f: &TriangleFacts, t: usize) -> Rgb {
    let a = &f.analysis[t];
    if !a.status.is_ok() {
        DEGENERATE_COLOUR
    } else if f.near_degenerate[t] {
        NEAR_DEGENERATE_COLOUR
    } else if a.mirrored {
        MIRRORED_COLOUR
    } else {
        OK_COLOUR
    }
}

fn aniso_colour(f: &TriangleFacts, s: &AnisoScale, t: usize) -> Rgb {
    let a = &f.analysis[t];
    if a.status.is_ok() {
        colormap(s.t(a.anisotropy))
    } else {
        DEGENERATE_COLOUR
    }
}

const W: usize = 900;
const H: usize = 1000;
const PLOT: (i64, i64, i64) = (50, 60, 800); // left, top, size

fn title(c: &mut Canvas, name: &str, what: &str) {
    c.text_centered(W as i64 / 2, 12, 2, what, BLACK);
    c.text_centered(W as i64 / 2, 36, 1, name, GREY);
}

/// Colour bar legend for anisotropy along the bottom.
fn aniso_legend(c: &mut Canvas, s: &AnisoScale) {
    let (x0, x1, y) = (150i64, 750i64, 900i64);
    for x in x0..x1 {
        let t = (x - x0) as f64 / (x1 - x0) as f64;
        c.rect(x, y, x + 1, y + 24, colormap(t));
    }
    c.frame(x0, y, x1, y + 24, BLACK);
    for (x, l) in tick_labels(&ticks125(s.top), |tk| x0 + ((x1 - x0) as f64 * s.t(tk)).round() as i64, 1) {
        c.rect(x, y + 24, x + 1, y + 30, BLACK);
        if let Some(l) = l {
            c.text_centered(x, y + 34, 1, &l, BLACK);
        }
    }
    c.text_centered((x0 + x1) / 2, y + 50, 2, "anisotropy sqrt(l0/l1), log scale", BLACK);
    c.rect(x1 + 20, y, x1 + 44, y + 24, DEGENERATE_COLOUR);
    c.text(x1 + 50, y + 8, 1, "degenerate", BLACK);
}

fn status_legend(c: &mut Canvas, f: &TriangleFacts) {
    let n = |pred: &dyn Fn(usize) -> bool| (0..f.analysis.len()).filter(|&t| pred(t)).count();
    let entries = [
        (OK_COLOUR, "ok", n(&|t| status_colour(f, t) == OK_COLOUR)),
        (MIRRORED_COLOUR, "mirrored", n(&|t| status_colour(f, t) == MIRRORED_COLOUR)),
        (DEGENERATE_COLOUR, "degenerate", n(&|t| status_colour(f, t) == DEGENERATE_COLOUR)),
        (NEAR_DEGENERATE_COLOUR, "tiny UV area", n(&|t| status_colour(f, t) == NEAR_DEGENERATE_COLOUR)),
    ];
    for (i, (col, name, count)) in entries.into_iter().enumerate() {
        let (x, y) = (90 + 400 * (i as i64 % 2), 900 + 40 * (i as i64 / 2));
        if col == MIRRORED_COLOUR {
            c.triangle([[x as f64, y as f64, 0.0], [(x + 28) as f64, y as f64, 0.0], [x as f64, (y + 28) as f64, 0.0]], col, None, true);
            c.triangle([[(x + 28) as f64, y as f64, 0.0], [(x + 28) as f64, (y + 28) as f64, 0.0], [x as f64, (y + 28) as f64, 0.0]], col, None, true);
        } else {
            c.rect(x, y, x + 28, y + 28, col);
        }
        c.frame(x, y, x + 28, y + 28, BLACK);
        c.text(x + 40, y + 6, 2, &format!("{name} ({count})"), BLACK);
    }
    // The classes are exclusive (so "mirrored" here leaves out tiny mirrored
    // triangles that the text report counts): say so.
    c.text_centered(W as i64 / 2, 976, 1, "one class per triangle, the first that applies: degenerate, tiny UV area,", GREY);
    c.text_centered(W as i64 / 2, 988, 1, "mirrored (delta < 0; hatched, drawn over the others), ok", GREY);
}

/// Which of `ticks` (at `x_of(tick)`) get a label at text scale `s`: a
/// label that would touch the one before it is left out (the tick stays).
fn tick_labels(ticks: &[f64], x_of: impl Fn(f64) -> i64, s: i64) -> Vec<(i64, Option<String>)> {
    let mut right = i64::MIN;
    ticks
        .iter()
        .map(|&tk| {
            let x = x_of(tk);
            let l = label(tk);
            let w = Canvas::text_width(&l, s);
            if x - w / 2 > right.saturating_add(4 * s) {
                right = x + w / 2;
                (x, Some(l))
            } else {
                (x, None)
            }
        })
        .collect()
}

/// The UV layout coloured per triangle, V up on the page (the texture
/// image's orientation whatever the file's convention). The view fits the
/// UV bounds (aspect kept, the unit square drawn where it is in view);
/// `mirrored` triangles are drawn last and hatched, so that an island
/// mirrored onto its twin leaves both visible; `outlined` ones (degenerate,
/// tiny) get their outline on top so they can be found.
fn uv_picture(name: &str, m: &Mesh, colour: &dyn Fn(usize) -> Rgb, mirrored: &dyn Fn(usize) -> bool, outlined: &dyn Fn(usize) -> bool, v_down: bool, what: &str) -> Canvas {
    let mut c = Canvas::new(W, H);
    title(&mut c, name, what);
    let (l, top, size) = PLOT;
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for tri in &m.indices {
        for &i in tri {
            for k in 0..2 {
                let x = m.uvs[i as usize][k] as f64;
                lo[k] = lo[k].min(x);
                hi[k] = hi[k].max(x);
            }
        }
    }
    if !lo[0].is_finite() {
        lo = [0.0; 2];
        hi = [1.0; 2];
    }
    // A 2 % margin; the larger span fills the plot, the other is centred.
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-30) * 1.04;
    let centre = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
    let (vlo, vhi) = ([centre[0] - span / 2.0, centre[1] - span / 2.0], [centre[0] + span / 2.0, centre[1] + span / 2.0]);
    let sc = size as f64 / span;
    let map = |uv: [f64; 2]| -> [f64; 3] {
        let x = l as f64 + (uv[0] - vlo[0]) * sc;
        // Page y grows downwards: V up puts low v at the bottom; V down
        // (glTF) has v = 0 at the top of the image already.
        let y = if v_down { top as f64 + (uv[1] - vlo[1]) * sc } else { (top + size) as f64 - (uv[1] - vlo[1]) * sc };
        [x, y, 0.0]
    };
    let uvf = |i: u32| m.uvs[i as usize].map(f64::from);
    c.rect(l, top, l + size, top + size, [248, 248, 248]);
    for pass in [false, true] {
        for (t, tri) in m.indices.iter().enumerate() {
            if mirrored(t) == pass {
                c.triangle(tri.map(|i| map(uvf(i))), colour(t), None, pass);
            }
        }
    }
    for (t, tri) in m.indices.iter().enumerate() {
        if outlined(t) {
            let v = tri.map(|i| map(uvf(i)));
            for k in 0..3 {
                c.line(v[k][0], v[k][1], v[(k + 1) % 3][0], v[(k + 1) % 3][1], colour(t));
            }
        }
    }
    // The unit square, clipped to the view, as a reference.
    let clip = |x: f64, k: usize| x.clamp(vlo[k], vhi[k]);
    if vlo[0] < 1.0 && vhi[0] > 0.0 && vlo[1] < 1.0 && vhi[1] > 0.0 {
        let (a, b) = (map([clip(0.0, 0), clip(0.0, 1)]), map([clip(1.0, 0), clip(1.0, 1)]));
        c.frame(a[0].round() as i64, a[1].round() as i64, b[0].round() as i64, b[1].round() as i64, GREY);
    }
    c.frame(l, top, l + size, top + size, BLACK);
    // The bounds' corners, labelled inside the canvas.
    let corner = |c: &mut Canvas, uv: [f64; 2], dy: i64| {
        let p = map(uv);
        let s = format!("({},{})", label_signed(uv[0]), label_signed(uv[1]));
        c.text_inside(p[0] as i64 - 10, p[1] as i64 + dy, 1, &s, GREY);
    };
    let below = if v_down { -12 } else { 6 };
    corner(&mut c, lo, below);
    corner(&mut c, hi, -below - 4);
    c.text(l, top + size + 14, 1, &format!("s right, t {} (V {} as stored); grey square: [0,1]", if v_down { "down" } else { "up" }, if v_down { "down" } else { "up" }), GREY);
    c
}

/// [`label`] for any sign, 2 significant decimals below 10.
fn label_signed(x: f64) -> String {
    if x < 0.0 {
        format!("-{}", label_signed(-x))
    } else if x < 10.0 {
        format!("{:.2}", x).trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        label(x)
    }
}

/// Orthographic, z-buffered, flat-shaded view of the mesh (y up, seen from
/// front-right and a little above).
fn mesh_picture(name: &str, m: &Mesh, colour: &dyn Fn(usize) -> Rgb, what: &str) -> Canvas {
    let mut c = Canvas::new(W, H);
    title(&mut c, name, what);
    let (l, top, size) = PLOT;
    let (yaw, pitch) = (35f64.to_radians(), 20f64.to_radians());
    let rot = |p: [f32; 3]| -> [f64; 3] {
        let (x, y, z) = (p[0] as f64, p[1] as f64, p[2] as f64);
        let (x1, z1) = (x * yaw.cos() + z * yaw.sin(), -x * yaw.sin() + z * yaw.cos());
        let (y2, z2) = (y * pitch.cos() - z1 * pitch.sin(), y * pitch.sin() + z1 * pitch.cos());
        [x1, y2, z2]
    };
    let pts: Vec<[f64; 3]> = m.positions.iter().map(|&p| rot(p)).collect();
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for tri in &m.indices {
        for &i in tri {
            for k in 0..3 {
                lo[k] = lo[k].min(pts[i as usize][k]);
                hi[k] = hi[k].max(pts[i as usize][k]);
            }
        }
    }
    if !lo[0].is_finite() {
        return c;
    }
    let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-30);
    let sc = size as f64 * 0.96 / span;
    let (cx, cy) = ((lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0);
    let mut depth = vec![f64::NEG_INFINITY; W * H];
    let light = {
        let d = [-0.35, 0.55, 0.75];
        let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] as f64).sqrt();
        d.map(|x: f64| x / n)
    };
    for (t, tri) in m.indices.iter().enumerate() {
        let p = tri.map(|i| pts[i as usize]);
        let a = [p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]];
        let b = [p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]];
        let n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
        let nl = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        // Two-sided: the side facing the viewer is lit.
        let mut shade = if nl > 0.0 { (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]) / nl } else { 0.0 };
        if nl > 0.0 && n[2] < 0.0 {
            shade = -shade;
        }
        let k = 0.35 + 0.65 * shade.max(0.0);
        let col = colour(t).map(|x| (x as f64 * k).round().min(255.0) as u8);
        let v = p.map(|q| [l as f64 + size as f64 / 2.0 + (q[0] - cx) * sc, top as f64 + size as f64 / 2.0 - (q[1] - cy) * sc, q[2]]);
        c.triangle(v, col, Some(&mut depth), false);
    }
    c.frame(l, top, l + size, top + size, LIGHT);
    c.text(l, top + size + 14, 1, "orthographic view, y up, from front-right above; flat shaded", GREY);
    c
}

/// Histogram of anisotropy on a log axis.
fn histogram(name: &str, f: &TriangleFacts) -> Canvas {
    let mut c = Canvas::new(W, 700);
    let mut a: Vec<f64> = f.analysis.iter().filter(|x| x.status.is_ok()).map(|x| x.anisotropy).collect();
    let n = a.len();
    let p = crate::stats::percentiles(&mut a);
    title(&mut c, name, &format!("anisotropy of {n} triangles"));
    let top = nice_up(p[8].max(2.0));
    let bins = 60usize;
    let lt = top.ln();
    let mut counts = vec![0usize; bins];
    for &x in &a {
        let b = ((x.max(1.0).ln() / lt) * bins as f64).floor() as usize;
        counts[b.min(bins - 1)] += 1;
    }
    let cmax = counts.iter().copied().max().unwrap_or(1).max(1);
    let ymax = nice_up(cmax as f64);
    let (x0, x1, y0, y1) = (110i64, 860i64, 80i64, 580i64); // plot box; y1 bottom
    let bw = (x1 - x0) as f64 / bins as f64;
    for (i, &k) in counts.iter().enumerate() {
        let h = ((y1 - y0) as f64 * k as f64 / ymax).round() as i64;
        let (bx0, bx1) = ((x0 as f64 + i as f64 * bw).round() as i64, (x0 as f64 + (i + 1) as f64 * bw).round() as i64);
        let mid = (i as f64 + 0.5) / bins as f64;
        c.rect(bx0 + 1, y1 - h, bx1, y1, colormap(mid));
        if h > 0 {
            c.frame(bx0 + 1, y1 - h, bx1, y1, [60, 60, 60]);
        }
    }
    c.line(x0 as f64, y1 as f64, x1 as f64, y1 as f64, BLACK);
    c.line(x0 as f64, y0 as f64, x0 as f64, y1 as f64, BLACK);
    for (x, l) in tick_labels(&ticks125(top), |tk| x0 + ((x1 - x0) as f64 * tk.ln() / lt).round() as i64, 2) {
        c.rect(x, y1, x + 1, y1 + 8, BLACK);
        if let Some(l) = l {
            c.text_centered(x, y1 + 14, 2, &l, BLACK);
        }
    }
    for j in 0..=4 {
        let v = ymax * j as f64 / 4.0;
        let y = y1 - ((y1 - y0) as f64 * j as f64 / 4.0).round() as i64;
        c.rect(x0 - 8, y, x0, y + 1, BLACK);
        if j > 0 {
            c.line(x0 as f64 + 1.0, y as f64, x1 as f64, y as f64, [235, 235, 235]);
        }
        let s = label(v);
        c.text(x0 - 14 - Canvas::text_width(&s, 2), y - 8, 2, &s, BLACK);
    }
    // Median and 95th percentile markers; none without an ok triangle.
    if n == 0 {
        c.text_centered((x0 + x1) / 2, (y0 + y1) / 2, 2, "no ok triangle: median n/a", DEGENERATE_COLOUR);
    }
    for (q, v, col) in [("median", p[4], [20, 20, 20]), ("p95", p[6], [200, 30, 30])].into_iter().filter(|_| n > 0) {
        let x = x0 as f64 + (x1 - x0) as f64 * v.max(1.0).ln() / lt;
        for y in (y0..y1).step_by(6) {
            c.line(x, y as f64, x, (y + 3) as f64, col);
        }
        c.text_inside(x as i64 + 4, y0 + if q == "p95" { 20 } else { 2 }, 1, &format!("{q} {v:.2}"), col);
    }
    c.text_centered((x0 + x1) / 2, y1 + 44, 2, "anisotropy sqrt(l0/l1), log scale", BLACK);
    c.text(16, y0 - 24, 2, "triangles", BLACK);
    c
}

/// The pictures' file names in `dir` for the mesh file `source`.
pub fn paths(dir: &Path, source: &Path) -> Vec<PathBuf> {
    let stem = source.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "mesh".into());
    ["hist", "uv-anisotropy", "uv-status", "mesh-anisotropy", "mesh-status"].iter().map(|k| dir.join(format!("{stem}-{k}.png"))).collect()
}

/// Stage every picture at [`paths`] in `out` (the caller commits).
pub fn all(out: &mut Outputs, paths: &[PathBuf], source: &Path, m: &Mesh, f: &TriangleFacts, v_down: bool) -> Result<()> {
    let name = source.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let scale = AnisoScale::of(f);
    let aniso = |t: usize| aniso_colour(f, &scale, t);
    let status = |t: usize| status_colour(f, t);
    let mirrored = |t: usize| status_colour(f, t) == MIRRORED_COLOUR;
    let outlined = |t: usize| matches!(status_colour(f, t), DEGENERATE_COLOUR | NEAR_DEGENERATE_COLOUR);
    let mut pics: Vec<Canvas> = Vec::new();
    pics.push(histogram(&name, f));
    let mut c = uv_picture(&name, m, &aniso, &mirrored, &outlined, v_down, "UV layout by anisotropy (mirrored hatched)");
    aniso_legend(&mut c, &scale);
    pics.push(c);
    let mut c = uv_picture(&name, m, &status, &mirrored, &outlined, v_down, "UV layout by status");
    status_legend(&mut c, f);
    pics.push(c);
    let mut c = mesh_picture(&name, m, &aniso, "mesh by anisotropy");
    aniso_legend(&mut c, &scale);
    pics.push(c);
    let mut c = mesh_picture(&name, m, &status, "mesh by status");
    status_legend(&mut c, f);
    pics.push(c);
    for (p, canvas) in paths.iter().zip(pics) {
        out.bytes(p, &canvas.png()?)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Wide histograms (anisotropy up to 10⁶): no two labels touch, the
    /// first tick keeps its label, every tick keeps its mark.
    #[test]
    fn tick_labels_never_overlap() {
        for top in [2.0, 10.0, 1e3, 1e6, 1e9] {
            for s in [1, 2] {
                let ticks = ticks125(top);
                let lt = f64::ln(top);
                let placed = tick_labels(&ticks, |tk| 110 + (750.0 * tk.ln() / lt).round() as i64, s);
                assert_eq!(placed.len(), ticks.len());
                assert!(placed[0].1.is_some());
                let spans: Vec<(i64, i64)> = placed
                    .iter()
                    .filter_map(|(x, l)| l.as_ref().map(|l| (x - Canvas::text_width(l, s) / 2, x + Canvas::text_width(l, s) / 2)))
                    .collect();
                for w in spans.windows(2) {
                    assert!(w[1].0 > w[0].1, "top {top} scale {s}: labels {w:?} overlap");
                }
            }
        }
    }

    /// Text near an edge is moved in, never clipped.
    #[test]
    fn text_inside_stays_on_the_canvas() {
        let mut c = Canvas::new(100, 40);
        c.text_inside(90, 35, 1, "(12.5,0.99)", BLACK);
        let cols: Vec<usize> = (0..c.w).filter(|&x| (0..c.h).any(|y| c.px[y * c.w + x] == BLACK)).collect();
        assert!(cols.len() > 40, "most of the label is drawn");
        assert!(*cols.last().unwrap() < c.w - 1 && cols[0] > 0);
    }
}
