"""Blinn's bump mapping, per pixel from the height field's derivatives (slide "Bump Mapping").

N' = Ou x Ov + D with D = a Bu (n x Ov) - a Bv (n x Ou) (:func:`explorer.bump.blinn_terms`),
evaluated at every covered pixel from the height field's own Bu, Bv (central
differences of one texel for image heights, analytic for procedural ones), then
normalized and lit in world space. Approximations: drops the a B dn terms (error
O(a^2) against the truly displaced surface); with ``bump.mistake`` the classic
unit-n + D instead of Ou x Ov + D.
"""

from __future__ import annotations

from .base import blinn_technique

TECHNIQUE = blinn_technique("blinn", "Bump Mapping", "N' = Ou x Ov + D from the height derivatives, per pixel",
                            lambda ctx: ctx.blinn, formula="N′ = Ou×Ov + D per pixel", colour="#1f77b4", order=1)
