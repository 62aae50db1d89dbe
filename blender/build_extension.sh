#!/usr/bin/env bash
# Build the Blender extension zip: the texspace Python wheel (maturin, through
# pip, release mode) bundled under wheels/ with the add-on package, and the
# manifest's `wheels` and `platforms` filled in. Install the zip in Blender
# 4.2+ with Edit → Preferences → Get Extensions → ▾ → Install from Disk.
#
#   bash blender/build_extension.sh [OUT_DIR]     # default target/blender-extension
#
# Environment: PYTHON (default python3; needs pip), CARGO_TARGET_DIR (default
# target/py-build, shared with python/run_tests.sh), TEXSPACE_WHEEL (a wheel
# already built from python/, bundled instead of building one).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="${1:-$ROOT/target/blender-extension}"
PYTHON="${PYTHON:-python3}"
export CARGO_TARGET_DIR="${CARGO_TARGET_DIR:-$ROOT/target/py-build}"
export PIP_DISABLE_PIP_VERSION_CHECK=1

STAGE="$OUT/stage"
rm -rf "$STAGE"
mkdir -p "$STAGE/wheels"
if [ -n "${TEXSPACE_WHEEL:-}" ]; then
  echo "== texspace wheel: $TEXSPACE_WHEEL (prebuilt)"
  cp "$TEXSPACE_WHEEL" "$STAGE/wheels/"
else
  echo "== texspace wheel (cargo target: $CARGO_TARGET_DIR)"
  "$PYTHON" -m pip wheel -q --no-deps -w "$STAGE/wheels" "$ROOT/python"
fi
WHEEL="$(cd "$STAGE/wheels" && ls texspace-*.whl | head -n1)"
[ -n "$WHEEL" ] || { echo "no wheel built" >&2; exit 1; }

cp "$ROOT"/blender/texspace_blender/*.py "$ROOT/blender/texspace_blender/blender_manifest.toml" "$STAGE/"
"$PYTHON" - "$STAGE" "$WHEEL" "$OUT" <<'PY'
import pathlib, re, sys, zipfile
stage, wheel, out = pathlib.Path(sys.argv[1]), sys.argv[2], pathlib.Path(sys.argv[3])
tag = wheel[:-4].split("-")[-1]  # e.g. manylinux_2_28_x86_64 or manylinux_2_17_x86_64.manylinux2014_x86_64
platform = {"linux": "linux-x64", "macosx": "macos-arm64" if "arm64" in tag else "macos-x64", "win": "windows-x64"}
kind = next((v for k, v in platform.items() if tag.startswith(k)), None)
if kind is None:
    sys.exit(f"unknown wheel platform tag {tag!r}")
if "aarch64" in tag:
    kind = kind.replace("x64", "arm64")
manifest = stage / "blender_manifest.toml"
text = manifest.read_text()
text += f'\nwheels = ["./wheels/{wheel}"]\nplatforms = ["{kind}"]\n'
manifest.write_text(text)
version = re.search(r'^version = "([^"]+)"', text, re.M).group(1)
zpath = out / f"texspace-{version}-{kind}.zip"
tmp = zpath.with_suffix(".zip.tmp")
with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
    for f in sorted(stage.rglob("*")):
        if f.is_file():
            z.write(f, f.relative_to(stage).as_posix())
tmp.replace(zpath)
print(zpath)
PY
