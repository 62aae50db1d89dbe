//! The `texspace` command.

#[macro_use]
mod output;
mod bench;
mod bench_vertex;
mod counts;
mod demo;
mod frames;
mod gltf_tangents;
mod mesh_frames;
mod npy;
#[cfg(test)]
mod npy_fuzz;
mod plot;
mod procedural;
mod publish;
mod ranks;
mod relight;
mod relight_camera;
mod relight_normal;
mod stats;
mod texture_cmd;

use clap::{Parser, Subcommand};

/// Texture-space frames (HPL-1999-103): the transformation between a mesh's
/// positional space and its texture space, triangle by triangle.
#[derive(Parser, Debug)]
#[command(name = "texspace", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Per-triangle or per-vertex matrices M (or B) and texture-space light directions, from a mesh file (glTF, OBJ, PLY) or .npy arrays; .npy or glTF out.
    Frames(frames::FramesArgs),
    /// What a mesh's UV layout does: degenerate, mirrored and isotropic triangles, anisotropy and b/a, seams; text, JSON or pictures.
    Stats(stats::StatsArgs),
    /// Run the pipeline on a built-in procedural mesh and print what it finds.
    Demo(demo::DemoArgs),
    /// Render a mesh with a relightable texture (.ptm, .rti, relight/OpenLIME, or a .lp photograph set), the light carried into texture space by M.
    Relight(relight::RelightArgs),
    /// Relightable textures (.ptm, .rti, relight/OpenLIME): `info`, `fit` from a photograph set, `convert` (alias: `ptm`).
    #[command(alias = "ptm")]
    Texture(texture_cmd::TextureArgs),
    /// A self-contained static web page that relights a mesh with a texture (the viewer, the mesh as .glb, the texture).
    Publish(publish::PublishArgs),
    /// Measure the batch engine against the copy floor and the peers (see BENCHMARKS.md).
    Bench(bench::BenchArgs),
}

fn main() -> std::process::ExitCode {
    output::install_signal_cleanup();
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Frames(a) => frames::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Stats(a) => stats::run(a),
        Command::Relight(a) => relight::run(a),
        Command::Texture(a) => texture_cmd::run(a),
        Command::Publish(a) => publish::run(a),
        Command::Bench(a) => bench::run(a),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            // Text from a file may sit in the message: never print raw bytes.
            eprintln!("error: {}", output::sanitize(&format!("{e:#}"), 2000));
            std::process::ExitCode::FAILURE
        }
    }
}
