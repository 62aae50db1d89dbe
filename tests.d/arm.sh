#!/usr/bin/env bash
# The NEON lanes (crates/texspace/src/simd/neon.rs) on AArch64, under
# qemu-user: cross-compile the core's lane tests for aarch64-unknown-linux-gnu
# and run them under qemu-aarch64, where Backend::Auto resolves to NEON, so
# every bit-for-bit comparison with the scalar path (tests/simd.rs: random
# degenerate and non-finite triangles, every rule and mode, lights, tails,
# thread counts, chunk boundaries, input and output alignments) and the batch
# tests (tests/batch.rs) run on the NEON lanes. Installs qemu-user,
# gcc-aarch64-linux-gnu and the rustup target when it can; skips with a
# message when a piece is missing. Builds into target/arm (not the host's
# target directory). No timing: qemu says nothing about ARM speed.
set -euo pipefail
cd "$(dirname "$0")/.."
target=aarch64-unknown-linux-gnu

have() { command -v "$1" >/dev/null 2>&1; }
need_apt() { # need_apt TOOL PACKAGE: install PACKAGE when TOOL is missing and we are root
  if ! have "$1" && [ "$(id -u)" = 0 ] && have apt-get; then
    echo "installing $2 (for $1)"
    (apt-get install -y -qq "$2" >/dev/null 2>&1 || { apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq "$2" >/dev/null 2>&1; }) || true
  fi
}
need_apt qemu-aarch64 qemu-user
need_apt aarch64-linux-gnu-gcc gcc-aarch64-linux-gnu
for t in qemu-aarch64:qemu-user aarch64-linux-gnu-gcc:gcc-aarch64-linux-gnu; do
  if ! have "${t%%:*}"; then
    echo "skipped: the NEON suite needs ${t%%:*} (apt package ${t#*:}), which could not be installed"
    exit 0
  fi
done
if ! rustc --print target-list | grep -qx "$target"; then
  echo "skipped: this rustc cannot target $target"
  exit 0
fi
if have rustup && ! rustup target list --installed 2>/dev/null | grep -qx "$target"; then
  echo "installing the Rust standard library for $target"
  rustup target add "$target" >/dev/null 2>&1 || true
fi
if [ ! -d "$(rustc --print sysroot)/lib/rustlib/$target" ]; then
  echo "skipped: the Rust standard library for $target is not installed (rustup target add $target)"
  exit 0
fi
sysroot=/usr/aarch64-linux-gnu
[ -d "$sysroot" ] || { echo "skipped: no AArch64 C library at $sysroot (gcc-aarch64-linux-gnu)"; exit 0; }

export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_RUNNER="qemu-aarch64 -L $sysroot"
export CARGO_TARGET_DIR=target/arm
echo "-- the core's lane and batch tests on $target under qemu-aarch64 (NEON lanes)"
cargo test -q --locked -p texspace --target "$target" --test simd --test batch --test worked_example --test degenerate
echo "NEON lanes: bit for bit equal to the scalar path under qemu-aarch64"
