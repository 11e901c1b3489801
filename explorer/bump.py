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
normal only where |Ou x Ov| = 1 (the unit plane) and is kept here as the
``mistake`` argument of :meth:`BlinnTerms.normal`, for the lessons and the toggle.

:func:`blinn_terms` is the one place D is written; the renderer's techniques, the
baked tangent-space maps, the glyphs and the readout all build N' from it.

All functions work on arrays of any leading shape; vectors are (..., 3) and the
scalars B, Bu, Bv are (...).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .frame import TangentFrame, handedness
from .heights import HeightField
from .limits import check_bump
from .surfaces import Surface, central_tangents, unit_normal_from_tangents
from .vecmath import cross, normalize


def _s(x):
    """A scalar field (...) as (..., 1) so it scales (..., 3) vectors."""
    return np.asarray(x)[..., None]


@dataclass(frozen=True)
class BlinnTerms:
    """The amplitude-free pieces of Blinn's N' at a set of points (slide "Bump Mapping").

    N'(a) = base + a G, with base = Ou x Ov (unnormalized) and
    G = Bu (n x Ov) - Bv (n x Ou), so that D = a G. Keeping a out of the stored
    terms makes an amplitude change one multiply-add. The classic mistake swaps
    base for the unit n: that choice is the ``mistake`` argument of
    :meth:`normal`, and nowhere else.

    The same terms in a tangent frame (:meth:`in_frame`) are what a normal map
    bakes; there n is the frame's own z axis, (0, 0, 1).

    Attributes
    ----------
    base : (..., 3)
        Ou x Ov (in world space, or in each point's tangent frame).
    n : (..., 3) or (3,)
        The unit normal, in the same space.
    g : (..., 3)
        G = Bu (n x Ov) - Bv (n x Ou), perpendicular to n.
    """

    base: np.ndarray
    n: np.ndarray
    g: np.ndarray

    def offset(self, amplitude) -> np.ndarray:
        """D = a G = a Bu (n x Ov) - a Bv (n x Ou)."""
        return amplitude * self.g

    def origin(self, mistake: bool = False) -> np.ndarray:
        """The vector D is added to: Ou x Ov, or the unit n in the classic mistake."""
        return self.n if mistake else self.base

    def normal(self, amplitude, mistake: bool = False) -> np.ndarray:
        """N' = Ou x Ov + a G, unnormalized; with ``mistake`` the classic unit-n + a G.

        Approximation: drops the a B dn/du and a B dn/dv terms of the displaced tangents,
        so it is exact on the plane. Elsewhere the dropped terms lie in the tangent plane
        and only tilt the normal together with D: the angle to the exact normal is of
        order a^2 (measured: ~118 a^2 degrees on the unit sphere with waves k = 4). It
        depends on the derivatives of B only, so a constant height changes nothing.
        The mistake equals Blinn's normal up to scale only where |Ou x Ov| = 1.
        """
        return self.origin(mistake) + amplitude * self.g

    def unit_normal(self, amplitude, mistake: bool = False) -> np.ndarray:
        """:meth:`normal` made unit; n where N' has no direction (a pole with no bump)."""
        return normalize(self.normal(amplitude, mistake), fallback=self.n)

    def in_frame(self, frame: TangentFrame) -> "BlinnTerms":
        """The same terms in each point's tangent frame (t, b, n): M base, M G and n = +z."""
        z = np.zeros(3, dtype=self.base.dtype)
        z[2] = 1.0
        return BlinnTerms(frame.tangent_from_world(self.base), z, frame.tangent_from_world(self.g))


def blinn_terms(g: "SurfaceSample", bu, bv) -> BlinnTerms:
    """Blinn's perturbation at sampled geometry: base = Ou x Ov, G = Bu (n x Ov) - Bv (n x Ou).

    The one place the lecture's D is written (slide "Bump Mapping"); every technique,
    glyph, readout and baked map builds its N' from these terms.

    Where a mesh's (u, v) are mirrored (Ou x Ov against n), both terms are multiplied
    by the bitangent sign w = -1, so that N' = w (O'u x O'v) points outwards and the Bv
    term keeps its meaning (see :mod:`explorer.frame`).

    Parameters
    ----------
    g : SurfaceSample
        Tangents Ou, Ov (not necessarily unit or orthogonal) and the unit normal n.
    bu, bv : ndarray, (...)
        Height derivatives in (u, v) units.
    """
    return blinn_terms_of(g, _s(bu) * g.n_cross_ov - _s(bv) * g.n_cross_ou)


def blinn_terms_of(g: "SurfaceSample", bump: np.ndarray) -> BlinnTerms:
    """:class:`BlinnTerms` at ``g`` from G already computed (by :func:`blinn_terms`, or a compiled twin of it),
    turned outwards by the bitangent sign where the chart is mirrored."""
    if g.handedness is not None:  # a mirrored chart: O'u x O'v points inwards there, w turns it out
        return BlinnTerms(g.handedness * g.normal, g.n, g.handedness * bump)
    return BlinnTerms(g.normal, g.n, bump)


def blinn_offset(ou, ov, n, bu, bv, amplitude=1.0) -> np.ndarray:
    """D = a Bu (n x Ov) - a Bv (n x Ou) for bare vectors (see :func:`blinn_terms`).

    D is perpendicular to n by construction (both terms are crosses with n).
    """
    return blinn_terms(SurfaceSample.of(ou, ov, n), bu, bv).offset(amplitude)


def perturb_blinn(ou, ov, n, bu, bv, amplitude=1.0) -> np.ndarray:
    """Blinn's perturbed normal N' = (Ou x Ov) + D, unnormalized (see :meth:`BlinnTerms.normal`)."""
    return blinn_terms(SurfaceSample.of(ou, ov, n), bu, bv).normal(amplitude)


def perturb_mistake(ou, ov, n, bu, bv, amplitude=1.0) -> np.ndarray:
    """The classic mistake unit-n + D (named variant for the lessons; do not shade with it).

    Equal to Blinn's normal up to scale only where |Ou x Ov| = 1. On the sphere
    |Ou x Ov| = 2 pi^2 r^2 cos(lat), so the bumps come out far too strong away from
    the poles and vanish nowhere they should.
    """
    return blinn_terms(SurfaceSample.of(ou, ov, n), bu, bv).normal(amplitude, mistake=True)


def displace(point, n, b, amplitude=1.0) -> np.ndarray:
    """O' = O + a B n (slide "Surface Displacement"), n the unit normal."""
    return point + amplitude * _s(b) * n


def exact_displaced_normal(ou, ov, n, dn_du, dn_dv, b, bu, bv, amplitude=1.0) -> np.ndarray:
    """The exact normal of O' = O + a B n, unnormalized (slide "The New Normal").

    (Ou + a Bu n + a B dn/du) x (Ov + a Bv n + a B dn/dv): nothing dropped (times the
    bitangent sign w where a chart is mirrored, so it points along n). This is the
    reference every technique's error is measured against.
    """
    a = amplitude
    tu = ou + a * (_s(bu) * n + _s(b) * dn_du)
    tv = ov + a * (_s(bv) * n + _s(b) * dn_dv)
    w = handedness(ou, ov, n)
    return cross(tu, tv) if np.all(w > 0) else _s(w) * cross(tu, tv)


@dataclass(frozen=True)
class SurfaceSample:
    """Geometry at sample points: the surface point, tangents and unit normal.

    Attributes
    ----------
    uv : (..., 2)
    point, ou, ov, n : (..., 3)
        O, Ou, Ov and the unit normal n.
    """

    uv: np.ndarray | None
    point: np.ndarray | None
    ou: np.ndarray
    ov: np.ndarray
    n: np.ndarray

    @classmethod
    def of(cls, ou, ov, n) -> "SurfaceSample":
        """Bare tangents and unit normal (no points), for the lecture's formulas on vectors."""
        return cls(None, None, np.asarray(ou), np.asarray(ov), np.asarray(n))

    @cached_property
    def normal(self) -> np.ndarray:
        """N = Ou x Ov, unnormalized (read-only)."""
        return _readonly(cross(self.ou, self.ov))

    @cached_property
    def handedness(self) -> np.ndarray | None:
        """The bitangent sign w where some (u, v) are mirrored (:func:`explorer.frame.handedness`), else None."""
        w = handedness(self.ou, self.ov, self.n)
        return _readonly(w[..., None]) if np.any(w < 0) else None

    @cached_property
    def n_cross_ov(self) -> np.ndarray:
        """n x Ov, Bu's direction in D (read-only)."""
        return _readonly(cross(self.n, self.ov))

    @cached_property
    def n_cross_ou(self) -> np.ndarray:
        """n x Ou, minus Bv's direction in D (read-only)."""
        return _readonly(cross(self.n, self.ou))


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def surface_tangents(surface: Surface, uv, step: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Ou, Ov at ``uv``: analytic (``step`` None), or central differences of step h (slide "The Original Normal")."""
    return surface.tangents(uv) if step is None else central_tangents(surface, uv, step)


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
    ou, ov = surface_tangents(surface, uv, step)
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
    mistake : bool
        Whether ``n_prime`` is the classic unit-n + D.
    d : (..., 3)
        Blinn's D (amplitude included).
    base : (..., 3)
        The vector D is added to: Ou x Ov, or n in the mistake.
    n_blinn : (..., 3)
        Blinn's N' = Ou x Ov + D, unnormalized.
    n_prime : (..., 3)
        base + D: the N' in use (Blinn's, or the mistake).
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
    mistake: bool
    d: np.ndarray
    base: np.ndarray
    n_blinn: np.ndarray
    n_prime: np.ndarray
    n_exact: np.ndarray
    displaced: np.ndarray

    @property
    def angle_deg(self) -> np.ndarray:
        """Angle between n and the N' in use, in degrees (how far the bump tilts the normal)."""
        return angle_between(self.geometry.n, self.n_prime)

    @property
    def error_deg(self) -> np.ndarray:
        """Angle between the N' in use and the exact displaced normal, in degrees."""
        return angle_between(self.n_prime, self.n_exact)


@dataclass(frozen=True)
class BumpSamples:
    """The amplitude-free half of :func:`bump_vectors` at a set of points.

    O, Ou, Ov, n, B, Bu, Bv and dn/du, dn/dv, read once; :meth:`vectors` turns them into
    every vector of the figure for any amplitude with a few multiply-adds (the amplitude
    slider re-samples neither the surface nor the height, as
    :class:`explorer.render.mesh.DisplacementSamples` does for the displaced mesh).
    """

    geometry: SurfaceSample
    b: np.ndarray
    bu: np.ndarray
    bv: np.ndarray
    dn_du: np.ndarray
    dn_dv: np.ndarray

    @cached_property
    def terms(self) -> "BlinnTerms":
        """Blinn's amplitude-free terms Ou x Ov, n and G (:func:`blinn_terms`)."""
        return blinn_terms(self.geometry, self.bu, self.bv)

    def vectors(self, amplitude: float, mistake: bool = False) -> BumpVectors:
        """:class:`BumpVectors` at amplitude ``amplitude`` (see :func:`bump_vectors`)."""
        g, b, bu, bv = self.geometry, self.b, self.bu, self.bv
        check_bump(amplitude, b, bu, bv)  # refuse what would overflow (explorer/limits.py): never inf/NaN vectors
        terms = self.terms
        n_blinn = terms.normal(amplitude)
        return BumpVectors(
            geometry=g,
            b=b,
            bu=bu,
            bv=bv,
            amplitude=float(amplitude),
            mistake=bool(mistake),
            d=terms.offset(amplitude),
            base=terms.origin(mistake),
            n_blinn=n_blinn,
            n_prime=terms.normal(amplitude, mistake) if mistake else n_blinn,
            n_exact=exact_displaced_normal(g.ou, g.ov, g.n, self.dn_du, self.dn_dv, b, bu, bv, amplitude),
            displaced=displace(g.point, g.n, b, amplitude),
        )


def bump_samples(surface: Surface, height: HeightField, uv) -> BumpSamples:
    """Sample the surface (O, Ou, Ov, n, dn/du, dn/dv) and the height (B, Bu, Bv) at ``uv``."""
    g = sample_surface(surface, uv)
    b = height.height(g.uv)
    bu, bv = height.gradient(g.uv)
    dn_du, dn_dv = surface.normal_derivatives(g.uv)
    return BumpSamples(g, b, bu, bv, dn_du, dn_dv)


def bump_vectors(surface: Surface, height: HeightField, amplitude: float, uv, mistake: bool = False) -> BumpVectors:
    """Evaluate Ou, Ov, n, B, Bu, Bv, D, N', the exact normal and O' at ``uv``.

    The one function the glyphs, the readout and the lessons call (the app keeps its
    amplitude-free half, :func:`bump_samples`, between amplitude steps); N' comes from
    :func:`blinn_terms`, as in every technique of the CPU image, so the VTK scene
    shows exactly what the image shades.
    """
    return bump_samples(surface, height, uv).vectors(amplitude, mistake)


def angle_between(a, b) -> np.ndarray:
    """Angle between vectors in degrees, robust for tiny angles (atan2 of |a x b| and a.b).

    Zero vectors count as +z (see :func:`explorer.vecmath.normalize`), never NaN.
    """
    a = normalize(a)
    b = normalize(b)
    c = cross(a, b)
    s = np.sqrt(np.sum(c * c, axis=-1))
    return np.degrees(np.arctan2(s, np.sum(a * b, axis=-1)))
