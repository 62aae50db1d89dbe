//! Hostile files (issue 10), generated here: references out of the folder,
//! FIFOs and directories where files are expected, declared sizes far
//! beyond the data (decompression bombs), lights that overflow, binary
//! garbage in messages. The memory cases run in a child process under
//! `ulimit -v` (4 GiB), where an unchecked allocation aborts.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use image::codecs::jpeg::JpegEncoder;
use image::ExtendedColorType;
use texspace_rti::{
    read_lp, read_lp_with, read_photographs, Limits, Ptm, RelightableTexture, RtiError,
};

/// A valid grayscale baseline JPEG of `w × h` whose every 8×8 block is
/// zero (mid gray): one-code Huffman tables make each block two bits, so
/// the stream is `w·h/256` bytes (a decompression bomb at 16384²).
/// `data`: the number of entropy-coded bytes to write (default: all).
fn zero_jpeg(w: u16, h: u16, data: Option<usize>) -> Vec<u8> {
    let mut j = vec![0xFF, 0xD8];
    // DQT: table 0, all ones.
    j.extend([0xFF, 0xDB, 0x00, 0x43, 0x00]);
    j.extend([1u8; 64]);
    // SOF0: 8-bit, h × w, one component (id 1, 1×1 sampling, table 0).
    j.extend([0xFF, 0xC0, 0x00, 0x0B, 0x08]);
    j.extend(h.to_be_bytes());
    j.extend(w.to_be_bytes());
    j.extend([0x01, 0x01, 0x11, 0x00]);
    // DHT: DC table 0 and AC table 0, each one code of length 1 (symbol 0:
    // DC difference 0; AC end of block).
    for class in [0x00u8, 0x10] {
        j.extend([0xFF, 0xC4, 0x00, 0x14, class]);
        let mut counts = [0u8; 16];
        counts[0] = 1;
        j.extend(counts);
        j.push(0x00);
    }
    // SOS: one component, tables 0/0, spectral 0..63.
    j.extend([0xFF, 0xDA, 0x00, 0x08, 0x01, 0x01, 0x00, 0x00, 0x3F, 0x00]);
    let blocks = (w as usize).div_ceil(8) * (h as usize).div_ceil(8);
    let n = data.unwrap_or((2 * blocks).div_ceil(8));
    j.resize(j.len() + n, 0x00);
    j.extend([0xFF, 0xD9]);
    j
}

/// A JPEG_LRGB `.ptm` of `w × h` whose nine planes are `plane`.
fn jpeg_lrgb_ptm(w: u32, h: u32, plane: &[u8]) -> Vec<u8> {
    let nine = |v: &str| vec![v; 9].join(" ");
    let order: Vec<String> = (0..9).map(|i| i.to_string()).collect();
    let mut out = format!(
        "PTM_1.2\nPTM_FORMAT_JPEG_LRGB\n{w}\n{h}\n1 1 1 1 1 1\n0 0 0 0 0 0\n90\n{}\n{}\n{}\n{}\n{}\n{}\n{}\n",
        nine("0"),
        nine("0"),
        nine("0"),
        order.join(" "),
        nine("-1"),
        nine(&plane.len().to_string()),
        nine("0"),
    )
    .into_bytes();
    for _ in 0..9 {
        out.extend_from_slice(plane);
    }
    out
}

fn rgb_jpeg(w: u32, h: u32) -> Vec<u8> {
    let mut out = Vec::new();
    let px: Vec<u8> = (0..w * h * 3).map(|i| (i * 7 % 251) as u8).collect();
    JpegEncoder::new_with_quality(&mut out, 90)
        .encode(&px, w, h, ExtendedColorType::Rgb8)
        .unwrap();
    out
}

/// A relight PTM/LRGB layout (`info.json` + three planes) of `w × h`
/// declared, with planes of `pw × ph`.
fn relight_dir(dir: &Path, size: (u32, u32), plane: (u32, u32)) {
    relight_layout(dir, size, plane, "lrgb", 9);
}

/// A relight PTM layout, `colorspace` `lrgb` (9 planes) or `rgb` (18).
fn relight_layout(
    dir: &Path,
    (w, h): (u32, u32),
    (pw, ph): (u32, u32),
    colorspace: &str,
    nplanes: usize,
) {
    std::fs::create_dir_all(dir).unwrap();
    let list = |v: &str| vec![v; nplanes].join(",");
    let info = format!(
        r#"{{"width": {w}, "height": {h}, "format": "jpg", "type": "ptm", "colorspace": "{colorspace}", "nplanes": {nplanes},
           "materials": [{{"scale": [{}], "bias": [{}]}}]}}"#,
        list("1"),
        list("0")
    );
    std::fs::write(dir.join("info.json"), info).unwrap();
    for j in 0..nplanes / 3 {
        std::fs::write(dir.join(format!("plane_{j}.jpg")), rgb_jpeg(pw, ph)).unwrap();
    }
}

fn mkfifo(p: &Path) -> bool {
    Command::new("mkfifo")
        .arg(p)
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// Runs `f` on a thread; fails the test if it has not returned in 20 s
/// (a reader blocked on a FIFO).
fn within_20s<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    rx.recv_timeout(Duration::from_secs(20))
        .unwrap_or_else(|_| panic!("{what}: still blocked after 20 s"))
}

fn png(p: &Path, w: u32, h: u32) {
    image::RgbImage::from_fn(w, h, |x, y| image::Rgb([x as u8 * 9, y as u8 * 9, 77]))
        .save(p)
        .unwrap();
}

// ---------------------------------------------------------------- references

#[test]
fn relight_plane_linked_out_of_its_folder_is_refused() {
    let d = common::scratch_dir("plane-link");
    relight_dir(&d.join("tex"), (8, 8), (8, 8));
    // A valid plane, but outside the layout's folder, linked in.
    std::fs::write(d.join("secret.jpg"), rgb_jpeg(8, 8)).unwrap();
    std::fs::remove_file(d.join("tex/plane_1.jpg")).unwrap();
    std::os::unix::fs::symlink(d.join("secret.jpg"), d.join("tex/plane_1.jpg")).unwrap();
    let e = RelightableTexture::open(d.join("tex")).unwrap_err();
    assert!(matches!(e, RtiError::Refused { .. }), "{e}");
    let m = e.to_string();
    assert!(
        m.contains("info.json") && m.contains("plane_1.jpg") && m.contains("outside"),
        "{m}"
    );
    // A link inside the folder is fine.
    std::fs::rename(d.join("secret.jpg"), d.join("tex/real.jpg")).unwrap();
    std::fs::remove_file(d.join("tex/plane_1.jpg")).unwrap();
    std::os::unix::fs::symlink("real.jpg", d.join("tex/plane_1.jpg")).unwrap();
    RelightableTexture::open(d.join("tex/info.json")).unwrap();
}

#[test]
fn relight_plane_that_is_a_fifo_or_a_directory_is_refused_without_blocking() {
    let d = common::scratch_dir("plane-fifo");
    relight_dir(&d, (8, 8), (8, 8));
    std::fs::remove_file(d.join("plane_2.jpg")).unwrap();
    if !mkfifo(&d.join("plane_2.jpg")) {
        println!("SKIP fifo case: mkfifo not available");
    } else {
        let dd = d.clone();
        let e = within_20s("plane_2.jpg is a FIFO", move || {
            RelightableTexture::open(&dd)
        })
        .unwrap_err();
        assert!(matches!(e, RtiError::Refused { .. }), "{e}");
        assert!(
            e.to_string().contains("plane_2.jpg") && e.to_string().contains("FIFO"),
            "{e}"
        );
        std::fs::remove_file(d.join("plane_2.jpg")).unwrap();
    }
    // A link to /dev/stdin resolves outside the folder (and is no file).
    std::os::unix::fs::symlink("/dev/stdin", d.join("plane_2.jpg")).unwrap();
    let dd = d.clone();
    let e = within_20s("plane_2.jpg links to /dev/stdin", move || {
        RelightableTexture::open(&dd)
    })
    .unwrap_err();
    assert!(matches!(e, RtiError::Refused { .. }), "{e}");
    std::fs::remove_file(d.join("plane_2.jpg")).unwrap();
    std::fs::create_dir(d.join("plane_2.jpg")).unwrap();
    let e = RelightableTexture::open(&d).unwrap_err();
    assert!(matches!(e, RtiError::Refused { .. }), "{e}");
    assert!(e.to_string().contains("directory"), "{e}");
}

#[test]
fn lp_photographs_outside_the_folder_are_refused() {
    let d = common::scratch_dir("lp-out");
    std::fs::create_dir_all(d.join("set")).unwrap();
    png(&d.join("outside.png"), 4, 4);
    png(&d.join("set/a.png"), 4, 4);
    // `..` climbing out.
    let lp = d.join("set/climb.lp");
    std::fs::write(&lp, "2\na.png 0 0 1\n../outside.png 0 1 1\n").unwrap();
    let e = read_lp(&lp).unwrap_err();
    assert!(matches!(e, RtiError::Refused { .. }), "{e}");
    assert!(
        e.to_string().contains("climb.lp") && e.to_string().contains("../outside.png"),
        "{e}"
    );
    // A link out of the folder.
    std::os::unix::fs::symlink(d.join("outside.png"), d.join("set/linked.png")).unwrap();
    let lp = d.join("set/link.lp");
    std::fs::write(&lp, "2\na.png 0 0 1\nlinked.png 0 1 1\n").unwrap();
    let entries = read_lp(&lp).unwrap();
    let e = read_photographs(&lp, &entries, &Limits::default()).unwrap_err();
    assert!(matches!(e, RtiError::Refused { .. }), "{e}");
    assert!(
        e.to_string().contains("linked.png") && e.to_string().contains("outside"),
        "{e}"
    );
    // An absolute path that exists is not read: it is looked up by name.
    let abs = d.join("outside.png");
    let lp = d.join("set/abs.lp");
    std::fs::write(&lp, format!("2\na.png 0 0 1\n{} 0 1 1\n", abs.display())).unwrap();
    let entries = read_lp(&lp).unwrap();
    assert_eq!(entries[1].image, d.join("set/outside.png"));
    let e = read_photographs(&lp, &entries, &Limits::default()).unwrap_err();
    assert!(matches!(e, RtiError::Io { .. }), "{e}");
}

#[test]
fn lp_photograph_that_is_a_fifo_is_refused_without_blocking() {
    let d = common::scratch_dir("lp-fifo");
    png(&d.join("a.png"), 4, 4);
    if !mkfifo(&d.join("b.png")) {
        println!("SKIP: mkfifo not available");
        return;
    }
    let lp = d.join("set.lp");
    std::fs::write(&lp, "2\na.png 0 0 1\nb.png 0 1 1\n").unwrap();
    let e = within_20s("b.png is a FIFO", move || {
        let entries = read_lp(&lp).unwrap();
        read_photographs(&lp, &entries, &Limits::default())
    })
    .unwrap_err();
    assert!(
        matches!(e, RtiError::Refused { .. }) && e.to_string().contains("FIFO"),
        "{e}"
    );
}

#[test]
fn lp_with_another_machines_absolute_paths_is_resolved_by_file_name() {
    let d = common::scratch_dir("lp-abs");
    png(&d.join("img_001.png"), 5, 3);
    png(&d.join("img_002.png"), 5, 3);
    let lp = d.join("capture.lp");
    std::fs::write(
        &lp,
        "2\nC:\\captures\\day 1\\img_001.png 0 0 1\n/home/someone/rti/img_002.png 0.5 0 1\n",
    )
    .unwrap();
    let entries = read_lp(&lp).unwrap();
    assert_eq!(entries[0].image, d.join("img_001.png"));
    assert_eq!(entries[1].image, d.join("img_002.png"));
    for e in &entries {
        let n = e
            .note
            .as_deref()
            .expect("a note saying how the path was resolved");
        assert!(
            n.contains("capture.lp") && n.contains("absolute path") && n.contains("img_00"),
            "{n}"
        );
    }
    let photos = read_photographs(&lp, &entries, &Limits::default()).unwrap();
    assert_eq!(photos.len(), 2);
    assert_eq!(photos[1].dimensions(), (5, 3));
    // `/dev/stdin` listed is looked up as a file named `stdin` here.
    std::fs::write(&lp, "1\n/dev/stdin 0 0 1\n").unwrap();
    let entries = read_lp(&lp).unwrap();
    assert_eq!(entries[0].image, d.join("stdin"));
    let e = read_photographs(&lp, &entries, &Limits::default()).unwrap_err();
    assert!(matches!(e, RtiError::Io { .. }), "{e}");
    // A relative Windows path with backslashes is a relative path.
    std::fs::create_dir_all(d.join("sub")).unwrap();
    png(&d.join("sub/img_003.png"), 5, 3);
    std::fs::write(&lp, "1\nsub\\img_003.png 0 0 1\n").unwrap();
    let entries = read_lp(&lp).unwrap();
    assert_eq!(entries[0].image, d.join("sub/img_003.png"));
    assert!(entries[0].note.is_none());
}

// ------------------------------------------------------------------ messages

#[test]
fn lp_light_of_1e38_is_normalised_not_zero() {
    let d = common::scratch_dir("lp-1e38");
    let lp = d.join("big.lp");
    std::fs::write(&lp, "2\na.png 1e38 0 1e38\nb.png 3e-39 0 0\n").unwrap();
    let e = read_lp(&lp).unwrap();
    let s = std::f32::consts::FRAC_1_SQRT_2;
    assert!(
        (e[0].light[0] - s).abs() < 1e-6 && (e[0].light[2] - s).abs() < 1e-6,
        "{:?}",
        e[0].light
    );
    assert_eq!(e[1].light, [1.0, 0.0, 0.0]);
    std::fs::write(&lp, "1\na.png 0 0 0\n").unwrap();
    let e = read_lp(&lp).unwrap_err();
    assert!(e.to_string().contains("zero light direction"), "{e}");
}

#[test]
fn binary_data_is_described_not_printed() {
    let jpeg = rgb_jpeg(8, 8);
    let e = Ptm::from_bytes(&jpeg, "photo.ptm").unwrap_err();
    let m = e.to_string();
    assert!(matches!(e, RtiError::BadMagic { .. }), "{m}");
    assert!(
        m.contains("Jpeg image data") && m.contains("ff d8 ff"),
        "{m}"
    );
    assert!(
        m.chars()
            .all(|c| c == ' ' || c.is_ascii_graphic() || "…×".contains(c)),
        "{m:?}"
    );
    assert!(!m.contains("\\u{") && !m.contains("JFIF"), "{m}");
    // A binary format string, and a .lp that is a JPEG.
    let mut b = b"PTM_1.2\n".to_vec();
    b.extend(&jpeg[..40]);
    let m = Ptm::from_bytes(&b, "x.ptm").unwrap_err().to_string();
    assert!(
        m.contains("unknown format") && !m.contains("\\u{") && !m.contains('\u{fffd}'),
        "{m}"
    );
    let d = common::scratch_dir("binary-lp");
    std::fs::write(d.join("photo.lp"), &jpeg).unwrap();
    let m = read_lp(d.join("photo.lp")).unwrap_err().to_string();
    assert!(
        m.contains("is not an image count") && !m.contains("\\u{") && !m.contains('\u{fffd}'),
        "{m}"
    );
}

// ------------------------------------------------------------- declared sizes

#[test]
fn jpeg_streams_shorter_than_their_declared_size_are_refused_before_decoding() {
    // 8192² (within the default limit) declared by a 700-byte stream.
    let plane = zero_jpeg(8192, 8192, Some(100));
    let e = Ptm::from_bytes_with(
        &jpeg_lrgb_ptm(8192, 8192, &plane),
        "bomb.ptm",
        &Limits::default(),
    )
    .unwrap_err();
    assert!(matches!(e, RtiError::TooLarge { .. }), "{e}");
    assert!(
        e.to_string().contains("decompression bomb") && e.to_string().contains("plane 0"),
        "{e}"
    );
    // The same stream, whole, decodes (it is a valid JPEG) at a small size.
    let ptm = Ptm::from_bytes_with(
        &jpeg_lrgb_ptm(64, 32, &zero_jpeg(64, 32, None)),
        "ok.ptm",
        &Limits::default(),
    )
    .unwrap();
    assert!(
        ptm.coefficients.iter().all(|&v| v == 128),
        "zero blocks decode to mid gray"
    );
    // A relight plane likewise (declared 4096², three 1000-byte planes).
    let d = common::scratch_dir("relight-bomb");
    relight_dir(&d, (4096, 4096), (8, 8));
    for j in 0..3 {
        std::fs::write(d.join(format!("plane_{j}.jpg")), {
            let mut p = rgb_jpeg(8, 8);
            // Patch the SOF0 size to 4096×4096.
            let at = p.windows(2).position(|w| w == [0xFF, 0xC0]).unwrap() + 5;
            p[at..at + 4].copy_from_slice(&[0x10, 0x00, 0x10, 0x00]);
            p
        })
        .unwrap();
    }
    let e = RelightableTexture::open_with(&d, &Limits::default()).unwrap_err();
    assert!(matches!(e, RtiError::TooLarge { .. }), "{e}");
    assert!(
        e.to_string().contains("plane_0.jpg") && e.to_string().contains("decompression bomb"),
        "{e}"
    );
}

#[test]
fn limits_refuse_and_can_be_raised() {
    let plane = zero_jpeg(256, 256, None);
    let bytes = jpeg_lrgb_ptm(256, 256, &plane);
    let small = Limits::with_max_pixels(256 * 255);
    let e = Ptm::from_bytes_with(&bytes, "p.ptm", &small).unwrap_err();
    assert!(
        matches!(e, RtiError::TooLarge { .. }) && e.to_string().contains("TEXSPACE_MAX_PIXELS"),
        "{e}"
    );
    Ptm::from_bytes_with(&bytes, "p.ptm", &Limits::with_max_pixels(256 * 256)).unwrap();
    // Photograph sets: all photographs together.
    let d = common::scratch_dir("lp-limit");
    let mut lp = String::from("3\n");
    for j in 0..3 {
        png(&d.join(format!("{j}.png")), 10, 10);
        lp += &format!("{j}.png 0 {j} 1\n");
    }
    std::fs::write(d.join("s.lp"), lp).unwrap();
    let entries = read_lp(d.join("s.lp")).unwrap();
    let e = read_photographs(&d.join("s.lp"), &entries, &Limits::with_max_pixels(299)).unwrap_err();
    assert!(
        e.to_string()
            .contains("3 photographs of 10×10 hold 300 pixels"),
        "{e}"
    );
    read_photographs(&d.join("s.lp"), &entries, &Limits::with_max_pixels(300)).unwrap();
    // The file-size limit applies to the .lp itself too.
    let e = read_lp_with(
        d.join("s.lp"),
        &Limits {
            max_pixels: 300,
            max_file_bytes: 10,
        },
    )
    .unwrap_err();
    assert!(matches!(e, RtiError::TooLarge { .. }), "{e}");
}

/// In the parent: runs this test binary's `test` alone in a child under
/// `ulimit -v 4 GiB` with `env`, and returns its output. In that child
/// (`TEXSPACE_HOSTILE_CHILD` set): `None`, so the caller runs the body.
fn under_4gib(test: &str, env: &[(&str, &str)]) -> Option<std::process::Output> {
    if std::env::var_os("TEXSPACE_HOSTILE_CHILD").is_some() {
        return None;
    }
    let exe = std::env::current_exe().unwrap();
    let mut c = Command::new("sh");
    c.arg("-c")
        .arg("ulimit -v 4194304 && exec \"$0\" \"$@\"")
        .arg(exe)
        .args(["--exact", test, "--nocapture", "--test-threads", "1"])
        .env("TEXSPACE_HOSTILE_CHILD", "1");
    for (k, v) in env {
        c.env(k, v);
    }
    Some(c.output().unwrap())
}

fn child_ok(out: std::process::Output) -> String {
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "child under ulimit -v failed ({:?}):\n{text}",
        out.status
    );
    assert!(text.contains("CHILD-OK"), "{text}");
    text
}

#[test]
fn relight_dir_declaring_16384_squared_under_4gib() {
    const NAME: &str = "relight_dir_declaring_16384_squared_under_4gib";
    // An RGB layout: 18 planes of 16384², 4.8 GB. Default limit, and the
    // limit raised to 16384² (the planes' headers then refuse it, before
    // the texture is allocated).
    for env in [&[][..], &[("TEXSPACE_MAX_PIXELS", "268435456")][..]] {
        if let Some(out) = under_4gib(NAME, env) {
            let text = child_ok(out);
            if env.is_empty() {
                assert!(text.contains("more than the limit"), "{text}");
            } else {
                assert!(
                    text.contains("is 16×16, info.json says 16384×16384"),
                    "{text}"
                );
            }
            continue;
        }
        let d: PathBuf = common::scratch_dir("relight-16384");
        relight_layout(&d, (16384, 16384), (16, 16), "rgb", 18);
        let e = RelightableTexture::open(&d).unwrap_err();
        println!("CHILD-OK: {e}");
        return;
    }
}

#[test]
fn jpeg_ptm_bomb_of_16384_squared_under_4gib() {
    const NAME: &str = "jpeg_ptm_bomb_of_16384_squared_under_4gib";
    if let Some(out) = under_4gib(NAME, &[]) {
        let text = child_ok(out);
        assert!(
            text.contains("more than the limit") && text.contains("TEXSPACE_MAX_PIXELS"),
            "{text}"
        );
        return;
    }
    // Nine valid 1 MiB JPEG planes of 16384² each (2.4 GB decoded).
    let bytes = jpeg_lrgb_ptm(16384, 16384, &zero_jpeg(16384, 16384, None));
    let d = common::scratch_dir("ptm-bomb");
    std::fs::write(d.join("bomb.ptm"), &bytes).unwrap();
    let e = RelightableTexture::open(d.join("bomb.ptm")).unwrap_err();
    println!("CHILD-OK: {e}");
}
