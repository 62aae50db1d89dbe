// Before dev/build: compile the texspace wasm (npm run build in ../texspace;
// cargo makes it a no-op when nothing changed), then the viewer's texture
// decoders — crates/texspace-wasm with the feature `textures` (texspace-rti's
// .ptm and .rti readers) — into src/generated/texspace_textures.wasm, which
// the page fetches the first time it opens a .ptm or .rti file.
import { spawnSync } from 'node:child_process';
import { copyFileSync, mkdirSync, statSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const viewer = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const repo = path.resolve(viewer, '..', '..');
const pkg = path.join(repo, 'web', 'texspace');
const r = spawnSync(process.execPath, [path.join(pkg, 'scripts', 'build.mjs')], { stdio: 'inherit' });
if (r.status !== 0) process.exit(r.status ?? 1);

// Its own target directory: the same crate with other features would
// otherwise rebuild over the npm package's module on every alternate build.
const target = process.env.TEXSPACE_TEXTURES_TARGET_DIR || path.join(repo, 'target', 'wasm-textures');
const args = ['build', '--release', '--locked', '--lib', '--target', 'wasm32-unknown-unknown', '--features', 'textures', '--manifest-path', path.join(repo, 'crates', 'texspace-wasm', 'Cargo.toml')];
console.error(`+ cargo ${args.join(' ')}`);
// Symbol names stripped (54 kB of 617); opt-level s would save only 4% more.
const c = spawnSync('cargo', args, { stdio: 'inherit', env: { ...process.env, CARGO_TARGET_DIR: target, CARGO_PROFILE_RELEASE_STRIP: 'symbols' } });
if (c.status !== 0) process.exit(c.status ?? 1);
const built = path.join(target, 'wasm32-unknown-unknown', 'release', 'texspace_wasm.wasm');
const out = path.join(viewer, 'src', 'generated', 'texspace_textures.wasm');
mkdirSync(path.dirname(out), { recursive: true });
copyFileSync(built, out);
console.error(`wrote ${path.relative(viewer, out)} (${statSync(out).size} bytes of wasm)`);
