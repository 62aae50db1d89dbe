//! Helpers shared by the glTF test files (`roundtrip.rs`, `mikktspace_ref.rs`).
#![allow(dead_code)]

use std::path::PathBuf;
use std::process::Command;

pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_texspace"))
}

/// `$TEXSPACE_SHARED/data/meshes/REL` (else `<workspace>/../shared`); `None` with a reason.
pub fn shared_mesh(rel: &str) -> Option<PathBuf> {
    let dir = match std::env::var_os("TEXSPACE_SHARED") {
        Some(d) => PathBuf::from(d),
        None => PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared"),
    };
    let p = dir.join("data/meshes").join(rel);
    if p.is_file() {
        Some(p)
    } else {
        eprintln!("SKIP: {} is missing (shared test data; set TEXSPACE_SHARED)", p.display());
        None
    }
}

/// Runs `cmd`, which must succeed; returns its stderr.
pub fn ok(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "{cmd:?} failed: {err}");
    err
}

/// Node and the npm package `spec` (installed once under the target dir);
/// the package's folder, or `None` with a printed reason (`what` did not run).
pub fn npm_package(name: &str, spec: &str, what: &str) -> Option<PathBuf> {
    if Command::new("node").arg("--version").output().map(|o| !o.status.success()).unwrap_or(true) {
        eprintln!("SKIP: node is not available; {what} did not run");
        return None;
    }
    let prefix = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}-npm"));
    let pkg = prefix.join("node_modules").join(name);
    if !pkg.join("package.json").is_file() {
        let status = Command::new("npm").args(["install", "--no-audit", "--no-fund", "--prefix"]).arg(&prefix).arg(spec).status();
        if !matches!(status, Ok(s) if s.success()) || !pkg.join("package.json").is_file() {
            eprintln!("SKIP: could not install the {spec} npm package ({status:?}); {what} did not run");
            return None;
        }
    }
    Some(pkg)
}
