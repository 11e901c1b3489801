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
convention); :mod:`explorer.images` reads their texels from files. This module owns the
names: :data:`PROCEDURAL`, :data:`BUNDLED_IMAGES`, :data:`HEIGHT_NAMES`.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import ClassVar

import numpy as np

from .images import bundled_heights, read_heights
from .limits import check_heights
from .memo import ContentKeyed, array_key
from .texture import check_map, sample_bilinear, texel_centres, uv_components as _uv
from .vecmath import as_float

TWO_PI = 2.0 * np.pi
# Gradient operators for image heights: the cross-smoothing weights s of each (normalized to sum 1); every
# one differentiates with the central difference d = [-1, 0, 1] / 2 per texel (see ImageHeight).
GRADIENT_OPERATORS: dict[str, tuple[float, ...]] = {
    "central": (1.0,),
    "sobel": (1 / 4, 2 / 4, 1 / 4),
    "scharr": (3 / 16, 10 / 16, 3 / 16),
    "prewitt": (1 / 3, 1 / 3, 1 / 3),
}
GRADIENT_NAMES = tuple(GRADIENT_OPERATORS)
MAX_BLUR = 64.0  # texels: a wider gaussian than this flattens any image we ship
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

    Heights are sampled bilinearly. The gradient is, by default (``operator="central"``,
    ``blur=0``), the lecture's central difference of one texel, scaled to (u, v) units
    by the resolution: Bu ~ (B(u + 1/W, v) - B(u - 1/W, v)) W / 2 and Bv likewise with
    H, evaluated on the bilinear height at the sample point itself (so it is per-pixel,
    not a stored map; :func:`explorer.representations.offset_map` stores it).
    Approximation: O(1/W^2) truncation error for smooth heights, plus 8-bit terracing
    when the image is 8-bit.

    **Other operators** (issue 14; what normal-map tools use). The image is first
    blurred by a gaussian of ``blur`` texels (0: none), then at every texel centre

        Bu = W * sum_k s_k (B[i+k, j+1] - B[i+k, j-1]) / 2,
        Bv = -H * sum_k s_k (B[i+1, j+k] - B[i-1, j+k]) / 2      (row 0 is v = 1),

    with the cross-smoothing weights s of :data:`GRADIENT_OPERATORS` normalized to sum 1:
    Sobel [1 2 1]/4, Scharr [3 10 3]/16, Prewitt [1 1 1]/3, central [1]. So Sobel's
    kernel [1 2 1] x [-1 0 1] (8 differences' worth of weight, each across 2 texels) is
    divided by 8 and multiplied by the texel count per unit, W: every operator returns
    the same dB/du for a linear ramp, exactly. These maps of derivatives are then
    sampled bilinearly at the point (for the central difference this is the same
    number as the per-pixel formula above: the difference of two bilinear lookups one
    texel apart is the bilinear blend of the texel-centre differences).

    Order of accuracy: on B = sin(w u) sin(w v) sampled at spacing h = 1/W, the central
    difference returns Bu times sin(w h)/(w h) ~ 1 - (wh)^2/6, and the cross smoothing
    multiplies by its transfer s(wh): Sobel (1 + cos wh)/2 ~ 1 - (wh)^2/4, Scharr
    (10 + 6 cos wh)/16 ~ 1 - 3(wh)^2/16, Prewitt (1 + 2 cos wh)/3 ~ 1 - (wh)^2/3. Every
    operator is second order; at texel centres the relative error constants are 1/6,
    0.354, 0.417 and 0.5 (central, Scharr, Sobel, Prewitt); the bilinear blend between
    centres adds the same O(h^2) for all. The smoothing pays off on noise: white noise
    of deviation sigma per texel gives Bu noise of sigma W / sqrt(2) times
    sqrt(sum s_k^2): 1 (central), 0.68 (Scharr), 0.61 (Sobel), 0.58 (Prewitt). A blur
    of sigma_b texels multiplies the wave's derivative by exp(-(w h sigma_b)^2 / 2):
    the detail it costs. The heights themselves (``height``) are never blurred: the
    operator and the blur are how Bu, Bv are *estimated*.

    Parameters
    ----------
    values : ndarray, shape (H, W)
        Heights, row 0 at v = 1. Must be finite and non-empty.
    wrap : (bool, bool)
        Wrap (periodic) or clamp per direction (u, v); the operators and the blur read
        across the border the same way (scipy's ``wrap`` or ``nearest`` mode).
    label : str
        Where the map came from, for display.
    operator : str
        ``central``, ``sobel``, ``scharr`` or ``prewitt``.
    blur : float
        Standard deviation of the gaussian applied before the operator, in texels.
    """

    values: np.ndarray
    wrap: tuple[bool, bool] = (True, True)
    label: str = "image"
    operator: str = "central"
    blur: float = 0.0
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
        check_gradient(self.operator, self.blur)
        object.__setattr__(self, "blur", float(self.blur))

    def _content(self) -> tuple:
        return (self.label, self.wrap, self.operator, self.blur, array_key(self.values))

    @property
    def resolution(self) -> tuple[int, int]:
        """(W, H) in texels."""
        return self.values.shape[1], self.values.shape[0]

    @property
    def filtered(self) -> bool:
        """Whether the gradient comes from :attr:`derivative_maps` (any operator but the plain central difference)."""
        return self.operator != "central" or self.blur > 0

    def with_gradient(self, operator: str = "central", blur: float = 0.0) -> "ImageHeight":
        """The same texels with another gradient operator and blur (the heights are unchanged)."""
        if (operator, float(blur)) == (self.operator, self.blur):
            return self
        return dataclasses.replace(self, operator=operator, blur=float(blur))

    @cached_property
    def derivative_maps(self) -> tuple[np.ndarray, np.ndarray]:
        """(Bu, Bv) at the texel centres by :attr:`operator` after :attr:`blur`, each (H, W) float64, read-only."""
        bu, bv = derivative_maps(np.asarray(self.values, dtype=np.float64), self.operator, self.blur, self.wrap)
        bu.setflags(write=False)
        bv.setflags(write=False)
        return bu, bv

    @cached_property
    def derivative_pyramid(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Mip levels of (Bu, Bv): level 0 the texel-centre derivative maps (:attr:`derivative_maps`, which for
        the central difference equal the per-pixel formula at texel centres), each next level the 2 x 2 box
        average of the one before, while both sides are even (a GPU's mip chain of the offset map)."""
        levels = [self.derivative_maps]
        bu, bv = levels[0]
        while bu.shape[0] % 2 == 0 and bu.shape[1] % 2 == 0 and min(bu.shape) >= 2:
            h, w = bu.shape
            bu = bu.reshape(h // 2, 2, w // 2, 2).mean(axis=(1, 3))
            bv = bv.reshape(h // 2, 2, w // 2, 2).mean(axis=(1, 3))
            bu.setflags(write=False)
            bv.setflags(write=False)
            levels.append((bu, bv))
        return levels

    def gradient_lod(self, uv, lod, sample=None) -> tuple[np.ndarray, np.ndarray]:
        """(Bu, Bv) at ``uv`` (P, 2) read trilinearly from :attr:`derivative_pyramid` at level ``lod`` (P,).

        Level l has texels 2^l wide; ``lod`` is clamped to [0, top]; the two levels around it
        are read bilinearly and blended linearly (weights max(0, 1 - |lod - l|)), as GPUs do.
        Approximation: the box pyramid averages the slopes, so it flattens detail finer than
        the footprint (which is the point) and is isotropic (one level for both directions).
        ``sample(values, uv)`` reads one level bilinearly (default :func:`sample_bilinear` with
        this image's wrap; the renderer passes its compiled twin).
        """
        if sample is None:
            def sample(values, at):
                return sample_bilinear(values, at, self.wrap)
        uv = as_float(uv)
        levels = self.derivative_pyramid
        lod = np.clip(np.asarray(lod, dtype=np.float64), 0.0, len(levels) - 1)
        bu, bv = np.zeros(lod.shape), np.zeros(lod.shape)
        for level, (mu, mv) in enumerate(levels):
            w = np.maximum(0.0, 1.0 - np.abs(lod - level))
            sel = np.flatnonzero(w > 0)
            if len(sel):
                bu[sel] += w[sel] * sample(mu, uv[sel])
                bv[sel] += w[sel] * sample(mv, uv[sel])
        return bu.astype(uv.dtype, copy=False), bv.astype(uv.dtype, copy=False)

    def height(self, uv):
        return sample_bilinear(self.values, uv, self.wrap)

    def gradient(self, uv):
        uv = as_float(uv)
        if self.filtered:
            bu, bv = self.derivative_maps
            return (sample_bilinear(bu, uv, self.wrap).astype(uv.dtype, copy=False),
                    sample_bilinear(bv, uv, self.wrap).astype(uv.dtype, copy=False))
        w, h = self.resolution
        du = np.array([1.0 / w, 0.0], dtype=uv.dtype)
        dv = np.array([0.0, 1.0 / h], dtype=uv.dtype)
        bu = (self.height(uv + du) - self.height(uv - du)) * (w / 2.0)
        bv = (self.height(uv + dv) - self.height(uv - dv)) * (h / 2.0)
        return bu, bv


def check_gradient(operator: str, blur: float) -> None:
    """Refuse an unknown operator or a blur outside [0, MAX_BLUR] texels (one clear message)."""
    if operator not in GRADIENT_OPERATORS:
        raise ValueError(f"unknown gradient operator {operator!r}; choose one of {', '.join(GRADIENT_NAMES)}")
    if isinstance(blur, bool) or not isinstance(blur, (int, float, np.floating, np.integer)) \
            or not (np.isfinite(blur) and 0 <= blur <= MAX_BLUR):
        raise ValueError(f"blur must be a number of texels in 0..{MAX_BLUR:g}, got {blur}")


def derivative_maps(values: np.ndarray, operator: str = "central", blur: float = 0.0, wrap=(True, True)):
    """(Bu, Bv) in (u, v) units at the texel centres of a (H, W) height image (formula: :class:`ImageHeight`).

    Separable: the gaussian (``blur`` texels, scipy.ndimage), then the cross smoothing
    s across and the central difference [-1, 0, 1] / 2 along each direction, scaled by
    W (columns per unit u) and -H (rows run against v). Borders wrap or clamp per
    direction as ``wrap`` says. Returns two float64 (H, W) arrays.
    """
    from scipy import ndimage

    check_gradient(operator, blur)
    img = np.asarray(values, dtype=np.float64)
    h, w = img.shape
    mode_u, mode_v = ("wrap" if wrap[0] else "nearest"), ("wrap" if wrap[1] else "nearest")
    if blur > 0:
        img = ndimage.gaussian_filter(img, sigma=float(blur), mode=(mode_v, mode_u))
    s = np.asarray(GRADIENT_OPERATORS[operator])
    d = np.array([-0.5, 0.0, 0.5])
    across_v = ndimage.correlate1d(img, s, axis=0, mode=mode_v) if len(s) > 1 else img
    bu = ndimage.correlate1d(across_v, d, axis=1, mode=mode_u) * w
    across_u = ndimage.correlate1d(img, s, axis=1, mode=mode_u) if len(s) > 1 else img
    bv = ndimage.correlate1d(across_u, d, axis=0, mode=mode_v) * (-h)
    return bu, bv


def rasterize_height(field_: HeightField, width: int, height: int | None = None, wrap=(True, True)) -> ImageHeight:
    """Sample a field at the texel centres of a W x H image (row 0 at v = 1)."""
    height = width if height is None else height
    if width < 1 or height < 1:
        raise ValueError(f"map size must be at least 1x1, got {width}x{height}")
    vals = field_.height(texel_centres(width, height))
    return ImageHeight(vals, wrap=wrap, label=f"{getattr(field_, 'name', 'field')}@{width}x{height}")


def load_image_height(path, wrap=(True, True)) -> ImageHeight:
    """A PNG or TIFF file as a height field (its texels read by :func:`explorer.images.read_heights`).

    Raises
    ------
    ValueError
        If the file is missing, unreadable, empty or holds NaN/inf.
    """
    return ImageHeight(read_heights(path), wrap=wrap, label=Path(path).name)


def bundled_height(name: str, wrap=(True, True)) -> ImageHeight:
    """One of scikit-image's bundled textures (brick, gravel, grass) as a height field
    (:func:`explorer.images.bundled_heights`)."""
    if name not in BUNDLED_IMAGES:
        raise ValueError(f"unknown bundled image {name!r}; choose one of {', '.join(BUNDLED_IMAGES)}")
    return ImageHeight(bundled_heights(name), wrap=wrap, label=name)


PROCEDURAL: dict[str, type[HeightField]] = {c.name: c for c in (Waves, Ripples, Dimples, Constant)}
HEIGHT_NAMES = (*BUNDLED_IMAGES, *PROCEDURAL)


def has_frequency(name: str) -> bool:
    """Whether the height ``name`` is a procedural field with a frequency ``k`` (waves, ripples, dimples)."""
    cls = PROCEDURAL.get(name)
    return cls is not None and "k" in cls.__dataclass_fields__


def make_height(spec: str, k: int | None = None) -> HeightField:
    """A height field from a name (brick, gravel, grass, waves, ripples, dimples, constant) or a file path.

    ``k`` sets the frequency of the procedural fields that have one.
    """
    if spec in PROCEDURAL:
        cls = PROCEDURAL[spec]
        if k is not None and has_frequency(spec):
            if not (isinstance(k, (int, np.integer)) and 0 < k <= 4096):
                raise ValueError(f"frequency k must be an integer in 1..4096, got {k}")
            return cls(k=int(k))
        return cls()
    if spec in BUNDLED_IMAGES:
        return bundled_height(spec)
    if spec.lower().endswith(IMAGE_SUFFIXES) or Path(spec).exists():
        return load_image_height(spec)
    raise ValueError(f"unknown height {spec!r}; choose one of {', '.join(HEIGHT_NAMES)}, or give an image file")
