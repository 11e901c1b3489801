"""The tangent frame t, b, n and the matrix M between world and tangent space.

Slide "Light Vector in Tangent Space": t follows the texture parameter u, n is the
surface normal and b = n x t, so (t, b, n) is a right-handed orthonormal frame at the
surface point. Slide "Shifting (u,v) in the light direction? (II)": a world vector
goes into tangent space with the matrix M whose rows are t, b and n:
(lx', ly', lz') = M (lx, ly, lz). M is orthonormal, so its inverse is its transpose.

Approximation: t is Ou made perpendicular to n (Gram-Schmidt); where Ov is not
perpendicular to Ou, b differs from the direction of Ov. With b = n x t, green = +b
points along +v on the plane: the OpenGL normal-map convention.

Mirrored charts: where the (u, v) of a mesh are mirrored (a UV island flipped to
reuse texture space), Ou x Ov points *against* the surface normal. The frame then
carries a bitangent sign w = -1 and b = w (n x t), so that b still follows +v, as
MikkTSpace (the tangent's w component) and pbrt do; :func:`handedness` owns the
test. On parametric surfaces w = +1 everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .vecmath import any_perpendicular, cross, dot, norm, normalize


def handedness(ou, ov, n) -> np.ndarray:
    """The bitangent sign w (...): -1 where the (u, v) chart is mirrored against n, else +1.

    Mirrored means (Ou x Ov).n < 0 with Ou x Ov clearly non-degenerate, |Ou x Ov| >
    1e-9 (|Ou| + |Ov|)^2 (the test of :func:`explorer.surfaces.unit_normal_from_tangents`):
    at a pole, where the cross product is rounding noise, w stays +1.
    """
    ou, ov, n = np.asarray(ou), np.asarray(ov), np.asarray(n)
    c = cross(ou, ov)
    size = (norm(ou) + norm(ov)) ** 2
    mirrored = (dot(c, n) < 0) & (norm(c) > 1e-9 * size)
    return np.where(mirrored, -1.0, 1.0).astype(np.result_type(ou, ov, n), copy=False)


@dataclass(frozen=True)
class TangentFrame:
    """Orthonormal frames at a set of points; each of t, b, n is (..., 3), w (...) the bitangent sign."""

    t: np.ndarray
    b: np.ndarray
    n: np.ndarray
    w: np.ndarray | float = 1.0

    @classmethod
    def from_tangents(cls, ou, ov, n, w=None) -> "TangentFrame":
        """Build (t, b, n) from Ou, Ov and the unit normal.

        t = normalize(Ou - (Ou.n) n), b = w (n x t) with w = :func:`handedness` (or the
        ``w`` given, when the caller knows it). Where Ou vanishes (the sphere's poles), t
        is taken from Ov x n instead (the direction Ou would have next to the pole), and
        failing that any vector perpendicular to n. Never NaN. The fallbacks are
        computed only at the points that need them.
        """
        ou = np.asarray(ou)
        ov = np.asarray(ov)
        n = np.asarray(n)
        t_ou = ou - dot(ou, n)[..., None] * n
        nan = np.full(3, np.nan, dtype=t_ou.dtype)
        t = normalize(t_ou, fallback=nan)  # NaN marks the points where Ou has no direction off n
        lost = np.isnan(t[..., 0])
        if np.any(lost):
            n_lost = np.broadcast_to(n, t.shape)[lost]
            t_ov = cross(np.broadcast_to(ov, t.shape)[lost], n_lost)
            t[lost] = normalize(t_ov, fallback=any_perpendicular(n_lost))
        w = handedness(ou, ov, n) if w is None else np.asarray(w, dtype=t.dtype)
        b = cross(n, t)
        if np.any(w < 0):
            b = w[..., None] * b
        return cls(t=t, b=b, n=n, w=w)

    @property
    def matrix(self) -> np.ndarray:
        """M = tangent_from_world, shape (..., 3, 3), rows t, b, n."""
        return np.stack((self.t, self.b, self.n), axis=-2)

    def tangent_from_world(self, v) -> np.ndarray:
        """M v = (t.v, b.v, n.v): a world vector in tangent space, (..., 3)."""
        return np.stack((dot(self.t, v), dot(self.b, v), dot(self.n, v)), axis=-1)

    def world_from_tangent(self, v) -> np.ndarray:
        """M^T v = vx t + vy b + vz n: a tangent-space vector back in world space."""
        v = np.asarray(v)
        return v[..., 0:1] * self.t + v[..., 1:2] * self.b + v[..., 2:3] * self.n
