// Frames a cache-sized range at a time: the core computes CHUNK triangles
// into a small buffer of WebAssembly memory and that range is copied into
// the caller's (or a new) array while it is still in cache, instead of the
// whole mesh's frames being written to WebAssembly memory and read back
// from main memory for one big copy; and u32 indices are copied in a range
// at a time (index.js), read by the core from cache. The same results, bit
// for bit (the core's ranges are the whole call's triangles; a triangle is
// named by its number in the whole mesh), about a third less memory
// traffic for the frames (BENCHMARKS.md, "The browser, fifth stop").

/** Triangles per core call when frames are copied out (576 KiB of frames: inside a core's L2). */
export const CHUNK = 16384;

/**
 * Run `call(first, count)` (a core call for those triangles, into `po`,
 * `ps`: 9·chunk floats and chunk bytes) for consecutive ranges of at most
 * `chunk` of the `t` triangles — once with count 0 for an empty mesh, so
 * that its arguments are still checked — and copy each range into
 * `frames` (9·t floats) and `status` (t bytes), or nothing when `frames`
 * is null (the calls computed in place). Throws the core's error as a
 * RangeError naming `fn`; on an error, the ranges before the failing one
 * have been copied. `clock` gets the phases 'core' and 'copyOut'.
 */
export function framesByChunks(W, fn, wasmError, call, t, chunk, po, ps, frames, status, clock) {
  let buf = null;
  let f = null;
  let s = null;
  let first = 0;
  do {
    const n = Math.min(chunk, t - first);
    if (call(first, n) !== 0) throw new RangeError(`${fn}: ${wasmError()}`);
    clock('core');
    if (frames === null) {
      // Computed in place (into a framesBuffer): nothing to copy.
      first += n;
      continue;
    }
    // (Views made again only if a call grew the memory, which detaches them.)
    if (W.memory.buffer !== buf) {
      buf = W.memory.buffer;
      f = new Float32Array(buf, po, 9 * chunk);
      s = new Uint8Array(buf, ps, chunk);
    }
    if (n === chunk) {
      frames.set(f, 9 * first);
      status.set(s, first);
    } else if (n > 0) {
      frames.set(f.subarray(0, 9 * n), 9 * first);
      status.set(s.subarray(0, n), first);
    }
    clock('copyOut');
    first += n;
  } while (first < t);
}
