"""A hand-made HSH .rti relit on a flat quad by `texspace relight` matches a
NumPy evaluation of the hemispherical harmonics written here from their
definition (Gautron et al. 2004): H_l^m = K_l^m P_l^|m|(2 cos θ − 1)
{√2 cos |m|φ, 1, √2 sin mφ}, K normalised on the hemisphere, P without the
Condon–Shortley sign, RTIViewer's term order (per degree: cos lφ … cos φ,
zonal, sin φ … sin lφ) and its one sign departure (degree 2, |m| = 2 negated).

Usage: python3 hsh_relight.py TEXSPACE_BINARY WORKDIR
"""
import math
import struct
import subprocess
import sys
import zlib
from pathlib import Path

import numpy as np


def legendre(l, m, x):
    """P_l^m(x), no Condon–Shortley phase, by the standard recurrences."""
    pmm = np.ones_like(x)
    s = np.sqrt(np.maximum(0.0, 1.0 - x * x))
    for i in range(m):
        pmm = pmm * (2 * i + 1) * s
    if l == m:
        return pmm
    pm1 = x * (2 * m + 1) * pmm
    for ll in range(m + 2, l + 1):
        pmm, pm1 = pm1, ((2 * ll - 1) * x * pm1 - (ll + m - 1) * pmm) / (ll - m)
    return pm1


def hsh(light, order):
    theta = min(math.acos(light[2]), math.pi / 2 - 0.01)
    phi = math.atan2(light[1], light[0])
    x = np.array(2.0 * math.cos(theta) - 1.0)
    out = []
    for l in range(order):
        for m in range(-l, l + 1):
            a = abs(m)
            k = math.sqrt((2 * l + 1) / (2 * math.pi) * math.factorial(l - a) / math.factorial(l + a))
            az = 1.0 if m == 0 else math.sqrt(2) * (math.cos(a * phi) if m < 0 else math.sin(a * phi))
            sign = -1.0 if (l == 2 and a == 2) else 1.0
            out.append(sign * k * float(legendre(l, a, x)) * az)
    return np.array(out)


def read_png_rgb(path):
    """An 8-bit RGB (or RGBA) non-interlaced PNG, decoded with zlib."""
    data = Path(path).read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, w, h, ctype = 8, b"", 0, 0, 0
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    img = np.zeros((h, stride), dtype=np.int64)
    prev = np.zeros(stride, dtype=np.int64)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = np.frombuffer(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)], dtype=np.uint8).astype(np.int64)
        cur = np.zeros(stride, dtype=np.int64)
        for i in range(stride):
            a = cur[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if f == 0:
                p = 0
            elif f == 1:
                p = a
            elif f == 2:
                p = b
            elif f == 3:
                p = (a + b) // 2
            else:
                pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                p = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
            cur[i] = (line[i] + p) & 255
        img[y] = cur
        prev = cur
    return img.reshape(h, w, bpp)[:, :, :3]


def main():
    binary, work = sys.argv[1], Path(sys.argv[2])
    rng = np.random.default_rng(14)
    w, h = 10, 6
    worst_all = 0.0
    for order in (2, 3, 4):
        nt = order * order
        scale = rng.uniform(0.05, 0.3, nt).astype(np.float32)
        bias = rng.uniform(-0.15, 0.0, nt).astype(np.float32)
        scale[0], bias[0] = 1.2, 0.3
        coef = rng.integers(0, 256, size=(h, w, 3, nt), dtype=np.uint8)
        header = f"#HSH1.2\n# written by hsh_relight.py\n3\n{w} {h} 3\n{nt} 2 1\n".encode()
        path = work / f"numpy{order}.rti"
        path.write_bytes(header + scale.astype("<f4").tobytes() + bias.astype("<f4").tobytes() + coef.tobytes())
        values = coef.astype(np.float64) / 255.0 * scale.astype(np.float64) + bias.astype(np.float64)
        for light in ((0.0, 0.0, 1.0), (0.4, 0.3, math.sqrt(0.75)), (-0.5, -0.6, math.sqrt(0.39))):
            png = work / "numpy.png"
            subprocess.run([binary, "relight", "quad", "--texture", str(path), "--light", ",".join(map(str, light)),
                            "--size", f"{w}x{h}", "--samples", "1", "--out", str(png)], check=True, capture_output=True)
            want = np.round(255.0 * np.clip(values @ hsh(light, order), 0.0, 1.0))
            got = read_png_rgb(png)
            worst = float(np.abs(got - want).max())
            worst_all = max(worst_all, worst)
            assert worst <= 1.0, f"order {order}, light {light}: a pixel is off by {worst} levels"
    print(f"hsh_relight.py: orders 2-4, 3 lights each, {w}x{h} texels: largest difference {worst_all:.0f} level(s)")


if __name__ == "__main__":
    main()
