"""Lights and Blinn-Phong lighting: N.L diffuse and (N.H)^s specular.

Slide "Bump Mapping in Graphics Hardware": lighting for every fragment is N.L for
the diffuse and (N.H)^8 for the specular term. Here

    colour = (ka + kd max(0, N.L)) albedo light + ks max(0, N.H)^s light,

clamped to [0, 1]: the ambient term too is tinted by the light's colour. H = normalize(L + V),
s = 8 by default, and the specular term is zeroed where N.L <= 0 (no highlight on the unlit
side). The same functions serve world-space and tangent-space vectors (Dot3 lights in tangent
space). The compiled renderer lights its pixels by the same formula, one pixel at a time
(explorer/render/fast/lighting.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .limits import check_finite
from .vecmath import clamp01, dot, normalize

LIGHT_KINDS = ("directional", "point")
ALBEDO = (0.93, 0.72, 0.50)  # the default diffuse colour of every surface, CPU image and VTK scene alike
BACKGROUND = (0.11, 0.12, 0.15)  # the colour behind the surface in every picture


@dataclass(frozen=True)
class Light:
    """A directional light (``vector`` points towards it) or a point light at ``vector``.

    Attributes
    ----------
    kind : {"directional", "point"}
    vector : (float, float, float)
        Direction towards the light (any length but zero) or the light's position.
    colour : (float, float, float)
    """

    kind: str = "directional"
    vector: tuple[float, float, float] = (0.5, -0.5, 0.7)
    colour: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def __post_init__(self):
        if self.kind not in LIGHT_KINDS:
            raise ValueError(f"unknown light kind {self.kind!r}; choose directional or point")
        v = np.asarray(self.vector, dtype=np.float64)
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f"light vector must be 3 finite numbers, got {self.vector}")
        if self.kind == "directional" and not np.any(v != 0):
            raise ValueError("light direction has zero length")
        object.__setattr__(self, "vector", tuple(float(x) for x in v))
        object.__setattr__(self, "colour", tuple(float(x) for x in self.colour))

    @classmethod
    def from_angles(cls, azimuth_deg: float, elevation_deg: float, **kw) -> "Light":
        """Directional light from azimuth (around +z, from +x towards +y) and elevation above z = 0."""
        return cls("directional", direction_from_angles(azimuth_deg, elevation_deg), **kw)

    def direction_to(self, points) -> np.ndarray:
        """Unit vectors L from ``points`` (..., 3) towards the light.

        A point light sitting exactly on a point lights it from +z (no NaN).
        """
        points = np.asarray(points)
        v = np.asarray(self.vector, dtype=points.dtype if points.dtype.kind == "f" else np.float64)
        if self.kind == "directional":
            return np.broadcast_to(normalize(v), points.shape)
        return normalize(v - points)


def direction_from_angles(azimuth_deg: float, elevation_deg: float) -> tuple[float, float, float]:
    """Unit vector with the given azimuth (from +x towards +y) and elevation (towards +z), in degrees.

    Raises
    ------
    ValueError
        If an angle is not finite (refused before any trigonometry, so no numpy warning).
    """
    az = np.radians(check_finite("light azimuth", azimuth_deg))
    el = np.radians(check_finite("light elevation", elevation_deg))
    return (float(np.cos(el) * np.cos(az)), float(np.cos(el) * np.sin(az)), float(np.sin(el)))


@dataclass(frozen=True)
class Material:
    """Lighting weights and colours.

    Attributes
    ----------
    ambient, diffuse, specular : float
        ka, kd, ks weights.
    shininess : float
        The specular exponent s (the lecture's 8).
    albedo : (float, float, float)
        Surface colour, linear RGB in [0, 1], multiplies ambient and diffuse. Every image
        is written as these linear values (no gamma encoding).
    """

    ambient: float = 0.12
    diffuse: float = 0.8
    specular: float = 0.35
    shininess: float = 8.0
    albedo: tuple[float, float, float] = ALBEDO

    def __post_init__(self):
        for name in ("ambient", "diffuse", "specular", "shininess"):
            x = getattr(self, name)
            if not (np.isfinite(x) and x >= 0):
                raise ValueError(f"material {name} must be finite and >= 0, got {x}")
        albedo = np.asarray(self.albedo, dtype=np.float64)
        if albedo.shape != (3,) or not np.all((albedo >= 0) & (albedo <= 1)):  # NaN fails too
            raise ValueError(f"albedo must be three numbers in [0, 1] (linear R, G, B), got {self.albedo}")
        object.__setattr__(self, "albedo", tuple(float(x) for x in albedo))


def half_vector(l, v) -> np.ndarray:
    """H = normalize(L + V); where L = -V it falls back to L (then N.H = N.L, finite)."""
    l = np.asarray(l)
    return normalize(l + v, fallback=l)


def diffuse_specular(n, l, h, shininess: float = 8.0) -> tuple[np.ndarray, np.ndarray]:
    """max(0, N.L) and max(0, N.H)^s (zero where N.L <= 0), for unit N, L, H (..., 3)."""
    ndl = dot(n, l)
    diffuse = np.maximum(ndl, 0.0)
    ndh = np.maximum(dot(n, h), 0.0)
    specular = np.where(ndl > 0, ndh ** shininess, 0.0)
    return diffuse, specular


def combine(diffuse, specular, material: Material, light: Light, extra=0.0) -> np.ndarray:
    """RGB colour (..., 3) from the two terms; ``extra`` is added to the intensity (emboss).

    colour = (ka + kd diffuse + extra) albedo light + ks specular light, clamped (ambient tinted by the light).
    """
    albedo = np.asarray(material.albedo)
    lc = np.asarray(light.colour)
    intensity = material.diffuse * np.asarray(diffuse) + extra
    rgb = (material.ambient + intensity[..., None]) * albedo * lc + material.specular * np.asarray(specular)[..., None] * lc
    return clamp01(rgb)
