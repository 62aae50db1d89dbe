//! The default camera of `texspace relight`: a view direction that shows
//! the mesh well, and the eye distance and target that fit every vertex in
//! the image.

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let l = dot(a, a).sqrt();
    a.map(|c| c / l)
}

/// The default view direction (unit, from the mesh towards the eye): from
/// the front (+z), a little right and above (+y up) — or, when the mesh is
/// clearly longer across that view than along it, the same turned 90° about
/// the up axis (from +x), whichever fills more of a `aspect` image with the
/// mesh's projected bounding box (the front wins unless the side fills 25 %
/// more).
pub fn default_view_direction(positions: &[[f32; 3]], upv: [f32; 3], aspect: f32) -> [f64; 3] {
    let unit32 = |d: [f32; 3]| unit(d.map(f64::from));
    let front = unit32([0.45, 0.55, 1.0]);
    let l = len(upv);
    if !(l > 0.0 && l.is_finite()) {
        return front;
    }
    let side = unit32(rotate_about([0.45, 0.55, 1.0], upv.map(|c| c / l), std::f32::consts::FRAC_PI_2));
    let fill = |d: [f64; 3]| -> f64 {
        let (w, h) = projected_extent(positions, d, upv);
        let frame_w = w.max(h * aspect as f64);
        if frame_w > 0.0 {
            w * h / (frame_w * frame_w / aspect as f64)
        } else {
            0.0
        }
    };
    if fill(side) > 1.25 * fill(front) {
        side
    } else {
        front
    }
}

/// Width and height of the mesh's bounding box seen along `-d` (parallel
/// projection, `upv` up).
pub fn projected_extent(positions: &[[f32; 3]], d: [f64; 3], upv: [f32; 3]) -> (f64, f64) {
    let u0 = upv.map(f64::from);
    let r = cross(u0, d);
    let u = cross(d, r);
    let dot = |a: [f64; 3], p: &[f32; 3]| dot(a, p.map(f64::from));
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for p in positions {
        let (x, y) = (dot(r, p), dot(u, p));
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    (x1 - x0, y1 - y0)
}

/// The default camera: looking along `-dir` (`dir`: unit, from the target
/// towards the eye) at the mesh, placed so that every vertex is inside the
/// view with a `margin` (fraction of the half-width) to spare. Returns
/// `(eye, target, orthographic height)`. `target`: fixed by the user, else
/// the centre of the mesh's projected extent.
pub fn fit_camera(positions: &[[f32; 3]], dir: [f64; 3], upv: [f32; 3], fov_y: f32, aspect: f32, ortho: bool, target: Option<[f32; 3]>) -> ([f32; 3], [f32; 3], f32) {
    const MARGIN: f64 = 0.05;
    let f = dir.map(|c| -c);
    let mut r = cross(f, upv.map(f64::from));
    if !(dot(r, r) > 1e-12) {
        r = cross(f, [0.0, 0.0, 1.0]);
    }
    let r = unit(r);
    let u = cross(r, f);
    let (lo, hi) = positions.iter().fold(([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]), |(lo, hi), p| {
        (std::array::from_fn(|k| lo[k].min(p[k] as f64)), std::array::from_fn(|k| hi[k].max(p[k] as f64)))
    });
    let centre: [f64; 3] = std::array::from_fn(|k| 0.5 * (lo[k] + hi[k]));
    let coords = |c: [f64; 3], p: &[f32; 3]| {
        let q = [p[0] as f64 - c[0], p[1] as f64 - c[1], p[2] as f64 - c[2]];
        (dot(q, r), dot(q, u), dot(q, dir))
    };
    let extent = |c: [f64; 3]| {
        positions.iter().fold([f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY], |e, p| {
            let (x, y, _) = coords(c, p);
            [e[0].min(x), e[1].max(x), e[2].min(y), e[3].max(y)]
        })
    };
    let mut t = match target {
        Some(t) => t.map(f64::from),
        None => {
            let e = extent(centre);
            let (xm, ym) = (0.5 * (e[0] + e[1]), 0.5 * (e[2] + e[3]));
            std::array::from_fn(|k| centre[k] + r[k] * xm + u[k] * ym)
        }
    };
    // Perspective: near parts look larger; re-centre on the projected
    // extent (a few fixed-point steps).
    if !ortho && target.is_none() {
        let ty = (0.5 * (fov_y as f64).to_radians()).tan();
        let tx = ty * aspect as f64;
        for _ in 0..4 {
            let d = positions.iter().fold(0f64, |d, p| {
                let (x, y, z) = coords(t, p);
                d.max(z + x.abs() / tx).max(z + y.abs() / ty)
            });
            let e = positions.iter().fold([f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY], |e, p| {
                let (x, y, z) = coords(t, p);
                let w = (d - z).max(1e-9 * d);
                [e[0].min(x / w), e[1].max(x / w), e[2].min(y / w), e[3].max(y / w)]
            });
            let (xm, ym) = (0.5 * (e[0] + e[1]) * d, 0.5 * (e[2] + e[3]) * d);
            t = std::array::from_fn(|k| t[k] + r[k] * xm + u[k] * ym);
        }
    }
    let radius = positions.iter().fold(0f64, |m, p| {
        let (x, y, z) = coords(t, p);
        m.max((x * x + y * y + z * z).sqrt())
    });
    let radius = if radius > 0.0 { radius } else { 1.0 };
    let e = extent(t);
    let half_w = e[0].abs().max(e[1].abs()).max(1e-9 * radius);
    let half_h = e[2].abs().max(e[3].abs()).max(1e-9 * radius);
    let (dist, height) = if ortho {
        (2.0 * radius + 1.0 * radius, 2.0 * half_h.max(half_w / aspect as f64) * (1.0 + MARGIN))
    } else {
        let ty = (0.5 * (fov_y as f64).to_radians()).tan() * (1.0 - MARGIN);
        let tx = ty * aspect as f64;
        let d = positions.iter().fold(0f64, |d, p| {
            let (x, y, z) = coords(t, p);
            d.max(z + x.abs() / tx).max(z + y.abs() / ty)
        });
        // In front of every vertex, whatever the fit gave.
        (d.max(positions.iter().fold(0f64, |m, p| m.max(coords(t, p).2)) + 1e-3 * radius), 0.0)
    };
    let eye = std::array::from_fn(|k| (t[k] + dir[k] * dist) as f32);
    (eye, t.map(|c| c as f32), height as f32)
}

pub(crate) fn sub(a: [f32; 3], b: [f32; 3]) -> [f32; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn len(a: [f32; 3]) -> f32 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

/// Rotates `v` about the unit axis `k` by `angle` (Rodrigues).
pub(crate) fn rotate_about(v: [f32; 3], k: [f32; 3], angle: f32) -> [f32; 3] {
    let (s, c) = angle.sin_cos();
    let d = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
    let x = [k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]];
    [0, 1, 2].map(|i| v[i] * c + x[i] * s + k[i] * d * (1.0 - c))
}

