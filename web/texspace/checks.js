// The argument checks of the texspace package that need no pass over the
// data (types, lengths, options) and the small pieces every entry point
// shares (outputs, timings). Stateless: the module instances of index.js
// (one per build, e.g. the tests' scalar and SIMD128 side by side) share it.
// Index ranges and non-finite coordinates are checked by the core, in its
// own pass (crates/texspace-wasm), with messages naming the triangle or
// vertex.

/** Named normal-scale rules in the order of the ABI's rule codes (SPEC §4). */
export const RULES = Object.freeze(['isotropic', 'lower', 'upper', 'arithmetic', 'geometric', 'harmonic', 'estimate']);

export function typeName(x) {
  if (x === null) return 'null';
  if (x === undefined) return 'undefined';
  return x.constructor?.name ?? typeof x;
}

/**
 * Whether a typed array's buffer is detached (transferred to a worker, or
 * a view of texspace's WebAssembly memory taken before the memory grew):
 * it then reads as empty. ArrayBuffer.prototype.detached where the engine
 * has it (Node 22, current browsers); else a buffer of byte length 0 that
 * no view can be made on.
 */
export function isDetached(a) {
  const buf = a.buffer;
  if (typeof buf.detached === 'boolean') return buf.detached;
  if (buf.byteLength !== 0) return false;
  try {
    new Uint8Array(buf);
    return false;
  } catch {
    return true;
  }
}

/** A TypeError for an argument whose buffer is detached (an empty array is not taken for it). */
export function checkAttached(fn, what, a) {
  if (a.length === 0 && isDetached(a)) {
    throw new TypeError(
      `${fn}: ${what} is a view of a detached ArrayBuffer (transferred, or a view of texspace's WebAssembly memory taken before the memory grew: read the buffer's property again for a live view)`,
    );
  }
}

export function checkFloat32(fn, what, a, per) {
  if (!(a instanceof Float32Array)) {
    const hint = ArrayBuffer.isView(a) || Array.isArray(a) ? ` (convert it with new Float32Array(${what}))` : '';
    throw new TypeError(`${fn}: ${what} must be a Float32Array, got ${typeName(a)}${hint}`);
  }
  checkAttached(fn, what, a);
  if (a.length % per !== 0) {
    throw new RangeError(`${fn}: ${what} has length ${a.length}, not a multiple of ${per} (${per} floats per ${what === 'lights' ? 'light' : 'vertex'})`);
  }
}

/**
 * The checks of a light array (a few values: done here): Float32Array of
 * N·3, finite, and (directions, not \`point\` positions) non-zero.
 * Returns N.
 */
export function checkLights(fn, lights, point) {
  checkFloat32(fn, 'lights', lights, 3);
  for (let i = 0; i < lights.length; i++) {
    if (!Number.isFinite(lights[i])) {
      throw new RangeError(`${fn}: lights: light ${(i / 3) | 0} has a non-finite coordinate (${'xyz'[i % 3]} = ${lights[i]})`);
    }
  }
  const n = lights.length / 3;
  if (!point) {
    for (let i = 0; i < n; i++) {
      if (lights[3 * i] === 0 && lights[3 * i + 1] === 0 && lights[3 * i + 2] === 0) {
        throw new RangeError(`${fn}: lights: light ${i} is zero: a light direction must be non-zero`);
      }
    }
  }
  return n;
}

// Index arrays by ABI kind code (crates/texspace-wasm INDEX_KINDS): the
// core widens 16-, 8- and signed 32-bit indices itself and checks every
// index against the vertex count.
export const INDEX_KINDS = new Map([
  [Uint32Array, 1],
  [Uint16Array, 2],
  [Uint8Array, 3],
  [Int32Array, 4],
]);

/** The index kind code (0: none), after the checks that need no pass over the array. */
export function indexKind(fn, indices, vertices) {
  if (indices === null || indices === undefined) {
    if (vertices % 3 !== 0) {
      throw new RangeError(
        `${fn}: without indices the vertices are consecutive triples, but there are ${vertices} (not a multiple of 3)`,
      );
    }
    return 0;
  }
  const kind = INDEX_KINDS.get(indices.constructor);
  if (!kind) {
    throw new TypeError(`${fn}: indices must be a Uint32Array, Uint16Array, Uint8Array or Int32Array (or null), got ${typeName(indices)}`);
  }
  checkAttached(fn, 'indices', indices);
  if (indices.length % 3 !== 0) {
    throw new RangeError(`${fn}: indices has length ${indices.length}, not a multiple of 3 (3 per triangle)`);
  }
  return kind;
}

/** Parse {rule, depth, mode} into ABI codes. */
export function parseOptions(fn, opts) {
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

export function splitArgs(indices, opts) {
  // computeFrames(positions, uvs, opts) is allowed: indices omitted.
  if (opts === undefined && indices !== null && indices !== undefined && !ArrayBuffer.isView(indices) && !Array.isArray(indices) && typeof indices === 'object') {
    return [null, indices];
  }
  return [indices, opts];
}

/**
 * The argument checks that need no pass over the data (types, lengths):
 * index ranges and non-finite coordinates are checked by the core, in its
 * own pass (crates/texspace-wasm), with messages naming the triangle or
 * vertex.
 */
export function checkMesh(fn, positions, uvs, indices) {
  checkFloat32(fn, 'positions', positions, 3);
  checkFloat32(fn, 'uvs', uvs, 2);
  const v = positions.length / 3;
  if (uvs.length / 2 !== v) {
    throw new RangeError(`${fn}: positions has ${v} vertices but uvs has ${uvs.length / 2}: need one texture coordinate per vertex`);
  }
  const kind = indexKind(fn, indices, v);
  const ix = kind ? indices : null;
  return { v, ix, kind, t: ix ? ix.length / 3 : v / 3 };
}

/** The results leave wasm memory in one copy: into the caller's array, or a new one (slice). */
export function copyOut(view, into) {
  if (!into) return view.slice();
  into.set(view);
  return into;
}

/**
 * \`opts.timings\` (an object, for profiling): each phase's milliseconds
 * (validate, copyIn, core, copyOut) are added to it. Returns a function
 * that closes the current phase under a name (a no-op without timings).
 */
export function timer(timings) {
  if (!timings || typeof timings !== 'object') return () => {};
  let t0 = performance.now();
  return (phase) => {
    const t1 = performance.now();
    timings[phase] = (timings[phase] ?? 0) + (t1 - t0);
    t0 = t1;
  };
}

/**
 * Output arrays from \`opts.out\`, checked (type and length); a name left
 * out is null (a new array is made when the results are copied out).
 * \`sizes\` maps each name to [constructor, length].
 */
export function outputs(fn, out, sizes) {
  if (out !== undefined && out !== null && typeof out !== 'object') throw new TypeError(`${fn}: out must be an object of typed arrays, got ${typeName(out)}`);
  const r = {};
  for (const [name, [T, n]] of Object.entries(sizes)) {
    const a = out?.[name];
    if (a === undefined || a === null) r[name] = null;
    else if (!(a instanceof T)) throw new TypeError(`${fn}: out.${name} must be a ${T.name}, got ${typeName(a)}`);
    else {
      checkAttached(fn, `out.${name}`, a);
      if (a.length !== n) throw new RangeError(`${fn}: out.${name} has length ${a.length}, needs ${n}`);
      r[name] = a;
    }
  }
  return r;
}

/**
 * The largest single allocation in wasm32 linear memory: the core's
 * allocator takes sizes up to isize::MAX (2 GiB − 1) aligned to 8, and a
 * size of 4 GiB or more would wrap when passed as a 32-bit length.
 */
export const MAX_ALLOC = 2 ** 31 - 8;

/** A RangeError, before anything is allocated, for a buffer wasm32 cannot hold. */
export function checkBytes(fn, what, bytes) {
  if (!(Number.isSafeInteger(bytes) && bytes >= 0 && bytes <= MAX_ALLOC)) {
    throw new RangeError(`${fn}: ${what} needs ${bytes.toLocaleString('en-US')} bytes, more than one WebAssembly (wasm32) allocation can hold (${MAX_ALLOC.toLocaleString('en-US')})`);
  }
}
