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

/// Per-corner attributes of one primitive (given per corner, or per vertex
/// of a re-indexed copy with its triangles), or why it is left as it is.
enum Plan {
    Leave(String),
    Set(PrimitiveGeometry, Option<Vec<[u32; 3]>>, Vec<CornerAttribute>, usize),
}

/// texspace's per-vertex frames of one primitive: the triangles over its
/// output vertices and the attributes per output vertex (not expanded to
/// one value per corner: the document edit reads them through the index).
/// The geometry is lent to the computation and given back, not copied.
fn texspace_vertices(g: PrimitiveGeometry, opts: &BatchOptions) -> (PrimitiveGeometry, Result<(Vec<[u32; 3]>, Vec<CornerAttribute>)>) {
    let mut mesh = Mesh { positions: g.positions, uvs: g.uvs, normals: g.normals, indices: g.triangles, ..Mesh::default() };
    mesh.weld_positions();
    let r = mesh_frames::vertex_output(&mesh, opts).map(|mut out| {
        let mut attrs = vec![CornerAttribute { name: "TANGENT".into(), values: AttributeValues::Vec4(out.tangents) }];
        attrs.extend(mesh_frames::texspace_attributes(&mut out.frames).into_iter().map(|c| CornerAttribute { name: c.name, values: c.values }));
        (std::mem::take(&mut out.frames.indices), attrs)
    });
    let g = PrimitiveGeometry { positions: mesh.positions, uvs: mesh.uvs, normals: mesh.normals, tangents: g.tangents, triangles: mesh.indices };
    (g, r)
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
    let mut g = doc.geometry(info.mesh, info.primitive, info.uv_set)?;
    if g.triangles.is_empty() {
        return Ok(Plan::Leave(format!("{what} has no triangles; left as it is")));
    }
    let (index, attrs, fallback) = match tangent {
        Tangent::Texspace => {
            let (back, r) = texspace_vertices(g, opts);
            g = back;
            let (index, attrs) = r.with_context(|| what.clone())?;
            (Some(index), attrs, 0)
        }
        _ => {
            let n = g.normals.as_deref().unwrap_or_default();
            let t = mikktspace(&g.positions, n, &g.uvs, &g.triangles);
            (None, vec![CornerAttribute { name: "TANGENT".into(), values: AttributeValues::Vec4(t.corners) }], t.fallback)
        }
    };
    // The edit needs only the vertex count and the triangles: the rest goes
    // now, not after every primitive is planned (peak memory).
    (g.normals, g.uvs, g.tangents) = (None, Vec::new(), None);
    Ok(Plan::Set(g, index, attrs, fallback))
}

/// MikkTSpace per corner, in pieces where that is exact. For benchmarks,
/// `TEXSPACE_MIKK_PIECE_TRIANGLES` sets the piece size (one larger than half
/// the mesh: one call).
fn mikktspace(positions: &[[f32; 3]], normals: &[[f32; 3]], uvs: &[[f32; 2]], triangles: &[[u32; 3]]) -> texspace_mesh::MikkTangents {
    let piece_triangles = std::env::var("TEXSPACE_MIKK_PIECE_TRIANGLES").ok().and_then(|s| s.parse().ok()).unwrap_or(0);
    texspace_mesh::mikktspace_corners_with(positions, normals, uvs, triangles, &texspace_mesh::MikkOptions { piece_triangles, ..Default::default() })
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
    release_freed_memory();
    pb.finish_and_clear();
    let (mut written, mut split, mut fallback) = (0usize, 0usize, 0usize);
    for (info, p) in infos.iter().zip(plans) {
        match p? {
            Plan::Leave(note) => eprintln!("note: {note}"),
            Plan::Set(g, index, attrs, fb) => {
                let r = match &index {
                    Some(ix) => doc.set_indexed_attributes(info.mesh, info.primitive, &g, ix, &attrs)?,
                    None => doc.set_corner_attributes(info.mesh, info.primitive, &g, &attrs)?,
                };
                written += 1;
                split += r.vertices_after - r.vertices_before;
                fallback += fb;
            }
        }
    }
    let sp = mesh_frames::spinner(format!("writing {}", out.display()));
    // Staged with the command's other outputs: external buffers and images
    // copied beside a `.gltf` first, the document last (all or none).
    // Each file streamed to its temporary piece by piece (the input's
    // buffers and the added views are not copied into one array first).
    let r = doc
        .output_files(out)
        .map_err(anyhow::Error::new)
        .and_then(|files| files.iter().try_for_each(|f| outputs.write_with(&f.path, |w| Ok(f.write_to(w)?))));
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
    let t = mikktspace(&m.positions, m.normals.as_deref().unwrap_or_default(), &m.uvs, &m.indices);
    (m.with_corner_tangents(&t.corners), t.fallback)
}

/// Hands the memory the planning threads freed back to the system. glibc
/// keeps what a thread frees in that thread's arena (and raises its mmap
/// threshold after large frees), so the MikkTSpace pieces' and the
/// per-vertex driver's scratch would otherwise stay resident through the
/// document edit: about a third of the command's peak on a 2M-triangle mesh.
fn release_freed_memory() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        extern "C" {
            fn malloc_trim(pad: usize) -> i32;
        }
        // SAFETY: malloc_trim takes no pointers and only returns free pages
        // of glibc's own arenas to the system; any thread may call it.
        #[allow(unsafe_code)]
        unsafe {
            malloc_trim(0);
        }
    }
}
