#!/usr/bin/env python3
"""Whole-file benchmarks (issue 12): a 2M-triangle normal-mapped .glb to a
.glb with tangents, against glTF Transform's `tangents`; `frames MESH --out
F.npy` against reading the mesh alone; `stats` against `frames`.

Every command runs ROUNDS times, the commands interleaved round by round
(so a busy spell of a shared machine hits them all alike), each under
`/usr/bin/time -v` for its wall time and peak RSS. Reports the median of
each and the ratios, as Markdown. Run through `bench/gltf/run.sh`, which
installs glTF Transform, builds the binaries and makes the meshes.

    python3 bench/gltf/run.py --bin target/release/texspace \
        --read target/release/examples/read_mesh --gltf-transform bench/gltf/node_modules/.bin/gltf-transform \
        --meshes bench/out/gltf --rounds 3 --out bench/out/gltf/report.md
"""
import argparse
import os
import re
import statistics
import subprocess
import sys


def timed(cmd):
    """(wall seconds, peak RSS bytes) of one run, or raises with its stderr."""
    p = subprocess.run(["/usr/bin/time", "-v", *cmd], capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"failed ({p.returncode}): {' '.join(cmd)}\n{p.stderr[-3000:]}")
    wall = re.search(r"Elapsed \(wall clock\) time.*: (?:(\d+):)?(\d+):([\d.]+)", p.stderr)
    h, m, s = wall.groups()
    secs = int(h or 0) * 3600 + int(m) * 60 + float(s)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", p.stderr).group(1)) * 1024
    return secs, rss


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--read", required=True, help="the read_mesh example (reads a mesh, nothing else)")
    ap.add_argument("--gltf-transform", required=True)
    ap.add_argument("--meshes", required=True, help="folder with sphere.glb, sphere.ply, sphere.obj")
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--out", required=True)
    ap.add_argument("--before-bin", help="an older texspace binary: its stats, in the same rounds")
    ap.add_argument("--before-read", help="an older read_mesh example: its reads of the .ply and .obj, in the same rounds")
    ap.add_argument("--skip-tangents", action="store_true", help="leave out the three glTF-with-tangents commands")
    a = ap.parse_args()
    d = a.meshes
    glb = os.path.join(d, "sphere.glb")
    o = lambda n: os.path.join(d, n)
    cmds = {} if a.skip_tangents else {
        "gltf-transform tangents": [a.gltf_transform, "tangents", glb, o("gt.glb")],
        "texspace --tangent texspace": [a.bin, "frames", glb, "--out", o("ts.glb"), "--tangent", "texspace"],
        "texspace --tangent mikktspace": [a.bin, "frames", glb, "--out", o("mk.glb"), "--tangent", "mikktspace"],
        # The same in one MikkTSpace call (pieces larger than the mesh).
        "texspace --tangent mikktspace, one call": ["env", "TEXSPACE_MIKK_PIECE_TRIANGLES=4000000000", a.bin, "frames", glb, "--out", o("mk1.glb"), "--tangent", "mikktspace"],
    }
    for ext in ["glb", "ply", "obj"]:
        m = o(f"sphere.{ext}")
        cmds[f"read {ext}"] = [a.read, m]
        if a.before_read and ext != "glb":
            cmds[f"read {ext} (before)"] = [a.before_read, m]
        cmds[f"frames {ext} --out F.npy"] = [a.bin, "frames", m, "--out", o(f"F-{ext}.npy")]
        cmds[f"stats {ext}"] = [a.bin, "stats", m]
        if a.before_bin:
            cmds[f"stats {ext} (before)"] = [a.before_bin, "stats", m]
    runs = {k: [] for k in cmds}
    load0 = os.getloadavg()[0]
    for r in range(a.rounds):
        for k, c in cmds.items():
            runs[k].append(timed(c))
            print(f"round {r + 1}/{a.rounds}: {k}: {runs[k][-1][0]:.2f} s, {runs[k][-1][1] / 2**20:.0f} MiB", file=sys.stderr, flush=True)
    med = {k: (statistics.median(x[0] for x in v), statistics.median(x[1] for x in v)) for k, v in runs.items()}
    size = lambda p: os.path.getsize(p)
    mib = lambda b: f"{b / 2**20:.0f}"
    tri = re.search(r"(\d+) triangles", subprocess.run([a.read, glb], capture_output=True, text=True).stdout).group(1)
    lines = [
        f"Sphere: {int(tri):,} triangles; sphere.glb {mib(size(glb))} MiB, sphere.ply {mib(size(o('sphere.ply')))} MiB, sphere.obj {mib(size(o('sphere.obj')))} MiB.",
        f"Median of {a.rounds} rounds, commands interleaved; `nproc` = {os.cpu_count()}, load average at the start {load0:.1f}, at the end {os.getloadavg()[0]:.1f}.",
        "",
        "| command | wall s | peak RSS MiB | output MiB |",
        "|---|---:|---:|---:|",
    ]
    outs = {"gltf-transform tangents": o("gt.glb"), "texspace --tangent texspace": o("ts.glb"), "texspace --tangent mikktspace": o("mk.glb"), "texspace --tangent mikktspace, one call": o("mk1.glb")}
    for ext in ["glb", "ply", "obj"]:
        outs[f"frames {ext} --out F.npy"] = o(f"F-{ext}.npy")
    for k, (s, rss) in med.items():
        lines.append(f"| `{k}` | {s:.2f} | {mib(rss)} | {mib(size(outs[k])) if k in outs else ''} |")
    lines += ["", "| ratio | value | target |", "|---|---:|---|"]
    if not a.skip_tangents:
        gt = med["gltf-transform tangents"][0]
        for k, target in [("texspace --tangent texspace", "≥ 20×"), ("texspace --tangent mikktspace", "≥ 3×")]:
            lines.append(f"| gltf-transform ÷ `{k}` | {gt / med[k][0]:.1f}× | {target} |")
        for k in ["texspace --tangent texspace", "texspace --tangent mikktspace"]:
            budget = size(glb) + size(outs[k])
            lines.append(f"| `{k}` peak RSS ÷ (input + output) | {med[k][1] / budget:.2f} | ≤ 3 |")
        one = "texspace --tangent mikktspace, one call"
        lines.append(f"| `{one}` ÷ `texspace --tangent mikktspace` (wall) | {med[one][0] / med['texspace --tangent mikktspace'][0]:.2f} | |")
    for ext in ["glb", "ply", "obj"]:
        lines.append(f"| `frames {ext} --out F.npy` ÷ `read {ext}` | {med[f'frames {ext} --out F.npy'][0] / med[f'read {ext}'][0]:.2f} | ≤ 2 |")
        lines.append(f"| `stats {ext}` ÷ `frames {ext} --out F.npy` | {med[f'stats {ext}'][0] / med[f'frames {ext} --out F.npy'][0]:.2f} | ≤ 2 |")
    # Each round's ratios, to show the spread behind the medians.
    per_round = lambda k1, k2: ", ".join(f"{x[0] / y[0]:.2f}" for x, y in zip(runs[k1], runs[k2]))
    lines += ["", "Per round:", ""]
    if not a.skip_tangents:
        lines.append(f"* gltf-transform ÷ `texspace --tangent mikktspace`: {per_round('gltf-transform tangents', 'texspace --tangent mikktspace')}")
        lines.append(f"* gltf-transform ÷ `texspace --tangent texspace`: {per_round('gltf-transform tangents', 'texspace --tangent texspace')}")
        lines.append(f"* one call ÷ pieces (`--tangent mikktspace`): {per_round('texspace --tangent mikktspace, one call', 'texspace --tangent mikktspace')}")
    for ext in ["glb", "ply", "obj"]:
        lines.append(f"* `stats {ext}` ÷ `frames {ext}`: {per_round(f'stats {ext}', f'frames {ext} --out F.npy')}")
        lines.append(f"* `frames {ext}` ÷ `read {ext}`: {per_round(f'frames {ext} --out F.npy', f'read {ext}')}")
    befores = [(k, k.replace(" (before)", "")) for k in cmds if k.endswith(" (before)")]
    if befores:
        lines += ["", "| before → now | wall s | peak RSS MiB | now ÷ before (wall) |", "|---|---:|---:|---:|"]
        for kb, kn in befores:
            lines.append(f"| `{kn}` | {med[kb][0]:.2f} → {med[kn][0]:.2f} | {mib(med[kb][1])} → {mib(med[kn][1])} | {med[kn][0] / med[kb][0]:.2f} |")
    text = "\n".join(lines) + "\n"
    with open(a.out, "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
