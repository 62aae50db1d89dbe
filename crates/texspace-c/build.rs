//! Gives the shared library an ELF SONAME, `libtexspace.so.MAJOR.MINOR`
//! while the version is 0.x (a 0.x minor release may break the ABI), then
//! `libtexspace.so.MAJOR`. `install.sh` installs the file under that name
//! with the `libtexspace.so` link beside it.

fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let major = std::env::var("CARGO_PKG_VERSION_MAJOR").unwrap_or_default();
    let minor = std::env::var("CARGO_PKG_VERSION_MINOR").unwrap_or_default();
    if matches!(os.as_str(), "linux" | "android" | "freebsd" | "netbsd" | "openbsd" | "dragonfly") {
        let soname = if major == "0" {
            format!("libtexspace.so.{major}.{minor}")
        } else {
            format!("libtexspace.so.{major}")
        };
        println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,{soname}");
    }
    println!("cargo:rerun-if-changed=build.rs");
}
