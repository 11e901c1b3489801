"""Parametric surfaces O(u, v) with analytic tangents and normal derivatives.

Slide "Surface Parameterization": a surface point is O(u, v) = (x, y, z)(u, v), and
(u, v) doubles as the texture coordinate. Slide "The Original Normal": the tangent
plane is spanned by Ou = dO/du and Ov = dO/dv and the normal is N = Ou x Ov.

Conventions (the one place they are written down; everything else uses these)
--------------------------------------------------------------------------------
* (u, v) lies in [0, 1]^2 on every surface. Closed directions wrap with period 1.
* ``Ou x Ov`` points *outward* (towards the viewer for the plane seen from +z).
* Plane: O = (u, v, 0). Ou = x, Ov = y, N = +z.
* Sphere of radius r: u = longitude / 2 pi, measured from +x towards +y;
  v = (latitude + pi/2) / pi, so v = 0 is the south pole (-z) and v = 1 the north
  pole. At both poles Ou = 0: the parametrization is degenerate, N = Ou x Ov = 0,
  and the unit normal is taken from the limit (the radial direction).
* Torus with major radius R and tube radius r (R > r): u = angle around +z / 2 pi
  from +x towards +y, v = angle around the tube / 2 pi, starting on the outer
  equator and going up (+z) first.
* Cylinder of radius r and height h, axis z, centred at the origin:
  u = angle / 2 pi from +x towards +y, z = h (v - 1/2).

All methods take ``uv`` of shape ``(..., 2)`` and return ``(..., 3)`` arrays, in
float64 unless ``uv`` is float32. No Python loop runs over points.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .vecmath import as_float, cross, normalize

TWO_PI = 2.0 * np.pi


def _split(uv):
    uv = as_float(uv)
    if uv.shape[-1] != 2:
        raise ValueError(f"uv must have a last axis of length 2, got shape {uv.shape}")
    return uv[..., 0], uv[..., 1], uv.dtype


def _reuse(surface, uv, compute):
    """``compute(uv)``, reused while the very same read-only ``uv`` array comes back.

    ``point``, ``tangents`` and ``unit_normal`` at one set of points (the pixels of a
    frame) need the same sines and cosines: a read-only array cannot change, so the
    last one's angles are kept on the surface and computed once, not three times.
    """
    memo = surface.__dict__.get("_reused")
    if memo is not None and memo[0] is uv:
        return memo[1]
    result = compute(uv)
    if isinstance(uv, np.ndarray) and not uv.flags.writeable:
        surface.__dict__["_reused"] = (uv, result)
    return result


def _vec(x, y, z, dtype):
    x, y, z = np.broadcast_arrays(x, y, z)
    return np.stack((x, y, z), axis=-1).astype(dtype, copy=False)


class Surface:
    """Protocol of a parametric surface; concrete shapes override the four maps.

    Attributes
    ----------
    name : str
        Registry name used by the command line and the app.
    wrap_u, wrap_v : bool
        Whether the surface closes on itself in u (v); heights are then sampled
        with wrap-around in that direction.
    closed : bool
        Whether it bounds a solid (Ou x Ov pointing out of it): seen from outside, only
        its front is ever in view.
    """

    name: ClassVar[str] = "surface"
    wrap_u: ClassVar[bool] = False
    wrap_v: ClassVar[bool] = False
    closed: ClassVar[bool] = False

    def point(self, uv) -> np.ndarray:
        """Surface point O(u, v), shape (..., 3)."""
        raise NotImplementedError

    def tangents(self, uv) -> tuple[np.ndarray, np.ndarray]:
        """Analytic partial derivatives (Ou, Ov), each (..., 3)."""
        raise NotImplementedError

    def unit_normal(self, uv) -> np.ndarray:
        """Unit outward normal n = (Ou x Ov)/|Ou x Ov|, with its limit at degenerate points."""
        raise NotImplementedError

    def normal_derivatives(self, uv) -> tuple[np.ndarray, np.ndarray]:
        """Derivatives of the *unit* normal (dn/du, dn/dv), each (..., 3)."""
        raise NotImplementedError

    def normal(self, uv) -> np.ndarray:
        """The unnormalized normal N = Ou x Ov (slide "The Original Normal")."""
        ou, ov = self.tangents(uv)
        return cross(ou, ov)

    @property
    def scale(self) -> float:
        """The radius of a sphere around :attr:`centre` that holds the surface (frames the cameras)."""
        return 1.0

    @property
    def centre(self) -> tuple[float, float, float]:
        """The surface's middle: where the light angles are measured from."""
        return (0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Plane(Surface):
    """The unit square O(u, v) = (u, v, 0) with normal +z."""

    name: ClassVar[str] = "plane"

    @property
    def centre(self):
        return (0.5, 0.5, 0.0)

    def point(self, uv):
        u, v, dt = _split(uv)
        return _vec(u, v, np.zeros_like(u), dt)

    def tangents(self, uv):
        u, _, dt = _split(uv)
        one, zero = np.ones_like(u), np.zeros_like(u)
        return _vec(one, zero, zero, dt), _vec(zero, one, zero, dt)

    def unit_normal(self, uv):
        u, _, dt = _split(uv)
        one, zero = np.ones_like(u), np.zeros_like(u)
        return _vec(zero, zero, one, dt)

    def normal_derivatives(self, uv):
        u, _, dt = _split(uv)
        zero = np.zeros_like(u)
        z = _vec(zero, zero, zero, dt)
        return z, z.copy()


@dataclass(frozen=True)
class Sphere(Surface):
    """Sphere of radius ``radius`` centred at the origin (see the module conventions)."""

    radius: float = 1.0
    name: ClassVar[str] = "sphere"
    closed: ClassVar[bool] = True
    wrap_u: ClassVar[bool] = True

    def __post_init__(self):
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise ValueError(f"sphere radius must be positive and finite, got {self.radius}")

    @property
    def scale(self):
        return float(self.radius)

    def _angles(self, uv):
        return _reuse(self, uv, self._compute_angles)

    @staticmethod
    def _compute_angles(uv):
        u, v, dt = _split(uv)
        # Angles in float64 even for float32 uv (results are cast back by _vec): in float32,
        # pi*1 - pi/2 rounds above pi/2 and cos(lat) comes out -4e-8 at both poles, which
        # flips Ou and so turns Ou x Ov inward there.
        phi = TWO_PI * u.astype(np.float64)
        lat = np.pi * v.astype(np.float64) - np.pi / 2
        return np.cos(phi), np.sin(phi), np.cos(lat), np.sin(lat), dt

    def point(self, uv):
        c, s, C, S, dt = self._angles(uv)
        r = self.radius
        return _vec(r * C * c, r * C * s, r * S, dt)

    def tangents(self, uv):
        c, s, C, S, dt = self._angles(uv)
        r = self.radius
        ou = _vec(-TWO_PI * r * C * s, TWO_PI * r * C * c, np.zeros_like(c), dt)
        ov = _vec(-np.pi * r * S * c, -np.pi * r * S * s, np.pi * r * C, dt)
        return ou, ov

    def unit_normal(self, uv):
        c, s, C, S, dt = self._angles(uv)
        # The radial direction: the limit of (Ou x Ov)/|Ou x Ov|, defined at the poles too.
        return _vec(C * c, C * s, S, dt)

    def normal_derivatives(self, uv):
        c, s, C, S, dt = self._angles(uv)
        dn_du = _vec(-TWO_PI * C * s, TWO_PI * C * c, np.zeros_like(c), dt)
        dn_dv = _vec(-np.pi * S * c, -np.pi * S * s, np.pi * C, dt)
        return dn_du, dn_dv


@dataclass(frozen=True)
class Torus(Surface):
    """Torus around the z axis with major radius ``major`` and tube radius ``minor``."""

    major: float = 1.0
    minor: float = 0.4
    name: ClassVar[str] = "torus"
    closed: ClassVar[bool] = True
    wrap_u: ClassVar[bool] = True
    wrap_v: ClassVar[bool] = True

    def __post_init__(self):
        if not (0 < self.minor < self.major and np.isfinite(self.major)):
            raise ValueError(f"torus needs 0 < minor < major, got major={self.major}, minor={self.minor}")

    @property
    def scale(self):
        return float(self.major + self.minor)

    def _angles(self, uv):
        return _reuse(self, uv, self._compute_angles)

    @staticmethod
    def _compute_angles(uv):
        u, v, dt = _split(uv)
        phi, th = TWO_PI * u, TWO_PI * v
        return np.cos(phi), np.sin(phi), np.cos(th), np.sin(th), dt

    def point(self, uv):
        c, s, C, S, dt = self._angles(uv)
        ring = self.major + self.minor * C
        return _vec(ring * c, ring * s, self.minor * S, dt)

    def tangents(self, uv):
        c, s, C, S, dt = self._angles(uv)
        ring = self.major + self.minor * C
        ou = _vec(-TWO_PI * ring * s, TWO_PI * ring * c, np.zeros_like(c), dt)
        r = self.minor
        ov = _vec(-TWO_PI * r * S * c, -TWO_PI * r * S * s, TWO_PI * r * C, dt)
        return ou, ov

    def unit_normal(self, uv):
        c, s, C, S, dt = self._angles(uv)
        return _vec(C * c, C * s, S, dt)

    def normal_derivatives(self, uv):
        c, s, C, S, dt = self._angles(uv)
        dn_du = _vec(-TWO_PI * C * s, TWO_PI * C * c, np.zeros_like(c), dt)
        dn_dv = _vec(-TWO_PI * S * c, -TWO_PI * S * s, TWO_PI * C, dt)
        return dn_du, dn_dv


@dataclass(frozen=True)
class Cylinder(Surface):
    """Open cylinder of radius ``radius`` and height ``height`` around the z axis."""

    radius: float = 0.5
    height: float = 1.5
    name: ClassVar[str] = "cylinder"
    wrap_u: ClassVar[bool] = True

    def __post_init__(self):
        if not (self.radius > 0 and self.height > 0 and np.isfinite(self.radius * self.height)):
            raise ValueError(f"cylinder needs positive radius and height, got {self.radius}, {self.height}")

    @property
    def scale(self):
        return float(np.hypot(self.radius, self.height / 2))  # bounding-sphere radius

    def point(self, uv):
        u, v, dt = _split(uv)
        phi = TWO_PI * u
        return _vec(self.radius * np.cos(phi), self.radius * np.sin(phi), self.height * (v - 0.5), dt)

    def tangents(self, uv):
        u, v, dt = _split(uv)
        phi = TWO_PI * u
        zero = np.zeros_like(u)
        ou = _vec(-TWO_PI * self.radius * np.sin(phi), TWO_PI * self.radius * np.cos(phi), zero, dt)
        ov = _vec(zero, zero, np.full_like(u, self.height), dt)
        return ou, ov

    def unit_normal(self, uv):
        u, v, dt = _split(uv)
        phi = TWO_PI * u
        return _vec(np.cos(phi), np.sin(phi), np.zeros_like(u), dt)

    def normal_derivatives(self, uv):
        u, v, dt = _split(uv)
        phi = TWO_PI * u
        zero = np.zeros_like(u)
        dn_du = _vec(-TWO_PI * np.sin(phi), TWO_PI * np.cos(phi), zero, dt)
        return dn_du, _vec(zero, zero, zero, dt)


SURFACES: dict[str, type[Surface]] = {cls.name: cls for cls in (Plane, Sphere, Torus, Cylinder)}


def make_surface(name: str) -> Surface:
    """The registered surface ``name`` with its default dimensions.

    Raises
    ------
    ValueError
        For an unknown name; the message lists the known ones.
    """
    try:
        return SURFACES[name]()
    except KeyError:
        raise ValueError(f"unknown surface {name!r}; choose one of {', '.join(SURFACES)}") from None


def central_tangents(surface: Surface, uv, h: float = 1e-4) -> tuple[np.ndarray, np.ndarray]:
    """Tangents by central differences (slide "The Original Normal").

    Ou ~ (O(u+h, v) - O(u-h, v)) / 2h and Ov ~ (O(u, v+h) - O(u, v-h)) / 2h. The lecture
    writes h = 1 in texel units; here h is in (u, v) units.

    Approximation: the truncation error is O(h^2) (h^2/6 times the third derivative)
    until round-off, about eps*|O|/h, takes over for small h.

    A step the working precision cannot take (h rounds to 0, as 1e-300 does in
    float32, or h, u + h or O(u + h) overflow) gives a zero tangent there instead of
    0/0 or inf/inf: the degenerate case that callers already handle.

    Parameters
    ----------
    surface : Surface
    uv : array_like, shape (..., 2)
    h : float
        Step in parameter units, > 0.
    """
    if not h > 0:
        raise ValueError(f"central-difference step must be positive, got {h}")
    uv = as_float(uv)
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"):
        du = np.zeros(2, dtype=uv.dtype)
        du[0] = h
        dv = du[::-1].copy()
        ou = (surface.point(uv + du) - surface.point(uv - du)) / (2 * h)
        ov = (surface.point(uv + dv) - surface.point(uv - dv)) / (2 * h)
    ou, ov = (np.where(np.all(np.isfinite(t), axis=-1, keepdims=True), t, 0).astype(uv.dtype, copy=False) for t in (ou, ov))
    return ou, ov


def unit_normal_from_tangents(ou, ov, fallback) -> np.ndarray:
    """n = (Ou x Ov)/|Ou x Ov|, or ``fallback`` where the tangents are degenerate.

    Degenerate means |Ou x Ov| <= 1e-9 (|Ou| + |Ov|)^2: relative to the tangents'
    own size, so at the sphere's poles (where Ou is ~1e-16, not exactly zero, and the
    cross product's direction is rounding noise) ``fallback``, the analytic limit, is
    used instead, in float32 and float64 alike.
    """
    ou = np.asarray(ou)
    ov = np.asarray(ov)
    n = cross(ou, ov)
    size = (np.sqrt(np.sum(ou * ou, axis=-1)) + np.sqrt(np.sum(ov * ov, axis=-1))) ** 2
    degenerate = np.sqrt(np.sum(n * n, axis=-1)) <= 1e-9 * size
    fb = np.broadcast_to(np.asarray(fallback, dtype=n.dtype), n.shape)
    return np.where(degenerate[..., None], fb, normalize(n, fallback=fallback))
