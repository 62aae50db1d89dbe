// Shared by build.mjs and vectors.mjs: where the crate is, which target
// directory cargo uses, and how to run a command loudly.
import { spawnSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

export const pkgDir = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
export const repoDir = path.resolve(pkgDir, '..', '..');
export const crateDir = path.join(repoDir, 'crates', 'texspace-wasm');
export const manifest = path.join(crateDir, 'Cargo.toml');
// Inside the repository's ignored target/ unless the caller chose one.
export const targetDir = process.env.CARGO_TARGET_DIR || path.join(repoDir, 'target', 'wasm');

export function run(cmd, args, opts = {}) {
  console.error(`+ ${cmd} ${args.join(' ')}`);
  const r = spawnSync(cmd, args, {
    stdio: opts.capture ? ['ignore', 'pipe', 'inherit'] : 'inherit',
    encoding: 'utf8',
    env: { ...process.env, CARGO_TARGET_DIR: targetDir, ...opts.env },
  });
  if (r.error) throw new Error(`${cmd}: ${r.error.message}`);
  if (r.status !== 0) throw new Error(`${cmd} ${args.join(' ')} exited with ${r.status}`);
  return r.stdout;
}
