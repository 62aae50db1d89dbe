"""Photographs written as a ``.lp`` set (RTIBuilder's light-position file:
a count, then one ``name lx ly lz`` line per photograph), for the fitting
tests."""

from __future__ import annotations

import pathlib

import numpy as np


def write_lp(folder: pathlib.Path, lights, images, image_module) -> pathlib.Path:
    """``images`` ``(N, H, W, 3)`` in 0..1 as 8-bit PNGs ``p{k}.png`` beside
    ``set.lp``, which lists them with ``lights`` ``(N, 3)``."""
    lines = [str(len(lights))]
    for k, (l, im) in enumerate(zip(lights, images)):
        image_module.fromarray(np.round(np.asarray(im) * 255).astype(np.uint8)).save(folder / f"p{k}.png")
        lines.append(f"p{k}.png {l[0]:.6f} {l[1]:.6f} {l[2]:.6f}")
    lp = folder / "set.lp"
    lp.write_text("\n".join(lines) + "\n")
    return lp
