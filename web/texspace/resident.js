// Buffers that live in texspace's WebAssembly memory, for callers who want
// no copy: a frames buffer the results are written straight into, and a
// mesh whose inputs are uploaded once for repeated calls (the rule, the
// depth or the lights change; the mesh does not).
//
// The arrays these hand out are views of the module's linear memory. When
// that memory grows (any texspace call that allocates may grow it), every
// view made before is detached by the engine: it reads as empty (length 0)
// and texspace refuses it with a TypeError, so a stale view never reads
// other data. The getters (`fb.frames`, `mesh.positions`, …) make a new
// view when the memory has grown, so reading the property again always
// gives a live one. After `free()` the memory is reused: views held from
// before must not be read (the getters throw).
//
// Stateless at module level: index.js makes one set per module instance
// (per build of the core), and a buffer is accepted only by the instance
// (the memory) it was made in.

import { checkMesh, checkLights, checkBytes, parseOptions, outputs, copyOut, timer, typeName } from './checks.js';
import { CHUNK, framesByChunks } from './chunked.js';

/**
 * The resident API over one instance of the core: `core()` gives its
 * exports (compiling it on first use), `wasmError()` the last message.
 */
export function residentApi({ core, wasmError }) {
  /** framesBuffer object → {pf, ps, freed()}: only this instance's buffers are accepted. */
  const framesInternals = new WeakMap();

  /** Allocate \`bytes\` (checked first), or throw naming what it was for. */
  function alloc(fn, what, bytes) {
    checkBytes(fn, what, bytes);
    const p = core().ts_alloc(bytes);
    if (p === 0) throw new RangeError(`${fn}: out of WebAssembly memory (${what}: ${bytes.toLocaleString('en-US')} bytes more needed)`);
    return p;
  }

  /** A getter of a live view: made again when the memory has grown since (the old one is then detached). */
  function liveView(T, ptr, length) {
    let v = null;
    return () => {
      const buf = core().memory.buffer;
      if (v === null || v.buffer !== buf) v = new T(buf, ptr, length);
      return v;
    };
  }

  /** A copy of an input that is a view of this memory (allocating could detach it); else the input itself. */
  function ownInput(a) {
    return a && a.buffer === core().memory.buffer ? a.slice() : a;
  }

  function makeFramesBuffer(fn, triangles) {
    if (!Number.isSafeInteger(triangles) || triangles < 0) {
      throw new RangeError(`${fn}: triangles must be a non-negative integer, got ${typeof triangles === 'number' ? triangles : typeName(triangles)}`);
    }
    checkBytes(fn, 'the frames (36 bytes per triangle)', 36 * triangles);
    const pf = alloc(fn, 'the frames', 36 * triangles);
    let ps;
    try {
      ps = alloc(fn, 'the status', triangles);
    } catch (e) {
      core().ts_free(pf, 36 * triangles);
      throw e;
    }
    const frames = liveView(Float32Array, pf, 9 * triangles);
    const status = liveView(Uint8Array, ps, triangles);
    let freed = false;
    const live = (what) => {
      if (freed) throw new Error(`framesBuffer: ${what} of a freed buffer (its memory is reused)`);
    };
    const fb = Object.freeze({
      triangles,
      /** T·9 floats, a live view (row-major M of triangle t at [9t, 9t+9)). */
      get frames() {
        live('frames');
        return frames();
      },
      /** T status codes, a live view. */
      get status() {
        live('status');
        return status();
      },
      get freed() {
        return freed;
      },
      /** Release the memory (idempotent); the buffer is unusable afterwards. */
      free() {
        if (freed) return;
        freed = true;
        core().ts_free(pf, 36 * triangles);
        core().ts_free(ps, triangles);
      },
    });
    framesInternals.set(fb, { pf, ps, freed: () => freed });
    return fb;
  }

  /**
   * A frames buffer of \`triangles\` triangles in WebAssembly memory, for
   * \`computeFrames(…, { into })\` and \`meshBuffer(…).computeFrames({ into })\`:
   * the results are written there and no copy leaves the memory.
   */
  function framesBuffer(triangles) {
    return makeFramesBuffer('framesBuffer', triangles);
  }

  /** The pointers of \`into\`, after checking it is this instance's, not freed, and of \`t\` triangles. */
  function intoTarget(fn, into, t) {
    const b = framesInternals.get(into);
    if (!b) {
      throw new TypeError(`${fn}: into must be a framesBuffer() of this instance of texspace (each instance has its own WebAssembly memory), got ${typeName(into)}`);
    }
    if (b.freed()) throw new Error(`${fn}: into was freed`);
    if (into.triangles !== t) throw new RangeError(`${fn}: into holds ${into.triangles} triangles, but the mesh has ${t}`);
    return b;
  }

  /** \`out\` and \`into\` exclude each other. */
  function checkOutInto(fn, opts) {
    const has = (x) => x !== undefined && x !== null;
    if (has(opts?.out) && has(opts?.into)) {
      throw new TypeError(`${fn}: give out (arrays to copy the results into) or into (a framesBuffer to compute into), not both`);
    }
  }

  /**
   * Indices as the resident mesh keeps them: u32 (16- and 8-bit ones
   * widened exactly once, here; signed ones checked for negatives, with
   * the core's message), so that later calls neither widen nor allocate.
   * The range against the vertex count is the core's check, every call.
   */
  function u32Indices(fn, ix, v) {
    if (ix instanceof Int32Array) {
      for (let i = 0; i < ix.length; i++) {
        if (ix[i] < 0) {
          throw new RangeError(`${fn}: triangle ${(i / 3) | 0}, corner ${i % 3}: vertex index ${ix[i]} is out of range (there are ${v} vertices)`);
        }
      }
    }
    return ix;
  }

  /**
   * A mesh uploaded into WebAssembly memory once (one copy of each input;
   * indices kept as u32), for repeated calls that copy nothing in. Its
   * results are views of buffers it owns (valid until its next call of
   * the same function, or until \`free()\`), or go \`into\` a framesBuffer,
   * or are copied \`out\` into the caller's arrays.
   */
  function meshBuffer(positions, uvs, indices) {
    const fn = 'meshBuffer';
    const { v, ix, t } = checkMesh(fn, positions, uvs, indices);
    u32Indices(fn, ix, v);
    const nix = ix ? ix.length : 0;
    const sizes = [
      ['positions', positions.byteLength],
      ['uvs', uvs.byteLength],
      ['indices', 4 * nix],
    ];
    for (const [what, bytes] of sizes) checkBytes(fn, what, bytes);
    const inputs = [ownInput(positions), ownInput(uvs), ownInput(ix)];
    const W = core();
    const ptrs = [];
    try {
      for (const [what, bytes] of sizes) ptrs.push(alloc(fn, what, bytes));
    } catch (e) {
      ptrs.forEach((p, i) => W.ts_free(p, sizes[i][1]));
      throw e;
    }
    const [pp, pu, pi] = ptrs;
    const views = {
      positions: liveView(Float32Array, pp, 3 * v),
      uvs: liveView(Float32Array, pu, 2 * v),
      indices: ix ? liveView(Uint32Array, pi, nix) : () => null,
    };
    // Copied in after every allocation (growing detaches the views made before).
    views.positions().set(inputs[0]);
    views.uvs().set(inputs[1]);
    if (ix) views.indices().set(inputs[2]);

    let own = null; // the frames buffer computeFrames writes when given no \`into\`
    let slot = 0; // the module's VertexSlot of vertexFrames (0 until its first call)
    let chunkOut = null; // the CHUNK-triangle buffer computeFrames copies \`out\` through
    let lightsOut = null; // {pd, ps, bytes, n}: transformLights' directions and status
    let freed = false;
    const live = (what) => {
      if (freed) throw new Error(`meshBuffer: ${what} of a freed mesh (its memory is reused)`);
    };
    const kind = ix ? 1 : 0;

    function computeFrames(opts) {
      const fn = 'meshBuffer.computeFrames';
      live('computeFrames');
      const clock = timer(opts?.timings);
      const o = parseOptions(fn, opts);
      checkOutInto(fn, opts);
      const res = outputs(fn, opts?.out, { frames: [Float32Array, 9 * t], status: [Uint8Array, t] });
      const into = opts?.into ?? null;
      if (into === null && opts?.out !== undefined && opts.out !== null) {
        // Copied out CHUNK triangles at a time through a small buffer of
        // the mesh's own (chunked.js), not through a whole frames buffer.
        const c = (chunkOut ??= makeFramesBuffer(fn, Math.min(t, CHUNK)));
        const { pf, ps } = framesInternals.get(c);
        const frames = res.frames ?? new Float32Array(9 * t);
        const status = res.status ?? new Uint8Array(t);
        clock('validate');
        const W = core();
        const call = (first, n) => W.ts_frames_range(pp, pu, v, pi, nix, kind, o.ruleCode, o.ruleK, o.depth, o.modeCode, first, n, pf, ps);
        framesByChunks(W, fn, wasmError, call, t, c.triangles, pf, ps, frames, status, clock);
        return { frames, status, triangles: t };
      }
      const fb = into ?? (own ??= makeFramesBuffer(fn, t));
      const b = into ? intoTarget(fn, into, t) : framesInternals.get(own);
      clock('validate');
      const rc = core().ts_frames(pp, pu, v, pi, nix, kind, o.ruleCode, o.ruleK, o.depth, o.modeCode, b.pf, b.ps);
      if (rc !== 0) throw new RangeError(`${fn}: ${wasmError()}`);
      clock('core');
      if (opts?.out === undefined || opts.out === null) return { frames: fb.frames, status: fb.status, triangles: t };
      const frames = copyOut(fb.frames, res.frames);
      const status = copyOut(fb.status, res.status);
      clock('copyOut');
      return { frames, status, triangles: t };
    }

    function transformLights(lights, opts) {
      const fn = 'meshBuffer.transformLights';
      live('transformLights');
      const clock = timer(opts?.timings);
      const o = parseOptions(fn, opts);
      const n = checkLights(fn, lights, o.point);
      const res = outputs(fn, opts?.out, { directions: [Float32Array, 3 * t * n], status: [Uint8Array, t] });
      const bytes = 12 * t * n;
      checkBytes(fn, 'the directions (12 bytes per triangle and light)', bytes);
      if (lightsOut === null || lightsOut.n !== n) {
        const next = { pd: alloc(fn, 'the directions', bytes), ps: 0, bytes, n };
        try {
          next.ps = alloc(fn, 'the status', t);
        } catch (e) {
          core().ts_free(next.pd, bytes);
          throw e;
        }
        releaseLights();
        next.directions = liveView(Float32Array, next.pd, 3 * t * n);
        next.status = liveView(Uint8Array, next.ps, t);
        lightsOut = next;
      }
      const l = ownInput(lights);
      const pl = alloc(fn, 'lights', l.byteLength);
      try {
        new Float32Array(core().memory.buffer, pl, l.length).set(l);
        clock('validate');
        const rc = core().ts_lights(pp, pu, v, pi, nix, kind, o.ruleCode, o.ruleK, o.depth, o.modeCode, pl, n, o.point ? 1 : 0, lightsOut.pd, lightsOut.ps);
        if (rc !== 0) throw new RangeError(`${fn}: ${wasmError()}`);
      } finally {
        core().ts_free(pl, l.byteLength);
      }
      clock('core');
      if (opts?.out === undefined || opts.out === null) return { directions: lightsOut.directions(), status: lightsOut.status(), triangles: t, lights: n };
      const directions = copyOut(lightsOut.directions(), res.directions);
      const status = copyOut(lightsOut.status(), res.status);
      clock('copyOut');
      return { directions, status, triangles: t, lights: n };
    }

    /** Per-vertex frames into the mesh's own slot in the module (crates/texspace-wasm slot.rs): views out, no copies. */
    function vertexFrames(opts) {
      const fn = 'meshBuffer.vertexFrames';
      live('vertexFrames');
      const clock = timer(opts?.timings);
      const o = parseOptions(fn, opts);
      if (o.modeCode !== 0) throw new RangeError(`${fn}: per-vertex frames average the rows of M: mode must be "direction"`);
      if (opts?.triangles) throw new TypeError(`${fn}: the per-triangle frames are mesh.computeFrames()'s (triangles is not taken here)`);
      const W = core();
      if (slot === 0) slot = W.ts_vertex_slot_new();
      clock('validate');
      const rc = W.ts_vertex_slot_frames(slot, pp, pu, v, pi, nix, kind, o.ruleCode, o.ruleK, o.depth);
      if (rc !== 0) throw new RangeError(`${fn}: ${wasmError()}`);
      clock('core');
      const n = W.ts_vertex_slot_count(slot);
      const buf = W.memory.buffer;
      const at = (field) => W.ts_vertex_slot_ptr(slot, field);
      return {
        frames: new Float32Array(buf, at(0), 9 * n),
        vertexStatus: new Uint8Array(buf, at(1), n),
        remap: new Uint32Array(buf, at(2), n),
        indices: new Uint32Array(buf, at(3), 3 * t),
        vertices: n,
        triangles: t,
      };
    }

    function releaseLights() {
      if (lightsOut === null) return;
      core().ts_free(lightsOut.pd, lightsOut.bytes);
      core().ts_free(lightsOut.ps, t);
      lightsOut = null;
    }

    return Object.freeze({
      vertices: v,
      triangles: t,
      /** V·3 floats, a live, writable view (write new positions here for an animated mesh). */
      get positions() {
        live('positions');
        return views.positions();
      },
      /** V·2 floats, a live, writable view. */
      get uvs() {
        live('uvs');
        return views.uvs();
      },
      /** T·3 u32 (the given indices, widened), a live view; null for a soup. */
      get indices() {
        live('indices');
        return views.indices();
      },
      get freed() {
        return freed;
      },
      computeFrames,
      transformLights,
      vertexFrames,
      /** Release the inputs and the result buffers it owns (idempotent; not a framesBuffer given as \`into\`). */
      free() {
        if (freed) return;
        freed = true;
        ptrs.forEach((p, i) => core().ts_free(p, sizes[i][1]));
        own?.free();
        chunkOut?.free();
        if (slot !== 0) core().ts_vertex_slot_free(slot);
        releaseLights();
      },
    });
  }

  return { framesBuffer, meshBuffer, intoTarget, checkOutInto };
}
