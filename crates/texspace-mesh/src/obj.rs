//! Wavefront OBJ reader (hand-written: keeps `v`/`vt`/`vn` indices separate,
//! resolves negative indices, reports line numbers).

use std::collections::HashMap;
use std::io::Read;

use crate::error::{Location, MeshError};
use crate::mesh::{Mesh, Primitive, ReadOptions, WeldState};
use crate::stream::{Source, TokenError};

const NO_NORMAL: u32 = u32::MAX;

/// Reads a Wavefront OBJ file from its bytes.
///
/// * `bytes`: the whole file (UTF-8 or ASCII; other bytes are tolerated in
///   lines that are ignored).
/// * `file`: the name used in errors and warnings.
/// * `opts`: [`ReadOptions::flip_v`] and `progress` (in bytes) apply; `world` is ignored.
///
/// Understands `v x y z [w]` (extra components such as vertex colours are
/// ignored), `vt u [v [w]]`, `vn x y z` and `f` with `v/vt`, `v/vt/vn`
/// (and `v`, `v//vn`, which are an error since texspace needs UVs) corners,
/// 1-based or negative (relative) indices. Polygons are fan-triangulated from
/// their first corner. Every other statement (`o`, `g`, `s`, `usemtl`,
/// `mtllib`, `l`, `p`, unknown ones) is ignored, as is everything after `#`.
///
/// Vertices are the distinct `(v, vt[, vn])` tuples in first-use order and
/// [`Mesh::position_ids`] is the 0-based `v` index. Normals are kept only if
/// every face corner names one (otherwise dropped with a warning).
pub fn read_obj(bytes: &[u8], file: &str, opts: &ReadOptions) -> Result<Mesh, MeshError> {
    read_obj_from(bytes, Some(bytes.len() as u64), file, opts)
}

/// [`read_obj`] from any reader, parsed as it is read (a block at a time,
/// never the whole file in memory).
///
/// * `total`: the input's length in bytes when known (for the progress
///   callback; `None` reports the bytes read so far as the total).
///
/// A line longer than 64 MiB is an error (no OBJ statement needs one; the
/// limit bounds what a file without newlines can make the reader hold).
pub fn read_obj_from<R: Read>(reader: R, total: Option<u64>, file: &str, opts: &ReadOptions) -> Result<Mesh, MeshError> {
    read_obj_limited(reader, total, file, opts, MAX_LINE)
}

/// The longest line [`read_obj_from`] accepts.
const MAX_LINE: usize = 1 << 26;

fn read_obj_limited<R: Read>(reader: R, total: Option<u64>, file: &str, opts: &ReadOptions, max_line: usize) -> Result<Mesh, MeshError> {
    let mut src = Source::new(reader, total);
    let mut v: Vec<[f32; 3]> = Vec::new();
    let mut vt: Vec<[f32; 2]> = Vec::new();
    let mut vn: Vec<[f32; 3]> = Vec::new();
    let mut tuples = Tuples::default();
    let mut mesh = Mesh::default();
    let mut normals: Vec<[f32; 3]> = Vec::new();
    let mut corners_without_normal = 0usize;
    let mut corners_with_normal = 0usize;
    let mut poly: Vec<u32> = Vec::new();
    let mut next_report = 0u64;
    const REPORT_EVERY: u64 = 1 << 20;
    let io = |source| MeshError::Io { file: file.to_string(), action: "cannot read", source };
    let mut lineno = 0usize;

    let line_error = |e, lineno: usize| match e {
        TokenError::Io(e) => io(e),
        TokenError::TooLong => MeshError::malformed(file, Location::Line(lineno + 1), format!("line longer than {max_line} bytes")),
    };
    while let Some((line, _)) = src.line(max_line).map_err(|e| line_error(e, lineno))? {
        lineno += 1;
        let offset = src.offset();
        let raw = src.get(line);
        if offset >= next_report {
            opts.report(offset, total.unwrap_or(offset).max(offset));
            next_report = offset + REPORT_EVERY;
        }
        let raw = match memchr::memchr(b'#', raw) {
            Some(p) => &raw[..p],
            None => raw,
        };
        let mut tokens = raw
            .split(|b| b.is_ascii_whitespace())
            .filter(|t| !t.is_empty());
        let Some(keyword) = tokens.next() else {
            continue;
        };
        let err = |message: String| MeshError::malformed(file, Location::Line(lineno), message);
        match keyword {
            b"v" => {
                let p = parse_floats::<3>(&mut tokens, 3, file, lineno, "position")?;
                v.push(p);
            }
            b"vt" => {
                let mut t = parse_floats::<2>(&mut tokens, 1, file, lineno, "texture coordinate")?;
                if opts.flip_v {
                    t[1] = 1.0 - t[1];
                }
                vt.push(t);
            }
            b"vn" => {
                let n = parse_floats::<3>(&mut tokens, 3, file, lineno, "normal")?;
                vn.push(n);
            }
            b"f" => {
                poly.clear();
                for tok in tokens {
                    let mut parts = tok.split(|&b| b == b'/');
                    let pv = parts.next().unwrap_or(b"");
                    let pt = parts.next();
                    let pn = parts.next();
                    if parts.next().is_some() {
                        return Err(err(format!(
                            "face corner '{}' has more than three parts",
                            lossy(tok)
                        )));
                    }
                    let iv = resolve(pv, v.len(), file, lineno, "position")?;
                    let it = match pt {
                        Some(t) if !t.is_empty() => {
                            resolve(t, vt.len(), file, lineno, "texture coordinate")?
                        }
                        _ => {
                            return Err(MeshError::MissingUvs {
                                file: file.to_string(),
                                location: Location::Line(lineno),
                                detail: format!("face corner '{}' has no vt index", lossy(tok)),
                            })
                        }
                    };
                    let inn = match pn {
                        Some(n) if !n.is_empty() => {
                            corners_with_normal += 1;
                            resolve(n, vn.len(), file, lineno, "normal")?
                        }
                        _ => {
                            corners_without_normal += 1;
                            NO_NORMAL
                        }
                    };
                    let next = mesh.positions.len() as u32;
                    let (idx, new) = tuples.get(iv, it, inn, next);
                    if new {
                        mesh.positions.push(v[iv as usize]);
                        mesh.uvs.push(vt[it as usize]);
                        mesh.position_ids.push(iv);
                        normals.push(if inn == NO_NORMAL {
                            [0.0; 3]
                        } else {
                            vn[inn as usize]
                        });
                    }
                    poly.push(idx);
                }
                if poly.len() < 3 {
                    return Err(err(format!(
                        "face with {} corner(s); at least 3 needed",
                        poly.len()
                    )));
                }
                for i in 1..poly.len() - 1 {
                    mesh.indices.push([poly[0], poly[i], poly[i + 1]]);
                }
            }
            _ => {}
        }
    }
    if corners_with_normal > 0 && corners_without_normal == 0 {
        mesh.normals = Some(normals);
    } else if corners_with_normal > 0 {
        mesh.warnings.push(format!(
            "{file}: {corners_without_normal} face corners have no normal index; normals dropped"
        ));
    }
    if mesh.indices.is_empty() {
        return Err(MeshError::NoFaces {
            file: file.to_string(),
        });
    }
    if mesh.indices.len() > u32::MAX as usize {
        return Err(MeshError::Unsupported {
            file: file.to_string(),
            reason: "more than 2^32 triangles".into(),
        });
    }
    mesh.primitives.push(Primitive {
        mesh: 0,
        primitive: 0,
        node: None,
        triangles: 0..mesh.indices.len() as u32,
    });
    let end = src.offset();
    opts.report(end, total.unwrap_or(end).max(end));
    Ok(mesh)
}

const NONE: u32 = u32::MAX;

/// Vertices kept in one `v` index's chain before the rest go to a map.
const CHAIN: usize = 8;

/// The distinct `(v, vt, vn)` tuples, numbered in first-use order: for each
/// `v` index a short chain of the vertices made from it, and beyond
/// [`CHAIN`] of them a seeded hash map. Lookups follow the file's locality
/// (faces name nearby `v` indices) instead of a hash's scattered probes,
/// and a file that gives one position thousands of texture coordinates
/// stays linear.
#[derive(Default)]
struct Tuples {
    /// Per `v` index: the last vertex made from it (or [`NONE`]).
    head: Vec<u32>,
    /// Per vertex: the one made before it from the same `v` (or [`NONE`]).
    next: Vec<u32>,
    /// Per vertex: its `(vt, vn)`.
    rest: Vec<(u32, u32)>,
    overflow: Option<HashMap<u128, u32, WeldState>>,
}

impl Tuples {
    /// The vertex of `(iv, it, inn)` and whether it is new (then numbered `new`).
    fn get(&mut self, iv: u32, it: u32, inn: u32, new: u32) -> (u32, bool) {
        let v = iv as usize;
        if self.head.len() <= v {
            self.head.resize(v + 1, NONE);
        }
        let (mut at, mut len) = (self.head[v], 0);
        while at != NONE {
            if self.rest[at as usize] == (it, inn) {
                return (at, false);
            }
            at = self.next[at as usize];
            len += 1;
        }
        if len < CHAIN {
            self.next.push(self.head[v]);
            self.head[v] = new;
        } else {
            let map = self.overflow.get_or_insert_with(|| HashMap::with_hasher(WeldState::new()));
            let key = iv as u128 | (it as u128) << 32 | (inn as u128) << 64;
            match map.entry(key) {
                std::collections::hash_map::Entry::Occupied(e) => return (*e.get(), false),
                std::collections::hash_map::Entry::Vacant(e) => {
                    e.insert(new);
                }
            }
            self.next.push(NONE);
        }
        self.rest.push((it, inn));
        (new, true)
    }
}

fn lossy(b: &[u8]) -> String {
    crate::error::shown(b)
}

/// Parses up to `N` floats (at least `min`), ignoring any further tokens.
fn parse_floats<'t, const N: usize>(
    tokens: &mut impl Iterator<Item = &'t [u8]>,
    min: usize,
    file: &str,
    lineno: usize,
    what: &'static str,
) -> Result<[f32; N], MeshError> {
    let mut out = [0f32; N];
    for (k, slot) in out.iter_mut().enumerate() {
        match tokens.next() {
            Some(t) => {
                let x: f32 = std::str::from_utf8(t)
                    .ok()
                    .and_then(|s| s.parse().ok())
                    .ok_or_else(|| {
                        MeshError::malformed(
                            file,
                            Location::Line(lineno),
                            format!("{what}: '{}' is not a number", lossy(t)),
                        )
                    })?;
                if !x.is_finite() {
                    return Err(MeshError::NonFinite {
                        file: file.to_string(),
                        location: Location::Line(lineno),
                        what,
                    });
                }
                *slot = x;
            }
            None if k >= min => break,
            None => {
                return Err(MeshError::malformed(
                    file,
                    Location::Line(lineno),
                    format!("{what}: expected at least {min} numbers, found {k}"),
                ))
            }
        }
    }
    Ok(out)
}

/// Resolves a 1-based or negative OBJ index against `count` items defined so far.
fn resolve(
    tok: &[u8],
    count: usize,
    file: &str,
    lineno: usize,
    what: &'static str,
) -> Result<u32, MeshError> {
    let i: i64 = parse_i64(tok).ok_or_else(|| {
        MeshError::malformed(
            file,
            Location::Line(lineno),
            format!("{what} index '{}' is not an integer", lossy(tok)),
        )
    })?;
    let out_of_range = || MeshError::IndexOutOfRange {
        file: file.to_string(),
        location: Location::Line(lineno),
        what,
        index: i,
        count,
    };
    let zero_based = if i > 0 {
        i - 1
    } else if i < 0 {
        (count as i64).checked_add(i).ok_or_else(out_of_range)?
    } else {
        return Err(out_of_range());
    };
    if zero_based < 0 || zero_based >= count as i64 || zero_based > u32::MAX as i64 - 1 {
        return Err(out_of_range());
    }
    Ok(zero_based as u32)
}

/// What `str::parse::<i64>` accepts (an optional `+` or `-`, then one or
/// more ASCII digits, within `i64`), without the UTF-8 check and the `&str`.
fn parse_i64(tok: &[u8]) -> Option<i64> {
    let (neg, digits) = match tok.first() {
        Some(b'-') => (true, &tok[1..]),
        Some(b'+') => (false, &tok[1..]),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return None;
    }
    // Accumulated negative, so that i64::MIN fits.
    let mut x: i64 = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        x = x.checked_mul(10)?.checked_sub((d - b'0') as i64)?;
    }
    if neg {
        Some(x)
    } else {
        x.checked_neg()
    }
}

#[cfg(test)]
mod tests {
    /// A line past the limit is refused, naming its line, before the rest
    /// of it is read; lines within it read as usual.
    #[test]
    fn lines_longer_than_the_limit_are_refused() {
        let opts = crate::ReadOptions::default();
        let mut f = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/1 3/1\n".to_vec();
        assert!(super::read_obj_limited(&f[..], None, "ok.obj", &opts, 64).is_ok());
        f.extend(b"# ");
        f.extend(std::iter::repeat_n(b'x', 10_000));
        let e = super::read_obj_limited(&f[..], None, "long.obj", &opts, 4096).unwrap_err().to_string();
        assert!(e.contains("long.obj") && e.contains("line 6") && e.contains("longer than 4096"), "{e}");
    }

    /// The hand-written integer parse accepts and refuses what std's does.
    #[test]
    fn parse_i64_agrees_with_std() {
        let cases = [
            "0", "7", "-7", "+7", "-0", "+", "-", "", "12a", "a12", " 1", "1 ", "--1", "+-1", "1.0", "１",
            "9223372036854775807", "9223372036854775808", "-9223372036854775808", "-9223372036854775809",
            "00000000000000000000000000000042", "+0009", "99999999999999999999",
        ];
        for c in cases {
            assert_eq!(super::parse_i64(c.as_bytes()), c.parse::<i64>().ok(), "{c:?}");
        }
    }
}
