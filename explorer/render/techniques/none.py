"""Smooth shading with the unbumped unit normal n (slide "Basic Idea"): the picture without bumps."""

from __future__ import annotations

from .base import Technique, light_world, light_world_fast


def shade(ctx):
    """N.L and (N.H)^s with the surface's own unit normal n."""
    return light_world(ctx, ctx.geometry.n)


def fast(ctx, out) -> None:
    n = ctx.geometry.n
    light_world_fast(ctx, n, n, 0.0, out)


def inputs(ctx) -> list:
    n = ctx.geometry.n
    return [n, n, n, ctx.view_dirs]


TECHNIQUE = Technique("none", "Basic Idea", "smooth shading with the unbumped normal", shade, fast, inputs=inputs,
                      formula="N′ = n  (no bump)", colour="#7f7f7f", order=0)
