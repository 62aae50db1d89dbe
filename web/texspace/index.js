// texspace: the per-triangle transformation between a mesh's positional
// space and its texture space (K. Wu, HPL-1999-103), from the Rust core
// compiled to WebAssembly (crates/texspace-wasm), in f32.
//
// Conventions (the project's, see README.md): row-major 3×3 matrices, a
// direction transforms as L'' = M·L; M's rows are ∂p/∂s, ∂p/∂t and
// (b/a)·n̂; the positional normal always maps to +u, so a mirrored UV
// layout (Δ < 0) gives det M < 0; texture coordinates are used as given.
//
// No top-level await (it breaks bundlers' default targets and require()):
// `await init()` instantiates the wasm asynchronously, which works
// everywhere; every function is synchronous afterwards. A function called
// before `init()` has resolved compiles the module synchronously on first
// use (Node, workers, and browsers' main threads, which allow synchronous
// compilation of modules under 8 MB — this one is about 250 kB).
//
// Two builds of the core are embedded, scalar and SIMD128; `init()` takes
// the SIMD128 one where the engine validates it, `init({ backend:
// 'scalar' })` forces the scalar one (both give the same bits).

import { scalarBase64, simd128Base64 } from './generated/texspace_wasm.js';

import { residentApi } from './resident.js';
import { CHUNK, framesByChunks } from './chunked.js';
import { RULES, typeName, checkLights, parseOptions, splitArgs, checkMesh, copyOut, timer, outputs, checkBytes, checkAttached } from './checks.js';

export { RULES };

/** Status codes (SPEC §6). 1 and 2 combine to 3. */
export const STATUS = Object.freeze({
  OK: 0,
  DEGENERATE_POSITIONS: 1,
  DEGENERATE_UVS: 2,
  NON_FINITE: 4,
  OUT_OF_RANGE: 8,
});

/** The two builds of the core: 'simd128' (WebAssembly SIMD, picked where the engine validates it) and 'scalar'. */
export const BACKENDS = Object.freeze(['simd128', 'scalar']);

function decodeBase64(b64) {
  if (typeof Buffer !== 'undefined') return new Uint8Array(Buffer.from(b64, 'base64'));
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

const BASE64 = { scalar: scalarBase64, simd128: simd128Base64 };
const bytesCache = {};
const moduleBytes = (name) => (bytesCache[name] ??= decodeBase64(BASE64[name]));

let W = null;
let chosen = null; // the backend W was made from
let loading = null;

/** The backend asked for: an init() option, else TEXSPACE_BACKEND in Node's environment, else 'auto'. */
function requestedBackend(opts) {
  let b = opts?.backend;
  if (b === undefined && typeof process !== 'undefined') b = process.env?.TEXSPACE_BACKEND || undefined;
  b ??= 'auto';
  if (b !== 'auto' && !BACKENDS.includes(b)) {
    throw new RangeError(`texspace: unknown backend ${JSON.stringify(b)}: expected "auto", "simd128" or "scalar"`);
  }
  return b;
}

/**
 * Which build to load: 'auto' takes the SIMD128 build where the engine
 * validates it (feature detection by the module itself: an engine without
 * SIMD rejects its v128 instructions), else the scalar one.
 */
function pickBackend(requested) {
  if (requested === 'scalar') return 'scalar';
  if (WebAssembly.validate(moduleBytes('simd128'))) return 'simd128';
  if (requested === 'simd128') throw new Error('texspace: this engine does not support WebAssembly SIMD128 (the simd128 build does not validate); use backend "auto" or "scalar"');
  return 'scalar';
}

/** The build loaded or being loaded, if any. */
const current = () => chosen ?? loading?.name ?? null;

function conflict(requested) {
  const name = current();
  return requested !== 'auto' && name !== null && requested !== name
    ? new Error(`texspace: the ${name} build is already loaded; init({ backend: ${JSON.stringify(requested)} }) must come before any other call`)
    : null;
}

/**
 * Instantiate the wasm core (asynchronously). Resolves when every function
 * is ready; calling it again returns the same promise. \`opts.backend\`:
 * 'auto' (default: SIMD128 where supported), 'simd128' or 'scalar' (to
 * force the scalar build); in Node, the environment variable
 * TEXSPACE_BACKEND does the same. The first call decides.
 * @param {{backend?: 'auto' | 'simd128' | 'scalar'}} [opts]
 * @returns {Promise<void>}
 */
export function init(opts) {
  let requested;
  try {
    requested = requestedBackend(opts);
  } catch (e) {
    return Promise.reject(e);
  }
  const err = conflict(requested);
  if (err) return Promise.reject(err);
  if (loading) return loading.promise;
  if (W) {
    loading = { promise: Promise.resolve(), name: chosen };
    return loading.promise;
  }
  let name;
  try {
    name = pickBackend(requested);
  } catch (e) {
    return Promise.reject(e);
  }
  const promise = WebAssembly.instantiate(moduleBytes(name), {}).then(({ instance }) => {
    if (!W) {
      W = instance.exports;
      chosen = name;
    }
  });
  loading = { promise, name };
  return promise;
}

/** The build in use ('simd128' or 'scalar'), or null before the core is loaded. */
export function backend() {
  return chosen;
}

/** The instance's exports, compiled synchronously when \`init()\` has not resolved yet. */
function core() {
  if (W) return W;
  try {
    const name = pickBackend(requestedBackend(undefined));
    W = new WebAssembly.Instance(new WebAssembly.Module(moduleBytes(name)), {}).exports;
    chosen = name;
  } catch (e) {
    throw new Error(`texspace: the WebAssembly core is not ready and cannot be compiled synchronously here (${e.message}): call \`await init()\` first`);
  }
  return W;
}

/**
 * Resolves when the core is ready: \`await ready\` is \`await init()\` (kept
 * for code written before \`init()\` existed). A thenable, so that importing
 * the package instantiates nothing and \`init({ backend })\` can still choose.
 */
export const ready = Object.freeze({
  then: (onFulfilled, onRejected) => init().then(onFulfilled, onRejected),
  catch: (onRejected) => init().catch(onRejected),
  finally: (f) => init().finally(f),
});

// ------------------------------------------------------------ wasm calls

function wasmError() {
  const W = core();
  const p = W.ts_error_ptr();
  const n = W.ts_error_len();
  return new TextDecoder().decode(new Uint8Array(W.memory.buffer, p, n).slice());
}

/**
 * Allocate every buffer first (growth detaches old views), then copy the
 * inputs in (one copy each), run \`body(ptrs)\`, free everything.
 */
function withBuffers(fn, specs, body) {
  const W = core();
  for (const s of specs) {
    checkBytes(fn, s.what, s.bytes);
    // An input that is a view of this module's memory (a meshBuffer's
    // positions, a framesBuffer's frames) would detach when allocating
    // grows the memory: it is copied out first.
    if (s.input && s.input.buffer === W.memory.buffer) s.input = s.input.slice();
  }
  const ptrs = [];
  try {
    for (const s of specs) {
      const p = W.ts_alloc(s.bytes);
      if (p === 0) throw new RangeError(`${fn}: out of WebAssembly memory (${s.bytes.toLocaleString()} bytes more needed)`);
      ptrs.push(p);
    }
    const buf = W.memory.buffer;
    specs.forEach((s, i) => {
      if (s.input) new s.input.constructor(buf, ptrs[i], s.input.length).set(s.input);
    });
    return body(ptrs);
  } finally {
    ptrs.forEach((p, i) => W.ts_free(p, specs[i].bytes));
  }
}

/** The mesh's buffers for withBuffers: positions, uvs, indices (raw, of their own type). */
function meshSpecs(positions, uvs, ix) {
  return [
    { what: 'positions', bytes: positions.byteLength, input: positions },
    { what: 'uvs', bytes: uvs.byteLength, input: uvs },
    { what: 'indices', bytes: ix ? ix.byteLength : 0, input: ix },
  ];
}


/**
 * Texture frames of every triangle. With \`opts.out = {frames, status}\`
 * (a Float32Array of T·9, a Uint8Array of T; either may be left out) the
 * results are written there — e.g. a BufferAttribute's array — instead of
 * into new arrays (either way, for a soup or u32 indices, they are
 * computed and copied out 16,384 triangles at a time: if the call throws,
 * \`out\` may hold the results of the ranges before the bad triangle).
 * With \`opts.into\` (a \`framesBuffer(T)\`) they are
 * computed straight into that buffer in WebAssembly memory, no copy out,
 * and the result's arrays are its views.
 * @returns {{frames: Float32Array, status: Uint8Array, triangles: number}}
 */
export function computeFrames(positions, uvs, indices, opts) {
  const fn = 'computeFrames';
  [indices, opts] = splitArgs(indices, opts);
  const clock = timer(opts?.timings);
  const { v, ix, kind, t } = checkMesh(fn, positions, uvs, indices);
  const o = parseOptions(fn, opts);
  R.checkOutInto(fn, opts);
  const into = opts?.into ?? null;
  const b = into !== null ? R.intoTarget(fn, into, t) : null;
  const res = into === null ? outputs(fn, opts?.out, { frames: [Float32Array, 9 * t], status: [Uint8Array, t] }) : null;
  // A range of CHUNK triangles per core call (chunked.js): u32 indices are
  // copied in a range at a time, and frames that are copied out are
  // computed into a small buffer and copied from there. A soup's frames
  // go through ranges when copied out; 16- and 8-bit and signed indices,
  // which the core widens on every call, take one call.
  const parts = kind === 1;
  const chunk = parts || (kind === 0 && into === null) ? Math.min(t, CHUNK) : t;
  const specs = [
    { what: 'positions', bytes: positions.byteLength, input: positions },
    { what: 'uvs', bytes: uvs.byteLength, input: uvs },
    parts ? { what: 'the indices (a range)', bytes: 12 * chunk } : { what: 'indices', bytes: ix ? ix.byteLength : 0, input: ix },
  ];
  if (into === null) specs.push({ what: 'the frames (36 bytes per triangle)', bytes: 36 * chunk }, { what: 'the status', bytes: chunk });
  // (Indices that are a view of this module's memory would be detached by the allocations.)
  const ixs = parts && ix.buffer === core().memory.buffer ? ix.slice() : ix;
  clock('validate');
  return withBuffers(fn, specs, ([pp, pu, pi, po, ps]) => {
    const frames = into === null ? (res.frames ?? new Float32Array(9 * t)) : null;
    const status = into === null ? (res.status ?? new Uint8Array(t)) : null;
    clock('copyIn');
    const rule = [o.ruleCode, o.ruleK, o.depth, o.modeCode];
    // Where range [first, first + n) goes: the into buffer's place for it, else the chunk buffer.
    const dst = (first) => (into !== null ? [b.pf + 36 * first, b.ps + first] : [po, ps]);
    let call;
    if (parts) {
      call = (first, n) => {
        new Uint32Array(W.memory.buffer, pi, 3 * n).set(ixs.subarray(3 * first, 3 * (first + n)));
        clock('copyIn');
        return W.ts_frames_part(pp, pu, v, pi, n, ...rule, first, ...dst(first));
      };
    } else if (chunk < t) {
      call = (first, n) => W.ts_frames_range(pp, pu, v, pi, ix ? ix.length : 0, kind, ...rule, first, n, ...dst(first));
    } else {
      call = () => W.ts_frames(pp, pu, v, pi, ix ? ix.length : 0, kind, ...rule, ...dst(0));
    }
    framesByChunks(W, fn, wasmError, call, t, chunk, po, ps, frames, status, clock);
    return into !== null ? { frames: into.frames, status: into.status, triangles: t } : { frames, status, triangles: t };
  });
}

/**
 * Unit texture-space directions normalise(M_t·L_i) of directional lights
 * (or, with \`point: true\`, of light positions seen from each centroid).
 * @returns {{directions: Float32Array, status: Uint8Array, triangles: number, lights: number}}
 */
export function transformLights(positions, uvs, indices, lights, opts) {
  const fn = 'transformLights';
  const clock = timer(opts?.timings);
  const { v, ix, kind, t } = checkMesh(fn, positions, uvs, indices);
  const o = parseOptions(fn, opts);
  const n = checkLights(fn, lights, o.point);
  const res = outputs(fn, opts?.out, { directions: [Float32Array, 3 * t * n], status: [Uint8Array, t] });
  clock('validate');
  return withBuffers(fn, [...meshSpecs(positions, uvs, ix), { what: 'lights', bytes: lights.byteLength, input: lights }, { what: 'the directions (12 bytes per triangle and light)', bytes: 12 * t * n }, { what: 'the status', bytes: t }], ([pp, pu, pi, pl, po, ps]) => {
    clock('copyIn');
    const rc = W.ts_lights(pp, pu, v, pi, ix ? ix.length : 0, kind, o.ruleCode, o.ruleK, o.depth, o.modeCode, pl, n, o.point ? 1 : 0, po, ps);
    if (rc !== 0) throw new RangeError(`${fn}: ${wasmError()}`);
    clock('core');
    const buf = W.memory.buffer;
    const directions = copyOut(new Float32Array(buf, po, 3 * t * n), res.directions);
    const status = copyOut(new Uint8Array(buf, ps, t), res.status);
    clock('copyOut');
    return { directions, status, triangles: t, lights: n };
  });
}

/**
 * Per-vertex frames by the Rust core (texspace::vertex), called directly:
 * at each vertex the angle-weighted mean of ∂p/∂s, ∂p/∂t and b/a over the
 * OK triangles of its fan (corner angles in positional space) and the
 * normalised weighted normal, giving M_v = [∂p/∂s; ∂p/∂t; (b/a)·n̂]. A
 * vertex is split where its triangles form several fans (opposite uv
 * winding, separate fans, hard edges), so the mesh is re-indexed
 * (\`indices\`, and \`remap\` to the input vertex of each output vertex).
 * Degenerate triangles contribute nothing (their corners borrow from the
 * neighbours). Mode must be "direction". \`opts.triangles: true\` also
 * returns the per-triangle frames and status (\`triangleFrames\`,
 * \`status\`), computed once in the same call (the vertex frames are made
 * from them); without it none are stored.
 * @returns {{frames: Float32Array, vertexStatus: Uint8Array, remap: Uint32Array, indices: Uint32Array,
 *   vertices: number, triangles: number, triangleFrames?: Float32Array, status?: Uint8Array}}
 */
export function vertexFrames(positions, uvs, indices, opts) {
  const fn = 'vertexFrames';
  [indices, opts] = splitArgs(indices, opts);
  const clock = timer(opts?.timings);
  const { v, ix, kind, t } = checkMesh(fn, positions, uvs, indices);
  const o = parseOptions(fn, opts);
  if (o.modeCode !== 0) throw new RangeError(`${fn}: per-vertex frames average the rows of M: mode must be "direction"`);
  const tri = !!opts?.triangles;
  clock('validate');
  return withBuffers(fn, [...meshSpecs(positions, uvs, ix), { what: 'the triangle frames (36 bytes per triangle)', bytes: tri ? 36 * t : 0 }, { what: 'the status', bytes: tri ? t : 0 }], ([pp, pu, pi, ptf, pts]) => {
    clock('copyIn');
    const rc = W.ts_vertex_frames(pp, pu, v, pi, ix ? ix.length : 0, kind, o.ruleCode, o.ruleK, o.depth, tri ? 1 : 0, ptf, pts);
    if (rc !== 0) throw new RangeError(`${fn}: ${wasmError()}`);
    clock('core');
    try {
      const n = W.ts_vertex_count();
      const buf = W.memory.buffer;
      const r = {
        frames: new Float32Array(buf, W.ts_vertex_ptr(0), 9 * n).slice(),
        vertexStatus: new Uint8Array(buf, W.ts_vertex_ptr(1), n).slice(),
        remap: new Uint32Array(buf, W.ts_vertex_ptr(2), n).slice(),
        indices: new Uint32Array(buf, W.ts_vertex_ptr(3), 3 * t).slice(),
        vertices: n,
        triangles: t,
      };
      if (tri) {
        r.triangleFrames = new Float32Array(buf, ptf, 9 * t).slice();
        r.status = new Uint8Array(buf, pts, t).slice();
      }
      clock('copyOut');
      return r;
    } finally {
      W.ts_vertex_release();
    }
  });
}

/**
 * For rule and depth controls on per-vertex frames: the b/a of each output
 * vertex of \`vf\` (\`vertexFrames\` of the same mesh) under any rule and
 * depth, without building the fans again. One call of the core fills a
 * table of every rule's per-vertex b/a (its kernel per triangle, the
 * angle-weighted sums the per-vertex driver forms, crates/texspace-wasm
 * rescale.rs); \`normalScales(opts)\` then reads a column and applies the
 * depth: one pass over the output vertices. Row 2 of vertex frame v under
 * those options is \`scales[v]·n̂_v\`.
 * @returns {{vertices: number, normalScales(opts?: object, out?: Float32Array): Float32Array}}
 */
export function vertexRescaler(positions, uvs, indices, vf) {
  const fn = 'vertexRescaler';
  const { v, ix, kind, t } = checkMesh(fn, positions, uvs, indices);
  if (!vf || !(vf.indices instanceof Uint32Array) || vf.indices.length !== 3 * t || !Number.isInteger(vf.vertices) || vf.vertices < 0) {
    throw new TypeError(`${fn}: vf must be the vertexFrames result of this mesh (indices of ${3 * t} output vertex numbers)`);
  }
  const n = vf.vertices;
  const COLUMNS = RULES.length + 1; // the named rules, then fixed 1
  const table = withBuffers(fn, [...meshSpecs(positions, uvs, ix), { what: 'vf.indices', bytes: vf.indices.byteLength, input: vf.indices }, { what: 'the scale table (32 bytes per vertex)', bytes: 4 * COLUMNS * n }], ([pp, pu, pi, pv, po]) => {
    const rc = W.ts_vertex_scale_table(pp, pu, v, pi, ix ? ix.length : 0, kind, pv, n, po);
    if (rc !== 0) throw new RangeError(`${fn}: ${wasmError()}`);
    return new Float32Array(W.memory.buffer, po, COLUMNS * n).slice();
  });
  return {
    vertices: n,
    normalScales(opts, out) {
      const o = parseOptions(fn, opts);
      if (out !== undefined && !(out instanceof Float32Array && out.length === n)) throw new TypeError(`${fn}: out must be a Float32Array of ${n}`);
      const r = out ?? new Float32Array(n);
      const col = table.subarray((o.ruleCode === 7 ? RULES.length : o.ruleCode) * n, (o.ruleCode === 7 ? RULES.length + 1 : o.ruleCode + 1) * n);
      const k = o.ruleCode === 7 ? o.ruleK * o.depth : o.depth;
      // 0: a vertex without OK triangles, b/a 1 for every rule and depth (as the core).
      for (let i = 0; i < n; i++) r[i] = col[i] === 0 ? 1 : k === 1 ? col[i] : col[i] * k;
      return r;
    },
  };
}

// ------------------------------------------------------------ resident buffers

const R = residentApi({ core, wasmError });

/**
 * A buffer of \`triangles\` frames and status codes in WebAssembly memory,
 * for \`computeFrames(…, { into })\`: results written there leave the
 * memory in no copy. \`frames\` and \`status\` are live views (read the
 * property again after another texspace call: a view made before the
 * memory grew is detached); \`free()\` releases it.
 */
export const framesBuffer = R.framesBuffer;

/**
 * A mesh uploaded once into WebAssembly memory: \`computeFrames(opts)\` and
 * \`transformLights(lights, opts)\` copy nothing in, and their results are
 * views of buffers the mesh owns (or go \`into\` a framesBuffer, or \`out\`).
 */
export const meshBuffer = R.meshBuffer;

// ------------------------------------------------------------ helpers in JS

/**
 * Anisotropy sqrt(l0/l1) of each frame's plane block (rows 0 and 1 of M:
 * h = |m0|², x = |m1|², r = m0·m1, Eq. 21–22); 1 for an isotropic binding.
 * Frames in vector mode (B) give the same value. Returns 1 for a zero block.
 */
export function anisotropy(frames) {
  if (!(frames instanceof Float32Array) || frames.length % 9 !== 0) {
    throw new TypeError('anisotropy: frames must be a Float32Array of T·9 floats');
  }
  checkAttached('anisotropy', 'frames', frames);
  const t = frames.length / 9;
  const out = new Float32Array(t);
  for (let i = 0; i < t; i++) {
    const f = frames.subarray(9 * i, 9 * i + 6);
    const h = f[0] * f[0] + f[1] * f[1] + f[2] * f[2];
    const x = f[3] * f[3] + f[4] * f[4] + f[5] * f[5];
    const r = f[0] * f[3] + f[1] * f[4] + f[2] * f[5];
    const mean = (h + x) / 2;
    const dev = Math.hypot((h - x) / 2, r);
    const l0 = mean + dev;
    const det = h * x - r * r; // l0·l1, without the cancellation of mean − dev
    out[i] = l0 > 0 && det > 0 ? Math.sqrt(l0 / (det / l0)) : 1;
  }
  return out;
}

function attributeArray(attr, itemSize, name) {
  if (!attr) throw new TypeError(`framesFromGeometry: the geometry has no "${name}" attribute`);
  if (attr.itemSize !== itemSize) {
    throw new RangeError(`framesFromGeometry: attribute "${name}" has itemSize ${attr.itemSize}, expected ${itemSize}`);
  }
  // A plain (non-interleaved, non-normalised) Float32 attribute is used as is.
  if (attr.array instanceof Float32Array && !attr.isInterleavedBufferAttribute && !attr.normalized && attr.array.length === attr.count * itemSize) {
    return attr.array;
  }
  const out = new Float32Array(attr.count * itemSize);
  const get = [attr.getX, attr.getY, attr.getZ];
  for (let i = 0; i < attr.count; i++) {
    for (let k = 0; k < itemSize; k++) out[i * itemSize + k] = get[k].call(attr, i);
  }
  return out;
}

/**
 * Frames of a three.js BufferGeometry (duck-typed: `attributes.position`,
 * `attributes.uv` and an optional `index`; interleaved and normalised
 * attributes are read through getX/getY/getZ). Uses geometry.groups
 * not at all: every triangle of the index (or of the soup) is computed.
 * `opts.uv` names another uv attribute (e.g. "uv1"); `opts.smooth` also
 * returns the per-vertex frames (the result of vertexFrames, re-indexed).
 * @returns {{frames: Float32Array, status: Uint8Array, triangles: number, vertexFrames?: object}}
 */
export function framesFromGeometry(geometry, opts = {}) {
  if (!geometry || typeof geometry !== 'object' || !geometry.attributes) {
    throw new TypeError(`framesFromGeometry: expected a THREE.BufferGeometry, got ${typeName(geometry)}`);
  }
  const { uv = 'uv', smooth = false, ...frameOpts } = opts;
  const positions = attributeArray(geometry.attributes.position, 3, 'position');
  const uvs = attributeArray(geometry.attributes[uv], 2, uv);
  const indices = geometry.index ? geometry.index.array : null;
  if (smooth) {
    const r = vertexFrames(positions, uvs, indices, { ...frameOpts, triangles: true });
    return { frames: r.triangleFrames, status: r.status, triangles: r.status.length, vertexFrames: r };
  }
  return computeFrames(positions, uvs, indices, frameOpts);
}
