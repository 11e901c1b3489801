"""The old name of :mod:`explorer.render.fast.raster_kernels` (the same module object), for code not yet moved to it."""

import sys

from .fast import raster_kernels as _module

sys.modules[__name__] = _module
