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

import numpy as np

from ...lighting import diffuse_specular
from ...representations import decode_float, decode_rgb8, encode_rgb8, tangent_terms, tangent_terms_at
from ...texture import TextureMap, texel_centres
from ...vecmath import dot, normalize
from ..camera import Camera
from ..context import derived, rasterizer
from ..mesh import TriMesh, mesh_geometry
from ..twins import accelerated
from .base import BLINN_MISTAKE, Shading, Technique, facing_normal

# Looks at the unit uv square from +z: pixel rows run from v = 1 down, as texel rows do.
UV_CAMERA = Camera(eye=(0.5, 0.5, 2.0), target=(0.5, 0.5, 0.0), up=(0.0, 1.0, 0.0), orthographic=True, ortho_height=1.0)


# ------------------------------------------------------------ the map


@derived(uses=("surface", "loaded_mesh", "bump_field", "map_resolution"))
@accelerated
def texel_terms(q):
    """Blinn's terms at the W x H texel centres, in each texel's tangent frame (amplitude-free).

    Bu, Bv come from the bump field (:data:`explorer.render.context.bump_field`): an image
    height's gradient operator and blur apply to the baked maps too.

    Analytic on a surface (:func:`explorer.representations.tangent_terms`). On a mesh, by
    rasterizing the mesh in uv space (texels no triangle covers stay flat, +z).
    """
    w, h = q.map_resolution
    if q.surface is not None:
        return tangent_terms(q.surface, q.bump_field, texel_centres(w, h))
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


@derived(reads=("maps.normal_bits", "maps.green", "bump.mistake"), uses=("texel_terms", "amplitude"))
@accelerated
def normal_map(q) -> TextureMap:
    """The baked tangent-space normal map as the shader sees it (8-bit quantized if asked, decoded by ``green``).

    An amplitude change re-bakes the map, so this is the amplitude slider's cost.
    """
    s = q.scene
    return TextureMap(bake_reference(q.texel_terms, q.amplitude, s.mistake, s.normal_bits, s.green))


@derived(uses=("normal_map", "map_stencil", "uv", "dtype"))
@accelerated
def map_normal_tangent(q) -> np.ndarray:
    """Tangent-space N' fetched bilinearly from the normal map at each pixel, renormalized."""
    return normalize(q.normal_map.sample(None, q.map_stencil)).astype(q.dtype)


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


def inputs(ctx) -> list:
    return [ctx.map_normal_tangent, ctx.raster.tri, ctx.raster.bary]


TECHNIQUE = Technique("normal-map", "Dot3 Bump Mapping", "tangent-space normal map, per-vertex light in tangent space",
                      shade, inputs=inputs, formula="N′·L in tangent space", mistake_formula=BLINN_MISTAKE,
                      colour="#d62728", order=3)
