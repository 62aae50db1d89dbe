//! Writing a [`GltfDoc`] back: `.glb` (the BIN chunk extended) or `.gltf`
//! (a `.bin` beside it, or a data URI), external files copied beside it.
//! Each file is a list of pieces — the input's buffers and the added views
//! are borrowed, not copied into one array — so a caller streams it to its
//! temporary file ([`OutputFile::write_to`]).

use std::borrow::Cow;
use std::io::Write;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use serde_json::{json, Value};

use crate::error::MeshError;
use crate::gltf_doc::{BufferSource, GltfDoc};
use crate::gltf_write::write_temp;

impl GltfDoc {
    /// Writes the document at `path`: `.glb` (binary) or else `.gltf` (JSON),
    /// atomically, with external buffers and images copied beside it when
    /// `path` is in another folder. See the README's "glTF output" for where
    /// the added data goes. Refuses to overwrite a different existing file
    /// of the same name as an external file being copied.
    pub fn write(&self, path: &Path) -> Result<(), MeshError> {
        let files = self.output_files(path)?;
        // All or nothing: every temporary first, then the renames (main file last).
        let mut temps = Vec::new();
        for f in &files {
            let dest = &f.path;
            match write_temp(dest, &f.to_vec()) {
                Ok(t) => temps.push((t, dest.clone())),
                Err(e) => {
                    temps.iter().for_each(|(t, _)| drop(std::fs::remove_file(t)));
                    return Err(e);
                }
            }
        }
        for (k, (t, dest)) in temps.iter().enumerate() {
            if let Err(source) = std::fs::rename(t, dest) {
                temps[k..].iter().for_each(|(t, _)| drop(std::fs::remove_file(t)));
                return Err(MeshError::Io { file: dest.display().to_string(), action: "cannot write", source });
            }
        }
        Ok(())
    }

    /// The files [`GltfDoc::write`] would write for `path`, each with its
    /// bytes, the document itself last: the external buffers and images to
    /// copy beside it (those already there with the same bytes left out)
    /// and the `.glb` or `.gltf`. For a caller that stages its own outputs
    /// ([`GltfDoc::output_files`] gives the same without copying them into
    /// one array each).
    pub fn files(&self, path: &Path) -> Result<Vec<(PathBuf, Vec<u8>)>, MeshError> {
        Ok(self.output_files(path)?.into_iter().map(|f| (f.path.clone(), f.to_vec())).collect())
    }

    /// [`GltfDoc::files`] as [`OutputFile`]s: each file's bytes as the
    /// pieces they are made of (the input's buffers and the added views
    /// borrowed, not copied), to be streamed to a writer.
    pub fn output_files(&self, path: &Path) -> Result<Vec<OutputFile<'_>>, MeshError> {
        let out = path.display().to_string();
        let glb = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("glb"));
        let out_dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
        let mut json = self.json.clone();
        let bin_index = self.sources.iter().position(|s| *s == BufferSource::Bin);
        let has_added = self.added_len > 0;
        let mut files: Vec<OutputFile> = Vec::new();
        let rebase = |json: &mut Value, buffer: usize, base: usize| {
            for &v in &self.added_views {
                let view = &mut json["bufferViews"][v];
                let off = view["byteOffset"].as_u64().unwrap_or(0) as usize;
                view["buffer"] = json!(buffer);
                view["byteOffset"] = json!(off + base);
            }
        };
        let added = || self.added.iter().map(|a| Cow::Borrowed(a.as_slice()));
        let total = |parts: &[Cow<[u8]>]| parts.iter().map(|p| p.len()).sum::<usize>();
        let extended = |json: &mut Value, b: usize| {
            let mut parts = self.kept_bytes(json, b);
            let data_len = total(&parts);
            if has_added {
                let pad = (4 - data_len % 4) % 4;
                parts.push(Cow::Owned(vec![0; pad]));
                parts.extend(added());
                (parts, data_len + pad)
            } else {
                (parts, 0)
            }
        };
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
        let external_names: Vec<String> = json["buffers"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|b| b["uri"].as_str().map(crate::uri::percent_decode))
            .chain(self.images.iter().map(|(u, _)| crate::uri::percent_decode(u)))
            .collect();
        let bin_name = ["", ".texspace", ".texspace2"]
            .iter()
            .map(|x| format!("{stem}{x}.bin"))
            .find(|n| !external_names.contains(n))
            .unwrap_or_else(|| format!("{stem}.texspace-{}.bin", std::process::id()));
        let mut bin_chunk = None;
        let mut embedded0 = false;
        match (glb, bin_index) {
            (true, Some(b)) => {
                let (data, base) = extended(&mut json, b);
                if has_added {
                    json["buffers"][b]["byteLength"] = json!(total(&data));
                    rebase(&mut json, b, base);
                }
                bin_chunk = Some(data);
            }
            (true, None) if !self.buffers.is_empty() => {
                // Buffer 0 (a data URI or a file) becomes the BIN chunk: a GLB is self-contained.
                let (data, base) = extended(&mut json, 0);
                if let Some(o) = json["buffers"][0].as_object_mut() {
                    o.remove("uri");
                }
                if has_added {
                    json["buffers"][0]["byteLength"] = json!(total(&data));
                    rebase(&mut json, 0, base);
                }
                bin_chunk = Some(data);
                embedded0 = true;
            }
            (true, None) => {
                if has_added {
                    for v in json["bufferViews"].as_array_mut().into_iter().flatten() {
                        let b = v["buffer"].as_u64().unwrap_or(0);
                        v["buffer"] = json!(b + 1);
                    }
                    let bufs = json.as_object_mut().expect("object").entry("buffers").or_insert(json!([]));
                    bufs.as_array_mut().expect("buffers array").insert(0, json!({ "byteLength": self.added_len }));
                    rebase(&mut json, 0, 0);
                    bin_chunk = Some(added().collect());
                }
            }
            (false, Some(b)) => {
                let (data, base) = extended(&mut json, b);
                json["buffers"][b]["uri"] = json!(bin_name);
                if has_added {
                    json["buffers"][b]["byteLength"] = json!(total(&data));
                    rebase(&mut json, b, base);
                }
                files.push(OutputFile { path: out_dir.join(&bin_name), parts: data });
            }
            (false, None) => {
                if has_added {
                    let inline = self.sources.iter().all(|s| *s == BufferSource::DataUri);
                    let uri = if inline {
                        format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(self.added.concat()))
                    } else {
                        files.push(OutputFile { path: out_dir.join(&bin_name), parts: added().collect() });
                        bin_name.clone()
                    };
                    let bufs = json.as_object_mut().expect("object").entry("buffers").or_insert(json!([]));
                    let bufs = bufs.as_array_mut().expect("buffers array");
                    bufs.push(json!({ "byteLength": self.added_len, "uri": uri }));
                    let b = bufs.len() - 1;
                    rebase(&mut json, b, 0);
                }
            }
        }
        // External files the document names, copied beside the output.
        let mut copies: Vec<(PathBuf, &Path)> = Vec::new();
        for (i, s) in self.sources.iter().enumerate().skip(usize::from(embedded0)) {
            if let (BufferSource::External(src), Some(uri)) = (s, self.json["buffers"][i]["uri"].as_str()) {
                copies.push((out_dir.join(crate::uri::percent_decode(uri)), src));
            }
        }
        for (uri, src) in &self.images {
            copies.push((out_dir.join(crate::uri::percent_decode(uri)), src));
        }
        for (dest, src) in copies {
            if std::fs::canonicalize(&dest).ok().as_deref() == Some(src) {
                continue;
            }
            let data = std::fs::read(src).map_err(|source| MeshError::Io { file: src.display().to_string(), action: "cannot read", source })?;
            if let Ok(existing) = std::fs::read(&dest) {
                if existing == data {
                    continue;
                }
                return Err(MeshError::Unsupported {
                    file: out.clone(),
                    reason: format!("{} exists and differs from {}, which the document names; not overwritten", dest.display(), src.display()),
                });
            }
            if let Some(d) = dest.parent() {
                std::fs::create_dir_all(d).map_err(|source| MeshError::Io { file: d.display().to_string(), action: "cannot create folder", source })?;
            }
            files.push(OutputFile { path: dest, parts: vec![Cow::Owned(data)] });
        }
        let main = if glb {
            glb_parts(serde_json::to_vec(&json).expect("JSON values always serialise"), bin_chunk)
                .ok_or_else(|| MeshError::Unsupported { file: out.clone(), reason: "cannot build the GLB: more than 4 GiB".into() })?
        } else {
            let mut v = serde_json::to_vec_pretty(&json).expect("JSON values always serialise");
            v.push(b'\n');
            vec![Cow::Owned(v)]
        };
        files.push(OutputFile { path: path.to_path_buf(), parts: main });
        Ok(files)
    }

    /// The bytes of buffer `b` that the output keeps, as pieces: all of
    /// them, unless the document was edited, some are named by no
    /// bufferView any more (the old values of attributes it rewrote) and
    /// nothing but the bufferViews can name a byte range of the buffer. Then only the
    /// ranges of the input's views on `b` are kept, in order, each at its
    /// old offset modulo 16 (every alignment glTF asks for still holds),
    /// and those views' `byteOffset`s in `json` are moved to match.
    fn kept_bytes<'a>(&'a self, json: &mut Value, b: usize) -> Vec<Cow<'a, [u8]>> {
        let data: &[u8] = &self.buffers[b];
        let whole = vec![Cow::Borrowed(data)];
        if self.added_len == 0 || !buffers_named_by_views_only(json) {
            return whole;
        }
        let Some(views) = json["bufferViews"].as_array() else { return whole };
        // (start, end, view) of the input's views on this buffer.
        let mut spans = Vec::new();
        for (i, v) in views.iter().enumerate() {
            if self.added_views.contains(&i) || v["buffer"].as_u64() != Some(b as u64) {
                continue;
            }
            let off = v["byteOffset"].as_u64().unwrap_or(0) as usize;
            let len = v["byteLength"].as_u64().unwrap_or(0) as usize;
            match off.checked_add(len) {
                Some(end) if end <= data.len() => spans.push((off, end, i)),
                _ => return whole,
            }
        }
        spans.sort_unstable();
        // Merged ranges, and where each lands.
        let mut ranges: Vec<(usize, usize)> = Vec::new();
        for &(s, e, _) in &spans {
            match ranges.last_mut() {
                Some(r) if s <= r.1 => r.1 = r.1.max(e),
                _ => ranges.push((s, e)),
            }
        }
        let kept: usize = ranges.iter().map(|r| r.1 - r.0).sum();
        if kept + 16 * ranges.len() >= data.len() {
            return whole;
        }
        let (mut parts, mut at, mut moved) = (Vec::new(), 0usize, Vec::with_capacity(ranges.len()));
        for &(s, e) in &ranges {
            let pad = (s % 16 + 16 - at % 16) % 16;
            if pad > 0 {
                parts.push(Cow::Owned(vec![0; pad]));
            }
            at += pad;
            moved.push((s, at));
            parts.push(Cow::Borrowed(&data[s..e]));
            at += e - s;
        }
        for &(s, _, i) in &spans {
            let r = ranges.partition_point(|r| r.0 <= s) - 1;
            let (old, new) = moved[r];
            json["bufferViews"][i]["byteOffset"] = json!(new + (s - old));
        }
        parts
    }
}

/// Whether only the `bufferViews` name byte ranges of buffers: no other
/// object anywhere in the document (an extension's, say, as
/// EXT_meshopt_compression's views do) has a `buffer` member.
fn buffers_named_by_views_only(json: &Value) -> bool {
    fn clean(v: &Value) -> bool {
        match v {
            Value::Object(o) => !o.contains_key("buffer") && o.values().all(clean),
            Value::Array(a) => a.iter().all(clean),
            _ => true,
        }
    }
    let Some(o) = json.as_object() else { return false };
    o.iter().all(|(k, v)| {
        if k == "bufferViews" {
            v.as_array().is_some_and(|views| views.iter().all(|view| view.as_object().is_some_and(|m| m.iter().all(|(k, x)| k == "buffer" || clean(x)))))
        } else {
            clean(v)
        }
    })
}

/// A binary glTF as pieces: the 12-byte header, the JSON chunk (padded with
/// spaces), the BIN chunk's pieces (padded with zeros), as the GLB
/// specification lays them out. `None` when it would pass 4 GiB (the
/// header's length is a u32).
fn glb_parts(json: Vec<u8>, bin: Option<Vec<Cow<[u8]>>>) -> Option<Vec<Cow<[u8]>>> {
    let pad = |n: usize| (4 - n % 4) % 4;
    let json_len = json.len() + pad(json.len());
    let bin_len = bin.as_ref().map(|b| b.iter().map(|p| p.len()).sum::<usize>());
    let total = 12 + 8 + json_len + bin_len.map_or(0, |b| 8 + b + pad(b));
    let total = u32::try_from(total).ok()?;
    let mut head = Vec::with_capacity(20 + json_len + 8);
    head.extend_from_slice(b"glTF");
    head.extend_from_slice(&2u32.to_le_bytes());
    head.extend_from_slice(&total.to_le_bytes());
    head.extend_from_slice(&(json_len as u32).to_le_bytes());
    head.extend_from_slice(b"JSON");
    let jl = json.len();
    head.extend_from_slice(&json);
    head.resize(20 + jl + pad(jl), b' ');
    let mut parts = vec![];
    if let (Some(bin), Some(b)) = (bin, bin_len) {
        head.extend_from_slice(&((b + pad(b)) as u32).to_le_bytes());
        head.extend_from_slice(b"BIN\0");
        parts.push(Cow::Owned(head));
        parts.extend(bin);
        parts.push(Cow::Owned(vec![0; pad(b)]));
    } else {
        parts.push(Cow::Owned(head));
    }
    Some(parts)
}

/// One file [`GltfDoc::output_files`] writes: where, and its bytes as pieces.
#[derive(Debug)]
pub struct OutputFile<'a> {
    /// Where it goes.
    pub path: PathBuf,
    parts: Vec<Cow<'a, [u8]>>,
}

impl OutputFile<'_> {
    /// Its size in bytes.
    pub fn len(&self) -> u64 {
        self.parts.iter().map(|p| p.len() as u64).sum()
    }

    /// True when it has no bytes.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Writes its bytes to `w`, piece by piece.
    pub fn write_to<W: Write + ?Sized>(&self, w: &mut W) -> std::io::Result<()> {
        self.parts.iter().try_for_each(|p| w.write_all(p))
    }

    /// Its bytes in one array.
    pub fn to_vec(&self) -> Vec<u8> {
        self.parts.concat()
    }
}
