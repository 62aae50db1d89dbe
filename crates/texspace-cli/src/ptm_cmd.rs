//! `texspace ptm info` and `texspace ptm fit`.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use std::path::PathBuf;
use texspace_rti::{fit_ptm, photograph_dimensions, read_lp_with, read_photographs, LpEntry, Ptm, PtmColor, RelightableTexture};

/// `texspace ptm`.
#[derive(Args, Debug)]
pub struct PtmArgs {
    #[command(subcommand)]
    pub command: PtmCommand,
}

#[derive(Subcommand, Debug)]
pub enum PtmCommand {
    /// Header facts of a .ptm, a relight/OpenLIME directory (or info.json), or a .lp set.
    Info {
        /// The texture or photograph set.
        path: PathBuf,
    },
    /// Fit a polynomial texture map to a photograph set (.lp) and write it.
    Fit {
        /// The .lp file (a count line, then `image lx ly lz` per photograph).
        lp: PathBuf,
        /// Output .ptm.
        #[arg(long)]
        out: PathBuf,
        /// One polynomial for luminance times a per-texel colour (default).
        #[arg(long, conflicts_with = "rgb")]
        lrgb: bool,
        /// One polynomial per channel.
        #[arg(long)]
        rgb: bool,
    },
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
        outln!("  {i:>3}  ({:>7.4}, {:>7.4}, {:>7.4})  azimuth {az:>6.1}°  elevation {el:>5.1}°", l[0], l[1], l[2]);
    }
}

pub fn run(a: &PtmArgs) -> Result<()> {
    match &a.command {
        PtmCommand::Info { path } => info(path),
        PtmCommand::Fit { lp, out, lrgb: _, rgb } => fit(lp, out, if *rgb { PtmColor::Rgb } else { PtmColor::Lrgb }),
    }
}

/// The notes on how a `.lp` named its photographs, on stderr.
fn print_notes(entries: &[LpEntry]) {
    for n in entries.iter().filter_map(|e| e.note.as_deref()) {
        eprintln!("note: {n}");
    }
}

fn info(path: &std::path::Path) -> Result<()> {
    let limits = crate::relight::limits()?;
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("lp") => {
            let entries = read_lp_with(path, &limits).with_context(|| format!("{}", path.display()))?;
            print_notes(&entries);
            outln!("file: {}", path.display());
            outln!("format: light positions (.lp), {} photographs", entries.len());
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
            outln!("format: {} (PTM 1.2), {:?} colour model", p.format.name(), p.color);
            outln!("size: {}×{}", p.width, p.height);
            outln!("scale: {}", p.scale.map(|s| format!("{s}")).join(" "));
            outln!("bias: {}", p.bias.map(|b| b.to_string()).join(" "));
            if let Some(j) = &p.jpeg {
                outln!("jpeg: quality {}, {} planes, {} bytes compressed", j.quality, j.compressed_sizes.len(), j.compressed_sizes.iter().sum::<u64>());
            }
            outln!("basis: biquadratic lu², lv², lu·lv, lu, lv, 1");
            print_lights(&[]);
        }
        _ => {
            let t = RelightableTexture::open_with(path, &limits).with_context(|| format!("{}", path.display()))?;
            outln!("file: {}", path.display());
            outln!("format: relight/OpenLIME layout, {:?} basis ({} terms), {:?} colour model", t.basis(), t.basis().len(), t.color_model());
            outln!("size: {}×{}", t.width(), t.height());
            print_lights(t.listed_lights());
        }
    }
    Ok(())
}

fn fit(lp: &std::path::Path, out: &std::path::Path, color: PtmColor) -> Result<()> {
    crate::output::Outputs::plan(&[("--out", out)], &[lp])?;
    let limits = crate::relight::limits()?;
    let entries = read_lp_with(lp, &limits).with_context(|| format!("{}", lp.display()))?;
    print_notes(&entries);
    // Checked again with the photographs the .lp names, before reading them.
    let photos: Vec<&std::path::Path> = std::iter::once(lp).chain(entries.iter().map(|e| e.image.as_path())).collect();
    let mut outputs = crate::output::Outputs::plan(&[("--out", out)], &photos)?;
    let images = read_photographs(lp, &entries, &limits).with_context(|| format!("photographs of {}", lp.display()))?;
    let lights: Vec<[f32; 3]> = entries.iter().map(|e| e.light).collect();
    let ptm = fit_ptm(&lights, &images, color).with_context(|| format!("fitting {}", lp.display()))?;
    let bytes = ptm.to_bytes().with_context(|| format!("writing {}", out.display()))?;
    outputs.bytes(out, &bytes)?;
    outputs.commit()?;
    // How well the polynomial reproduces the photographs (8-bit levels).
    let t = RelightableTexture::from_ptm(&ptm)?;
    let (mut se, mut n) = (0f64, 0u64);
    for (img, l) in images.iter().zip(&lights) {
        if l[2] < 0.0 {
            continue;
        }
        for (x, y, p) in img.enumerate_pixels() {
            let c = t.evaluate(x, y, *l);
            for i in 0..3 {
                let d = 255.0 * (c[i] as f64 - p.0[i].clamp(0.0, 1.0) as f64);
                se += d * d;
                n += 1;
            }
        }
    }
    if n == 0 {
        bail!("no photograph lit from above the surface");
    }
    outln!(
        "wrote {} ({}, {}×{}, fitted to {} photographs; RMS difference from them {:.2} levels of 255)",
        out.display(),
        ptm.format.name(),
        ptm.width,
        ptm.height,
        images.len(),
        (se / n as f64).sqrt()
    );
    Ok(())
}
