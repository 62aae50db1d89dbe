//! Issue 10 for the OBJ and PLY readers: a file without faces is an error,
//! binary and ASCII PLY agree on what a vertex index is, declared counts
//! never size an allocation beyond the bytes present, and file text in
//! messages is escaped and cut. The hostile files are made here.

mod heap;

use heap::peak_during;
use texspace_mesh::{read_obj, read_ply, MeshError, ReadOptions};

fn opts() -> ReadOptions<'static> {
    ReadOptions::default()
}

#[test]
fn obj_without_faces_is_an_error() {
    let mut x = 0x2545_f491_4f6c_dd1du64;
    let junk: Vec<u8> = (0..8192)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x as u8
        })
        .collect();
    for (name, bytes) in [
        ("random bytes", junk.as_slice()),
        ("empty", b"".as_slice()),
        ("vertices only", b"v 0 0 0\nv 1 0 0\nvt 0 0\n".as_slice()),
    ] {
        match read_obj(bytes, "x.obj", &opts()) {
            Err(MeshError::NoFaces { file }) => assert_eq!(file, "x.obj"),
            other => panic!("{name}: {other:?}"),
        }
    }
    let e = read_obj(b"", "x.obj", &opts()).unwrap_err().to_string();
    assert_eq!(e, "no faces found in x.obj");
}

fn ply_header(format: &str, vertices: u64, faces: u64, index_type: &str) -> Vec<u8> {
    format!(
        "ply\nformat {format} 1.0\nelement vertex {vertices}\nproperty float x\nproperty float y\nproperty float z\n\
         property float s\nproperty float t\nelement face {faces}\nproperty list uchar {index_type} vertex_indices\nend_header\n"
    )
    .into_bytes()
}

fn binary_triangle(index_type: &str) -> Vec<u8> {
    let mut b = ply_header("binary_little_endian", 3, 1, index_type);
    for v in [[0f32, 0., 0., 0., 0.], [1., 0., 0., 1., 0.], [0., 1., 0., 0., 1.]] {
        for c in v {
            b.extend(c.to_le_bytes());
        }
    }
    b.push(3);
    for i in [0f32, 1.0, 2.0] {
        match index_type {
            "float" => b.extend(i.to_le_bytes()),
            _ => b.extend((i as i32).to_le_bytes()),
        }
    }
    b
}

/// ASCII PLY refuses "1.5" as an index; binary PLY with float indices used
/// to truncate them silently. Both now refuse a float index type.
#[test]
fn ply_float_vertex_indices_are_refused_in_both_encodings() {
    read_ply(&binary_triangle("int"), "ok.ply", &opts()).unwrap();
    let e = read_ply(&binary_triangle("float"), "f.ply", &opts()).unwrap_err().to_string();
    assert!(e.contains("f.ply") && e.contains("integer"), "{e}");
    let mut a = ply_header("ascii", 3, 1, "float");
    a.extend(b"0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1.5 2\n");
    let e = read_ply(&a, "a.ply", &opts()).unwrap_err().to_string();
    assert!(e.contains("integer"), "{e}");
    let mut a = ply_header("ascii", 3, 1, "int");
    a.extend(b"0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 0 1.5 2\n");
    let e = read_ply(&a, "a.ply", &opts()).unwrap_err().to_string();
    assert!(e.contains("not an integer"), "{e}");
}

#[test]
fn ply_without_faces_is_an_error() {
    let mut a = ply_header("ascii", 3, 0, "int");
    a.extend(b"0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n");
    assert!(matches!(read_ply(&a, "p.ply", &opts()), Err(MeshError::NoFaces { .. })));
}

/// Counts far beyond the bytes present are refused before any allocation
/// sized by them: the reader's peak heap stays within a small multiple of
/// the file (the old reader reserved up to 24 bytes of face vectors or 20
/// of vertex data per byte of file).
#[test]
fn declared_counts_never_size_allocations_beyond_the_data() {
    let body = vec![b'7'; 1 << 20];
    for (what, mut b) in [
        ("faces", {
            let mut h = ply_header("binary_little_endian", 0, 4_000_000_000, "int");
            h.truncate(h.len());
            h
        }),
        ("vertices", ply_header("ascii", 4_000_000_000, 1, "int")),
        ("vertices", ply_header("binary_big_endian", 4_000_000_000, 1, "int")),
    ] {
        b.extend(&body);
        let len = b.len();
        let (r, peak) = peak_during(|| read_ply(&b, "big.ply", &opts()));
        let e = r.unwrap_err().to_string();
        assert!(e.contains("big.ply"), "{e}");
        assert!(peak < 4 * len, "{what}: {peak} bytes of heap for a {len}-byte file ({e})");
    }
    // A plausible count (within the bytes) is still read.
    let ok = binary_triangle("uint");
    let (m, peak) = peak_during(|| read_ply(&ok, "ok.ply", &opts()).unwrap());
    assert_eq!(m.indices.len(), 1);
    assert!(peak < 64 * 1024, "{peak}");
}

/// Raw file bytes (escape sequences, huge tokens) never reach a message.
#[test]
fn file_text_in_messages_is_escaped_and_cut() {
    let mut obj = b"v 0 0 0\nv 1 0 \x1b[31m".to_vec();
    obj.extend(std::iter::repeat_n(b'9', 10_000));
    obj.push(b'\n');
    let e = read_obj(&obj, "e.obj", &opts()).unwrap_err().to_string();
    assert!(!e.contains('\x1b') && e.len() < 300, "{e:?}");
    let mut ply = b"ply\nformat ascii 1.0\nbogus\x1b]0;title\x07 ".to_vec();
    ply.extend(std::iter::repeat_n(b'x', 10_000));
    ply.extend(b"\nend_header\n");
    let e = read_ply(&ply, "e.ply", &opts()).unwrap_err().to_string();
    assert!(!e.contains('\x1b') && !e.contains('\x07') && e.len() < 300, "{e:?}");
}
