//! OBJ and PLY parsed as they are read: the same mesh (or the same error)
//! whatever sizes the reads come back in, lines and values split across
//! the reader's blocks, lines longer than a block, and a heap that stays
//! at a block, not the file, when the mesh itself is small.

mod common;
mod heap;

use heap::peak_during;
use std::io::Read;
use texspace_mesh::{
    read_from, read_mesh, read_obj, read_obj_from, read_ply, read_ply_from, Format, Mesh,
    ReadOptions,
};

/// A reader handing out at most `step` bytes per call, and now and then an
/// `Interrupted` error (which a reader must retry).
struct Trickle<'a> {
    data: &'a [u8],
    step: usize,
    calls: usize,
}

impl Read for Trickle<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.calls += 1;
        if self.calls % 5 == 0 {
            return Err(std::io::Error::from(std::io::ErrorKind::Interrupted));
        }
        let n = self.step.min(buf.len()).min(self.data.len());
        buf[..n].copy_from_slice(&self.data[..n]);
        self.data = &self.data[n..];
        Ok(n)
    }
}

fn trickle(data: &[u8], step: usize) -> Trickle<'_> {
    Trickle {
        data,
        step,
        calls: 0,
    }
}

fn opts() -> ReadOptions<'static> {
    ReadOptions::default()
}

/// Every read size gives what the whole bytes give (meshes compared
/// whole, errors by their message), with and without a known length.
fn same_in_every_piece_size(name: &str, bytes: &[u8], format: Format) {
    let whole = match format {
        Format::Obj => read_obj(bytes, name, &opts()),
        _ => read_ply(bytes, name, &opts()),
    }
    .map_err(|e| e.to_string());
    for step in [1, 2, 3, 7, 61, 4096, 1 << 20] {
        for total in [Some(bytes.len() as u64), None] {
            let r = match format {
                Format::Obj => read_obj_from(trickle(bytes, step), total, name, &opts()),
                _ => read_ply_from(trickle(bytes, step), total, name, &opts()),
            }
            .map_err(|e| e.to_string());
            match (&whole, &r) {
                (Ok(a), Ok(b)) => assert!(
                    a == b,
                    "{name}: step {step}, total {total:?}: meshes differ"
                ),
                // Without a length a PLY count beyond the data is found at
                // the first missing row instead of ahead.
                (Err(_), Err(b)) if total.is_none() && format == Format::Ply => {
                    assert!(b.contains(name), "{b}")
                }
                _ => assert_eq!(whole, r, "{name}: step {step}, total {total:?}"),
            }
        }
    }
}

fn obj_quads(n: usize, comment: usize) -> Vec<u8> {
    let mut s = String::new();
    s += &format!("# {}\n", "x".repeat(comment));
    for i in 0..=n {
        s += &format!(
            "v {} 0 {}.5\r\nvt {} 0.25\nv {} 1 -0\nvt {} 1\n",
            i,
            i % 3,
            i as f32 / n as f32,
            i,
            i as f32 / n as f32
        );
    }
    s += "vn 0 0 1\n";
    for i in 0..n {
        let (a, b) = (2 * i + 1, 2 * i + 3);
        s += &format!(
            "f {a}/{a}/1 {b}/{b}/1 {}/{}/1 {}/{}/1 # quad {i}\n",
            b + 1,
            b + 1,
            a + 1,
            a + 1
        );
    }
    s += "f -1/-1 -2/-2 -3/-3"; // last line without a newline, relative indices
    s.into_bytes()
}

#[test]
fn obj_is_the_same_in_every_piece_size() {
    same_in_every_piece_size("quads.obj", &obj_quads(50, 10), Format::Obj);
    // A line longer than the reader's block (256 KiB): the buffer grows.
    same_in_every_piece_size("long.obj", &obj_quads(3, 300_000), Format::Obj);
    // Errors name the same line.
    let mut bad = obj_quads(5, 10);
    bad.extend(b"\nf 1/1 2/2 99/1\n");
    same_in_every_piece_size("bad.obj", &bad, Format::Obj);
    let line = bad[..bad.len() - 1].split(|&c| c == b'\n').count();
    let e = read_obj_from(trickle(&bad, 3), None, "bad.obj", &opts())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bad.obj") && e.contains(&format!("line {line}")),
        "{e}"
    );
}

fn ply(format: &str, body: &[u8], vertices: u64, faces: u64) -> Vec<u8> {
    let mut h = format!(
        "ply\r\nformat {format} 1.0\ncomment made by tests/streaming.rs\nelement vertex {vertices}\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty float t\nelement face {faces}\nproperty list uchar int vertex_indices\nend_header\n"
    )
    .into_bytes();
    h.extend(body);
    h
}

#[test]
fn ply_is_the_same_in_every_piece_size() {
    let n = 40u32;
    let mut ascii = Vec::new();
    let mut le = Vec::new();
    for i in 0..n {
        let v = [
            i as f32,
            (i % 2) as f32,
            0.5,
            i as f32 / n as f32,
            (i % 2) as f32,
        ];
        ascii.extend(format!("{} {} {} {} {}\n", v[0], v[1], v[2], v[3], v[4]).bytes());
        v.iter().for_each(|x| le.extend(x.to_le_bytes()));
    }
    for i in 0..n - 2 {
        ascii.extend(format!("3 {} {} {}\n", i, i + 1, i + 2).bytes());
        le.push(3);
        [i, i + 1, i + 2]
            .iter()
            .for_each(|x| le.extend((*x as i32).to_le_bytes()));
    }
    let a = ply("ascii", &ascii, n as u64, n as u64 - 2);
    let b = ply("binary_little_endian", &le, n as u64, n as u64 - 2);
    same_in_every_piece_size("a.ply", &a, Format::Ply);
    same_in_every_piece_size("b.ply", &b, Format::Ply);
    assert_eq!(
        read_ply(&a, "a.ply", &opts()).unwrap(),
        read_ply(&b, "b.ply", &opts()).unwrap()
    );
    // Cut short, and a count beyond the data.
    same_in_every_piece_size("cut.ply", &b[..b.len() - 5], Format::Ply);
    same_in_every_piece_size(
        "more.ply",
        &ply("binary_little_endian", &le, n as u64, 1_000_000),
        Format::Ply,
    );
    // A header ending without its newline is not a header.
    let e = read_ply_from(
        trickle(b"ply\nformat ascii 1.0\nend_header", 2),
        None,
        "h.ply",
        &opts(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("end_header"), "{e}");
}

/// Every real OBJ and PLY mesh streamed in odd pieces is the mesh its
/// bytes give.
#[test]
fn real_meshes_stream_to_the_same_mesh() {
    let Some(dir) = common::shared_dir() else {
        return;
    };
    let mut seen = 0;
    for rel in common::REAL_MESHES.iter().map(|m| m.0) {
        let p = dir.join("data/meshes").join(rel);
        let format = match p.extension().and_then(|e| e.to_str()) {
            Some("obj") => Format::Obj,
            Some("ply") => Format::Ply,
            _ => continue,
        };
        let bytes = std::fs::read(&p).unwrap();
        let name = p.display().to_string();
        let whole: Mesh = if format == Format::Obj {
            read_obj(&bytes, &name, &opts())
        } else {
            read_ply(&bytes, &name, &opts())
        }
        .unwrap();
        for step in [997, 65_537] {
            assert!(
                read_from(trickle(&bytes, step), format, &name, &opts()).unwrap() == whole,
                "{name}, step {step}"
            );
        }
        assert!(read_mesh(&p, &opts()).unwrap() == whole, "{name}");
        seen += 1;
    }
    assert!(seen > 0);
}

/// `read_mesh` no longer holds the file: an OBJ of 24 MiB whose mesh is
/// two triangles peaks at about one block of heap (it held all 24 MiB).
#[test]
fn read_mesh_does_not_hold_the_whole_file() {
    let d = tempfile::tempdir().unwrap();
    let p = d.path().join("padded.obj");
    let mut f = obj_quads(1, 10);
    f.push(b'\n');
    let pad = format!("# {}\n", "padding ".repeat(1000));
    while f.len() < 24 << 20 {
        f.extend(pad.as_bytes());
    }
    f.extend(b"f 1/1 2/2 3/3\n");
    std::fs::write(&p, &f).unwrap();
    let (m, peak) = peak_during(|| read_mesh(&p, &opts()).unwrap());
    assert_eq!(m.indices.len(), 4);
    assert!(
        peak < 2 << 20,
        "{peak} bytes of heap for a {}-byte file",
        f.len()
    );
    // PLY alike, with the faces after 24 MiB of a skipped element.
    let p = d.path().join("padded.ply");
    let mut h = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty float t\nelement junk 6291456\nproperty int j\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for v in [
        [0f32, 0., 0., 0., 0.],
        [1., 0., 0., 1., 0.],
        [0., 1., 0., 0., 1.],
    ] {
        v.iter().for_each(|x| h.extend(x.to_le_bytes()));
    }
    h.resize(h.len() + 4 * 6_291_456, 0);
    h.push(3);
    [0i32, 1, 2].iter().for_each(|x| h.extend(x.to_le_bytes()));
    std::fs::write(&p, &h).unwrap();
    let (m, peak) = peak_during(|| read_mesh(&p, &opts()).unwrap());
    assert_eq!(m.indices.len(), 1);
    assert!(
        peak < 2 << 20,
        "{peak} bytes of heap for a {}-byte file",
        h.len()
    );
}

/// From a pipe (no length), a PLY claiming 10^12 vertices reserves nothing
/// for them: the heap stays small and the error names the first missing row.
#[test]
fn unchecked_counts_from_a_reader_reserve_nothing() {
    let b = ply("binary_little_endian", &[0u8; 4096], 1_000_000_000_000, 1);
    let (r, peak) = peak_during(|| read_from(trickle(&b, 1000), Format::Ply, "pipe.ply", &opts()));
    let e = r.unwrap_err().to_string();
    assert!(
        e.contains("pipe.ply") && e.contains("unexpected end of data"),
        "{e}"
    );
    assert!(peak < 1 << 20, "{peak}");
}

/// OBJ vertices are the distinct `(v, vt, vn)` tuples in first-use order,
/// also where one `v` carries dozens of `vt` (past the reader's per-`v`
/// chain, into its map): against a plain map over the same random faces.
#[test]
fn obj_vertices_are_the_distinct_tuples_in_first_use_order() {
    let mut rand = common::xorshift(0x1234_5678_9abc_def1u64);
    let (nv, nt, nn) = (6u64, 40u64, 3u64);
    let mut s = String::new();
    (0..nv).for_each(|i| s += &format!("v {i} {} 0\n", i * i));
    (0..nt).for_each(|i| s += &format!("vt {} 0.5\n", i as f32 / 64.0));
    (0..nn).for_each(|i| s += &format!("vn 0 {i} 1\n"));
    let mut first_use: Vec<(u64, u64, u64)> = Vec::new();
    let mut number = std::collections::HashMap::new();
    let mut want = Vec::new();
    for _ in 0..3000 {
        // v 1 is used with every vt; the others with a few.
        let corner = |r: &mut dyn FnMut(u64) -> u64| {
            let v = if r(2) == 0 { 0 } else { r(nv) };
            let t = if v == 0 { r(nt) } else { r(3) };
            (v, t, r(nn))
        };
        let c = [corner(&mut rand), corner(&mut rand), corner(&mut rand)];
        s += &format!(
            "f {}\n",
            c.map(|(v, t, n)| format!("{}/{}/{}", v + 1, t + 1, n + 1))
                .join(" ")
        );
        want.push(c.map(|k| {
            *number.entry(k).or_insert_with(|| {
                first_use.push(k);
                first_use.len() as u32 - 1
            })
        }));
    }
    let m = read_obj(s.as_bytes(), "tuples.obj", &opts()).unwrap();
    assert_eq!(m.indices, want);
    assert_eq!(
        m.position_ids,
        first_use.iter().map(|k| k.0 as u32).collect::<Vec<_>>()
    );
    assert_eq!(
        m.uvs,
        first_use
            .iter()
            .map(|k| [k.1 as f32 / 64.0, 0.5])
            .collect::<Vec<_>>()
    );
    assert!(
        first_use.iter().filter(|k| k.0 == 0).count() > 8 * nn as usize,
        "the map was not reached"
    );
}
