"""Height fields B(u, v): procedural ones with analytic derivatives, and images.

Slide "Surface Displacement": bumps are small deviations along the normal,
X' = X + B N, with B a 2D function over the surface's (u, v). Slide "Bump Mapping
Representation": a height field can be stored as an image and its derivatives
Bu, Bv obtained by central differences.

Every field answers two questions for ``uv`` of shape ``(..., 2)``:
``height(uv) -> (...)`` and ``gradient(uv) -> (Bu, Bv)``, derivatives in (u, v)
units. Heights are dimensionless (roughly in [-1, 1] or [0, 1]); the amplitude
that turns them into a length is applied by the technique.

Image heights are sampled with :mod:`explorer.texture` (which owns the image-row
convention) and read from files by :mod:`explorer.images`. This module owns the
names: :data:`PROCEDURAL`, :data:`BUNDLED_IMAGES`, :data:`HEIGHT_NAMES`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from .limits import check_heights
from .memo import ContentKeyed, array_key
from .texture import check_map, sample_bilinear, texel_centres, uv_components as _uv
from .vecmath import as_float

TWO_PI = 2.0 * np.pi
BUNDLED_IMAGES = ("brick", "gravel", "grass")
IMAGE_SUFFIXES = (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")


class HeightField:
    """Protocol of a height field. Subclasses set ``name`` and implement both maps."""

    name: ClassVar[str] = "height"

    def height(self, uv) -> np.ndarray:
        """B(u, v), shape (...)."""
        raise NotImplementedError

    def gradient(self, uv) -> tuple[np.ndarray, np.ndarray]:
        """(Bu, Bv) = (dB/du, dB/dv) in (u, v) units, each shape (...)."""
        raise NotImplementedError





@dataclass(frozen=True)
class Constant(HeightField):
    """B = c everywhere. Blinn's N' ignores it (only derivatives enter)."""

    value: float = 0.5
    name: ClassVar[str] = "constant"

    def __post_init__(self):
        check_heights(np.array([self.value], dtype=np.float64), "constant height")

    def height(self, uv):
        u, _ = _uv(uv)
        return np.full_like(u, self.value)

    def gradient(self, uv):
        u, _ = _uv(uv)
        return np.zeros_like(u), np.zeros_like(u)


@dataclass(frozen=True)
class Waves(HeightField):
    """B = sin(2 pi k u) sin(2 pi k v): an egg-crate of k x k bumps, periodic in u and v."""

    k: int = 4
    name: ClassVar[str] = "waves"

    def height(self, uv):
        u, v = _uv(uv)
        w = TWO_PI * self.k
        return np.sin(w * u) * np.sin(w * v)

    def gradient(self, uv):
        u, v = _uv(uv)
        w = TWO_PI * self.k
        su, cu, sv, cv = np.sin(w * u), np.cos(w * u), np.sin(w * v), np.cos(w * v)
        return w * cu * sv, w * su * cv


@dataclass(frozen=True)
class Ripples(HeightField):
    """Concentric ripples around (1/2, 1/2): B = cos(2 pi k rho), rho the distance.

    Smooth at the centre: dB/du = -(2 pi k)^2 sinc(2 k rho) (u - 1/2), with numpy's
    normalized sinc, has no 0/0 there.
    """

    k: int = 6
    name: ClassVar[str] = "ripples"

    def height(self, uv):
        u, v = _uv(uv)
        rho = np.hypot(u - 0.5, v - 0.5)
        return np.cos(TWO_PI * self.k * rho)

    def gradient(self, uv):
        u, v = _uv(uv)
        rho = np.hypot(u - 0.5, v - 0.5)
        g = -((TWO_PI * self.k) ** 2) * np.sinc(2 * self.k * rho)
        return g * (u - 0.5), g * (v - 0.5)


@dataclass(frozen=True)
class Dimples(HeightField):
    """A k x k grid of round dimples, B = -(1 + cos(pi r / R)) / 2 inside radius R.

    ``radius`` is R in cell units (a cell is 1/k wide). The profile is C1: height and
    slope vanish at r = R, so the field is smooth across cells and periodic.
    """

    k: int = 5
    radius: float = 0.4
    name: ClassVar[str] = "dimples"

    def _local(self, uv):
        u, v = _uv(uv)
        fu = np.mod(self.k * u, 1.0) - 0.5
        fv = np.mod(self.k * v, 1.0) - 0.5
        return fu, fv, np.hypot(fu, fv)

    def height(self, uv):
        fu, fv, r = self._local(uv)
        inside = r < self.radius
        return np.where(inside, -0.5 * (1 + np.cos(np.pi * r / self.radius)), 0.0)

    def gradient(self, uv):
        fu, fv, r = self._local(uv)
        R = self.radius
        inside = r < R
        # dB/dr = (pi/2R) sin(pi r/R); dr/du = k fu / r; sin(pi r/R)/r = (pi/R) sinc(r/R).
        g = np.where(inside, 0.5 * (np.pi / R) ** 2 * np.sinc(r / R) * self.k, 0.0)
        return g * fu, g * fv



# ----------------------------------------------------------------------------- images



@dataclass(frozen=True, eq=False)
class ImageHeight(ContentKeyed, HeightField):
    """A height field stored as an image of texels (slide "Bump Mapping Representation").

    Heights are sampled bilinearly. The gradient is the lecture's central difference
    of one texel, scaled to (u, v) units by the resolution:
    Bu ~ (B(u + 1/W, v) - B(u - 1/W, v)) W / 2 and Bv likewise with H, evaluated on the
    bilinear height at the sample point itself (so it is per-pixel, not a stored map;
    :func:`explorer.representations.offset_map` stores it).

    Approximation: O(1/W^2) truncation error for smooth heights, plus 8-bit terracing
    when the image is 8-bit.

    Parameters
    ----------
    values : ndarray, shape (H, W)
        Heights, row 0 at v = 1. Must be finite and non-empty.
    wrap : (bool, bool)
        Wrap (periodic) or clamp per direction (u, v).
    label : str
        Where the map came from, for display.
    """

    values: np.ndarray
    wrap: tuple[bool, bool] = (True, True)
    label: str = "image"
    name: ClassVar[str] = "image"

    def __post_init__(self):
        raw = check_map(self.values)
        check_heights(raw, "height map")
        vals = np.array(raw, dtype=np.float32 if raw.dtype == np.float32 else np.float64)
        if vals.ndim != 2:
            raise ValueError(f"height map must be 2D, got shape {vals.shape}")
        vals.setflags(write=False)
        object.__setattr__(self, "values", vals)
        object.__setattr__(self, "wrap", (bool(self.wrap[0]), bool(self.wrap[1])))

    def _content(self) -> tuple:
        return (self.label, self.wrap, array_key(self.values))

    @property
    def resolution(self) -> tuple[int, int]:
        """(W, H) in texels."""
        return self.values.shape[1], self.values.shape[0]

    def height(self, uv):
        return sample_bilinear(self.values, uv, self.wrap)

    def gradient(self, uv):
        uv = as_float(uv)
        w, h = self.resolution
        du = np.array([1.0 / w, 0.0], dtype=uv.dtype)
        dv = np.array([0.0, 1.0 / h], dtype=uv.dtype)
        bu = (self.height(uv + du) - self.height(uv - du)) * (w / 2.0)
        bv = (self.height(uv + dv) - self.height(uv - dv)) * (h / 2.0)
        return bu, bv


def rasterize_height(field_: HeightField, width: int, height: int | None = None, wrap=(True, True)) -> ImageHeight:
    """Sample a field at the texel centres of a W x H image (row 0 at v = 1)."""
    height = width if height is None else height
    if width < 1 or height < 1:
        raise ValueError(f"map size must be at least 1x1, got {width}x{height}")
    vals = field_.height(texel_centres(width, height))
    return ImageHeight(vals, wrap=wrap, label=f"{getattr(field_, 'name', 'field')}@{width}x{height}")


PROCEDURAL: dict[str, type[HeightField]] = {c.name: c for c in (Waves, Ripples, Dimples, Constant)}
HEIGHT_NAMES = (*BUNDLED_IMAGES, *PROCEDURAL)


def make_height(spec: str, k: int | None = None) -> HeightField:
    """A height field from a name (brick, gravel, grass, waves, ripples, dimples, constant) or a file path.

    ``k`` sets the frequency of the procedural fields that have one.
    """
    if spec in PROCEDURAL:
        cls = PROCEDURAL[spec]
        if k is not None and "k" in cls.__dataclass_fields__:
            if not (isinstance(k, (int, np.integer)) and 0 < k <= 4096):
                raise ValueError(f"frequency k must be an integer in 1..4096, got {k}")
            return cls(k=int(k))
        return cls()
    from .images import bundled_height, load_image_height

    if spec in BUNDLED_IMAGES:
        return bundled_height(spec)
    if spec.lower().endswith(IMAGE_SUFFIXES) or Path(spec).exists():
        return load_image_height(spec)
    raise ValueError(f"unknown height {spec!r}; choose one of {', '.join(HEIGHT_NAMES)}, or give an image file")
