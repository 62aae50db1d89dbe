//! The C call against the Rust call on the same mesh, in one process: loads
//! the installed `libtexspace.so` as a C program would (`dlopen`), then on a
//! UV sphere times, alternately and in the same repetition, the core's
//! `batch::frames` / `batch::lights` (4 lights) and the library's
//! `texspace_frames_f32` / `texspace_lights_f32` on the same arrays, and
//! `texspace_frames_f32` once more from an interleaved 32-byte vertex buffer.
//! Prints medians and the median of the per-repetition ratios C/Rust, for
//! all cores and for one thread, with the default checks (every input
//! scanned before anything is written) and with `TEXSPACE_FLAG_SINGLE_PASS`.
//! Run by `bench/run.sh`.
//!
//! `cargo run --release -p texspace-c --example bench -- LIBTEXSPACE.so [ROWS] [REPS]`

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::time::Instant;
use texspace_core::{batch, BatchOptions, Lights, MeshView, Status};

const LIGHTS: [[f32; 3]; 4] = [[0.3, 0.9, 0.3], [-1.0, 0.2, 0.1], [0.0, 0.0, 1.0], [0.5, -0.5, 0.7]];

#[link(name = "dl")]
extern "C" {
    fn dlopen(filename: *const c_char, flag: c_int) -> *mut c_void;
    fn dlsym(handle: *mut c_void, symbol: *const c_char) -> *mut c_void;
    fn dlerror() -> *const c_char;
}

/// The header's `texspace_options` (size, rule, fixed_scale, depth, mode, threads, flags).
#[repr(C)]
#[derive(Clone, Copy)]
struct Options(u32, u32, f32, f32, u32, u32, u32);

type FramesF32 = unsafe extern "C" fn(
    *mut f32, *mut u8, *const u32, usize, *const f32, usize, *const f32, usize, usize, *const Options,
) -> c_int;
type LightsF32 = unsafe extern "C" fn(
    *mut f32, *mut u8, *const f32, usize, c_int, *const u32, usize, *const f32, usize, *const f32, usize, usize,
    *const Options,
) -> c_int;

unsafe fn symbol(lib: *mut c_void, name: &str) -> *mut c_void {
    let s = dlsym(lib, CString::new(name).unwrap().as_ptr());
    assert!(!s.is_null(), "{name} not found");
    s
}

type Mesh = (Vec<[f32; 3]>, Vec<[f32; 2]>, Vec<[u32; 3]>);

/// A UV sphere: `rows × 2·rows` quads, two triangles each, seam duplicated.
fn sphere(rows: usize) -> Mesh {
    let cols = 2 * rows;
    let (mut p, mut c, mut ix) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..=rows {
        for k in 0..=cols {
            let (u, v) = (k as f64 / cols as f64, r as f64 / rows as f64);
            let (th, ph) = (2.0 * std::f64::consts::PI * u, std::f64::consts::PI * v);
            p.push([ph.sin() * th.cos(), ph.cos(), ph.sin() * th.sin()].map(|x| x as f32));
            c.push([u as f32, v as f32]);
        }
    }
    for r in 0..rows {
        for k in 0..cols {
            let a = (r * (cols + 1) + k) as u32;
            let (b, d) = (a + 1, a + cols as u32 + 1);
            ix.push([a, b, d]);
            ix.push([b, d + 1, d]);
        }
    }
    (p, c, ix)
}

fn ms(f: &mut dyn FnMut()) -> f64 {
    let s = Instant::now();
    f();
    s.elapsed().as_secs_f64() * 1e3
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// `reps` repetitions of Rust then C (order swapped every other one); the
/// medians and the median per-repetition ratio.
fn compare(name: &str, reps: usize, rust: &mut dyn FnMut(), c: &mut dyn FnMut()) {
    rust();
    c(); // warm-up: pages touched, pools started
    let (mut tr, mut tc, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..reps {
        let (r, x) = if i % 2 == 0 {
            let r = ms(rust);
            (r, ms(c))
        } else {
            let x = ms(c);
            (ms(rust), x)
        };
        tr.push(r);
        tc.push(x);
        ratio.push(x / r);
    }
    println!(
        "{name:52} Rust {:8.3} ms   C {:8.3} ms   C/Rust {:.3}",
        median(tr),
        median(tc),
        median(ratio)
    );
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let lib_path = args.get(1).expect("usage: bench LIBTEXSPACE.so [ROWS] [REPS]");
    let rows = args.get(2).map_or(1000, |s| s.parse().expect("ROWS"));
    let reps = args.get(3).map_or(21, |s| s.parse().expect("REPS"));
    let lib = unsafe { dlopen(CString::new(lib_path.as_str()).unwrap().as_ptr(), 2 /* RTLD_NOW */) };
    if lib.is_null() {
        panic!("dlopen {lib_path}: {}", unsafe { CStr::from_ptr(dlerror()) }.to_string_lossy());
    }
    let c_frames: FramesF32 = unsafe { std::mem::transmute(symbol(lib, "texspace_frames_f32")) };
    let c_lights: LightsF32 = unsafe { std::mem::transmute(symbol(lib, "texspace_lights_f32")) };
    let version: unsafe extern "C" fn() -> *const c_char = unsafe { std::mem::transmute(symbol(lib, "texspace_version")) };

    let (p, c, ix) = sphere(rows);
    let (t, v) = (ix.len(), p.len());
    println!(
        "UV sphere: {t} triangles, {v} vertices; f32, default rule; libtexspace {}",
        unsafe { CStr::from_ptr(version()) }.to_string_lossy()
    );
    let mesh = MeshView { positions: &p, uvs: &c, indices: Some(&ix) };
    let mut m = vec![[[0f32; 3]; 3]; t];
    let mut d = vec![[0f32; 3]; 4 * t];
    let mut st = vec![Status::OK; t];
    let mut st_c = vec![0u8; t];
    // xyz, a 12-byte gap (a normal), st, 4 bytes: 32 bytes a vertex.
    let mut vb = vec![0f32; 8 * v];
    for i in 0..v {
        vb[8 * i..8 * i + 3].copy_from_slice(&p[i]);
        vb[8 * i + 6..8 * i + 8].copy_from_slice(&c[i]);
    }
    for threads in [0u32, 1] {
        let opts = BatchOptions { threads: (threads != 0).then_some(threads as usize), ..Default::default() };
        let variants = [(Options(28, 0, 1.0, 1.0, 0, threads, 0), ""), (Options(28, 0, 1.0, 1.0, 0, threads, 1), ", single pass")];
        for (o, checks) in variants {
            let label = if threads == 0 { "all cores" } else { "one thread" };
            let label = format!("{label}{checks}");
            let (pp, cp, ip) = (p.as_ptr().cast::<f32>(), c.as_ptr().cast::<f32>(), ix.as_ptr().cast::<u32>());
            let (mp, dp, sp) = (m.as_mut_ptr().cast::<f32>(), d.as_mut_ptr().cast::<f32>(), st_c.as_mut_ptr());
            compare(
                &format!("frames, {label}"),
                reps,
                &mut || { let _ = batch::frames(&mesh, &opts, &mut m, &mut st).unwrap(); },
                &mut || assert_eq!(unsafe { c_frames(mp, sp, ip, t, pp, 0, cp, 0, v, &o) }, 0),
            );
            compare(
                &format!("4 lights, {label}"),
                reps,
                &mut || { let _ = batch::lights(&mesh, &opts, Lights::Directional(&LIGHTS), &mut d, &mut st).unwrap(); },
                &mut || {
                    let l = LIGHTS.as_ptr().cast::<f32>();
                    assert_eq!(unsafe { c_lights(dp, sp, l, 4, 0, ip, t, pp, 0, cp, 0, v, &o) }, 0)
                },
            );
            let vp = vb.as_ptr();
            compare(
                &format!("frames, interleaved buffer, {label}"),
                reps,
                &mut || { let _ = batch::frames(&mesh, &opts, &mut m, &mut st).unwrap(); },
                &mut || assert_eq!(unsafe { c_frames(mp, sp, ip, t, vp, 32, vp.wrapping_add(6), 32, v, &o) }, 0),
            );
        }
    }
}
