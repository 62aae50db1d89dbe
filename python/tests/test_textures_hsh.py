"""Every texture's coefficient planes, HSH ``.rti`` files and HSH fitting from
Python (issue 14 item 5), against an HSH basis evaluated here in NumPy from
its definition, hand-made ``.rti`` bytes, round trips, held-out synthetic
photographs and the CLI's ``texspace texture fit``."""

from __future__ import annotations

import math
import os
import pathlib
import struct
import subprocess

import numpy as np
import pytest

import texspace
from _photos import write_lp

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "data"


# -- the HSH basis from its definition (Gautron et al. 2004) ------------------


def legendre(l: int, m: int, x: float) -> float:
    """Associated Legendre ``P_l^m(x)``, m ≥ 0, without the Condon–Shortley
    phase, by the recurrences in ``l``."""
    pmm = 1.0
    sx = math.sqrt(max(0.0, 1.0 - x * x))
    for i in range(m):
        pmm *= (2 * i + 1) * sx
    if l == m:
        return pmm
    pm1 = x * (2 * m + 1) * pmm
    for ll in range(m + 2, l + 1):
        pmm, pm1 = pm1, ((2 * ll - 1) * x * pm1 - (ll + m - 1) * pmm) / (ll - m)
    return pm1


def hsh(light, terms: int) -> np.ndarray:
    """``H_l^m(θ, φ) = K_l^m · P_l^|m|(2 cos θ − 1) · {√2 cos |m|φ, 1, √2 sin mφ}``,
    ``K_l^m = √((2l+1)/(2π) · (l−|m|)!/(l+|m|)!)``, in RTIViewer's order (per
    degree: m = −l..l, negative m the cosines), θ clamped at π/2 − 0.01 as
    RTIViewer and relight do, and RTIViewer's sign on the two degree-2,
    |m| = 2 terms (negated)."""
    lu, lv, lw = np.asarray(light, np.float64) / np.linalg.norm(light)
    theta = min(math.acos(min(1.0, max(0.0, lw))), math.pi / 2 - 0.01)
    phi = math.atan2(lv, lu)
    x = 2 * math.cos(theta) - 1
    out = []
    for l in range(4):
        for m in range(-l, l + 1):
            a = abs(m)
            k = math.sqrt((2 * l + 1) / (2 * math.pi) * math.factorial(l - a) / math.factorial(l + a))
            az = math.sqrt(2) * math.cos(a * phi) if m < 0 else (1.0 if m == 0 else math.sqrt(2) * math.sin(a * phi))
            sign = -1.0 if (l == 2 and a == 2) else 1.0
            out.append(sign * k * legendre(l, a, x) * az)
    return np.array(out[:terms])


def test_numpy_basis_is_orthonormal_on_the_hemisphere():
    # The check on the test's own basis: a wrong K or Legendre fails it.
    n = 120
    c = (np.arange(n) + 0.5) / n
    phi = (np.arange(n) + 0.5) / n * 2 * np.pi
    g = np.zeros((16, 16))
    for ci in c:
        s = math.sqrt(1 - ci * ci)
        for p in phi:
            h = hsh([s * math.cos(p), s * math.sin(p), ci], 16)
            g += np.outer(h, h)
    g *= (1 / n) * (2 * np.pi / n)
    assert np.abs(g - np.eye(16)).max() < 0.03


# -- hand-made .rti files ------------------------------------------------------


def write_rti(path, raw: np.ndarray, scale, bias):
    """An HSH ``.rti`` as RTIBuilder writes it: text header, ``terms`` f32
    scales and biases (little-endian), then per pixel (rows from the top),
    per band R G B, ``terms`` bytes."""
    h, w, bands, terms = raw.shape
    head = f"#HSH1.2\n# made by the test\n3\n{w} {h} {bands}\n{terms} 2 1\n".encode()
    body = struct.pack(f"<{terms}f", *scale) + struct.pack(f"<{terms}f", *bias) + raw.astype(np.uint8).tobytes()
    pathlib.Path(path).write_bytes(head + body)


LIGHTS = ([0.0, 0.0, 1.0], [0.5, -0.3, 0.81], [-0.6, 0.5, 0.62], [0.1, 0.95, 0.2], [-0.7, -0.7, 0.14])


@pytest.mark.parametrize("order", [2, 3, 4])
def test_hand_made_rti_planes_and_evaluation_match_numpy(tmp_path, order):
    rng = np.random.default_rng(order)
    terms = order * order
    h, w = 3, 5
    raw = rng.integers(0, 256, (h, w, 3, terms))
    scale = rng.uniform(0.05, 1.5, terms).astype(np.float32)
    bias = rng.uniform(-0.7, 0.3, terms).astype(np.float32)
    bias[0] = 0.6  # keep the constant term's contribution mostly positive
    p = tmp_path / f"hand{order}.rti"
    write_rti(p, raw, scale, bias)
    t = texspace.open_texture(p)
    assert (t.width, t.height, t.basis, t.terms, t.color_model) == (w, h, "hsh", terms, "rgb")
    a = t.coefficients()
    assert a.shape == (h, w, 3, terms) and a.dtype == np.float32
    want = raw / 255.0 * scale.astype(np.float64) + bias.astype(np.float64)
    np.testing.assert_allclose(a, want, rtol=1e-6, atol=1e-6)
    assert t.base_color() is None and t.ptm_coefficients() is None
    for light in LIGHTS:
        basis = hsh(light, terms)
        np.testing.assert_allclose(t.basis_weights(light), basis, atol=2e-6)
        img = t.evaluate(light)
        assert img.shape == (h, w, 3) and img.dtype == np.float32
        # Row 0 of the file is row 0 of the image (the top).
        np.testing.assert_allclose(img, np.clip(want @ basis, 0, 1), atol=1e-5)
    assert t.evaluate([0.2, 0.1, -0.5]).max() == 0.0  # below the surface
    # write → read: the same coefficients and the same bytes.
    out = tmp_path / f"again{order}.rti"
    t.write_rti(out)
    back = texspace.open_texture(out)
    np.testing.assert_array_equal(back.coefficients(), a)
    assert out.read_bytes()[-raw.size:] == raw.astype(np.uint8).tobytes()


def test_rti_errors_name_the_file(tmp_path):
    bad = tmp_path / "bad.rti"
    bad.write_bytes(b"#HSH1.2\n3\n4 4 3\n25 2 1\n")  # order 5: unsupported
    with pytest.raises(ValueError, match="bad.rti"):
        texspace.open_texture(bad)
    short = tmp_path / "short.rti"
    write_rti(short, np.zeros((2, 2, 3, 4)), [1.0] * 4, [0.0] * 4)
    short.write_bytes(short.read_bytes()[:-3])
    with pytest.raises(ValueError, match="short.rti"):
        texspace.open_texture(short)
    ptm = texspace.fit_ptm(*photographs(dome()[:20], 4, 3))
    with pytest.raises(ValueError, match="not an HSH"):
        ptm.write_rti(tmp_path / "x.rti")


# -- fitting synthetic photographs --------------------------------------------


def dome():
    """The zenith and rings at 15°…75° elevation (57 lights)."""
    out = [[0.0, 0.0, 1.0]]
    for ring, (el, n) in enumerate(zip((15, 30, 45, 60, 75), (16, 14, 12, 8, 6))):
        for i in range(n):
            az = (i + 0.5 * ring) / n * 2 * np.pi
            e = np.radians(el)
            out.append([np.cos(e) * np.cos(az), np.cos(e) * np.sin(az), np.sin(e)])
    return np.array(out)


def photographs(lights, w, h):
    """A Lambertian relief (a bump and a ridge, coloured albedo) under each
    light, 8-bit like a camera's: ``(lights, (N, H, W, 3))``, row 0 the top
    (image ``v`` up: ``lv`` points to row 0)."""
    y, x = np.mgrid[0:h, 0:w]
    u = (x + 0.5) / w * 2 - 1
    v = 1 - (y + 0.5) / h * 2
    g = 0.3 * np.exp(-4 * (u * u + v * v))
    zu = -8 * u * g + 0.25 * np.cos(3 * u + 2 * v)
    zv = -8 * v * g + 0.15 * np.cos(3 * u + 2 * v)
    n = np.stack([-zu, -zv, np.ones_like(u)], -1)
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    albedo = np.stack([0.55 + 0.3 * np.abs(u), 0.6 - 0.2 * v, 0.45 + 0.25 * np.abs(u * v)], -1)
    imgs = [np.round(np.clip(albedo * np.maximum(n @ l, 0)[..., None], 0, 1) * 255) / 255 for l in lights]
    return np.asarray(lights, np.float64), np.stack(imgs).astype(np.float32)


def held_out_rms(t, lights, w, h):
    _, truth = photographs(lights, w, h)
    return float(np.sqrt(np.mean((t.evaluate(lights) - truth) ** 2)) * 255)


def test_fits_reproduce_held_out_photographs():
    # 45 lights fitted, the other 12 (every fifth of the dome) relit and
    # compared with the relief rendered under them. Measured RMS (8-bit
    # levels): PTM 6.7, HSH order 2: 3.7, 3: 1.9, 4: 1.5; bounds below.
    w, h = 24, 18
    all_lights = dome()
    held = np.arange(len(all_lights)) % 5 == 2
    lights, images = photographs(all_lights[~held], w, h)
    errs = {"ptm": held_out_rms(texspace.fit_ptm(lights, images, color_model="rgb"), all_lights[held], w, h)}
    for order in (2, 3, 4):
        t = texspace.fit_hsh(lights, images, order=order)
        assert (t.basis, t.terms, t.coefficients().shape) == ("hsh", order * order, (h, w, 3, order * order))
        errs[order] = held_out_rms(t, all_lights[held], w, h)
    print("held-out RMS, 8-bit levels:", errs)
    bounds = {"ptm": 7.5, 2: 4.5, 3: 2.5, 4: 2.2}
    for k, b in bounds.items():
        assert errs[k] < b, (k, errs)
    # The Lambertian case: HSH at least as close as PTM, and better with order.
    assert errs[2] <= errs["ptm"] and errs[3] <= errs[2] and errs[4] <= errs[3] + 0.1, errs


def test_fitted_hsh_round_trips_and_is_its_coefficients_under_the_numpy_basis(tmp_path):
    lights, images = photographs(dome(), 10, 7)
    t = texspace.fit_hsh(lights, images, order=4)
    p = tmp_path / "fit.rti"
    t.write_rti(p)
    back = texspace.open_texture(p)
    np.testing.assert_array_equal(back.coefficients(), t.coefficients())
    a = t.coefficients().astype(np.float64)
    for light in LIGHTS[:3]:
        np.testing.assert_allclose(back.evaluate(light), np.clip(a @ hsh(light, 16), 0, 1), atol=1e-5)
    # Quantisation leaves the fit within a level of the photographs it was fitted to.
    assert np.abs(t.evaluate(lights[:8]) - images[:8]).mean() * 255 < 1.5


def test_fit_hsh_from_lp_equals_cli_texture_fit(tmp_path):
    Image = pytest.importorskip("PIL.Image", reason="pillow writes the photographs")
    lights, images = photographs(dome()[::2], 9, 6)
    lp = write_lp(tmp_path, lights, images, Image)
    mine = texspace.fit_hsh(lp=lp, order=3)
    assert (mine.width, mine.height, mine.terms) == (9, 6, 9)
    np.testing.assert_allclose(mine.coefficients(), texspace.fit_hsh(lights, images, order=3).coefficients(), atol=2e-3)
    with pytest.raises(ValueError, match="order"):
        texspace.fit_hsh(lights, images, order=5)
    with pytest.raises(ValueError, match="either"):
        texspace.fit_hsh(lights, images, lp=lp)
    exe = pathlib.Path(os.environ.get("TEXSPACE_CLI", ROOT / "target" / "debug" / "texspace"))
    if not exe.exists():
        pytest.skip(f"the texspace CLI {exe} is not built (cargo build -p texspace-cli)")
    out = tmp_path / "cli.rti"
    subprocess.run([str(exe), "texture", "fit", str(lp), "--basis", "hsh", "--order", "3", "--out", str(out)], check=True, capture_output=True)
    np.testing.assert_array_equal(mine.coefficients(), texspace.open_texture(out).coefficients())


def test_relight_mesh_renders_an_rti():
    # One world unit per texel (M = I): the render is the texture under the light.
    lights, images = photographs(dome(), 8, 6)
    t = texspace.fit_hsh(lights, images, order=3)
    p = [[-4, -3, 0], [4, -3, 0], [4, 3, 0], [-4, 3, 0]]
    c = [[0, 0], [1, 0], [1, 1], [0, 1]]
    for light in ([0.4, -0.3, 0.87], [-0.5, 0.6, 0.62]):
        color, cov = texspace.relight_mesh(t, p, c, [[0, 1, 2], [0, 2, 3]], light, eye=(0, 0, 10), ortho_height=6, size=(8, 6))
        assert (cov == 1).all()
        np.testing.assert_allclose(color, t.evaluate(light), atol=1e-5)


# -- real relight layouts ------------------------------------------------------


def shared(name):
    d = SHARED / "ptm" / name
    if not d.exists():
        pytest.skip(f"{d} is absent (../shared/data is not checked out)")
    return d


def test_relight_hsh_layout_planes_under_the_numpy_basis():
    t = texspace.open_texture(shared("relight-hsh"))
    a = t.coefficients()
    assert a.shape == (t.height, t.width, 3, 9) and t.base_color() is None
    crop = a[200:232, 300:340].astype(np.float64)
    for light in LIGHTS[:3] + (t.listed_lights[7],):
        np.testing.assert_allclose(t.evaluate(light)[200:232, 300:340], np.clip(crop @ hsh(light, 9), 0, 1), atol=2e-5)


def test_relight_lrgb_layout_gives_luminance_and_base_colour():
    t = texspace.open_texture(shared("relight-ptm-lrgb"))
    a, base = t.coefficients(), t.base_color()
    assert a.shape == (t.height, t.width, 1, 6) and base.shape == (t.height, t.width, 3)
    assert 0 <= base.min() and base.max() <= 1
    light = np.array([0.3, -0.4, 0.866])
    lu, lv, _ = light / np.linalg.norm(light)
    wts = np.array([lu * lu, lv * lv, lu * lv, lu, lv, 1.0])
    np.testing.assert_allclose(t.basis_weights(light), wts, atol=1e-6)
    want = np.clip((a[..., 0, :].astype(np.float64) @ wts)[..., None] * base, 0, 1)
    np.testing.assert_allclose(t.evaluate(light), want, atol=2e-5)


def test_ptm_coefficients_are_hp_units_over_255():
    lights, images = photographs(dome(), 6, 4)
    t = texspace.fit_ptm(lights, images, color_model="rgb")
    hp = t.ptm_coefficients().reshape(4, 6, 3, 6)
    np.testing.assert_allclose(t.coefficients(), hp / 255.0, rtol=1e-6, atol=1e-7)
