// Types of texspace/three (three.js): frames as BufferGeometry attributes.
import type { BufferGeometry } from 'three';
import type { FrameOptions } from './index.js';

export interface FrameAttributeOptions extends Omit<FrameOptions, 'mode'> {
  /** Per-vertex frames (default true; vertices split at mirror boundaries) or per-triangle frames on a non-indexed geometry. */
  smooth?: boolean;
  /** The uv attribute (default "uv"). */
  uv?: string;
  /** Only "direction": the rows are those of M. */
  mode?: 'direction';
}

export interface FrameAttributeResult {
  /** Per triangle status codes (STATUS). */
  status: Uint8Array;
  /** Per output vertex status bits (smooth only). */
  vertexStatus: Uint8Array | undefined;
  /** Per output vertex: the input vertex it copies (smooth only). */
  remap: Uint32Array | undefined;
  triangles: number;
  vertices: number;
}

/**
 * Sets `tangent` (vec4, three.js/glTF convention: bitangent = cross(normal,
 * tangent.xyz)·w) and `texspaceRow0..2` (vec3 rows of the row-major M; note
 * that Matrix3.fromArray reads column-major) on the geometry, re-indexing
 * every attribute and morph attribute in place.
 */
export function setFrameAttributes(geometry: BufferGeometry, opts?: FrameAttributeOptions): FrameAttributeResult;
