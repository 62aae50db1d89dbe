//! glTF accessors read from their buffer's bytes, every offset, stride and
//! count checked before anything is allocated from it.
//!
//! Vertex attributes are decoded in place from the buffer straight into the
//! typed arrays the mesh types hold ([`read_vecs`]: one pass, no per-element
//! allocation, no `f64` intermediate for `FLOAT` data); indices straight to
//! `u32` ([`read_indices`]). [`read_components`] (every component as `f64`)
//! is kept for the world-transform path, which computes in `f64`.
//!
//! The buffers are anything that derefs to bytes: the reader borrows them
//! from the file's bytes, [`crate::GltfDoc`] shares the file it read.

use gltf::accessor::{DataType, Dimensions};

use crate::error::{Location, MeshError};

pub(crate) fn component_size(t: DataType) -> usize {
    match t {
        DataType::I8 | DataType::U8 => 1,
        DataType::I16 | DataType::U16 => 2,
        DataType::U32 | DataType::F32 => 4,
    }
}

pub(crate) fn decode(b: &[u8], t: DataType, normalized: bool) -> f64 {
    match (t, normalized) {
        (DataType::I8, false) => b[0] as i8 as f64,
        (DataType::I8, true) => (b[0] as i8 as f64 / 127.0).max(-1.0),
        (DataType::U8, false) => b[0] as f64,
        (DataType::U8, true) => b[0] as f64 / 255.0,
        (DataType::I16, false) => i16::from_le_bytes([b[0], b[1]]) as f64,
        (DataType::I16, true) => (i16::from_le_bytes([b[0], b[1]]) as f64 / 32767.0).max(-1.0),
        (DataType::U16, false) => u16::from_le_bytes([b[0], b[1]]) as f64,
        (DataType::U16, true) => u16::from_le_bytes([b[0], b[1]]) as f64 / 65535.0,
        (DataType::U32, false) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
        (DataType::U32, true) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64 / 4294967295.0,
        (DataType::F32, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f64,
    }
}

/// The bytes of a buffer view, bounds-checked.
pub(crate) fn view_bytes<'b, B: AsRef<[u8]>>(view: &gltf::buffer::View, buffers: &'b [B], file: &str) -> Result<&'b [u8], MeshError> {
    let loc = Location::Gltf { what: "bufferView", index: view.index() };
    let buf = buffers.get(view.buffer().index()).ok_or_else(|| MeshError::malformed(file, loc.clone(), "refers to a missing buffer"))?.as_ref();
    view.offset()
        .checked_add(view.length())
        .and_then(|end| buf.get(view.offset()..end))
        .ok_or_else(|| MeshError::malformed(file, loc, "extends past the end of its buffer"))
}

/// Where an accessor's elements lie: the bytes from its first element,
/// its stride and element size, all checked against the view.
struct Layout<'b> {
    data: &'b [u8],
    stride: usize,
    esize: usize,
}

/// The layout of `acc` (`None` without a bufferView), checked: a stride at
/// least the element size and every element inside the view.
fn layout<'b, B: AsRef<[u8]>>(acc: &gltf::Accessor, buffers: &'b [B], file: &str, loc: &Location) -> Result<Option<Layout<'b>>, MeshError> {
    let bad = |m: &str| MeshError::malformed(file, loc.clone(), m.to_string());
    let esize = component_size(acc.data_type()) * acc.dimensions().multiplicity();
    let count = acc.count();
    let Some(view) = acc.view() else {
        if count > (1 << 20) {
            return Err(bad("accessor without bufferView is implausibly large"));
        }
        return Ok(None);
    };
    let data = view_bytes(&view, buffers, file)?;
    let stride = view.stride().unwrap_or(esize);
    if stride < esize {
        return Err(bad("byteStride smaller than the element size"));
    }
    if count > 0 {
        let need = stride
            .checked_mul(count - 1)
            .and_then(|x| x.checked_add(esize))
            .and_then(|x| x.checked_add(acc.offset()))
            .ok_or_else(|| bad("accessor size overflows"))?;
        if need > data.len() {
            return Err(bad("accessor extends past the end of its bufferView"));
        }
    }
    Ok(Some(Layout { data: &data[acc.offset()..], stride, esize }))
}

/// The element bytes of `count` elements, in order.
fn elements<'b>(l: &Layout<'b>, count: usize) -> impl Iterator<Item = &'b [u8]> + 'b {
    let (data, stride, esize) = (l.data, l.stride, l.esize);
    (0..count).map(move |i| &data[i * stride..i * stride + esize])
}

/// The sparse substitutions of `acc`: (target element, value bytes), checked.
fn sparse<'b, B: AsRef<[u8]>>(acc: &gltf::Accessor, buffers: &'b [B], file: &str, loc: &Location) -> Result<Vec<(usize, &'b [u8])>, MeshError> {
    let Some(sp) = acc.sparse() else { return Ok(Vec::new()) };
    let bad = |m: &str| MeshError::malformed(file, loc.clone(), m.to_string());
    let esize = component_size(acc.data_type()) * acc.dimensions().multiplicity();
    let n = sp.count();
    let iv = sp.indices();
    let it = match iv.index_type() {
        gltf::accessor::sparse::IndexType::U8 => DataType::U8,
        gltf::accessor::sparse::IndexType::U16 => DataType::U16,
        gltf::accessor::sparse::IndexType::U32 => DataType::U32,
    };
    let idata = view_bytes(&iv.view(), buffers, file)?;
    let vv = sp.values();
    let vdata = view_bytes(&vv.view(), buffers, file)?;
    let isz = component_size(it);
    let ok_i = n.checked_mul(isz).and_then(|x| x.checked_add(iv.offset())).is_some_and(|e| e <= idata.len());
    let ok_v = n.checked_mul(esize).and_then(|x| x.checked_add(vv.offset())).is_some_and(|e| e <= vdata.len());
    if !ok_i || !ok_v {
        return Err(bad("sparse indices or values extend past their bufferView"));
    }
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let o = iv.offset() + k * isz;
        let target = decode(&idata[o..o + isz], it, false) as usize;
        if target >= acc.count() {
            return Err(bad("sparse index out of range"));
        }
        let o = vv.offset() + k * esize;
        out.push((target, &vdata[o..o + esize]));
    }
    Ok(out)
}

fn refuse_matrix(acc: &gltf::Accessor, file: &str, loc: &Location) -> Result<(), MeshError> {
    if matches!(acc.dimensions(), Dimensions::Mat2 | Dimensions::Mat3 | Dimensions::Mat4) {
        return Err(MeshError::Unsupported { file: file.into(), reason: format!("{loc}: matrix accessor") });
    }
    Ok(())
}

/// All components of an accessor as f64 (sparse substitution applied), bounds-checked.
pub(crate) fn read_components<B: AsRef<[u8]>>(acc: &gltf::Accessor, buffers: &[B], file: &str, loc: Location) -> Result<Vec<f64>, MeshError> {
    refuse_matrix(acc, file, &loc)?;
    let ncomp = acc.dimensions().multiplicity();
    let (ty, norm) = (acc.data_type(), acc.normalized());
    let csize = component_size(ty);
    let count = acc.count();
    let decode_into = |e: &[u8], out: &mut [f64]| {
        for (c, o) in out.iter_mut().enumerate() {
            *o = decode(&e[c * csize..(c + 1) * csize], ty, norm);
        }
    };
    let mut out = vec![0.0; 0];
    match layout(acc, buffers, file, &loc)? {
        Some(l) => {
            out.resize(count * ncomp, 0.0);
            for (e, o) in elements(&l, count).zip(out.chunks_exact_mut(ncomp)) {
                decode_into(e, o);
            }
        }
        None => out.resize(count * ncomp, 0.0),
    }
    for (t, v) in sparse(acc, buffers, file, &loc)? {
        decode_into(v, &mut out[t * ncomp..(t + 1) * ncomp]);
    }
    Ok(out)
}

fn check_dims(acc: &gltf::Accessor, want: Dimensions, file: &str, loc: &Location, what: &str) -> Result<(), MeshError> {
    if acc.dimensions() != want {
        return Err(MeshError::malformed(file, loc.clone(), format!("{what} accessor is {:?}, expected {want:?}", acc.dimensions())));
    }
    Ok(())
}

/// [`read_components`] of a float attribute of dimensions `want`, every value finite (also as f32).
pub(crate) fn read_floats<B: AsRef<[u8]>>(
    acc: &gltf::Accessor,
    want: Dimensions,
    buffers: &[B],
    file: &str,
    loc: Location,
    what: &'static str,
) -> Result<Vec<f64>, MeshError> {
    check_dims(acc, want, file, &loc, what)?;
    let v = read_components(acc, buffers, file, loc.clone())?;
    if !v.iter().all(|x| x.is_finite() && (*x as f32).is_finite()) {
        return Err(MeshError::NonFinite { file: file.into(), location: loc, what });
    }
    Ok(v)
}

/// One element decoded to f32: `FLOAT` bytes as they are, other component
/// types through [`decode`] (as the f64 path, then rounded).
#[inline]
fn element<const N: usize>(e: &[u8], ty: DataType, norm: bool) -> [f32; N] {
    if ty == DataType::F32 {
        std::array::from_fn(|c| f32::from_le_bytes([e[4 * c], e[4 * c + 1], e[4 * c + 2], e[4 * c + 3]]))
    } else {
        let cs = component_size(ty);
        std::array::from_fn(|c| decode(&e[c * cs..(c + 1) * cs], ty, norm) as f32)
    }
}

/// A float attribute of `N` components (`want`) as `[f32; N]` per element,
/// decoded from the buffer in one pass (sparse substitutions applied);
/// every value finite. The same values as [`read_floats`] rounded to f32.
pub(crate) fn read_vecs<const N: usize, B: AsRef<[u8]>>(
    acc: &gltf::Accessor,
    want: Dimensions,
    buffers: &[B],
    file: &str,
    loc: Location,
    what: &'static str,
) -> Result<Vec<[f32; N]>, MeshError> {
    check_dims(acc, want, file, &loc, what)?;
    debug_assert_eq!(want.multiplicity(), N);
    let (ty, norm, count) = (acc.data_type(), acc.normalized(), acc.count());
    let mut out: Vec<[f32; N]> = match layout(acc, buffers, file, &loc)? {
        Some(l) if l.stride == l.esize && ty == DataType::F32 && l.esize == 4 * N => {
            // Tightly packed floats: one flat pass of 4-byte words.
            let mut v = vec![[0.0f32; N]; count];
            for (o, w) in v.as_flattened_mut().iter_mut().zip(l.data[..count * l.esize].chunks_exact(4)) {
                *o = f32::from_le_bytes([w[0], w[1], w[2], w[3]]);
            }
            v
        }
        Some(l) => elements(&l, count).map(|e| element::<N>(e, ty, norm)).collect(),
        None => vec![[0.0; N]; count],
    };
    for (t, v) in sparse(acc, buffers, file, &loc)? {
        out[t] = element::<N>(v, ty, norm);
    }
    // A fold, not a search: no early exit, so the check runs on vector lanes.
    if !out.as_flattened().iter().fold(true, |ok, x| ok & x.is_finite()) {
        return Err(MeshError::NonFinite { file: file.into(), location: loc, what });
    }
    Ok(out)
}

/// An index accessor (unsigned integer SCALAR) as `u32`s, sparse substitutions applied.
pub(crate) fn read_indices<B: AsRef<[u8]>>(acc: &gltf::Accessor, buffers: &[B], file: &str, loc: Location) -> Result<Vec<u32>, MeshError> {
    let ty = acc.data_type();
    if acc.dimensions() != Dimensions::Scalar || !matches!(ty, DataType::U8 | DataType::U16 | DataType::U32) {
        return Err(MeshError::malformed(file, loc, "indices accessor must be an unsigned integer SCALAR"));
    }
    let one = |e: &[u8]| match ty {
        DataType::U8 => e[0] as u32,
        DataType::U16 => u16::from_le_bytes([e[0], e[1]]) as u32,
        _ => u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
    };
    let count = acc.count();
    let mut out: Vec<u32> = match layout(acc, buffers, file, &loc)? {
        Some(l) if l.stride == l.esize && ty == DataType::U32 => {
            l.data[..count * 4].chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect()
        }
        Some(l) if l.stride == l.esize => l.data[..count * l.esize].chunks_exact(l.esize).map(one).collect(),
        Some(l) => elements(&l, count).map(one).collect(),
        None => vec![0; count],
    };
    for (t, v) in sparse(acc, buffers, file, &loc)? {
        out[t] = one(v);
    }
    Ok(out)
}
