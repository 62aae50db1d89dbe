//! Malformed input gives a clean, descriptive `Err`, never a panic.

mod common;

use common::Rng;
use texspace_rti::{read_lp, Ptm, PtmColor, PtmFormat, RelightableTexture, RtiError};

fn small_lrgb() -> Vec<u8> {
    let mut rng = Rng(9);
    Ptm {
        width: 4,
        height: 3,
        color: PtmColor::Lrgb,
        scale: [2.0; 6],
        bias: [160, 160, 160, 127, 127, 0],
        coefficients: (0..72).map(|_| rng.below(256) as u8).collect(),
        rgb: (0..36).map(|_| rng.below(256) as u8).collect(),
        format: PtmFormat::Lrgb,
        jpeg: None,
    }
    .to_bytes()
    .unwrap()
}

#[test]
fn header_errors_name_the_problem() {
    let err = |b: &[u8]| Ptm::from_bytes(b, "x.ptm").unwrap_err();
    let e = err(b"GIF89a");
    assert!(matches!(e, RtiError::BadMagic { .. }), "{e}");
    assert!(e.to_string().starts_with("x.ptm: bad magic"), "{e}");
    let e = err(b"PTM_1.2\nPTM_FORMAT_XYZ\n1\n1\n");
    assert!(matches!(e, RtiError::UnknownFormat { .. }), "{e}");
    let e = err(b"PTM_1.2\nPTM_FORMAT_LUM\n1\n1\n");
    assert!(matches!(e, RtiError::Unsupported { .. }), "{e}");
    let e = err(b"PTM_1.1\nPTM_FORMAT_RGB\n1\n1\n");
    assert!(matches!(e, RtiError::Unsupported { .. }), "{e}");
    let e = err(b"PTM_1.2\nPTM_FORMAT_RGB\n0\n1\n");
    assert!(matches!(e, RtiError::BadHeader { .. }), "{e}");
    let e = err(b"PTM_1.2\nPTM_FORMAT_RGB\n1\n1\n1 1 1 x 1 1\n");
    assert!(e.to_string().contains("scale 3"), "{e}");
    let e = err(b"PTM_1.2\nPTM_FORMAT_RGB\n1\n1\n1 1 1 1 1 1\n0 0 0");
    assert!(e.to_string().contains("bias 3"), "{e}");
    // Huge sizes are refused before allocating.
    let e = err(b"PTM_1.2\nPTM_FORMAT_RGB\n65535\n65535\n1 1 1 1 1 1\n0 0 0 0 0 0\n");
    assert!(matches!(e, RtiError::TooLarge { .. }), "{e}");
    // Truncated data block.
    let full = small_lrgb();
    let e = err(&full[..full.len() - 1]);
    assert!(matches!(e, RtiError::Truncated { .. }), "{e}");
    assert!(e.to_string().contains("RGB block"), "{e}");
}

#[test]
fn truncated_jpeg_plane_is_named() {
    let Some(data) = common::ptm_data("truncated_jpeg_plane_is_named") else {
        return;
    };
    let bytes = std::fs::read(data.join("hp-tablet/tablet1.ptm")).unwrap();
    let e = Ptm::from_bytes(&bytes[..bytes.len() - 100], "tablet1.ptm").unwrap_err();
    assert!(matches!(e, RtiError::Truncated { .. }), "{e}");
    assert!(e.to_string().contains("truncated plane 8"), "{e}");
    // Cut in the middle of plane 2.
    let e = Ptm::from_bytes(&bytes[..0x11b + 92250 + 82139 + 1000], "tablet1.ptm").unwrap_err();
    assert!(e.to_string().contains("truncated plane 2"), "{e}");
}

#[test]
fn lp_errors_give_the_line() {
    let dir = common::scratch_dir("lp-errors");
    let cases: [(&str, usize); 5] = [
        ("", 1),
        ("two\n", 1),
        ("2\na.png 0 0 1\nb.png 0 zero 1\n", 3),
        ("2\na.png 0 0 1\n", 3),
        ("1\n0 0 1\n", 2),
    ];
    for (i, (text, line)) in cases.iter().enumerate() {
        let p = dir.join(format!("bad{i}.lp"));
        std::fs::write(&p, text).unwrap();
        match read_lp(&p) {
            Err(RtiError::LpLine { line: l, .. }) => assert_eq!(l, *line, "case {i}: {text:?}"),
            other => panic!("case {i}: {other:?}"),
        }
    }
    let e = read_lp(dir.join("missing.lp")).unwrap_err();
    assert!(matches!(e, RtiError::Io { .. }));
}

#[test]
fn relight_dir_errors() {
    let dir = common::scratch_dir("relight-errors");
    let info = dir.join("info.json");
    let cases = [
        ("{", "invalid JSON"),
        (
            r#"{"width": 2, "height": 2, "type": "rbf", "colorspace": "mrgb", "nplanes": 9}"#,
            "unsupported",
        ),
        (
            r#"{"width": 2, "height": 2, "type": "zzz", "colorspace": "rgb", "nplanes": 18}"#,
            "unknown format",
        ),
        (
            r#"{"width": 2, "height": 2, "type": "ptm", "colorspace": "rgb", "nplanes": 18}"#,
            "materials",
        ),
        (
            r#"{"width": 2, "height": 2, "type": "ptm", "colorspace": "rgb", "nplanes": 18,
             "materials": [{"scale": [1], "bias": [0]}]}"#,
            "18",
        ),
    ];
    for (text, needle) in cases {
        std::fs::write(&info, text).unwrap();
        let e = RelightableTexture::open(&dir).unwrap_err();
        assert!(e.to_string().contains(needle), "{text}: {e}");
    }
    // Valid info.json but no planes.
    let planes = vec!["1"; 18].join(",");
    std::fs::write(
        &info,
        format!(
            r#"{{"width": 2, "height": 2, "type": "ptm", "colorspace": "rgb", "nplanes": 18,
             "materials": [{{"scale": [{planes}], "bias": [{planes}]}}]}}"#
        ),
    )
    .unwrap();
    let e = RelightableTexture::open(&dir).unwrap_err();
    assert!(
        matches!(e, RtiError::Io { .. }) && e.to_string().contains("plane_0.jpg"),
        "{e}"
    );
}

/// Seeded mutations (byte changes, header token damage, truncations,
/// insertions) of a written PTM and of the real tablet1.ptm: every parse
/// returns `Ok` or `Err` without panicking. Bounded: 400 + 40 cases.
#[test]
fn fuzz_mutations_never_panic() {
    let mut inputs: Vec<(Vec<u8>, usize, &str)> = vec![(small_lrgb(), 400, "small")];
    if let Some(data) = common::ptm_data("fuzz_mutations_never_panic (tablet part)") {
        inputs.push((
            std::fs::read(data.join("hp-tablet/tablet1.ptm")).unwrap(),
            40,
            "tablet",
        ));
    }
    let mut rng = Rng(0x5eed);
    let (mut ok, mut errs) = (0, 0);
    for (orig, cases, name) in &inputs {
        // The header is the first ~300 bytes; mutations favour it.
        let header_len = orig.len().min(300);
        for case in 0..*cases {
            let mut b = orig.clone();
            match rng.below(5) {
                0 => b.truncate(rng.below(orig.len())),
                1 => {
                    for _ in 0..1 + rng.below(4) {
                        let i = rng.below(header_len);
                        b[i] = rng.below(256) as u8;
                    }
                }
                2 => {
                    // Replace a digit with a digit (keeps the header
                    // parseable more often: sizes, order, references).
                    let digits: Vec<usize> =
                        (0..header_len).filter(|&i| b[i].is_ascii_digit()).collect();
                    if !digits.is_empty() {
                        let i = digits[rng.below(digits.len())];
                        b[i] = b'0' + rng.below(10) as u8;
                    }
                }
                3 => {
                    let i = rng.below(b.len());
                    let junk: Vec<u8> = (0..1 + rng.below(8))
                        .map(|_| rng.below(256) as u8)
                        .collect();
                    b.splice(i..i, junk);
                }
                _ => {
                    for _ in 0..1 + rng.below(16) {
                        let i = rng.below(b.len());
                        b[i] ^= 1 << rng.below(8);
                    }
                }
            }
            let r = std::panic::catch_unwind(|| Ptm::from_bytes(&b, "fuzz.ptm"));
            match r {
                Ok(Ok(p)) => {
                    // A successful parse is consistent and evaluable.
                    let tex = RelightableTexture::from_ptm(&p).unwrap();
                    let c = tex.evaluate(0, 0, [0.3, 0.3, 0.9]);
                    assert!(c.iter().all(|v| (0.0..=1.0).contains(v)));
                    ok += 1;
                }
                Ok(Err(e)) => {
                    assert!(e.to_string().starts_with("fuzz.ptm"), "{e}");
                    errs += 1;
                }
                Err(_) => panic!("{name} case {case}: parser panicked"),
            }
        }
    }
    println!("fuzz: {ok} parsed, {errs} clean errors");
}
