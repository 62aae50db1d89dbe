//! `texspace publish MESH --texture T --out DIR`: a self-contained static
//! folder that relights the mesh in a browser — the built viewer
//! (`web/viewer/dist`: `index.html` and `assets/`, its JavaScript and
//! wasm), the mesh as `object.glb` (positions, normals, texture
//! coordinates), the texture in a layout the viewer reads, and the page's
//! settings in `index.html`. Nothing is fetched from elsewhere at run time;
//! every path in it is relative, so any static file server (or a sub-folder
//! of a site) serves it.
//!
//! The texture: a relight/OpenLIME layout is copied (its `info.json` and
//! planes); a JPEG-compressed `.ptm` is copied as it is (already small); an
//! uncompressed `.ptm` or an order-3 HSH `.rti` becomes a relight layout
//! (JPEG planes, `--quality`; the difference is measured and reported); an
//! HSH `.rti` of order 2 or 4 (which the layout cannot hold) is copied.
//!
//! The built viewer is found at `--viewer DIR`, else `$TEXSPACE_VIEWER_DIR`,
//! else `web/viewer/dist` of the source tree the binary was built from
//! (`npm --prefix web/viewer run build` makes it); without one the command
//! says how to make it. Every file goes through [`Outputs`]: checked before
//! anything is written, temporary files renamed into place all together.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use texspace_mesh::{ExtraAttributes, Format};
use texspace_rti::{check_lights, relight_layout, relit_difference, Basis, ColorModel, Limits, Ptm, PtmFormat, RelightableTexture, Rti};

use crate::output::Outputs;

#[derive(clap::Args, Debug)]
pub struct PublishArgs {
    /// The mesh: glTF (.gltf, .glb; node transforms applied), OBJ or PLY, with texture coordinates.
    pub mesh: PathBuf,
    /// The relightable texture: .ptm (any HP variant), HSH .rti, or a relight/OpenLIME folder (or its info.json).
    #[arg(long)]
    pub texture: PathBuf,
    /// The folder to write (made when missing; an existing one must be empty, unless --overwrite).
    #[arg(long)]
    pub out: PathBuf,
    /// The page's title (default: the mesh's file name).
    #[arg(long)]
    pub title: Option<String>,
    /// Write into an existing folder that is not empty: texspace's files are replaced, other files left as they are.
    #[arg(long)]
    pub overwrite: bool,
    /// JPEG quality (1-100) of the planes written when the texture is converted to the relight layout.
    #[arg(long, default_value_t = 90, value_parser = clap::value_parser!(u8).range(1..=100))]
    pub quality: u8,
    /// The built viewer (web/viewer/dist); default: $TEXSPACE_VIEWER_DIR, else the source tree's web/viewer/dist.
    #[arg(long)]
    pub viewer: Option<PathBuf>,
}

/// Where the source tree's built viewer is.
const SOURCE_VIEWER: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../web/viewer/dist");

/// How the built viewer is made, for messages.
const BUILD_HINT: &str = "build it with `npm --prefix web/viewer ci && npm --prefix web/viewer run build` (Node 20+, rustup's wasm32-unknown-unknown target), or name a built copy with --viewer DIR or TEXSPACE_VIEWER_DIR";

/// Files to write: (path relative to the published folder, bytes).
type Files = Vec<(PathBuf, Vec<u8>)>;

/// The built viewer's folder and files (index.html first).
fn viewer_files(args: &PublishArgs) -> Result<(PathBuf, Files)> {
    let (dir, how) = match (&args.viewer, std::env::var_os("TEXSPACE_VIEWER_DIR")) {
        (Some(d), _) => (d.clone(), "--viewer"),
        (None, Some(d)) if !d.is_empty() => (PathBuf::from(d), "TEXSPACE_VIEWER_DIR"),
        _ => (PathBuf::from(SOURCE_VIEWER), "the source tree's"),
    };
    let index = dir.join("index.html");
    let html = std::fs::read_to_string(&index).map_err(|e| anyhow::anyhow!("the built viewer ({how} {}) has no readable index.html ({e}): {BUILD_HINT}", dir.display()))?;
    if !html.contains("texspace viewer") || !html.contains("assets/") {
        bail!("{}: not a build of the texspace viewer (web/viewer): {BUILD_HINT}", index.display());
    }
    let mut files = vec![(PathBuf::from("index.html"), html.into_bytes())];
    let assets = dir.join("assets");
    let mut names: Vec<_> = std::fs::read_dir(&assets)
        .with_context(|| format!("the built viewer's {}: {BUILD_HINT}", assets.display()))?
        .collect::<std::io::Result<Vec<_>>>()
        .with_context(|| format!("reading {}", assets.display()))?;
    names.sort_by_key(|e| e.file_name());
    for e in names {
        let name = e.file_name();
        let ft = e.file_type().with_context(|| format!("{}", e.path().display()))?;
        if name.to_string_lossy().starts_with('.') || !ft.is_file() {
            continue;
        }
        let bytes = std::fs::read(e.path()).with_context(|| format!("reading {}", e.path().display()))?;
        files.push((Path::new("assets").join(name), bytes));
    }
    if !files.iter().any(|(p, _)| p.extension().is_some_and(|x| x == "wasm")) {
        bail!("{}: the built viewer has no texture decoders (assets/*.wasm): {BUILD_HINT}", assets.display());
    }
    Ok((dir, files))
}

/// The texture as the published folder holds it.
struct WebTexture {
    files: Files,
    /// What the page loads: a file, or the layout's folder (ending in `/`).
    url: String,
    /// What was done, for the report.
    how: String,
    /// Converted: check the written layout against the input afterwards.
    converted: bool,
}

fn ext_lower(p: &Path) -> Option<String> {
    p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase())
}

fn web_texture(path: &Path, tex: &RelightableTexture, limits: &Limits, quality: u8) -> Result<WebTexture> {
    let layout_dir = if path.is_dir() {
        Some(path.to_path_buf())
    } else if path.file_name().is_some_and(|n| n == "info.json") {
        Some(path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_path_buf())
    } else {
        None
    };
    let t = Path::new("texture");
    if let Some(d) = layout_dir {
        // Read by texspace-rti already (inside its folder, regular files):
        // copy info.json and the planes it holds.
        let nb = tex.basis().len();
        let np = if tex.color_model() == ColorModel::Rgb { 3 * nb } else { nb + 3 };
        let mut files = vec![(t.join("info.json"), std::fs::read(d.join("info.json")).with_context(|| format!("{}", d.join("info.json").display()))?)];
        for j in 0..np.div_ceil(3) {
            let name = format!("plane_{j}.jpg");
            files.push((t.join(&name), std::fs::read(d.join(&name)).with_context(|| format!("{}", d.join(&name).display()))?));
        }
        return Ok(WebTexture { files, url: "texture/".into(), how: "the relight layout, copied".into(), converted: false });
    }
    let bytes = std::fs::read(path).with_context(|| format!("{}", path.display()))?;
    let copy = |name: &str, how: &str| WebTexture { files: vec![(PathBuf::from(name), bytes.clone())], url: name.into(), how: how.into(), converted: false };
    match ext_lower(path).as_deref() {
        Some("rti") => {
            let rti = Rti::from_bytes_with(&bytes, path, limits)?;
            if rti.order != 3 {
                return Ok(copy("texture.rti", &format!("the HSH .rti (order {}), copied: the relight layout holds order 3 only", rti.order)));
            }
        }
        _ => {
            let ptm = Ptm::from_bytes_with(&bytes, path, limits)?;
            if matches!(ptm.format, PtmFormat::JpegRgb | PtmFormat::JpegLrgb) {
                return Ok(copy("texture.ptm", &format!("the {} .ptm, copied (already compressed)", ptm.format.name())));
            }
        }
    }
    debug_assert!(matches!(tex.basis(), Basis::Ptm | Basis::Hsh));
    let files = relight_layout(tex, quality).with_context(|| format!("{}: converting to the relight layout", path.display()))?;
    Ok(WebTexture {
        files: files.into_iter().map(|(n, b)| (t.join(n), b)).collect(),
        url: "texture/".into(),
        how: format!("converted to the relight layout (JPEG planes, quality {quality})"),
        converted: true,
    })
}

/// Text safe inside HTML.
fn html_escape(s: &str) -> String {
    s.chars()
        .filter(|c| !c.is_control())
        .map(|c| match c {
            '&' => "&amp;".to_string(),
            '<' => "&lt;".to_string(),
            '>' => "&gt;".to_string(),
            '"' => "&quot;".to_string(),
            c => c.to_string(),
        })
        .collect()
}

/// The viewer's index.html with the page's title and its settings (read by
/// web/viewer/src/main.js from `#texspace-publish`).
fn page(html: &str, title: &str, mesh_url: &str, texture_url: &str) -> Result<String> {
    let settings = serde_json::json!({ "title": title, "mesh": mesh_url, "texture": texture_url });
    // `<` escaped so that no text closes the script element.
    let json = serde_json::to_string(&settings)?.replace('<', "\\u003c");
    let (Some(t0), Some(t1)) = (html.find("<title>"), html.find("</title>")) else {
        bail!("the built viewer's index.html has no <title>: {BUILD_HINT}");
    };
    let mut out = String::with_capacity(html.len() + json.len() + 200);
    out.push_str(&html[..t0]);
    out.push_str(&format!("<title>{} — relightable (texspace)</title>", html_escape(title)));
    let rest = &html[t1 + "</title>".len()..];
    let Some(h) = rest.find("</head>") else {
        bail!("the built viewer's index.html has no </head>: {BUILD_HINT}");
    };
    out.push_str(&rest[..h]);
    out.push_str(&format!("  <script type=\"application/json\" id=\"texspace-publish\">{json}</script>\n  "));
    out.push_str(&rest[h..]);
    Ok(out)
}

fn kib(n: usize) -> String {
    if n >= 10 << 20 {
        format!("{:.1} MiB", n as f64 / (1u64 << 20) as f64)
    } else {
        format!("{:.0} KiB", (n as f64 / 1024.0).ceil())
    }
}

/// Is the folder missing or empty?
fn empty_or_missing(dir: &Path) -> Result<bool> {
    match std::fs::symlink_metadata(dir) {
        Err(_) => Ok(true),
        Ok(m) if m.is_dir() || (m.file_type().is_symlink() && dir.is_dir()) => Ok(std::fs::read_dir(dir).with_context(|| format!("--out {}", dir.display()))?.next().is_none()),
        Ok(_) => bail!("--out {}: exists and is not a folder; name a folder", dir.display()),
    }
}

pub fn run(args: &PublishArgs) -> Result<()> {
    let out = &args.out;
    // Checked first, before anything is read.
    if !empty_or_missing(out)? && !args.overwrite {
        bail!("--out {}: the folder exists and is not empty; name a new folder, or add --overwrite to replace texspace's files in it (other files are kept)", out.display());
    }
    let parent = out.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !parent.is_dir() {
        bail!("--out {}: the folder {} does not exist", out.display(), parent.display());
    }
    if !args.texture.exists() {
        bail!("--texture {}: no such file or folder", args.texture.display());
    }
    let (viewer_dir, viewer) = viewer_files(args)?;
    // Folders made here are removed again if anything fails.
    let mut made = Vec::new();
    let result = write_folder(args, &viewer_dir, viewer, &mut made);
    if result.is_err() {
        for d in made.iter().rev() {
            let _ = std::fs::remove_dir(d);
        }
    }
    result
}

/// Makes a folder (recorded in `made`) unless it exists.
fn make_dir(d: &Path, made: &mut Vec<PathBuf>) -> Result<()> {
    if !d.exists() {
        std::fs::create_dir(d).with_context(|| format!("--out: cannot make the folder {}", d.display()))?;
        made.push(d.to_path_buf());
    }
    Ok(())
}

fn write_folder(args: &PublishArgs, viewer_dir: &Path, viewer: Files, made: &mut Vec<PathBuf>) -> Result<()> {
    let out = &args.out;
    // The destinations known before the work (the viewer's files and the
    // mesh) are checked first; the texture's, which depend on what it is,
    // when they are written. Nothing lands before the commit.
    make_dir(out, made)?;
    make_dir(&out.join("assets"), made)?;
    let mut paths: Vec<PathBuf> = viewer.iter().map(|(p, _)| out.join(p)).collect();
    paths.push(out.join("object.glb"));
    let planned: Vec<(&str, &Path)> = paths.iter().map(|p| ("--out", p.as_path())).collect();
    let mut inputs: Vec<&Path> = vec![args.mesh.as_path(), args.texture.as_path()];
    let tex_files: Vec<PathBuf> = if args.texture.is_dir() { std::fs::read_dir(&args.texture).map(|r| r.flatten().map(|e| e.path()).collect()).unwrap_or_default() } else { Vec::new() };
    inputs.extend(tex_files.iter().map(PathBuf::as_path));
    let mut outputs = Outputs::plan(&planned, &inputs)?;

    // The mesh, as glTF (V down): OBJ and PLY texture coordinates are V up.
    let loaded = crate::mesh_frames::load(&args.mesh, false, true)?;
    let mut mesh = loaded.mesh;
    if loaded.format != Format::Gltf {
        mesh.flip_v();
    }
    let glb = texspace_mesh::glb_bytes(&mesh, &ExtraAttributes::default()).with_context(|| format!("{}", args.mesh.display()))?;

    let limits = crate::relight::limits()?;
    let tex = RelightableTexture::open_with(&args.texture, &limits).with_context(|| format!("--texture {}", args.texture.display()))?;
    let web = web_texture(&args.texture, &tex, &limits, args.quality)?;

    let title = args.title.clone().unwrap_or_else(|| args.mesh.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "texspace".into()));
    let html = String::from_utf8_lossy(&viewer[0].1).into_owned();
    let index = page(&html, &title, "object.glb", &web.url)?;

    let mut files: Files = vec![(PathBuf::from("index.html"), index.into_bytes())];
    files.extend(viewer.into_iter().skip(1));
    files.push((PathBuf::from("object.glb"), glb));
    let glb_len = files.last().map_or(0, |f| f.1.len());
    let tex_len: usize = web.files.iter().map(|f| f.1.len()).sum();
    files.extend(web.files);
    for (p, bytes) in &files {
        if let Some(d) = p.parent().filter(|d| !d.as_os_str().is_empty()) {
            make_dir(&out.join(d), made)?;
        }
        outputs.bytes(&out.join(p), bytes)?;
    }
    outputs.commit()?;

    let total: usize = files.iter().map(|f| f.1.len()).sum();
    let viewer_len = total - glb_len - tex_len;
    outln!("wrote {} ({} files, {} in all): a relightable page for any static file server", out.display(), files.len(), kib(total));
    outln!("  index.html + assets/: the viewer from {} ({})", viewer_dir.display(), kib(viewer_len));
    outln!("  object.glb: {} ({} triangles, {})", args.mesh.display(), mesh.triangle_count(), kib(glb_len));
    outln!("  {}: {} — {} ({})", web.url, args.texture.display(), web.how, kib(tex_len));
    if web.converted {
        let back = RelightableTexture::open_with(out.join("texture"), &limits).with_context(|| format!("reading back {}", out.join("texture").display()))?;
        let (rms, max) = relit_difference(&tex, &back, &check_lights())?;
        outln!("  relit under {} check lights, the published texture differs from the input by RMS {rms:.2}, at most {max:.0} levels of 255", check_lights().len());
    }
    outln!("try it: python3 -m http.server -d {} 8000, then open http://127.0.0.1:8000/", out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_page_gets_its_title_and_settings_escaped() {
        let html = "<html><head>\n<title>texspace viewer</title>\n<script src=\"./assets/a.js\"></script>\n</head><body></body></html>";
        let p = page(html, "a </script><b> & c", "object.glb", "texture/").unwrap();
        assert!(p.contains("<title>a &lt;/script&gt;&lt;b&gt; &amp; c — relightable (texspace)</title>"), "{p}");
        let start = p.find("id=\"texspace-publish\">").unwrap() + "id=\"texspace-publish\">".len();
        let json = &p[start..start + p[start..].find("</script>").unwrap()];
        let v: serde_json::Value = serde_json::from_str(json).unwrap();
        assert_eq!(v["title"], "a </script><b> & c");
        assert_eq!(v["texture"], "texture/");
        assert!(p.find("texspace-publish").unwrap() < p.find("</head>").unwrap());
    }
}
