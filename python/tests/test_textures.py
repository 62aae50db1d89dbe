"""texspace.open_texture / Texture / fit_ptm (issue 14 item 5), against
hand-built PTMs, HP's formula evaluated here from the coefficient planes,
and the CLI's `texspace ptm fit` on the same photographs."""

from __future__ import annotations

import os
import pathlib
import subprocess

import numpy as np
import pytest

import texspace
from _photos import write_lp

ROOT = pathlib.Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared" / "data"


def ptm_weights(light):
    lu, lv, _ = np.asarray(light, np.float64) / np.linalg.norm(light)
    return np.array([lu * lu, lv * lv, lu * lv, lu, lv, 1.0])


def hemisphere(n):
    k = np.arange(n)
    elev = np.radians(25 + 55 * (k % 3) / 2)
    az = 2 * np.pi * k / n
    return np.stack([np.cos(elev) * np.cos(az), np.cos(elev) * np.sin(az), np.sin(elev)], 1)


def synthetic(h=3, w=4, n=16, seed=1):
    """Per-texel biquadratics (intensity units) and their photographs."""
    rng = np.random.default_rng(seed)
    coef = np.zeros((h, w, 3, 6))
    coef[..., 5] = rng.uniform(90, 140, (h, w, 3))  # constant term
    coef[..., 3:5] = rng.uniform(-40, 40, (h, w, 3, 2))  # lu, lv
    coef[..., 0:3] = rng.uniform(-25, 25, (h, w, 3, 3))  # quadratic terms
    lights = hemisphere(n)
    images = np.stack([coef @ ptm_weights(l) / 255.0 for l in lights]).astype(np.float32)
    assert images.min() > 0 and images.max() < 1
    return coef, lights, images


def test_fit_from_arrays_recovers_the_biquadratic_within_quantisation():
    coef, lights, images = synthetic()
    t = texspace.fit_ptm(lights, images, color_model="rgb")
    assert (t.width, t.height, t.basis, t.color_model) == (4, 3, "ptm", "rgb")
    assert t.terms == 6
    got = t.ptm_coefficients()
    assert got.shape == (3, 4, 18)
    # 8-bit quantisation over each coefficient's range: within range/254/2.
    truth = coef.reshape(3, 4, 18)
    step = (np.maximum(truth, 0).reshape(-1, 3, 6).max((0, 1)) - np.minimum(truth, 0).reshape(-1, 3, 6).min((0, 1))) / 254
    err = np.abs(got - truth).reshape(3, 4, 3, 6)
    assert (err <= step / 2 + 1e-3).all(), (err.max((0, 1, 2)), step)


def test_evaluate_is_hp_formula_of_the_planes():
    coef, lights, images = synthetic()
    t = texspace.fit_ptm(lights, images, color_model="rgb")
    a = t.ptm_coefficients().reshape(3, 4, 3, 6).astype(np.float64)
    for light in ([0.3, -0.2, 0.93], [0, 0, 1], [-0.6, 0.5, 0.3]):
        want = np.clip(a @ ptm_weights(light) / 255.0, 0, 1)
        got = t.evaluate(light)
        assert got.shape == (3, 4, 3) and got.dtype == np.float32
        np.testing.assert_allclose(got, want, atol=2e-6)
        # and close to the photographs' true function (quantisation only)
        np.testing.assert_allclose(got, np.clip(coef @ ptm_weights(light) / 255, 0, 1), atol=1.5 / 255)
    assert t.evaluate([0.1, 0.1, -1]).max() == 0.0  # below the surface: black
    assert t.evaluate(lights[:2]).shape == (2, 3, 4, 3)


def test_lrgb_fit_and_write_read_round_trip(tmp_path):
    coef, lights, images = synthetic()
    t = texspace.fit_ptm(lights, images, color_model="lrgb")
    assert t.color_model == "lrgb" and t.ptm_coefficients().shape == (3, 4, 6) and t.ptm_rgb().shape == (3, 4, 3)
    p = tmp_path / "fit.ptm"
    t.write_ptm(p)
    back = texspace.open_texture(p)
    np.testing.assert_array_equal(back.ptm_coefficients(), t.ptm_coefficients())
    np.testing.assert_array_equal(back.ptm_rgb(), t.ptm_rgb())
    light = [0.2, 0.4, 0.89]
    np.testing.assert_array_equal(back.evaluate(light), t.evaluate(light))
    a = t.ptm_coefficients().astype(np.float64)
    want = np.clip((a @ ptm_weights(light) / 255)[..., None] * t.ptm_rgb() / 255, 0, 1)
    np.testing.assert_allclose(t.evaluate(light), want, atol=2e-6)


def test_bad_input_errors_name_the_problem(tmp_path):
    with pytest.raises(OSError, match="nope.ptm"):
        texspace.open_texture(tmp_path / "nope.ptm")
    bad = tmp_path / "bad.ptm"
    bad.write_bytes(b"PTM_1.2\nPTM_FORMAT_RGB\n99999999 99999999\n")
    with pytest.raises(ValueError, match="bad.ptm"):
        texspace.open_texture(bad)
    coef, lights, images = synthetic()
    with pytest.raises(ValueError, match="shape"):
        texspace.fit_ptm(lights[:5], images)
    with pytest.raises(ValueError):
        texspace.fit_ptm(lights[:5], images[:5])  # fewer than six lights
    with pytest.raises(ValueError, match="color"):
        texspace.fit_ptm(lights, images, color_model="xyz")
    with pytest.raises(ValueError, match="finite"):
        texspace.fit_ptm(lights, np.full_like(images, np.nan))


def test_fit_from_lp_equals_cli_ptm_fit(tmp_path):
    Image = pytest.importorskip("PIL.Image", reason="pillow writes the photographs")
    exe = pathlib.Path(os.environ.get("TEXSPACE_CLI", ROOT / "target" / "debug" / "texspace"))
    coef, lights, images = synthetic(h=5, w=6, n=12)
    lp = write_lp(tmp_path, lights, images, Image)
    mine = texspace.fit_ptm(lp=lp, color_model="rgb")
    assert (mine.width, mine.height) == (6, 5)
    np.testing.assert_allclose(mine.evaluate([0, 0, 1]), np.clip(coef @ ptm_weights([0, 0, 1]) / 255, 0, 1), atol=3 / 255)
    if not exe.exists():
        pytest.skip(f"the texspace CLI {exe} is not built (cargo build -p texspace-cli)")
    out = tmp_path / "cli.ptm"
    subprocess.run([str(exe), "ptm", "fit", "--rgb", str(lp), "--out", str(out)], check=True, capture_output=True)
    theirs = texspace.open_texture(out)
    np.testing.assert_array_equal(mine.ptm_coefficients(), theirs.ptm_coefficients())


def test_real_files_open():
    tablet = SHARED / "ptm" / "hp-tablet" / "tablet1.ptm"
    if not tablet.exists():
        pytest.skip(f"{tablet} is absent (../shared/data is not checked out)")
    t = texspace.open_texture(tablet)
    assert (t.width, t.height, t.basis, t.color_model) == (512, 512, "ptm", "lrgb")
    a = t.ptm_coefficients().astype(np.float64)
    light = [0.3, 0.2, 0.93]
    want = np.clip((a @ ptm_weights(light) / 255)[..., None] * t.ptm_rgb() / 255, 0, 1)
    np.testing.assert_allclose(t.evaluate(light), want, atol=2e-6)
    for name, basis, n in (("relight-hsh", "hsh", 116), ("relight-ptm-rgb", "ptm", 116)):
        d = SHARED / "ptm" / name
        r = texspace.open_texture(d)
        assert r.basis == basis and r.listed_lights.shape[1] == 3 and len(r.listed_lights) > 0
        assert r.terms == {"hsh": 9, "ptm": 6}[basis]
        assert r.ptm_coefficients() is None
        img = r.evaluate([0, 0, 1])
        assert img.shape == (r.height, r.width, 3) and 0.05 < img.mean() < 0.95


def _quad(w, h):
    """A w×h quad in z = 0 centred on 0, uv (0, 0) lower-left, V-up."""
    x, y = w / 2, h / 2
    return [[-x, -y, 0], [x, -y, 0], [x, y, 0], [-x, y, 0]], [[0, 0], [1, 0], [1, 1], [0, 1]], [[0, 1, 2], [0, 2, 3]]


def _relit(t, positions, light, up=(0, 1, 0)):
    p, c, ix = _quad(t.width, t.height)
    p = positions if positions is not None else p
    return texspace.relight_mesh(t, p, c, ix, light, eye=(0, 0, 10), up=up, ortho_height=t.height, size=(t.width, t.height))


def test_relight_mesh_on_a_texel_sized_quad_is_the_texture_under_the_light():
    # One world unit per texel: M is the identity (Eq. 14 with ∂p/∂s = x̂,
    # ∂p/∂t = ŷ, b/a = 1), so the texture-space light is the world light, and
    # an orthographic camera with one pixel per texel samples texel centres.
    coef, lights, images = synthetic(h=6, w=8)
    t = texspace.fit_ptm(lights, images, color_model="rgb")
    for light in ([0.4, -0.3, 0.87], [0, 0, 1]):
        color, coverage = _relit(t, None, light)
        assert color.shape == (6, 8, 3) and coverage.shape == (6, 8)
        assert (coverage == 1).all()
        np.testing.assert_allclose(color, t.evaluate(light), atol=1e-5)


def test_relight_mesh_carries_the_light_with_the_surface():
    # The quad and the camera's up turned 90° about z: the same picture is
    # lit by the world light turned with them, i.e. the texture-space light
    # is R⁻¹·L (a wrong frame would leave it in world axes).
    coef, lights, images = synthetic(h=6, w=6)
    t = texspace.fit_ptm(lights, images, color_model="rgb")
    p, _c, _ix = _quad(6, 6)
    rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1.0]])
    world = np.array([0.5, 0.2, 0.84])
    color, _ = _relit(t, (np.array(p) @ rot.T).tolist(), world, up=rot @ [0, 1, 0])
    np.testing.assert_allclose(color, t.evaluate(rot.T @ world), atol=1e-5)
    assert np.abs(color - t.evaluate(world)).max() > 0.02


def test_relight_mesh_rejects_bad_input():
    coef, lights, images = synthetic()
    t = texspace.fit_ptm(lights, images)
    p, c, ix = _quad(4, 3)
    with pytest.raises(ValueError, match="indices"):
        texspace.relight_mesh(t, p, c, [[0, 1, 9]], [0, 0, 1], eye=(0, 0, 5), ortho_height=3)
    with pytest.raises(ValueError, match="exactly one"):
        texspace.relight_mesh(t, p, c, ix, [0, 0, 1], eye=(0, 0, 5))
    with pytest.raises(ValueError, match="finite"):
        texspace.relight_mesh(t, [[np.nan, 0, 0]] + p[1:], c, ix, [0, 0, 1], eye=(0, 0, 5), ortho_height=3)
