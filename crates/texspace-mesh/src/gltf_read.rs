//! glTF 2.0 reader (`.gltf` with external or data-URI buffers, and `.glb`).
//!
//! The document is parsed and validated by the `gltf` crate; buffers and
//! accessors are then read here with every offset, stride and index
//! bounds-checked, so malformed files give a [`MeshError`] and never a panic.

use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;

use base64::Engine as _;
use gltf::accessor::Dimensions;
use gltf::mesh::{Mode, Semantic};

use crate::error::{Location, MeshError};
use crate::gltf_accessor::{read_floats, read_indices, read_vecs};
use crate::mesh::{weld_ids, Mesh, Primitive, ReadOptions};

/// Reads a glTF 2.0 asset (JSON `.gltf` or binary `.glb`, detected from the
/// `glTF` magic) from its bytes.
///
/// * `bytes`: the whole `.gltf` or `.glb` file.
/// * `base_dir`: directory against which relative buffer URIs are resolved;
///   `None` makes any external (non-`data:`) buffer an error.
/// * `file`: the name used in errors and warnings.
/// * `opts`: `flip_v`, `world` (see [`ReadOptions::world`]) and `progress`
///   (in primitives) apply.
///
/// Triangles come in file order: meshes, then primitives, then indices
/// (non-indexed primitives use their vertices in order). Modes TRIANGLES,
/// TRIANGLE_STRIP and TRIANGLE_FAN are read (strips and fans are converted
/// to triangle lists as the glTF specification defines them); POINTS and
/// LINES* primitives are skipped with a warning in [`Mesh::warnings`].
/// Each primitive needs POSITION and TEXCOORD_0 (else an error); NORMAL and
/// TANGENT are kept when every primitive read has them. Texture coordinates
/// are as stored (V down) unless `flip_v`. Primitives sharing the same
/// attribute accessors (and node) share their vertices. Extensions that
/// change how geometry is stored (Draco, meshopt, mesh quantization) are
/// rejected as unsupported when required.
pub fn read_gltf(
    bytes: &[u8],
    base_dir: Option<&Path>,
    file: &str,
    opts: &ReadOptions,
) -> Result<Mesh, MeshError> {
    // The gltf crate unwraps internally on values its validation has checked;
    // this is a second line of defence so no input can panic through us.
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        read_gltf_inner(bytes, base_dir, file, opts)
    })) {
        Ok(r) => r,
        Err(_) => Err(MeshError::malformed(
            file,
            Location::File,
            "glTF document rejected (internal panic caught)",
        )),
    }
}

type Mat4 = [[f64; 4]; 4]; // column-major, m[col][row], as glTF

const IDENTITY: Mat4 = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

fn mat_mul(a: &Mat4, b: &Mat4) -> Mat4 {
    let mut out = [[0.0; 4]; 4];
    for c in 0..4 {
        for r in 0..4 {
            out[c][r] = (0..4).map(|k| a[k][r] * b[c][k]).sum();
        }
    }
    out
}

struct Job {
    mesh: usize,
    node: Option<usize>,
    matrix: Option<Mat4>,
}

/// Parses and validates a glTF document (JSON or GLB) with the `gltf` crate,
/// checking first what its validation would otherwise panic on, and the
/// version. Returns the document and, for a GLB, its BIN chunk as a range of
/// `bytes` (borrowed, not copied: the caller reads accessors from it in place).
pub(crate) fn parse_document(bytes: &[u8], file: &str) -> Result<(gltf::Document, Option<std::ops::Range<usize>>), MeshError> {
    let invalid = |e: gltf::Error| {
        MeshError::malformed(
            file,
            Location::File,
            format!("not a valid glTF 2.0 document: {e}"),
        )
    };
    let (json, bin) = if bytes.starts_with(b"glTF") {
        let glb = gltf::binary::Glb::from_slice(bytes).map_err(invalid)?;
        let json: gltf::json::Root = gltf::json::deserialize::from_slice(&glb.json).map_err(|e| invalid(gltf::Error::Deserialize(e)))?;
        // The chunk is a subslice of `bytes`: its place by address.
        let bin = glb.bin.as_deref().map(|b| {
            let start = b.as_ptr() as usize - bytes.as_ptr() as usize;
            start..start + b.len()
        });
        (json, bin)
    } else {
        let json: gltf::json::Root = gltf::json::deserialize::from_slice(bytes).map_err(|e| invalid(gltf::Error::Deserialize(e)))?;
        (json, None)
    };
    // gltf-json 1.4's validation indexes the POSITION accessor before checking
    // that the index exists; check it first so validation cannot panic.
    for (mi, m) in json.meshes.iter().enumerate() {
        for (pi, p) in m.primitives.iter().enumerate() {
            for (_, acc) in p.attributes.iter() {
                if acc.value() >= json.accessors.len() {
                    return Err(MeshError::malformed(
                        file,
                        Location::Primitive {
                            mesh: mi,
                            primitive: pi,
                            accessor: Some(acc.value()),
                        },
                        format!(
                            "attribute refers to accessor {} but there are {}",
                            acc.value(),
                            json.accessors.len()
                        ),
                    ));
                }
            }
        }
    }
    let document = gltf::Document::from_json(json).map_err(invalid)?;
    let version = &document.as_json().asset.version;
    if version.split('.').next() != Some("2") {
        return Err(MeshError::Unsupported {
            file: file.into(),
            reason: format!("glTF version '{version}' (only 2.x)"),
        });
    }
    Ok((document, bin))
}

fn read_gltf_inner(
    bytes: &[u8],
    base_dir: Option<&Path>,
    file: &str,
    opts: &ReadOptions,
) -> Result<Mesh, MeshError> {
    let (document, bin) = parse_document(bytes, file)?;
    let buffers = load_buffers(&document, bin.map(|r| &bytes[r]), base_dir, file)?;
    let doc = &document;

    let mut warnings = Vec::new();
    let mut jobs: Vec<Job> = Vec::new();
    if opts.world {
        let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(s) => s.nodes().collect(),
            None => {
                let mut is_child = vec![false; doc.nodes().len()];
                for n in doc.nodes() {
                    for c in n.children() {
                        if let Some(f) = is_child.get_mut(c.index()) {
                            *f = true;
                        }
                    }
                }
                doc.nodes().filter(|n| !is_child[n.index()]).collect()
            }
        };
        let mut visited = vec![false; doc.nodes().len()];
        // Explicit stack (depth-first, children in order) so deep or cyclic
        // hierarchies cannot overflow the call stack.
        let mut stack: Vec<(gltf::Node, Mat4)> =
            roots.into_iter().rev().map(|n| (n, IDENTITY)).collect();
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut visited[node.index()], true) {
                warnings.push(format!(
                    "{file}: node {} reached twice (not a tree); second visit skipped",
                    node.index()
                ));
                continue;
            }
            let local = node.transform().matrix().map(|c| c.map(f64::from));
            let world = mat_mul(&parent, &local);
            if let Some(m) = node.mesh() {
                jobs.push(Job {
                    mesh: m.index(),
                    node: Some(node.index()),
                    matrix: Some(world),
                });
            }
            let children: Vec<_> = node.children().collect();
            for c in children.into_iter().rev() {
                stack.push((c, world));
            }
        }
    } else {
        jobs.extend(doc.meshes().map(|m| Job {
            mesh: m.index(),
            node: None,
            matrix: None,
        }));
    }

    let meshes: Vec<gltf::Mesh> = doc.meshes().collect();
    let total: u64 = jobs
        .iter()
        .map(|j| meshes[j.mesh].primitives().len() as u64)
        .sum();
    let mut done = 0u64;
    opts.report(0, total);

    let mut mesh = Mesh::default();
    let mut normals: Vec<[f32; 3]> = Vec::new();
    let mut tangents: Vec<[f32; 4]> = Vec::new();
    let (mut with_normals, mut with_tangents) = (0usize, 0usize);
    type Key = (Option<usize>, usize, usize, Option<usize>, Option<usize>);
    let mut cache: HashMap<Key, (u32, u32)> = HashMap::new();

    for job in &jobs {
        let gm = &meshes[job.mesh];
        let (lin, det) = match &job.matrix {
            Some(m) => {
                let l = [
                    [m[0][0], m[1][0], m[2][0]],
                    [m[0][1], m[1][1], m[2][1]],
                    [m[0][2], m[1][2], m[2][2]],
                ];
                let det = l[0][0] * (l[1][1] * l[2][2] - l[1][2] * l[2][1])
                    - l[0][1] * (l[1][0] * l[2][2] - l[1][2] * l[2][0])
                    + l[0][2] * (l[1][0] * l[2][1] - l[1][1] * l[2][0]);
                (Some(l), det)
            }
            None => (None, 1.0),
        };
        if !(det != 0.0 && det.is_finite()) {
            warnings.push(format!(
                "{file}: node {} has a singular or non-finite transform; its mesh {} skipped",
                job.node.unwrap_or(0),
                job.mesh
            ));
            done += gm.primitives().len() as u64;
            continue;
        }
        for prim in gm.primitives() {
            done += 1;
            opts.report(done, total);
            let pi = prim.index();
            let loc = |accessor: Option<usize>| Location::Primitive {
                mesh: job.mesh,
                primitive: pi,
                accessor,
            };
            let mode = prim.mode();
            if !matches!(
                mode,
                Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
            ) {
                warnings.push(format!(
                    "{file}: mesh {} primitive {pi} has mode {mode:?}; skipped",
                    job.mesh
                ));
                continue;
            }
            let pos = prim.get(&Semantic::Positions).ok_or_else(|| {
                MeshError::malformed(file, loc(None), "primitive has no POSITION attribute")
            })?;
            let uv = prim
                .get(&Semantic::TexCoords(0))
                .ok_or_else(|| MeshError::MissingUvs {
                    file: file.to_string(),
                    location: loc(None),
                    detail: "primitive has no TEXCOORD_0 attribute".into(),
                })?;
            let nrm = prim.get(&Semantic::Normals);
            let tan = prim.get(&Semantic::Tangents);
            let key: Key = (
                job.node,
                pos.index(),
                uv.index(),
                nrm.as_ref().map(|a| a.index()),
                tan.as_ref().map(|a| a.index()),
            );
            let (base, vcount) = match cache.get(&key) {
                Some(&v) => v,
                None if job.matrix.is_none() => {
                    // Local space: every attribute decoded straight from the
                    // buffer into the mesh's arrays.
                    let n = pos.count();
                    let p = read_vecs::<3, _>(&pos, Dimensions::Vec3, &buffers, file, loc(Some(pos.index())), "position")?;
                    let t = read_vecs::<2, _>(&uv, Dimensions::Vec2, &buffers, file, loc(Some(uv.index())), "texture coordinate")?;
                    let count_check = |a: &gltf::Accessor| {
                        if a.count() != n {
                            Err(MeshError::malformed(file, loc(Some(a.index())), format!("attribute has {} elements but POSITION has {n}", a.count())))
                        } else {
                            Ok(())
                        }
                    };
                    count_check(&uv)?;
                    let nv = nrm.as_ref().map(|a| count_check(a).and_then(|_| read_vecs::<3, _>(a, Dimensions::Vec3, &buffers, file, loc(Some(a.index())), "normal"))).transpose()?;
                    let tv = tan.as_ref().map(|a| count_check(a).and_then(|_| read_vecs::<4, _>(a, Dimensions::Vec4, &buffers, file, loc(Some(a.index())), "tangent"))).transpose()?;
                    let base = mesh.positions.len();
                    if base + n > u32::MAX as usize {
                        return Err(MeshError::Unsupported { file: file.into(), reason: "more than 2^32 vertices".into() });
                    }
                    mesh.positions.extend_from_slice(&p);
                    if opts.flip_v {
                        mesh.uvs.extend(t.iter().map(|&[s, v]| [s, 1.0 - v]));
                    } else {
                        mesh.uvs.extend_from_slice(&t);
                    }
                    match nv {
                        Some(v) => {
                            normals.extend_from_slice(&v);
                            with_normals += n;
                        }
                        None => normals.resize(base + n, [0.0; 3]),
                    }
                    match tv {
                        Some(v) => {
                            tangents.extend_from_slice(&v);
                            with_tangents += n;
                        }
                        None => tangents.resize(base + n, [0.0; 4]),
                    }
                    let v = (base as u32, n as u32);
                    cache.insert(key, v);
                    v
                }
                None => {
                    let n = pos.count();
                    let p = read_floats(
                        &pos,
                        Dimensions::Vec3,
                        &buffers,
                        file,
                        loc(Some(pos.index())),
                        "position",
                    )?;
                    let t = read_floats(
                        &uv,
                        Dimensions::Vec2,
                        &buffers,
                        file,
                        loc(Some(uv.index())),
                        "texture coordinate",
                    )?;
                    let count_check = |a: &gltf::Accessor| {
                        if a.count() != n {
                            Err(MeshError::malformed(
                                file,
                                loc(Some(a.index())),
                                format!(
                                    "attribute has {} elements but POSITION has {n}",
                                    a.count()
                                ),
                            ))
                        } else {
                            Ok(())
                        }
                    };
                    count_check(&uv)?;
                    let nv = match &nrm {
                        Some(a) => {
                            count_check(a)?;
                            Some(read_floats(
                                a,
                                Dimensions::Vec3,
                                &buffers,
                                file,
                                loc(Some(a.index())),
                                "normal",
                            )?)
                        }
                        None => None,
                    };
                    let tv = match &tan {
                        Some(a) => {
                            count_check(a)?;
                            Some(read_floats(
                                a,
                                Dimensions::Vec4,
                                &buffers,
                                file,
                                loc(Some(a.index())),
                                "tangent",
                            )?)
                        }
                        None => None,
                    };
                    let base = mesh.positions.len();
                    if base + n > u32::MAX as usize {
                        return Err(MeshError::Unsupported {
                            file: file.into(),
                            reason: "more than 2^32 vertices".into(),
                        });
                    }
                    for i in 0..n {
                        let mut q = [p[3 * i], p[3 * i + 1], p[3 * i + 2]];
                        if let Some(m) = &job.matrix {
                            q = [0, 1, 2].map(|r| {
                                m[0][r] * q[0] + m[1][r] * q[1] + m[2][r] * q[2] + m[3][r]
                            });
                        }
                        let q32 = q.map(|c| c as f32);
                        if !q32.iter().all(|c| c.is_finite()) {
                            return Err(MeshError::NonFinite {
                                file: file.into(),
                                location: loc(Some(pos.index())),
                                what: "position",
                            });
                        }
                        mesh.positions.push(q32);
                        let mut st = [t[2 * i] as f32, t[2 * i + 1] as f32];
                        if opts.flip_v {
                            st[1] = 1.0 - st[1];
                        }
                        mesh.uvs.push(st);
                        match &nv {
                            Some(v) => {
                                let mut nn = [v[3 * i], v[3 * i + 1], v[3 * i + 2]];
                                if let Some(l) = &lin {
                                    nn =
                                        normalize(mul3(&cofactor(l), nn).map(|c| c * det.signum()));
                                }
                                normals.push(nn.map(|c| c as f32));
                                with_normals += 1;
                            }
                            None => normals.push([0.0; 3]),
                        }
                        match &tv {
                            Some(v) => {
                                let mut xyz = [v[4 * i], v[4 * i + 1], v[4 * i + 2]];
                                let mut w = v[4 * i + 3];
                                if let Some(l) = &lin {
                                    xyz = normalize(mul3(l, xyz));
                                    w *= det.signum();
                                }
                                tangents.push([
                                    xyz[0] as f32,
                                    xyz[1] as f32,
                                    xyz[2] as f32,
                                    w as f32,
                                ]);
                                with_tangents += 1;
                            }
                            None => tangents.push([0.0; 4]),
                        }
                    }
                    let v = (base as u32, n as u32);
                    cache.insert(key, v);
                    v
                }
            };
            let idx: Vec<u32> = match prim.indices() {
                Some(a) => {
                    let raw = read_indices(&a, &buffers, file, loc(Some(a.index())))?;
                    for &i in &raw {
                        if i >= vcount {
                            return Err(MeshError::IndexOutOfRange {
                                file: file.into(),
                                location: loc(Some(a.index())),
                                what: "vertex",
                                index: i as i64,
                                count: vcount as usize,
                            });
                        }
                    }
                    raw
                }
                None => (0..vcount).collect(),
            };
            let first = mesh.indices.len() as u32;
            let mut push = |a: u32, b: u32, c: u32| {
                let t = if det < 0.0 { [a, c, b] } else { [a, b, c] };
                mesh.indices.push(t.map(|i| i + base));
            };
            match mode {
                Mode::Triangles => {
                    if idx.len() % 3 != 0 {
                        warnings.push(format!(
                            "{file}: mesh {} primitive {pi}: {} indices is not a multiple of 3; last {} ignored",
                            job.mesh,
                            idx.len(),
                            idx.len() % 3
                        ));
                    }
                    for t in idx.chunks_exact(3) {
                        push(t[0], t[1], t[2]);
                    }
                }
                Mode::TriangleStrip => {
                    for i in 0..idx.len().saturating_sub(2) {
                        if i % 2 == 0 {
                            push(idx[i], idx[i + 1], idx[i + 2]);
                        } else {
                            push(idx[i + 1], idx[i], idx[i + 2]);
                        }
                    }
                }
                _ => {
                    for i in 1..idx.len().saturating_sub(1) {
                        push(idx[i], idx[i + 1], idx[0]);
                    }
                }
            }
            if mesh.indices.len() > u32::MAX as usize {
                return Err(MeshError::Unsupported {
                    file: file.into(),
                    reason: "more than 2^32 triangles".into(),
                });
            }
            mesh.primitives.push(Primitive {
                mesh: job.mesh as u32,
                primitive: pi as u32,
                node: job.node.map(|n| n as u32),
                triangles: first..mesh.indices.len() as u32,
            });
        }
    }
    let nverts = mesh.positions.len();
    if with_normals == nverts && nverts > 0 {
        mesh.normals = Some(normals);
    } else if with_normals > 0 {
        warnings.push(format!(
            "{file}: only {with_normals} of {nverts} vertices have NORMAL; normals dropped"
        ));
    }
    if with_tangents == nverts && nverts > 0 {
        mesh.tangents = Some(tangents);
    } else if with_tangents > 0 {
        warnings.push(format!(
            "{file}: only {with_tangents} of {nverts} vertices have TANGENT; tangents dropped"
        ));
    }
    mesh.position_ids = weld_ids(&mesh.positions);
    mesh.warnings = warnings;
    opts.report(total, total);
    Ok(mesh)
}

fn mul3(l: &[[f64; 3]; 3], v: [f64; 3]) -> [f64; 3] {
    [0, 1, 2].map(|r| l[r][0] * v[0] + l[r][1] * v[1] + l[r][2] * v[2])
}

/// Cofactor matrix of `l` (= det · inverse transpose).
fn cofactor(l: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut c = [[0.0; 3]; 3];
    for (r, row) in c.iter_mut().enumerate() {
        for (k, v) in row.iter_mut().enumerate() {
            let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
            let (k1, k2) = ((k + 1) % 3, (k + 2) % 3);
            *v = l[r1][k1] * l[r2][k2] - l[r1][k2] * l[r2][k1];
        }
    }
    c
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if len > 0.0 && len.is_finite() {
        v.map(|c| c / len)
    } else {
        v
    }
}

/// Every buffer's bytes: the GLB BIN chunk `blob` borrowed, data URIs
/// decoded, external files read (inside `base_dir` only, no longer than
/// their `byteLength`).
pub(crate) fn load_buffers<'g>(
    gltf: &gltf::Document,
    blob: Option<&'g [u8]>,
    base_dir: Option<&Path>,
    file: &str,
) -> Result<Vec<Cow<'g, [u8]>>, MeshError> {
    let mut out = Vec::new();
    for b in gltf.buffers() {
        let loc = Location::Gltf {
            what: "buffer",
            index: b.index(),
        };
        let data: Cow<[u8]> = match b.source() {
            gltf::buffer::Source::Bin => match blob {
                Some(blob) => Cow::Borrowed(blob),
                None => {
                    return Err(MeshError::malformed(
                        file,
                        loc,
                        "refers to a GLB BIN chunk that is absent",
                    ))
                }
            },
            gltf::buffer::Source::Uri(uri) => {
                if let Some(rest) = uri.strip_prefix("data:") {
                    let (meta, payload) = rest.split_once(',').ok_or_else(|| {
                        MeshError::malformed(file, loc.clone(), "data URI without ','")
                    })?;
                    if !meta.ends_with(";base64") {
                        return Err(MeshError::Unsupported {
                            file: file.into(),
                            reason: format!("buffer {}: data URI that is not base64", b.index()),
                        });
                    }
                    let decoded = base64::engine::general_purpose::STANDARD
                        .decode(payload.trim_end())
                        .map_err(|e| {
                            MeshError::malformed(
                                file,
                                loc.clone(),
                                format!("bad base64 in data URI: {e}"),
                            )
                        })?;
                    Cow::Owned(decoded)
                } else {
                    let dir = base_dir.ok_or_else(|| MeshError::Unsupported {
                        file: file.into(),
                        reason: format!("external buffer '{uri}' but no base directory given"),
                    })?;
                    let max = (b.length() as u64).div_ceil(4) * 4;
                    let what = format!("buffer {}", b.index());
                    let data = crate::uri::read_external(dir, uri, file, &what, max)?;
                    Cow::Owned(data)
                }
            }
        };
        if data.len() < b.length() {
            return Err(MeshError::malformed(
                file,
                loc,
                format!(
                    "byteLength is {} but only {} bytes are present",
                    b.length(),
                    data.len()
                ),
            ));
        }
        out.push(data);
    }
    Ok(out)
}
