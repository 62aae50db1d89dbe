#!/usr/bin/env bash
# The browser side: the texspace npm package (the Rust core in WebAssembly)
# and the relighting viewer in headless Chromium. Installs what it needs on
# a machine with only Rust (rustup), Node 20 + npm and, for the browser, root
# with apt-get: the wasm32 target, the npm packages (npm ci) and Debian's
# chromium. Without root or apt the browser tests skip with a message.
set -euo pipefail
cd "$(dirname "$0")/.."
repo="$(pwd)"
start=$(date +%s)

command -v node >/dev/null || { echo "web.sh: node is not installed (Node 20 or later is needed)" >&2; exit 1; }
command -v npm >/dev/null || { echo "web.sh: npm is not installed" >&2; exit 1; }

# The workspace's target directory (the CLI below), before it is redirected.
workspace_target="${CARGO_TARGET_DIR:-$repo/target}"
# Cargo output for the wasm crate stays inside the repository's ignored target/.
export CARGO_TARGET_DIR="${TEXSPACE_WEB_TARGET_DIR:-$repo/target/wasm}"

if command -v rustup >/dev/null && ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  echo "== rustup target add wasm32-unknown-unknown =="
  rustup target add wasm32-unknown-unknown
fi

# Debian's Chromium for the browser tests (Playwright's own download does not
# work offline-from-CDN machines; playwright-core drives this one).
if [ -z "${CHROMIUM:-}" ] && ! command -v chromium >/dev/null; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
    echo "== apt-get install chromium =="
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core >/dev/null
  else
    echo "web.sh: no chromium and no root apt-get: the browser tests will skip" >&2
  fi
fi

echo "== crates/texspace-wasm: cargo test (the flat API, the core-side checks, the per-vertex scale table) =="
# Not a workspace member (cargo test --workspace never sees it); natively,
# in the debug profile.
cargo test --quiet --locked --lib --manifest-path crates/texspace-wasm/Cargo.toml

echo "== web/texspace: npm ci, npm test (both wasm builds, Rust vectors, node --test) =="
(cd web/texspace && npm ci --no-audit --no-fund && npm test)

echo "== web/consumer: a scratch app using the package (strict tsc with @types/three, vite build: current Vite and Vite 5) =="
# The package as a user's project gets it: npm pack's tarball (only the
# files package.json lists), installed over the scratch app's locked
# dependencies.
(cd web/texspace && npm pack --silent --pack-destination ../consumer >/dev/null)
(cd web/consumer && npm ci --no-audit --no-fund && npm install --no-save --no-audit --no-fund ./texspace-0.1.0.tgz && npm run check)

# The CLI for the viewer's comparison with texspace's software renderer
# (test/relight.test.js). The test profile (opt-level 1) reuses what
# `cargo test --workspace` built; TEXSPACE_CLI names another binary.
if [ -z "${TEXSPACE_CLI:-}" ]; then
  echo "== cargo build --profile test -p texspace-cli (for the relight comparison) =="
  CARGO_TARGET_DIR="$workspace_target" cargo build --quiet --profile test -p texspace-cli
  export TEXSPACE_CLI="$workspace_target/debug/texspace"
fi

echo "== crates/texspace-wasm --features textures: the viewer's .ptm/.rti decoders against texspace-rti =="
cargo test --quiet --manifest-path crates/texspace-wasm/Cargo.toml --features textures --lib textures

echo "== web/viewer: npm ci, npm test (vite build, browser tests) =="
(cd web/viewer && npm ci --no-audit --no-fund && npm test)

echo "web.sh: done in $(( $(date +%s) - start )) s"
