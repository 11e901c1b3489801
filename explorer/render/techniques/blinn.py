"""Blinn's bump mapping, per pixel from the height field's derivatives (slide "Bump Mapping").

N' = Ou x Ov + D with D = a Bu (n x Ov) - a Bv (n x Ou) (:func:`explorer.bump.blinn_terms`),
evaluated at every covered pixel from the height field's own Bu, Bv (central
differences of one texel for image heights, analytic for procedural ones), then
normalized and lit in world space. Approximations: drops the a B dn terms (error
O(a^2) against the truly displaced surface); with ``bump.mistake`` the classic
unit-n + D instead of Ou x Ov + D.
"""

from __future__ import annotations

from .base import BLINN_MISTAKE, Shading, Technique, blinn_inputs, light_world


def terms(ctx):
    """Blinn's terms at each covered pixel (:data:`explorer.render.context.blinn`): base = Ou x Ov and
    G = Bu (n x Ov) - Bv (n x Ou), from the height's own Bu, Bv there."""
    return ctx.blinn


def shade(ctx) -> Shading:
    """N' = base + a G, normalized (the mistake: n + a G), lit by N'.L and (N'.H)^8 in world space."""
    t = terms(ctx)
    n_prime = t.unit_normal(ctx.amplitude, ctx.scene.mistake)
    return light_world(ctx, n_prime)


TECHNIQUE = Technique("blinn", "Bump Mapping", "N' = Ou x Ov + D from the height derivatives, per pixel", shade,
                      inputs=blinn_inputs(terms), terms=terms, formula="N′ = Ou×Ov + D per pixel",
                      mistake_formula=BLINN_MISTAKE, colour="#1f77b4", order=1)
