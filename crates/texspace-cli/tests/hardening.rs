//! Issue 10 through the built binary: outputs (devices, FIFOs, inputs,
//! duplicates, all or none, interrupts), a closed stdout, hostile files,
//! arguments, counts and plots. Every hostile file is made here.

use npyz::WriterBuilder;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_texspace"))
}

fn write<T: npyz::AutoSerialize + Copy>(path: &Path, shape: &[u64], data: &[T]) {
    let f = std::fs::File::create(path).unwrap();
    let mut w = npyz::WriteOptions::new().default_dtype().shape(shape).writer(f).begin_nd().unwrap();
    w.extend(data.iter().copied()).unwrap();
    w.finish().unwrap();
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

fn hidden(dir: &Path) -> Vec<String> {
    names(dir).into_iter().filter(|n| n.starts_with('.')).collect()
}

/// One triangle soup of `t` triangles (3t rows), f32.
fn soup(dir: &Path, t: usize) -> (PathBuf, PathBuf) {
    let (mut p, mut uv) = (Vec::with_capacity(9 * t), Vec::with_capacity(6 * t));
    for i in 0..t {
        let x = (i % 1000) as f32;
        let y = (i / 1000) as f32;
        p.extend_from_slice(&[x, y, 0.0, x + 1.0, y, 0.0, x, y + 1.0, 0.1]);
        uv.extend_from_slice(&[x / 1000.0, 0.0, (x + 0.5) / 1000.0, 0.0, x / 1000.0, 0.01]);
    }
    let (pp, up) = (dir.join("p.npy"), dir.join("uv.npy"));
    write(&pp, &[3 * t as u64, 3], &p);
    write(&up, &[3 * t as u64, 2], &uv);
    (pp, up)
}

fn frames(p: &Path, uv: &Path) -> Command {
    let mut c = bin();
    c.arg("frames").arg("--positions").arg(p).arg("--uvs").arg(uv);
    c
}

fn err(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[cfg(unix)]
fn is_char_device(p: &Path) -> bool {
    use std::os::unix::fs::FileTypeExt;
    std::fs::metadata(p).unwrap().file_type().is_char_device()
}

#[cfg(unix)]
fn mkfifo(p: &Path) {
    let s = Command::new("mkfifo").arg(p).status().unwrap();
    assert!(s.success(), "mkfifo");
}

/// `--out /dev/null` writes into the device; it stays a character device
/// (the old code renamed a regular file over it, as root).
#[cfg(unix)]
#[test]
fn dev_null_stays_a_device() {
    let d = tempfile::tempdir().unwrap();
    let (p, uv) = soup(d.path(), 10);
    let o = frames(&p, &uv).args(["--out", "/dev/null", "--status", "/dev/null"]).output().unwrap();
    if !is_char_device(Path::new("/dev/null")) {
        // The old code replaced it (as root): put the device back first.
        let _ = Command::new("sh").args(["-c", "rm -f /dev/null && mknod -m 666 /dev/null c 1 3"]).status();
        panic!("/dev/null was replaced by a regular file (restored: {})", is_char_device(Path::new("/dev/null")));
    }
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(names(d.path()), ["p.npy", "uv.npy"]);
}

/// A FIFO is written into: the reader gets the whole .npy and the FIFO
/// is still a FIFO.
#[cfg(unix)]
#[test]
fn fifo_is_written_into() {
    use std::os::unix::fs::FileTypeExt;
    let d = tempfile::tempdir().unwrap();
    let (p, uv) = soup(d.path(), 10);
    let fifo = d.path().join("pipe");
    mkfifo(&fifo);
    let f2 = fifo.clone();
    let reader = std::thread::spawn(move || std::fs::read(&f2).unwrap());
    let o = frames(&p, &uv).arg("--out").arg(&fifo).output().unwrap();
    // Replaced by a regular file (the old code): the reader waits on the
    // old FIFO forever; fail without joining it.
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced: {}", err(&o));
    if !o.status.success() {
        // Release the reader, then fail.
        drop(std::fs::OpenOptions::new().write(true).open(&fifo));
        panic!("{}", err(&o));
    }
    let bytes = reader.join().unwrap();
    let npy = npyz::NpyFile::new(&bytes[..]).unwrap();
    assert_eq!(npy.shape(), &[10, 3, 3]);
    assert!(std::fs::metadata(&fifo).unwrap().file_type().is_fifo(), "the FIFO was replaced");
    assert!(hidden(d.path()).is_empty(), "{:?}", hidden(d.path()));
}

/// An output that is an input (same path, or a hard link: same device and
/// inode), and two outputs naming the same file, are refused before
/// anything is read or written.
#[test]
fn outputs_never_overwrite_inputs_or_each_other() {
    let d = tempfile::tempdir().unwrap();
    let (p, uv) = soup(d.path(), 4);
    let before = std::fs::read(&p).unwrap();
    let o = frames(&p, &uv).arg("--out").arg(&p).output().unwrap();
    assert!(!o.status.success());
    assert!(err(&o).contains("also an input"), "{}", err(&o));
    let link = d.path().join("link.npy");
    std::fs::hard_link(&uv, &link).unwrap();
    let o = frames(&p, &uv).arg("--out").arg(&link).output().unwrap();
    assert!(!o.status.success() && err(&o).contains("also an input"), "{}", err(&o));
    let o = frames(&p, &uv).arg("--out").arg(d.path().join("m.npy")).arg("--status").arg(d.path().join("./m.npy")).output().unwrap();
    assert!(!o.status.success() && err(&o).contains("the same file"), "{}", err(&o));
    assert_eq!(std::fs::read(&p).unwrap(), before);
    assert_eq!(names(d.path()), ["link.npy", "p.npy", "uv.npy"]);
}

/// `relight --out t.ptm --texture t.ptm` is refused before rendering and
/// the texture kept (the old code rendered, then wrote the PNG over it).
#[test]
fn relight_refuses_to_overwrite_its_texture() {
    let d = tempfile::tempdir().unwrap();
    let lp = photo_set(d.path());
    let t = d.path().join("t.ptm");
    let o = bin().args(["ptm", "fit"]).arg(&lp).arg("--out").arg(&t).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let before = std::fs::read(&t).unwrap();
    let o = bin().args(["relight", "quad", "--samples", "1", "--size", "8x6", "--texture"]).arg(&t).arg("--out").arg(&t).output().unwrap();
    assert!(!o.status.success(), "accepted");
    assert!(err(&o).contains("also an input"), "{}", err(&o));
    assert_eq!(std::fs::read(&t).unwrap(), before);
}

/// Several outputs, one of which cannot be written (a folder, a missing
/// folder): nothing is written, and no folder is made.
#[test]
fn all_outputs_or_none() {
    let d = tempfile::tempdir().unwrap();
    let (p, uv) = soup(d.path(), 4);
    std::fs::create_dir(d.path().join("adir")).unwrap();
    let o = frames(&p, &uv).arg("--out").arg(d.path().join("m.npy")).arg("--status").arg(d.path().join("adir")).output().unwrap();
    assert!(!o.status.success() && err(&o).contains("--status"), "{}", err(&o));
    let o = frames(&p, &uv).arg("--out").arg(d.path().join("m.npy")).arg("--status").arg(d.path().join("nowhere/s.npy")).output().unwrap();
    assert!(!o.status.success() && err(&o).contains("does not exist"), "{}", err(&o));
    assert_eq!(names(d.path()), ["adir", "p.npy", "uv.npy"]);
    assert!(names(&d.path().join("adir")).is_empty());
}

/// A photograph set whose luminance is a biquadratic (a PTM fits it).
fn photo_set(dir: &Path) -> PathBuf {
    let mut lp = String::from("8\n");
    for i in 0..8 {
        let (a, e) = (i as f32 * 0.785, if i % 2 == 0 { 0.5f32 } else { 1.0 });
        let l = [e.cos() * a.cos(), e.cos() * a.sin(), e.sin()];
        let img = image::RgbImage::from_fn(8, 6, |x, _| image::Rgb([(100.0 + 60.0 * l[0] + 10.0 * x as f32) as u8; 3]));
        let name = format!("p{i}.png");
        img.save(dir.join(&name)).unwrap();
        lp.push_str(&format!("{name} {} {} {}\n", l[0], l[1], l[2]));
    }
    let p = dir.join("set.lp");
    std::fs::write(&p, lp).unwrap();
    p
}

/// PTM and PNG outputs go through a temporary file and a rename: an
/// existing output hard-linked elsewhere is replaced, not written in place
/// (the old code wrote both in place, so the other name changed too).
#[test]
fn ptm_and_png_outputs_are_renamed_into_place() {
    let d = tempfile::tempdir().unwrap();
    let lp = photo_set(d.path());
    let (ptm, keep) = (d.path().join("fit.ptm"), d.path().join("keep.ptm"));
    std::fs::write(&keep, b"keep me").unwrap();
    std::fs::hard_link(&keep, &ptm).unwrap();
    let o = bin().args(["ptm", "fit"]).arg(&lp).arg("--out").arg(&ptm).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(std::fs::read(&keep).unwrap(), b"keep me", "the PTM was written in place");
    assert!(std::fs::read(&ptm).unwrap().starts_with(b"PTM_1.2"));
    let (png, keep2) = (d.path().join("r.png"), d.path().join("keep.png"));
    std::fs::write(&keep2, b"keep me too").unwrap();
    std::fs::hard_link(&keep2, &png).unwrap();
    let o = bin().args(["relight", "quad", "--samples", "1", "--size", "16x12", "--texture"]).arg(&ptm).arg("--out").arg(&png).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    assert_eq!(std::fs::read(&keep2).unwrap(), b"keep me too", "the PNG was written in place");
    assert_eq!(image::open(&png).unwrap().width(), 16);
    // The photographs are inputs of `ptm fit` too (the same file by inode:
    // a .ptm name hard-linked to a photograph).
    std::fs::hard_link(d.path().join("p3.png"), d.path().join("p3.ptm")).unwrap();
    let o = bin().args(["ptm", "fit"]).arg(&lp).arg("--out").arg(d.path().join("p3.ptm")).output().unwrap();
    assert!(!o.status.success() && err(&o).contains("also an input"), "{}", err(&o));
    assert!(hidden(d.path()).is_empty(), "{:?}", hidden(d.path()));
}

/// SIGINT / SIGTERM while outputs are being written: the hidden temporary
/// files are removed and the exit status is 130 / 143.
#[cfg(unix)]
#[test]
fn interrupt_removes_temporary_files() {
    let d = tempfile::tempdir().unwrap();
    let (p, uv) = soup(d.path(), 400_000);
    for (sig, code) in [("-INT", 130), ("-TERM", 143)] {
        let mut child = frames(&p, &uv)
            .arg("--out")
            .arg(d.path().join("m.npy"))
            .arg("--status")
            .arg(d.path().join("s.npy"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Wait for a temporary file to exist, then interrupt.
        let start = Instant::now();
        while hidden(d.path()).is_empty() && start.elapsed() < Duration::from_secs(60) {
            if child.try_wait().unwrap().is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(child.try_wait().unwrap().is_none(), "finished before it could be interrupted; make the input larger");
        let k = Command::new("kill").arg(sig).arg(child.id().to_string()).status().unwrap();
        assert!(k.success());
        let st = child.wait().unwrap();
        assert_eq!(st.code(), Some(code), "{sig}: {st:?}");
        assert!(hidden(d.path()).is_empty(), "{sig} left {:?}", hidden(d.path()));
        assert_eq!(names(d.path()), ["p.npy", "uv.npy"], "{sig}");
    }
}

/// Standard output closed by its reader (`| head -1`): no panic, success.
#[test]
fn closed_stdout_is_not_a_crash() {
    let d = tempfile::tempdir().unwrap();
    let lp = photo_set(d.path());
    for args in [vec!["ptm".to_string(), "info".into(), lp.display().to_string()], vec!["demo".into(), "--lon".into(), "8".into(), "--lat".into(), "4".into(), "--cell".into(), "32x16".into(), "--texels".into(), "8".into(), "--samples".into(), "1".into(), "--out-dir".into(), d.path().join("demo").display().to_string()]] {
        let mut child = bin().args(&args).stdout(Stdio::piped()).stderr(Stdio::piped()).spawn().unwrap();
        drop(child.stdout.take());
        let o = child.wait_with_output().unwrap();
        assert!(o.status.success(), "{args:?}: {:?} {}", o.status, err(&o));
        assert!(!err(&o).contains("panicked"), "{}", err(&o));
    }
    // The demo still wrote its files.
    assert!(d.path().join("demo/demo-contact-sheet.png").is_file());
}

/// A .npy header whose shape product overflows, or that declares more
/// data than the file holds, is an error (the old code read the first as
/// an empty array).
#[test]
fn npy_sizes_are_checked_against_the_file() {
    let d = tempfile::tempdir().unwrap();
    let (p, _) = soup(d.path(), 1);
    let header = |shape: &str| {
        let mut h = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': {shape}, }}");
        while (h.len() + 11) % 64 != 0 {
            h.push(' ');
        }
        h.push('\n');
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend((h.len() as u16).to_le_bytes());
        b.extend(h.as_bytes());
        b
    };
    let over = d.path().join("over.npy");
    std::fs::write(&over, header("(6148914691236517206, 3)")).unwrap();
    let o = frames(&p, &over).output().unwrap();
    assert!(!o.status.success(), "accepted: {}", err(&o));
    assert!(err(&o).contains("over.npy") && err(&o).contains("overflows"), "{}", err(&o));
    let short = d.path().join("short.npy");
    let mut b = header("(3, 2)");
    b.extend([0u8; 12]);
    std::fs::write(&short, b).unwrap();
    let o = frames(&p, &short).output().unwrap();
    assert!(!o.status.success() && err(&o).contains("24 bytes of data, but the file holds 12"), "{}", err(&o));
}

/// Random bytes named .obj, and an empty file: "no faces found", exit 1
/// (the old code said "0 triangles" and succeeded).
#[test]
fn a_file_without_faces_is_an_error() {
    let d = tempfile::tempdir().unwrap();
    let junk = d.path().join("junk.obj");
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let bytes: Vec<u8> = (0..4096).map(|_| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x as u8 & 0x7f | 0x20
    }).collect();
    std::fs::write(&junk, bytes).unwrap();
    let empty = d.path().join("empty.obj");
    std::fs::write(&empty, b"").unwrap();
    for f in [&junk, &empty] {
        for cmd in ["frames", "stats"] {
            let o = bin().arg(cmd).arg(f).output().unwrap();
            assert!(!o.status.success(), "{cmd} {}: {}", f.display(), err(&o));
            assert!(err(&o).contains("no faces found in"), "{}", err(&o));
        }
    }
}

/// Bytes from a file never reach the terminal raw: escape sequences are
/// escaped and long tokens cut.
#[test]
fn file_bytes_in_errors_are_escaped_and_cut() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("evil.obj");
    let mut b = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/\x1b[2J\x1b]0;pwned\x07".to_vec();
    b.extend(std::iter::repeat_n(b'A', 5000));
    b.push(b'\n');
    std::fs::write(&f, b).unwrap();
    let o = bin().arg("stats").arg(&f).output().unwrap();
    assert!(!o.status.success());
    let e = err(&o);
    assert!(!e.contains('\x1b') && !e.contains('\x07'), "{e:?}");
    assert!(e.len() < 600, "{} bytes: {e}", e.len());
    assert!(e.contains("evil.obj") && e.contains("line 5"), "{e}");
}

/// `--rule -1` reaches the rule parser (not clap's "unexpected argument")
/// and is refused with the reason.
#[test]
fn negative_fixed_rule_is_refused_with_a_reason() {
    let d = tempfile::tempdir().unwrap();
    let (p, uv) = soup(d.path(), 1);
    for rule in ["-1", "0", "-0.5"] {
        let o = frames(&p, &uv).args(["--rule", rule]).output().unwrap();
        assert!(!o.status.success());
        assert!(err(&o).contains("must be a positive finite number"), "{rule}: {}", err(&o));
    }
    let o = frames(&p, &uv).args(["--rule", "0.5"]).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
}

/// A mesh whose sliver is degenerate in f32 and not in f64, mirrored.
fn sliver_obj(dir: &Path) -> PathBuf {
    let f = dir.join("sliver.obj");
    std::fs::write(
        &f,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\n\
         vt 0 0\nvt 1 0\nvt 0 1\nvt 1 1\nvt 0.5 0.0000001\n\
         f 1/1 2/2 3/3\nf 2/2 4/4 3/3\nf 1/1 2/5 3/2\n",
    )
    .unwrap();
    f
}

fn summary_numbers(line: &str) -> Vec<usize> {
    let head = line.split(" mirrored").next().unwrap();
    head.split(|c: char| !c.is_ascii_digit()).filter(|s| !s.is_empty()).map(|s| s.parse().unwrap()).collect()
}

/// One definition of each count: `stats` and `frames` agree (both decide
/// degeneracy in f32 by default, and say so); the parts add up to the
/// total; with --precision f64 both agree again.
#[test]
fn stats_and_frames_count_alike() {
    let d = tempfile::tempdir().unwrap();
    let f = sliver_obj(d.path());
    for prec in ["f32", "f64"] {
        let o = bin().arg("frames").arg(&f).args(["--precision", prec]).output().unwrap();
        assert!(o.status.success(), "{}", err(&o));
        let line = err(&o).lines().find(|l| l.contains("triangles:")).unwrap().to_string();
        assert!(line.contains(&format!("decided in {prec}")), "{line}");
        let n = summary_numbers(&line);
        // total, ok, positions only, uvs only, both, non-finite, out of range, mirrored
        assert_eq!(n.len(), 8, "{line}");
        assert_eq!(n[1..7].iter().sum::<usize>(), n[0], "parts must add up: {line}");
        let o = bin().arg("stats").arg(&f).args(["--json", "--precision", prec]).output().unwrap();
        assert!(o.status.success(), "{}", err(&o));
        let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        let s = &r["status"];
        let got = [r["triangles"].as_u64(), s["ok"].as_u64(), s["degenerate_positions"].as_u64(), s["degenerate_uvs"].as_u64(), s["degenerate_both"].as_u64(), s["non_finite"].as_u64(), s["out_of_range"].as_u64(), r["mirrored"].as_u64()];
        let got: Vec<usize> = got.iter().map(|x| x.unwrap() as usize).collect();
        assert_eq!(got, n, "{prec}: stats {got:?} vs frames {line}");
        assert_eq!(r["precision"], prec);
        if prec == "f32" {
            assert_eq!((n[1], n[3], n[7]), (2, 1, 0), "the sliver is degenerate in f32: {line}");
        } else {
            assert_eq!((n[1], n[3], n[7]), (3, 0, 1), "the sliver is ok and mirrored in f64: {line}");
        }
    }
    // Writing .glb from OBJ flips V: the message says what it counts (the
    // counts are texspace's frames, so with --tangent texspace; MikkTSpace
    // tangents, the default, print no status counts).
    let o = bin().arg("frames").arg(&f).args(["--tangent", "texspace"]).arg("--out").arg(d.path().join("s.glb")).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    assert!(err(&o).contains("converted to glTF's V down"), "{}", err(&o));
}

fn png(p: &Path) -> image::RgbImage {
    image::open(p).unwrap().to_rgb8()
}

const OK_COLOUR: [u8; 3] = [95, 150, 210];
const MIRRORED_COLOUR: [u8; 3] = [240, 140, 30];

/// Pixels of exactly colour `c` and their bounding box width.
fn colour_stats(img: &image::RgbImage, c: [u8; 3]) -> (usize, u32) {
    let (mut n, mut x0, mut x1) = (0, u32::MAX, 0);
    for (x, _, p) in img.enumerate_pixels() {
        if p.0 == c {
            n += 1;
            x0 = x0.min(x);
            x1 = x1.max(x);
        }
    }
    (n, if n == 0 { 0 } else { x1 - x0 + 1 })
}

/// The UV picture fits the UV bounds (UVs in [0.55, 1.45] fill the plot's
/// width, where the old view added the unit square and left it a third
/// empty), and a mirrored island on top of its twin leaves both visible.
#[test]
fn uv_plot_fits_the_layout_and_shows_mirrored_twins() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("wide.obj");
    // A quad with UVs in [0.55, 1.45]², and its mirror image (x → −x,
    // corners reversed so the normal stays +z) on the same UVs, so Δ < 0,
    // listed after it.
    std::fs::write(
        &f,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 0\nv -1 0 0\nv -1 1 0\nv 0 1 0\n\
         vt 0.55 0.55\nvt 1.45 0.55\nvt 1.45 1.45\nvt 0.55 1.45\n\
         f 1/1 2/2 3/3 4/4\nf 5/1 8/4 7/3 6/2\n",
    )
    .unwrap();
    let plots = d.path().join("plots");
    let o = bin().arg("stats").arg(&f).arg("--plot").arg(&plots).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let img = png(&plots.join("wide-uv-status.png"));
    let (ok_n, ok_w) = colour_stats(&img, OK_COLOUR);
    let (mi_n, mi_w) = colour_stats(&img, MIRRORED_COLOUR);
    assert!(ok_w.max(mi_w) >= 700, "the layout spans {} of the picture's {} pixels", ok_w.max(mi_w), img.width());
    // Both islands visible where they overlap: each colour covers at least
    // a fifth of the other's bounding box area.
    assert!(ok_n > 0 && mi_n > 0, "one island hides the other: ok {ok_n} px, mirrored {mi_n} px");
    assert!(ok_n.min(mi_n) * 5 >= ok_n.max(mi_n) / 2, "ok {ok_n} px, mirrored {mi_n} px");
}

/// Where no triangle is valid, the histogram and the report say n/a, not
/// a median of 0.
#[test]
fn no_valid_triangle_is_not_a_median_of_zero() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("flat.obj");
    std::fs::write(&f, "v 0 0 0\nv 1 0 0\nv 2 0 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n").unwrap();
    let o = bin().arg("stats").arg(&f).output().unwrap();
    assert!(o.status.success(), "{}", err(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("n/a") && !text.contains("p50=0.0000"), "{text}");
    let o = bin().arg("stats").arg(&f).arg("--json").output().unwrap();
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(r["anisotropy"]["p50"].is_null(), "{}", r["anisotropy"]);
}
