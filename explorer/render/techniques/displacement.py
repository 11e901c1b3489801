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

import numpy as np
from ..jit import njit, prange

from ...lighting import diffuse_specular, half_vector
from ...vecmath import dot, normalize
from .. import kernels
from ..context import body_of, camera_raster, derived, facing_of
from ..mesh import displacement_at_vertices, displacement_grid
from .base import Shading, Technique, facing_array, facing_normal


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


@njit(cache=True, parallel=True)
def _shade(tri, bary, faces, positions, normals, eye, forward, orthographic, light, point_light, facing, ka, kd, ks,
           shin, albedo, lc, index, out):
    """Colours of the displaced raster: interpolated exact vertex normals and positions, renormalized, lit."""
    for p in prange(tri.shape[0]):
        i0, i1, i2 = faces[tri[p], 0], faces[tri[p], 1], faces[tri[p], 2]
        b0, b1, b2 = bary[p, 0], bary[p, 1], bary[p, 2]
        nx = normals[i0, 0] * b0 + normals[i1, 0] * b1 + normals[i2, 0] * b2
        ny = normals[i0, 1] * b0 + normals[i1, 1] * b1 + normals[i2, 1] * b2
        nz = normals[i0, 2] * b0 + normals[i1, 2] * b1 + normals[i2, 2] * b2
        nx, ny, nz = kernels.unit(nx, ny, nz, 0.0, 0.0, 1.0)
        px = positions[i0, 0] * b0 + positions[i1, 0] * b1 + positions[i2, 0] * b2
        py = positions[i0, 1] * b0 + positions[i1, 1] * b1 + positions[i2, 1] * b2
        pz = positions[i0, 2] * b0 + positions[i1, 2] * b1 + positions[i2, 2] * b2
        if orthographic:
            vx, vy, vz = -forward[0], -forward[1], -forward[2]
        else:
            vx, vy, vz = kernels.unit(eye[0] - px, eye[1] - py, eye[2] - pz, 0.0, 0.0, 1.0)
        lx, ly, lz, hx, hy, hz = kernels.light_and_half(px, py, pz, light, point_light, vx, vy, vz)
        s = kernels.side(facing, p)
        kernels.lit(s * nx, s * ny, s * nz, lx, ly, lz, hx, hy, hz, 0.0, ka, kd, ks, shin, albedo, lc, out, index[p])


def fast(ctx, out) -> None:
    """The compiled twin of :func:`shade` and the lighting."""
    s, r, cam = ctx.scene, ctx.displaced_raster, ctx.camera
    m = r.mesh
    light = np.asarray(s.light.vector, dtype=np.float64)
    _shade(r.tri, r.bary, m.faces, m.positions, m.normals, np.asarray(cam.eye, dtype=np.float64), cam.basis()[2],
           cam.orthographic, light, s.light.kind == "point",
           facing_array(ctx.displaced_facing), *kernels.material_args(s.material, s.light), r.index, out)


def pixels(ctx):
    return ctx.displaced_raster


def inputs(ctx) -> list:
    r = ctx.displaced_raster
    return [r.tri, r.bary]


TECHNIQUE = Technique("displacement", "Surface Displacement", "true displacement O' = O + a B n (reference)", shade,
                      fast, pixels=pixels, inputs=inputs, facing=lambda ctx: ctx.displaced_facing,
                      formula="O′ = O + aBn, own normal", colour="#2ca02c", order=6)
