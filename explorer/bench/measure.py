"""Measuring one configuration: times, peak memory, and errors against the exact displaced surface.

Shared by ``bench trade`` (:mod:`explorer.bench.trade`) and its scaling part. One
configuration is a :class:`~explorer.scene.Scene` plus, optionally, the height field
that is the truth (when the scene shades an *image of* an analytic field, the error
is measured against the analytic field itself).

What is measured
----------------
* **full render**: ``Renderer().render(scene)`` on a fresh renderer (empty cache):
  height loading, tessellation, rasterization, map baking and shading; median of
  ``repeats_full`` runs.
* **re-shade**: ``render`` again on the warm renderer with the light moved (the
  raster and every light-free quantity come from the cache), alternating between two
  lights; median of ``repeats_reshade`` runs.
* **peak memory**: :mod:`tracemalloc`'s peak (numpy's allocations are traced) over one
  more full render, and over one more re-shade, in MB (1e6 bytes). Measured in runs
  of their own, since tracing slows allocation down.
* **angle error**: per covered pixel, the angle in degrees between the configuration's
  world-space shading normal and the exact displaced-surface normal
  (:func:`explorer.bump.exact_displaced_normal`, analytic tangents, float64) of the
  reference field at the pixel's (u, v); mean, 99th percentile and max. For the
  ``displacement`` technique the pixels are those of the displaced raster. Emboss has
  no normal: no angle error.
* **image difference**: the configuration's picture against a *reference shading*:
  the exact displaced normal lit the same way (same light, view, material,
  Blinn-Phong) at the same pixels, i.e. on the undisplaced raster for the bump
  techniques and on the displaced raster for ``displacement``. So only the shading
  is compared, never silhouettes or parallax (which no bump technique attempts).
  Per pixel the largest channel difference |rgb - rgb_ref| x 255 (before 8-bit
  rounding); mean, 99th percentile and max, in units of 1/255.
"""

from __future__ import annotations

import math
import statistics
import sys
import time
import tracemalloc
from dataclasses import dataclass, field

import numpy as np

from ..bump import angle_between, bump_vectors
from ..heights import HeightField
from ..lighting import Light, combine, diffuse_specular, half_vector
from ..scene import Scene
from ..vecmath import normalize


# ----------------------------------------------------------------------------- progress bar


class Progress:
    """A small progress bar on stderr: ``label [#####.....] 12/40 0:31 eta 1:02 note``.

    On a terminal it redraws one line; elsewhere (CI logs, pytest) it prints a line at
    every tenth of the way, so logs stay short.
    """

    def __init__(self, total: int, label: str, stream=None, width: int = 28):
        self.total = max(int(total), 1)
        self.label = label
        self.stream = sys.stderr if stream is None else stream
        self.width = width
        self.done = 0
        self.start = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_decile = -1

    @staticmethod
    def _clock(seconds: float) -> str:
        seconds = int(round(seconds))
        return f"{seconds // 60}:{seconds % 60:02d}"

    def update(self, note: str = "", step: int = 1) -> None:
        self.done = min(self.done + step, self.total)
        elapsed = time.perf_counter() - self.start
        eta = elapsed / self.done * (self.total - self.done) if self.done else 0.0
        filled = int(self.width * self.done / self.total)
        line = (f"{self.label} [{'#' * filled}{'.' * (self.width - filled)}] {self.done}/{self.total} "
                f"{self._clock(elapsed)} eta {self._clock(eta)} {note}")
        if self.tty:
            self.stream.write("\r" + line[:118].ljust(118))
            if self.done == self.total:
                self.stream.write("\n")
        else:
            decile = 10 * self.done // self.total
            if decile != self._last_decile:
                self._last_decile = decile
                self.stream.write(line + "\n")
        self.stream.flush()


# ----------------------------------------------------------------------------- statistics


def stats(values) -> tuple[float, float, float]:
    """(mean, 99th percentile, max) of ``values``; NaN for an empty array (no covered pixel)."""
    v = np.asarray(values, dtype=np.float64).ravel()
    if v.size == 0:
        return (math.nan, math.nan, math.nan)
    return (float(v.mean()), float(np.percentile(v, 99)), float(v.max()))


def fit_exponent(work, cost) -> tuple[float, float]:
    """Least-squares fit of log(cost) = p log(work) + c; returns (p, c).

    The exponent p says how the cost grows with the work: 1 is linear.
    """
    x = np.log(np.asarray(work, dtype=np.float64))
    y = np.log(np.asarray(cost, dtype=np.float64))
    p, c = np.polyfit(x, y, 1)
    return float(p), float(c)


def pareto_front(times, errors, time_tolerance: float = 0.10, error_tolerance: float = 0.02) -> np.ndarray:
    """Boolean mask of the points no other point beats on both time and error (lower is better).

    Point i is dominated when some j is no slower and no less accurate, and clearly
    better on one of the two. Times within ``time_tolerance`` (10%: the run-to-run
    noise of a median on a shared machine; techniques that run the same kernel differ
    by no more) and errors within ``error_tolerance`` (2%: float32 against float64,
    noise) count as equal. So a point is not on the front for being a hair faster or a
    hair more accurate, and one equally fast but clearly more accurate beats it.
    """
    t = np.asarray(times, dtype=np.float64)
    e = np.asarray(errors, dtype=np.float64)
    ok = np.isfinite(t) & np.isfinite(e)
    front = np.zeros(len(t), dtype=bool)
    for i in np.flatnonzero(ok):
        no_worse = ok & (t <= t[i] * (1 + time_tolerance)) & (e <= e[i] * (1 + error_tolerance))
        better = (t < t[i] * (1 - time_tolerance)) | (e < e[i] * (1 - error_tolerance))
        front[i] = not np.any(no_worse & better)
    return front


# ----------------------------------------------------------------------------- the reference


def reference_normals(surface, field_: HeightField, amplitude: float, uv) -> np.ndarray:
    """Unit exact displaced-surface normals of ``field_`` at ``uv`` (P, 2), float64 (P, 3).

    Analytic tangents and normal derivatives; normalized with the undisplaced unit
    normal as the fallback, as :attr:`explorer.render.context.ShadeContext.exact_normal` does.
    """
    bv = bump_vectors(surface, field_, amplitude, np.asarray(uv, dtype=np.float64))
    return normalize(bv.n_exact, fallback=bv.geometry.n)


def reference_colours(frame, n_ref: np.ndarray) -> np.ndarray:
    """RGB (P, 3) of the exact normals ``n_ref`` lit like ``frame`` at ``frame``'s covered pixels."""
    ctx = frame.context
    r = frame.raster
    scene = frame.scene
    if r is ctx.raster:
        points = ctx.surface.point(r.uv)
    else:  # the displaced raster: the points displacement shades
        points = r.mesh.interpolate(r.mesh.positions, r.tri, r.bary)
    l = scene.light.direction_to(points)
    h = half_vector(l, ctx.camera.view_vectors(points))
    d, s = diffuse_specular(n_ref, l, h, scene.material.shininess)
    return combine(d, s, scene.material, scene.light)


@dataclass
class Errors:
    """Angle error (degrees) and image difference (1/255) of one frame; see the module docstring."""

    angle: tuple[float, float, float]
    image: tuple[float, float, float]
    pixels: int


def frame_errors(frame, reference: HeightField | None = None) -> Errors:
    """Errors of ``frame`` against the exact displaced normal of ``reference`` (default: the scene's own field).

    A box-filtered frame (samples > 1) is measured per *sample*, on its fine picture; what
    the filter itself gains is :func:`filtered_image_errors`' figure."""
    frame = getattr(frame, "fine", None) or frame
    ctx = frame.context
    field_ = ctx.height if reference is None else reference
    r = frame.raster
    n_ref = reference_normals(ctx.surface, field_, ctx.amplitude, r.uv)
    normal = frame.shading.normal
    angle = stats(angle_between(np.asarray(normal, dtype=np.float64), n_ref)) if normal is not None else (math.nan,) * 3
    rgb = np.asarray(frame.rgb, dtype=np.float64).reshape(-1, 3)[r.index]
    ref = reference_colours(frame, n_ref)
    image = stats(255.0 * np.max(np.abs(rgb - ref), axis=-1))
    return Errors(angle, image, len(r.index))


# ----------------------------------------------------------------------------- pixel filtering


REFERENCE_SAMPLES = 16  # N x N samples per pixel of the filtered reference


def filtered_reference(scene: Scene, reference: HeightField | None = None, samples: int = REFERENCE_SAMPLES,
                       compiled: bool = True) -> np.ndarray:
    """The box-filtered reference picture of ``scene``: (H, W, 3) float64.

    The exact displaced normal of ``reference`` (default: the scene's own field) lit like
    the scene (:func:`reference_colours`) at ``samples`` x ``samples`` stratified samples
    per pixel (the scene rendered at N W x N H, its pixel centres being the samples),
    the background where a sample misses, averaged per pixel. Its silhouette is the
    scene's tessellated surface seen at the samples. Techniques, the option fields and
    the scene's own ``samples`` do not enter it.
    """
    from ..lighting import BACKGROUND
    from ..render import Renderer
    from ..render.renderer import box_average

    w, h = scene.size
    fine = scene.replace(size=(samples * w, samples * h), samples=1, technique="none")
    ctx = Renderer(compiled=compiled).context(fine)
    r = ctx.raster
    field_ = ctx.height if reference is None else reference
    n_ref = reference_normals(ctx.surface, field_, ctx.amplitude, r.uv)
    points = ctx.surface.point(r.uv)
    l = fine.light.direction_to(points)
    hv = half_vector(l, ctx.camera.view_vectors(points))
    d, sp = diffuse_specular(n_ref, l, hv, fine.material.shininess)
    rgb = r.scatter(combine(d, sp, fine.material, fine.light), np.asarray(BACKGROUND, dtype=np.float64))
    return box_average(rgb, samples)


def filtered_image_errors(rgb, reference_rgb) -> tuple[float, float, float]:
    """(mean, p99, max) over the pixels where either picture is not background of the largest channel
    |rgb - reference| x 255: what aliasing (and the technique) costs against the filtered reference."""
    from ..lighting import BACKGROUND

    a = np.asarray(rgb, dtype=np.float64)
    b = np.asarray(reference_rgb, dtype=np.float64)
    bg = np.asarray(BACKGROUND, dtype=np.float64)
    seen = np.any(np.abs(a - bg) > 1e-6, axis=-1) | np.any(np.abs(b - bg) > 1e-6, axis=-1)
    return stats(255.0 * np.max(np.abs(a - b), axis=-1)[seen])


# ----------------------------------------------------------------------------- height files


def downsample(values: np.ndarray, texels: int) -> np.ndarray:
    """``values`` box-averaged to ``texels`` x ``texels`` (the rows and columns beyond a whole multiple dropped)."""
    h, w = values.shape
    fy, fx = h // texels, w // texels
    return values[: texels * fy, : texels * fx].reshape(texels, fy, texels, fx).mean(axis=(1, 3))


def write_height_file(path, values) -> str:
    """Write a height image that ``Scene.height`` can name; returns the path as a string.

    ``.tif``: float64 TIFF, exact (negative heights kept), any shape down to 1x1, through
    tifffile (a dependency of scikit-image). ``.png``: 8- or 16-bit integers as given.
    """
    path = str(path)
    a = np.asarray(values)
    if path.lower().endswith((".tif", ".tiff")):
        import tifffile

        tifffile.imwrite(path, np.asarray(a, dtype=np.float64), photometric="minisblack")
    else:
        from skimage import io

        io.imsave(path, a, check_contrast=False)
    return path


# ----------------------------------------------------------------------------- timing


def median_seconds(fn, repeats: int) -> float:
    times = []
    for _ in range(max(1, repeats)):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def traced_peak_mb(fn) -> float:
    """Peak traced allocation (MB) while ``fn`` runs, above what was allocated before."""
    was = tracemalloc.is_tracing()
    if not was:
        tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    fn()
    peak = tracemalloc.get_traced_memory()[1]
    if not was:
        tracemalloc.stop()
    return (peak - base) / 1e6


def other_light(light: Light) -> Light:
    """A second light for re-shades: the same kind, turned 25 degrees about +z."""
    v = np.asarray(light.vector)
    c, s = math.cos(math.radians(25.0)), math.sin(math.radians(25.0))
    w = (c * v[0] - s * v[1], s * v[0] + c * v[1], v[2])
    return Light(light.kind, w, light.colour)


@dataclass
class Measurement:
    """Everything measured for one configuration (times in ms, memory in MB)."""

    full_ms: float
    reshade_ms: float
    peak_full_mb: float
    peak_reshade_mb: float
    errors: Errors
    triangles: int
    extra: dict = field(default_factory=dict)


def measure(scene: Scene, reference: HeightField | None = None, repeats_full: int = 3, repeats_reshade: int = 7,
            memory: bool = True, errors: bool = True, filtered_reference=None) -> Measurement:
    """Time, trace and check one scene (see the module docstring for what each figure means).

    With ``filtered_reference`` (an (H, W, 3) picture, :func:`filtered_reference`), ``extra["aa"]``
    holds :func:`filtered_image_errors` of the frame against it."""
    from ..render import Renderer

    state = {}

    def full():
        state["renderer"] = Renderer()
        state["frame"] = state["renderer"].render(scene)

    full_s = median_seconds(full, repeats_full)
    renderer, frame = state["renderer"], state["frame"]
    lights = (other_light(scene.light), scene.light)
    count = iter(range(1 << 30))

    def reshade():
        renderer.render(scene.replace(light=lights[next(count) % 2]))

    reshade()  # the first re-shade also builds per-light quantities that later ones share: not timed
    reshade_s = median_seconds(reshade, repeats_reshade)
    peak_full = traced_peak_mb(lambda: Renderer().render(scene)) if memory else math.nan
    peak_reshade = traced_peak_mb(reshade) if memory else math.nan
    err = frame_errors(frame, reference) if errors else Errors((math.nan,) * 3, (math.nan,) * 3, len(frame.raster.index))
    extra = {} if filtered_reference is None else {"aa": filtered_image_errors(frame.rgb, filtered_reference)}
    return Measurement(1e3 * full_s, 1e3 * reshade_s, peak_full, peak_reshade, err, int(len(frame.raster.mesh.faces)),
                       extra)
