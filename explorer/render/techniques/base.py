"""What every technique shares: its registration record, its result, and world-space lighting.

Each technique module (``none``, ``blinn``, ``offset_map``, ``normal_map``,
``rotation``, ``emboss``, ``displacement``) defines a :class:`Technique`: the slide
it comes from, its numpy reference ``shade`` (which *defines* its numbers), and
optionally a compiled ``fast`` path that writes the same colours straight into the
image (tests hold the two equal). Lighting weights and colours are applied by
:func:`explorer.lighting.combine` for every technique alike.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from ...bump import BlinnTerms
from ...lighting import diffuse_specular
from ...vecmath import dot
from ..context import ShadeContext
from ..raster import Raster
from ..twins import twin


# The formula of every technique whose N' is Blinn's (baked or not) with ``bump.mistake`` on:
# the unit n instead of Ou x Ov (see explorer.bump.BlinnTerms.normal).
BLINN_MISTAKE = "N\u2032 = n + D  (the mistake)"


@dataclass(frozen=True)
class Shading:
    """Per-pixel result of a technique, over the covered pixels (P of them).

    Attributes
    ----------
    diffuse, specular : (P,)
        max(0, N.L) and max(0, N.H)^s.
    normal : (P, 3) or None
        World-space unit shading normal (None where a technique has none).
    n_dot_l : (P,)
        N.L before clamping (for analysis).
    extra : (P,) or float
        Intensity added to the diffuse term (emboss).
    """

    diffuse: np.ndarray
    specular: np.ndarray
    normal: np.ndarray | None
    n_dot_l: np.ndarray
    extra: np.ndarray | float = 0.0


def undisplaced(ctx: ShadeContext) -> Raster:
    """The pixels most techniques shade: the undisplaced surface's raster."""
    return ctx.raster


def undisplaced_facing(ctx: ShadeContext):
    """Which of :func:`undisplaced`'s pixels see a back (:data:`explorer.render.context.facing`)."""
    return ctx.facing


@dataclass(frozen=True)
class Technique:
    """A registered technique.

    Attributes
    ----------
    name, slide, summary : str
        Its command-line name, the lecture slide it comes from, and one line on what it does.
    shade : callable
        ``shade(ctx) -> Shading``, the numpy reference.
    pixels : callable
        ``pixels(ctx) -> Raster``: which pixels it shades (the displaced surface's for ``displacement``).
    inputs : callable or None
        ``inputs(ctx) -> list of arrays``: the per-pixel arrays a light change re-reads
        (``bench render`` measures the memory floor of the re-shade from them).
    facing : callable
        ``facing(ctx)``: per pixel of ``pixels(ctx)`` +1, or -1 where it sees its triangle's
        back and is lit by -N'; None where every pixel sees a front.
    formula : str
        The formula its picture shades with, as the app's readout shows it.
    mistake_formula : str or None
        The formula with ``bump.mistake`` on, where the mistake changes its picture (None: the
        mistake moves only the arrows).
    colour : str
        Its colour in the benchmark plots.
    order : int
        Its place in the lecture's order: every list of techniques is sorted by it (then by name).
    terms : callable or None
        ``terms(ctx) -> BlinnTerms``: the terms a technique of Blinn's N' lights (``blinn``,
        ``offset-map``; its compiled twin reads them).
    """

    name: str
    slide: str
    summary: str
    shade: Callable[[ShadeContext], Shading]
    pixels: Callable[[ShadeContext], Raster] = undisplaced
    inputs: Callable[[ShadeContext], list] | None = None
    facing: Callable[[ShadeContext], np.ndarray | None] = undisplaced_facing
    terms: Callable[[ShadeContext], "BlinnTerms"] | None = None
    formula: str = ""
    mistake_formula: str | None = None
    colour: str = "black"
    order: int = 100

    @property
    def fast(self) -> Callable[[ShadeContext, np.ndarray], None] | None:
        """``fast(ctx, out)``: the same colours written into ``out`` (H W, 3) float32 (a copy of the
        background) by compiled kernels, registered as ``technique.<name>`` (:mod:`explorer.render.fast`);
        None where the technique has none or the fast package is not there."""
        return twin(f"technique.{self.name}")


def facing_normal(facing, normal):
    """``normal``, flipped where a pixel sees its triangle's back (``facing``: the signs of
    :func:`explorer.render.context.facing`, or None)."""
    return normal if facing is None else normal * facing[:, None]


def light_world(ctx: ShadeContext, normal) -> Shading:
    """World-space Blinn-Phong of unit normals: max(0, N.L), max(0, N.H)^s (-N where a pixel sees a back)."""
    lit = facing_normal(ctx.facing, normal)
    d, s = diffuse_specular(lit, ctx.light_dirs, ctx.half_dirs, ctx.scene.material.shininess)
    return Shading(d, s, normal, dot(lit, ctx.light_dirs))


def blinn_inputs(terms: Callable[[ShadeContext], "BlinnTerms"]) -> Callable[[ShadeContext], list]:
    """The per-pixel arrays a light change re-reads in a technique that lights Blinn's N' from ``terms(ctx)``
    (``blinn``, ``offset-map``): the terms, n and V (``bench render``'s memory floor)."""

    def inputs(ctx: ShadeContext) -> list:
        t = terms(ctx)
        return [t.base, t.g, ctx.geometry.n, ctx.view_dirs]

    return inputs
