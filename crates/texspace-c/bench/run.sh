#!/usr/bin/env bash
# The C call against the Rust call on the same mesh (a UV sphere of
# 2·ROWS² triangles), in one process, alternating: see examples/bench.rs.
#
#   crates/texspace-c/bench/run.sh [ROWS] [REPS]
set -euo pipefail
cd "$(dirname "$0")/../../.."
work=target/c-bench
bash crates/texspace-c/install.sh "$PWD/$work/prefix" >/dev/null
cargo run -q --release --locked -p texspace-c --example bench -- "$PWD/$work/prefix/lib/libtexspace.so" "${1:-1000}" "${2:-21}"
