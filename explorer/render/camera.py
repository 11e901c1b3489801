"""A look-at camera, perspective or orthographic, with the same conventions as VTK's.

The camera looks from ``eye`` at ``target`` with ``up`` as the view-up hint;
``fov_deg`` is the *vertical* field of view (VTK's ViewAngle) and ``ortho_height``
the height of the view in world units for an orthographic camera (twice VTK's
ParallelScale). Pixel (0, 0) is the top-left corner of the image; pixel centres sit
at half-integers; image x grows to the right, y downwards.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property, lru_cache

import numpy as np

from ..vecmath import cross, normalize


@dataclass(frozen=True)
class Camera:
    """Look-at camera.

    Attributes
    ----------
    eye, target, up : (float, float, float)
    fov_deg : float
        Vertical field of view of a perspective camera, degrees.
    orthographic : bool
    ortho_height : float
        World-space height of an orthographic view.
    """

    eye: tuple[float, float, float] = (2.6, -3.6, 2.4)
    target: tuple[float, float, float] = (0.0, 0.0, 0.0)
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    fov_deg: float = 30.0
    orthographic: bool = False
    ortho_height: float = 2.0

    def __post_init__(self):
        for name in ("eye", "target", "up"):
            v = np.asarray(getattr(self, name), dtype=np.float64)
            if v.shape != (3,) or not np.all(np.isfinite(v)):
                raise ValueError(f"camera {name} must be 3 finite numbers, got {getattr(self, name)}")
            object.__setattr__(self, name, tuple(float(x) for x in v))
        with np.errstate(over="ignore"):
            f = np.subtract(self.target, self.eye)
        if not np.all(np.isfinite(f)):
            raise ValueError("camera eye and target are too far apart to represent their difference")
        if not np.any(f != 0):
            raise ValueError("camera eye and target coincide")
        if not np.any(np.asarray(self.up) != 0):
            raise ValueError("camera up vector has zero length")
        # on unit vectors (normalize scales safely), so a far eye or a huge up cannot overflow
        if np.linalg.norm(cross(normalize(f), normalize(np.asarray(self.up)))) < 1e-12:
            raise ValueError("camera up is parallel to the viewing direction")
        if not (0 < self.fov_deg < 179 and self.ortho_height > 0):
            raise ValueError("camera fov must be in (0, 179) degrees and ortho height positive")

    def basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(right, true_up, forward), orthonormal, in world space (read-only; computed once per camera)."""
        return self._basis

    @cached_property
    def _basis(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        f = normalize(np.subtract(self.target, self.eye))
        r = normalize(cross(f, np.asarray(self.up, dtype=np.float64)))
        out = (r, cross(r, f), f)
        for a in out:
            a.setflags(write=False)
        return out

    def project(self, points, width: int, height: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """World points (..., 3) -> pixel x, pixel y and view depth (each (...)).

        Depth is the distance along the viewing direction (positive in front).
        """
        r, u, f = self.basis()
        d = np.asarray(points, dtype=np.float64) - np.asarray(self.eye)
        # dot products written out, summed left to right: the compiled twin
        # (raster_kernels.project) gets the same bits, which a BLAS ``d @ r`` would not promise
        dx, dy, dz = d[..., 0], d[..., 1], d[..., 2]
        x = dx * r[0] + dy * r[1] + dz * r[2]
        y = dx * u[0] + dy * u[1] + dz * u[2]
        z = dx * f[0] + dy * f[1] + dz * f[2]
        sx, sy = self.screen_scale(width, height)
        if self.orthographic:
            nx, ny = x / sx, y / sy
        else:
            zs = np.where(z > 1e-9, z, 1e-9)
            nx, ny = x / (zs * sx), y / (zs * sy)
        return (nx + 1) * 0.5 * width, (1 - ny) * 0.5 * height, z

    def screen_scale(self, width: int, height: int) -> tuple[float, float]:
        """The view-space x and y (divided by depth for a perspective camera) at the image's right and top edges."""
        aspect = width / height
        if self.orthographic:
            half = self.ortho_height / 2
            return half * aspect, half
        t = float(np.tan(np.radians(self.fov_deg) / 2))
        return t * aspect, t

    def view_vectors(self, points) -> np.ndarray:
        """Unit vectors V from surface points (..., 3) towards the eye."""
        points = np.asarray(points)
        if self.orthographic:
            return np.broadcast_to(-self.basis()[2], points.shape)
        return normalize(np.asarray(self.eye) - points)


CYLINDER_TOP_TILT_DEG = 35.0
"""How far the cylinder's ``top`` camera leans off the z axis (into the tube and onto its wall)."""


@lru_cache(maxsize=64)
def preset_camera(name: str, surface_name: str, scale: float = 1.0) -> Camera:
    """Named cameras: ``default`` (a three-quarter view), ``top`` (orthographic from +z), ``front``.

    For the plane every preset looks at the square's centre (1/2, 1/2, 0); ``top``
    shows exactly the unit square, +y up. The open cylinder's ``top`` is tilted
    :data:`CYLINDER_TOP_TILT_DEG` off its axis towards -y: seen exactly along the axis its
    wall is edge-on and the picture would be empty.
    """
    if surface_name == "plane":
        c = (0.5, 0.5, 0.0)
        presets = {
            "top": Camera(eye=(0.5, 0.5, 3.0), target=c, up=(0, 1, 0), orthographic=True, ortho_height=1.0),
            "default": Camera(eye=(0.5, -1.0, 1.6), target=(0.5, 0.45, 0.0), up=(0, 0, 1), fov_deg=35),
            "front": Camera(eye=(0.5, -2.0, 0.5), target=c, up=(0, 0, 1), fov_deg=30),
        }
    else:
        s = scale
        presets = {
            "top": Camera(eye=(0, 0, 5 * s), target=(0, 0, 0), up=(0, 1, 0), orthographic=True, ortho_height=2.3 * s),
            "default": Camera(eye=(2.4 * s, -3.6 * s, 2.2 * s), target=(0, 0, 0), up=(0, 0, 1), fov_deg=30),
            "front": Camera(eye=(0, -4.8 * s, 0.0), target=(0, 0, 0), up=(0, 0, 1), fov_deg=30),
        }
    if surface_name == "cylinder":
        t = np.radians(CYLINDER_TOP_TILT_DEG)
        presets["top"] = Camera(eye=(0, -5 * s * np.sin(t), 5 * s * np.cos(t)), target=(0, 0, 0), up=(0, 1, 0),
                                orthographic=True, ortho_height=2.3 * s)
    if name not in presets:
        raise ValueError(f"unknown camera preset {name!r}; choose one of {', '.join(presets)}")
    return presets[name]


CAMERA_PRESETS = ("default", "top", "front")
