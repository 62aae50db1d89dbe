//! NumPy `.npy` arrays in and out, with the checks SPEC §6 asks of a front
//! end: shape, dtype, finiteness and index range, each error naming the file
//! and the offending row. Outputs are written by `crate::output`.

use anyhow::{anyhow, bail, Context, Result};
use npyz::{DType, NpyFile};
use std::path::{Path, PathBuf};

/// A floating-point array read from a file: its values and shape.
pub enum Floats {
    /// `<f4`.
    F32(Vec<f32>),
    /// `<f8`.
    F64(Vec<f64>),
}

/// A `(rows, cols)` float array and where it came from.
pub struct FloatArray {
    pub path: PathBuf,
    pub rows: usize,
    pub data: Floats,
}

impl FloatArray {
    /// True when stored as float64.
    pub fn is_f64(&self) -> bool {
        matches!(self.data, Floats::F64(_))
    }
    /// The values as `f64` (exact widening).
    pub fn to_f64(&self) -> Vec<f64> {
        match &self.data {
            Floats::F32(v) => v.iter().map(|&x| x as f64).collect(),
            Floats::F64(v) => v.clone(),
        }
    }
    /// The values as `f32` (rounded).
    pub fn to_f32(&self) -> Vec<f32> {
        match &self.data {
            Floats::F32(v) => v.clone(),
            Floats::F64(v) => v.iter().map(|&x| x as f32).collect(),
        }
    }
}

/// Bytes before the data: magic (6), version (2), header length (2 in
/// version 1, 4 in versions 2 and 3), the header. Also checks, before
/// `npyz` multiplies them, that the declared dimensions' product fits.
fn data_offset(path: &Path, f: &mut std::fs::File, file_len: u64) -> Result<u64> {
    use std::io::Read;
    let mut head = [0u8; 12];
    let n = f.read(&mut head).with_context(|| format!("{}: cannot read", path.display()))?;
    if n < 10 || &head[..6] != b"\x93NUMPY" {
        bail!("{}: not a valid .npy file (no \\x93NUMPY signature)", path.display());
    }
    let (start, len) = match head[6] {
        1 => (10u64, u16::from_le_bytes([head[8], head[9]]) as u64),
        2 | 3 if n == 12 => (12, u32::from_le_bytes([head[8], head[9], head[10], head[11]]) as u64),
        v => bail!("{}: unsupported .npy version {v}", path.display()),
    };
    if start + len > file_len {
        bail!("{}: the header declares {len} bytes of header, but the file holds {}", path.display(), file_len - start);
    }
    use std::io::{Seek, SeekFrom};
    f.seek(SeekFrom::Start(start)).with_context(|| format!("{}: cannot read", path.display()))?;
    let mut text = vec![0u8; len as usize];
    f.read_exact(&mut text).with_context(|| format!("{}: cannot read", path.display()))?;
    let text = String::from_utf8_lossy(&text);
    if let Some(i) = text.find("'shape'") {
        let rest = &text[i + 7..];
        if let (Some(a), Some(b)) = (rest.find('('), rest.find(')')) {
            if a < b {
                // Every dimension a number that fits, and their product
                // times the widest item (16 bytes) too.
                let mut product: Option<u64> = Some(16);
                for d in rest[a + 1..b].split(',').map(str::trim).filter(|d| !d.is_empty()) {
                    product = d.parse::<u64>().ok().and_then(|d| product?.checked_mul(d));
                }
                if product.is_none() {
                    bail!(
                        "{}: the header declares shape {}, more values than any file can hold (the product overflows)",
                        path.display(),
                        crate::output::sanitize(&rest[a..=b], 80)
                    );
                }
            }
        }
    }
    Ok(start + len)
}

/// Open a `.npy` file and check that the data its header declares (shape ×
/// item size) is exactly what the file holds, before anything is
/// allocated from it.
fn open(path: &Path) -> Result<NpyFile<std::io::BufReader<std::fs::File>>> {
    let mut f = std::fs::File::open(path).with_context(|| format!("{}: cannot open", path.display()))?;
    let file_len = f.metadata().with_context(|| format!("{}: cannot open", path.display()))?.len();
    let offset = data_offset(path, &mut f, file_len)?;
    use std::io::Seek;
    f.rewind().with_context(|| format!("{}: cannot read", path.display()))?;
    let npy = NpyFile::new(std::io::BufReader::new(f)).with_context(|| format!("{}: not a valid .npy file", path.display()))?;
    if npy.order() != npyz::Order::C {
        bail!("{}: the array is in Fortran order; save it C-contiguous (np.ascontiguousarray)", path.display());
    }
    let shape = npy.shape().to_vec();
    // Other dtypes are refused by the readers, with their own message.
    let Some(item) = (match npy.dtype() {
        DType::Plain(t) => t.num_bytes().map(|b| b as u64),
        _ => None,
    }) else {
        return Ok(npy);
    };
    let declared = shape.iter().try_fold(item, |acc, &d| acc.checked_mul(d));
    let present = file_len.saturating_sub(offset);
    match declared {
        None => bail!("{}: the header declares shape {}, more values than any file can hold (the product overflows)", path.display(), shape_str(&shape)),
        Some(d) if d != present => bail!(
            "{}: the header declares shape {} of {item}-byte values = {d} bytes of data, but the file holds {present}",
            path.display(),
            shape_str(&shape)
        ),
        Some(_) => Ok(npy),
    }
}

fn type_code(path: &Path, dtype: &DType) -> Result<String> {
    match dtype {
        DType::Plain(t) => Ok(t.to_string()),
        _ => bail!("{}: structured or array dtypes are not supported; expected a plain numeric array", path.display()),
    }
}

fn shape_str(shape: &[u64]) -> String {
    let parts: Vec<String> = shape.iter().map(|d| d.to_string()).collect();
    if parts.len() == 1 {
        format!("({},)", parts[0])
    } else {
        format!("({})", parts.join(", "))
    }
}

/// Read a `(N, cols)` float32/float64 array; every value must be finite.
/// `what` names the argument in messages (e.g. "positions").
pub fn read_floats(path: &Path, what: &str, cols: usize) -> Result<FloatArray> {
    let npy = open(path)?;
    let shape = npy.shape().to_vec();
    if shape.len() != 2 || shape[1] != cols as u64 {
        bail!("{}: {what} must have shape (N, {cols}), got {}", path.display(), shape_str(&shape));
    }
    let code = type_code(path, &npy.dtype())?;
    let rows = shape[0] as usize;
    let read_err = |e| anyhow!("{}: cannot read the data: {e}", path.display());
    let data = match &code[1..] {
        "f4" => Floats::F32(npy.into_vec::<f32>().map_err(read_err)?),
        "f8" => Floats::F64(npy.into_vec::<f64>().map_err(read_err)?),
        other => bail!("{}: {what} must be float32 or float64, got dtype {other:?}", path.display()),
    };
    let arr = FloatArray { path: path.to_path_buf(), rows, data };
    let bad = match &arr.data {
        Floats::F32(v) => v.iter().position(|x| !x.is_finite()),
        Floats::F64(v) => v.iter().position(|x| !x.is_finite()),
    };
    if let Some(i) = bad {
        let value = arr.to_f64()[i];
        bail!("{}: {what} row {} column {} is {value}, not a finite number", path.display(), i / cols, i % cols);
    }
    Ok(arr)
}

/// Read a `(T, 3)` integer index array of any integer dtype; every index
/// must lie in `0..vertices`.
pub fn read_indices(path: &Path, vertices: usize) -> Result<Vec<[u32; 3]>> {
    let npy = open(path)?;
    let shape = npy.shape().to_vec();
    if shape.len() != 2 || shape[1] != 3 {
        bail!("{}: indices must have shape (T, 3), got {}", path.display(), shape_str(&shape));
    }
    let code = type_code(path, &npy.dtype())?;
    let read_err = |e| anyhow!("{}: cannot read the data: {e}", path.display());
    let flat: Vec<i128> = match &code[1..] {
        "i1" => npy.into_vec::<i8>().map_err(read_err)?.into_iter().map(i128::from).collect(),
        "i2" => npy.into_vec::<i16>().map_err(read_err)?.into_iter().map(i128::from).collect(),
        "i4" => npy.into_vec::<i32>().map_err(read_err)?.into_iter().map(i128::from).collect(),
        "i8" => npy.into_vec::<i64>().map_err(read_err)?.into_iter().map(i128::from).collect(),
        "u1" => npy.into_vec::<u8>().map_err(read_err)?.into_iter().map(i128::from).collect(),
        "u2" => npy.into_vec::<u16>().map_err(read_err)?.into_iter().map(i128::from).collect(),
        "u4" => npy.into_vec::<u32>().map_err(read_err)?.into_iter().map(i128::from).collect(),
        "u8" => npy.into_vec::<u64>().map_err(read_err)?.into_iter().map(i128::from).collect(),
        other => bail!("{}: indices must be an integer array, got dtype {other:?}", path.display()),
    };
    let mut out = Vec::with_capacity(flat.len() / 3);
    for (t, tri) in flat.chunks_exact(3).enumerate() {
        let mut ix = [0u32; 3];
        for (k, &v) in tri.iter().enumerate() {
            if v < 0 || v >= vertices as i128 {
                bail!(
                    "{}: row {t} (triangle {t}) column {k}: index {v} is out of range for {vertices} vertices",
                    path.display()
                );
            }
            ix[k] = v as u32;
        }
        out.push(ix);
    }
    Ok(out)
}
