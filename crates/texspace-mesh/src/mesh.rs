//! The in-memory mesh every reader produces and the writer consumes.

use rayon::prelude::*;
use std::fmt;
use std::ops::Range;

use crate::error::{Location, MeshError};

/// One source primitive: a contiguous range of [`Mesh::indices`].
///
/// glTF readers produce one entry per (node instance,) mesh and primitive, in
/// file order; OBJ and PLY readers produce a single entry covering everything.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Primitive {
    /// Index of the glTF mesh (0 for OBJ and PLY).
    pub mesh: u32,
    /// Index of the primitive within its glTF mesh (0 for OBJ and PLY).
    pub primitive: u32,
    /// Index of the glTF node whose world transform was applied
    /// (`None` in local space and for OBJ and PLY).
    pub node: Option<u32>,
    /// The triangles of this primitive, as a range into [`Mesh::indices`].
    pub triangles: Range<u32>,
}

/// A triangle mesh with one texture coordinate per vertex.
///
/// Invariants (checked by [`Mesh::validate`]): `positions`, `uvs`,
/// `position_ids` and (when present) `normals`, `tangents` have one entry per
/// vertex; every index in `indices` is `< positions.len()`; all values are
/// finite. Texture coordinates are exactly as stored in the file (glTF's V
/// points down, OBJ's and PLY's V points up) unless [`ReadOptions::flip_v`]
/// was set.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions (xyz).
    pub positions: Vec<[f32; 3]>,
    /// Vertex texture coordinates (st, also called uv).
    pub uvs: Vec<[f32; 2]>,
    /// Vertex normals, when the file has them for every vertex.
    pub normals: Option<Vec<[f32; 3]>>,
    /// Vertex tangents (xyz, w = ±1 handedness as in glTF), when the file has them.
    pub tangents: Option<Vec<[f32; 4]>>,
    /// Triangles as vertex indices, in file order (polygons fan-triangulated).
    pub indices: Vec<[u32; 3]>,
    /// Per vertex: the id of its welded 3D position; two vertices with the same
    /// id are the same point of the file. OBJ: the 0-based `v` index. glTF and
    /// PLY: dense ids in first-use order, welded by exact bit equality of the
    /// position (with `-0.0` equal to `+0.0`).
    pub position_ids: Vec<u32>,
    /// Source primitives, in order, covering `indices`.
    pub primitives: Vec<Primitive>,
    /// Non-fatal oddities met while reading (skipped primitives, dropped
    /// normals, ...), one human-readable sentence each.
    pub warnings: Vec<String>,
}

/// Options shared by every reader.
#[derive(Clone, Copy, Default)]
pub struct ReadOptions<'a> {
    /// Replace each texture coordinate `v` by `1 − v` after reading
    /// (converts between glTF's V-down and OBJ/PLY's V-up conventions).
    /// Tangents are left as stored.
    pub flip_v: bool,
    /// glTF only: apply node world transforms (positions by the world matrix,
    /// normals by its inverse transpose, tangent xyz by its linear part, both
    /// renormalised; tangent w and the triangle winding flipped where the
    /// determinant is negative) and emit each mesh once per node instance of
    /// the default scene (else scene 0, else every root node). When `false`
    /// (the default) each mesh is read once, in mesh order, in local space.
    pub world: bool,
    /// Optional progress callback `(done, total)`; the unit is bytes for OBJ
    /// and PLY and primitives for glTF. Called a bounded number of times,
    /// always finally with `done == total`.
    pub progress: Option<&'a dyn Fn(u64, u64)>,
}

impl fmt::Debug for ReadOptions<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("ReadOptions")
            .field("flip_v", &self.flip_v)
            .field("world", &self.world)
            .field("progress", &self.progress.map(|_| "<callback>"))
            .finish()
    }
}

impl ReadOptions<'_> {
    pub(crate) fn report(&self, done: u64, total: u64) {
        if let Some(p) = self.progress {
            p(done, total);
        }
    }
}

/// Key for welding positions by bit equality, with -0.0 folded onto +0.0.
pub(crate) fn position_key(p: [f32; 3]) -> [u32; 3] {
    p.map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

impl Mesh {
    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len()
    }

    /// Replaces every texture coordinate `v` by `1 − v` (see [`ReadOptions::flip_v`]).
    pub fn flip_v(&mut self) {
        for uv in &mut self.uvs {
            uv[1] = 1.0 - uv[1];
        }
    }

    /// Recomputes [`Mesh::position_ids`] by exact bit equality of the positions
    /// (dense ids in first-use order, `-0.0` equal to `+0.0`).
    pub fn weld_positions(&mut self) {
        self.position_ids = weld_ids(&self.positions);
    }

    /// Checks the invariants documented on [`Mesh`]; `file` names the mesh in
    /// the error.
    pub fn validate(&self, file: &str) -> Result<(), MeshError> {
        let n = self.positions.len();
        let bad = |location, message: String| MeshError::InvalidMesh {
            file: file.to_string(),
            location,
            message,
        };
        let check_len = |what: &str, len: usize| {
            if len != n {
                Err(bad(
                    Location::File,
                    format!("{len} {what} for {n} positions"),
                ))
            } else {
                Ok(())
            }
        };
        check_len("uvs", self.uvs.len())?;
        check_len("position ids", self.position_ids.len())?;
        if let Some(nm) = &self.normals {
            check_len("normals", nm.len())?;
        }
        if let Some(t) = &self.tangents {
            check_len("tangents", t.len())?;
        }
        let nonfinite = |location, what| MeshError::NonFinite {
            file: file.to_string(),
            location,
            what,
        };
        for (i, p) in self.positions.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(nonfinite(Location::Vertex(i), "position"));
            }
        }
        for (i, p) in self.uvs.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(nonfinite(Location::Vertex(i), "texture coordinate"));
            }
        }
        if let Some(nm) = &self.normals {
            for (i, p) in nm.iter().enumerate() {
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(nonfinite(Location::Vertex(i), "normal"));
                }
            }
        }
        if let Some(t) = &self.tangents {
            for (i, p) in t.iter().enumerate() {
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(nonfinite(Location::Vertex(i), "tangent"));
                }
            }
        }
        for (t, tri) in self.indices.iter().enumerate() {
            for &i in tri {
                if i as usize >= n {
                    return Err(MeshError::IndexOutOfRange {
                        file: file.to_string(),
                        location: Location::Triangle(t),
                        what: "vertex",
                        index: i as i64,
                        count: n,
                    });
                }
            }
        }
        let mut next = 0u32;
        for (k, p) in self.primitives.iter().enumerate() {
            if p.triangles.start != next || p.triangles.end < p.triangles.start {
                return Err(bad(
                    Location::File,
                    format!(
                        "primitive entry {k} covers {:?}, expected to start at {next}",
                        p.triangles
                    ),
                ));
            }
            next = p.triangles.end;
        }
        if !self.primitives.is_empty() && next as usize != self.indices.len() {
            return Err(bad(
                Location::File,
                format!(
                    "primitives cover {next} of {} triangles",
                    self.indices.len()
                ),
            ));
        }
        Ok(())
    }

    /// Area-weighted vertex normals, accumulated over welded positions (so UV
    /// seams do not show as creases), unit length; a vertex with no
    /// non-degenerate incident triangle gets `(0, 0, 1)`.
    ///
    /// Assumes the mesh is valid ([`Mesh::validate`]); out-of-range indices are skipped.
    pub fn area_weighted_normals(&self) -> Vec<[f32; 3]> {
        let ids = &self.position_ids;
        let max_id = ids.iter().copied().max().map_or(0, |m| m as usize + 1);
        let mut acc = vec![[0f64; 3]; max_id];
        let n = self.positions.len();
        for tri in &self.indices {
            if tri.iter().any(|&i| i as usize >= n) {
                continue;
            }
            let p = tri.map(|i| self.positions[i as usize].map(f64::from));
            let a = sub(p[1], p[0]);
            let b = sub(p[2], p[0]);
            // |a × b| is twice the area, so the sum is area-weighted.
            let c = cross(a, b);
            for &i in tri {
                if let Some(slot) = ids.get(i as usize).and_then(|&id| acc.get_mut(id as usize)) {
                    for k in 0..3 {
                        slot[k] += c[k];
                    }
                }
            }
        }
        (0..n)
            .map(|v| {
                let s = ids
                    .get(v)
                    .and_then(|&id| acc.get(id as usize))
                    .copied()
                    .unwrap_or([0.0; 3]);
                let len = (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
                if len > 0.0 && len.is_finite() {
                    [
                        (s[0] / len) as f32,
                        (s[1] / len) as f32,
                        (s[2] / len) as f32,
                    ]
                } else {
                    [0.0, 0.0, 1.0]
                }
            })
            .collect()
    }
}

/// The welded position id of every vertex: vertices with bit-equal
/// positions (`−0` = `+0`) share one, numbered in order of first
/// appearance.
///
/// The hash table holds vertex numbers only (4 bytes an entry, the key
/// read back from the positions on a candidate match): a fifth of the
/// memory of a map from keys, which for a million vertices is the
/// difference between fitting in cache and not. Large meshes are welded on
/// every thread: the positions are dealt to one table per thread by a
/// second hash of the key, each table finds the first vertex of each of its
/// positions, and the numbering follows; the ids are the same for any
/// thread count.
pub(crate) fn weld_ids(positions: &[[f32; 3]]) -> Vec<u32> {
    use std::hash::BuildHasher;
    let key = |v: u32| {
        let [x, y, z] = position_key(positions[v as usize]);
        x as u128 | (y as u128) << 32 | (z as u128) << 64
    };
    let shards = if positions.len() < WELD_IN_PARALLEL { 1 } else { rayon::current_num_threads().clamp(1, 64) };
    // Which table a position goes to: a hash with other seeds than the tables'.
    let deal = WeldState::new();
    let shard_of = |k: u128| if shards == 1 { 0 } else { (deal.hash_one(k) % shards as u64) as usize };
    // Per table: (vertex, the first vertex with its position) for every
    // vertex that is not the first of its position.
    let repeats: Vec<Vec<(u32, u32)>> = (0..shards)
        .into_par_iter()
        .map(|s| {
            let hasher = WeldState::new();
            let mut table: hashbrown::HashTable<u32> = hashbrown::HashTable::with_capacity(positions.len() / shards + 1024);
            let mut rep = Vec::new();
            for v in 0..positions.len() as u32 {
                let k = key(v);
                if shard_of(k) != s {
                    continue;
                }
                let first = *table.entry(hasher.hash_one(k), |&u| key(u) == k, |&u| hasher.hash_one(key(u))).or_insert(v).get();
                if first != v {
                    rep.push((v, first));
                }
            }
            rep
        })
        .collect();
    let mut first_of: Vec<u32> = (0..positions.len() as u32).collect();
    for (v, f) in repeats.into_iter().flatten() {
        first_of[v as usize] = f;
    }
    // Ids in order of first appearance (a vertex's first is never after it).
    let mut next = 0u32;
    for v in 0..first_of.len() {
        let f = first_of[v] as usize;
        first_of[v] = if f == v {
            next += 1;
            next - 1
        } else {
            first_of[f]
        };
    }
    first_of
}

/// Vertices from which [`weld_ids`] runs on every thread.
const WELD_IN_PARALLEL: usize = 1 << 16;

/// The hasher of the position weld: one folded 64×64→128-bit multiply of
/// the 96-bit key with two seeds (the construction of foldhash and
/// aHash's fallback), several times faster than std's SipHash on the
/// million-key maps large meshes make. The seeds are random per process
/// (drawn from std's `RandomState`), so a hostile file cannot choose
/// positions that all collide.
#[derive(Clone, Copy)]
pub(crate) struct WeldState([u64; 2]);

impl WeldState {
    pub(crate) fn new() -> WeldState {
        use std::hash::BuildHasher;
        let r = std::collections::hash_map::RandomState::new();
        WeldState([r.hash_one(0x5eed_u64) | 1, r.hash_one(0xf01d_u64)])
    }
}

pub(crate) struct WeldHasher {
    seeds: [u64; 2],
    h: u64,
}

#[inline]
fn fold(a: u64, b: u64) -> u64 {
    let p = a as u128 * b as u128;
    p as u64 ^ (p >> 64) as u64
}

impl std::hash::BuildHasher for WeldState {
    type Hasher = WeldHasher;
    fn build_hasher(&self) -> WeldHasher {
        WeldHasher { seeds: self.0, h: 0 }
    }
}

impl std::hash::Hasher for WeldHasher {
    fn finish(&self) -> u64 {
        self.h
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.h = fold(self.h ^ b as u64 ^ self.seeds[0], self.seeds[1] | 1);
        }
    }
    #[inline]
    fn write_u128(&mut self, x: u128) {
        self.h = fold(x as u64 ^ self.seeds[0], (x >> 64) as u64 ^ self.seeds[1]);
    }
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
