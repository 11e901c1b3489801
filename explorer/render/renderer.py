"""The CPU renderer: rasterize once, shade many times.

Pass 1 (:mod:`explorer.render.raster`) records what each pixel sees; it depends on
the surface, tessellation, camera and size only. Pass 2 runs a technique from
:data:`~explorer.render.techniques.TECHNIQUES` over the covered pixels and applies
the lighting. Both passes read the scene through a cached
:class:`~explorer.render.context.ShadeContext`, so moving the light re-runs only
the lighting, and changing the amplitude only the normals.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..bump import angle_between, bump_vectors
from ..lighting import combine
from ..memo import Memo
from ..scene import Scene
from .context import ShadeContext
from .raster import Raster
from .techniques import TECHNIQUES, Shading

BACKGROUND = (0.11, 0.12, 0.15)


@dataclass(frozen=True)
class Frame:
    """One rendered picture and the per-pixel data behind it.

    Attributes
    ----------
    scene : Scene
    raster : Raster
        The pixels this technique shaded (the displaced raster for ``displacement``).
    rgb : (H, W, 3) float32 in [0, 1]
    context : ShadeContext
    """

    scene: Scene
    raster: Raster
    rgb: np.ndarray
    context: ShadeContext

    @cached_property
    def shading(self) -> Shading:
        """The technique's per-pixel terms and normal, by the numpy reference path (computed on demand)."""
        return TECHNIQUES[self.scene.technique].shade(self.context)

    @property
    def mask(self) -> np.ndarray:
        return self.raster.mask

    def to_uint8(self) -> np.ndarray:
        return np.rint(np.clip(self.rgb, 0, 1) * 255).astype(np.uint8)

    @cached_property
    def error_deg(self) -> np.ndarray | None:
        """Angle (degrees) between the technique's N' and the exact displaced normal, per covered pixel.

        None for emboss (it has no normal) and for meshes (no exact displaced normal
        without the surface's curvature). For ``displacement`` the reference is the
        exact normal at each pixel's (u, v) on the displaced raster.
        """
        n = self.shading.normal
        if n is None or self.context.surface is None:  # emboss has no normal; a mesh has no exact reference
            return None
        ctx = self.context
        if self.raster is ctx.raster:
            return angle_between(n, ctx.exact_normal)
        return _displaced_exact_error(ctx, self.raster, n)

    def buffers(self) -> dict[str, np.ndarray]:
        """Per-pixel arrays for analysis (``--save-buffers``): u, v, N, N', N.L, mask, rgb."""
        r = self.raster
        uv = r.uv
        out = {
            "u": r.scatter(uv[:, 0], np.nan),
            "v": r.scatter(uv[:, 1], np.nan),
            "mask": self.mask,
            "n_dot_l": r.scatter(np.asarray(self.shading.n_dot_l, dtype=np.float64), np.nan),
            "rgb": self.rgb,
        }
        if self.raster is self.context.raster:
            out["N"] = r.scatter(np.asarray(self.context.geometry.sample.n, dtype=np.float64), np.nan)
        if self.shading.normal is not None:
            out["N_prime"] = r.scatter(np.asarray(self.shading.normal, dtype=np.float64), np.nan)
        if self.error_deg is not None:
            out["error_deg"] = r.scatter(self.error_deg, np.nan)
        return out


def _displaced_exact_error(ctx: ShadeContext, raster: Raster, normal) -> np.ndarray:
    uv = raster.uv
    bv = bump_vectors(ctx.surface, ctx.height, ctx.amplitude, uv)
    return angle_between(normal, bv.n_exact)


class Renderer:
    """Renders scenes, caching every intermediate on the scene fields it reads.

    Parameters
    ----------
    memo : Memo, optional
        Shared cache; one renderer per view keeps its own by default.
    """

    def __init__(self, memo: Memo | None = None):
        self.memo = memo or Memo()

    def context(self, scene: Scene) -> ShadeContext:
        return ShadeContext(scene, self.memo)

    def render(self, scene: Scene) -> Frame:
        """Rasterize (cached) and shade ``scene``; returns a :class:`Frame`."""
        ctx = self.context(scene)
        technique = TECHNIQUES[scene.technique]
        raster = ctx.displaced_raster if technique.displaced else ctx.raster
        frame_shading = None
        rgb = _fast_image(ctx)
        if rgb is None:
            frame_shading = technique.shade(ctx)
            colours = combine(frame_shading.diffuse, frame_shading.specular, scene.material, scene.light,
                              frame_shading.extra).astype(np.float32)
            rgb = raster.scatter(colours, np.asarray(BACKGROUND, dtype=np.float32))
        frame = Frame(scene, raster, rgb, ctx)
        if frame_shading is not None:
            frame.__dict__["shading"] = frame_shading  # already computed: seed the cached property
        return frame


def _background(raster: Raster) -> np.ndarray:
    img = np.empty((raster.height * raster.width, 3), dtype=np.float32)
    img[...] = BACKGROUND
    return img


def _fast_image(ctx: ShadeContext) -> np.ndarray | None:
    """The (H, W, 3) image by the fused kernels, or None where the technique has none.

    Same numbers as the numpy path (:mod:`explorer.render.techniques` then
    :func:`explorer.lighting.combine`); see :mod:`explorer.render.kernels`. The
    kernels write the covered pixels straight into a copy of the background.
    """
    s = ctx.scene
    if s.technique not in ("none", "blinn", "offset-map", "rotation", "normal-map"):
        return None
    from . import kernels

    r = ctx.raster
    margs = kernels.material_args(s.material, s.light)
    out = ctx.memo.get("background", (r.width, r.height), lambda: _background(r)).copy()
    if s.technique == "normal-map":
        l_v, h_v = ctx.vertex_light_tangent
        kernels.shade_dot3(ctx.map_normal_tangent, r.tri, r.bary, r.mesh.faces, np.ascontiguousarray(l_v),
                           np.ascontiguousarray(h_v), kernels.RENORM_CODES[s.renorm], s.cube_size, *margs, r.index, out)
    else:
        g = ctx.geometry
        n = g.sample.n
        if s.technique == "none":
            base, bump, a = n, n, 0.0
        elif s.technique == "rotation":
            base, bump, a = ctx.rotated_normal, n, 0.0
        else:
            base = n if s.mistake else g.normal
            bump = ctx.bump_direction if s.technique == "blinn" else ctx.offset_direction
            a = ctx.amplitude
        light = np.asarray(s.light.vector, dtype=np.float64)
        kernels.shade_world(base, bump, a, n, g.sample.point, light, s.light.kind == "point", ctx.view_dirs, *margs,
                            r.index, out)
    return out.reshape(r.height, r.width, 3)


def render(scene: Scene) -> Frame:
    """Render one scene with a fresh cache (convenience for scripts)."""
    return Renderer().render(scene)
