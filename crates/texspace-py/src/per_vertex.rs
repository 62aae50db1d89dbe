//! Per-vertex results: texspace's own per-vertex frames
//! (`texspace::vertex`) and MikkTSpace tangents (the `bevy_mikktspace`
//! crate, a faithful port of the reference C code) in glTF's convention.
//! Both re-index the mesh: a vertex is split where its corners get
//! different results (a mirror boundary, separate fans, a hard edge).

use crate::args::{batch_error, check_shape, first_non_finite, guard, index_message, non_finite_error, options, readonly, value_error};
use crate::{is_f32, rows, Float, Input};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use texspace::vertex::{self, Pooling};
use texspace::{BatchOptions, MeshView, Real};

fn bits<S: Real>(x: S) -> u64 {
    let x = x.to_f64();
    if x == 0.0 {
        0
    } else {
        x.to_bits()
    }
}

/// Welded position id per vertex: vertices with bit-equal positions (−0
/// and +0 alike) share an id.
fn position_ids<S: Real>(p: &[[S; 3]]) -> Vec<u32> {
    let mut map: HashMap<[u64; 3], u32> = HashMap::with_capacity(p.len());
    p.iter()
        .map(|v| {
            let next = map.len() as u32;
            *map.entry(v.map(bits)).or_insert(next)
        })
        .collect()
}

/// Optional `(V, 3)` normals of `S`, checked (shape, finite values).
fn normals_of<'py, S: Float>(normals: Option<&Bound<'py, PyAny>>, v: usize) -> PyResult<Option<PyReadonlyArray2<'py, S>>> {
    let Some(n) = normals else { return Ok(None) };
    let a: PyReadonlyArray2<S> = readonly(n, "normals", &format!("a C-contiguous {} array of shape (V, 3)", S::NAME))?;
    let r = rows::<S, 3>(&a, "normals")?;
    check_shape("normals", a.shape(), &[v, 3])?;
    if let Some(i) = first_non_finite(r) {
        return Err(non_finite_error("normals", r, i));
    }
    Ok(Some(a))
}

fn vertex_impl<'py, S: Float>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    uvs: &Bound<'py, PyAny>,
    indices: Option<&Bound<'py, PyAny>>,
    normals: Option<&Bound<'py, PyAny>>,
    opts: BatchOptions,
) -> PyResult<Bound<'py, PyDict>> {
    let input = Input::<S>::new(positions, uvs, indices)?;
    let (mesh, t) = input.view(py)?;
    let na = normals_of::<S>(normals, mesh.positions.len())?;
    let ns = na.as_ref().map(|a| rows::<S, 3>(a, "normals")).transpose()?;
    // The core's fused per-vertex driver: per-triangle frames are made and
    // reduced chunk by chunk on `threads` threads, never stored whole.
    let (vf, _) = py
        .allow_threads(|| {
            let ids = position_ids(mesh.positions);
            let pooling = Pooling { position_ids: Some(&ids), normals: ns };
            vertex::vertex_frames_with(&mesh, &pooling, &opts)
        })
        .map_err(batch_error)?;
    let n = vf.len();
    let frames: Vec<S> = (0..n).flat_map(|i| vf.matrix(i).into_iter().flatten()).collect();
    let d = PyDict::new(py);
    d.set_item("frames", PyArray1::from_vec(py, frames).reshape([n, 3, 3])?)?;
    d.set_item("remap", PyArray1::from_slice(py, &vf.remap))?;
    let ix: Vec<u32> = vf.indices.iter().flatten().copied().collect();
    d.set_item("indices", PyArray1::from_vec(py, ix).reshape([t, 3])?)?;
    d.set_item("signs", PyArray1::from_slice(py, &vf.sign))?;
    d.set_item("status", PyArray1::from_vec(py, vf.status.iter().map(|s| s.0).collect()))?;
    Ok(d)
}

/// texspace's per-vertex frames (see `texspace.vertex_frames`): a dict of
/// `frames` `(V′, 3, 3)`, `remap`, `indices`, `signs`, `status`.
#[pyfunction]
#[pyo3(signature = (positions, uvs, indices, normals, rule, depth, mode, threads))]
#[allow(clippy::too_many_arguments)]
pub fn vertex_frames<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    uvs: &Bound<'py, PyAny>,
    indices: Option<&Bound<'py, PyAny>>,
    normals: Option<&Bound<'py, PyAny>>,
    rule: &Bound<'py, PyAny>,
    depth: &Bound<'py, PyAny>,
    mode: &str,
    threads: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let opts = options(rule, depth, mode, threads)?;
        if opts.frame.mode != texspace::Mode::Direction {
            return Err(value_error("mode must be \"direction\" for per-vertex frames: they average the rows of M; the rows of B (mode \"vector\") are gradients and are per triangle only"));
        }
        if is_f32(positions) {
            vertex_impl::<f32>(py, positions, uvs, indices, normals, opts)
        } else {
            vertex_impl::<f64>(py, positions, uvs, indices, normals, opts)
        }
    })
}

/// The mesh as `bevy_mikktspace` reads it, and the tangent of every corner
/// it writes back.
struct Corners<'a> {
    mesh: MeshView<'a, f32>,
    normals: &'a [[f32; 3]],
    tangents: Vec<[f32; 4]>,
}

impl Corners<'_> {
    fn vertex(&self, face: usize, vert: usize) -> usize {
        match self.mesh.indices {
            Some(ix) => ix.get(face).and_then(|t| t.get(vert)).map_or(0, |&i| i as usize),
            None => 3 * face + vert,
        }
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.tangents.len() / 3
    }
    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }
    fn position(&self, face: usize, vert: usize) -> [f32; 3] {
        self.mesh.positions.get(self.vertex(face, vert)).copied().unwrap_or_default()
    }
    fn normal(&self, face: usize, vert: usize) -> [f32; 3] {
        self.normals.get(self.vertex(face, vert)).copied().unwrap_or_default()
    }
    fn tex_coord(&self, face: usize, vert: usize) -> [f32; 2] {
        self.mesh.uvs.get(self.vertex(face, vert)).copied().unwrap_or_default()
    }
    fn set_tangent(&mut self, ts: Option<bevy_mikktspace::TangentSpace>, face: usize, vert: usize) {
        // No result (a degenerate face with no neighbour to borrow from):
        // the reference C code's default frame.
        let t = ts.unwrap_or_default().tangent_encoded();
        // glTF's convention: the texture coordinates are V-down as stored,
        // and glTF's bitangent is cross(N, T)·w with the normal map's green
        // channel pointing up the image, so w is the reference's sign
        // negated (as three.js does for glTF; equal to running MikkTSpace on
        // (u, −v)).
        if let Some(c) = self.tangents.get_mut(3 * face + vert) {
            *c = [t[0], t[1], t[2], -t[3]];
        }
    }
}

/// MikkTSpace tangents `(V′, 4)` in glTF's convention, re-indexed (see
/// `texspace.mikktspace_tangents`): a dict of `tangents`, `remap`, `indices`.
#[pyfunction]
#[pyo3(signature = (positions, normals, uvs, indices))]
pub fn mikktspace_tangents<'py>(
    py: Python<'py>,
    positions: &Bound<'py, PyAny>,
    normals: &Bound<'py, PyAny>,
    uvs: &Bound<'py, PyAny>,
    indices: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    guard(|| {
        let input = Input::<f32>::new(positions, uvs, indices)?;
        let (mesh, t) = input.view(py)?;
        let nv = mesh.positions.len();
        let na = normals_of::<f32>(Some(normals), nv)?.ok_or_else(|| value_error("normals are required"))?;
        let ns = rows::<f32, 3>(&na, "normals")?;
        if let Some(ix) = mesh.indices {
            if let Some((tri, c, i)) = ix.iter().enumerate().find_map(|(t, tri)| tri.iter().position(|&i| i as usize >= nv).map(|c| (t, c, tri[c]))) {
                return Err(value_error(index_message(tri, c, i as i128, nv)));
            }
        }
        let mut corners = Corners { mesh, normals: ns, tangents: Vec::new() };
        corners.tangents.try_reserve_exact(3 * t).map_err(|_| pyo3::exceptions::PyMemoryError::new_err(format!("mikktspace_tangents: cannot allocate tangents for {t} triangles")))?;
        corners.tangents.resize(3 * t, [1.0, 0.0, 0.0, 1.0]);
        let (tangents, remap, out_ix) = py.allow_threads(|| {
            // The error type has no variants: generation cannot fail.
            let _ = bevy_mikktspace::generate_tangents(&mut corners);
            reindex(&corners)
        });
        let n = remap.len();
        let d = PyDict::new(py);
        d.set_item("tangents", PyArray1::from_vec(py, tangents).reshape([n, 4])?)?;
        d.set_item("remap", PyArray1::from_vec(py, remap))?;
        d.set_item("indices", PyArray1::from_vec(py, out_ix).reshape([t, 3])?)?;
        Ok(d)
    })
}

/// One output vertex per distinct (input vertex, tangent) pair, in
/// input-vertex order (copies of one vertex adjacent, in the order of their
/// first corner): flat tangents, the remap, and the flat index list.
fn reindex(c: &Corners<'_>) -> (Vec<f32>, Vec<u32>, Vec<u32>) {
    let key = |k: usize| (c.vertex(k / 3, k % 3) as u32, c.tangents[k].map(|x| if x == 0.0 { 0 } else { x.to_bits() }));
    let mut first: HashMap<(u32, [u32; 4]), usize> = HashMap::new();
    for k in 0..c.tangents.len() {
        first.entry(key(k)).or_insert(k);
    }
    let mut order: Vec<((u32, [u32; 4]), usize)> = first.into_iter().collect();
    order.sort_unstable_by_key(|&((v, _), k)| (v, k));
    let id: HashMap<(u32, [u32; 4]), u32> = order.iter().enumerate().map(|(i, &(key, _))| (key, i as u32)).collect();
    let tangents = order.iter().flat_map(|&(_, k)| c.tangents[k]).collect();
    let remap = order.iter().map(|&((v, _), _)| v).collect();
    let ix = (0..c.tangents.len()).map(|k| id.get(&key(k)).copied().unwrap_or(0)).collect();
    (tangents, remap, ix)
}
