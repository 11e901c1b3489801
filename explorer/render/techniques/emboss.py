"""Emboss bump mapping: shift towards the light, subtract, add to ordinary lighting.

Slides "Emboss Bump Mapping" and "Shifting (u,v) in the light direction? (II)": "a
cheap bump mapping implementation (but not really bump mapping)". The height map
is applied twice: once as it is, once with (u, v) shifted towards the light, and
the difference B(u, v) - B(u + du, v + dv) is added to the ordinary N.L. At each
vertex the light goes to tangent space with M, (lx', ly') is normalized and
multiplied by 1/r (r the texture resolution, times ``emboss.emboss_shift`` texels)
and added to (u, v); the shift is interpolated across triangles. The difference is
scaled by a |l'_xy| r / shift and the diffuse weight, which makes it equal to
Blinn's first-order term a (D.L) on the unit plane.

Approximations: ignores the stretch of Ou, Ov (the bumps are too strong where
|Ou x Ov| > 1); no normal exists (no specular from the bumps, no error map); with
the light along n the shift is zero (defined, no NaN) and the bumps vanish; shifts
of several texels give double images.
"""

from __future__ import annotations

import numpy as np

from .base import Shading, Technique
from .none import shade as shade_smooth


def vertex_shifts(ctx) -> tuple[np.ndarray, np.ndarray]:
    """Per vertex: the (u, v) shift towards the light, (lx', ly') / |(lx', ly')| times shift / r, and |(lx', ly')|."""
    w, h = ctx.map_resolution
    l_v, _ = ctx.vertex_light_tangent
    lxy = l_v[:, :2]
    length = np.hypot(lxy[:, 0], lxy[:, 1])
    ok = length > 1e-12
    direction = np.where(ok[:, None], lxy / np.where(ok, length, 1.0)[:, None], 0.0)
    return direction * (ctx.scene.emboss_shift / np.array([w, h])), length


def difference_scale(ctx) -> float:
    """a r / shift, r = sqrt(W H) the texture resolution: makes the difference Blinn's first-order a (D.L) on the plane."""
    w, h = ctx.map_resolution
    return ctx.amplitude * np.sqrt(w * h) / ctx.scene.emboss_shift


def shade(ctx) -> Shading:
    """The unbumped N.L plus the embossed difference (no normal)."""
    s = ctx.scene
    shift_v, length = vertex_shifts(ctx)
    r = ctx.raster
    shift = r.mesh.interpolate(shift_v, r.tri, r.bary)
    weight = r.mesh.interpolate(length, r.tri, r.bary)
    b0 = ctx.heights
    b1 = ctx.height.height(ctx.geometry.uv + shift)
    extra = s.material.diffuse * difference_scale(ctx) * weight * (b0 - b1)
    if ctx.facing is not None:  # seen from its back, N.L and its first-order change flip together
        extra = extra * ctx.facing
    base = shade_smooth(ctx)
    return Shading(base.diffuse, base.specular, None, base.n_dot_l + extra / max(s.material.diffuse, 1e-12), extra)


def inputs(ctx) -> list:
    g, r = ctx.geometry, ctx.raster
    return [g.uv, g.n, g.point, ctx.heights, r.tri, r.bary]


TECHNIQUE = Technique("emboss", "Emboss Bump Mapping", "shift towards the light, subtract, add to N.L", shade,
                      inputs=inputs, formula="N·L + k[B(u,v) − B(u+Δ)]", colour="#ff7f0e", order=5)

