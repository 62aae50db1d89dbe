//! PLY reader (hand-written; ASCII, binary little and big endian).

use std::collections::HashMap;
use std::io::Read;

use crate::error::{shown, shown_max, Location, MeshError};
use crate::mesh::{weld_ids, Mesh, Primitive, ReadOptions};
use crate::stream::{Source, TokenError};

/// The longest ASCII value accepted (a number is a few dozen bytes).
const MAX_TOKEN: usize = 1 << 16;

/// The longest header accepted (real ones are a few hundred bytes).
const MAX_HEADER: usize = 1 << 24;

fn uv_key(t: [f32; 2]) -> [u32; 2] {
    t.map(|c| if c == 0.0 { 0 } else { c.to_bits() })
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Scalar> {
        Some(match s {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }
}

#[derive(Debug, Clone)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug, Clone)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug, Clone)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    Le,
    Be,
}

/// Source of element values: ASCII tokens or binary bytes, read from the
/// input as they are needed.
struct Body<R> {
    src: Source<R>,
    format: Format,
}

impl<R: Read> Body<R> {
    /// Reads one value of type `ty` as f64 (exact for every PLY type).
    fn read(&mut self, ty: Scalar) -> Result<f64, String> {
        match self.format {
            Format::Ascii => {
                let tok = match self.src.token(MAX_TOKEN) {
                    Ok(Some(t)) => t,
                    Ok(None) => return Err("unexpected end of data".into()),
                    Err(TokenError::TooLong) => return Err(format!("a value longer than {MAX_TOKEN} bytes")),
                    Err(TokenError::Io(e)) => return Err(format!("cannot read: {e}")),
                };
                let s = std::str::from_utf8(tok).map_err(|_| format!("non-ASCII token '{}'", shown(tok)))?;
                let x: f64 = match ty {
                    Scalar::F32 | Scalar::F64 => {
                        s.parse().map_err(|_| format!("'{}' is not a number", shown(tok)))?
                    }
                    _ => s
                        .parse::<i64>()
                        .map_err(|_| format!("'{}' is not an integer", shown(tok)))?
                        as f64,
                };
                Ok(x)
            }
            Format::Le | Format::Be => {
                let n = ty.size();
                let bytes = self.src.fill(n).map_err(|e| format!("cannot read: {e}"))?;
                if bytes.len() < n {
                    return Err("unexpected end of data".to_string());
                }
                let mut b = [0u8; 8];
                b[..n].copy_from_slice(&bytes[..n]);
                self.src.consume(n);
                if self.format == Format::Be {
                    b[..n].reverse();
                }
                Ok(match ty {
                    Scalar::I8 => b[0] as i8 as f64,
                    Scalar::U8 => b[0] as f64,
                    Scalar::I16 => i16::from_le_bytes([b[0], b[1]]) as f64,
                    Scalar::U16 => u16::from_le_bytes([b[0], b[1]]) as f64,
                    Scalar::I32 => i32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::U32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::F32 => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
                    Scalar::F64 => f64::from_le_bytes(b),
                })
            }
        }
    }
}

/// Pairs of vertex property names accepted as texture coordinates, in order of preference.
const UV_NAMES: [(&str, &str); 4] = [
    ("s", "t"),
    ("u", "v"),
    ("texture_u", "texture_v"),
    ("texture_s", "texture_t"),
];

/// Reads a PLY file (ASCII, `binary_little_endian` or `binary_big_endian`) from its bytes.
///
/// * `bytes`: the whole file.
/// * `file`: the name used in errors and warnings.
/// * `opts`: [`ReadOptions::flip_v`] and `progress` (in bytes) apply; `world` is ignored.
///
/// The `vertex` element must have `x`, `y`, `z` and a texture coordinate pair
/// named `s,t`, `u,v`, `texture_u,texture_v` or `texture_s,texture_t`; `nx`,
/// `ny`, `nz` are kept as normals. Alternatively (as MeshLab writes them), a
/// `face` list property `texcoord` with two floats per corner gives per-corner
/// UVs; vertices then are the distinct (vertex, uv) pairs in first-use order.
/// The `face` element's `vertex_indices` (or `vertex_index`) list is
/// fan-triangulated. Other elements and properties are skipped.
/// [`Mesh::position_ids`] weld positions by bit equality.
pub fn read_ply(bytes: &[u8], file: &str, opts: &ReadOptions) -> Result<Mesh, MeshError> {
    read_ply_from(bytes, Some(bytes.len() as u64), file, opts)
}

/// [`read_ply`] from any reader, parsed as it is read (a block at a time,
/// never the whole file in memory).
///
/// * `total`: the input's length in bytes when known. Each element's row
///   count is then checked against the bytes left before anything is
///   allocated for it; without it nothing is reserved ahead of the rows
///   read, and a count larger than the data ends in an "unexpected end of
///   data" error at the first missing row. The progress callback reports
///   the bytes read so far as the total when it is `None`.
pub fn read_ply_from<R: Read>(reader: R, total: Option<u64>, file: &str, opts: &ReadOptions) -> Result<Mesh, MeshError> {
    let mut src = Source::new(reader, total);
    let header = read_header(&mut src, file)?;
    let (elements, format, _) = parse_header(&header, file)?;
    drop(header);
    let mut body = Body { src, format };

    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut uvs: Option<Vec<[f32; 2]>> = None;
    let mut normals: Option<Vec<[f32; 3]>> = None;
    // Faces flattened: corner vertex indices (and per-corner UVs), and where
    // each face ends.
    // With texture coordinates per vertex, the faces' triangles are
    // written straight into `indices` and only counted.
    let mut corners: Vec<u32> = Vec::new();
    let mut corner_uvs: Vec<[f32; 2]> = Vec::new();
    let mut face_ends: Vec<usize> = Vec::new();
    let mut indices: Vec<[u32; 3]> = Vec::new();
    let mut faces = 0usize;
    let mut have_vertex = false;
    let mut have_face_uv = false;
    let mut warnings = Vec::new();
    let mut next_report = 0u64;

    for el in &elements {
        let row_err = |row: u64, message: String| {
            MeshError::malformed(
                file,
                Location::Row {
                    element: el.name.clone(),
                    row,
                },
                message,
            )
        };
        let find = |n: &str| el.props.iter().position(|p| p.name == n);
        let is_vertex = el.name == "vertex" && !have_vertex;
        let is_face = el.name == "face" && faces == 0 && !have_face_uv;
        // Never trust counts for allocation: the rows must fit in the bytes
        // left, at their smallest (binary: every scalar and list count, a
        // face's vertex list with 3 items; ASCII: one byte per value).
        let min_row: u64 = el
            .props
            .iter()
            .map(|p| match (format, &p.kind) {
                (Format::Ascii, Kind::List { .. }) if is_face && is_vertex_list(&p.name) => 4,
                (Format::Ascii, _) => 1,
                (_, Kind::Scalar(t)) => t.size() as u64,
                (_, Kind::List { count, item }) if is_face && is_vertex_list(&p.name) => (count.size() + 3 * item.size()) as u64,
                (_, Kind::List { count, .. }) => count.size() as u64,
            })
            .sum();
        let cap = match total {
            Some(total) => {
                let left = total.saturating_sub(body.src.offset());
                if !matches!(el.count.checked_mul(min_row), Some(need) if need <= left) {
                    return Err(MeshError::malformed(
                        file,
                        Location::File,
                        format!(
                            "element '{}' declares {} rows of at least {min_row} bytes each, but only {left} bytes follow",
                            el.name, el.count
                        ),
                    ));
                }
                el.count as usize
            }
            // Unchecked counts reserve nothing ahead of the data.
            None => 0,
        };
        let cap = if el.props.is_empty() { 0 } else { cap };
        let (mut ix, mut iy, mut iz, mut iu, mut iv, mut inx, mut iny, mut inz) =
            (None, None, None, None, None, None, None, None);
        let (mut ifv, mut ift) = (None, None);
        if is_vertex {
            have_vertex = true;
            ix = find("x");
            iy = find("y");
            iz = find("z");
            if ix.is_none() || iy.is_none() || iz.is_none() {
                return Err(MeshError::malformed(
                    file,
                    Location::File,
                    "vertex element lacks x, y or z",
                ));
            }
            for (a, b) in UV_NAMES {
                if let (Some(i), Some(j)) = (find(a), find(b)) {
                    iu = Some(i);
                    iv = Some(j);
                    break;
                }
            }
            inx = find("nx");
            iny = find("ny");
            inz = find("nz");
            for i in [ix, iy, iz, iu, iv, inx, iny, inz].into_iter().flatten() {
                if matches!(el.props[i].kind, Kind::List { .. }) {
                    return Err(MeshError::malformed(
                        file,
                        Location::File,
                        format!("vertex property '{}' is a list", el.props[i].name),
                    ));
                }
            }
            if inx.is_none() || iny.is_none() || inz.is_none() {
                (inx, iny, inz) = (None, None, None);
            }
            positions.reserve(cap);
            if iu.is_some() {
                uvs = Some(Vec::with_capacity(cap));
            }
            if inx.is_some() {
                normals = Some(Vec::with_capacity(cap));
            }
        } else if is_face {
            ifv = find("vertex_indices").or_else(|| find("vertex_index"));
            if let Some(i) = ifv {
                match el.props[i].kind {
                    Kind::List { item: Scalar::F32 | Scalar::F64, .. } => {
                        // ASCII rejects "1.5" as an index; binary must too.
                        return Err(MeshError::malformed(
                            file,
                            Location::File,
                            "face vertex_indices has floating-point items; vertex indices must be an integer type",
                        ));
                    }
                    Kind::List { .. } => {}
                    Kind::Scalar(_) => {
                        return Err(MeshError::malformed(
                            file,
                            Location::File,
                            "face vertex_indices is not a list",
                        ))
                    }
                }
            } else {
                return Err(MeshError::malformed(
                    file,
                    Location::File,
                    "face element lacks vertex_indices",
                ));
            }
            ift = find("texcoord").filter(|&i| matches!(el.props[i].kind, Kind::List { .. }));
            have_face_uv = ift.is_some();
            if uvs.is_some() {
                indices.reserve(cap);
            } else {
                face_ends.reserve(cap);
                corners.reserve(cap.saturating_mul(3));
            }
        }
        let mut vals = [0f64; 8];
        let mut list: Vec<f64> = Vec::new();
        let mut tlist: Vec<f64> = Vec::new();
        // An element without properties has no bytes in the body.
        let rows = if el.props.is_empty() { 0 } else { el.count };
        for row in 0..rows {
            let at = body.src.offset();
            if at >= next_report {
                opts.report(at, total.unwrap_or(at).max(at));
                next_report = at + (1 << 20);
            }
            for (pi, prop) in el.props.iter().enumerate() {
                match prop.kind {
                    Kind::Scalar(ty) => {
                        let x = body
                            .read(ty)
                            .map_err(|m| row_err(row, format!("property '{}': {m}", prop.name)))?;
                        if is_vertex {
                            for (slot, idx) in
                                [ix, iy, iz, iu, iv, inx, iny, inz].iter().enumerate()
                            {
                                if *idx == Some(pi) {
                                    vals[slot] = x;
                                }
                            }
                        }
                    }
                    Kind::List { count, item } => {
                        let n = body
                            .read(count)
                            .map_err(|m| row_err(row, format!("list '{}': {m}", prop.name)))?;
                        if !(n >= 0.0 && n.fract() == 0.0) {
                            return Err(row_err(
                                row,
                                format!("list '{}' has invalid length {n}", prop.name),
                            ));
                        }
                        let n = n as usize;
                        let target = if Some(pi) == ifv {
                            Some(&mut list)
                        } else if Some(pi) == ift {
                            Some(&mut tlist)
                        } else {
                            None
                        };
                        match target {
                            Some(l) => {
                                l.clear();
                                for _ in 0..n {
                                    l.push(body.read(item).map_err(|m| {
                                        row_err(row, format!("list '{}': {m}", prop.name))
                                    })?);
                                }
                            }
                            None => {
                                for _ in 0..n {
                                    body.read(item).map_err(|m| {
                                        row_err(row, format!("list '{}': {m}", prop.name))
                                    })?;
                                }
                            }
                        }
                    }
                }
            }
            let loc = || Location::Row {
                element: el.name.clone(),
                row,
            };
            let nonfinite = |what| MeshError::NonFinite {
                file: file.to_string(),
                location: loc(),
                what,
            };
            if is_vertex {
                let p = [vals[0] as f32, vals[1] as f32, vals[2] as f32];
                if !p.iter().all(|c| c.is_finite()) {
                    return Err(nonfinite("position"));
                }
                positions.push(p);
                if let Some(u) = uvs.as_mut() {
                    let mut t = [vals[3] as f32, vals[4] as f32];
                    if !t.iter().all(|c| c.is_finite()) {
                        return Err(nonfinite("texture coordinate"));
                    }
                    if opts.flip_v {
                        t[1] = 1.0 - t[1];
                    }
                    u.push(t);
                }
                if let Some(nm) = normals.as_mut() {
                    let n = [vals[5] as f32, vals[6] as f32, vals[7] as f32];
                    if !n.iter().all(|c| c.is_finite()) {
                        return Err(nonfinite("normal"));
                    }
                    nm.push(n);
                }
            } else if is_face {
                if list.len() < 3 {
                    return Err(row_err(
                        row,
                        format!("face with {} vertices; at least 3 needed", list.len()),
                    ));
                }
                let direct = uvs.is_some();
                for &i in &list {
                    if !(i >= 0.0 && i < positions.len() as f64 && have_vertex) {
                        return Err(MeshError::IndexOutOfRange {
                            file: file.to_string(),
                            location: loc(),
                            what: "vertex",
                            index: if i.is_finite() { i as i64 } else { -1 },
                            count: positions.len(),
                        });
                    }
                    if !direct {
                        corners.push(i as u32);
                    }
                }
                if direct {
                    let f = |k: usize| list[k] as u32;
                    indices.extend((1..list.len() - 1).map(|k| [f(0), f(k), f(k + 1)]));
                }
                if have_face_uv {
                    if tlist.len() != 2 * list.len() {
                        return Err(row_err(
                            row,
                            format!(
                                "texcoord list has {} values for {} corners",
                                tlist.len(),
                                list.len()
                            ),
                        ));
                    }
                    for c in tlist.chunks_exact(2) {
                        let mut t = [c[0] as f32, c[1] as f32];
                        if !t.iter().all(|c| c.is_finite()) {
                            return Err(nonfinite("texture coordinate"));
                        }
                        if opts.flip_v {
                            t[1] = 1.0 - t[1];
                        }
                        if !direct {
                            corner_uvs.push(t);
                        }
                    }
                }
                if !direct {
                    face_ends.push(corners.len());
                }
                faces += 1;
            }
        }
        if !is_vertex && !is_face && (el.name == "vertex" || el.name == "face") {
            warnings.push(format!("{file}: second '{}' element skipped", el.name));
        }
    }
    if !have_vertex {
        return Err(MeshError::malformed(
            file,
            Location::File,
            "no vertex element",
        ));
    }

    let mut mesh = Mesh {
        warnings,
        ..Mesh::default()
    };
    let face_ranges = || {
        face_ends.iter().scan(0usize, |start, &end| {
            let r = *start..end;
            *start = end;
            Some(r)
        })
    };
    if faces == 0 {
        return Err(MeshError::NoFaces {
            file: file.to_string(),
        });
    }
    if let Some(uv) = uvs {
        mesh.positions = positions;
        mesh.uvs = uv;
        mesh.normals = normals;
        mesh.indices = indices;
    } else if have_face_uv {
        let mut map: HashMap<(u32, [u32; 2]), u32> = HashMap::new();
        let mut nm_out = normals.as_ref().map(|_| Vec::new());
        for r in face_ranges() {
            let (f, fu) = (&corners[r.clone()], &corner_uvs[r]);
            let corners: Vec<u32> = f
                .iter()
                .zip(fu)
                .map(|(&vi, &t)| {
                    let next = mesh.positions.len() as u32;
                    *map.entry((vi, uv_key(t))).or_insert_with(|| {
                        mesh.positions.push(positions[vi as usize]);
                        mesh.uvs.push(t);
                        if let (Some(o), Some(n)) = (nm_out.as_mut(), normals.as_ref()) {
                            o.push(n[vi as usize]);
                        }
                        next
                    })
                })
                .collect();
            for i in 1..corners.len() - 1 {
                mesh.indices.push([corners[0], corners[i], corners[i + 1]]);
            }
        }
        mesh.normals = nm_out;
    } else {
        return Err(MeshError::MissingUvs {
            file: file.to_string(),
            location: Location::File,
            detail:
                "vertex element has none of s,t / u,v / texture_u,texture_v / texture_s,texture_t \
                     and face has no texcoord list"
                    .into(),
        });
    }
    mesh.position_ids = weld_ids(&mesh.positions);
    mesh.primitives.push(Primitive {
        mesh: 0,
        primitive: 0,
        node: None,
        triangles: 0..mesh.indices.len() as u32,
    });
    let end = body.src.offset();
    opts.report(end, total.unwrap_or(end).max(end));
    Ok(mesh)
}

/// The header's lines, each with the `\n` that ended it, through
/// `end_header` (or the end of the input, or a first line that is not
/// `ply`: [`parse_header`] then says what is wrong).
fn read_header<R: Read>(src: &mut Source<R>, file: &str) -> Result<Vec<u8>, MeshError> {
    let mut header = Vec::new();
    let mut first = true;
    let too_long = || MeshError::malformed(file, Location::File, format!("header longer than {MAX_HEADER} bytes (no end_header line)"));
    loop {
        let next = src.line(MAX_HEADER.saturating_sub(header.len())).map_err(|e| match e {
            TokenError::Io(source) => MeshError::Io { file: file.to_string(), action: "cannot read", source },
            TokenError::TooLong => too_long(),
        })?;
        let Some((line, ended)) = next else { break };
        let line = src.get(line);
        if header.len() + line.len() >= MAX_HEADER {
            return Err(too_long());
        }
        header.extend_from_slice(line);
        if ended {
            header.push(b'\n');
        }
        let first_token = line.split(|b| b.is_ascii_whitespace()).find(|t| !t.is_empty());
        if first_token == Some(b"end_header") || (first && first_token != Some(b"ply")) {
            break;
        }
        first = false;
    }
    Ok(header)
}

fn is_vertex_list(name: &str) -> bool {
    name == "vertex_indices" || name == "vertex_index"
}

/// Parses the header; returns the elements, the format and the byte offset of the body.
fn parse_header(bytes: &[u8], file: &str) -> Result<(Vec<Element>, Format, usize), MeshError> {
    let mut pos = 0usize;
    let mut lineno = 0usize;
    let mut elements: Vec<Element> = Vec::new();
    let mut format = None;
    loop {
        let rest = &bytes[pos..];
        let end = rest.iter().position(|&b| b == b'\n').ok_or_else(|| {
            MeshError::malformed(
                file,
                Location::Line(lineno + 1),
                "header has no end_header line",
            )
        })?;
        lineno += 1;
        let line = &rest[..end];
        pos += end + 1;
        // Header text in a message is escaped and cut (never raw bytes).
        let err = |m: String| MeshError::malformed(file, Location::Line(lineno), shown_max(m.as_bytes(), 160));
        let line = std::str::from_utf8(line).map_err(|_| err("header line is not text".into()))?;
        let line = line.trim_end_matches('\r');
        let toks: Vec<&str> = line.split_ascii_whitespace().collect();
        if lineno == 1 {
            if toks != ["ply"] {
                return Err(err("file does not start with 'ply'".into()));
            }
            continue;
        }
        match toks.first().copied() {
            None | Some("comment") | Some("obj_info") => {}
            Some("format") => {
                if toks.len() != 3 {
                    return Err(err(format!("bad format line '{line}'")));
                }
                format = Some(match toks[1] {
                    "ascii" => Format::Ascii,
                    "binary_little_endian" => Format::Le,
                    "binary_big_endian" => Format::Be,
                    other => return Err(err(format!("unknown format '{other}'"))),
                });
                if toks[2] != "1.0" {
                    return Err(err(format!("unsupported PLY version '{}'", toks[2])));
                }
            }
            Some("element") => {
                if toks.len() != 3 {
                    return Err(err(format!("bad element line '{line}'")));
                }
                let count: u64 = toks[2]
                    .parse()
                    .map_err(|_| err(format!("bad element count '{}'", toks[2])))?;
                elements.push(Element {
                    name: shown(toks[1].as_bytes()),
                    count,
                    props: Vec::new(),
                });
            }
            Some("property") => {
                let el = elements
                    .last_mut()
                    .ok_or_else(|| err("property before any element".into()))?;
                let (kind, name) = if toks.get(1) == Some(&"list") {
                    if toks.len() != 5 {
                        return Err(err(format!("bad list property line '{line}'")));
                    }
                    let count = Scalar::parse(toks[2])
                        .ok_or_else(|| err(format!("unknown type '{}'", toks[2])))?;
                    let item = Scalar::parse(toks[3])
                        .ok_or_else(|| err(format!("unknown type '{}'", toks[3])))?;
                    if matches!(count, Scalar::F32 | Scalar::F64) {
                        return Err(err("list count type must be an integer type".into()));
                    }
                    (Kind::List { count, item }, toks[4])
                } else {
                    if toks.len() != 3 {
                        return Err(err(format!("bad property line '{line}'")));
                    }
                    let ty = Scalar::parse(toks[1])
                        .ok_or_else(|| err(format!("unknown type '{}'", toks[1])))?;
                    (Kind::Scalar(ty), toks[2])
                };
                el.props.push(Property {
                    name: shown(name.as_bytes()),
                    kind,
                });
            }
            Some("end_header") => break,
            Some(other) => return Err(err(format!("unknown header keyword '{other}'"))),
        }
    }
    let format = format
        .ok_or_else(|| MeshError::malformed(file, Location::File, "header has no format line"))?;
    Ok((elements, format, pos))
}
