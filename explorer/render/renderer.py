"""The CPU renderer: rasterize once, shade many times.

Pass 1 (:mod:`explorer.render.raster`) records what each pixel sees; it depends on
the surface, tessellation, camera and size only. Pass 2 runs the scene's technique
from :data:`~explorer.render.techniques.TECHNIQUES` over the covered pixels (this
module names none of them). Both passes read the scene through a cached
:class:`~explorer.render.context.ShadeContext`, so moving the light re-runs only
the lighting, and changing the amplitude only the normals.

Pixel filtering (``view.samples`` = N > 1): the scene is rendered at N W x N H
pixels with the same camera, so its pixel centres are the N x N stratified
sub-pixel centres of each pixel, x + (i + 1/2)/N; the colours are box-averaged per
pixel, the background counted where a sample misses the surface
(:class:`FilteredFrame`). With N = 1 nothing of this runs: the picture is the
pixel-centre one, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..lighting import BACKGROUND, combine
from ..memo import Memo
from ..scene import Scene
from .context import RenderOptions, ShadeContext
from .raster import Raster
from .techniques import TECHNIQUES, Shading


@dataclass(frozen=True)
class Frame:
    """One rendered picture and the per-pixel data behind it.

    Attributes
    ----------
    scene : Scene
    raster : Raster
        The pixels this technique shaded (the displaced raster for ``displacement``).
    rgb : (H, W, 3) float32 in [0, 1]
    context : ShadeContext
    """

    scene: Scene
    raster: Raster
    rgb: np.ndarray
    context: ShadeContext

    @cached_property
    def shading(self) -> Shading:
        """The technique's per-pixel terms and normal, by the numpy reference path (computed on demand)."""
        return TECHNIQUES[self.scene.technique].shade(self.context)

    @property
    def mask(self) -> np.ndarray:
        return self.raster.mask

    @cached_property
    def facing(self) -> np.ndarray | None:
        """Per covered pixel +1, or -1 where it sees its triangle's back (lit by -N'); None: fronts only."""
        return TECHNIQUES[self.scene.technique].facing(self.context)

    def to_uint8(self) -> np.ndarray:
        return np.rint(np.clip(self.rgb, 0, 1) * 255).astype(np.uint8)

    @cached_property
    def error_deg(self) -> np.ndarray | None:
        """Angle (degrees) between the technique's N' and the exact displaced normal, per covered pixel.

        None for emboss (it has no normal) and for meshes (no exact displaced normal
        without the surface's curvature). For ``displacement`` the reference is the
        exact normal at each pixel's (u, v) on the displaced raster.
        """
        n = self.shading.normal
        if n is None or self.context.surface is None:  # no normal (emboss); a mesh has no exact reference
            return None
        return self.context.exact_error(self.raster, n)

    def buffers(self) -> dict[str, np.ndarray]:
        """Per-pixel arrays for analysis (``--save-buffers``): u, v, N, N', N.L, mask, rgb."""
        r = self.raster
        uv = r.uv
        out = {
            "u": r.scatter(uv[:, 0], np.nan),
            "v": r.scatter(uv[:, 1], np.nan),
            "mask": self.mask,
            "n_dot_l": r.scatter(np.asarray(self.shading.n_dot_l, dtype=np.float64), np.nan),
            "rgb": self.rgb,
        }
        if self.raster is self.context.raster:
            out["N"] = r.scatter(np.asarray(self.context.geometry.n, dtype=np.float64), np.nan)
        if self.shading.normal is not None:
            out["N_prime"] = r.scatter(np.asarray(self.shading.normal, dtype=np.float64), np.nan)
        if self.error_deg is not None:
            out["error_deg"] = r.scatter(self.error_deg, np.nan)
        return out


def pixel_of_samples(fine: Raster, n: int) -> tuple[np.ndarray, np.ndarray]:
    """For every covered sample of ``fine`` (an N W x N H raster): its pixel's flat index in the W x H image,
    and its squared distance from the pixel centre in pixels (to pick a representative sample)."""
    fy, fx = np.divmod(fine.index, fine.width)
    w = fine.width // n
    pixel = (fy // n) * w + fx // n
    dx = ((fx % n) + 0.5) / n - 0.5
    dy = ((fy % n) + 0.5) / n - 0.5
    return pixel, dx * dx + dy * dy


def box_average(image: np.ndarray, n: int) -> np.ndarray:
    """Mean over each n x n block of an (n H, n W, ...) image: (H, W, ...), summed in float64."""
    nh, nw = image.shape[:2]
    blocks = np.asarray(image, dtype=np.float64).reshape(nh // n, n, nw // n, n, *image.shape[2:])
    return blocks.mean(axis=(1, 3))


@dataclass(frozen=True)
class FilteredFrame(Frame):
    """A picture shaded at N x N samples per pixel (``scene.samples`` = N > 1), box-filtered.

    Attributes
    ----------
    fine : Frame
        The picture at N W x N H pixels (``samples`` 1), whose pixels are the samples.
    raster : Raster
        The W x H pixels with at least one covered sample; each records the covered
        sample nearest its centre (its triangle, barycentrics, depth), so ``raster.uv``
        is a point the pixel sees.
    rgb : (H, W, 3) float32
        The box-filtered colours: the mean of the N^2 sample colours, background included.

    Per-pixel values over covered samples are *means over the covered samples*:
    :attr:`shading` (diffuse, specular, N.L, extra; the normal is the renormalized mean
    normal), :attr:`error_deg` (the mean of the per-sample angle errors, not the error
    of the mean normal) and :attr:`coverage` (covered samples / N^2).
    """

    fine: "Frame | None" = None
    pick: "np.ndarray | None" = None  # per pixel of raster, its recorded sample (an index into fine.raster)

    @property
    def samples(self) -> int:
        return self.scene.samples

    @cached_property
    def _groups(self):
        pixel, dist = pixel_of_samples(self.fine.raster, self.samples)
        index, inverse, counts = np.unique(pixel, return_inverse=True, return_counts=True)
        return index, inverse, counts

    def _mean(self, values) -> np.ndarray:
        """Per-pixel mean over the covered samples of per-sample values (S, ...) -> (P, ...)."""
        index, inverse, counts = self._groups
        v = np.asarray(values, dtype=np.float64)
        flat = v.reshape(len(v), -1)
        out = np.empty((len(index), flat.shape[1]))
        for c in range(flat.shape[1]):
            out[:, c] = np.bincount(inverse, weights=flat[:, c], minlength=len(index))
        out /= counts[:, None]
        return out.reshape((len(index),) + v.shape[1:])

    @cached_property
    def coverage(self) -> np.ndarray:
        """(H, W) fraction of each pixel's N^2 samples that hit the surface."""
        index, _, counts = self._groups
        c = np.zeros(self.raster.width * self.raster.height)
        c[index] = counts / self.samples ** 2
        return c.reshape(self.raster.height, self.raster.width)

    @cached_property
    def shading(self) -> Shading:
        f = self.fine.shading
        normal = None
        if f.normal is not None:
            from ..vecmath import normalize

            normal = normalize(self._mean(f.normal))
        extra = self._mean(f.extra) if np.ndim(f.extra) else f.extra
        return Shading(self._mean(f.diffuse), self._mean(f.specular), normal, self._mean(f.n_dot_l), extra)

    @cached_property
    def facing(self) -> np.ndarray | None:
        """The facing of each pixel's recorded sample (the one nearest its centre; see :attr:`raster`)."""
        f = self.fine.facing
        return None if f is None else f[self.pick]

    @cached_property
    def error_deg(self) -> np.ndarray | None:
        """Per pixel, the mean over its covered samples of the per-sample angle error (degrees); None as for Frame."""
        e = self.fine.error_deg
        return None if e is None else self._mean(e)

    def buffers(self) -> dict[str, np.ndarray]:
        """Per-pixel means over covered samples (u, v, N.L, N', error) with mask, coverage and rgb."""
        out = super().buffers()
        out.pop("N", None)
        uv = self._mean(self.fine.raster.uv)
        out["u"], out["v"] = (self.raster.scatter(uv[:, i], np.nan) for i in (0, 1))
        out["coverage"] = self.coverage
        return out


def filtered(fine: Frame, scene: Scene) -> FilteredFrame:
    """The N x N box filter of ``fine`` (rendered at N W x N H) as the picture of ``scene`` (N = scene.samples)."""
    n = scene.samples
    r = fine.raster
    w, h = scene.size
    pixel, dist = pixel_of_samples(r, n)
    order = np.lexsort((dist, pixel))  # per pixel, the covered sample nearest its centre first
    first = np.ones(len(order), dtype=bool)
    first[1:] = pixel[order][1:] != pixel[order][:-1]
    pick = order[first]
    raster = Raster(w, h, pixel[pick], r.tri[pick], r.bary[pick], r.depth[pick], r.mesh)
    rgb = box_average(fine.rgb, n).astype(np.float32)
    return FilteredFrame(scene, raster, rgb, fine.context, fine, pick)


class Renderer:
    """Renders scenes, caching every intermediate on the scene fields it reads.

    Parameters
    ----------
    memo : Memo, optional
        Shared cache; one renderer per view keeps its own by default.
    compiled : bool
        Render with the compiled kernels (default), or by the numpy reference path
        (:class:`~explorer.render.context.RenderOptions`).
    """

    def __init__(self, memo: Memo | None = None, compiled: bool = True):
        self.memo = memo or Memo()
        self.options = RenderOptions(compiled=compiled)

    def context(self, scene: Scene) -> ShadeContext:
        return ShadeContext(scene, self.memo, self.options)

    def render(self, scene: Scene) -> Frame:
        """Rasterize (cached) and shade ``scene``; returns a :class:`Frame`.

        The technique's compiled path writes the image when it has one; otherwise its
        numpy ``shade`` runs and :func:`explorer.lighting.combine` colours the pixels.
        With ``scene.samples`` = N > 1 the scene is rendered at N W x N H (cached like
        any scene) and box-filtered: a :class:`FilteredFrame`.
        """
        if scene.samples > 1:
            w, h = scene.size
            n = scene.samples
            return filtered(self.render(scene.replace(size=(n * w, n * h), samples=1)), scene)
        ctx = self.context(scene)
        technique = TECHNIQUES[scene.technique]
        raster = technique.pixels(ctx)
        shading = None
        if self.options.compiled and technique.fast is not None:
            out = ctx.background.copy()
            technique.fast(ctx, out)
            rgb = out.reshape(raster.height, raster.width, 3)
        else:
            shading = technique.shade(ctx)
            colours = combine(shading.diffuse, shading.specular, scene.material, scene.light,
                              shading.extra).astype(np.float32)
            rgb = raster.scatter(colours, np.asarray(BACKGROUND, dtype=np.float32))
        frame = Frame(scene, raster, rgb, ctx)
        if shading is not None:
            frame.__dict__["shading"] = shading  # already computed: seed the cached property
        return frame


def render(scene: Scene) -> Frame:
    """Render one scene with a fresh cache (convenience for scripts)."""
    return Renderer().render(scene)
