"""Texture sampling: texel coordinates, bilinear stencils and multi-channel texture maps.

Slide "Bump Mapping Representation": a bump stored as an image (a height field, an
offset-vector map, a normal map, a quaternion map) is read back at each point's
(u, v) by bilinear interpolation of the four nearest texels. This module owns the
image-row convention and the lookups; what the texels mean is said by their users
(:mod:`explorer.heights`, :mod:`explorer.representations`).

Image convention (owned by :func:`texel_coords`): image row 0 is v = 1, column 0 is
u = 0, and texel centres sit at u = (i + 1/2)/W, v = 1 - (j + 1/2)/H, so an image
appears upright on the plane seen from +z with +y up (as ``pv.Texture`` does).
"""

from __future__ import annotations

from dataclasses import InitVar, dataclass

import numpy as np

from .memo import ContentKeyed, array_key
from .vecmath import as_float

MAX_TEXELS = 64 * 1024 * 1024  # refuse maps beyond 64 Mtexel (0.5 GiB as float64)


def uv_components(uv):
    """(u, v) of points ``uv`` (..., 2) as two float arrays (...)."""
    uv = as_float(uv)
    if uv.shape[-1] != 2:
        raise ValueError(f"uv must have a last axis of length 2, got shape {uv.shape}")
    return uv[..., 0], uv[..., 1]


def texel_coords(uv, width: int, height: int):
    """Continuous texel coordinates (x, y) of ``uv``; the image-row convention lives here.

    x = u W - 1/2 counts columns from the left, y = (1 - v) H - 1/2 counts rows from
    the top, so integer (x, y) are texel centres and row 0 is v = 1.
    """
    u, v = uv_components(uv)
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
    if a.dtype.kind != "f":
        return a
    # A finite sum is a sum of finite values (NaN and inf propagate): one pass, no temporary;
    # only a sum that is not finite (a bad value, or finite values overflowing) is looked into.
    with np.errstate(over="ignore", invalid="ignore"):
        if np.isfinite(a.sum(dtype=np.float64)):
            return a
    bad = ~np.isfinite(a)
    if bad.any():
        n_nan = int(np.isnan(a).sum())
        n_inf = int(bad.sum()) - n_nan
        parts = [f"{n} {kind}" for n, kind in ((n_nan, "NaN"), (n_inf, "infinite")) if n]
        raise ValueError(f"{what} contains {' and '.join(parts)} value(s)")
    return a


@dataclass(frozen=True, eq=False)
class TextureMap(ContentKeyed):
    """A multi-channel texture sampled bilinearly in (u, v) (row 0 is v = 1).

    Attributes
    ----------
    texels : ndarray, (H, W, C), read-only
    wrap : (bool, bool)
    """

    texels: np.ndarray
    wrap: tuple[bool, bool] = (True, True)
    copy: InitVar[bool] = True

    def __post_init__(self, copy: bool):
        """Checked (:func:`check_map`) and made read-only; ``copy=False``: the caller hands a new array over
        (a bake's own output), which is then not copied."""
        t = check_map(self.texels, what="texture")
        t = np.array(t) if copy else np.asarray(t)
        t.setflags(write=False)
        object.__setattr__(self, "texels", t)

    def _content(self) -> tuple:
        return (tuple(self.wrap), array_key(self.texels))

    @property
    def resolution(self) -> tuple[int, int]:
        return self.texels.shape[1], self.texels.shape[0]

    def sample(self, uv, stencil: Stencil | None = None) -> np.ndarray:
        """Bilinear lookup, shape (..., C); ``stencil`` (for these ``uv``) skips the index arithmetic."""
        if stencil is None:
            return sample_bilinear(self.texels, uv, self.wrap)
        if stencil.wrap != tuple(self.wrap):
            raise ValueError(f"stencil made for wrap={stencil.wrap} used on a map with wrap={tuple(self.wrap)}")
        return apply_stencil(stencil, self.texels)
