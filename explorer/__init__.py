"""bump-explorer: an interactive, classroom-grade explorer of bump mapping.

The math core (:mod:`explorer.surfaces`, :mod:`explorer.heights`, :mod:`explorer.bump`,
:mod:`explorer.frame`, :mod:`explorer.representations`, :mod:`explorer.lighting`) is
pure numpy; importing :mod:`explorer` never imports VTK or PyVista. The CPU renderer
lives in :mod:`explorer.render`, the VTK app in :mod:`explorer.app`.
"""

__version__ = "0.1.0"
