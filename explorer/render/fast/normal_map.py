"""Compiled twins of :mod:`explorer.render.techniques.normal_map` (same names, same steps)."""

from __future__ import annotations

import math

import numpy as np

from ...representations import SNAP8, green_sign
from ...texture import TextureMap, texel_centres
from ..context import blinn_at, frame_of, geometry_at, gradient_at
from ..twins import register
from . import kernels, lighting
from .base import facing_array
from .jit import njit, prange

RENORM_CODES = {"none": 0, "normalize": 1, "cube": 2}
_INV_SNAP8 = 1.0 / SNAP8  # as explorer.representations.codes8 multiplies


@register("techniques.normal_map.texel_terms")
def texel_terms(q):
    """On a surface, the pixels' own compiled passes over the texel centres (:func:`geometry_at`,
    :func:`gradient_at`, :func:`blinn_at`, :func:`frame_of`), within a few ulp of
    :func:`explorer.representations.tangent_terms`; a mesh is left to the reference."""
    if q.surface is None:
        return NotImplemented
    w, h = q.map_resolution
    uv = texel_centres(w, h).reshape(-1, 2)
    g = geometry_at(q.surface, uv, None, True)
    terms = blinn_at(g, *gradient_at(q.bump_field, uv, True), True).in_frame(frame_of(g, True))
    return type(terms)(terms.base.reshape(h, w, 3), terms.n, terms.g.reshape(h, w, 3))


@njit(cache=True, parallel=True)
def _bake(base, g, amplitude, mistake, bits8, green_sign, out):
    """The compiled twin of :func:`bake_reference` over flat texels (T, 3), into ``out``."""
    for k in prange(out.shape[0]):
        if mistake:  # the unit n of a tangent frame is +z
            x, y, z = amplitude * g[k, 0], amplitude * g[k, 1], 1.0 + amplitude * g[k, 2]
        else:
            x = base[k, 0] + amplitude * g[k, 0]
            y = base[k, 1] + amplitude * g[k, 1]
            z = base[k, 2] + amplitude * g[k, 2]
        x, y, z = kernels.unit(x, y, z, 0.0, 0.0, 1.0)
        if bits8:  # c = round(255 (x/2 + 1/2)) of x snapped to SNAP8 (codes8), read back as 2c/255 - 1, renormalized
            x, y, z = np.rint(x * _INV_SNAP8) * SNAP8, np.rint(y * _INV_SNAP8) * SNAP8, np.rint(z * _INV_SNAP8) * SNAP8
            x = min(max(np.rint((x * 0.5 + 0.5) * 255.0), 0.0), 255.0) * (2.0 / 255.0) - 1.0
            y = (min(max(np.rint((y * 0.5 + 0.5) * 255.0), 0.0), 255.0) * (2.0 / 255.0) - 1.0) * green_sign
            z = min(max(np.rint((z * 0.5 + 0.5) * 255.0), 0.0), 255.0) * (2.0 / 255.0) - 1.0
            x, y, z = kernels.unit(x, y, z, 0.0, 0.0, 1.0)
        else:
            y *= green_sign
        out[k, 0], out[k, 1], out[k, 2] = x, y, z


@register("techniques.normal_map.normal_map")
def normal_map(q) -> TextureMap:
    """The map baked by :func:`_bake` (tests hold it equal to :func:`bake_reference`)."""
    s, t = q.scene, q.texel_terms
    h, w = t.base.shape[:2]
    out = np.empty((h * w, 3))
    _bake(t.base.reshape(-1, 3), t.g.reshape(-1, 3), float(q.amplitude), bool(s.mistake), s.normal_bits == 8,
          green_sign(s.green), out)
    return TextureMap(out.reshape(h, w, 3), copy=False)  # a new array, handed over


@register("techniques.normal_map.map_normal_tangent")
def map_normal_tangent(q) -> np.ndarray:
    """The lookup and renormalization in one pass (:func:`kernels.lookup_unit`, the same numbers). Float64 uv."""
    uv = q.uv
    if uv.dtype != np.float64:
        return NotImplemented
    texels = q.normal_map.texels
    out = np.empty((len(uv), 3))
    kernels.lookup_unit(texels.reshape(-1, 3), uv, texels.shape[1], texels.shape[0], out)
    return out.astype(q.dtype, copy=False)


@njit(cache=True, inline="always")
def _snap(c, m, size):
    """A minor cube-map coordinate c/m in [-1, 1] snapped to its texel centre."""
    i = math.floor((c / m + 1.0) * 0.5 * size)
    i = min(max(i, 0), size - 1)
    return (i + 0.5) / size * 2.0 - 1.0


@njit(cache=True, inline="always")
def _cube(x, y, z, size):
    """Nearest texel of a size^3 normalization cube map; see :func:`cube_map_normalize`."""
    ax, ay, az = abs(x), abs(y), abs(z)
    if ax >= ay and ax >= az:
        if ax <= 0.0:
            return 0.0, 0.0, 1.0
        return kernels.unit(math.copysign(1.0, x), _snap(y, ax, size), _snap(z, ax, size), 0.0, 0.0, 1.0)
    if ay >= az:
        return kernels.unit(_snap(x, ay, size), math.copysign(1.0, y), _snap(z, ay, size), 0.0, 0.0, 1.0)
    return kernels.unit(_snap(x, az, size), _snap(y, az, size), math.copysign(1.0, z), 0.0, 0.0, 1.0)


@njit(cache=True, parallel=True)
def shade_dot3(n_ts, tri, bary, faces, l_v, h_v, mode, cube_size, facing, ka, kd, ks, shin, albedo, lc, index, out):
    """Dot3 colours: per-vertex tangent-space L and H, interpolated, renormalized by ``mode``.

    ``mode`` 0 = none, 1 = normalize, 2 = cube map of ``cube_size`` (:data:`RENORM_CODES`).
    ``facing``: see :func:`explorer.render.fast.kernels.shade_world`. Pixel k is written to out[index[k]].
    """
    for k in prange(n_ts.shape[0]):
        lx, ly, lz = (kernels.barycentric(l_v, faces, tri, bary, k, 0), kernels.barycentric(l_v, faces, tri, bary, k, 1),
                      kernels.barycentric(l_v, faces, tri, bary, k, 2))
        hx, hy, hz = (kernels.barycentric(h_v, faces, tri, bary, k, 0), kernels.barycentric(h_v, faces, tri, bary, k, 1),
                      kernels.barycentric(h_v, faces, tri, bary, k, 2))
        if mode == 1:
            lx, ly, lz = kernels.unit(lx, ly, lz, 0.0, 0.0, 1.0)
            hx, hy, hz = kernels.unit(hx, hy, hz, 0.0, 0.0, 1.0)
        elif mode == 2:
            lx, ly, lz = _cube(lx, ly, lz, cube_size)
            hx, hy, hz = _cube(hx, hy, hz, cube_size)
        s = kernels.side(facing, k)
        lighting.lit(s * n_ts[k, 0], s * n_ts[k, 1], s * n_ts[k, 2], lx, ly, lz, hx, hy, hz, 0.0, ka, kd, ks, shin,
                    albedo, lc, out, index[k])


@register("technique.normal-map")
def normal_map_colours(ctx, out) -> None:
    """The colours of :func:`shade` and the lighting by :func:`shade_dot3`."""
    s = ctx.scene
    r = ctx.raster
    l_v, h_v = ctx.vertex_light_tangent
    shade_dot3(ctx.map_normal_tangent, r.tri, r.bary, r.mesh.faces, np.ascontiguousarray(l_v), np.ascontiguousarray(h_v),
               RENORM_CODES[s.renorm], s.cube_size, facing_array(ctx.facing), *kernels.material_args(s.material, s.light),
               r.index, out)

