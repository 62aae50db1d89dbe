"""``texspace.vertex_frames`` against ``texspace.frames`` on the same mesh.

    python python/bench_vertex.py [--triangles 4000000] [--repeats 5] [--threads N]

An indexed float32 UV sphere (``s`` stacks × ``2s`` segments, seam vertices
duplicated, radius jittered by ±5 % of the stack spacing), as ``texspace bench``
builds it. Each
repeat calls ``vertex_frames`` (re-indexed output: frames, remap, indices,
signs, status) and ``frames`` (a fresh ``(T, 3, 3)`` array, as a Python
caller gets it) one after the other, so both see the same machine load; the
medians and their ratio are printed, for ``threads=1`` and for the given
thread count (default: all cores). Not run by the tests.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

# Running this file puts python/ first on sys.path, where texspace/ is the
# source tree without its compiled module: use the installed package.
sys.path = [p for p in sys.path if os.path.realpath(p or ".") != os.path.dirname(os.path.realpath(__file__))]

import numpy as np  # noqa: E402
import texspace  # noqa: E402


def sphere(target: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    s = max(2, round((target / 4) ** 0.5))
    seg = 2 * s
    i, j = np.meshgrid(np.arange(s + 1), np.arange(seg + 1), indexing="ij")
    th, ph = np.pi * i / s, 2 * np.pi * j / seg
    r = 1 + 0.1 * (np.pi / s) * (np.random.default_rng(1999).random(th.shape) - 0.5)
    p = np.stack([r * np.sin(th) * np.cos(ph), r * np.sin(th) * np.sin(ph), r * np.cos(th)], -1).reshape(-1, 3)
    c = np.stack([j / seg, 1 - i / s], -1).reshape(-1, 2)
    w = seg + 1
    a = (np.arange(s)[:, None] * w + np.arange(seg)[None, :]).astype(np.uint32)
    up = np.stack([a, a + w, a + 1], -1)[1:].reshape(-1, 3)
    down = np.stack([a + 1, a + w, a + w + 1], -1)[:-1].reshape(-1, 3)
    return p.astype(np.float32), c.astype(np.float32), np.concatenate([up, down])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--triangles", type=int, default=4_000_000)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, default=None)
    args = ap.parse_args()
    p, c, ix = sphere(args.triangles)
    t = len(ix)
    print(f"{t} triangles, {len(p)} vertices (float32), median of {args.repeats}, alternating; "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}")
    for threads in [1, args.threads]:
        v_times, f_times = [], []
        texspace.vertex_frames(p, c, ix, threads=threads)  # warm up
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            texspace.vertex_frames(p, c, ix, threads=threads)
            v_times.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            texspace.frames(p, c, ix, threads=threads)
            f_times.append(time.perf_counter() - t0)
        v, f = statistics.median(v_times), statistics.median(f_times)
        name = "all" if threads is None else str(threads)
        print(f"  threads={name:>3}: vertex_frames {v * 1e9 / t:7.1f} ns/tri, frames {f * 1e9 / t:6.1f} ns/tri, "
              f"ratio {v / f:5.2f}")


if __name__ == "__main__":
    main()
