"""Shading inputs of one scene over the covered pixels, computed lazily and cached.

A :class:`ShadeContext` is what a technique reads: the per-pixel geometry, the
height samples, the light and view vectors, baked maps. Each quantity is fetched
from the renderer's :class:`~explorer.memo.Memo` under a key naming exactly the
scene fields it depends on; a technique that does not ask for a quantity never
causes it to be computed.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..bump import SurfaceSample, exact_displaced_normal, sample_surface
from ..frame import TangentFrame
from ..heights import HeightField, Stencil, bilinear_stencil, make_height, texel_centres
from ..lighting import half_vector
from ..memo import Memo
from ..representations import (TextureMap, decode_rgb8, encode_rgb8, normal_map, normalize_quat, offset_map, quat_rotate,
                               TangentTerms, rotation_map, tangent_terms, tangent_terms_at)
from ..scene import Scene
from ..surfaces import make_surface
from ..vecmath import cross, normalize
from .camera import Camera, preset_camera
from .dot3 import range_compress_8bit
from .mesh import TriMesh, displace_mesh, load_mesh, mesh_geometry, tessellate, tessellate_displaced
from .raster import Raster, rasterize

# Looks at the unit uv square from +z: pixel rows run from v = 1 down, as texel rows do.
UV_CAMERA = Camera(eye=(0.5, 0.5, 2.0), target=(0.5, 0.5, 0.0), up=(0.0, 1.0, 0.0), orthographic=True, ortho_height=1.0)


def scene_camera(scene: Scene) -> Camera:
    """The camera of a scene: its look-at triple, or its preset."""
    if scene.look_at is not None:
        eye, target, up = scene.look_at
        return Camera(eye=tuple(eye), target=tuple(target), up=tuple(up))
    scale = 1.0 if scene.surface in ("plane", "mesh") else make_surface(scene.surface).scale
    return preset_camera(scene.camera, "plane" if scene.surface == "plane" else "solid", scale)


@dataclass(frozen=True)
class GeometryTerms:
    """Amplitude-free pieces of Blinn's normal at the covered pixels (all (P, 3)).

    N' = normal + a (Bu cu - Bv cv) with normal = Ou x Ov, cu = n x Ov, cv = n x Ou.
    """

    sample: SurfaceSample
    normal: np.ndarray
    cu: np.ndarray
    cv: np.ndarray


class ShadeContext:
    """Lazy, cached access to everything a technique may read for ``scene``."""

    def __init__(self, scene: Scene, memo: Memo):
        self.scene = scene
        self.memo = memo
        self.dtype = np.float32 if scene.float32 else np.float64

    # ------------------------------------------------------------ keys
    @property
    def surface_key(self):
        """What baked maps depend on: the surface (or mesh file), not its tessellation."""
        return (self.scene.surface, self.scene.mesh_path)

    @property
    def shape_key(self):
        s = self.scene
        return (s.surface, s.mesh_path, s.effective_tessellation)

    @property
    def height_key(self):
        return (self.scene.height, self.scene.k)

    @property
    def view_key(self):
        s = self.scene
        return (*self.shape_key, s.camera, s.look_at, s.size)

    # ------------------------------------------------------------ scene objects
    @cached_property
    def camera(self) -> Camera:
        return scene_camera(self.scene)

    @cached_property
    def surface(self):
        return None if self.scene.surface == "mesh" else make_surface(self.scene.surface)

    @cached_property
    def height(self) -> HeightField:
        return self.memo.get("height", self.height_key, lambda: make_height(self.scene.height, self.scene.k))

    @cached_property
    def mesh(self) -> TriMesh:
        s = self.scene
        if s.surface == "mesh":
            return self.memo.get("mesh", self.shape_key, lambda: load_mesh(s.mesh_path))
        return self.memo.get("mesh", self.shape_key, lambda: tessellate(self.surface, *s.effective_tessellation))

    @cached_property
    def raster(self) -> Raster:
        w, h = self.scene.size
        return self.memo.get("raster", self.view_key, lambda: rasterize(self.mesh, self.camera, w, h))

    @property
    def amplitude(self) -> float:
        return self.scene.effective_amplitude

    # ------------------------------------------------------------ per-pixel geometry
    @cached_property
    def geometry(self) -> GeometryTerms:
        """Surface point, tangents and unit normal at each covered pixel's (u, v)."""

        def compute():
            r = self.raster
            if self.surface is None:
                g = mesh_geometry(self.mesh, r.tri, r.bary)
            else:
                g = sample_surface(self.surface, r.uv.astype(self.dtype), self.scene.tangent_step)
            return GeometryTerms(g, cross(g.ou, g.ov), cross(g.n, g.ov), cross(g.n, g.ou))

        return self.memo.get("geometry", (*self.view_key, self.scene.tangent_step, self.scene.float32), compute)

    @cached_property
    def frame(self) -> TangentFrame:
        g = self.geometry.sample
        return self.memo.get("frame", (*self.view_key, self.scene.tangent_step, self.scene.float32),
                             lambda: TangentFrame.from_tangents(g.ou, g.ov, g.n))

    @cached_property
    def heights(self) -> np.ndarray:
        """B at each covered pixel."""
        key = (*self.view_key, *self.height_key, self.scene.float32)
        return self.memo.get("heights", key, lambda: self.height.height(self.geometry.sample.uv).astype(self.dtype))

    @cached_property
    def gradient(self) -> tuple[np.ndarray, np.ndarray]:
        """(Bu, Bv) at each covered pixel, from the height field itself."""
        key = (*self.view_key, *self.height_key, self.scene.float32)

        def compute():
            bu, bv = self.height.gradient(self.geometry.sample.uv)
            return bu.astype(self.dtype), bv.astype(self.dtype)

        return self.memo.get("gradient", key, compute)

    @cached_property
    def bump_direction(self) -> np.ndarray:
        """G = Bu (n x Ov) - Bv (n x Ou), so that D = a G: amplitude- and light-free, cached."""
        key = (*self.view_key, *self.height_key, self.scene.tangent_step, self.scene.float32)

        def compute():
            bu, bv = self.gradient
            t = self.geometry
            return bu[:, None] * t.cu - bv[:, None] * t.cv

        return self.memo.get("bump_direction", key, compute)

    @cached_property
    def exact_normal(self) -> np.ndarray:
        """Unit exact displaced-surface normal at each covered pixel (the error reference).

        Always from analytic tangents in float64, whatever ``tangent_step`` and ``float32``
        say (those are approximations under test, so the key does not name them).
        """
        key = (*self.view_key, *self.height_key, self.amplitude)

        def compute():
            if self.surface is None:  # a mesh has no analytic dn: zero (flat-facet approximation)
                g = mesh_geometry(self.mesh, self.raster.tri, self.raster.bary)
                dn_du = dn_dv = np.zeros_like(g.n)
            else:
                g = sample_surface(self.surface, self.raster.uv)
                dn_du, dn_dv = self.surface.normal_derivatives(g.uv)
            b = self.height.height(g.uv)
            bu, bv = self.height.gradient(g.uv)
            return normalize(exact_displaced_normal(g.ou, g.ov, g.n, dn_du, dn_dv, b, bu, bv, self.amplitude),
                             fallback=g.n)

        return self.memo.get("exact_normal", key, compute)

    # ------------------------------------------------------------ light and view
    @cached_property
    def light_dirs(self) -> np.ndarray:
        """Unit L at each covered pixel, world space."""
        return self.scene.light.direction_to(self.geometry.sample.point).astype(self.dtype)

    @cached_property
    def view_dirs(self) -> np.ndarray:
        key = (*self.view_key, self.scene.float32)
        return self.memo.get("view_dirs", key, lambda: self.camera.view_vectors(self.geometry.sample.point).astype(self.dtype))

    @cached_property
    def half_dirs(self) -> np.ndarray:
        return half_vector(self.light_dirs, self.view_dirs)

    # ------------------------------------------------------------ per-vertex (Dot3, emboss)
    @cached_property
    def vertex_frame(self) -> TangentFrame:
        m = self.mesh
        return self.memo.get("vertex_frame", self.shape_key, lambda: TangentFrame.from_tangents(m.ou, m.ov, m.normals))

    @cached_property
    def vertex_light_tangent(self) -> tuple[np.ndarray, np.ndarray]:
        """Per-vertex L and H moved into each vertex's tangent space with M (slide "Dot3")."""
        m = self.mesh
        l_world = self.scene.light.direction_to(m.positions)
        v_world = self.memo.get("vertex_view_dirs", (*self.shape_key, self.scene.camera, self.scene.look_at),
                                lambda: self.camera.view_vectors(m.positions))
        h_world = half_vector(l_world, v_world)
        f = self.vertex_frame
        l_ts, h_ts = f.tangent_from_world(l_world), f.tangent_from_world(h_world)
        if self.scene.vertex_8bit:  # passed as an 8-bit vertex colour, 0.5 L + 0.5
            return range_compress_8bit(l_ts), range_compress_8bit(h_ts)
        return l_ts, h_ts

    # ------------------------------------------------------------ baked maps
    @property
    def map_resolution(self) -> tuple[int, int]:
        """Texels of baked maps: the image's own, or ``map_size`` squared for procedural heights."""
        res = getattr(self.height, "resolution", None)
        return tuple(res) if res is not None else (self.scene.map_size, self.scene.map_size)

    @property
    def map_key(self):
        return (*self.height_key, self.map_resolution if not hasattr(self.height, "resolution") else None)

    @cached_property
    def offset_map(self) -> TextureMap:
        w, h = self.map_resolution
        return self.memo.get("offset_map", self.map_key, lambda: offset_map(self.height, w, h))

    @cached_property
    def normal_map(self) -> TextureMap:
        """The baked tangent-space normal map as the shader sees it (8-bit quantized if asked, decoded by ``green``)."""
        s = self.scene
        w, h = self.map_resolution
        key = (*self.surface_key, *self.map_key, self.amplitude, s.normal_bits, s.green)

        def compute():
            terms = self.memo.get("tangent_terms", (*self.surface_key, *self.map_key), lambda: self._texel_terms(w, h))
            texels = normal_map(self.surface, self.height, self.amplitude, w, h, terms=terms).texels
            if s.normal_bits == 8 or s.green != "opengl":
                rgb = encode_rgb8(texels, "opengl")
                texels = decode_rgb8(rgb, s.green) if s.normal_bits == 8 else _flip_green(texels, s.green)
            return TextureMap(texels)

        return self.memo.get("normal_map", key, compute)

    def _texel_terms(self, w: int, h: int):
        """Tangent terms at the W x H texel centres: analytic on a surface; on a mesh, by
        rasterizing the mesh in uv space (texels no triangle covers stay flat, +z)."""
        if self.surface is not None:
            return tangent_terms(self.surface, self.height, texel_centres(w, h))
        m = self.mesh
        flat = np.zeros((h * w, 3))
        flat[:, 2] = 1.0
        uv_mesh = TriMesh(np.column_stack((m.uv, np.zeros(len(m.uv)))), m.uv, m.faces, m.ou, m.ov, m.normals, "uv")
        r = rasterize(uv_mesh, UV_CAMERA, w, h)
        terms = tangent_terms_at(mesh_geometry(m, r.tri, r.bary), self.height)
        normal, bump = flat.copy(), np.zeros_like(flat)
        normal[r.index], bump[r.index] = terms.normal, terms.bump
        return TangentTerms(normal.reshape(h, w, 3), bump.reshape(h, w, 3))

    @cached_property
    def map_stencil(self) -> Stencil:
        """Where bilinear lookups in the baked maps read, per covered pixel (amplitude-free, cached)."""
        w, h = self.map_resolution
        return self.memo.get("map_stencil", (*self.view_key, w, h),
                             lambda: bilinear_stencil(self.geometry.sample.uv, w, h, (True, True)))

    @property
    def map_normal_key(self):
        s = self.scene
        return (*self.view_key, *self.map_key, self.amplitude, s.normal_bits, s.green)

    @cached_property
    def map_normal_tangent(self) -> np.ndarray:
        """Tangent-space N' fetched bilinearly from the normal map at each pixel, renormalized."""
        return self.memo.get("map_normal", self.map_normal_key,
                             lambda: normalize(self.normal_map.sample(None, self.map_stencil)).astype(self.dtype))

    @cached_property
    def rotated_normal(self) -> np.ndarray:
        """World N' = frame(q z q*) with q the nlerp-blended quaternion map at each pixel."""

        def compute():
            q = normalize_quat(self.rotation_map.sample(None, self.map_stencil))
            z = np.zeros((len(q), 3))
            z[:, 2] = 1.0
            return self.frame.world_from_tangent(quat_rotate(q, z)).astype(self.dtype)

        return self.memo.get("rotated_normal", self.map_normal_key, compute)

    @cached_property
    def offset_direction(self) -> np.ndarray:
        """G from the offset-vector map: Bu, Bv sampled bilinearly from stored texels."""
        g = self.geometry
        key = (*self.view_key, *self.map_key, self.scene.tangent_step, self.scene.float32)

        def compute():
            buv = self.offset_map.sample(None, self.map_stencil).astype(self.dtype)
            return buv[:, 0:1] * g.cu - buv[:, 1:2] * g.cv

        return self.memo.get("offset_direction", key, compute)

    @cached_property
    def rotation_map(self) -> TextureMap:
        s = self.scene
        key = (*self.surface_key, *self.map_key, self.amplitude, s.normal_bits, s.green)
        return self.memo.get("rotation_map", key, lambda: rotation_map(self.normal_map.texels))

    # ------------------------------------------------------------ displacement reference
    @cached_property
    def displaced_mesh(self) -> TriMesh:
        """The truly displaced surface: a fine grid with exact normals, or a loaded mesh at its own vertices."""
        s = self.scene
        if self.surface is None:
            return self.memo.get("displaced_mesh", (*self.shape_key, *self.height_key, self.amplitude),
                                 lambda: displace_mesh(self.mesh, self.height, self.amplitude))
        tess = s.effective_displace_tessellation
        return self.memo.get("displaced_mesh", (s.surface, tess, *self.height_key, self.amplitude),
                             lambda: tessellate_displaced(self.surface, self.height, self.amplitude, *tess))

    @cached_property
    def displaced_raster(self) -> Raster:
        s = self.scene
        tess = None if self.surface is None else s.effective_displace_tessellation
        key = (s.surface, s.mesh_path, tess, *self.height_key, self.amplitude, s.camera, s.look_at, s.size)
        w, h = s.size

        def compute():
            return rasterize(self.displaced_mesh, self.camera, w, h)

        return self.memo.get("displaced_raster", key, compute)


def _flip_green(texels, green):
    out = np.array(texels)
    if green == "directx":
        out[..., 1] *= -1
    return out
