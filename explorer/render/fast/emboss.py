"""Compiled twin of :mod:`explorer.render.techniques.emboss`'s shading and lighting (same steps)."""

from __future__ import annotations

import numpy as np

from ..techniques.emboss import difference_scale, vertex_shifts
from ..twins import register
from . import kernels, lighting
from .base import facing_array
from .jit import njit, prange


@njit(cache=True, parallel=True)
def _shifted(tri, bary, faces, uv, shift_v, length_v, uv_out, weight_out):
    """Per pixel: (u, v) plus the interpolated shift, and the interpolated |(lx', ly')|."""
    for p in prange(uv_out.shape[0]):
        uv_out[p, 0], uv_out[p, 1], weight_out[p] = _shifted_at(p, tri, bary, faces, uv, shift_v, length_v)


@njit(cache=True, inline="always")
def _shifted_at(p, tri, bary, faces, uv, shift_v, length_v):
    """Pixel p's (u, v) plus its interpolated shift, and its interpolated |(lx', ly')|."""
    return (uv[p, 0] + kernels.barycentric(shift_v, faces, tri, bary, p, 0),
            uv[p, 1] + kernels.barycentric(shift_v, faces, tri, bary, p, 1),
            kernels.barycentric(length_v, faces, tri, bary, p, 0))


@njit(cache=True, parallel=True)
def _shade_image(tri, bary, faces, uv, shift_v, length_v, values, wrap_u, wrap_v, n, points, view, light, point_light,
                 b0, facing, kd_scale, ka, kd, ks, shin, albedo, lc, index, out):
    """:func:`_shifted`, the bilinear B1 of a (H, W) height image at the shifted (u, v), and :func:`_shade`, in one
    pass (the same numbers: no per-pixel array between them)."""
    for p in prange(n.shape[0]):
        u1, v1, weight = _shifted_at(p, tri, bary, faces, uv, shift_v, length_v)
        b1 = kernels.bilinear_at(values, u1, v1, wrap_u, wrap_v)
        _lit(p, n, points, view, light, point_light, kd_scale * weight * (b0[p] - b1), facing, ka, kd, ks, shin,
             albedo, lc, index, out)


@njit(cache=True, parallel=True)
def _shade(n, points, view, light, point_light, b0, b1, weight, facing, kd_scale, ka, kd, ks, shin, albedo, lc, index,
           out):
    """Colours: smooth N.L and (N.H)^s with extra = kd a r / shift |l'_xy| (B0 - B1) added to the diffuse."""
    for p in prange(n.shape[0]):
        _lit(p, n, points, view, light, point_light, kd_scale * weight[p] * (b0[p] - b1[p]), facing, ka, kd, ks, shin,
             albedo, lc, index, out)


@njit(cache=True, inline="always")
def _lit(p, n, points, view, light, point_light, extra, facing, ka, kd, ks, shin, albedo, lc, index, out):
    """Pixel p lit with the smooth normal, ``extra`` (the embossed difference) added to its diffuse term; both
    flipped where the pixel sees its triangle's back."""
    lx, ly, lz, hx, hy, hz = kernels.light_and_half(points[p, 0], points[p, 1], points[p, 2], light, point_light,
                                                    view[p, 0], view[p, 1], view[p, 2])
    s = kernels.side(facing, p)
    lighting.lit(s * n[p, 0], s * n[p, 1], s * n[p, 2], lx, ly, lz, hx, hy, hz, s * extra, ka, kd, ks, shin, albedo, lc,
                out, index[p])


@register("technique.emboss")
def emboss(ctx, out) -> None:
    """The compiled twin of :func:`shade` and the lighting, for every height (image heights sampled compiled)."""
    s, r, g = ctx.scene, ctx.raster, ctx.geometry
    shift_v, length = vertex_shifts(ctx)
    length = np.ascontiguousarray(length).reshape(-1, 1)  # a column: kernels.barycentric reads (V, C)
    height = ctx.height
    values = getattr(height, "values", None)
    light = np.asarray(s.light.vector, dtype=np.float64)
    ka, kd, ks, shin, albedo, lc = kernels.material_args(s.material, s.light)
    light_args = (kd * difference_scale(ctx), ka, kd, ks, shin, albedo, lc, r.index, out)
    if values is not None and values.dtype == np.float64:
        _shade_image(r.tri, r.bary, r.mesh.faces, g.uv, shift_v, length, values, height.wrap[0], height.wrap[1], g.n,
                     g.point, ctx.view_dirs, light, s.light.kind == "point", ctx.heights, facing_array(ctx.facing), *light_args)
        return
    # a procedural height: evaluated at the shifted (u, v) by its own (vectorized) formula
    uv1 = np.empty((len(r.index), 2))
    weight = np.empty(len(r.index))
    _shifted(r.tri, r.bary, r.mesh.faces, g.uv, shift_v, length, uv1, weight)
    b1 = np.asarray(height.height(uv1), dtype=np.float64)
    _shade(g.n, g.point, ctx.view_dirs, light, s.light.kind == "point", ctx.heights, b1, weight, facing_array(ctx.facing),
           *light_args)

