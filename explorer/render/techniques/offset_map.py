"""Blinn's N' from a stored offset-vector map (slide "Bump Mapping Representation").

"For efficiency, we can store Bu and Bv in a 2-component texture map ... commonly
called an offset vector map. Note: Bu and Bv are oriented in tangent space." The
map holds (Bu, Bv) at texel centres (:func:`explorer.representations.offset_map`);
each pixel reads it bilinearly and builds N' exactly as ``blinn`` does. On image
heights of the map's own resolution it equals ``blinn`` up to the bilinear blend of
the differences.
"""

from __future__ import annotations

from ...bump import blinn_terms
from ...representations import offset_map as bake_offset_map
from ..context import derived
from ..twins import accelerated
from .base import BLINN_MISTAKE, Shading, Technique, blinn_inputs, light_world


@derived(uses=("bump_field", "map_resolution"))
@accelerated
def offset_map(q):
    """The (Bu, Bv) texture, one texel per map texel (image heights: by the scene's gradient operator)."""
    w, h = q.map_resolution
    return bake_offset_map(q.bump_field, w, h)


@derived(uses=("offset_map", "map_stencil", "uv", "geometry", "dtype"))
@accelerated
def offset_blinn(q):
    """Blinn's terms at each pixel with (Bu, Bv) fetched bilinearly from the offset map."""
    buv = q.offset_map.sample(None, q.map_stencil).astype(q.dtype)
    return blinn_terms(q.geometry, buv[:, 0], buv[:, 1])


def terms(ctx):
    """Blinn's terms at each covered pixel with the stored (Bu, Bv) (:data:`offset_blinn`)."""
    return ctx.offset_blinn


def shade(ctx) -> Shading:
    """N' = base + a G as ``blinn`` builds it, from the stored (Bu, Bv), normalized and lit in world space."""
    t = terms(ctx)
    n_prime = t.unit_normal(ctx.amplitude, ctx.scene.mistake)
    return light_world(ctx, n_prime)


TECHNIQUE = Technique("offset-map", "Bump Mapping Representation", "N' from a stored (Bu, Bv) offset-vector map", shade,
                      inputs=blinn_inputs(terms), terms=terms, formula="N′ = Ou×Ov + D, (Bu,Bv) stored",
                      mistake_formula=BLINN_MISTAKE, colour="#17becf", order=2)
