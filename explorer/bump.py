"""Displacement and Blinn's perturbed normal: the heart of the lecture.

Slide "The New Normal": the displaced surface is O'(u, v) = O + B n with n the
*unit* normal. Differentiating,

    O'u = Ou + Bu n + B nu,    O'v = Ov + Bv n + B nv.

Slide "Bump Mapping": if B is small the B nu, B nv terms are dropped, and

    N' = (Ou + Bu n) x (Ov + Bv n) = Ou x Ov + Bu (n x Ov) - Bv (n x Ou) + Bu Bv (n x n)
       = Ou x Ov + D,      D = Bu (n x Ov) - Bv (n x Ou).

The first term is the *unnormalized* Ou x Ov; the n inside the crosses is the unit
normal (the lecture writes both as N). An amplitude a scales B, so D carries a
factor a. Writing unit-n + D instead is the classic mistake: it equals Blinn's
normal only where |Ou x Ov| = 1 (the unit plane) and is kept here as a named
variant, :func:`perturb_mistake`, for the lessons.

All functions work on arrays of any leading shape; vectors are (..., 3) and the
scalars B, Bu, Bv are (...).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .heights import HeightField
from .surfaces import Surface, central_tangents, unit_normal_from_tangents
from .vecmath import cross, normalize


def _s(x):
    """A scalar field (...) as (..., 1) so it scales (..., 3) vectors."""
    return np.asarray(x)[..., None]


def blinn_offset(ou, ov, n, bu, bv, amplitude=1.0) -> np.ndarray:
    """D = a Bu (n x Ov) - a Bv (n x Ou) (slide "Bump Mapping").

    D is perpendicular to n by construction (both terms are crosses with n).

    Parameters
    ----------
    ou, ov : ndarray, (..., 3)
        Surface tangents, not necessarily unit or orthogonal.
    n : ndarray, (..., 3)
        The unit normal.
    bu, bv : ndarray, (...)
        Height derivatives in (u, v) units.
    amplitude : float
        a, scales the height.
    """
    return amplitude * (_s(bu) * cross(n, ov) - _s(bv) * cross(n, ou))


def perturb_blinn(ou, ov, n, bu, bv, amplitude=1.0) -> np.ndarray:
    """Blinn's perturbed normal N' = (Ou x Ov) + D, unnormalized (slide "Bump Mapping").

    Approximation: drops the a B dn/du and a B dn/dv terms of the displaced tangents,
    so it is exact on the plane. Elsewhere the dropped terms lie in the tangent plane
    and only tilt the normal together with D: the angle to the exact normal is of
    order a^2 (measured: ~118 a^2 degrees on the unit sphere with waves k = 4). It
    depends on the derivatives of B only, so a constant height changes nothing.
    """
    return cross(ou, ov) + blinn_offset(ou, ov, n, bu, bv, amplitude)


def perturb_mistake(ou, ov, n, bu, bv, amplitude=1.0) -> np.ndarray:
    """The classic mistake unit-n + D (named variant for the lessons; do not shade with it).

    Equal to Blinn's normal up to scale only where |Ou x Ov| = 1. On the sphere
    |Ou x Ov| = 2 pi^2 r^2 cos(lat), so the bumps come out far too strong away from
    the poles and vanish nowhere they should.
    """
    return n + blinn_offset(ou, ov, n, bu, bv, amplitude)


def displace(point, n, b, amplitude=1.0) -> np.ndarray:
    """O' = O + a B n (slide "Surface Displacement"), n the unit normal."""
    return point + amplitude * _s(b) * n


def exact_displaced_normal(ou, ov, n, dn_du, dn_dv, b, bu, bv, amplitude=1.0) -> np.ndarray:
    """The exact normal of O' = O + a B n, unnormalized (slide "The New Normal").

    (Ou + a Bu n + a B dn/du) x (Ov + a Bv n + a B dn/dv): nothing dropped. This is the
    reference every technique's error is measured against.
    """
    a = amplitude
    tu = ou + a * (_s(bu) * n + _s(b) * dn_du)
    tv = ov + a * (_s(bv) * n + _s(b) * dn_dv)
    return cross(tu, tv)


@dataclass(frozen=True)
class SurfaceSample:
    """Geometry at sample points: the surface point, tangents and unit normal.

    Attributes
    ----------
    uv : (..., 2)
    point, ou, ov, n : (..., 3)
        O, Ou, Ov and the unit normal n.
    """

    uv: np.ndarray
    point: np.ndarray
    ou: np.ndarray
    ov: np.ndarray
    n: np.ndarray

    @property
    def normal(self) -> np.ndarray:
        """N = Ou x Ov, unnormalized."""
        return cross(self.ou, self.ov)


def sample_surface(surface: Surface, uv, step: float | None = None) -> SurfaceSample:
    """Evaluate O, Ou, Ov and n at ``uv``.

    Parameters
    ----------
    step : float or None
        None for the analytic tangents; a positive h for central differences
        (:func:`explorer.surfaces.central_tangents`). The unit normal comes from the
        tangents in both cases, with the analytic limit where they degenerate.
    """
    uv = np.asarray(uv)
    analytic_n = surface.unit_normal(uv)
    if step is None:
        ou, ov = surface.tangents(uv)
    else:
        ou, ov = central_tangents(surface, uv, step)
    n = unit_normal_from_tangents(ou, ov, fallback=analytic_n)
    return SurfaceSample(uv, surface.point(uv), ou, ov, n)


@dataclass(frozen=True)
class BumpVectors:
    """Every vector of the lecture's figure at a set of points (for glyphs and readouts).

    Attributes
    ----------
    geometry : SurfaceSample
    b, bu, bv : (...)
        Height and its derivatives (before the amplitude).
    amplitude : float
    d : (..., 3)
        Blinn's D (amplitude included).
    n_blinn : (..., 3)
        N' = Ou x Ov + D, unnormalized.
    n_exact : (..., 3)
        The exact displaced normal, unnormalized.
    displaced : (..., 3)
        O' = O + a B n.
    """

    geometry: SurfaceSample
    b: np.ndarray
    bu: np.ndarray
    bv: np.ndarray
    amplitude: float
    d: np.ndarray
    n_blinn: np.ndarray
    n_exact: np.ndarray
    displaced: np.ndarray

    @property
    def angle_deg(self) -> np.ndarray:
        """Angle between n and N' in degrees (how far the bump tilts the normal)."""
        return angle_between(self.geometry.n, self.n_blinn)

    @property
    def error_deg(self) -> np.ndarray:
        """Angle between Blinn's N' and the exact displaced normal, in degrees."""
        return angle_between(self.n_blinn, self.n_exact)


def bump_vectors(surface: Surface, height: HeightField, amplitude: float, uv) -> BumpVectors:
    """Evaluate Ou, Ov, n, B, Bu, Bv, D, N', the exact normal and O' at ``uv``.

    The one function the glyphs, the readout and the lessons call, so the VTK scene
    shows exactly what the CPU image shades.
    """
    g = sample_surface(surface, uv)
    b = height.height(g.uv)
    bu, bv = height.gradient(g.uv)
    dn_du, dn_dv = surface.normal_derivatives(g.uv)
    d = blinn_offset(g.ou, g.ov, g.n, bu, bv, amplitude)
    return BumpVectors(
        geometry=g,
        b=b,
        bu=bu,
        bv=bv,
        amplitude=float(amplitude),
        d=d,
        n_blinn=g.normal + d,
        n_exact=exact_displaced_normal(g.ou, g.ov, g.n, dn_du, dn_dv, b, bu, bv, amplitude),
        displaced=displace(g.point, g.n, b, amplitude),
    )


def angle_between(a, b) -> np.ndarray:
    """Angle between vectors in degrees, robust for tiny angles (atan2 of |a x b| and a.b).

    Zero vectors count as +z (see :func:`explorer.vecmath.normalize`), never NaN.
    """
    a = normalize(a)
    b = normalize(b)
    c = cross(a, b)
    s = np.sqrt(np.sum(c * c, axis=-1))
    return np.degrees(np.arctan2(s, np.sum(a * b, axis=-1)))
