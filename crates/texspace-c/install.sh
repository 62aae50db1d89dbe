#!/usr/bin/env bash
# Installs texspace as a C library:
#
#   crates/texspace-c/install.sh PREFIX
#
# builds the crate in release mode and installs
#   PREFIX/include/texspace.h
#   PREFIX/lib/libtexspace.a
#   PREFIX/lib/libtexspace.so.X.Y.Z, its SONAME link and libtexspace.so
#   PREFIX/lib/pkgconfig/texspace.pc                 (pkg-config --cflags --libs texspace)
#   PREFIX/lib/cmake/texspace/texspaceConfig.cmake   (find_package(texspace): texspace::texspace,
#   PREFIX/lib/cmake/texspace/texspaceConfigVersion.cmake             texspace::texspace_static)
# ELF platforms (Linux, the BSDs) only. Honours CARGO_TARGET_DIR.
set -euo pipefail
if [ $# -ne 1 ] || [ -z "$1" ]; then
  echo "usage: $0 PREFIX" >&2
  exit 2
fi
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
mkdir -p "$1"
prefix=$(cd "$1" && pwd)

cargo build --release --locked -p texspace-c --manifest-path "$root/Cargo.toml"
target=${CARGO_TARGET_DIR:-$root/target}/release

# The version of the header (a unit test keeps it equal to the crate's).
version=$(sed -n 's/^#define TEXSPACE_VERSION "\(.*\)"$/\1/p' "$here/include/texspace.h")
major=${version%%.*}
rest=${version#*.}
minor=${rest%%.*}
# The SONAME build.rs gives the library: MAJOR.MINOR while MAJOR is 0.
if [ "$major" = 0 ]; then soversion=$major.$minor; else soversion=$major; fi
soname=libtexspace.so.$soversion
got=$(readelf -d "$target/libtexspace.so" 2>/dev/null | sed -n 's/.*Library soname: \[\(.*\)\].*/\1/p' || true)
if command -v readelf >/dev/null && [ "$got" != "$soname" ]; then
  echo "install.sh: $target/libtexspace.so has SONAME '$got', expected $soname" >&2
  exit 1
fi
# What a Rust static library needs from the system (rustc --print native-static-libs
# on Linux, less the implicit -lc).
private_libs="-lgcc_s -lutil -lrt -lpthread -lm -ldl"

lib=$prefix/lib
install -d "$prefix/include" "$lib/pkgconfig" "$lib/cmake/texspace"
install -m 644 "$here/include/texspace.h" "$prefix/include/texspace.h"
install -m 644 "$target/libtexspace.a" "$lib/libtexspace.a"
install -m 755 "$target/libtexspace.so" "$lib/libtexspace.so.$version"
ln -sfn "libtexspace.so.$version" "$lib/$soname"
ln -sfn "$soname" "$lib/libtexspace.so"

write() { # write FILE: stdin to FILE through a temporary file
  cat >"$1.tmp.$$" && mv -f "$1.tmp.$$" "$1"
}

write "$lib/pkgconfig/texspace.pc" <<PC
prefix=$prefix
libdir=\${prefix}/lib
includedir=\${prefix}/include

Name: texspace
Description: The transformation between a triangle's positional space and its texture space (HPL-1999-103)
Version: $version
Cflags: -I\${includedir}
Libs: -L\${libdir} -ltexspace
Libs.private: $private_libs
PC

write "$lib/cmake/texspace/texspaceConfig.cmake" <<CMAKE
# texspace $version, installed by crates/texspace-c/install.sh.
# Targets: texspace::texspace (shared), texspace::texspace_static.
include(CMakeFindDependencyMacro)
find_dependency(Threads)
get_filename_component(_texspace_prefix "\${CMAKE_CURRENT_LIST_DIR}/../../.." ABSOLUTE)
if(NOT TARGET texspace::texspace)
  add_library(texspace::texspace SHARED IMPORTED)
  set_target_properties(texspace::texspace PROPERTIES
    IMPORTED_LOCATION "\${_texspace_prefix}/lib/libtexspace.so.$version"
    IMPORTED_SONAME "$soname"
    INTERFACE_INCLUDE_DIRECTORIES "\${_texspace_prefix}/include")
endif()
if(NOT TARGET texspace::texspace_static)
  add_library(texspace::texspace_static STATIC IMPORTED)
  set_target_properties(texspace::texspace_static PROPERTIES
    IMPORTED_LOCATION "\${_texspace_prefix}/lib/libtexspace.a"
    INTERFACE_INCLUDE_DIRECTORIES "\${_texspace_prefix}/include"
    INTERFACE_LINK_LIBRARIES "Threads::Threads;\${CMAKE_DL_LIBS};m;rt;util")
endif()
set(texspace_INCLUDE_DIRS "\${_texspace_prefix}/include")
set(texspace_LIBRARIES texspace::texspace)
unset(_texspace_prefix)
CMAKE

write "$lib/cmake/texspace/texspaceConfigVersion.cmake" <<CMAKE
# texspace $version: while the major version is 0 a minor release may change the
# ABI, so a request is met by the same MAJOR.MINOR (then the same MAJOR) and a
# patch level at least the one asked for.
set(PACKAGE_VERSION "$version")
set(PACKAGE_VERSION_COMPATIBLE FALSE)
if(PACKAGE_FIND_VERSION_MAJOR EQUAL $major
   AND ($major GREATER 0 OR PACKAGE_FIND_VERSION_MINOR EQUAL $minor)
   AND NOT PACKAGE_VERSION VERSION_LESS PACKAGE_FIND_VERSION)
  set(PACKAGE_VERSION_COMPATIBLE TRUE)
endif()
if(PACKAGE_FIND_VERSION STREQUAL PACKAGE_VERSION)
  set(PACKAGE_VERSION_EXACT TRUE)
endif()
CMAKE

echo "installed texspace $version under $prefix"
