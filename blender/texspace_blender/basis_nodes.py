"""Shader-node arithmetic for relight_material: small helpers over Blender's
Math / Vector Math nodes, and the light-dependent bases as node sockets —
HP's biquadratic (PTM, SPEC §7) and the hemispherical harmonics of orders
2–4 (HSH, Gautron et al. 2004) in RTIViewer's term order, the functions
texspace-rti evaluates (``texspace_rti::hsh_weights``; the Python package's
``Texture.basis_weights`` gives the same numbers, which the Blender tests
compare with)."""

from __future__ import annotations

import math
from typing import Any, List, Union

Socket = Any
Value = Union[Socket, float]


class Builder:
    """Adds Math nodes to a node tree ``nt``, laid out in columns."""

    def __init__(self, nt: Any, x: int = 0, y: int = 0) -> None:
        self.nt = nt
        self.x, self.y0 = x, y
        self.y = y
        self.count = 0

    def _place(self, node: Any) -> None:
        node.location = (self.x, self.y)
        node.hide = True
        self.y -= 40
        self.count += 1
        if self.count % 30 == 0:
            self.x, self.y = self.x + 180, self.y0

    def math(self, op: str, a: Value, b: Value = None, c: Value = None) -> Socket:
        """One Math node ``op(a, b, c)``; numbers become default values."""
        n = self.nt.nodes.new("ShaderNodeMath")
        n.operation = op
        self._place(n)
        for i, v in enumerate((a, b, c)):
            if v is None:
                continue
            if isinstance(v, (int, float)):
                n.inputs[i].default_value = float(v)
            else:
                self.nt.links.new(v, n.inputs[i])
        return n.outputs[0]

    def mul(self, *factors: Value) -> Value:
        """The product; plain numbers are folded into one constant."""
        k = 1.0
        socks = []
        for f in factors:
            if isinstance(f, (int, float)):
                k *= float(f)
            else:
                socks.append(f)
        if not socks:
            return k
        out = socks[0]
        for s in socks[1:]:
            out = self.math("MULTIPLY", out, s)
        return out if k == 1.0 else self.math("MULTIPLY", out, k)

    def poly(self, x: Socket, coeffs: List[float]) -> Socket:
        """``Σ coeffs[i]·x^i`` by Horner's rule (``coeffs`` lowest first,
        at least two)."""
        acc: Value = coeffs[-1]
        for k in reversed(coeffs[:-1]):
            acc = self.math("MULTIPLY_ADD", x, acc, k)
        return acc


def ptm_weights(b: Builder, u: Socket, v: Socket, w: Socket) -> List[Value]:
    """``lu², lv², lu·lv, lu, lv, 1`` (HP's order)."""
    return [b.math("MULTIPLY", u, u), b.math("MULTIPLY", v, v), b.math("MULTIPLY", u, v), u, v, 1.0]


def hsh_weights(b: Builder, u: Socket, v: Socket, w: Socket, terms: int) -> List[Value]:
    """The first ``terms`` (4, 9, 16) hemispherical harmonics at the unit
    light ``(u, v, w)``: with ``φ = atan2(v, u)``, ``θ = min(acos w, π/2 −
    0.01)``, ``c = cos θ``, ``s = √(c − c²)`` — the formulas of
    ``texspace_rti::hsh_weights``, in its order (per degree the ``cos mφ``
    terms descending, the zonal one, the ``sin mφ`` terms ascending)."""
    pi = math.pi
    c = b.math("MAXIMUM", w, math.sin(0.01))  # cos(min(θ, π/2 − 0.01)), w ≤ 1
    c = b.math("MINIMUM", c, 1.0)
    c2 = b.math("MULTIPLY", c, c)
    s = b.math("SQRT", b.math("MAXIMUM", b.math("SUBTRACT", c, c2), 0.0))
    phi = b.math("ARCTAN2", v, u)
    cos1, sin1 = b.math("COSINE", phi), b.math("SINE", phi)
    k6 = math.sqrt(6 / pi)
    out: List[Value] = [1 / math.sqrt(2 * pi), b.mul(k6, cos1, s), b.poly(c, [-1.0, 2.0]), b.mul(k6, sin1, s)]
    out[2] = b.mul(math.sqrt(3 / (2 * pi)), out[2])
    if terms > 4:
        phi2 = b.math("MULTIPLY", phi, 2.0)
        cos2, sin2 = b.math("COSINE", phi2), b.math("SINE", phi2)
        k30 = math.sqrt(30 / pi)
        c2c = b.math("SUBTRACT", c2, c)
        two_c1 = b.poly(c, [-1.0, 2.0])
        out += [
            b.mul(k30, cos2, c2c),
            b.mul(k30, cos1, two_c1, s),
            b.mul(math.sqrt(5 / (2 * pi)), b.poly(c, [1.0, -6.0, 6.0])),
            b.mul(k30, sin1, two_c1, s),
            b.mul(k30, sin2, c2c),
        ]
        if terms > 9:
            phi3 = b.math("MULTIPLY", phi, 3.0)
            cos3, sin3 = b.math("COSINE", phi3), b.math("SINE", phi3)
            s2 = b.math("MULTIPLY", s, s)
            s3 = b.math("MULTIPLY", s2, s)
            k35, k210, k21 = 2 * math.sqrt(35 / pi), math.sqrt(210 / pi), 2 * math.sqrt(21 / pi)
            p31 = b.math("MULTIPLY", s, b.poly(c, [1.0, -5.0, 5.0]))
            t2s2 = b.math("MULTIPLY", two_c1, s2)
            out += [
                b.mul(k35, cos3, s3),
                b.mul(k210, cos2, t2s2),
                b.mul(k21, cos1, p31),
                b.mul(math.sqrt(7 / (2 * pi)), b.poly(c, [-1.0, 12.0, -30.0, 20.0])),
                b.mul(k21, sin1, p31),
                b.mul(k210, sin2, t2s2),
                b.mul(k35, sin3, s3),
            ]
    return out[:terms]
