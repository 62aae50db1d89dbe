// The benchmarks' mesh: a three.js SphereGeometry(1, SEGMENTS, SEGMENTS)
// (indexed, position + normal + uv; 1000 segments: 1,998,000 triangles),
// with SEGMENTS and ROUNDS from the command line.
import { SphereGeometry } from 'three';

export function sphereFromArgs(defaultRounds) {
  const seg = Number(process.argv[2] ?? 1000);
  const rounds = Number(process.argv[3] ?? defaultRounds);
  const geometry = new SphereGeometry(1, seg, seg);
  const positions = geometry.attributes.position.array;
  const indices = geometry.index.array;
  const T = indices.length / 3;
  console.log(
    `three.js SphereGeometry(1, ${seg}, ${seg}): ${T.toLocaleString()} triangles, ${(positions.length / 3).toLocaleString()} vertices (${indices.constructor.name}); node ${process.version}`,
  );
  return { geometry, positions, uvs: geometry.attributes.uv.array, indices, T, V: positions.length / 3, rounds };
}
