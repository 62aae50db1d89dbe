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
// compilation of modules under 8 MB — this one is about 90 kB).

import { wasmBase64 } from './generated/texspace_wasm.js';

/** Named normal-scale rules in the order of the ABI's rule codes (SPEC §4). */
export const RULES = Object.freeze(['isotropic', 'lower', 'upper', 'arithmetic', 'geometric', 'harmonic', 'estimate']);

/** Status codes (SPEC §6). 1 and 2 combine to 3. */
export const STATUS = Object.freeze({
  OK: 0,
  DEGENERATE_POSITIONS: 1,
  DEGENERATE_UVS: 2,
  NON_FINITE: 4,
  OUT_OF_RANGE: 8,
});

function decodeBase64(b64) {
  if (typeof Buffer !== 'undefined') return new Uint8Array(Buffer.from(b64, 'base64'));
  const s = atob(b64);
  const out = new Uint8Array(s.length);
  for (let i = 0; i < s.length; i++) out[i] = s.charCodeAt(i);
  return out;
}

let W = null;
let loading = null;

/**
 * Instantiate the wasm core (asynchronously). Resolves when every function
 * is ready; calling it again returns the same promise.
 * @returns {Promise<void>}
 */
export function init() {
  if (!loading) {
    loading = W
      ? Promise.resolve()
      : WebAssembly.instantiate(decodeBase64(wasmBase64), {}).then(({ instance }) => {
          W ??= instance.exports;
        });
  }
  return loading;
}

/** The instance's exports, compiled synchronously when `init()` has not resolved yet. */
function core() {
  if (W) return W;
  try {
    W = new WebAssembly.Instance(new WebAssembly.Module(decodeBase64(wasmBase64)), {}).exports;
  } catch (e) {
    throw new Error(`texspace: the WebAssembly core is not ready and cannot be compiled synchronously here (${e.message}): call \`await init()\` first`);
  }
  return W;
}

/** The same promise as `init()` (kept for code written before `init()` existed). */
export const ready = init();

// ------------------------------------------------------------ validation

function typeName(x) {
  if (x === null) return 'null';
  if (x === undefined) return 'undefined';
  return x.constructor?.name ?? typeof x;
}

function checkFloat32(fn, what, a, per) {
  if (!(a instanceof Float32Array)) {
    const hint = ArrayBuffer.isView(a) || Array.isArray(a) ? ` (convert it with new Float32Array(${what}))` : '';
    throw new TypeError(`${fn}: ${what} must be a Float32Array, got ${typeName(a)}${hint}`);
  }
  if (a.length % per !== 0) {
    throw new RangeError(`${fn}: ${what} has length ${a.length}, not a multiple of ${per} (${per} floats per ${what === 'lights' ? 'light' : 'vertex'})`);
  }
}

function checkFinite(fn, what, a, per, item = 'vertex') {
  for (let i = 0; i < a.length; i++) {
    if (!Number.isFinite(a[i])) {
      const v = (i / per) | 0;
      const axis = (per === 2 ? 'st' : 'xyz')[i % per];
      throw new RangeError(`${fn}: ${what}: ${item} ${v} has a non-finite coordinate (${axis} = ${a[i]})`);
    }
  }
}

const INDEX_TYPES = [Uint32Array, Uint16Array, Uint8Array, Int32Array];

/** Returns a Uint32Array of indices (or null), checked against `vertices`. */
function checkIndices(fn, indices, vertices) {
  if (indices === null || indices === undefined) {
    if (vertices % 3 !== 0) {
      throw new RangeError(
        `${fn}: without indices the vertices are consecutive triples, but there are ${vertices} (not a multiple of 3)`,
      );
    }
    return null;
  }
  if (!INDEX_TYPES.some((T) => indices instanceof T)) {
    throw new TypeError(`${fn}: indices must be a Uint32Array, Uint16Array, Uint8Array or Int32Array (or null), got ${typeName(indices)}`);
  }
  if (indices.length % 3 !== 0) {
    throw new RangeError(`${fn}: indices has length ${indices.length}, not a multiple of 3 (3 per triangle)`);
  }
  for (let i = 0; i < indices.length; i++) {
    const ix = indices[i];
    if (ix < 0 || ix >= vertices) {
      throw new RangeError(
        `${fn}: triangle ${(i / 3) | 0}, corner ${i % 3}: vertex index ${ix} is out of range (there are ${vertices} vertices)`,
      );
    }
  }
  return indices instanceof Uint32Array ? indices : Uint32Array.from(indices);
}

/** Parse {rule, depth, mode} into ABI codes. */
function parseOptions(fn, opts) {
  if (opts === undefined || opts === null) opts = {};
  if (typeof opts !== 'object') throw new TypeError(`${fn}: options must be an object, got ${typeName(opts)}`);
  const { rule = 'estimate', depth = 1, mode = 'direction' } = opts;
  let ruleCode;
  let ruleK = 0;
  if (typeof rule === 'number') {
    if (!(Number.isFinite(rule) && rule > 0)) throw new RangeError(`${fn}: a fixed rule (b/a) must be a positive finite number, got ${rule}`);
    ruleCode = 7;
    ruleK = rule;
  } else if (typeof rule === 'string' && RULES.includes(rule.trim().toLowerCase())) {
    ruleCode = RULES.indexOf(rule.trim().toLowerCase());
  } else if (typeof rule === 'string' && rule.trim() !== '' && Number.isFinite(Number(rule)) && Number(rule) > 0) {
    ruleCode = 7;
    ruleK = Number(rule);
  } else {
    throw new RangeError(`${fn}: unknown normal-scale rule ${JSON.stringify(rule)}: expected one of ${RULES.join(', ')}, or a positive number`);
  }
  if (typeof depth !== 'number' || !(Number.isFinite(depth) && depth > 0)) {
    throw new RangeError(`${fn}: depth must be a positive finite number, got ${depth}`);
  }
  const m = typeof mode === 'string' ? mode.trim().toLowerCase() : mode;
  let modeCode;
  if (m === 'direction' || m === 'm') modeCode = 0;
  else if (m === 'vector' || m === 'b') modeCode = 1;
  else throw new RangeError(`${fn}: unknown mode ${JSON.stringify(mode)}: expected "direction" (M) or "vector" (B)`);
  return { ruleCode, ruleK, depth, modeCode, point: !!opts.point };
}

function splitArgs(indices, opts) {
  // computeFrames(positions, uvs, opts) is allowed: indices omitted.
  if (opts === undefined && indices !== null && indices !== undefined && !ArrayBuffer.isView(indices) && !Array.isArray(indices) && typeof indices === 'object') {
    return [null, indices];
  }
  return [indices, opts];
}

function checkMesh(fn, positions, uvs, indices) {
  checkFloat32(fn, 'positions', positions, 3);
  checkFloat32(fn, 'uvs', uvs, 2);
  const v = positions.length / 3;
  if (uvs.length / 2 !== v) {
    throw new RangeError(`${fn}: positions has ${v} vertices but uvs has ${uvs.length / 2}: need one texture coordinate per vertex`);
  }
  const ix = checkIndices(fn, indices, v);
  checkFinite(fn, 'positions', positions, 3);
  checkFinite(fn, 'uvs', uvs, 2);
  return { v, ix, t: ix ? ix.length / 3 : v / 3 };
}

// ------------------------------------------------------------ wasm calls

function wasmError() {
  const W = core();
  const p = W.ts_error_ptr();
  const n = W.ts_error_len();
  return new TextDecoder().decode(new Uint8Array(W.memory.buffer, p, n).slice());
}

/** Allocate every buffer first (growth detaches old views), then copy in. */
function withBuffers(specs, body) {
  const W = core();
  const ptrs = specs.map((s) => W.ts_alloc(s.bytes));
  try {
    const buf = W.memory.buffer;
    specs.forEach((s, i) => {
      if (s.input) new s.input.constructor(buf, ptrs[i], s.input.length).set(s.input);
    });
    return body(ptrs);
  } finally {
    specs.forEach((s, i) => W.ts_free(ptrs[i], s.bytes));
  }
}

/**
 * \`opts.timings\` (an object, for profiling): each phase's milliseconds
 * (validate, copyIn, core, copyOut) are added to it. Returns a function
 * that closes the current phase under a name (a no-op without timings).
 */
function timer(timings) {
  if (!timings || typeof timings !== 'object') return () => {};
  let t0 = performance.now();
  return (phase) => {
    const t1 = performance.now();
    timings[phase] = (timings[phase] ?? 0) + (t1 - t0);
    t0 = t1;
  };
}

/**
 * Output arrays from `opts.out` (checked: type and length), or new ones.
 * `sizes` maps each name to [constructor, length].
 */
function outputs(fn, out, sizes) {
  if (out !== undefined && out !== null && typeof out !== 'object') throw new TypeError(`${fn}: out must be an object of typed arrays, got ${typeName(out)}`);
  const r = {};
  for (const [name, [T, n]] of Object.entries(sizes)) {
    const a = out?.[name];
    if (a === undefined || a === null) r[name] = new T(n);
    else if (!(a instanceof T)) throw new TypeError(`${fn}: out.${name} must be a ${T.name}, got ${typeName(a)}`);
    else if (a.length !== n) throw new RangeError(`${fn}: out.${name} has length ${a.length}, needs ${n}`);
    else r[name] = a;
  }
  return r;
}

/**
 * Texture frames of every triangle. With \`opts.out = {frames, status}\`
 * (a Float32Array of T·9, a Uint8Array of T; either may be left out) the
 * results are written there — e.g. a BufferAttribute's array — instead of
 * into new arrays.
 * @returns {{frames: Float32Array, status: Uint8Array, triangles: number}}
 */
export function computeFrames(positions, uvs, indices, opts) {
  const fn = 'computeFrames';
  [indices, opts] = splitArgs(indices, opts);
  const clock = timer(opts?.timings);
  const { v, ix, t } = checkMesh(fn, positions, uvs, indices);
  const o = parseOptions(fn, opts);
  const res = outputs(fn, opts?.out, { frames: [Float32Array, 9 * t], status: [Uint8Array, t] });
  clock('validate');
  return withBuffers(
    [
      { bytes: positions.byteLength, input: positions },
      { bytes: uvs.byteLength, input: uvs },
      { bytes: ix ? ix.byteLength : 0, input: ix },
      { bytes: 36 * t },
      { bytes: t },
    ],
    ([pp, pu, pi, po, ps]) => {
      clock('copyIn');
      const rc = W.ts_frames(pp, pu, v, pi, t, ix ? 1 : 0, o.ruleCode, o.ruleK, o.depth, o.modeCode, po, ps);
      if (rc !== 0) throw new Error(`${fn}: ${wasmError()}`);
      clock('core');
      const buf = W.memory.buffer;
      res.frames.set(new Float32Array(buf, po, 9 * t));
      res.status.set(new Uint8Array(buf, ps, t));
      clock('copyOut');
      return { frames: res.frames, status: res.status, triangles: t };
    },
  );
}

/**
 * Unit texture-space directions normalise(M_t·L_i) of directional lights
 * (or, with `point: true`, of light positions seen from each centroid).
 * @returns {{directions: Float32Array, status: Uint8Array, triangles: number, lights: number}}
 */
export function transformLights(positions, uvs, indices, lights, opts) {
  const fn = 'transformLights';
  const clock = timer(opts?.timings);
  const { v, ix, t } = checkMesh(fn, positions, uvs, indices);
  checkFloat32(fn, 'lights', lights, 3);
  checkFinite(fn, 'lights', lights, 3, 'light');
  const o = parseOptions(fn, opts);
  const n = lights.length / 3;
  const res = outputs(fn, opts?.out, { directions: [Float32Array, 3 * t * n], status: [Uint8Array, t] });
  clock('validate');
  if (!o.point) {
    for (let i = 0; i < n; i++) {
      if (lights[3 * i] === 0 && lights[3 * i + 1] === 0 && lights[3 * i + 2] === 0) {
        throw new RangeError(`${fn}: lights: light ${i} is zero: a light direction must be non-zero`);
      }
    }
  }
  return withBuffers(
    [
      { bytes: positions.byteLength, input: positions },
      { bytes: uvs.byteLength, input: uvs },
      { bytes: ix ? ix.byteLength : 0, input: ix },
      { bytes: lights.byteLength, input: lights },
      { bytes: 12 * t * n },
      { bytes: t },
    ],
    ([pp, pu, pi, pl, po, ps]) => {
      clock('copyIn');
      const rc = W.ts_lights(pp, pu, v, pi, t, ix ? 1 : 0, o.ruleCode, o.ruleK, o.depth, o.modeCode, pl, n, o.point ? 1 : 0, po, ps);
      if (rc !== 0) throw new Error(`${fn}: ${wasmError()}`);
      clock('core');
      const buf = W.memory.buffer;
      res.directions.set(new Float32Array(buf, po, 3 * t * n));
      res.status.set(new Uint8Array(buf, ps, t));
      clock('copyOut');
      return { directions: res.directions, status: res.status, triangles: t, lights: n };
    },
  );
}

// ------------------------------------------------------------ helpers in JS

/**
 * Per-vertex frames by the Rust core (texspace::vertex): at each vertex the
 * angle-weighted mean of ∂p/∂s, ∂p/∂t and b/a over its OK triangles (corner
 * angles in positional space) and the normalised weighted normal, giving
 * M_v = [∂p/∂s; ∂p/∂t; (b/a)·n̂]. Triangles of opposite UV winding are never
 * averaged together: a vertex used by both is split in two, so the mesh is
 * re-indexed (`indices`, `remap` to the input vertex of each output vertex).
 * Degenerate triangles contribute nothing (their corners borrow from the
 * neighbours). Mode must be "direction".
 * @returns {{frames: Float32Array, vertexStatus: Uint8Array, remap: Uint32Array, indices: Uint32Array,
 *   vertices: number, triangleFrames: Float32Array, status: Uint8Array}}
 */
export function vertexFrames(positions, uvs, indices, opts) {
  const fn = 'vertexFrames';
  [indices, opts] = splitArgs(indices, opts);
  const clock = timer(opts?.timings);
  const { v, ix, t } = checkMesh(fn, positions, uvs, indices);
  const o = parseOptions(fn, opts);
  clock('validate');
  if (o.modeCode !== 0) throw new RangeError(`${fn}: per-vertex frames average the rows of M: mode must be "direction"`);
  const cap = 2 * v; // a vertex is split in two at most
  return withBuffers(
    [
      { bytes: positions.byteLength, input: positions },
      { bytes: uvs.byteLength, input: uvs },
      { bytes: ix ? ix.byteLength : 0, input: ix },
      { bytes: 36 * cap },
      { bytes: cap },
      { bytes: 4 * cap },
      { bytes: 12 * t },
      { bytes: 4 },
      { bytes: 36 * t },
      { bytes: t },
    ],
    ([pp, pu, pi, pf, ps, pr, pix, pn, ptf, pts]) => {
      clock('copyIn');
      // The per-triangle frames from the same copied-in mesh (checked once).
      const rt = W.ts_frames(pp, pu, v, pi, t, ix ? 1 : 0, o.ruleCode, o.ruleK, o.depth, 0, ptf, pts);
      if (rt !== 0) throw new Error(`${fn}: ${wasmError()}`);
      const rc = W.ts_vertex_frames(pp, pu, v, pi, t, ix ? 1 : 0, o.ruleCode, o.ruleK, o.depth, cap, pf, ps, pr, pix, pn);
      if (rc !== 0) throw new Error(`${fn}: ${wasmError()}`);
      const buf = W.memory.buffer;
      clock('core');
      const n = new Uint32Array(buf, pn, 1)[0];
      const r = {
        frames: new Float32Array(buf, pf, 9 * n).slice(),
        vertexStatus: new Uint8Array(buf, ps, n).slice(),
        remap: new Uint32Array(buf, pr, n).slice(),
        indices: new Uint32Array(buf, pix, 3 * t).slice(),
        vertices: n,
        triangleFrames: new Float32Array(buf, ptf, 9 * t).slice(),
        status: new Uint8Array(buf, pts, t).slice(),
      };
      clock('copyOut');
      return r;
    },
  );
}

/**
 * Anisotropy sqrt(l0/l1) of each frame's plane block (rows 0 and 1 of M:
 * h = |m0|², x = |m1|², r = m0·m1, Eq. 21–22); 1 for an isotropic binding.
 * Frames in vector mode (B) give the same value. Returns 1 for a zero block.
 */
export function anisotropy(frames) {
  if (!(frames instanceof Float32Array) || frames.length % 9 !== 0) {
    throw new TypeError('anisotropy: frames must be a Float32Array of T·9 floats');
  }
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
    const r = vertexFrames(positions, uvs, indices, frameOpts);
    return { frames: r.triangleFrames, status: r.status, triangles: r.status.length, vertexFrames: r };
  }
  return computeFrames(positions, uvs, indices, frameOpts);
}
