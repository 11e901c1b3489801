"""The compiled engine: numba twins of the numpy reference, registered by name (:mod:`explorer.render.twins`).

Each module here mirrors the reference module of the same name (:mod:`.context` the twins of
:mod:`explorer.render.context`, :mod:`.rotation` those of :mod:`explorer.render.techniques.rotation`,
...), with the same function names and the same order of steps; tests/test_fast.py holds each twin
equal to its reference. :mod:`.jit` declares the kernels and compiles them on their first call;
:mod:`.kernels` holds the per-pixel pieces the twins share, :mod:`.raster_kernels` the rasterizer.
The product runs without this package: then every reference runs as numpy.
"""

# each declares its kernels and registers its twins: the rasterizer's too, whose scan a first run compiles
# (explorer.render.fast.jit.first_run looks for it among the declared kernels)
from . import base, context, displacement, emboss, mesh, normal_map, offset_map, raster_kernels, rotation  # noqa: F401
