"""Compiled twins of :mod:`explorer.render.techniques.base`'s world-space lighting, and the techniques
that are nothing else: ``none``, ``blinn``, ``offset-map`` (registered as ``technique.<name>``)."""

from __future__ import annotations

import numpy as np

from ..twins import register
from . import kernels


def facing_array(facing) -> np.ndarray:
    """The compiled kernels' ``facing``: the per-pixel signs, or an empty array where all are +1 (None)."""
    return kernels.NO_FACING if facing is None else facing


def light_world_fast(ctx, base, bump, amplitude: float, out: np.ndarray) -> None:
    """The compiled twin of ``light_world(ctx, normalize(base + a bump))``: colours into ``out``.

    See :func:`explorer.render.fast.kernels.shade_world`; the unit normal n is the fallback
    where base + a bump has no direction, as in :meth:`explorer.bump.BlinnTerms.unit_normal`.
    """
    s = ctx.scene
    g = ctx.geometry
    light = np.asarray(s.light.vector, dtype=np.float64)
    kernels.shade_world(base, bump, amplitude, g.n, g.point, light, s.light.kind == "point", ctx.view_dirs,
                        facing_array(ctx.facing), *kernels.material_args(s.material, s.light), ctx.raster.index, out)


@register("technique.none")
def none(ctx, out) -> None:
    n = ctx.geometry.n
    light_world_fast(ctx, n, n, 0.0, out)


def blinn_lit(name: str):
    """The colours of the technique ``name`` of Blinn's N' = origin + a G (its ``terms``, see
    ``blinn`` and ``offset-map``)."""

    def fast(ctx, out: np.ndarray) -> None:
        from ..techniques import TECHNIQUES

        t = TECHNIQUES[name].terms(ctx)
        light_world_fast(ctx, t.origin(ctx.scene.mistake), t.g, ctx.amplitude, out)

    return register(f"technique.{name}")(fast)


blinn = blinn_lit("blinn")
offset_map = blinn_lit("offset-map")
