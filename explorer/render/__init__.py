"""The CPU bump-shading renderer (pure numpy; no VTK).

:class:`~explorer.render.renderer.Renderer` turns a :class:`~explorer.scene.Scene`
into a :class:`~explorer.render.renderer.Frame`; techniques live in
:mod:`explorer.render.techniques`.
"""

from .renderer import Frame, Renderer, render

__all__ = ["Frame", "Renderer", "render"]
