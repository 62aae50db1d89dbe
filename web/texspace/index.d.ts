// Types of the texspace npm package (index.js).

/** Named normal-scale rules (SPEC §4). */
export type RuleName = 'isotropic' | 'lower' | 'upper' | 'arithmetic' | 'geometric' | 'harmonic' | 'estimate';

export const RULES: readonly RuleName[];

/** Status codes per triangle (SPEC §6); 1 and 2 combine to 3. */
export const STATUS: Readonly<{
  OK: 0;
  DEGENERATE_POSITIONS: 1;
  DEGENERATE_UVS: 2;
  NON_FINITE: 4;
  OUT_OF_RANGE: 8;
}>;

/** The two builds of the core. */
export type Backend = 'simd128' | 'scalar';

export const BACKENDS: readonly Backend[];

export interface InitOptions {
  /**
   * Which build: "auto" (default) takes the SIMD128 build where the engine
   * validates it, else the scalar one; "scalar" forces the scalar build;
   * "simd128" fails where SIMD is not supported. In Node the environment
   * variable TEXSPACE_BACKEND does the same. The first call decides.
   */
  backend?: 'auto' | Backend;
}

/**
 * Instantiate the WebAssembly core asynchronously (no top-level await in
 * the module). Every function is synchronous once it has resolved; one
 * called earlier compiles the module synchronously on first use (Node,
 * workers, browser main threads for modules under 8 MB).
 */
export function init(opts?: InitOptions): Promise<void>;

/** The build in use, or null before the core is loaded. */
export function backend(): Backend | null;

/** `await ready` is `await init()` (a thenable: importing instantiates nothing; kept for older code). */
export const ready: PromiseLike<void> & { catch(onRejected: (e: unknown) => unknown): Promise<unknown>; finally(f: () => void): Promise<void> };

export interface FrameOptions {
  /** The normal-scale rule b/a: a name, or a fixed positive number. Default "estimate". */
  rule?: RuleName | number;
  /** Multiplier on the rule's b/a (bump depth); positive. Default 1. */
  depth?: number;
  /** "direction": M = (B⁻¹)ᵀ (default); "vector": B. */
  mode?: 'direction' | 'vector' | 'M' | 'B';
  /** For profiling: each phase's milliseconds (validate, copyIn, core, copyOut) are added to this object. */
  timings?: Record<string, number>;
}

export interface ComputeFramesOptions extends FrameOptions {
  /**
   * Arrays to copy the results into instead of new ones (e.g. a
   * BufferAttribute's array): frames T·9, status T. Not with `into`. Filled
   * a range of triangles at a time: a call that throws may leave the ranges
   * before the bad triangle written.
   */
  out?: { frames?: Float32Array; status?: Uint8Array };
  /**
   * A framesBuffer(T) of this instance: the results are computed straight
   * into it (WebAssembly memory, no copy out) and the result's arrays are
   * its views. Not with `out`.
   */
  into?: FramesBuffer;
}

export interface LightOptions extends FrameOptions {
  /** Lights are positions: the direction is from each triangle's centroid. */
  point?: boolean;
  /** Arrays to write into instead of new ones: directions T·N·3, status T. */
  out?: { directions?: Float32Array; status?: Uint8Array };
}

export type IndexArray = Uint32Array | Uint16Array | Uint8Array | Int32Array;

export interface FramesResult {
  /** T·9 floats: triangle t's row-major 3×3 at [9t, 9t+9). */
  frames: Float32Array;
  /** T status codes (0 ok; see STATUS). Non-OK triangles get a finite fallback matrix. */
  status: Uint8Array;
  triangles: number;
}

export interface LightsResult {
  /** T·N·3 floats: unit direction of light i for triangle t at [3(tN+i), +3). */
  directions: Float32Array;
  status: Uint8Array;
  triangles: number;
  lights: number;
}

/**
 * Texture frames of every triangle.
 * @param positions V·3 floats (xyz per vertex)
 * @param uvs V·2 floats (st per vertex), used as given
 * @param indices T·3 vertex indices, or null/omitted for consecutive triples
 * @throws TypeError for a wrong array type; RangeError for a bad length, an
 *   index out of range (naming the triangle and corner), a non-finite value
 *   (naming the vertex), or a bad option.
 */
export function computeFrames(positions: Float32Array, uvs: Float32Array, indices?: IndexArray | null, opts?: ComputeFramesOptions): FramesResult;
export function computeFrames(positions: Float32Array, uvs: Float32Array, opts: ComputeFramesOptions): FramesResult;

/**
 * Unit texture-space light directions normalise(M_t·L_i).
 * @param lights N·3 floats: directions (non-zero) or, with point, positions
 */
export function transformLights(
  positions: Float32Array,
  uvs: Float32Array,
  indices: IndexArray | null | undefined,
  lights: Float32Array,
  opts?: LightOptions,
): LightsResult;

export interface VertexFramesResult {
  /** V'·9 floats: M of each output vertex (angle-weighted, by the Rust core). */
  frames: Float32Array;
  /** V' vertex status bits: 1 borrowed (some incident triangles degenerate), 2 fallback, 4 split at a mirror boundary. */
  vertexStatus: Uint8Array;
  /** V': the input vertex each output vertex copies. */
  remap: Uint32Array;
  /** T·3: the triangles, in input order, over the output vertices. */
  indices: Uint32Array;
  /** V'. */
  vertices: number;
  /** T. */
  triangles: number;
  /** T·9 floats: the per-triangle frames (with `triangles: true` only). */
  triangleFrames?: Float32Array;
  /** T triangle status codes (with `triangles: true` only). */
  status?: Uint8Array;
}

export interface VertexFramesOptions extends FrameOptions {
  /** Also return the per-triangle frames and status (computed once, in the same call). Default false. */
  triangles?: boolean;
  mode?: 'direction' | 'M';
}

/**
 * Per-vertex frames by the Rust core, re-indexed where vertices split.
 * @throws RangeError for an index out of range or a non-finite coordinate
 *   of a vertex a triangle uses (checked by the core), TypeError as computeFrames.
 */
export function vertexFrames(positions: Float32Array, uvs: Float32Array, indices: IndexArray | null | undefined, opts: VertexFramesOptions & { triangles: true }): VertexFramesResult & { triangleFrames: Float32Array; status: Uint8Array };
export function vertexFrames(positions: Float32Array, uvs: Float32Array, indices?: IndexArray | null, opts?: VertexFramesOptions): VertexFramesResult;
export function vertexFrames(positions: Float32Array, uvs: Float32Array, opts: VertexFramesOptions): VertexFramesResult;

export interface VertexRescaler {
  /** V'. */
  readonly vertices: number;
  /** b/a (depth included) of each output vertex under `opts` (rule, depth); row 2 of vertex frame v is scales[v]·n̂_v. */
  normalScales(opts?: FrameOptions, out?: Float32Array): Float32Array;
}

/**
 * For rule and depth controls on per-vertex frames: the b/a of each output
 * vertex of `vf` (vertexFrames of the same mesh) under any rule and depth,
 * without building the fans again (one core call makes a table of every
 * rule; each normalScales() is one pass over the output vertices).
 */
export function vertexRescaler(positions: Float32Array, uvs: Float32Array, indices: IndexArray | null | undefined, vf: Pick<VertexFramesResult, 'indices' | 'vertices'>): VertexRescaler;

/** sqrt(l0/l1) of each frame's plane block (1: isotropic). */
export function anisotropy(frames: Float32Array): Float32Array;

/** The parts of a THREE.BufferAttribute (or InterleavedBufferAttribute) that are read. */
export interface AttributeLike {
  readonly array: ArrayLike<number>;
  itemSize: number;
  count: number;
  normalized?: boolean;
  isInterleavedBufferAttribute?: boolean;
  getX(i: number): number;
  getY(i: number): number;
  getZ(i: number): number;
}

/**
 * The parts of a THREE.BufferGeometry that are read. The index is typed as
 * three types it (any typed array); at run time it must hold integers
 * (Uint8/16/32Array or Int32Array; anything else is a TypeError).
 */
export interface GeometryLike {
  readonly attributes: { readonly [name: string]: AttributeLike | undefined };
  readonly index: { readonly array: ArrayLike<number> } | null;
}

export interface GeometryOptions extends FrameOptions {
  /** Name of the uv attribute (default "uv"). */
  uv?: string;
  /** Also compute per-vertex frames. */
  smooth?: boolean;
}

export function framesFromGeometry(geometry: GeometryLike, opts?: GeometryOptions): FramesResult & { vertexFrames?: VertexFramesResult };

/**
 * Frames and status codes of T triangles in texspace's WebAssembly memory
 * (from `framesBuffer(T)`), written by `computeFrames(…, { into })` or
 * `meshBuffer(…).computeFrames({ into })` with no copy out.
 *
 * Lifetime of the views: `frames` and `status` are views of the module's
 * linear memory, made again by the getter when the memory has grown. A
 * view held across another texspace call may be detached by that call
 * (any call that allocates can grow the memory): it then reads as empty
 * (length 0), never as other data, and texspace refuses it with a
 * TypeError. Read the property again after other texspace calls (e.g.
 * `attribute.array = fb.frames` before setting `needsUpdate`). After
 * `free()` the memory is reused: do not read views held from before.
 */
export interface FramesBuffer {
  /** T. */
  readonly triangles: number;
  /** T·9 floats, a live view: triangle t's row-major 3×3 at [9t, 9t+9). */
  readonly frames: Float32Array;
  /** T status codes, a live view. */
  readonly status: Uint8Array;
  /** True after free(). */
  readonly freed: boolean;
  /** Release the memory (idempotent); the getters throw afterwards. */
  free(): void;
}

/**
 * A buffer of `triangles` frames in WebAssembly memory, for `into`.
 * @throws RangeError for a count that is not a non-negative integer, or
 *   too large for wasm32 (checked before anything is allocated).
 */
export function framesBuffer(triangles: number): FramesBuffer;

/**
 * A mesh uploaded once into WebAssembly memory (from `meshBuffer`): its
 * calls copy nothing in. Without `out` or `into` the results are views of
 * buffers the mesh owns, overwritten by its next call of the same function
 * and released by `free()`; after the first call (and, for lights, with
 * the same light count) a call allocates nothing, so those views stay
 * attached across the mesh's own calls. The lifetime rules of FramesBuffer
 * hold for every view.
 */
export interface MeshBuffer {
  /** V. */
  readonly vertices: number;
  /** T. */
  readonly triangles: number;
  /** V·3 floats, a live, writable view: write new positions here (an animated mesh); the core checks them every call. */
  readonly positions: Float32Array;
  /** V·2 floats, a live, writable view. */
  readonly uvs: Float32Array;
  /** T·3 indices (the given ones, widened to u32), a live, writable view; null for a soup. */
  readonly indices: Uint32Array | null;
  /** True after free(). */
  readonly freed: boolean;
  /** Frames of every triangle (as computeFrames) of the uploaded mesh. */
  computeFrames(opts?: ComputeFramesOptions): FramesResult;
  /** Unit texture-space light directions (as transformLights) of the uploaded mesh. */
  transformLights(lights: Float32Array, opts?: LightOptions): LightsResult;
  /**
   * Per-vertex frames (as vertexFrames, without `triangles`) of the uploaded
   * mesh: the arrays are views of buffers the mesh owns, overwritten by its
   * next vertexFrames call (which, after the first, allocates nothing).
   */
  vertexFrames(opts?: FrameOptions): VertexFramesResult;
  /** Release the inputs and the result buffers the mesh owns (idempotent; not a framesBuffer given as `into`). */
  free(): void;
}

/**
 * Upload a mesh once (one copy of each input) for repeated calls, e.g. when
 * the rule, the depth or the lights change.
 * @throws as computeFrames for the arrays (types, lengths; a negative Int32
 *   index, naming the triangle and corner); index ranges and non-finite
 *   coordinates are checked by the core on every call.
 */
export function meshBuffer(positions: Float32Array, uvs: Float32Array, indices?: IndexArray | null): MeshBuffer;
