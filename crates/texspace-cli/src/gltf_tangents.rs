//! `texspace frames IN.glb|IN.gltf --out OUT.glb|OUT.gltf`: the input
//! document written back whole, with TANGENT added (and, with `--tangent
//! texspace`, texspace's `_TEXSPACE_*` attributes), and the `--tangent`
//! choice for OBJ and PLY input written as glTF.

use anyhow::{Context, Result};
use rayon::prelude::*;
use std::path::Path;
use texspace::BatchOptions;
use texspace_mesh::{AttributeValues, CornerAttribute, GltfDoc, Mesh, PrimitiveGeometry};

use crate::mesh_frames;

/// Which TANGENT a glTF output carries.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Tangent {
    /// Keep a primitive's own TANGENT; MikkTSpace for those without one.
    #[default]
    Keep,
    /// MikkTSpace for every primitive (what glTF assumes and bakers use).
    Mikktspace,
    /// texspace's per-vertex frames, with _TEXSPACE_DPDS, _TEXSPACE_DPDT, _TEXSPACE_NORMAL_SCALE.
    Texspace,
}

/// Per-corner attributes of one primitive, or why it is left as it is.
enum Plan {
    Leave(String),
    Set(PrimitiveGeometry, Vec<CornerAttribute>, usize),
}

fn corners<T: Copy>(per_vertex: &[T], tris: &[[u32; 3]]) -> Vec<T> {
    tris.iter().flatten().map(|&v| per_vertex[v as usize]).collect()
}

/// texspace's per-vertex frames of one primitive, as corner attributes.
fn texspace_corners(g: &PrimitiveGeometry, opts: &BatchOptions) -> Result<Vec<CornerAttribute>> {
    let mut mesh = Mesh {
        positions: g.positions.clone(),
        uvs: g.uvs.clone(),
        normals: g.normals.clone(),
        indices: g.triangles.clone(),
        ..Mesh::default()
    };
    mesh.weld_positions();
    let out = mesh_frames::gltf_output(&mesh, opts)?;
    let tris = &out.mesh.indices;
    let mut attrs = vec![CornerAttribute {
        name: "TANGENT".into(),
        values: AttributeValues::Vec4(corners(out.extra.tangents.as_deref().unwrap_or_default(), tris)),
    }];
    for c in &out.extra.custom {
        let values = match &c.values {
            AttributeValues::Scalar(v) => AttributeValues::Scalar(corners(v, tris)),
            AttributeValues::Vec2(v) => AttributeValues::Vec2(corners(v, tris)),
            AttributeValues::Vec3(v) => AttributeValues::Vec3(corners(v, tris)),
            AttributeValues::Vec4(v) => AttributeValues::Vec4(corners(v, tris)),
        };
        attrs.push(CornerAttribute { name: c.name.clone(), values });
    }
    Ok(attrs)
}

fn plan(doc: &GltfDoc, info: &texspace_mesh::PrimitiveInfo, tangent: Tangent, opts: &BatchOptions) -> Result<Plan> {
    let what = format!("{}: mesh {} primitive {}", doc.file, info.mesh, info.primitive);
    if !info.triangles {
        return Ok(Plan::Leave(format!("{what} is not made of triangles; left as it is")));
    }
    if !info.has_normal {
        return Ok(Plan::Leave(format!(
            "{what} has no NORMAL: glTF viewers then use flat normals and ignore TANGENT; left as it is"
        )));
    }
    if !info.has_uv_set {
        return Ok(Plan::Leave(format!("{what} has no TEXCOORD_{}: no tangents without texture coordinates; left as it is", info.uv_set)));
    }
    if tangent == Tangent::Keep && info.has_tangent {
        return Ok(Plan::Leave(format!("{what} has its own TANGENT; kept (--tangent mikktspace recomputes it)")));
    }
    let g = doc.geometry(info.mesh, info.primitive, info.uv_set)?;
    if g.triangles.is_empty() {
        return Ok(Plan::Leave(format!("{what} has no triangles; left as it is")));
    }
    let (attrs, fallback) = match tangent {
        Tangent::Texspace => (texspace_corners(&g, opts).with_context(|| what.clone())?, 0),
        _ => {
            let n = g.normals.as_deref().unwrap_or_default();
            let t = texspace_mesh::mikktspace_corners(&g.positions, n, &g.uvs, &g.triangles);
            (vec![CornerAttribute { name: "TANGENT".into(), values: AttributeValues::Vec4(t.corners) }], t.fallback)
        }
    };
    Ok(Plan::Set(g, attrs, fallback))
}

/// Writes `input` (a glTF) to `out` with tangents added; notes on stderr.
pub fn run(input: &Path, out: &Path, tangent: Tangent, opts: &BatchOptions, outputs: &mut crate::output::Outputs) -> Result<()> {
    let sp = mesh_frames::spinner(format!("reading {}", input.display()));
    let doc = GltfDoc::open(input);
    sp.finish_and_clear();
    let mut doc = doc?;
    let infos = doc.primitives();
    let pb = mesh_frames::progress_bar("tangents", "primitives");
    pb.set_length(infos.len() as u64);
    let plans: Vec<Result<Plan>> = infos
        .par_iter()
        .map(|info| {
            let r = plan(&doc, info, tangent, opts);
            pb.inc(1);
            r
        })
        .collect();
    pb.finish_and_clear();
    let (mut written, mut split, mut fallback) = (0usize, 0usize, 0usize);
    for (info, p) in infos.iter().zip(plans) {
        match p? {
            Plan::Leave(note) => eprintln!("note: {note}"),
            Plan::Set(g, attrs, fb) => {
                let r = doc.set_corner_attributes(info.mesh, info.primitive, &g, &attrs)?;
                written += 1;
                split += r.vertices_after - r.vertices_before;
                fallback += fb;
            }
        }
    }
    let sp = mesh_frames::spinner(format!("writing {}", out.display()));
    // Staged with the command's other outputs: external buffers and images
    // copied beside a `.gltf` first, the document last (all or none).
    let r = doc.files(out).map_err(anyhow::Error::new).and_then(|files| files.iter().try_for_each(|(dest, data)| outputs.bytes(dest, data)));
    sp.finish_and_clear();
    r?;
    let how = match tangent {
        Tangent::Texspace => "texspace per-vertex frames",
        _ => "MikkTSpace",
    };
    eprintln!(
        "{}: TANGENT ({how}) written for {written} of {} primitives; {split} vertices split where corners disagree; everything else as in {}",
        out.display(),
        infos.len(),
        input.display()
    );
    if fallback > 0 {
        eprintln!("note: {fallback} corners of degenerate triangles got an arbitrary tangent perpendicular to the normal");
    }
    Ok(())
}

/// OBJ or PLY input (texture coordinates already V down) with MikkTSpace
/// tangents: normals are the file's, else area-weighted; vertices split
/// where MikkTSpace gives one vertex different tangents.
pub fn mikktspace_mesh(mesh: &Mesh) -> (Mesh, usize) {
    let mut m = mesh.clone();
    let smooth = mesh.area_weighted_normals();
    let unit = |v: [f32; 3]| {
        let l = (v[0] as f64).hypot(v[1] as f64).hypot(v[2] as f64);
        (l > 1e-30 && l.is_finite()).then(|| v.map(|c| (c as f64 / l) as f32))
    };
    let normals = match &mesh.normals {
        Some(n) => n.iter().zip(&smooth).map(|(&v, &s)| unit(v).unwrap_or(s)).collect(),
        None => smooth,
    };
    m.normals = Some(normals);
    let t = texspace_mesh::mikktspace_corners(&m.positions, m.normals.as_deref().unwrap_or_default(), &m.uvs, &m.indices);
    (m.with_corner_tangents(&t.corners), t.fallback)
}
