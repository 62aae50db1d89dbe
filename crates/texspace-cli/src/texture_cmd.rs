//! `texspace texture info | fit | convert` (alias `texspace ptm`): every
//! relightable format — HP `.ptm` (plain and JPEG), RTIViewer's HSH `.rti`,
//! the relight/OpenLIME web layout — and `.lp` photograph sets.

use crate::output::Outputs;
use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand, ValueEnum};
use std::path::{Path, PathBuf};
use texspace_rti::{
    check_lights, fit_hsh, fit_ptm, photograph_dimensions, read_lp_with, read_photographs,
    refit_hsh, refit_ptm, relight_layout, relit_difference, Basis, ColorModel, LpEntry, Ptm,
    PtmColor, PtmJpegOptions, RelightableTexture, Rti,
};

/// `texspace texture`.
#[derive(Args, Debug)]
pub struct TextureArgs {
    #[command(subcommand)]
    pub command: TextureCommand,
}

/// The light basis to fit.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum BasisArg {
    /// HP's biquadratic polynomial (6 terms), written as .ptm.
    Ptm,
    /// Hemispherical harmonics (orders 2, 3, 4: 4, 9, 16 terms), written as .rti.
    Hsh,
}

/// Where and how a texture is written.
#[derive(Args, Debug)]
pub struct OutArgs {
    /// Output file: .ptm or .rti (for `convert`, any other path is a relight/OpenLIME folder).
    #[arg(long, conflicts_with = "out_dir", required_unless_present = "out_dir")]
    pub out: Option<PathBuf>,
    /// Output folder in the relight/OpenLIME web layout (info.json and plane_N.jpg).
    #[arg(long)]
    pub out_dir: Option<PathBuf>,
    /// JPEG quality (1..=100): a .ptm is then written as PTM_FORMAT_JPEG_*; the relight layout's planes (default 95).
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=100))]
    pub jpeg_quality: Option<u8>,
    /// One polynomial per channel.
    #[arg(long, conflicts_with = "lrgb")]
    pub rgb: bool,
    /// One polynomial for luminance times a per-texel colour (PTM's default).
    #[arg(long)]
    pub lrgb: bool,
}

#[derive(Subcommand, Debug)]
pub enum TextureCommand {
    /// Format, size, basis, terms, colour model, scale/bias and light set of a .ptm, .rti, relight/OpenLIME directory (or info.json), or .lp set.
    Info {
        /// The texture or photograph set.
        path: PathBuf,
    },
    /// Fit a relightable texture to a photograph set (.lp) and write it.
    Fit {
        /// The .lp file (a count line, then `image lx ly lz` per photograph).
        lp: PathBuf,
        /// Basis: ptm (.ptm) or hsh (.rti).
        #[arg(long, value_enum, default_value = "ptm")]
        basis: BasisArg,
        /// HSH order (2, 3, 4); the relight layout holds order 3.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(2..=4))]
        order: u32,
        #[command(flatten)]
        out: OutArgs,
    },
    /// Convert between .ptm, .rti and the relight layout; a change of basis is approximated and its error reported.
    Convert {
        /// The texture to convert.
        input: PathBuf,
        /// HSH order of an .rti output (default: the input's, or 3).
        #[arg(long, value_parser = clap::value_parser!(u32).range(2..=4))]
        order: Option<u32>,
        #[command(flatten)]
        out: OutArgs,
    },
}

pub fn run(a: &TextureArgs) -> Result<()> {
    match &a.command {
        TextureCommand::Info { path } => info(path),
        TextureCommand::Fit {
            lp,
            basis,
            order,
            out,
        } => fit(lp, *basis, *order, out),
        TextureCommand::Convert { input, order, out } => convert(input, *order, out),
    }
}

/// Writes `bytes` to `path` through the CLI's output module: a temporary
/// file in the same folder renamed into place (never a half-written file,
/// removed on Ctrl-C), a device or FIFO written into, an existing file's
/// permissions kept.
fn write_output(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut outputs = Outputs::plan(&[("--out", path)], &[])?;
    outputs.bytes(path, bytes)?;
    outputs.commit()
}

fn az_el(l: [f32; 3]) -> (f32, f32) {
    let az = l[1].atan2(l[0]).to_degrees();
    let az = if az < 0.0 { az + 360.0 } else { az };
    (az, l[2].clamp(-1.0, 1.0).asin().to_degrees())
}

fn print_lights(lights: &[[f32; 3]]) {
    outln!("lights listed: {}", lights.len());
    for (i, l) in lights.iter().enumerate() {
        let (az, el) = az_el(*l);
        outln!(
            "  {i:>3}  ({:>7.4}, {:>7.4}, {:>7.4})  azimuth {az:>6.1}°  elevation {el:>5.1}°",
            l[0], l[1], l[2]
        );
    }
}

/// The notes on how a `.lp` named its photographs, on stderr.
fn print_notes(entries: &[LpEntry]) {
    for n in entries.iter().filter_map(|e| e.note.as_deref()) {
        eprintln!("note: {n}");
    }
}

fn ext(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
}

fn basis_words(b: Basis) -> String {
    match b.hsh_order() {
        None => "biquadratic lu², lv², lu·lv, lu, lv, 1".into(),
        Some(o) => format!("hemispherical harmonics, order {o}"),
    }
}

fn join<T: std::fmt::Display>(v: &[T]) -> String {
    v.iter()
        .map(|x| x.to_string())
        .collect::<Vec<_>>()
        .join(" ")
}

fn info(path: &Path) -> Result<()> {
    let limits = crate::relight::limits()?;
    match ext(path).as_deref() {
        Some("lp") => {
            let entries =
                read_lp_with(path, &limits).with_context(|| format!("{}", path.display()))?;
            print_notes(&entries);
            outln!("file: {}", path.display());
            outln!(
                "format: light positions (.lp), {} photographs",
                entries.len()
            );
            if let Some(e) = entries.first() {
                match photograph_dimensions(path, e, &limits) {
                    Ok((w, h)) => outln!("size: {w}×{h} (first photograph)"),
                    Err(err) => eprintln!("note: first photograph: {err}"),
                }
            }
            print_lights(&entries.iter().map(|e| e.light).collect::<Vec<_>>());
        }
        Some("ptm") => {
            let p = Ptm::read_with(path, &limits).with_context(|| format!("{}", path.display()))?;
            outln!("file: {}", path.display());
            outln!(
                "format: {} (PTM 1.2), {:?} colour model",
                p.format.name(),
                p.color
            );
            outln!("size: {}×{}", p.width, p.height);
            outln!("basis: {}", basis_words(Basis::Ptm));
            outln!("terms: 6");
            outln!("scale: {}", join(&p.scale));
            outln!("bias: {}", join(&p.bias));
            if let Some(j) = &p.jpeg {
                outln!(
                    "jpeg: quality {}, {} planes, {} bytes compressed",
                    j.quality,
                    j.compressed_sizes.len(),
                    j.compressed_sizes.iter().sum::<u64>()
                );
            }
            print_lights(&[]);
        }
        Some("rti") => {
            let r = Rti::read_with(path, &limits).with_context(|| format!("{}", path.display()))?;
            outln!("file: {}", path.display());
            outln!(
                "format: RTI HSH (#HSH1.2, RTI type 3, basis type {}), Rgb colour model",
                r.basis_type
            );
            outln!("size: {}×{}", r.width, r.height);
            outln!("basis: {}", basis_words(r.basis()));
            outln!("terms: {}", r.terms());
            outln!("scale: {}", join(&r.scale));
            outln!("bias: {}", join(&r.bias));
            for c in &r.comments {
                outln!("comment: {}", c.trim());
            }
            print_lights(&[]);
        }
        _ => {
            let t = RelightableTexture::open_with(path, &limits)
                .with_context(|| format!("{}", path.display()))?;
            outln!("file: {}", path.display());
            outln!(
                "format: relight/OpenLIME layout, {:?} basis ({} terms), {:?} colour model",
                t.basis(),
                t.basis().len(),
                t.color_model()
            );
            outln!("size: {}×{}", t.width(), t.height());
            outln!("basis: {}", basis_words(t.basis()));
            outln!("terms: {}", t.basis().len());
            let info = if path.is_dir() {
                path.join("info.json")
            } else {
                path.to_path_buf()
            };
            if let Ok(v) = std::fs::read(&info)
                .map(|b| serde_json::from_slice::<serde_json::Value>(&b).unwrap_or_default())
            {
                let m = &v["materials"][0];
                for k in ["scale", "bias"] {
                    if let Some(a) = m[k].as_array() {
                        outln!(
                            "{k}: {}",
                            a.iter()
                                .map(|x| x.to_string())
                                .collect::<Vec<_>>()
                                .join(" ")
                        );
                    }
                }
            }
            print_lights(t.listed_lights());
        }
    }
    Ok(())
}

/// What a written texture is, for the closing message.
enum Written {
    Ptm(Ptm),
    Rti(Rti),
    Layout(RelightableTexture),
}

impl Written {
    fn texture(&self) -> Result<RelightableTexture> {
        Ok(match self {
            Written::Ptm(p) => RelightableTexture::from_ptm(p)?,
            Written::Rti(r) => RelightableTexture::from_rti(r)?,
            Written::Layout(t) => t.clone(),
        })
    }

    fn describe(&self) -> String {
        match self {
            Written::Ptm(p) => format!("{}, {}×{}", p.format.name(), p.width, p.height),
            Written::Rti(r) => format!("HSH order {} .rti, {}×{}", r.order, r.width, r.height),
            Written::Layout(t) => format!(
                "relight layout, {:?} {:?}, {}×{}",
                t.basis(),
                t.color_model(),
                t.width(),
                t.height()
            ),
        }
    }
}

/// Refuses an output that is an input (the same path, or the same file by
/// device and inode), before anything is read.
fn refuse_same(inputs: &[&Path], out: &Path) -> Result<()> {
    // A folder still to be made (a new --out-dir) holds no input.
    let folder = out.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !folder.is_dir() {
        return Ok(());
    }
    Outputs::plan(&[("--out", out)], inputs).map(drop)
}

/// Writes `w` to `out` (`.ptm`, `.rti`) or `out_dir` (relight layout),
/// returning it as it reads back (a JPEG `.ptm` or the layout's planes are
/// lossy).
fn write_texture(w: Written, o: &OutArgs, dir: Option<&Path>) -> Result<Written> {
    match (&w, dir) {
        (Written::Layout(t), Some(d)) => {
            std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
            let files = relight_layout(t, o.jpeg_quality.unwrap_or(95))
                .with_context(|| format!("writing {}", d.display()))?;
            // info.json and its planes as one set: all or none.
            let paths: Vec<PathBuf> = files.iter().map(|(name, _)| d.join(name)).collect();
            let planned: Vec<(&str, &Path)> = paths.iter().map(|p| ("--out-dir", p.as_path())).collect();
            let mut outputs = Outputs::plan(&planned, &[])?;
            for (p, (_, bytes)) in paths.iter().zip(&files) {
                outputs.bytes(p, bytes)?;
            }
            outputs.commit()?;
            let back = RelightableTexture::open(d)
                .with_context(|| format!("reading back {}", d.display()))?;
            Ok(Written::Layout(back))
        }
        (Written::Ptm(p), None) => {
            let out = o.out.as_deref().unwrap_or(Path::new("out.ptm"));
            let bytes = match o.jpeg_quality {
                Some(quality) => p.to_jpeg_bytes(&PtmJpegOptions {
                    quality,
                    max_error: None,
                })?,
                None => p.to_bytes()?,
            };
            write_output(out, &bytes)?;
            Ok(Written::Ptm(Ptm::from_bytes(&bytes, out)?))
        }
        (Written::Rti(r), None) => {
            write_output(
                o.out.as_deref().unwrap_or(Path::new("out.rti")),
                &r.to_bytes()?,
            )?;
            Ok(w)
        }
        _ => bail!("internal: output kind and destination disagree"),
    }
}

/// The destination: `.ptm`, `.rti`, or a relight folder.
enum Target {
    Ptm,
    Rti,
    Layout(PathBuf),
}

fn target(o: &OutArgs) -> Result<Target> {
    if let Some(d) = &o.out_dir {
        return Ok(Target::Layout(d.clone()));
    }
    let out = o.out.as_ref().context("--out or --out-dir is required")?;
    Ok(match ext(out).as_deref() {
        Some("ptm") => Target::Ptm,
        Some("rti") => Target::Rti,
        Some("json") => Target::Layout(
            out.parent()
                .map(Path::to_path_buf)
                .unwrap_or_else(|| ".".into()),
        ),
        _ => Target::Layout(out.clone()),
    })
}

fn fit(lp: &Path, basis: BasisArg, order: u32, o: &OutArgs) -> Result<()> {
    let limits = crate::relight::limits()?;
    let tgt = target(o)?;
    match (&tgt, basis) {
        (Target::Rti, BasisArg::Ptm) => {
            bail!("--basis ptm is written as .ptm (or --out-dir), not .rti")
        }
        (Target::Ptm, BasisArg::Hsh) => {
            bail!("--basis hsh is written as .rti (or --out-dir), not .ptm")
        }
        (Target::Layout(d), _) if o.out.is_some() && o.out_dir.is_none() => {
            bail!(
                "{}: --out takes .ptm or .rti; give a folder as --out-dir",
                d.display()
            )
        }
        (Target::Layout(_), BasisArg::Hsh) if order != 3 => bail!(
            "the relight layout holds HSH of order 3 only (asked: {order}); write an .rti instead"
        ),
        (_, BasisArg::Hsh) if o.lrgb => {
            bail!("HSH is fitted per channel (RGB); --lrgb applies to --basis ptm")
        }
        _ => {}
    }
    let dest_file = match &tgt {
        Target::Layout(d) => d.join("info.json"),
        _ => o.out.clone().unwrap_or_default(),
    };
    refuse_same(&[lp], &dest_file)?;
    let entries = read_lp_with(lp, &limits).with_context(|| format!("{}", lp.display()))?;
    print_notes(&entries);
    // Checked again with the photographs the .lp names, before reading them.
    let photos: Vec<&Path> = std::iter::once(lp).chain(entries.iter().map(|e| e.image.as_path())).collect();
    refuse_same(&photos, &dest_file)?;
    let images = read_photographs(lp, &entries, &limits)
        .with_context(|| format!("photographs of {}", lp.display()))?;
    let lights: Vec<[f32; 3]> = entries.iter().map(|e| e.light).collect();
    let color = if o.rgb { PtmColor::Rgb } else { PtmColor::Lrgb };
    let fitted = match basis {
        BasisArg::Ptm => Written::Ptm(
            fit_ptm(&lights, &images, color)
                .with_context(|| format!("fitting {}", lp.display()))?,
        ),
        BasisArg::Hsh => Written::Rti(
            fit_hsh(&lights, &images, order)
                .with_context(|| format!("fitting {}", lp.display()))?,
        ),
    };
    let (written, dest) = match &tgt {
        Target::Layout(d) => (
            write_texture(Written::Layout(fitted.texture()?), o, Some(d))?,
            d.clone(),
        ),
        _ => (
            write_texture(fitted, o, None)?,
            o.out.clone().unwrap_or_default(),
        ),
    };
    // How well the texture reproduces the photographs (8-bit levels).
    let t = written.texture()?;
    let (mut se, mut n) = (0f64, 0u64);
    for (img, l) in images.iter().zip(&lights) {
        if l[2] < 0.0 {
            continue;
        }
        for (x, y, p) in img.enumerate_pixels() {
            let c = t.evaluate(x, y, *l);
            for (ci, pi) in c.iter().zip(p.0) {
                let d = 255.0 * (*ci as f64 - pi.clamp(0.0, 1.0) as f64);
                se += d * d;
                n += 1;
            }
        }
    }
    if n == 0 {
        bail!("no photograph lit from above the surface");
    }
    outln!(
        "wrote {} ({}, fitted to {} photographs; RMS difference from them {:.2} levels of 255)",
        dest.display(),
        written.describe(),
        images.len(),
        (se / n as f64).sqrt()
    );
    Ok(())
}

fn convert(input: &Path, order: Option<u32>, o: &OutArgs) -> Result<()> {
    let limits = crate::relight::limits()?;
    let tgt = target(o)?;
    let dest = match &tgt {
        Target::Layout(d) => d.clone(),
        _ => o.out.clone().unwrap_or_default(),
    };
    refuse_same(&[input], &dest)?;
    if let Target::Layout(d) = &tgt {
        refuse_same(&[input], &d.join("info.json"))?;
    }
    let src = RelightableTexture::open_with(input, &limits)
        .with_context(|| format!("{}", input.display()))?;
    let in_ext = ext(input);
    let color = match (o.rgb, o.lrgb, src.color_model()) {
        (true, _, _) => PtmColor::Rgb,
        (_, true, _) => PtmColor::Lrgb,
        (_, _, ColorModel::Rgb) => PtmColor::Rgb,
        (_, _, ColorModel::Lrgb) => PtmColor::Lrgb,
    };
    let same_colour = (color == PtmColor::Rgb) == (src.color_model() == ColorModel::Rgb);
    // (the texture to write, how it relates to the input)
    let (w, how) = match &tgt {
        Target::Ptm if in_ext.as_deref() == Some("ptm") && same_colour => (
            Written::Ptm(Ptm::read_with(input, &limits)?),
            "exact (the coefficients copied)",
        ),
        Target::Ptm => {
            let how = if src.basis() == Basis::Ptm && same_colour {
                "requantised (same basis)"
            } else {
                "approximating: refitted to the PTM basis under 89 lights"
            };
            (Written::Ptm(refit_ptm(&src, color)?), how)
        }
        Target::Rti => {
            let want = order.or(src.basis().hsh_order()).unwrap_or(3);
            if in_ext.as_deref() == Some("rti") && src.basis().hsh_order() == Some(want) {
                (
                    Written::Rti(Rti::read_with(input, &limits)?),
                    "exact (the coefficients copied)",
                )
            } else {
                let how = match src.basis().hsh_order() {
                    Some(o) if o <= want && src.color_model() == ColorModel::Rgb => {
                        "requantised (the input's HSH terms are a subset)"
                    }
                    _ => "approximating: refitted to the HSH basis under 89 lights",
                };
                (Written::Rti(refit_hsh(&src, want)?), how)
            }
        }
        Target::Layout(_) => match src.basis() {
            Basis::Ptm | Basis::Hsh if same_colour => (
                Written::Layout(src.clone()),
                "requantised into JPEG planes (same basis)",
            ),
            Basis::Ptm => (
                Written::Layout(RelightableTexture::from_ptm(&refit_ptm(&src, color)?)?),
                "approximating: colour model changed by refitting",
            ),
            _ => (
                Written::Layout(RelightableTexture::from_rti(&refit_hsh(&src, 3)?)?),
                "approximating: refitted to order-3 HSH (the layout's only order)",
            ),
        },
    };
    let dir = match &tgt {
        Target::Layout(d) => Some(d.as_path()),
        _ => None,
    };
    let written = write_texture(w, o, dir)?;
    let (rms, max) = relit_difference(&src, &written.texture()?, &check_lights())?;
    let jpeg = match (&tgt, o.jpeg_quality) {
        (Target::Ptm, Some(q)) => format!(", then JPEG-compressed at quality {q}"),
        _ => String::new(),
    };
    outln!(
        "wrote {} ({}): {how}{jpeg}",
        dest.display(),
        written.describe()
    );
    outln!("relit under {} check lights, it differs from the input by RMS {rms:.2}, at most {max:.0} levels of 255", check_lights().len());
    Ok(())
}
