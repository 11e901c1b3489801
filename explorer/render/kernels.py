"""The old name of :mod:`explorer.render.fast.kernels` (the same module object), for code not yet moved to it."""

import sys

from .fast import kernels as _module

sys.modules[__name__] = _module
