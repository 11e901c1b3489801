"""Height fields B(u, v): procedural ones with analytic derivatives, and images.

Slide "Surface Displacement": bumps are small deviations along the normal,
X' = X + B N, with B a 2D function over the surface's (u, v). Slide "Bump Mapping
Representation": a height field can be stored as an image and its derivatives
Bu, Bv obtained by central differences.

Every field answers two questions for ``uv`` of shape ``(..., 2)``:
``height(uv) -> (...)`` and ``gradient(uv) -> (Bu, Bv)``, derivatives in (u, v)
units. Heights are dimensionless (roughly in [-1, 1] or [0, 1]); the amplitude
that turns them into a length is applied by the technique.

Image convention (owned by :func:`texel_coords`): image row 0 is v = 1, column 0 is
u = 0, and texel centres sit at u = (i + 1/2)/W, v = 1 - (j + 1/2)/H, so an image
appears upright on the plane seen from +z with +y up (as ``pv.Texture`` does).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import numpy as np

from .memo import ContentKeyed, array_key
from .vecmath import as_float

TWO_PI = 2.0 * np.pi
MAX_TEXELS = 64 * 1024 * 1024  # refuse maps beyond 64 Mtexel (0.5 GiB as float64)


class HeightField:
    """Protocol of a height field. Subclasses set ``name`` and implement both maps."""

    name: ClassVar[str] = "height"

    def height(self, uv) -> np.ndarray:
        """B(u, v), shape (...)."""
        raise NotImplementedError

    def gradient(self, uv) -> tuple[np.ndarray, np.ndarray]:
        """(Bu, Bv) = (dB/du, dB/dv) in (u, v) units, each shape (...)."""
        raise NotImplementedError


def _uv(uv):
    uv = as_float(uv)
    if uv.shape[-1] != 2:
        raise ValueError(f"uv must have a last axis of length 2, got shape {uv.shape}")
    return uv[..., 0], uv[..., 1]


@dataclass(frozen=True)
class Constant(HeightField):
    """B = c everywhere. Blinn's N' ignores it (only derivatives enter)."""

    value: float = 0.5
    name: ClassVar[str] = "constant"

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


def texel_coords(uv, width: int, height: int):
    """Continuous texel coordinates (x, y) of ``uv``; the image-row convention lives here.

    x = u W - 1/2 counts columns from the left, y = (1 - v) H - 1/2 counts rows from
    the top, so integer (x, y) are texel centres and row 0 is v = 1.
    """
    u, v = _uv(uv)
    return u * width - 0.5, (1.0 - v) * height - 0.5


def texel_centres(width: int, height: int, dtype=np.float64) -> np.ndarray:
    """The (u, v) of every texel centre, shape (height, width, 2), row 0 at the top (v near 1)."""
    u = (np.arange(width, dtype=dtype) + 0.5) / width
    v = 1.0 - (np.arange(height, dtype=dtype) + 0.5) / height
    uu, vv = np.meshgrid(u, v)
    return np.stack((uu, vv), axis=-1)


def _index(i, n, wrap):
    return np.mod(i, n) if wrap else np.clip(i, 0, n - 1)


@dataclass(frozen=True)
class Stencil:
    """Where bilinear lookups at a set of (u, v) read a W x H image.

    Attributes
    ----------
    index : (4, ...) intp
        Flat texel indices (row * W + column) of the four neighbours of each point.
    weight : (4, ...) float
        Their bilinear weights, summing to 1.
    width, height : int
    wrap : (bool, bool)
    """

    index: np.ndarray
    weight: np.ndarray
    width: int
    height: int
    wrap: tuple[bool, bool] = (True, True)


def bilinear_stencil(uv, width: int, height: int, wrap=(True, True)) -> Stencil:
    """The four texels and weights a bilinear lookup at ``uv`` reads (wrap or clamp per direction).

    Computing it once and applying it to many images of the same size (a normal map
    re-baked for each amplitude) skips the index arithmetic.
    """
    uv = as_float(uv)
    x, y = texel_coords(uv, width, height)
    x0 = np.floor(x)
    y0 = np.floor(y)
    fx = x - x0
    fy = y - y0
    x0 = x0.astype(np.intp)
    y0 = y0.astype(np.intp)
    xa, xb = _index(x0, width, wrap[0]), _index(x0 + 1, width, wrap[0])
    ya, yb = _index(y0, height, wrap[1]), _index(y0 + 1, height, wrap[1])
    index = np.stack((ya * width + xa, ya * width + xb, yb * width + xa, yb * width + xb))
    weight = np.stack(((1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy))
    return Stencil(index, weight, width, height, (bool(wrap[0]), bool(wrap[1])))


def apply_stencil(stencil: Stencil, image) -> np.ndarray:
    """Bilinear samples of ``image`` (H, W) or (H, W, C) at the stencil's points: (...) or (..., C)."""
    img = np.asarray(image)
    h, w = img.shape[:2]
    if (w, h) != (stencil.width, stencil.height):
        raise ValueError(f"stencil for {stencil.width}x{stencil.height} applied to a {w}x{h} image")
    flat = img.reshape((h * w,) + img.shape[2:])
    wt = stencil.weight if img.ndim == 2 else stencil.weight[..., None]
    out = wt[0] * flat[stencil.index[0]]
    for k in range(1, 4):
        out += wt[k] * flat[stencil.index[k]]
    return out.astype(img.dtype, copy=False) if img.dtype.kind == "f" else out


def sample_bilinear(image, uv, wrap=(True, True)) -> np.ndarray:
    """Bilinear lookup of an image at (u, v), with wrap or clamp at the borders.

    Parameters
    ----------
    image : ndarray, shape (H, W) or (H, W, C)
        Row 0 is v = 1 (see :func:`texel_coords`).
    uv : array_like, shape (..., 2)
    wrap : (bool, bool)
        Per direction (u, v): wrap around (periodic) or clamp to the edge texel.

    Returns
    -------
    ndarray, shape (...) or (..., C)
    """
    img = np.asarray(image)
    return apply_stencil(bilinear_stencil(uv, img.shape[1], img.shape[0], wrap), img)


def check_map(values, what="height map") -> np.ndarray:
    """Validate a 2D map: non-empty, at most :data:`MAX_TEXELS`, every value finite.

    Raises
    ------
    ValueError
        Naming the problem (empty, too large, NaN or inf with their count).
    """
    a = np.asarray(values)
    if a.ndim < 2 or a.shape[0] == 0 or a.shape[1] == 0:
        raise ValueError(f"{what} is empty or not 2D (shape {a.shape})")
    if a.shape[0] * a.shape[1] > MAX_TEXELS:
        raise ValueError(f"{what} of {a.shape[1]}x{a.shape[0]} texels exceeds the limit of {MAX_TEXELS} texels")
    if a.dtype.kind == "f":
        bad = ~np.isfinite(a)
        if bad.any():
            n_nan = int(np.isnan(a).sum())
            n_inf = int(bad.sum()) - n_nan
            parts = [f"{n} {kind}" for n, kind in ((n_nan, "NaN"), (n_inf, "infinite")) if n]
            raise ValueError(f"{what} contains {' and '.join(parts)} value(s)")
    return a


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


def to_gray(img) -> np.ndarray:
    """Heights in [0, 1] from an image: grayscale as is, RGB(A) by luminance.

    8- and 16-bit integers are scaled by their maximum (255, 65535); floats are
    taken as they are. The luminance weights are Rec. 709 (scikit-image's rgb2gray).
    """
    a = np.asarray(img)
    if a.dtype == np.uint8:
        a = a.astype(np.float64) / 255.0
    elif a.dtype == np.uint16:
        a = a.astype(np.float64) / 65535.0
    elif a.dtype.kind in "iu":
        a = a.astype(np.float64) / float(np.iinfo(a.dtype).max)
    elif a.dtype.kind == "b":
        a = a.astype(np.float64)
    elif a.dtype.kind != "f":
        raise ValueError(f"unsupported image dtype {a.dtype}")
    if a.ndim == 3:
        if a.shape[2] == 4:
            a = a[..., :3]  # alpha is not height
        if a.shape[2] == 3:
            a = a[..., 0] * 0.2125 + a[..., 1] * 0.7154 + a[..., 2] * 0.0721
        elif a.shape[2] == 1:
            a = a[..., 0]
        elif a.shape[2] == 2:  # gray + alpha
            a = a[..., 0]
        else:
            raise ValueError(f"unsupported image shape {a.shape}")
    if a.ndim != 2:
        raise ValueError(f"an image must be 2D or 2D with channels, got shape {a.shape}")
    return a


def load_image_height(path, wrap=(True, True)) -> ImageHeight:
    """Read a PNG or TIFF (through scikit-image) as a height field.

    Raises
    ------
    ValueError
        If the file is missing, unreadable, empty or holds NaN/inf.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"height image {str(p)!r} does not exist")
    try:
        from skimage import io

        img = io.imread(str(p))
    except Exception as exc:  # corrupt or unknown format: one clear line, not a traceback
        raise ValueError(f"cannot read height image {str(p)!r}: {type(exc).__name__}: {exc}".splitlines()[0]) from None
    if img is None or np.asarray(img).size == 0:
        raise ValueError(f"height image {str(p)!r} is empty")
    gray = to_gray(img)
    check_map(gray, what=f"height image {p.name}")
    return ImageHeight(gray, wrap=wrap, label=p.name)


BUNDLED_IMAGES = ("brick", "gravel", "grass")


# Bundled photographs whose luminance reads the wrong way round as height: the brick
# photo's mortar is light, so its luminance is inverted to set the bricks proud of it.
_INVERTED = ("brick",)


def bundled_height(name: str, wrap=(True, True)) -> ImageHeight:
    """One of scikit-image's bundled textures (brick, gravel, grass) as heights in [0, 1].

    Heights are the photo's luminance, inverted for brick (see ``_INVERTED``).
    """
    if name not in BUNDLED_IMAGES:
        raise ValueError(f"unknown bundled image {name!r}; choose one of {', '.join(BUNDLED_IMAGES)}")
    from skimage import data

    gray = to_gray(getattr(data, name)())
    return ImageHeight(1.0 - gray if name in _INVERTED else gray, wrap=wrap, label=name)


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
    if spec in BUNDLED_IMAGES:
        return bundled_height(spec)
    if any(spec.lower().endswith(ext) for ext in (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")) or Path(spec).exists():
        return load_image_height(spec)
    raise ValueError(f"unknown height {spec!r}; choose one of {', '.join(HEIGHT_NAMES)}, or give an image file")
