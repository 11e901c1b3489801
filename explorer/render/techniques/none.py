"""Smooth shading with the unbumped unit normal n (slide "Basic Idea"): the picture without bumps."""

from __future__ import annotations

from .base import Technique, light_world


def shade(ctx):
    """N.L and (N.H)^s with the surface's own unit normal n."""
    return light_world(ctx, ctx.geometry.n)


def inputs(ctx) -> list:
    n = ctx.geometry.n
    return [n, n, n, ctx.view_dirs]


TECHNIQUE = Technique("none", "Basic Idea", "smooth shading with the unbumped normal", shade, inputs=inputs,
                      formula="N′ = n  (no bump)", colour="#7f7f7f", order=0)
