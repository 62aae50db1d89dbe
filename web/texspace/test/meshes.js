// Shared by the bit-for-bit tests (backends.test.js, resident.test.js):
// seeded random meshes with degenerate and mirrored triangles, the sizes
// around lane widths and chunk sizes, and a bit-pattern comparison. No
// tests of its own.
import assert from 'node:assert/strict';

export const bits = (a) => new Uint32Array(a.buffer, a.byteOffset, a.length);
export function sameBits(a, b, what, names = ['scalar', 'simd128']) {
  assert.equal(a.length, b.length, `${what}: length`);
  const x = bits(a);
  const y = bits(b);
  for (let i = 0; i < x.length; i++) {
    if (x[i] !== y[i]) assert.fail(`${what}: element ${i}: ${names[0]} ${a[i]} (0x${x[i].toString(16)}) vs ${names[1]} ${b[i]} (0x${y[i].toString(16)})`);
  }
}

/** SplitMix32-style seeded generator: uniform in [0, 1). */
export function rng(seed) {
  let s = seed >>> 0;
  return () => {
    s = (s + 0x9e3779b9) >>> 0;
    let z = s;
    z = Math.imul(z ^ (z >>> 16), 0x85ebca6b) >>> 0;
    z = Math.imul(z ^ (z >>> 13), 0xc2b2ae35) >>> 0;
    return ((z ^ (z >>> 16)) >>> 0) / 2 ** 32;
  };
}

/**
 * T triangles: indexed over a shared pool of vertices (so vertices are
 * shared and fans form), or a soup. Anisotropic, mirrored and degenerate
 * triangles by construction; coordinates of mixed magnitudes.
 */
export function randomMesh(t, indexed, seed) {
  const r = rng(seed);
  const nv = indexed ? Math.max(3, Math.ceil(t / 2) + 2) : 3 * t;
  const p = new Float32Array(3 * nv);
  const c = new Float32Array(2 * nv);
  const scale = [1, 1e-3, 1e3][seed % 3];
  for (let i = 0; i < nv; i++) {
    for (let k = 0; k < 3; k++) p[3 * i + k] = (r() * 4 - 2) * scale;
    c[2 * i] = r() * 3;
    c[2 * i + 1] = r() * 0.5 - 0.1;
  }
  let ix = null;
  if (indexed) {
    ix = new Uint32Array(3 * t);
    for (let i = 0; i < t; i++) {
      // Mostly local triangles (fans), some long ones.
      const a = Math.floor(r() * nv);
      for (let k = 0; k < 3; k++) ix[3 * i + k] = r() < 0.9 ? (a + Math.floor(r() * 5)) % nv : Math.floor(r() * nv);
    }
  }
  // Degenerate triangles: collinear positions, collinear uvs, a repeated corner.
  const corner = (tri, k) => (ix ? ix[3 * tri + k] : 3 * tri + k);
  for (let tri = 5; tri < t; tri += 97) {
    const [a, b, d] = [0, 1, 2].map((k) => corner(tri, k));
    if (tri % 3 === 0) for (let k = 0; k < 3; k++) p[3 * d + k] = 2 * p[3 * b + k] - p[3 * a + k];
    else if (tri % 3 === 1) for (let k = 0; k < 2; k++) c[2 * d + k] = 2 * c[2 * b + k] - c[2 * a + k];
    else if (ix) ix[3 * tri + 2] = ix[3 * tri];
  }
  return { p, c, ix };
}

// Around the SIMD lane width (4), the x86 tiles (8, 16), and the chunk sizes
// of the batch drivers and the rescaler (1024, 4096, 16384).
export const SIZES = [0, 1, 2, 3, 4, 5, 7, 8, 9, 15, 16, 17, 31, 33, 63, 64, 65, 127, 129, 1023, 1024, 1025, 4095, 4097, 16383, 16384, 16385];
export const RULE_CHOICES = ['estimate', 'isotropic', 'lower', 'upper', 'arithmetic', 'geometric', 'harmonic', 0.7];
