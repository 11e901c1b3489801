"""Compiled twin of :mod:`explorer.render.mesh`'s displacement of the vertices (same steps)."""

from __future__ import annotations

import numpy as np

from ..twins import register
from . import kernels


@register("mesh.displaced_vertices")
def displaced_vertices(self, amplitude: float, compiled: bool = False):
    """O' and the exact unit normals in one pass (:func:`kernels.displace_exact`, the same bits); a
    parametric surface in float64 only."""
    if self.dn_du is None or not self._float64:
        return NotImplemented
    points, normal = np.empty_like(self.points), np.empty_like(self.n)
    kernels.displace_exact(self.points, self.ou, self.ov, self.n, self.dn_du, self.dn_dv, self.b, self.bu,
                           self.bv, self.handedness, float(amplitude), points, normal)
    return points, normal
