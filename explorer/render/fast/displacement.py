"""Compiled twin of :mod:`explorer.render.techniques.displacement`'s shading and lighting (same steps)."""

from __future__ import annotations

import numpy as np

from ..twins import register
from . import kernels
from .base import facing_array
from .jit import njit, prange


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


@register("technique.displacement")
def displacement(ctx, out) -> None:
    """The compiled twin of :func:`shade` and the lighting."""
    s, r, cam = ctx.scene, ctx.displaced_raster, ctx.camera
    m = r.mesh
    light = np.asarray(s.light.vector, dtype=np.float64)
    _shade(r.tri, r.bary, m.faces, m.positions, m.normals, np.asarray(cam.eye, dtype=np.float64), cam.basis()[2],
           cam.orthographic, light, s.light.kind == "point",
           facing_array(ctx.displaced_facing), *kernels.material_args(s.material, s.light), r.index, out)

