"""The CPU renderer: rasterize once, shade many times.

Pass 1 (:mod:`explorer.render.raster`) records what each pixel sees; it depends on
the surface, tessellation, camera and size only. Pass 2 runs the scene's technique
from :data:`~explorer.render.techniques.TECHNIQUES` over the covered pixels (this
module names none of them). Both passes read the scene through a cached
:class:`~explorer.render.context.ShadeContext`, so moving the light re-runs only
the lighting, and changing the amplitude only the normals.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..lighting import BACKGROUND, combine
from ..memo import Memo
from ..scene import Scene
from .context import RenderOptions, ShadeContext
from .raster import Raster
from .techniques import TECHNIQUES, Shading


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
        if n is None or self.context.surface is None:  # no normal (emboss); a mesh has no exact reference
            return None
        return self.context.exact_error(self.raster, n)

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
            out["N"] = r.scatter(np.asarray(self.context.geometry.n, dtype=np.float64), np.nan)
        if self.shading.normal is not None:
            out["N_prime"] = r.scatter(np.asarray(self.shading.normal, dtype=np.float64), np.nan)
        if self.error_deg is not None:
            out["error_deg"] = r.scatter(self.error_deg, np.nan)
        return out


class Renderer:
    """Renders scenes, caching every intermediate on the scene fields it reads.

    Parameters
    ----------
    memo : Memo, optional
        Shared cache; one renderer per view keeps its own by default.
    compiled : bool
        Render with the compiled kernels (default), or by the numpy reference path
        (:class:`~explorer.render.context.RenderOptions`).
    """

    def __init__(self, memo: Memo | None = None, compiled: bool = True):
        self.memo = memo or Memo()
        self.options = RenderOptions(compiled=compiled)

    def context(self, scene: Scene) -> ShadeContext:
        return ShadeContext(scene, self.memo, self.options)

    def render(self, scene: Scene) -> Frame:
        """Rasterize (cached) and shade ``scene``; returns a :class:`Frame`.

        The technique's compiled path writes the image when it has one; otherwise its
        numpy ``shade`` runs and :func:`explorer.lighting.combine` colours the pixels.
        """
        ctx = self.context(scene)
        technique = TECHNIQUES[scene.technique]
        raster = technique.pixels(ctx)
        shading = None
        if technique.fast is not None and self.options.compiled:
            out = ctx.background.copy()
            technique.fast(ctx, out)
            rgb = out.reshape(raster.height, raster.width, 3)
        else:
            shading = technique.shade(ctx)
            colours = combine(shading.diffuse, shading.specular, scene.material, scene.light,
                              shading.extra).astype(np.float32)
            rgb = raster.scatter(colours, np.asarray(BACKGROUND, dtype=np.float32))
        frame = Frame(scene, raster, rgb, ctx)
        if shading is not None:
            frame.__dict__["shading"] = shading  # already computed: seed the cached property
        return frame


def render(scene: Scene) -> Frame:
    """Render one scene with a fresh cache (convenience for scripts)."""
    return Renderer().render(scene)
