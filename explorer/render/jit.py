"""The old name of :mod:`explorer.render.fast.jit` (the same module object), for code not yet moved to it."""

import sys

from .fast import jit as _module

sys.modules[__name__] = _module
