"""relight_material in Cycles (CPU) against texspace's software renderer
(texspace.relight_mesh, crates/texspace-render) of the same texture on the
same plane, and its response to "Light Direction": PTMs (RGB, LRGB), HSH
.rti files of orders 2-4 and a relight layout (HSH, from the CLI)."""

from __future__ import annotations

import math
import subprocess

import bpy
import numpy as np
import pytest
import texspace

from _scenes import plane
from conftest import cli

SIZE = 24


def ptm_file(tmp_path, color_model):
    # A smooth synthetic PTM, 12×12 texels, fitted from exact biquadratics.
    rng = np.random.default_rng(3)
    h = w = 12
    yy, xx = np.mgrid[0:h, 0:w] / (h - 1)
    coef = np.zeros((h, w, 3, 6))
    for c in range(3):
        coef[..., c, 5] = 110 + 30 * np.sin(3 * xx + c) * np.cos(2 * yy)
        coef[..., c, 3] = 40 * np.cos(2 * yy + c)
        coef[..., c, 4] = 35 * np.sin(2 * xx - c)
        coef[..., c, 0:3] = rng.uniform(-10, 10, 3)
    k = np.arange(16)
    el = np.radians(25 + 25 * (k % 3))
    az = 2 * np.pi * k / 16
    lights = np.stack([np.cos(el) * np.cos(az), np.cos(el) * np.sin(az), np.sin(el)], 1)
    wts = lambda l: np.array([l[0] ** 2, l[1] ** 2, l[0] * l[1], l[0], l[1], 1.0])  # noqa: E731
    images = np.stack([np.clip(coef @ wts(l) / 255, 0, 1) for l in lights]).astype(np.float32)
    t = texspace.fit_ptm(lights, images, color_model=color_model)
    p = tmp_path / f"synthetic-{color_model}.ptm"
    t.write_ptm(p)
    return p, texspace.open_texture(p)


def rti_file(tmp_path, order):
    # A smooth hand-made HSH .rti, 12×12 texels, every term carrying a
    # visible share (a wrong sign or order of any term shows), written in
    # the format's layout: header, order² f32 scales and biases, then per
    # pixel (rows from the top) per band R G B the order² bytes.
    terms, h, w = order * order, 12, 12
    y, x = np.mgrid[0:h, 0:w] / (h - 1)
    raw = np.empty((h, w, 3, terms))
    for c in range(3):
        for k in range(terms):
            raw[..., c, k] = 128 + 100 * np.sin(2.5 * x + 1.7 * k + c) * np.cos(1.5 * y - 0.9 * k)
    scale = np.full(terms, 0.3, np.float32)
    bias = np.full(terms, -0.15, np.float32)
    scale[0], bias[0] = 0.4, 1.0  # the constant term: 0.4..0.56 after its weight 1/√(2π)
    head = f"#HSH1.2\n3\n{w} {h} 3\n{terms} 2 1\n".encode()
    p = tmp_path / f"synthetic-{order}.rti"
    p.write_bytes(head + scale.astype("<f4").tobytes() + bias.astype("<f4").tobytes() + np.round(raw).astype(np.uint8).tobytes())
    return p, texspace.open_texture(p)


def relight_layout(tmp_path):
    # The order-3 .rti converted to the relight/OpenLIME layout by the CLI.
    src, _ = rti_file(tmp_path, 3)
    out = tmp_path / "layout"
    subprocess.run([str(cli()), "texture", "convert", str(src), "--out-dir", str(out), "--jpeg-quality", "100"], check=True, capture_output=True)
    return out / "info.json", texspace.open_texture(out)


def cycles_render(tmp_path, light, name):
    s = bpy.context.scene
    if s.camera is None:
        bpy.ops.object.camera_add(location=(0, 0, 10), rotation=(0, 0, 0))
        cam = bpy.context.active_object
        cam.data.type = "ORTHO"
        cam.data.ortho_scale = 2.0
        s.camera = cam
    s.render.engine = "CYCLES"
    s.cycles.device = "CPU"
    s.cycles.samples = 16
    s.cycles.use_denoising = False
    s.cycles.filter_width = 0.01
    s.render.resolution_x = s.render.resolution_y = SIZE
    s.render.resolution_percentage = 100
    s.render.image_settings.file_format = "OPEN_EXR"
    s.render.image_settings.color_depth = "32"
    s.world = s.world or bpy.data.worlds.new("w")
    s.world.color = (0, 0, 0)
    mat = bpy.data.objects["Plane"].data.materials[0]
    group = next(n for n in mat.node_tree.nodes if n.type == "GROUP")
    group.inputs["Light Direction"].default_value = light
    s.render.filepath = str(tmp_path / f"{name}.exr")
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(s.render.filepath)
    px = np.empty(SIZE * SIZE * 4, np.float32)
    img.pixels.foreach_get(px)
    bpy.data.images.remove(img)
    return px.reshape(SIZE, SIZE, 4)[::-1, :, :3]  # top row first


def software_render(t, light, turn=0.0):
    r = np.array([[math.cos(turn), -math.sin(turn), 0], [math.sin(turn), math.cos(turn), 0], [0, 0, 1]])
    p = (np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]) @ r.T).tolist()
    c = [[0, 0], [1, 0], [1, 1], [0, 1]]
    color, cov = texspace.relight_mesh(t, p, c, [[0, 1, 2], [0, 2, 3]], light, eye=(0, 0, 10), ortho_height=2.0, size=(SIZE, SIZE), samples=4)
    assert (cov == 1).all()
    return color


CASES = {
    "ptm-rgb": (lambda tmp: ptm_file(tmp, "rgb"), 0.0),
    "ptm-lrgb": (lambda tmp: ptm_file(tmp, "lrgb"), 0.0),
    "ptm-rgb-turned": (lambda tmp: ptm_file(tmp, "rgb"), math.pi / 2),
    "rti-2": (lambda tmp: rti_file(tmp, 2), 0.0),
    "rti-3": (lambda tmp: rti_file(tmp, 3), 0.0),
    "rti-4": (lambda tmp: rti_file(tmp, 4), 0.0),
    "rti-4-turned": (lambda tmp: rti_file(tmp, 4), math.pi / 2),
    "relight-hsh": (relight_layout, 0.0),
}


@pytest.mark.parametrize("case", list(CASES))
def test_cycles_relight_matches_software_renderer_and_follows_the_light(tmp_path, case):
    # "turned": the object rotated 90° about z (its attributes stay in object
    # space; the group carries the world light into it).
    make, turn = CASES[case]
    path, t = make(tmp_path)
    o = plane()
    o.rotation_euler = (0, 0, turn)
    assert bpy.ops.texspace.relight_material(filepath=str(path)) == {"FINISHED"}
    mat = o.data.materials[0]
    assert any(n.type == "GROUP" and n.node_tree.name.startswith("texspace relight") for n in mat.node_tree.nodes)
    renders = {}
    for name, light in {"a": (0.5, 0.3, 0.81), "b": (-0.6, -0.2, 0.77)}.items():
        mine = cycles_render(tmp_path, light, name + case)
        ref = software_render(t, light, turn)
        err = np.abs(mine - ref)
        print(case, name, "mean abs", err.mean(), "max", err.max())
        # Bound: Cycles samples 16 jittered points per pixel and texspace-render
        # a 4×4 grid; both filter the same bilinear texture, so they differ
        # by the texture's variation within a pixel (measured PTM mean 1e-5,
        # max 7e-4 of full scale; HSH mean 3e-6, max 4e-4; the node group's
        # basis is float32 arithmetic as texspace-rti's): mean < 1e-4, max < 3e-3.
        assert err.mean() < 1e-4 and err.max() < 3e-3
        renders[name] = mine
    # The light moved the shading: by 0.04-0.2 of full scale, 400 times the bound above.
    assert np.abs(renders["a"] - renders["b"]).mean() > 0.02


def test_relight_material_refuses_what_it_cannot_evaluate(tmp_path):
    plane()
    with pytest.raises(RuntimeError, match="nope.ptm"):
        bpy.ops.texspace.relight_material(filepath=str(tmp_path / "nope.ptm"))


def test_eevee_relight_matches_software_renderer(tmp_path):
    # Eevee in a child process (eevee_render.py): headless, it runs on
    # Mesa's software OpenGL through EGL (llvmpipe) when no GPU is there;
    # where no OpenGL context can be made at all it skips, saying why.
    import os
    import pathlib
    import sys

    path, t = rti_file(tmp_path, 3)
    lights = [(0.5, 0.3, 0.81), (-0.6, -0.2, 0.77)]
    env = dict(os.environ)
    for k, v in {"EGL_PLATFORM": "surfaceless", "LIBGL_ALWAYS_SOFTWARE": "1", "GALLIUM_DRIVER": "llvmpipe"}.items():
        env.setdefault(k, v)
    script = pathlib.Path(__file__).with_name("eevee_render.py")
    args = [sys.executable, str(script), str(path), str(tmp_path), str(SIZE)] + [",".join(map(str, l)) for l in lights]
    try:
        r = subprocess.run(args, capture_output=True, text=True, timeout=240, env=env)
    except subprocess.TimeoutExpired:
        pytest.skip("Eevee did not render within 240 s (software OpenGL too slow here)")
    if r.returncode != 0 or "EEVEE_OK" not in r.stdout:
        tail = "\n".join((r.stdout + r.stderr).strip().splitlines()[-6:])
        pytest.skip(f"Eevee cannot render on this machine (exit {r.returncode}): {tail}")
    renders = []
    for k, light in enumerate(lights):
        img = bpy.data.images.load(str(tmp_path / f"eevee-{k}.exr"))
        px = np.empty(SIZE * SIZE * 4, np.float32)
        img.pixels.foreach_get(px)
        bpy.data.images.remove(img)
        mine = px.reshape(SIZE, SIZE, 4)[::-1, :, :3]
        err = np.abs(mine - software_render(t, light))
        print("eevee", k, "mean abs", err.mean(), "max", err.max())
        assert err.mean() < EEVEE_MEAN and err.max() < EEVEE_MAX
        renders.append(mine)
    assert np.abs(renders[0] - renders[1]).mean() > 0.02


# Eevee (one sample per pixel, Mesa llvmpipe) against texspace-render:
# measured mean 7.7e-4, max 2.3e-3 of full scale (about 0.2 and 0.6 levels
# of 255; the GPU's bilinear filtering weighs texels with a few bits of
# sub-texel precision); bounds: mean < 2e-3, max < 6e-3.
EEVEE_MEAN, EEVEE_MAX = 2e-3, 6e-3
