//! Hostile external URIs in a glTF (issue 10): a buffer or image `uri` that
//! is absolute, climbs out of the file's folder, goes out through a symbolic
//! link, names a FIFO, a device or a directory, or is longer than its
//! `byteLength` is refused with an error naming the glTF file and the URI,
//! by the mesh reader (`read_mesh`) and by the lossless writer's loader
//! (`GltfDoc::open`). On the code before issue 10 the first three were read
//! and their bytes used, the FIFO hung, the oversized file was accepted.

use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::Duration;
use texspace_mesh::{read_mesh, GltfDoc, ReadOptions};

/// A valid buffer for the one-triangle document below (positions, uvs, indices).
fn triangle_bin() -> Vec<u8> {
    let mut b = Vec::new();
    for x in [0f32, 0., 0., 1., 0., 0., 0., 1., 0.] {
        b.extend(x.to_le_bytes());
    }
    for x in [0f32, 0., 1., 0., 0., 1.] {
        b.extend(x.to_le_bytes());
    }
    for i in [0u16, 1, 2, 0] {
        b.extend(i.to_le_bytes());
    }
    b
}

/// `dir/asset.gltf` naming `buffer_uri` (and `image_uri`, if any).
fn write_doc(dir: &Path, buffer_uri: &str, image_uri: Option<&str>) -> PathBuf {
    let mut doc = json!({
        "asset": { "version": "2.0" },
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0, "TEXCOORD_0": 1 }, "indices": 2 }] }],
        "buffers": [{ "uri": buffer_uri, "byteLength": 68 }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 36 },
            { "buffer": 0, "byteOffset": 36, "byteLength": 24 },
            { "buffer": 0, "byteOffset": 60, "byteLength": 6 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2" },
            { "bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR" }
        ]
    });
    if let Some(u) = image_uri {
        doc["images"] = json!([{ "uri": u }]);
    }
    let p = dir.join("asset.gltf");
    std::fs::write(&p, serde_json::to_vec(&doc).unwrap()).unwrap();
    p
}

/// Runs `f` on another thread; a hang (the FIFO case on old code) fails the test.
fn within<T: Send + 'static>(what: &str, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || drop(tx.send(f())));
    rx.recv_timeout(Duration::from_secs(10)).unwrap_or_else(|_| panic!("{what}: hung for 10 s"))
}

/// Both loaders refuse `gltf`, naming it and `uri`, with `why` in the message.
fn refused(gltf: &Path, uri: &str, why: &str) {
    let p = gltf.to_path_buf();
    let e = within(uri, move || read_mesh(&p, &ReadOptions::default()).map(|_| ()).map_err(|e| e.to_string()));
    let e = e.expect_err(&format!("read_mesh accepted buffer URI '{uri}'"));
    assert!(e.contains("asset.gltf") && e.contains(uri) && e.contains(why), "read_mesh: {e}");
    let p = gltf.to_path_buf();
    let e = within(uri, move || GltfDoc::open(&p).map(|_| ()).map_err(|e| e.to_string()));
    let e = e.expect_err(&format!("GltfDoc::open accepted URI '{uri}'"));
    assert!(e.contains("asset.gltf") && e.contains(uri) && e.contains(why), "GltfDoc::open: {e}");
}

fn setup() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let t = tempfile::tempdir().unwrap();
    let (inside, outside) = (t.path().join("asset"), t.path().join("elsewhere"));
    std::fs::create_dir_all(&inside).unwrap();
    std::fs::create_dir_all(&outside).unwrap();
    std::fs::write(outside.join("secret.bin"), triangle_bin()).unwrap();
    std::fs::write(inside.join("good.bin"), triangle_bin()).unwrap();
    (t, inside, outside)
}

#[test]
fn a_good_external_buffer_is_read() {
    let (_t, inside, _) = setup();
    let g = write_doc(&inside, "good.bin", None);
    assert_eq!(read_mesh(&g, &ReadOptions::default()).unwrap().triangle_count(), 1);
    GltfDoc::open(&g).unwrap();
}

#[test]
fn absolute_buffer_uri_is_refused() {
    let (_t, inside, outside) = setup();
    let abs = outside.join("secret.bin").display().to_string();
    refused(&write_doc(&inside, &abs, None), &abs, "absolute");
}

#[test]
fn buffer_uri_climbing_out_of_the_folder_is_refused() {
    let (_t, inside, _) = setup();
    refused(&write_doc(&inside, "../elsewhere/secret.bin", None), "../elsewhere/secret.bin", "outside");
}

#[cfg(unix)]
#[test]
fn symbolic_link_out_of_the_folder_is_refused() {
    let (_t, inside, outside) = setup();
    std::os::unix::fs::symlink(outside.join("secret.bin"), inside.join("link.bin")).unwrap();
    refused(&write_doc(&inside, "link.bin", None), "link.bin", "outside");
    // A link to a device (here /dev/zero) leaves the folder too.
    std::os::unix::fs::symlink("/dev/zero", inside.join("zero.bin")).unwrap();
    refused(&write_doc(&inside, "zero.bin", None), "zero.bin", "outside");
}

#[cfg(unix)]
#[test]
fn fifo_buffer_is_refused_without_hanging() {
    let (_t, inside, _) = setup();
    let fifo = inside.join("pipe.bin");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !matches!(made, Ok(s) if s.success()) {
        eprintln!("SKIP: mkfifo is not available");
        return;
    }
    let g = write_doc(&inside, "pipe.bin", None);
    // Unblock a reader that opened the FIFO (old code) once the test is over.
    let unblock = fifo.clone();
    std::thread::spawn(move || {
        std::thread::sleep(Duration::from_secs(12));
        let _ = std::fs::OpenOptions::new().write(true).open(unblock);
    });
    refused(&g, "pipe.bin", "not a regular file");
}

#[test]
fn directory_buffer_is_refused() {
    let (_t, inside, _) = setup();
    std::fs::create_dir_all(inside.join("sub.bin")).unwrap();
    refused(&write_doc(&inside, "sub.bin", None), "sub.bin", "not a regular file");
}

#[test]
fn buffer_longer_than_its_byte_length_is_refused() {
    let (_t, inside, _) = setup();
    let mut big = triangle_bin();
    big.resize(4096, 7);
    std::fs::write(inside.join("big.bin"), big).unwrap();
    refused(&write_doc(&inside, "big.bin", None), "big.bin", "more than the 68 declared");
}

#[test]
fn http_buffer_is_refused() {
    let (_t, inside, _) = setup();
    refused(&write_doc(&inside, "https://example.com/a.bin", None), "https://example.com/a.bin", "refused");
}

#[test]
fn image_uris_are_checked_like_buffers() {
    let (_t, inside, outside) = setup();
    std::fs::write(outside.join("x.png"), b"\x89PNG\r\n\x1a\n").unwrap();
    for (uri, why) in [("../elsewhere/x.png", "outside"), ("/etc/passwd", "absolute"), (".", "not a regular file")] {
        let g = write_doc(&inside, "good.bin", Some(uri));
        let e = GltfDoc::open(&g).expect_err(uri).to_string();
        assert!(e.contains("asset.gltf") && e.contains(uri) && e.contains(why) && e.contains("image 0"), "{e}");
    }
}
