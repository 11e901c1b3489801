"""True displacement, the reference: O' = O + a B n, rasterized and shaded (slide "Surface Displacement").

"Bumps: small deviations along the normal direction from the surface: X' = X + B N."
The surface is tessellated finely (``shape.displace_tessellation``, by default 4x the
surface's grid), every vertex is moved along its unit normal and given the exact
displaced normal (nothing dropped, :func:`explorer.bump.exact_displaced_normal`);
the pixels are those of this displaced mesh, so silhouettes and occlusion are
those of the real bumps. Approximation: the tessellation's only. A loaded mesh is
displaced at its own vertices with Blinn's vertex normals (it carries no curvature).
"""

from __future__ import annotations

from ...lighting import diffuse_specular, half_vector
from ...vecmath import dot, normalize
from ..context import body_of, camera_raster, derived, facing_of
from ..mesh import displacement_at_vertices, displacement_grid
from .base import Shading, Technique, facing_normal


@derived(reads=("shape.displace_tessellation", "shape.surface"), uses=("surface", "loaded_mesh", "height"))
def displacement_samples(q):
    """O, Ou, Ov, n, B, Bu, Bv (and dn) at the vertices to displace: a fine grid, or a loaded mesh's own (amplitude-free)."""
    if q.surface is None:
        return displacement_at_vertices(q.loaded_mesh, q.height)
    return displacement_grid(q.surface, q.height, *q.scene.effective_displace_tessellation)


@derived(uses=("displacement_samples", "amplitude"))
def displaced_mesh(q):
    """The truly displaced surface: exact normals on a parametric surface, Blinn's at a loaded mesh's vertices."""
    return q.displacement_samples.displace(q.amplitude, compiled=q.options.compiled)


@derived(reads=("view.size",), uses=("displaced_mesh", "camera", "surface"))
def displaced_raster(q):
    """What each pixel sees of the displaced mesh (:func:`explorer.render.context.camera_raster`)."""
    return camera_raster(q, q.displaced_mesh)


@derived(uses=("displaced_raster", "camera", "surface"))
def displaced_facing(q):
    """:func:`explorer.render.context.facing` of the displaced raster (not checked on a closed surface seen
    from outside, whose back faces the 3D view culls)."""
    return facing_of(q.displaced_raster, q.camera, body_of(q, q.displaced_raster.mesh), q.options.compiled)


def shade(ctx) -> Shading:
    """Each pixel of the displaced raster lit with the interpolated, renormalized exact vertex normals
    (flipped where the pixel sees its triangle's back)."""
    r = ctx.displaced_raster
    normal = normalize(r.mesh.interpolate(r.mesh.normals, r.tri, r.bary)).astype(ctx.dtype)
    lit = facing_normal(ctx.displaced_facing, normal)
    points = r.mesh.interpolate(r.mesh.positions, r.tri, r.bary)
    l = ctx.scene.light.direction_to(points).astype(ctx.dtype)
    h = half_vector(l, ctx.camera.view_vectors(points))
    d, s = diffuse_specular(lit, l, h, ctx.scene.material.shininess)
    return Shading(d, s, normal, dot(lit, l))


def pixels(ctx):
    return ctx.displaced_raster


def inputs(ctx) -> list:
    r = ctx.displaced_raster
    return [r.tri, r.bary]


TECHNIQUE = Technique("displacement", "Surface Displacement", "true displacement O' = O + a B n (reference)", shade,
                      pixels=pixels, inputs=inputs, facing=lambda ctx: ctx.displaced_facing,
                      formula="O′ = O + aBn, own normal", colour="#2ca02c", order=6)
