"""The bump-mapping techniques of the lecture, one module each, found by one registry.

=============== ============================== ==========================================
technique       module                         slide
=============== ============================== ==========================================
``none``        :mod:`.none`                   Basic Idea
``blinn``       :mod:`.blinn`                  Bump Mapping
``offset-map``  :mod:`.offset_map`             Bump Mapping Representation
``normal-map``  :mod:`.normal_map` (Dot3)      Dot3 Bump Mapping, Light Vector in Tangent Space
``rotation``    :mod:`.rotation`               Bump Mapping Representation
``emboss``      :mod:`.emboss`                 Emboss Bump Mapping
``displacement``:mod:`.displacement`           Surface Displacement
=============== ============================== ==========================================

To add a technique: write one module in this package with a ``TECHNIQUE`` (a
:class:`~explorer.render.techniques.base.Technique`: its name, slide, formula line,
colour, place in the lecture's order and numpy ``shade``), and declare the maps it
derives with :func:`explorer.render.context.derived` (typed on
:class:`~explorer.render.context.ShadeContext`). Every module of this package that
has a ``TECHNIQUE`` is one; a module elsewhere is one when its distribution names it
in the entry point group ``bump_explorer.techniques`` (``name = "package.module"``).
Every list of techniques (the command line's, the app's selector, the trade's, the
plots' colours, the app's formula lines) is read from :data:`TECHNIQUES`.
A compiled twin, if any, goes in :mod:`explorer.render.fast`, registered as ``technique.<name>``.
"""

from __future__ import annotations

import pkgutil
from importlib import import_module
from importlib.metadata import entry_points

from .base import Shading, Technique

ENTRY_POINTS = "bump_explorer.techniques"


def _modules():
    """Every technique module: this package's (all of them imported here), then the entry points'."""
    for info in pkgutil.iter_modules(__path__):
        yield import_module(f"{__name__}.{info.name}")
    for point in entry_points(group=ENTRY_POINTS):
        yield point.load()


def _registry() -> dict[str, Technique]:
    """The techniques by name, in the lecture's order (:attr:`Technique.order`, then name)."""
    found: dict[str, Technique] = {}
    for module in _modules():
        t = getattr(module, "TECHNIQUE", None)
        if t is None:
            continue
        if t.name in found:
            raise ValueError(f"technique {t.name!r} is registered twice ({module.__name__})")
        found[t.name] = t
    return {t.name: t for t in sorted(found.values(), key=lambda t: (t.order, t.name))}


TECHNIQUES: dict[str, Technique] = _registry()
TECHNIQUE_NAMES: tuple[str, ...] = tuple(TECHNIQUES)

__all__ = ["TECHNIQUES", "TECHNIQUE_NAMES", "Shading", "Technique"]
