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
from ..context import derived
from ..mesh import displace_mesh, tessellate_displaced
from ..raster import rasterize
from .base import Shading, Technique


@derived(reads=("shape.displace_tessellation", "shape.surface"), uses=("surface", "loaded_mesh", "height", "amplitude"))
def displaced_mesh(q):
    """The truly displaced surface: a fine grid with exact normals, or a loaded mesh at its own vertices."""
    if q.surface is None:
        return displace_mesh(q.loaded_mesh, q.height, q.amplitude)
    return tessellate_displaced(q.surface, q.height, q.amplitude, *q.scene.effective_displace_tessellation)


@derived(reads=("view.size",), uses=("displaced_mesh", "camera"))
def displaced_raster(q):
    w, h = q.scene.size
    return rasterize(q.displaced_mesh, q.camera, w, h)


def shade(ctx) -> Shading:
    """Each pixel of the displaced raster lit with the interpolated, renormalized exact vertex normals."""
    r = ctx.displaced_raster
    normal = normalize(r.mesh.interpolate(r.mesh.normals, r.tri, r.bary)).astype(ctx.dtype)
    points = r.mesh.interpolate(r.mesh.positions, r.tri, r.bary)
    l = ctx.scene.light.direction_to(points).astype(ctx.dtype)
    h = half_vector(l, ctx.camera.view_vectors(points))
    d, s = diffuse_specular(normal, l, h, ctx.scene.material.shininess)
    return Shading(d, s, normal, dot(normal, l))


def pixels(ctx):
    return ctx.displaced_raster


def inputs(ctx) -> list:
    r = ctx.displaced_raster
    return [r.tri, r.bary]


TECHNIQUE = Technique("displacement", "Surface Displacement", "true displacement O' = O + a B n (reference)", shade,
                      pixels=pixels, inputs=inputs)
