"""Shading inputs of one scene over the covered pixels, declared once and computed lazily.

A :class:`ShadeContext` is what a technique reads: the per-pixel geometry, the
height samples, the light and view vectors, the per-vertex tangent-space light.
Each is a quantity of :data:`QUANTITIES` (see :mod:`explorer.derive`), declared
with the scene parts it reads; its cache key is generated from that declaration,
and a technique that does not ask for a quantity never causes it to be computed.
Quantities that belong to one technique (its baked maps) are declared in that
technique's module under :mod:`explorer.render.techniques`.

Everything here is the numpy definition. A function marked :func:`~explorer.render.twins.accelerated`
may have a compiled twin in :mod:`explorer.render.fast` that runs in its place where it applies (the
same numbers, tested beside it); ``compiled`` arguments and :class:`RenderOptions` say whether it may.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache
from typing import TYPE_CHECKING

import numpy as np

from ..bump import angle_between, blinn_terms, bump_vectors, exact_displaced_normal, sample_surface
from ..derive import Derived, Registry
from ..frame import TangentFrame
from ..heights import ImageHeight, make_height
from ..lighting import BACKGROUND, half_vector
from ..representations import range_compress_8bit
from ..surfaces import make_surface
from ..texture import bilinear_stencil
from ..vecmath import normalize
from .camera import Camera, preset_camera
from .mesh import load_mesh, mesh_geometry, tessellate
from .raster import Raster, rasterize, rasterize_reference
from .twins import accelerated, fast_available

if TYPE_CHECKING:
    from ..bump import BlinnTerms, SurfaceSample
    from ..heights import HeightField
    from ..surfaces import Surface
    from ..texture import Stencil, TextureMap
    from .mesh import DisplacementSamples, TriMesh

QUANTITIES = Registry("render")
ONE_SHOT_PIXELS = 1024 * 1024  # below this, one picture by numpy takes less than starting the compiled kernels
derived = QUANTITIES.derived


@dataclass(frozen=True)
class RenderOptions:
    """How the renderer computes (never what): results agree to rounding either way.

    Attributes
    ----------
    compiled : bool
        Compiled twins (:mod:`explorer.render.fast`) for the rasterizer, the bakes and
        the re-shades, where that package is there; False for the numpy reference path,
        which is faster for one small picture than starting numba.
    """

    compiled: bool = True


def scene_camera(scene) -> Camera:
    """The camera of a scene: its look-at triple, or its preset framed on the surface's size."""
    if scene.look_at is not None:
        eye, target, up = scene.look_at
        ortho = getattr(scene, "ortho_height", None)  # a ScopedScene reading "view" has it too
        return _look_at_camera(tuple(eye), tuple(target), tuple(up), ortho)
    scale = 1.0 if scene.surface == "mesh" else make_surface(scene.surface).scale
    return preset_camera(scene.camera, scene.surface, scale)


@lru_cache(maxsize=32)
def _look_at_camera(eye, target, up, ortho_height) -> Camera:
    """One Camera per look-at (a camera step asks for its scene's camera several times; each check costs)."""
    return Camera(eye=eye, target=target, up=up, orthographic=ortho_height is not None,
                  ortho_height=ortho_height or 2.0)


class ShadeContext(Derived):
    """Lazy, cached access to everything a technique may read for ``scene``.

    ``ctx.raster``, ``ctx.geometry``, ``ctx.normal_map``... are the quantities of
    :data:`QUANTITIES`; ``ctx.scene`` is the whole scene (techniques may read any
    of it: they run on every render and are not cached).
    """

    registry = QUANTITIES

    # Its quantities, each declared with what it reads by ``@derived`` below,
    camera: Camera
    surface: Surface | None
    height: HeightField
    bump_field: HeightField
    amplitude: float
    dtype: type[np.floating]
    loaded_mesh: TriMesh | None
    mesh: TriMesh
    raster: Raster
    background: np.ndarray
    uv: np.ndarray
    geometry: SurfaceSample
    frame: TangentFrame
    heights: np.ndarray
    uv_footprint: np.ndarray
    gradient: tuple[np.ndarray, np.ndarray]
    blinn: BlinnTerms
    exact_normal: np.ndarray
    facing: np.ndarray | None
    light_dirs: np.ndarray
    view_dirs: np.ndarray
    half_dirs: np.ndarray
    vertex_frame: TangentFrame
    vertex_view_dirs: np.ndarray
    vertex_light_tangent: tuple[np.ndarray, np.ndarray]
    map_resolution: tuple[int, int]
    map_stencil: Stencil
    # or in the module of the technique that derives it (explorer.render.techniques).
    displacement_samples: DisplacementSamples
    displaced_mesh: TriMesh
    displaced_raster: Raster
    displaced_facing: np.ndarray | None
    texel_terms: BlinnTerms
    normal_map: TextureMap
    map_normal_tangent: np.ndarray
    offset_map: TextureMap
    offset_blinn: BlinnTerms
    rotation_map: TextureMap
    rotated_normal: np.ndarray

    def __init__(self, scene, memo, options: "RenderOptions | None" = None):
        super().__init__(scene, memo, options or RenderOptions())
        self.scene = scene

    def scoped_state(self, reads):
        return self.scene.scoped(reads)

    def exact_error(self, raster: Raster, normal) -> np.ndarray:
        """Degrees between ``normal`` at ``raster``'s pixels and the exact displaced normal there."""
        if raster is self.raster:
            return angle_between(normal, self.exact_normal)
        return angle_between(normal, bump_vectors(self.surface, self.height, self.amplitude, raster.uv).n_exact)


# ------------------------------------------------------------ scene objects


@derived(reads=("shape.surface", "view"), cached=False)
def camera(q) -> Camera:
    return scene_camera(q.scene)


@derived(reads=("shape.surface",), cached=False)
def surface(q):
    """The parametric surface, or None for a loaded mesh."""
    return None if q.scene.surface == "mesh" else make_surface(q.scene.surface)


@derived(reads=("bump.height", "bump.k"))
def height(q):
    return make_height(q.scene.height, q.scene.k)


@derived(reads=("bump.gradient", "bump.blur"), uses=("height",))
def bump_field(q):
    """The height field whose Bu, Bv the bump techniques use: an image height with the scene's gradient
    operator and blur (:class:`explorer.heights.ImageHeight`), or the height itself (analytic heights, and
    images at the default central difference without blur). The exact reference keeps ``height``."""
    h = q.height
    if isinstance(h, ImageHeight):
        return h.with_gradient(q.scene.gradient, q.scene.blur)
    return h


@derived(reads=("bump.amplitude", "bump.height", "shape.surface"), cached=False)
def amplitude(q) -> float:
    """a: the scene's amplitude or the visible default for its height and surface."""
    return q.scene.effective_amplitude


@derived(reads=("float32",), cached=False)
def dtype(q):
    """The working precision of the shading."""
    return np.float32 if q.scene.float32 else np.float64


@derived(reads=("shape.mesh_path",), uses=("surface",))
def loaded_mesh(q):
    """The mesh file's triangles (surface ``mesh``), or None on a parametric surface."""
    return load_mesh(q.scene.mesh_path) if q.surface is None else None


@derived(reads=("shape.surface", "shape.tessellation"), uses=("surface", "loaded_mesh"))
def mesh(q):
    """The triangles the image rasterizes: the tessellated surface, or the loaded mesh."""
    if q.surface is None:
        return q.loaded_mesh
    return tessellate(q.surface, *q.scene.effective_tessellation)


def rasterizer(options):
    """The compiled rasterizer, or the numpy reference (same result, see tests/test_raster_fast.py)."""
    return rasterize if options.compiled and fast_available() else rasterize_reference


@derived(reads=("view.size",), uses=("mesh", "camera", "surface"))
def raster(q) -> Raster:
    """What each pixel sees of the surface's mesh (:func:`camera_raster`)."""
    return camera_raster(q, q.mesh)


def camera_raster(q, mesh) -> Raster:
    """``mesh`` rasterized at the scene's size by its camera; on a closed body seen from outside
    (:func:`sees_only_fronts` of :func:`body_of`) without its back faces, as the 3D view draws it (about
    half the triangles)."""
    w, h = q.scene.size
    return rasterizer(q.options)(mesh, q.camera, w, h, cull_back=sees_only_fronts(body_of(q, mesh), q.camera))


def body_of(q, mesh):
    """What says whether ``mesh`` (the scene's triangles, displaced or not) bounds a solid: the parametric
    surface by its kind, or a loaded mesh by its own triangles (:attr:`TriMesh.closed
    <explorer.render.mesh.TriMesh.closed>`)."""
    return q.surface if q.surface is not None else mesh


@derived(reads=("view.size",))
def background(q) -> np.ndarray:
    """The (H W, 3) float32 background image the covered pixels are written into."""
    w, h = q.scene.size
    img = np.empty((h * w, 3), dtype=np.float32)
    img[...] = BACKGROUND
    return img


# ------------------------------------------------------------ per-pixel geometry and heights


@derived(uses=("raster", "surface", "dtype"))
@accelerated
def uv(q) -> np.ndarray:
    """(u, v) of each covered pixel, in the working precision on a surface (a mesh's as interpolated)."""
    r = q.raster
    return r.uv if q.surface is None else r.uv.astype(q.dtype)


@derived(reads=("shape.tangent_step",), uses=("raster", "surface", "uv"))
def geometry(q):
    """Surface point, tangents and unit normal at each covered pixel (a SurfaceSample).

    On a surface: :func:`geometry_at` (compiled in float64: :func:`explorer.render.fast.context.geometry_at`).
    """
    r = q.raster
    if q.surface is None:
        return mesh_geometry(r.mesh, r.tri, r.bary)
    return geometry_at(q.surface, q.uv, q.scene.tangent_step, q.options.compiled)


@accelerated
def geometry_at(surface, uv, tangent_step=None, compiled: bool = True):
    """:func:`explorer.bump.sample_surface` at any (P, 2) ``uv`` (covered pixels, texel centres)."""
    return sample_surface(surface, uv, tangent_step)


@derived(uses=("geometry",))
def frame(q) -> TangentFrame:
    """The tangent frame (t, b, n) at each covered pixel, with the sample's own bitangent sign."""
    return frame_of(q.geometry, q.options.compiled)


@accelerated
def frame_of(g, compiled: bool = True) -> TangentFrame:
    """The tangent frame of a sample ``g`` (P points) with its own bitangent sign (see :data:`frame`)."""
    w = np.ones(len(g.n), dtype=g.n.dtype) if g.handedness is None else g.handedness[:, 0]
    return TangentFrame.from_tangents(g.ou, g.ov, g.n, w)


@derived(uses=("height", "uv", "dtype"))
@accelerated
def heights(q) -> np.ndarray:
    """B at each covered pixel."""
    return q.height.height(q.uv).astype(q.dtype)


@derived(uses=("raster", "uv"))
def uv_footprint(q) -> np.ndarray:
    """(P, 2, 2) d(u, v)/d(x, y) per covered pixel: rows d/dx and d/dy, in uv units per pixel.

    Differences with the neighbouring pixels' (u, v), central where both neighbours are
    covered, one-sided where one is, zero where none is (as a GPU's 2 x 2 quads
    differentiate, but without crossing into the background). Differences are wrapped
    into [-1/2, 1/2), so a seam of a periodic (u, v) does not read as a huge footprint.
    """
    r = q.raster
    h, w = r.height, r.width
    uv = np.full((h, w, 2), np.nan)
    uv.reshape(-1, 2)[r.index] = q.uv
    out = np.zeros((len(r.index), 2, 2))
    for axis in (0, 1):  # x (along a row), then y (down a column)
        step = np.diff(uv, axis=1 - axis)  # each pixel's next one less itself: NaN where either is background
        fwd, back = np.full((h, w, 2), np.nan), np.full((h, w, 2), np.nan)
        if axis == 0:
            fwd[:, :-1], back[:, 1:] = step, step
        else:
            fwd[:-1], back[1:] = step, step
        fwd, back = (d.reshape(-1, 2)[r.index] + 0.5 for d in (fwd, back))
        fwd, back = (d - np.floor(d) - 0.5 for d in (fwd, back))  # into [-1/2, 1/2): np.mod(d, 1), 10x sooner
        both = ~np.isnan(fwd[:, 0]) & ~np.isnan(back[:, 0])
        d = np.where(np.isnan(fwd), np.nan_to_num(back), fwd)
        d = np.where(both[:, None], 0.5 * (fwd + back), d)
        out[:, axis] = np.nan_to_num(d)
    return out


@derived(reads=("maps.mip",), uses=("bump_field", "uv", "dtype", "uv_footprint"))
def gradient(q) -> tuple[np.ndarray, np.ndarray]:
    """(Bu, Bv) at each covered pixel, from the bump field (:data:`bump_field`).

    With ``maps.mip`` on an image height: read trilinearly from the mip pyramid of its
    derivative maps at the level log2(rho), rho the footprint in texels,
    max over x and y of |(du W, dv H)| (the GPU's isotropic formula), each level's bilinear
    lookups by :func:`level_sampler`. Otherwise :func:`gradient_at`.
    """
    f = q.bump_field
    if q.scene.mip and getattr(f, "values", None) is not None:
        fp = q.uv_footprint
        tw, th = f.resolution
        rho = np.max(np.hypot(fp[:, :, 0] * tw, fp[:, :, 1] * th), axis=1)
        sample = level_sampler(f.wrap, q.options.compiled) if q.uv.dtype == np.float64 else None
        bu, bv = f.gradient_lod(q.uv, np.log2(np.maximum(rho, 1.0)), sample)
        return bu.astype(q.dtype), bv.astype(q.dtype)
    bu, bv = gradient_at(f, q.uv, q.options.compiled)
    return bu.astype(q.dtype, copy=False), bv.astype(q.dtype, copy=False)


@accelerated
def level_sampler(wrap, compiled: bool = True):
    """``sample(values, uv)``: the bilinear lookup of one mip level (:data:`gradient`), or None for
    :func:`explorer.texture.sample_bilinear` itself (the reference; its compiled twin returns the kernel's)."""
    return None


@accelerated
def gradient_at(field, uv, compiled: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(Bu, Bv) of a bump field at any (P, 2) ``uv`` (see :data:`gradient`; no mip levels here)."""
    return field.gradient(uv)


@derived(uses=("geometry", "gradient"))
def blinn(q):
    """Blinn's amplitude- and light-free terms Ou x Ov, n, G at each covered pixel (slide "Bump Mapping")."""
    bu, bv = q.gradient
    return blinn_at(q.geometry, bu, bv, q.options.compiled)


@accelerated
def blinn_at(g, bu, bv, compiled: bool = True):
    """:func:`explorer.bump.blinn_terms` of a sample (see :data:`blinn`)."""
    return blinn_terms(g, bu, bv)


@derived(uses=("raster", "surface", "height", "amplitude"))
def exact_normal(q) -> np.ndarray:
    """Unit exact displaced-surface normal at each covered pixel (the error reference).

    Always from analytic tangents in float64, whatever ``tangent_step`` and ``float32``
    say (those are approximations under test, so it does not read them).
    """
    r = q.raster
    if q.surface is None:  # a mesh has no analytic dn: zero (flat-facet approximation)
        g = mesh_geometry(r.mesh, r.tri, r.bary)
        dn_du = dn_dv = np.zeros_like(g.n)
    else:
        g = sample_surface(q.surface, r.uv)
        dn_du, dn_dv = q.surface.normal_derivatives(g.uv)
    b = q.height.height(g.uv)
    bu, bv = q.height.gradient(g.uv)
    return normalize(exact_displaced_normal(g.ou, g.ov, g.n, dn_du, dn_dv, b, bu, bv, q.amplitude), fallback=g.n)


# ------------------------------------------------------------ light and view


def facing_reference(raster: Raster, camera: Camera) -> np.ndarray:
    """+1 per pixel whose triangle turns its front to the eye, -1 where its back (int8, numpy).

    The front is the side from which the triangle's corners wind counter-clockwise, as
    OpenGL and so VTK decide (VTK lights a back with its normal flipped).
    """
    p = np.asarray(raster.mesh.positions, dtype=np.float64)[raster.mesh.faces[raster.tri]]  # (P, 3, 3)
    normal = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    towards = -camera.basis()[2] if camera.orthographic else np.asarray(camera.eye, dtype=np.float64) - p[:, 0]
    return np.where(np.einsum("ij,ij->i", normal, np.broadcast_to(towards, normal.shape)) < 0.0, -1, 1).astype(np.int8)


def facing_of(raster: Raster, camera: Camera, body=None, compiled: bool = True) -> np.ndarray | None:
    """:func:`facing_reference`, or None where every pixel sees a front (nothing to flip): found without
    looking for a closed ``body`` seen from outside (:func:`sees_only_fronts`)."""
    if not len(raster.index) or sees_only_fronts(body, camera):
        return None
    return facing_signs(raster, camera, compiled)


@accelerated
def facing_signs(raster: Raster, camera: Camera, compiled: bool = True) -> np.ndarray | None:
    """:func:`facing_reference` over pixels that may see a back, or None where none does."""
    out = facing_reference(raster, camera)
    return out if (out < 0).any() else None


def sees_only_fronts(body, camera: Camera) -> bool:
    """A closed ``body`` (:func:`body_of`: a surface or mesh that bounds a solid, fronts outside) seen from
    outside the sphere that holds it: no pixel can see its back, so :func:`facing_of` need not look, and
    the rasterizer and the 3D view cull the backs (:func:`camera_raster`,
    :meth:`explorer.app.view3d.SceneView.apply_camera`). With the eye inside, both show the inside."""
    if body is None or not body.closed:
        return False
    if camera.orthographic:
        return True
    return math.dist(camera.eye, body.centre) > body.scale  # no overflow for a far eye (1e200)


@derived(uses=("raster", "camera", "surface"))
def facing(q) -> np.ndarray | None:
    """Per pixel +1 or -1: whether it sees the front or the back of its triangle (:func:`facing_of`), None
    where it sees fronts only. A pixel seeing a back is lit by the flipped normal, as VTK lights it, so
    both views agree under the plane and inside the open cylinder (the lecture's N.L and (N.H)^8 are
    for the side facing the eye)."""
    return facing_of(q.raster, q.camera, body_of(q, q.raster.mesh), q.options.compiled)


@derived(reads=("light",), uses=("geometry", "dtype"), cached=False)
def light_dirs(q) -> np.ndarray:
    """Unit L at each covered pixel, world space."""
    return q.scene.light.direction_to(q.geometry.point).astype(q.dtype)


@derived(uses=("camera", "geometry", "dtype"))
@accelerated
def view_dirs(q) -> np.ndarray:
    """Unit V (towards the eye) at each covered pixel, world space."""
    return q.camera.view_vectors(q.geometry.point).astype(q.dtype)


@derived(uses=("light_dirs", "view_dirs"), cached=False)
def half_dirs(q) -> np.ndarray:
    return half_vector(q.light_dirs, q.view_dirs)


# ------------------------------------------------------------ per vertex: the light in tangent space


@derived(uses=("mesh",))
def vertex_frame(q) -> TangentFrame:
    m = q.mesh
    return TangentFrame.from_tangents(m.ou, m.ov, m.normals)


@derived(uses=("mesh", "camera"))
def vertex_view_dirs(q) -> np.ndarray:
    return q.camera.view_vectors(q.mesh.positions)


@derived(reads=("light", "dot3.vertex_8bit"), uses=("mesh", "vertex_view_dirs", "vertex_frame"), cached=False)
def vertex_light_tangent(q) -> tuple[np.ndarray, np.ndarray]:
    """Per-vertex L and H moved into each vertex's tangent space with M (slide "Light Vector in Tangent Space").

    With ``vertex_8bit`` they are passed as 8-bit vertex colours, 0.5 v + 0.5
    (slide "Dot3 Bump Mapping": "pass the light vector as the vertex color").
    """
    l_world = q.scene.light.direction_to(q.mesh.positions)
    h_world = half_vector(l_world, q.vertex_view_dirs)
    f = q.vertex_frame
    l_ts, h_ts = f.tangent_from_world(l_world), f.tangent_from_world(h_world)
    if q.scene.vertex_8bit:
        return range_compress_8bit(l_ts), range_compress_8bit(h_ts)
    return l_ts, h_ts


# ------------------------------------------------------------ where baked maps are read


@derived(reads=("maps.map_size",), uses=("height",), cached=False)
def map_resolution(q) -> tuple[int, int]:
    """Texels of baked maps: the image's own, or ``map_size`` squared for procedural heights."""
    res = getattr(q.height, "resolution", None)
    return tuple(res) if res is not None else (q.scene.map_size, q.scene.map_size)


@derived(uses=("uv", "map_resolution"))
def map_stencil(q):
    """Where bilinear lookups in the baked maps read, per covered pixel (amplitude-free; numpy paths).

    The compiled lookups compute it per pixel where they read (:func:`explorer.render.fast.kernels.texel_stencil`).
    """
    w, h = q.map_resolution
    return bilinear_stencil(q.uv, w, h, (True, True))
