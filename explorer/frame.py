"""The tangent frame t, b, n and the matrix M between world and tangent space.

Slide "Light Vector in Tangent Space": t follows the texture parameter u, n is the
surface normal and b = n x t, so (t, b, n) is a right-handed orthonormal frame at the
surface point. Slide "Shifting (u,v) in the light direction? (II)": a world vector
goes into tangent space with the matrix M whose rows are t, b and n:
(lx', ly', lz') = M (lx, ly, lz). M is orthonormal, so its inverse is its transpose.

Approximation: t is Ou made perpendicular to n (Gram-Schmidt); where Ov is not
perpendicular to Ou, b differs from the direction of Ov. With b = n x t, green = +b
points along +v on the plane: the OpenGL normal-map convention.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .vecmath import any_perpendicular, cross, dot, normalize


@dataclass(frozen=True)
class TangentFrame:
    """Orthonormal frames at a set of points; each of t, b, n is (..., 3)."""

    t: np.ndarray
    b: np.ndarray
    n: np.ndarray

    @classmethod
    def from_tangents(cls, ou, ov, n) -> "TangentFrame":
        """Build (t, b, n) from Ou, Ov and the unit normal.

        t = normalize(Ou - (Ou.n) n). Where Ou vanishes (the sphere's poles), t is
        taken from Ov x n instead (the direction Ou would have next to the pole), and
        failing that any vector perpendicular to n. Never NaN.
        """
        ou = np.asarray(ou)
        n = np.asarray(n)
        t_ou = ou - dot(ou, n)[..., None] * n
        t_ov = cross(ov, n)
        fallback = normalize(t_ov, fallback=any_perpendicular(n))
        t = normalize(t_ou, fallback=fallback)
        return cls(t=t, b=cross(n, t), n=n)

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
