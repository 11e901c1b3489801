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

from ..bump import angle_between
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
    shading : Shading
    rgb : (H, W, 3) float in [0, 1]
    context : ShadeContext
    """

    scene: Scene
    raster: Raster
    shading: Shading
    rgb: np.ndarray
    context: ShadeContext

    @property
    def mask(self) -> np.ndarray:
        return self.raster.mask

    def to_uint8(self) -> np.ndarray:
        return np.rint(np.clip(self.rgb, 0, 1) * 255).astype(np.uint8)

    @cached_property
    def error_deg(self) -> np.ndarray | None:
        """Angle (degrees) between the technique's N' and the exact displaced normal, per covered pixel.

        None for emboss (it has no normal). For ``displacement`` the reference is the
        exact normal at each pixel's (u, v) on the displaced raster.
        """
        n = self.shading.normal
        if n is None:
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
    from ..bump import bump_vectors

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
        shading = technique.shade(ctx)
        raster = ctx.displaced_raster if technique.displaced else ctx.raster
        colours = combine(shading.diffuse, shading.specular, scene.material, scene.light, shading.extra)
        rgb = raster.scatter(colours.astype(np.float32), 0.0)
        rgb[~raster.mask] = BACKGROUND
        return Frame(scene, raster, shading, rgb, ctx)


def render(scene: Scene) -> Frame:
    """Render one scene with a fresh cache (convenience for scripts)."""
    return Renderer().render(scene)
