"""Blinn's N' from a stored offset-vector map (slide "Bump Mapping Representation").

"For efficiency, we can store Bu and Bv in a 2-component texture map ... commonly
called an offset vector map. Note: Bu and Bv are oriented in tangent space." The
map holds (Bu, Bv) at texel centres (:func:`explorer.representations.offset_map`);
each pixel reads it bilinearly and builds N' exactly as ``blinn`` does. On image
heights of the map's own resolution it equals ``blinn`` up to the bilinear blend of
the differences.
"""

from __future__ import annotations

import numpy as np

from ...bump import blinn_terms, blinn_terms_of
from ...representations import offset_map as bake_offset_map
from ...texture import TextureMap, texel_centres
from ..context import derived, gradient_at
from .base import blinn_technique


@derived(uses=("bump_field", "map_resolution"))
def offset_map(q):
    """The (Bu, Bv) texture, one texel per map texel (image heights: by the scene's gradient operator).

    Compiled: the pixels' own gradient pass over the texel centres (:func:`~explorer.render.context.gradient_at`),
    the numbers of :func:`explorer.representations.offset_map`.
    """
    w, h = q.map_resolution
    if not q.options.compiled:
        return bake_offset_map(q.bump_field, w, h)
    bu, bv = gradient_at(q.bump_field, texel_centres(w, h).reshape(-1, 2), True)
    return TextureMap(np.stack((bu, bv), axis=-1).reshape(h, w, 2), copy=False)


@derived(uses=("offset_map", "map_stencil", "uv", "geometry", "dtype"))
def offset_blinn(q):
    """Blinn's terms at each pixel with (Bu, Bv) fetched bilinearly from the offset map.

    Compiled (:func:`explorer.render.kernels.lookup_blinn`) in float64: the same numbers
    as the lookup followed by :func:`explorer.bump.blinn_terms`.
    """
    g, uv = q.geometry, q.uv
    if not (q.options.compiled and g.n.dtype == np.float64 and uv.dtype == np.float64):
        buv = q.offset_map.sample(None, q.map_stencil).astype(q.dtype)
        return blinn_terms(g, buv[:, 0], buv[:, 1])
    from .. import kernels

    texels = q.offset_map.texels
    out = np.empty_like(g.n)
    kernels.lookup_blinn(texels.reshape(-1, 2), uv, texels.shape[1], texels.shape[0], g.n, g.ou, g.ov, out)
    return blinn_terms_of(g, out)


TECHNIQUE = blinn_technique("offset-map", "Bump Mapping Representation", "N' from a stored (Bu, Bv) offset-vector map",
                            lambda ctx: ctx.offset_blinn, formula="N′ = Ou×Ov + D, (Bu,Bv) stored", colour="#17becf",
                            order=2)
