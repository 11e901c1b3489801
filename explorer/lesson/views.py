"""Rendering a lesson's panels: CPU images, error maps, the VTK scene, plots and tables.

One :class:`Views` object serves a whole run: it keeps one CPU
:class:`~explorer.render.Renderer` (so the lessons share its caches) and finds the VTK
snapshot function once: the app's ``explorer.app.snapshot`` when it exists, the small
PyVista helper of :mod:`explorer.lesson.vtkview` otherwise.
"""

from __future__ import annotations

import numpy as np

from ..memo import Memo
from ..render import Renderer
from ..render.context import scene_camera
from ..render.image import error_heatmap
from ..scene import Scene
from . import draw
from .base import Panel, Step


def square(w: int, h: int) -> int:
    return max(8, min(w, h))


class Views:
    """Renders panels at a requested slot size; one per run (shared caches)."""

    def __init__(self):
        self.renderer = Renderer(Memo(capacity=8))
        self._vtk = None
        self.vtk_source = None  # "app" or "lesson helper", once a VTK panel was drawn

    # ------------------------------------------------------------ a whole step
    def render_step(self, lesson, step: Step, index: int, count: int, width: int, height: int) -> np.ndarray:
        """The finished snapshot of ``step`` as (height, width, 3) uint8."""
        lay = draw.Layout(width, height, len(step.panels), step.columns)
        sw, sh = lay.slot
        images = [self.render_panel(p, sw, sh, lay.unit) for p in step.panels]
        title = f"{lesson.number}. {lesson.title}"
        right = f"{index}/{count} {step.name}" + (f"  \u00b7  slide: {lesson.slide}" if lesson.slide else "")
        return draw.compose(width, height, images, [p.label for p in step.panels], [p.verdict for p in step.panels],
                            title, right, step.formula, step.caption, step.columns)

    # ------------------------------------------------------------ one panel
    def render_panel(self, panel: Panel, w: int, h: int, unit: int) -> np.ndarray:
        kind = panel.kind
        if kind == "cpu":
            return self.cpu_image(panel.scene, square(w, h), panel.probe if panel.options.get("mark_probe") else None)
        if kind == "error":
            return self.error_image(panel.scene, w, h, panel.options.get("vmax"), unit)
        if kind == "pixels":
            return self.pixels_image(panel, w, h, unit)
        if kind == "equations":
            return draw.equations_image(panel.payload, w, h, unit)
        if kind == "vtk":
            return self.vtk_image(panel.scene, panel.probe, w, h, panel.options.get("panes", "scene"))
        if kind == "plot":
            return draw.plot_image(panel.payload, w, h, unit, figure=bool(panel.options.get("figure")))
        if kind == "table":
            return draw.text_panel(panel.payload, w, h, int(unit * panel.options.get("scale", 1.0)))
        if kind == "picture":  # draw.fit scales up by whole factors only: texels stay sharp
            return draw.to_uint8(panel.payload(w, h) if callable(panel.payload) else panel.payload)
        raise ValueError(f"unknown panel kind {kind!r}")

    def frame(self, scene: Scene, s: int):
        return self.renderer.render(scene.replace(size=(s, s)))

    def cpu_image(self, scene: Scene, s: int, probe=None) -> np.ndarray:
        img = self.frame(scene, s).to_uint8()
        if probe is not None:
            img = mark(img, scene.replace(size=(s, s)), probe)
        return img

    def error_image(self, scene: Scene, w: int, h: int, vmax, unit: int) -> np.ndarray:
        bar = max(60, w // 7)
        s = max(16, min(h, w - bar))
        f = self.frame(scene, s)
        if f.error_deg is None:
            return draw.text_panel([f"{scene.technique}:", "no normal,", "no error map"], s, s, unit)
        return draw.to_uint8(error_heatmap(f.raster.scatter(f.error_deg), f.mask, vmax=vmax))

    def pixels_image(self, panel: Panel, w: int, h: int, unit: int) -> np.ndarray:
        o = panel.options
        bar = max(48, w // 6)
        s = max(16, min(h, w - bar))
        f = self.frame(panel.scene, s)
        values = np.asarray(panel.payload(f), dtype=np.float64)
        if values.ndim == 2 and values.shape[1] == 3:
            img = f.raster.scatter(values, 0.0)
            img[~f.mask] = (0.11, 0.12, 0.15)
            return draw.to_uint8(img)
        vmax = o.get("vmax")
        if vmax is None:
            vmax = float(np.percentile(values, 99)) if values.size else 1.0
        return draw.heat_map(f.raster.scatter(values, np.nan), f.mask, o.get("vmin", 0.0), vmax, o.get("title", ""), unit)

    def vtk_image(self, scene: Scene, probe, w: int, h: int, panes: str) -> np.ndarray:
        if panes == "image":
            return self.cpu_image(scene, square(w, h), probe)
        if self._vtk is None:
            self._vtk, self.vtk_source = find_vtk_snapshot()
        if panes == "both":
            w = min(w, 2 * h)
            h = min(h, w // 2)
        else:
            w = h = square(w, h)
        return draw.to_uint8(self._vtk(scene, probe_uv=probe, window_size=(w, h), panes=panes, caption=None))


def find_vtk_snapshot():
    """The app's snapshot function if the app provides one, else the lesson helper's. Returns (function, source)."""
    try:
        from ..app import snapshot  # the desktop app's off-screen snapshot (issue 4)

        return snapshot, "app"
    except ImportError:
        from .vtkview import snapshot

        return snapshot, "lesson helper"


def mark(img: np.ndarray, scene: Scene, probe) -> np.ndarray:
    """Draw a ring where the probe's surface point falls in a CPU image of ``scene``."""
    from PIL import Image, ImageDraw

    from ..surfaces import make_surface

    if scene.surface == "mesh":
        return img
    p = make_surface(scene.surface).point(np.asarray(probe, dtype=np.float64))
    w, h = scene.size
    x, y, z = scene_camera(scene).project(p[None], w, h)
    out = Image.fromarray(img)
    d = ImageDraw.Draw(out)
    r = max(3, w // 45)
    cx, cy = float(x[0]), float(y[0])
    d.ellipse((cx - r, cy - r, cx + r, cy + r), outline=(80, 230, 255), width=max(1, r // 3))
    return np.asarray(out)
