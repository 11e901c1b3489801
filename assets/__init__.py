"""The bundled assets (pebble mesh, presets, gallery pictures, the trade tables), shipped as ``explorer._assets``.

This folder stays the home of the assets; pyproject.toml maps it into the installed package, and
:mod:`explorer.resources` finds files here by name. No code lives here.
"""
