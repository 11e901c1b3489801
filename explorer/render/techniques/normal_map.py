"""Dot3 bump mapping: a tangent-space normal map lit by per-vertex light vectors.

Slides "Bump Mapping in Graphics Hardware", "Dot3 Bump Mapping" and "Light Vector
in Tangent Space". The bump map stores the normals themselves, in each fragment's
tangent space (t, b, n) (baked here from Blinn's terms at the texel centres,
:func:`explorer.bump.BlinnTerms.in_frame`, so decoding in the same frame gives back
Blinn's N' exactly at texel centres). The light and half vectors are moved into
each *vertex's* tangent space with M (rows t, b, n,
:data:`explorer.render.context.vertex_light_tangent`), passed to the rasterizer as
vertex colours, and interpolated across the triangle:
L' = lerp(L at v1, L at v2, L at v3). "Remember L' has to be normalized for
lighting calculation - how?" Three answers (``dot3.renorm``):

* ``none``: use L' as interpolated; it is shorter than 1 inside the triangle, so
  the middle of large triangles comes out too dark;
* ``normalize``: per-fragment L'/|L'|, exact (what fragment shaders do today);
* ``cube``: a normalization cube map, the fixed-function answer: a cube texture
  whose texel in direction d stores d/|d|, looked up with L' (nearest texel here);
  its error is about half a texel's angle and falls as the cube grows.

N'.L and (N'.H)^s are then evaluated in tangent space. Approximations: the frame
varies across each triangle only through the interpolated L; the fetched normal
is bilinear and renormalized; 8-bit maps (``maps.normal_bits``) quantize it, and
decoding with the wrong green convention (``maps.green``) flips its b component.
"""

from __future__ import annotations

import math

import numpy as np
from ..jit import njit, prange

from ...lighting import diffuse_specular
from ...representations import (SNAP8, decode_float, decode_rgb8, encode_rgb8, green_sign, tangent_terms,
                                 tangent_terms_at)
from ...texture import TextureMap, texel_centres
from ...vecmath import dot, normalize
from .. import kernels
from ..camera import Camera
from ..context import blinn_at, derived, frame_of, geometry_at, gradient_at, rasterizer
from ..mesh import TriMesh, mesh_geometry
from .base import BLINN_MISTAKE, Shading, Technique, facing_array, facing_normal

# Looks at the unit uv square from +z: pixel rows run from v = 1 down, as texel rows do.
UV_CAMERA = Camera(eye=(0.5, 0.5, 2.0), target=(0.5, 0.5, 0.0), up=(0.0, 1.0, 0.0), orthographic=True, ortho_height=1.0)
RENORM_CODES = {"none": 0, "normalize": 1, "cube": 2}
_INV_SNAP8 = 1.0 / SNAP8  # as explorer.representations.codes8 multiplies


# ------------------------------------------------------------ the map


@derived(uses=("surface", "loaded_mesh", "bump_field", "map_resolution"))
def texel_terms(q):
    """Blinn's terms at the W x H texel centres, in each texel's tangent frame (amplitude-free).

    Bu, Bv come from the bump field (:data:`explorer.render.context.bump_field`): an image
    height's gradient operator and blur apply to the baked maps too.

    Analytic on a surface: compiled, by the pixels' own passes over the texel centres
    (:func:`~explorer.render.context.geometry_at`, ``gradient_at``, ``blinn_at``,
    ``frame_of``), within a few ulp of :func:`explorer.representations.tangent_terms`, the
    numpy path. On a mesh, by rasterizing the mesh in uv space (texels no triangle covers
    stay flat, +z).
    """
    w, h = q.map_resolution
    if q.surface is not None:
        if not q.options.compiled:
            return tangent_terms(q.surface, q.bump_field, texel_centres(w, h))
        uv = texel_centres(w, h).reshape(-1, 2)  # the pixels' own compiled passes, over the texel centres
        g = geometry_at(q.surface, uv, None, True)
        terms = blinn_at(g, *gradient_at(q.bump_field, uv, True), True).in_frame(frame_of(g, True))
        return type(terms)(terms.base.reshape(h, w, 3), terms.n, terms.g.reshape(h, w, 3))
    m = q.loaded_mesh
    uv_mesh = TriMesh(np.column_stack((m.uv, np.zeros(len(m.uv)))), m.uv, m.faces, m.ou, m.ov, m.normals, "uv")
    r = rasterizer(q.options)(uv_mesh, UV_CAMERA, w, h)
    terms = tangent_terms_at(mesh_geometry(m, r.tri, r.bary), q.bump_field)
    base = np.zeros((h * w, 3))
    base[:, 2] = 1.0
    g = np.zeros_like(base)
    base[r.index], g[r.index] = terms.base, terms.g
    return type(terms)(base.reshape(h, w, 3), terms.n, g.reshape(h, w, 3))


def bake_reference(terms, amplitude: float, mistake: bool, bits: int, green: str) -> np.ndarray:
    """The normal map's texels as the shader sees them, by numpy: Blinn's unit N' in each texel's
    frame, encoded OpenGL (8-bit if ``bits`` is 8) and decoded by ``green``. (H, W, 3)."""
    texels = terms.unit_normal(amplitude, mistake)
    if bits == 8:
        return decode_rgb8(encode_rgb8(texels, "opengl"), green)
    if green != "opengl":
        return decode_float(texels, green)
    return texels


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
        x, y, z = kernels.unit_exact(x, y, z, 0.0, 0.0, 1.0)
        if bits8:  # c = round(255 (x/2 + 1/2)) of x snapped to SNAP8 (codes8), read back as 2c/255 - 1, renormalized
            x, y, z = np.rint(x * _INV_SNAP8) * SNAP8, np.rint(y * _INV_SNAP8) * SNAP8, np.rint(z * _INV_SNAP8) * SNAP8
            x = min(max(np.rint((x * 0.5 + 0.5) * 255.0), 0.0), 255.0) * (2.0 / 255.0) - 1.0
            y = (min(max(np.rint((y * 0.5 + 0.5) * 255.0), 0.0), 255.0) * (2.0 / 255.0) - 1.0) * green_sign
            z = min(max(np.rint((z * 0.5 + 0.5) * 255.0), 0.0), 255.0) * (2.0 / 255.0) - 1.0
            x, y, z = kernels.unit_exact(x, y, z, 0.0, 0.0, 1.0)
        else:
            y *= green_sign
        out[k, 0], out[k, 1], out[k, 2] = x, y, z


@derived(reads=("maps.normal_bits", "maps.green", "bump.mistake"), uses=("texel_terms", "amplitude"))
def normal_map(q) -> TextureMap:
    """The baked tangent-space normal map as the shader sees it (8-bit quantized if asked, decoded by ``green``).

    Baked by the compiled twin of :func:`bake_reference` (tests hold them equal): an
    amplitude change re-bakes the map, so this is the amplitude slider's cost.
    """
    s, t = q.scene, q.texel_terms
    if not q.options.compiled:
        return TextureMap(bake_reference(t, q.amplitude, s.mistake, s.normal_bits, s.green))
    h, w = t.base.shape[:2]
    out = np.empty((h * w, 3))
    _bake(t.base.reshape(-1, 3), t.g.reshape(-1, 3), float(q.amplitude), bool(s.mistake), s.normal_bits == 8,
          green_sign(s.green), out)
    return TextureMap(out.reshape(h, w, 3), copy=False)  # a new array, handed over


@derived(uses=("normal_map", "map_stencil", "uv", "dtype"))
def map_normal_tangent(q) -> np.ndarray:
    """Tangent-space N' fetched bilinearly from the normal map at each pixel, renormalized.

    Compiled (:func:`explorer.render.kernels.lookup_unit`); the same numbers as
    ``normalize(normal_map.sample(None, map_stencil))``.
    """
    uv = q.uv
    if not (q.options.compiled and uv.dtype == np.float64):
        return normalize(q.normal_map.sample(None, q.map_stencil)).astype(q.dtype)
    texels = q.normal_map.texels
    out = np.empty((len(uv), 3))
    kernels.lookup_unit(texels.reshape(-1, 3), uv, texels.shape[1], texels.shape[0], out)
    return out.astype(q.dtype, copy=False)


# ------------------------------------------------------------ the interpolated light, renormalized


def cube_map_normalize(v, size: int) -> np.ndarray:
    """Look ``v`` (..., 3) up in a ``size``^3 normalization cube map (nearest texel).

    The face is chosen by the major axis; the two other coordinates, divided by the
    major one, pick a texel on that face; the texel stores the unit direction of its
    centre. A zero vector returns +z.
    """
    v = np.asarray(v, dtype=np.float64)
    a = np.abs(v)
    major = np.argmax(a, axis=-1)
    m = np.take_along_axis(a, major[..., None], axis=-1)
    safe = np.where(m > 0, m, 1.0)
    s = v / safe  # major component becomes +-1, the others in [-1, 1]
    # Snap the two minor coordinates to texel centres of a size x size face.
    snapped = (np.floor((s + 1.0) * 0.5 * size).clip(0, size - 1) + 0.5) / size * 2.0 - 1.0
    onehot = np.arange(3) == major[..., None]
    d = np.where(onehot, np.sign(s), snapped)
    return np.where(m > 0, normalize(d), np.array([0.0, 0.0, 1.0]))


def renormalize(v, mode: str, cube_size: int = 16) -> np.ndarray:
    """Renormalize interpolated vectors by ``mode`` (none, normalize, cube)."""
    if mode == "none":
        return np.asarray(v)
    if mode == "normalize":
        return normalize(v)
    if mode == "cube":
        return cube_map_normalize(v, cube_size)
    raise ValueError(f"unknown renormalization {mode!r}; choose none, normalize or cube")


def shade(ctx) -> Shading:
    """N'.L' and (N'.H')^s in tangent space, L' and H' lerped from the vertices and renormalized."""
    s = ctx.scene
    n_ts = ctx.map_normal_tangent
    l_v, h_v = ctx.vertex_light_tangent
    r = ctx.raster
    l_px = renormalize(r.mesh.interpolate(l_v, r.tri, r.bary), s.renorm, s.cube_size)
    h_px = renormalize(r.mesh.interpolate(h_v, r.tri, r.bary), s.renorm, s.cube_size)
    lit = facing_normal(ctx.facing, n_ts)  # flipped where a pixel sees its triangle's back
    d, sp = diffuse_specular(lit, l_px, h_px, s.material.shininess)
    return Shading(d, sp, ctx.frame.world_from_tangent(n_ts), dot(lit, l_px))


# ------------------------------------------------------------ the compiled twin of shade()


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
    ``facing``: see :func:`explorer.render.kernels.shade_world`. Pixel k is written to out[index[k]].
    """
    for k in prange(n_ts.shape[0]):
        i0, i1, i2 = faces[tri[k], 0], faces[tri[k], 1], faces[tri[k], 2]
        b0, b1, b2 = bary[k, 0], bary[k, 1], bary[k, 2]
        lx = b0 * l_v[i0, 0] + b1 * l_v[i1, 0] + b2 * l_v[i2, 0]
        ly = b0 * l_v[i0, 1] + b1 * l_v[i1, 1] + b2 * l_v[i2, 1]
        lz = b0 * l_v[i0, 2] + b1 * l_v[i1, 2] + b2 * l_v[i2, 2]
        hx = b0 * h_v[i0, 0] + b1 * h_v[i1, 0] + b2 * h_v[i2, 0]
        hy = b0 * h_v[i0, 1] + b1 * h_v[i1, 1] + b2 * h_v[i2, 1]
        hz = b0 * h_v[i0, 2] + b1 * h_v[i1, 2] + b2 * h_v[i2, 2]
        if mode == 1:
            lx, ly, lz = kernels.unit(lx, ly, lz, 0.0, 0.0, 1.0)
            hx, hy, hz = kernels.unit(hx, hy, hz, 0.0, 0.0, 1.0)
        elif mode == 2:
            lx, ly, lz = _cube(lx, ly, lz, cube_size)
            hx, hy, hz = _cube(hx, hy, hz, cube_size)
        s = kernels.side(facing, k)
        kernels.lit(s * n_ts[k, 0], s * n_ts[k, 1], s * n_ts[k, 2], lx, ly, lz, hx, hy, hz, 0.0, ka, kd, ks, shin,
                    albedo, lc, out, index[k])


def fast(ctx, out) -> None:
    s = ctx.scene
    r = ctx.raster
    l_v, h_v = ctx.vertex_light_tangent
    shade_dot3(ctx.map_normal_tangent, r.tri, r.bary, r.mesh.faces, np.ascontiguousarray(l_v), np.ascontiguousarray(h_v),
               RENORM_CODES[s.renorm], s.cube_size, facing_array(ctx.facing), *kernels.material_args(s.material, s.light),
               r.index, out)


def inputs(ctx) -> list:
    return [ctx.map_normal_tangent, ctx.raster.tri, ctx.raster.bary]


TECHNIQUE = Technique("normal-map", "Dot3 Bump Mapping", "tangent-space normal map, per-vertex light in tangent space",
                      shade, fast, inputs=inputs, formula="N′·L in tangent space", mistake_formula=BLINN_MISTAKE,
                      colour="#d62728", order=3)
