"""Blinn's bump mapping, per pixel from the height field's derivatives (slide "Bump Mapping").

N' = Ou x Ov + D with D = a Bu (n x Ov) - a Bv (n x Ou) (:func:`explorer.bump.blinn_terms`),
evaluated at every covered pixel from the height field's own Bu, Bv (central
differences of one texel for image heights, analytic for procedural ones).
Approximations: drops the a B dn terms (error O(a^2) against the truly displaced
surface); with ``mistake`` the classic unit-n + D instead of Ou x Ov + D.
"""

from __future__ import annotations

from .base import Technique, light_world, light_world_fast


def shade(ctx):
    """Unit N' = normalize(Ou x Ov + a G) (or the mistake n + a G), lit in world space."""
    return light_world(ctx, ctx.blinn.unit_normal(ctx.amplitude, ctx.scene.mistake))


def fast(ctx, out) -> None:
    t = ctx.blinn
    light_world_fast(ctx, t.origin(ctx.scene.mistake), t.g, ctx.amplitude, out)


def inputs(ctx) -> list:
    return [ctx.blinn.base, ctx.blinn.g, ctx.geometry.n, ctx.view_dirs]


TECHNIQUE = Technique("blinn", "Bump Mapping", "N' = Ou x Ov + D from the height derivatives, per pixel", shade, fast,
                      inputs=inputs)
