"""The bump-mapping techniques of the lecture, one module each, in one registry.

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

To add a technique: write a module with a ``TECHNIQUE`` (see
:class:`~explorer.render.techniques.base.Technique`), declare the maps it derives
with :func:`explorer.render.context.derived`, list it in ``_MODULES`` below and its
name in :data:`explorer.scene.TECHNIQUE_NAMES` (a test holds the two equal). A compiled twin, if
any, goes in :mod:`explorer.render.fast`, registered as ``technique.<name>``.
"""

from __future__ import annotations

from importlib import import_module

from .base import Shading, Technique

_MODULES = ("none", "blinn", "offset_map", "normal_map", "rotation", "emboss", "displacement")

TECHNIQUES: dict[str, Technique] = {}
for _module in _MODULES:
    _t = import_module(f"{__name__}.{_module}").TECHNIQUE
    TECHNIQUES[_t.name] = _t

__all__ = ["TECHNIQUES", "Shading", "Technique"]
