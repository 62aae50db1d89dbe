#!/usr/bin/env bash
# A hand-made HSH .rti relit by `texspace relight` against a NumPy evaluation
# of the hemispherical harmonics written independently
# (crates/texspace-rti/tests/numpy/hsh_relight.py). Installs NumPy into a
# temporary virtual environment when the system Python lacks it; skips, with
# the reason, when neither works.
set -euo pipefail
cd "$(dirname "$0")/.."
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
py=python3
if ! "$py" -c 'import numpy' 2>/dev/null; then
  if python3 -m venv "$work/venv" >/dev/null 2>&1 && "$work/venv/bin/pip" install -q numpy >/dev/null 2>&1; then
    py="$work/venv/bin/python"
  else
    echo "skip: NumPy is not installed and could not be installed (no venv or no package registry)"
    exit 0
  fi
fi
cargo build -q -p texspace-cli
"$py" crates/texspace-rti/tests/numpy/hsh_relight.py target/debug/texspace "$work"
