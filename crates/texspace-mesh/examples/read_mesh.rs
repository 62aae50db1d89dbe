//! Reads a mesh file and prints its counts: the "read the mesh alone"
//! baseline of the whole-file benchmarks (`bench/gltf/run.sh`).
//!
//!     cargo run --release -p texspace-mesh --example read_mesh -- MESH

fn main() {
    let Some(path) = std::env::args_os().nth(1) else {
        eprintln!("usage: read_mesh MESH");
        std::process::exit(2);
    };
    match texspace_mesh::read_mesh(std::path::Path::new(&path), &texspace_mesh::ReadOptions::default()) {
        Ok(m) => println!("{} vertices, {} triangles", m.vertex_count(), m.triangle_count()),
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    }
}
