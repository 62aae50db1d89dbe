#!/usr/bin/env bash
# The Blender extension, tested in real headless Blender: bpy==4.5.17 (Blender
# 4.5 LTS as a Python module, from PyPI) and the texspace package in a venv
# cached under target/ (rebuilt when the bpy pin or the package sources
# change), the texspace CLI for the stats comparison, then pytest over
# blender/tests. Skips with a message where bpy cannot be installed (bpy
# 4.5 exists for CPython 3.11 only; no network).
#
# Environment: TEXSPACE_BLENDER_VENV (default target/blender-venv),
# BLENDER_PYTHON (default python3.11, else python3 if it is 3.11),
# BPY_FIND_LINKS (a folder holding the bpy wheel, to skip the 373 MB download),
# CARGO_TARGET_DIR (for the CLI; the wheel builds in target/py-build).
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT="$PWD"
VENV="${TEXSPACE_BLENDER_VENV:-$ROOT/target/blender-venv}"
BPY_VERSION=4.5.17
export PIP_DISABLE_PIP_VERSION_CHECK=1
CLI_TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"
PY_TARGET="$ROOT/target/py-build"

PY="${BLENDER_PYTHON:-}"
if [ -z "$PY" ]; then
  for c in python3.11 python3; do
    if command -v "$c" >/dev/null && "$c" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then PY="$c"; break; fi
  done
fi
if [ -z "$PY" ]; then
  echo "SKIP blender: bpy==$BPY_VERSION needs CPython 3.11, none found (set BLENDER_PYTHON)"
  exit 0
fi

# The cache key: the bpy pin and everything the texspace wheel is built from.
KEY="$(cat tests.d/blender.sh python/pyproject.toml Cargo.lock \
        $(git ls-files python/texspace crates/texspace crates/texspace-py crates/texspace-rti crates/texspace-render) 2>/dev/null | sha256sum | cut -c1-16)"
if [ ! -f "$VENV/.texspace-key" ] || [ "$(cat "$VENV/.texspace-key")" != "$KEY" ]; then
  echo "== venv $VENV (bpy==$BPY_VERSION)"
  if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import bpy" 2>/dev/null; then
    rm -rf "$VENV"
    "$PY" -m venv "$VENV"
    links=()
    [ -n "${BPY_FIND_LINKS:-}" ] && links=(--find-links "$BPY_FIND_LINKS")
    if ! "$VENV/bin/python" -m pip install -q "${links[@]}" "bpy==$BPY_VERSION" pytest numpy; then
      rm -rf "$VENV"
      echo "SKIP blender: pip could not install bpy==$BPY_VERSION (no network, or no wheel for this platform)"
      exit 0
    fi
  fi
  echo "== texspace wheel from ./python, installed into it (cargo target: $PY_TARGET)"
  rm -rf "$ROOT/target/blender-wheel"
  CARGO_TARGET_DIR="$PY_TARGET" "$VENV/bin/python" -m pip wheel -q --no-deps -w "$ROOT/target/blender-wheel" "$ROOT/python"
  "$VENV/bin/python" -m pip install -q --force-reinstall --no-deps "$ROOT"/target/blender-wheel/texspace-*.whl
  echo "$KEY" > "$VENV/.texspace-key"
else
  echo "== venv $VENV (cached)"
fi

# Eevee's test renders on Mesa's software OpenGL through EGL (no display
# needed); install it where it is missing and we may (else that test skips).
if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null && ! dpkg -s libegl-mesa0 libgl1-mesa-dri >/dev/null 2>&1; then
  echo "== apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri (for the Eevee test)"
  apt-get install -y -q libegl1 libegl-mesa0 libgl1-mesa-dri >/dev/null 2>&1 \
    || echo "note: could not install Mesa's EGL; the Eevee test will skip"
fi

echo "== cargo build -p texspace-cli (for texspace stats --json)"
CARGO_TARGET_DIR="$CLI_TARGET" cargo build -q -p texspace-cli
export TEXSPACE_CLI="$CLI_TARGET/debug/texspace"

# The zip users install: rebuilt when the package or the add-on changes.
EXT="$ROOT/target/blender-extension"
ZKEY="$(echo "$KEY" | cat - $(git ls-files blender/texspace_blender blender/build_extension.sh) | sha256sum | cut -c1-16)"
if [ ! -f "$EXT/.key" ] || [ "$(cat "$EXT/.key")" != "$ZKEY" ]; then
  echo "== blender/build_extension.sh"
  rm -rf "$EXT"
  TEXSPACE_WHEEL="$(ls "$ROOT"/target/blender-wheel/texspace-*.whl | head -n1)" \
    PYTHON="$VENV/bin/python" bash blender/build_extension.sh "$EXT"
  echo "$ZKEY" > "$EXT/.key"
fi
ZIP="$(ls "$ROOT"/target/blender-extension/texspace-*.zip 2>/dev/null | head -n1 || true)"
[ -n "$ZIP" ] && export TEXSPACE_BLENDER_ZIP="$ZIP"

echo "== pytest blender/tests (headless Blender $BPY_VERSION)"
exec "$VENV/bin/pytest" -q -p no:cacheprovider blender/tests "$@"
