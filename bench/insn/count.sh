#!/usr/bin/env bash
# Instructions per triangle of the batch frames (estimate rule, an indexed
# grid in cache, one thread) on each lane type this machine can count:
#   scalar and AVX2 by callgrind: (Ir of 3 repeats − Ir of 1) / (2 · 20000);
#   AVX2 and AVX-512 by gdb single-stepping simd::frames_chunk on grids of
#   128 and 512 triangles: (count(512) − count(128)) / 384 (valgrind cannot
#   run AVX-512);
#   AArch64 scalar and NEON under qemu-aarch64 with one instruction per
#   translation block, counting executed blocks: (3 repeats − 1) / 1024.
# Counts, not times: they repeat exactly on a loaded machine. Used for
# BENCHMARKS.md ("Lanes and the per-triangle floor").
set -euo pipefail
cd "$(dirname "$0")/../.."
have() { command -v "$1" >/dev/null 2>&1; }
cargo build -q --release -p texspace --example kernel_cost
bin=target/release/examples/kernel_cost
if have valgrind; then
  for b in scalar avx2; do
    ir() { valgrind --tool=callgrind --callgrind-out-file=/dev/null "$bin" "$b" 100 "$1" 2>&1 >/dev/null | sed -n 's/.*Collected : //p'; }
    a=$(ir 1); c=$(ir 3)
    echo "x86-64 $b (callgrind): $(python3 -c "print(round(($c - $a) / 40000, 1))") instructions/triangle"
  done
else
  echo "no valgrind: scalar and AVX2 callgrind counts skipped"
fi
if have gdb; then
  export TS_SYMBOL=$(nm "$bin" | awk '$2 == "T" && $3 ~ /4simd12frames_chunk/ {print $3; exit}')
  for b in avx2 avx512; do
    if [ "$b" = avx512 ] && ! grep -q avx512dq /proc/cpuinfo; then echo "no AVX-512 here"; continue; fi
    st() { gdb -q -batch -x bench/insn/step_count.py --args "$bin" "$b" "$1" 1 2>/dev/null | sed -n 's/^COUNT //p'; }
    a=$(st 8); c=$(st 16)
    echo "x86-64 $b (gdb stepi): $(python3 -c "print(round(($c - $a) / 384, 1))") instructions/triangle"
  done
else
  echo "no gdb: AVX2 and AVX-512 step counts skipped"
fi
target=aarch64-unknown-linux-gnu
if have qemu-aarch64 && have aarch64-linux-gnu-gcc && rustup target list --installed 2>/dev/null | grep -qx $target; then
  export CARGO_TARGET_AARCH64_UNKNOWN_LINUX_GNU_LINKER=aarch64-linux-gnu-gcc
  CARGO_TARGET_DIR=target/arm cargo build -q --release --target $target -p texspace --example kernel_cost
  abin=target/arm/$target/release/examples/kernel_cost
  log=$(mktemp)
  for b in scalar neon; do
    tb() { qemu-aarch64 -L /usr/aarch64-linux-gnu -one-insn-per-tb -d exec,nochain -D "$log" "$abin" "$b" 16 "$1" >/dev/null 2>&1 ||
           qemu-aarch64 -L /usr/aarch64-linux-gnu -singlestep -d exec,nochain -D "$log" "$abin" "$b" 16 "$1" >/dev/null; grep -c '^Trace' "$log"; }
    a=$(tb 1); c=$(tb 3)
    echo "aarch64 $b (qemu): $(python3 -c "print(round(($c - $a) / 1024, 1))") instructions/triangle"
  done
  rm -f "$log"
else
  echo "no qemu-aarch64 / aarch64 cross toolchain: NEON count skipped (tests.d/arm.sh installs them)"
fi
