"""Every quantity the renderer derives, in one registry made complete here.

:mod:`explorer.render.context` declares the scene's objects and the per-pixel data; each
technique's module declares the maps it derives. Importing the technique registry imports
every technique module, so after the two imports below :data:`QUANTITIES` holds them all;
:class:`~explorer.render.context.ShadeContext` types each of them. Read the registry from
here (the app's 3D view does, for the reads of the quantities it shares).
"""

from __future__ import annotations

from . import techniques  # noqa: F401  every technique module, with the maps it declares
from .context import QUANTITIES, ShadeContext

__all__ = ["QUANTITIES", "ShadeContext"]
