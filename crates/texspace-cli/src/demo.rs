//! `texspace demo`: the whole pipeline on a built-in mesh, no files needed.

use crate::frames::describe;
use crate::output::Outputs;
use crate::procedural::{curved_tile, light_dome, relief, relief_photo, uv_sphere};
use anyhow::Result;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use texspace::batch;
use texspace::{BatchOptions, MeshView, NormalScale, Status, ISOTROPY_TOLERANCE};

/// `texspace demo`.
#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Directory for the outputs.
    #[arg(long, default_value = "texspace-demo")]
    pub out_dir: PathBuf,
    /// Quads around the sphere (triangles = 2 · lon · lat).
    #[arg(long, default_value_t = 400)]
    pub lon: usize,
    /// Quads from pole to pole.
    #[arg(long, default_value_t = 250)]
    pub lat: usize,
    /// Size WxH of each contact-sheet cell.
    #[arg(long, default_value = "300x140", value_parser = crate::relight::parse_size)]
    pub cell: (u32, u32),
    /// Texels per side of the built-in relightable texture.
    #[arg(long, default_value_t = 128)]
    pub texels: usize,
    /// Supersampling per axis for the contact sheet.
    #[arg(long, default_value_t = 2)]
    pub samples: u32,
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

/// Run the demo.
pub fn run(args: &DemoArgs) -> Result<()> {
    // Every output checked (and its folder made) before any work; all four
    // land together at the end.
    std::fs::create_dir_all(&args.out_dir).map_err(|e| anyhow::anyhow!("--out-dir {}: cannot create the folder: {e}", args.out_dir.display()))?;
    let names = ["frames.npy", "status.npy", "demo-contact-sheet.png", "demo-normal-map.png"].map(|n| args.out_dir.join(n));
    let mut out = Outputs::plan(&names.iter().map(|p| ("--out-dir", p.as_path())).collect::<Vec<_>>(), &[])?;
    let mesh = uv_sphere(args.lon.max(3), args.lat.max(2));
    let view = MeshView { positions: &mesh.positions, uvs: &mesh.uvs, indices: Some(&mesh.indices) };
    let t = mesh.indices.len();
    outln!("texspace demo: a UV sphere, {} vertices, {t} triangles", mesh.positions.len());
    outln!("  layout: s mirrored on the western half; anisotropy grows toward the poles; the pole quads collapse to degenerate triangles\n");

    let start = Instant::now();
    let mut frames = vec![[[0f32; 3]; 3]; t];
    let mut status = vec![Status::OK; t];
    let summary = batch::frames(&view, &BatchOptions::default(), &mut frames, &mut status)?;
    let took = start.elapsed();
    outln!("frames (f32, estimate rule, all threads): {:.2} ms, {:.1} ns/triangle", took.as_secs_f64() * 1e3, took.as_secs_f64() * 1e9 / t as f64);
    outln!("  {}\n", describe(&summary, "f32"));

    let analysis = batch::analyze_all(&view, ISOTROPY_TOLERANCE, None)?;
    let ok: Vec<_> = analysis.iter().filter(|a| a.status.is_ok()).collect();
    let iso = ok.iter().filter(|a| a.isotropic).count();
    outln!("{:<22}{:>12}", "triangles", t);
    outln!("{:<22}{:>12}", "degenerate", summary.degenerate());
    outln!("{:<22}{:>12}", "mirrored", summary.mirrored);
    outln!("{:<22}{:>11.3}%", "isotropic", 100.0 * iso as f64 / ok.len().max(1) as f64);
    let mut an: Vec<f64> = ok.iter().map(|a| a.anisotropy as f64).collect();
    an.sort_by(f64::total_cmp);
    outln!("\n{:<14}{:>10}{:>10}{:>10}{:>10}{:>10}", "", "p1", "p10", "p50", "p90", "p99");
    let row = |name: &str, mut v: Vec<f64>| {
        v.sort_by(f64::total_cmp);
        outln!(
            "{:<14}{:>10.4}{:>10.4}{:>10.4}{:>10.4}{:>10.4}",
            name,
            percentile(&v, 0.01),
            percentile(&v, 0.10),
            percentile(&v, 0.50),
            percentile(&v, 0.90),
            percentile(&v, 0.99)
        );
    };
    row("anisotropy", an);
    outln!("b/a by rule:");
    for rule in NormalScale::NAMED {
        row(&format!("  {}", rule.name()), ok.iter().map(|a| a.normal_scales.get(rule) as f64).collect());
    }

    let (fpath, spath) = (&names[0], &names[1]);
    let flat: Vec<f32> = frames.iter().flatten().flatten().copied().collect();
    out.npy(fpath, &[t as u64, 3, 3], &flat)?;
    out.npy(spath, &[t as u64], &status.iter().map(|s| s.0).collect::<Vec<u8>>())?;
    outln!("\n{} ((T, 3, 3) float32 row-major M) and {} ((T,) uint8 status)", fpath.display(), spath.display());
    relight_demo(args, &mut out, &names[2], &names[3])?;
    out.commit()?;
    outln!("wrote the four files above into {}", args.out_dir.display());
    Ok(())
}

/// Rows of the contact sheet: light azimuth (from +x, the tile's u axis,
/// towards +y) and elevation, degrees.
const DEMO_LIGHTS: [(f32, f32); 4] = [(0.0, 20.0), (90.0, 20.0), (210.0, 35.0), (60.0, 60.0)];

/// The light-dependent half of the demo: a procedural relightable texture,
/// relit on a strongly anisotropic tile under each normal-scale rule and a
/// naive orthonormal frame, written as a labelled contact sheet.
fn relight_demo(args: &DemoArgs, out: &mut Outputs, path: &std::path::Path, path2: &std::path::Path) -> Result<()> {
    use texspace_render::{render, sheet, Camera, FrameSource, Light, Mesh, RenderOptions, Scene, Shader};
    let start = Instant::now();
    let n = args.texels.max(8);
    let heights = relief(n);
    let lights = light_dome(40);
    let photos: Vec<image::Rgb32FImage> = lights
        .iter()
        .map(|l| {
            let px = relief_photo(&heights, n, *l);
            image::Rgb32FImage::from_fn(n as u32, n as u32, |x, y| image::Rgb(px[y as usize * n + x as usize]))
        })
        .collect();
    let ptm = texspace_rti::fit_ptm(&lights, &photos, texspace_rti::PtmColor::Lrgb)?;
    let tex = texspace_rti::RelightableTexture::from_ptm(&ptm)?;
    outln!(
        "\nrelightable texture: a {n}×{n} relief of bosses, pits and a ridge, photographed (Lambert + cast shadows) under {} dome lights and fitted to an LRGB PTM ({:.0} ms)",
        lights.len(),
        start.elapsed().as_secs_f64() * 1e3
    );

    let tile = curved_tile(48, 24);
    let mesh = Mesh { positions: tile.positions, uvs: tile.uvs, indices: tile.indices };
    let grid = tex.texel_grid();
    let scaled: Vec<[f32; 2]> = mesh.uvs.iter().map(|c| [c[0] * grid[0], c[1] * grid[1]]).collect();
    let view = MeshView { positions: &mesh.positions, uvs: &scaled, indices: Some(&mesh.indices) };
    let an = batch::analyze_all(&view, ISOTROPY_TOLERANCE, None)?;
    let mean = |f: &dyn Fn(&texspace::TriangleAnalysis<f32>) -> f32| an.iter().map(|a| f(a) as f64).sum::<f64>() / an.len() as f64;
    outln!(
        "mapped onto a bent tile ({} triangles), texture stretched {:.2}× more along u than along v (mean anisotropy)",
        mesh.indices.len(),
        mean(&|a| a.anisotropy)
    );

    let camera = Camera::perspective([0.2, -1.75, 2.75], [0.0, 0.03, -0.1], [0.0, 0.0, 1.0], 30.0);
    let columns: [(&str, FrameSource, NormalScale); 4] = [
        ("LOWER", FrameSource::PerTriangle, NormalScale::Lower),
        ("ESTIMATE", FrameSource::PerTriangle, NormalScale::Estimate),
        ("UPPER", FrameSource::PerTriangle, NormalScale::Upper),
        ("ORTHONORMAL", FrameSource::Orthonormal, NormalScale::Estimate),
    ];
    let (cw, ch) = args.cell;
    let mut cells = Vec::new();
    // Per column: sum of mean elevation, brightness, dark fraction, |difference from estimate|.
    let mut stats = [[0f64; 4]; 4];
    let mut row_labels = Vec::new();
    for (az, el) in DEMO_LIGHTS {
        let (a, e) = (az.to_radians(), el.to_radians());
        let light = Light::Directional([e.cos() * a.cos(), e.cos() * a.sin(), e.sin()]);
        row_labels.push(format!("AZ {az:.0} EL {el:.0}"));
        let mut renders = Vec::new();
        for (_, frames, rule) in columns {
            let opts = RenderOptions {
                frame: texspace::FrameOptions { rule, ..Default::default() },
                frames,
                samples: args.samples.max(1),
                background: [0.09, 0.09, 0.10],
                ..Default::default()
            };
            renders.push(render(&Scene { mesh: &mesh, camera, light, shader: &tex }, cw, ch, &opts)?);
        }
        let lum = |c: &[f32; 3]| 0.2126 * c[0] as f64 + 0.7152 * c[1] as f64 + 0.0722 * c[2] as f64;
        for (k, r) in renders.iter().enumerate() {
            let cov: Vec<usize> = (0..r.coverage.len()).filter(|&i| r.coverage[i] == 1.0).collect();
            let m = cov.len().max(1) as f64;
            stats[k][0] += cov.iter().map(|&i| (r.light_w[i] as f64).clamp(-1.0, 1.0).asin().to_degrees()).sum::<f64>() / m;
            stats[k][1] += cov.iter().map(|&i| 255.0 * lum(&r.color[i])).sum::<f64>() / m;
            stats[k][2] += 100.0 * cov.iter().filter(|&&i| lum(&r.color[i]) < 0.15).count() as f64 / m;
            stats[k][3] += cov.iter().map(|&i| 255.0 * (lum(&r.color[i]) - lum(&renders[1].color[i])).abs()).sum::<f64>() / m;
            cells.push(r.to_rgb8());
        }
    }
    let rows = DEMO_LIGHTS.len() as f64;
    outln!("\nrelit under {} lights (means over the tile's pixels and the lights):", DEMO_LIGHTS.len());
    outln!("{:<14}{:>9}{:>14}{:>12}{:>9}{:>15}", "frame", "b/a", "light elev.", "brightness", "dark", "|Δ| estimate");
    for (k, (name, frames, rule)) in columns.iter().enumerate() {
        let ba = if *frames == FrameSource::Orthonormal { "rotation".to_string() } else { format!("{:.2}", n as f64 * mean(&|a| a.normal_scales.get(*rule))) };
        let s = stats[k].map(|x| x / rows);
        outln!("{:<14}{:>9}{:>13.1}°{:>12.1}{:>8.1}%{:>15.1}", name.to_lowercase(), ba, s[0], s[1], s[2], s[3]);
    }
    outln!("  (b/a: world units per unit of texture coordinate; light elev.: the texture-space light's angle above the surface;");
    outln!("   brightness 0-255; dark: pixels below 15% luminance, the bumps' shadows; |Δ|: mean difference from estimate)");
    outln!("  lower b/a lowers the texture-space light (longer, darker shadows), upper raises it; the orthonormal frame");
    outln!("  ignores the stretch, so the light's angle to the surface is the world one whatever the layout.");

    let sheet_img = sheet::contact_sheet(
        &cells,
        columns.len(),
        &columns.iter().map(|c| c.0.to_string()).collect::<Vec<_>>(),
        &row_labels,
        "PTM RELIT ON A TILE STRETCHED ALONG U: NORMAL-SCALE RULES VS A NAIVE ORTHONORMAL FRAME",
    );
    out.write_path(path, |tmp| sheet::save_png(&sheet_img, tmp).map_err(|e| anyhow::anyhow!("writing {e}")))?;
    outln!("\n{} (rows: light directions; columns: lower / estimate / upper / orthonormal)", path.display());

    // The same relief as an ordinary texture plus a tangent-space normal map,
    // lit through M, through B and through the orthonormal TBN frame.
    let albedo = image::Rgb32FImage::from_fn(n as u32, n as u32, |x, y| image::Rgb(crate::procedural::relief_albedo(n, x as usize, y as usize)));
    let nm = texspace_render::NormalMapped { albedo, normals: texspace_render::NormalMapped::normals_from_heights(&heights, n as u32, n as u32), ambient: 0.06 };
    let frames3: [(&str, FrameSource, texspace::Mode); 3] = [
        ("M (DIRECTION)", FrameSource::PerTriangle, texspace::Mode::Direction),
        ("B (VECTOR)", FrameSource::PerTriangle, texspace::Mode::Vector),
        ("ORTHONORMAL TBN", FrameSource::Orthonormal, texspace::Mode::Direction),
    ];
    let mut cells = Vec::new();
    let mut means = [[0f64; 3]; 2];
    for (li, (az, el)) in DEMO_LIGHTS[..2].iter().enumerate() {
        let (a, e) = (az.to_radians(), el.to_radians());
        let light = Light::Directional([e.cos() * a.cos(), e.cos() * a.sin(), e.sin()]);
        for (k, (_, frames, mode)) in frames3.iter().enumerate() {
            let opts = RenderOptions {
                frame: texspace::FrameOptions { mode: *mode, ..Default::default() },
                frames: *frames,
                samples: args.samples.max(1),
                background: [0.09, 0.09, 0.10],
                ..Default::default()
            };
            let r = render(&Scene { mesh: &mesh, camera, light, shader: &nm }, cw, ch, &opts)?;
            let cov: Vec<usize> = (0..r.coverage.len()).filter(|&i| r.coverage[i] == 1.0).collect();
            means[li][k] = cov.iter().map(|&i| (r.light_w[i] as f64).clamp(-1.0, 1.0).asin().to_degrees()).sum::<f64>() / cov.len().max(1) as f64;
            cells.push(r.to_rgb8());
        }
    }
    outln!("\nnormal map lit through each frame: mean texture-space light elevation");
    for (li, (az, el)) in DEMO_LIGHTS[..2].iter().enumerate() {
        let m = means[li];
        outln!("  light az {az:>3.0}° el {el:.0}°:  M {:>5.1}°   B {:>5.1}°   orthonormal {:>5.1}°", m[0], m[1], m[2]);
    }
    outln!("  along the stretched axis (az 0) M lowers the light and B raises it; across it, the reverse;");
    outln!("  the orthonormal frame keeps the world angle (on the tile's curve, also the bend)");
    let nm_sheet = sheet::contact_sheet(
        &cells,
        3,
        &frames3.iter().map(|c| c.0.to_string()).collect::<Vec<_>>(),
        &DEMO_LIGHTS[..2].iter().map(|(a, e)| format!("AZ {a:.0} EL {e:.0}")).collect::<Vec<_>>(),
        "NORMAL MAP ON THE STRETCHED TILE, LIT THROUGH M, B AND A TBN FRAME",
    );
    out.write_path(path2, |tmp| sheet::save_png(&nm_sheet, tmp).map_err(|e| anyhow::anyhow!("writing {e}")))?;
    outln!("{} in {:.2} s", path2.display(), start.elapsed().as_secs_f64());
    Ok(())
}
