"""Compiled twin of :mod:`explorer.render.techniques.displacement`'s shading and lighting (same steps)."""

from __future__ import annotations

import numpy as np

from ..twins import register
from . import kernels, lighting
from .base import facing_array
from .jit import njit, prange


@njit(cache=True, parallel=True)
def _shade(tri, bary, faces, positions, normals, eye, forward, orthographic, light, point_light, facing, ka, kd, ks,
           shin, albedo, lc, index, out):
    """Colours of the displaced raster: interpolated exact vertex normals and positions, renormalized, lit."""
    for p in prange(tri.shape[0]):
        nx, ny, nz = kernels.unit(kernels.barycentric(normals, faces, tri, bary, p, 0),
                                  kernels.barycentric(normals, faces, tri, bary, p, 1),
                                  kernels.barycentric(normals, faces, tri, bary, p, 2), 0.0, 0.0, 1.0)
        px, py, pz = (kernels.barycentric(positions, faces, tri, bary, p, 0),
                      kernels.barycentric(positions, faces, tri, bary, p, 1),
                      kernels.barycentric(positions, faces, tri, bary, p, 2))
        if orthographic:
            vx, vy, vz = -forward[0], -forward[1], -forward[2]
        else:
            vx, vy, vz = kernels.unit(eye[0] - px, eye[1] - py, eye[2] - pz, 0.0, 0.0, 1.0)
        lx, ly, lz, hx, hy, hz = kernels.light_and_half(px, py, pz, light, point_light, vx, vy, vz)
        s = kernels.side(facing, p)
        lighting.lit(s * nx, s * ny, s * nz, lx, ly, lz, hx, hy, hz, 0.0, ka, kd, ks, shin, albedo, lc, out, index[p])


@register("technique.displacement")
def displacement(ctx, out) -> None:
    """The compiled twin of :func:`shade` and the lighting."""
    s, r, cam = ctx.scene, ctx.displaced_raster, ctx.camera
    m = r.mesh
    light = np.asarray(s.light.vector, dtype=np.float64)
    _shade(r.tri, r.bary, m.faces, m.positions, m.normals, np.asarray(cam.eye, dtype=np.float64), cam.basis()[2],
           cam.orthographic, light, s.light.kind == "point",
           facing_array(ctx.displaced_facing), *kernels.material_args(s.material, s.light), r.index, out)

