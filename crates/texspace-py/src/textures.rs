//! `texspace.open_texture`, `texspace.fit_ptm` and `texspace.fit_hsh`:
//! relightable textures (texspace-rti) as NumPy arrays. The light is texture-space `(lu, lv, lw)`
//! (SPEC §7): what `texspace.lights` gives for a mesh.

use std::path::PathBuf;

use numpy::{IntoPyArray, PyArray1, PyArray3, PyArray4, PyReadonlyArray4, PyUntypedArrayMethods, ToPyArray};
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use texspace_rti::{Basis, ColorModel, Ptm, PtmColor, RelightableTexture, Rti, RtiError};

fn rti_error(e: RtiError) -> PyErr {
    match e {
        RtiError::Io { .. } => PyOSError::new_err(e.to_string()),
        other => PyValueError::new_err(other.to_string()),
    }
}

fn color(name: &str) -> PyResult<PtmColor> {
    match name {
        "rgb" => Ok(PtmColor::Rgb),
        "lrgb" => Ok(PtmColor::Lrgb),
        _ => Err(PyValueError::new_err(format!("color must be 'rgb' or 'lrgb', got {name:?}"))),
    }
}

fn unit_light(light: [f64; 3]) -> PyResult<[f32; 3]> {
    if !light.iter().all(|x| x.is_finite()) {
        return Err(PyValueError::new_err(format!("light must be finite, got {light:?}")));
    }
    Ok(light.map(|x| x as f32))
}

/// A relightable texture: its size, basis and colour model, its coefficient
/// planes and its colour under a texture-space light.
#[pyclass(name = "Texture", module = "texspace._texspace", frozen)]
pub struct Texture {
    inner: RelightableTexture,
    /// The file's own PTM (HP's 0..255 units, `ptm_coefficients`, `write_ptm`).
    ptm: Option<Ptm>,
    /// The file's own HSH `.rti` (`write_rti`).
    rti: Option<Rti>,
    source: String,
}

impl Texture {
    fn from_ptm(ptm: Ptm, source: String) -> PyResult<Self> {
        let inner = RelightableTexture::from_ptm(&ptm).map_err(rti_error)?;
        Ok(Texture { inner, ptm: Some(ptm), rti: None, source })
    }
    fn from_rti(rti: Rti, source: String) -> PyResult<Self> {
        let inner = RelightableTexture::from_rti(&rti).map_err(rti_error)?;
        Ok(Texture { inner, ptm: None, rti: Some(rti), source })
    }
}

/// `(N, H, W, 3)` photographs and their lights as texspace-rti's fitting input.
fn photographs(lights: &[[f64; 3]], images: &PyReadonlyArray4<'_, f32>) -> PyResult<(Vec<[f32; 3]>, Vec<image::Rgb32FImage>)> {
    let s = images.shape().to_vec();
    if s[3] != 3 || s[0] != lights.len() {
        return Err(PyValueError::new_err(format!("images must have shape (N, H, W, 3) with N = {} lights, got {:?}", lights.len(), s)));
    }
    let (h, w) = (u32::try_from(s[1]).map_err(|_| PyValueError::new_err("image too large"))?, u32::try_from(s[2]).map_err(|_| PyValueError::new_err("image too large"))?);
    let data = images.as_slice().map_err(|_| PyValueError::new_err("images must be C-contiguous"))?;
    let per = s[1] * s[2] * 3;
    if let Some(i) = data.iter().position(|x| !x.is_finite()) {
        let (k, r) = (i / per.max(1), i % per.max(1));
        return Err(PyValueError::new_err(format!("images must be finite: images[{k}, {}, {}, {}] = {}", r / (s[2] * 3), r / 3 % s[2], r % 3, data[i])));
    }
    if let Some((k, l)) = lights.iter().enumerate().find(|(_, l)| !l.iter().all(|x| x.is_finite())) {
        return Err(PyValueError::new_err(format!("lights must be finite: lights[{k}] = {l:?}")));
    }
    let imgs: Vec<image::Rgb32FImage> = (0..s[0]).filter_map(|k| image::Rgb32FImage::from_raw(w, h, data[k * per..(k + 1) * per].to_vec())).collect();
    Ok((lights.iter().map(|x| x.map(|v| v as f32)).collect(), imgs))
}

#[pymethods]
impl Texture {
    /// Width in texels.
    #[getter]
    fn width(&self) -> u32 {
        self.inner.width()
    }
    /// Height in texels.
    #[getter]
    fn height(&self) -> u32 {
        self.inner.height()
    }
    /// ``"ptm"`` (6 terms) or ``"hsh"`` (4, 9 or 16 terms: HSH of order
    /// 2, 3 or 4, see ``terms``).
    #[getter]
    fn basis(&self) -> &'static str {
        match self.inner.basis() {
            Basis::Ptm => "ptm",
            Basis::Hsh2 | Basis::Hsh | Basis::Hsh4 => "hsh",
        }
    }
    /// Number of basis terms per colour channel (PTM 6; HSH 4, 9 or 16).
    #[getter]
    fn terms(&self) -> usize {
        self.inner.basis().len()
    }
    /// ``"rgb"`` or ``"lrgb"``.
    #[getter]
    fn color_model(&self) -> &'static str {
        match self.inner.color_model() {
            ColorModel::Rgb => "rgb",
            ColorModel::Lrgb => "lrgb",
        }
    }
    /// The file or directory it came from (``"fit"`` for a fitted one).
    #[getter]
    fn source(&self) -> &str {
        &self.source
    }
    /// ``(N, 3) float32``: the capture's lights listed by a relight
    /// ``info.json``; empty otherwise.
    #[getter]
    fn listed_lights<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let flat: Vec<f32> = self.inner.listed_lights().iter().flatten().copied().collect();
        flat.to_pyarray(py) // reshaped to (N, 3) by the Python half
    }
    /// ``(H, W, 6·c) float32``: the PTM coefficients ``a_i`` (0..255
    /// intensity units, HP's order ``lu², lv², lu·lv, lu, lv, 1``), top row
    /// first; ``c`` = 3 channels (RGB) or 1 (LRGB's luminance). ``None``
    /// for textures not read from a ``.ptm`` or fitted.
    fn ptm_coefficients<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray3<f32>>> {
        let p = self.ptm.as_ref()?;
        let c = if p.color == PtmColor::Rgb { 3 } else { 1 };
        let (w, h) = (p.width as usize, p.height as usize);
        let mut out = Vec::with_capacity(w * h * 6 * c);
        for y in 0..p.height {
            for x in 0..p.width {
                for ch in 0..c {
                    for i in 0..6 {
                        out.push(p.coefficient(x, y, ch, i));
                    }
                }
            }
        }
        numpy::ndarray::Array3::from_shape_vec((h, w, 6 * c), out).ok().map(|a| a.to_pyarray(py))
    }
    /// ``(H, W, C, terms) float32``: every texture's basis coefficients with
    /// the file's scale and bias applied, in 0..1 units; ``C`` = 3 (RGB) or
    /// 1 (LRGB's luminance). Term order: `Basis::weights` (HP's for PTM,
    /// RTIViewer's HSH order for HSH). Top row first.
    fn coefficients<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray4<f32>>> {
        let t = &self.inner;
        let planes = py.allow_threads(|| t.coefficient_planes()).map_err(rti_error)?;
        let (w, h, nb, np) = (t.width() as usize, t.height() as usize, t.basis().len(), t.plane_count());
        let c = if t.color_model() == ColorModel::Rgb { 3 } else { 1 };
        let out = if np == c * nb {
            planes
        } else {
            // LRGB: drop the three colour planes after each texel's terms.
            planes.chunks_exact(np).flat_map(|v| v[..nb].iter().copied()).collect()
        };
        let a = numpy::ndarray::Array4::from_shape_vec((h, w, c, nb), out).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py))
    }
    /// ``(H, W, 3) float32`` in 0..1: LRGB's per-texel colour (``None`` for RGB).
    fn base_color<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArray3<f32>>>> {
        let t = &self.inner;
        if t.color_model() != ColorModel::Lrgb {
            return Ok(None);
        }
        let planes = t.coefficient_planes().map_err(rti_error)?;
        let (w, h, nb, np) = (t.width() as usize, t.height() as usize, t.basis().len(), t.plane_count());
        let out: Vec<f32> = planes.chunks_exact(np).flat_map(|v| v[nb..nb + 3].iter().copied()).collect();
        let a = numpy::ndarray::Array3::from_shape_vec((h, w, 3), out).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(Some(a.into_pyarray(py)))
    }
    /// ``(terms,) float32``: the basis functions' values for one light
    /// ``(lu, lv, lw)`` (normalised; ``lw`` < 0 is treated as 0 by HSH).
    fn basis_weights<'py>(&self, py: Python<'py>, light: [f64; 3]) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let l = unit_light(light)?;
        let n = l.iter().map(|x| x * x).sum::<f32>().sqrt();
        if n == 0.0 || !n.is_finite() {
            return Err(PyValueError::new_err(format!("light must be non-zero, got {light:?}")));
        }
        let w = self.inner.basis().weights(l.map(|x| x / n));
        Ok(w[..self.inner.basis().len()].to_pyarray(py))
    }
    /// ``(H, W, 3) uint8``: LRGB's per-texel colour (``None`` otherwise).
    fn ptm_rgb<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray3<u8>>> {
        let p = self.ptm.as_ref()?;
        if p.color != PtmColor::Lrgb {
            return None;
        }
        numpy::ndarray::Array3::from_shape_vec((p.height as usize, p.width as usize, 3), p.rgb.clone()).ok().map(|a| a.to_pyarray(py))
    }
    /// ``(H, W, 3) float32`` in 0..1: every texel under one texture-space
    /// light ``(lu, lv, lw)`` (normalised; ``lw < 0`` gives black).
    fn evaluate<'py>(&self, py: Python<'py>, light: [f64; 3]) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let l = unit_light(light)?;
        let (w, h) = (self.inner.width(), self.inner.height());
        let t = &self.inner;
        let out = py.allow_threads(|| {
            let mut out = Vec::with_capacity(w as usize * h as usize * 3);
            for y in 0..h {
                for x in 0..w {
                    out.extend_from_slice(&t.evaluate(x, y, l));
                }
            }
            out
        });
        let a = numpy::ndarray::Array3::from_shape_vec((h as usize, w as usize, 3), out).map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(a.to_pyarray(py))
    }
    /// Writes the texture as an uncompressed ``.ptm`` (only ``.ptm``-backed
    /// or fitted textures).
    fn write_ptm(&self, path: PathBuf) -> PyResult<()> {
        let p = self.ptm.as_ref().ok_or_else(|| PyValueError::new_err(format!("{}: not a PTM (basis {}), cannot be written as .ptm", self.source, self.basis())))?;
        let mut p = p.clone();
        p.format = match p.color {
            PtmColor::Rgb => texspace_rti::PtmFormat::Rgb,
            PtmColor::Lrgb => texspace_rti::PtmFormat::Lrgb,
        };
        p.jpeg = None;
        p.write(&path).map_err(rti_error)
    }
    /// Writes the texture as an HSH ``.rti`` (only ``.rti``-backed or
    /// HSH-fitted textures: the same bytes, scales and biases).
    fn write_rti(&self, path: PathBuf) -> PyResult<()> {
        let r = self.rti.as_ref().ok_or_else(|| PyValueError::new_err(format!("{}: not an HSH .rti (basis {}, {}), cannot be written as .rti", self.source, self.basis(), self.color_model())))?;
        r.write(&path).map_err(rti_error)
    }
    fn __repr__(&self) -> String {
        format!("Texture({:?}, {}×{}, basis={:?}, color_model={:?})", self.source, self.width(), self.height(), self.basis(), self.color_model())
    }
}

/// Opens any texture texspace-rti opens (``.ptm``, a relight directory or
/// its ``info.json``, ...).
#[pyfunction]
pub fn open_texture(path: PathBuf) -> PyResult<Texture> {
    let source = path.display().to_string();
    let is_ptm = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("ptm"));
    if is_ptm {
        let ptm = Ptm::read(&path).map_err(rti_error)?;
        return Texture::from_ptm(ptm, source);
    }
    let is_rti = path.extension().and_then(|e| e.to_str()).is_some_and(|e| e.eq_ignore_ascii_case("rti"));
    if is_rti && !path.is_dir() {
        let rti = Rti::read(&path).map_err(rti_error)?;
        return Texture::from_rti(rti, source);
    }
    let inner = RelightableTexture::open(&path).map_err(rti_error)?;
    Ok(Texture { inner, ptm: None, rti: None, source })
}

/// Fits a PTM to photographs ``(N, H, W, 3) float32`` in 0..1 under unit
/// texture-space lights ``(N, 3)``.
#[pyfunction]
pub fn fit_ptm_arrays(py: Python<'_>, lights: Vec<[f64; 3]>, images: PyReadonlyArray4<'_, f32>, color_model: &str) -> PyResult<Texture> {
    let c = color(color_model)?;
    let (l, imgs) = photographs(&lights, &images)?;
    let ptm = py.allow_threads(|| texspace_rti::fit_ptm(&l, &imgs, c)).map_err(rti_error)?;
    Texture::from_ptm(ptm, "fit".into())
}

/// Fits an HSH of `order` (2, 3, 4) to photographs ``(N, H, W, 3) float32``
/// in 0..1 under unit texture-space lights ``(N, 3)``, quantised as a `.rti`.
#[pyfunction]
pub fn fit_hsh_arrays(py: Python<'_>, lights: Vec<[f64; 3]>, images: PyReadonlyArray4<'_, f32>, order: u32) -> PyResult<Texture> {
    let (l, imgs) = photographs(&lights, &images)?;
    let rti = py.allow_threads(|| texspace_rti::fit_hsh(&l, &imgs, order)).map_err(rti_error)?;
    Texture::from_rti(rti, "fit".into())
}

/// Fits an HSH of `order` to the photographs a ``.lp`` file lists.
#[pyfunction]
pub fn fit_hsh_lp(py: Python<'_>, lp: PathBuf, order: u32) -> PyResult<Texture> {
    let rti = py.allow_threads(|| texspace_rti::fit_hsh_from_lp(&lp, order)).map_err(rti_error)?;
    Texture::from_rti(rti, lp.display().to_string())
}

/// Fits a PTM to the photographs a ``.lp`` file lists.
#[pyfunction]
pub fn fit_ptm_lp(py: Python<'_>, lp: PathBuf, color_model: &str) -> PyResult<Texture> {
    let c = color(color_model)?;
    let ptm = py.allow_threads(|| texspace_rti::fit_ptm_from_lp(&lp, c)).map_err(rti_error)?;
    Texture::from_ptm(ptm, lp.display().to_string())
}

/// A render's colour `(H, W, 3)` and coverage `(H, W)`.
type Relit<'py> = (Bound<'py, PyArray3<f32>>, Bound<'py, numpy::PyArray2<f32>>);

/// Renders a mesh (`v`-up texture coordinates) with a texture under a
/// world-space directional light through texspace-render's rasterizer, the
/// light carried into each triangle's texture space by `M` (Eq. 14).
/// Returns `(H, W, 3) float32` colour and `(H, W) float32` coverage, top
/// row first.
#[pyfunction]
#[allow(clippy::too_many_arguments)]
pub fn relight_mesh<'py>(
    py: Python<'py>,
    texture: &Texture,
    positions: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    indices: Vec<[u32; 3]>,
    light: [f32; 3],
    eye: [f32; 3],
    target: [f32; 3],
    up: [f32; 3],
    fov_y_degrees: Option<f32>,
    ortho_height: Option<f32>,
    size: (u32, u32),
    samples: u32,
    rule: &Bound<'py, PyAny>,
    depth: &Bound<'py, PyAny>,
) -> PyResult<Relit<'py>> {
    let (w, h) = size;
    if w == 0 || h == 0 || w > 16384 || h > 16384 || samples == 0 || samples > 16 {
        return Err(PyValueError::new_err(format!("size must be 1..=16384 pixels a side and samples 1..=16, got {size:?}, {samples}")));
    }
    if positions.len() != uvs.len() {
        return Err(PyValueError::new_err(format!("uvs must have one row per position ({}), got {}", positions.len(), uvs.len())));
    }
    if let Some((t, c)) = indices.iter().enumerate().find_map(|(t, tri)| tri.iter().position(|&i| i as usize >= positions.len()).map(|c| (t, c))) {
        return Err(PyValueError::new_err(format!("indices[{t}, {c}] = {} is out of range for {} vertices", indices[t][c], positions.len())));
    }
    let camera = match (fov_y_degrees, ortho_height) {
        (Some(f), None) => texspace_render::Camera::perspective(eye, target, up, f),
        (None, Some(hh)) => texspace_render::Camera::orthographic(eye, target, up, hh),
        _ => return Err(PyValueError::new_err("give exactly one of fov_y_degrees and ortho_height")),
    };
    let frame = texspace::FrameOptions { rule: crate::args::parse_rule(rule)?, depth: crate::args::parse_depth(depth)?, ..Default::default() };
    let mesh = texspace_render::Mesh { positions, uvs, indices };
    let opts = texspace_render::RenderOptions { frame, samples, ..Default::default() };
    let scene = texspace_render::Scene { mesh: &mesh, camera, light: texspace_render::Light::Directional(light), shader: &texture.inner };
    let r = py.allow_threads(|| texspace_render::render(&scene, w, h, &opts)).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let color: Vec<f32> = r.color.iter().flatten().copied().collect();
    let c = numpy::ndarray::Array3::from_shape_vec((h as usize, w as usize, 3), color).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let k = numpy::ndarray::Array2::from_shape_vec((h as usize, w as usize), r.coverage).map_err(|e| PyValueError::new_err(e.to_string()))?;
    Ok((c.to_pyarray(py), k.to_pyarray(py)))
}

/// Adds the textures API to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Texture>()?;
    m.add_function(wrap_pyfunction!(open_texture, m)?)?;
    m.add_function(wrap_pyfunction!(fit_ptm_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(fit_ptm_lp, m)?)?;
    m.add_function(wrap_pyfunction!(fit_hsh_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(fit_hsh_lp, m)?)?;
    m.add_function(wrap_pyfunction!(relight_mesh, m)?)?;
    Ok(())
}
