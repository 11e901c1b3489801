"""The bump-mapping techniques of the lecture, in one registry.

Each technique reads what it needs from a :class:`~explorer.render.context.ShadeContext`
and returns a :class:`Shading`: the diffuse and specular terms per covered pixel,
the world-space shading normal it used (for the error map; None where a technique
has no normal), and an additive intensity (emboss). Lighting weights and colours
are applied afterwards, by the same code for every technique.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..lighting import diffuse_specular, half_vector
from ..vecmath import dot, normalize
from .context import ShadeContext
from .dot3 import renormalize


@dataclass(frozen=True)
class Shading:
    """Per-pixel result of a technique, over the covered pixels (P of them).

    Attributes
    ----------
    diffuse, specular : (P,)
        max(0, N.L) and max(0, N.H)^s.
    normal : (P, 3) or None
        World-space unit shading normal.
    extra : (P,) or float
        Intensity added to the diffuse term (emboss).
    n_dot_l : (P,)
        N.L before clamping (for analysis).
    """

    diffuse: np.ndarray
    specular: np.ndarray
    normal: np.ndarray | None
    n_dot_l: np.ndarray
    extra: np.ndarray | float = 0.0


@dataclass(frozen=True)
class Technique:
    """A registered technique: its function, the slide it comes from, and its approximations."""

    name: str
    shade: Callable[[ShadeContext], Shading]
    slide: str
    summary: str
    displaced: bool = False  # shades the displaced surface's own raster


def light_world(ctx: ShadeContext, normal) -> Shading:
    """World-space Blinn-Phong of unit normals: max(0, N.L), max(0, N.H)^s."""
    d, s = diffuse_specular(normal, ctx.light_dirs, ctx.half_dirs, ctx.scene.material.shininess)
    return Shading(d, s, normal, dot(normal, ctx.light_dirs))


def shade_none(ctx: ShadeContext) -> Shading:
    """Smooth shading with the unbumped unit normal n."""
    return light_world(ctx, ctx.geometry.sample.n)


def blinn_normal(ctx: ShadeContext, bump_direction=None) -> np.ndarray:
    """Unit N' = normalize(Ou x Ov + a G) (or the mistake n + a G), G = Bu (n x Ov) - Bv (n x Ou)."""
    g = ctx.geometry
    base = g.sample.n if ctx.scene.mistake else g.normal
    G = ctx.bump_direction if bump_direction is None else bump_direction
    return normalize(base + ctx.amplitude * G, fallback=g.sample.n)


def shade_blinn(ctx: ShadeContext) -> Shading:
    """Blinn's N' = (Ou x Ov) + D per pixel from the height field's derivatives (slide "Bump Mapping")."""
    return light_world(ctx, blinn_normal(ctx))


def shade_offset_map(ctx: ShadeContext) -> Shading:
    """Blinn's N' with (Bu, Bv) sampled bilinearly from the stored offset-vector map."""
    return light_world(ctx, blinn_normal(ctx, ctx.offset_direction))


def shade_normal_map(ctx: ShadeContext) -> Shading:
    """Dot3: N' from a tangent-space normal map, L and H from the vertices (slides "Dot3", "Light Vector in Tangent Space").

    Per vertex: L and H are moved into that vertex's tangent space with M (rows t, b,
    n), optionally range-compressed to 8 bits as a vertex colour, interpolated with
    the barycentrics, and renormalized per pixel by ``scene.renorm``. N'.L and
    (N'.H)^s are then evaluated in tangent space. Approximations: the frame varies
    linearly across each triangle only through L; the fetched normal is bilinear
    and renormalized.
    """
    s = ctx.scene
    n_ts = ctx.map_normal_tangent
    l_v, h_v = ctx.vertex_light_tangent
    r = ctx.raster
    l_px = renormalize(ctx.mesh.interpolate(l_v, r.tri, r.bary), s.renorm, s.cube_size)
    h_px = renormalize(ctx.mesh.interpolate(h_v, r.tri, r.bary), s.renorm, s.cube_size)
    d, sp = diffuse_specular(n_ts, l_px, h_px, s.material.shininess)
    return Shading(d, sp, ctx.frame.world_from_tangent(n_ts), dot(n_ts, l_px))


def shade_rotation(ctx: ShadeContext) -> Shading:
    """N' = R n: n rotated by a stored per-texel quaternion (slide "Bump Mapping Representation").

    See :attr:`ShadeContext.rotated_normal`: the quaternion map is blended bilinearly
    and renormalized (nlerp), rotates the tangent-space z axis, and the result goes
    to world space with the pixel's frame.
    """
    return light_world(ctx, ctx.rotated_normal)


def shade_emboss(ctx: ShadeContext) -> Shading:
    """Emboss: B(u, v) - B(u + du, v + dv), shifted towards the light, added to ordinary lighting.

    Slides "Emboss Bump Mapping" and "Shifting (u,v) in the light direction?": at each
    vertex the light goes to tangent space with M, (lx', ly') is normalized and
    multiplied by 1/r (r the texture resolution, times ``scene.emboss_shift`` texels)
    and added to (u, v); the shift is interpolated across triangles. The difference
    is scaled by a |l'_xy| r / shift and the diffuse weight, which makes it equal to
    Blinn's first-order term a (D.L) on the unit plane; it is added to the unbumped
    N.L. Approximations: ignores the stretch of Ou, Ov; no normal exists (no
    specular from the bumps, no error map); with the light along n the shift is zero
    (defined, no NaN) and the bumps vanish.
    """
    s = ctx.scene
    w, h = ctx.map_resolution
    l_v, _ = ctx.vertex_light_tangent
    lxy = l_v[:, :2]
    length = np.hypot(lxy[:, 0], lxy[:, 1])
    ok = length > 1e-12
    direction = np.where(ok[:, None], lxy / np.where(ok, length, 1.0)[:, None], 0.0)
    shift_v = direction * (s.emboss_shift / np.array([w, h]))
    r = ctx.raster
    shift = ctx.mesh.interpolate(shift_v, r.tri, r.bary)
    weight = ctx.mesh.interpolate(length, r.tri, r.bary)
    uv = ctx.geometry.sample.uv
    b0 = ctx.heights
    b1 = ctx.height.height(uv + shift)
    scale = ctx.amplitude * np.sqrt(w * h) / s.emboss_shift
    extra = s.material.diffuse * scale * weight * (b0 - b1)
    base = shade_none(ctx)
    return Shading(base.diffuse, base.specular, None, base.n_dot_l + extra / max(s.material.diffuse, 1e-12), extra)


def shade_displacement(ctx: ShadeContext) -> Shading:
    """The reference: the surface truly displaced by a B n, rasterized and shaded with its own normals.

    Shades the pixels of :attr:`ShadeContext.displaced_raster` (not the undisplaced
    one). Vertex normals are the exact displaced normals at the vertices,
    interpolated and renormalized per pixel; the remaining error is the
    tessellation's. Silhouettes and occlusion are those of the real bumps.
    """
    r = ctx.displaced_raster
    normal = normalize(r.mesh.interpolate(r.mesh.normals, r.tri, r.bary)).astype(ctx.dtype)
    points = r.mesh.interpolate(r.mesh.positions, r.tri, r.bary)
    l = ctx.scene.light.direction_to(points).astype(ctx.dtype)
    h = half_vector(l, ctx.camera.view_vectors(points))
    d, s = diffuse_specular(normal, l, h, ctx.scene.material.shininess)
    return Shading(d, s, normal, dot(normal, l))


TECHNIQUES: dict[str, Technique] = {
    t.name: t
    for t in (
        Technique("none", shade_none, "Basic Idea", "smooth shading with the unbumped normal"),
        Technique("blinn", shade_blinn, "Bump Mapping", "N' = Ou x Ov + D from the height derivatives, per pixel"),
        Technique("offset-map", shade_offset_map, "Bump Mapping Representation", "N' from a stored (Bu, Bv) offset-vector map"),
        Technique("normal-map", shade_normal_map, "Dot3 Bump Mapping", "tangent-space normal map, per-vertex light in tangent space"),
        Technique("rotation", shade_rotation, "Bump Mapping Representation", "n rotated by a stored quaternion map"),
        Technique("emboss", shade_emboss, "Emboss Bump Mapping", "shift towards the light, subtract, add to N.L"),
        Technique("displacement", shade_displacement, "Surface Displacement", "true displacement O' = O + a B n (reference)",
                  displaced=True),
    )
}
