"""Compiled twins of :mod:`explorer.render.techniques.offset_map` (same names, same steps)."""

from __future__ import annotations

import numpy as np

from ...bump import blinn_terms_of
from ...texture import TextureMap, texel_centres
from ..context import gradient_at
from ..twins import register
from . import kernels


@register("techniques.offset_map.offset_map")
def offset_map(q):
    """The (Bu, Bv) texture by the pixels' own gradient pass over the texel centres (:func:`gradient_at`),
    the numbers of :func:`explorer.representations.offset_map`."""
    w, h = q.map_resolution
    bu, bv = gradient_at(q.bump_field, texel_centres(w, h).reshape(-1, 2), True)
    return TextureMap(np.stack((bu, bv), axis=-1).reshape(h, w, 2), copy=False)


@register("techniques.offset_map.offset_blinn")
def offset_blinn(q):
    """The lookup and :func:`explorer.bump.blinn_terms` in one pass (:func:`kernels.lookup_blinn`, the same
    numbers). Float64 only."""
    g, uv = q.geometry, q.uv
    if not (g.n.dtype == np.float64 and uv.dtype == np.float64):
        return NotImplemented
    texels = q.offset_map.texels
    out = np.empty_like(g.n)
    kernels.lookup_blinn(texels.reshape(-1, 2), uv, texels.shape[1], texels.shape[0], g.n, g.ou, g.ov, out)
    return blinn_terms_of(g, out)
