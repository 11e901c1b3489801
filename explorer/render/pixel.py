"""A technique's shading at one pixel of a picture: its numpy reference run on that pixel alone.

:attr:`Frame.shading <explorer.render.renderer.Frame.shading>` runs a technique's numpy
``shade`` over every covered pixel; a readout needs one. :class:`PixelContext` is the
picture's :class:`~explorer.render.context.ShadeContext` seen at one covered pixel k: every
quantity that depends on the raster (the per-pixel geometry, heights, Blinn's terms, the
light and view directions, the facing...) is the context's own, computed or cached over the
whole picture as usual, then cut to row k; every other quantity (maps, mip levels, the
camera) and the scene pass through. The technique's ``shade`` then runs unchanged on arrays
of one row, so its result is row k of the whole picture's shading (tests hold them equal).
"""

from __future__ import annotations

import dataclasses
from functools import lru_cache

import numpy as np

from ..derive import Scope
from .context import QUANTITIES
from .raster import Raster
from .techniques import TECHNIQUES, Shading


@lru_cache(maxsize=1)
def per_pixel_quantities() -> frozenset:
    """The context's quantities that depend on the raster, directly or through the quantities they use."""
    out = {"raster"}
    changed = True
    while changed:
        changed = False
        for name, q in QUANTITIES.quantities.items():
            if name not in out and any(u in out for u in q.uses):
                out.add(name)
                changed = True
    return frozenset(out)


def _row(value, k: int, p: int):
    """``value`` (a quantity over P covered pixels) cut to its row k, whatever holds the arrays."""
    if isinstance(value, np.ndarray):
        return value[k:k + 1] if value.ndim and value.shape[0] == p else value
    if isinstance(value, Raster):
        return Raster(value.width, value.height, value.index[k:k + 1], value.tri[k:k + 1], value.bary[k:k + 1],
                      value.depth[k:k + 1], value.mesh)
    if isinstance(value, tuple):
        return tuple(_row(v, k, p) for v in value)
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return dataclasses.replace(value, **{f.name: _row(getattr(value, f.name), k, p)
                                             for f in dataclasses.fields(value) if f.init})
    return value


class PixelContext:
    """``ctx`` at its covered pixel ``k``: raster-dependent quantities cut to row k, the rest as they are.

    A raster-dependent quantity that is not cached (the light and half vectors: cheap per pixel,
    new at every light) and that the picture did not compute is computed at pixel k alone, from
    its inputs cut to row k: the same numbers as row k of the whole, without the whole.
    """

    def __init__(self, ctx, k: int):
        self._ctx, self._k, self._p = ctx, int(k), len(ctx.raster.index)
        self._own: dict = {}

    def __getattr__(self, name):
        if name not in per_pixel_quantities():
            return getattr(self._ctx, name)
        q = QUANTITIES.quantities.get(name)
        if q is not None and not q.cached and name not in self._ctx._values:
            if name not in self._own:
                self._own[name] = q.compute(Scope(self, q))
            return self._own[name]
        return _row(getattr(self._ctx, name), self._k, self._p)


def shading_at(frame, k: int) -> tuple[Shading, float]:
    """(the technique's Shading at covered pixel ``k`` of ``frame``, one row; its facing sign there, +1 or -1).

    Runs the numpy reference on that pixel alone where the technique shades the context's own
    raster; a displaced or box-filtered picture (whose pixels are not the context's) is read from
    its whole :attr:`~explorer.render.renderer.Frame.shading`.
    """
    ctx = frame.context
    technique = TECHNIQUES[frame.scene.technique]
    if frame.raster is not ctx.raster or technique.pixels(ctx) is not ctx.raster:
        s, facing = frame.shading, frame.facing
        cut = Shading(*(_row(np.asarray(getattr(s, f)), k, len(frame.raster.index)) if getattr(s, f) is not None
                        and np.ndim(getattr(s, f)) else getattr(s, f)
                        for f in ("diffuse", "specular", "normal", "n_dot_l", "extra")))
        return cut, 1.0 if facing is None else float(facing[k])
    pixel = PixelContext(ctx, k)
    facing = technique.facing(pixel)
    return technique.shade(pixel), 1.0 if facing is None else float(np.asarray(facing)[0])
