"""Rendering a lesson's panels: CPU images, error maps, the VTK scene, plots and tables.

One :class:`Views` object serves a whole run: it keeps one CPU
:class:`~explorer.render.Renderer` (so the lessons share its caches) and finds the VTK
snapshot function once: the desktop app's ``explorer.app.snapshot`` (VTK, off screen),
imported only when a lesson shows a VTK panel.
"""

from __future__ import annotations

import numpy as np

from ..interrupts import deferred_interrupts
from ..memo import Memo
from ..lighting import BACKGROUND
from ..render import Renderer
from ..render.context import scene_camera
from ..render.image import deg_text, error_heatmap, error_scale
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
        self.vtk_source = None  # "app", once a VTK panel was drawn (named in the index)
        # What the last step drew, for checks of the finished slide: its panels' images, the text its
        # panels print (colour-bar titles, table rows) and the marks drawn over 3D views
        # ({label: box}, {name: segment}, picture pixels of the view)
        self.panel_images: list = []
        self.printed: list[str] = []
        self.text_px: list[int] = []  # the size of the text the views draw into panels (colour bars)
        self.mark_boxes: list[tuple[dict, dict]] = []

    # ------------------------------------------------------------ a whole step
    def render_step(self, lesson, step: Step, index: int, count: int, width: int, height: int) -> np.ndarray:
        """The finished snapshot of ``step`` as (height, width, 3) uint8."""
        lay = draw.Layout(width, height, len(step.panels), step.columns)
        sw, sh = lay.slot
        self.printed, self.mark_boxes, self.text_px = [], [], []
        images = self.panel_images = [self.render_panel(p, sw, sh, lay.unit) for p in step.panels]
        title = f"{lesson.number}. {lesson.title}"
        right = f"{index}/{count}" + (f"  \u00b7  slide: {lesson.slide}" if lesson.slide else "")
        return draw.compose(width, height, images, [p.label for p in step.panels], [p.verdict for p in step.panels],
                            title, right, step.formula, step.caption, step.columns)

    # ------------------------------------------------------------ one panel
    def render_panel(self, panel: Panel, w: int, h: int, unit: int) -> np.ndarray:
        kind = panel.kind
        if kind == "cpu":
            m = max(1, int(panel.options.get("multiple", 1)))
            side = max(m, square(w, h) // m * m)
            img = self.cpu_image(panel.scene, side, panel.probe if panel.options.get("mark_probe") else None)
            crop = panel.options.get("crop")
            if crop is not None:  # draw.fit enlarges it by a whole factor: each pixel a block
                ih, iw = img.shape[:2]
                x0, y0, x1, y1 = crop
                r0, c0 = int(y0 * ih), int(x0 * iw)
                img = img[r0:max(int(y1 * ih), r0 + 1), c0:max(int(x1 * iw), c0 + 1)]
            return img
        if kind == "error":
            return self.error_image(panel.scene, w, h, panel.options.get("vmax"), unit, panel.options.get("top"))
        if kind == "pixels":
            return self.pixels_image(panel, w, h, unit)
        if kind == "equations":
            return draw.equations_image(panel.payload, w, h, unit)
        if kind == "vtk":
            img = self.vtk_image(panel.scene, panel.probe, w, h, panel.options.get("panes", "scene"),
                                 panel.options.get("toggles", {}))
            marks = panel.options.get("marks")
            if marks is not None and panel.options.get("panes") != "image":
                img, boxes, segments = overlay_marks(img, panel.scene, marks(panel.scene, panel.probe), unit)
                self.mark_boxes.append((boxes, segments))
            return img
        if kind == "plot":
            return draw.plot_image(panel.payload, w, h, unit, figure=bool(panel.options.get("figure")))
        if kind == "table":
            rows = panel.payload() if callable(panel.payload) else panel.payload
            self.printed += [str(r) for r in rows]
            return draw.text_panel([str(r) for r in rows], w, h, int(unit * panel.options.get("scale", 1.0)))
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

    def error_image(self, scene: Scene, w: int, h: int, vmax, unit: int, top=None) -> np.ndarray:
        """The error map at the slide's text size (the labels' 0.85 unit), its bar as wide as "max 0.231" needs."""
        font_px = max(draw.MIN_TEXT_PX, int(unit * 0.85))
        typeface = draw.font(font_px)
        self.text_px.append(font_px)
        bar = int(max(typeface.getlength("error, deg"), typeface.getlength("max 00.00")) + 0.8 * font_px)
        below = int(3.2 * font_px)  # a bar under the map instead, where that leaves the larger map
        beneath = min(h - below, w) > min(h, w - bar)
        s = max(16, min(h - below, w) if beneath else min(h, w - bar))
        f = self.frame(scene, s)
        if f.error_deg is None:
            return draw.text_panel([f"{scene.technique}:", "no normal,", "no error map"], s, s, unit)
        if top is None:
            top = float(f.error_deg.max()) if f.error_deg.size else 0.0
        self.printed.append(f"max {deg_text(top)}")  # as error_heatmap prints it
        if beneath:
            vmax, note = error_scale(f.error_deg, vmax)
            title = f"error, deg{f' (top: {note})' if note else ''}\nmax {deg_text(top)}"
            err = np.where(f.mask, np.nan_to_num(f.raster.scatter(f.error_deg)), 0.0)
            return draw.heat_map_below(err, f.mask, 0.0, vmax, title, font_px, typeface)
        return draw.to_uint8(error_heatmap(f.raster.scatter(f.error_deg), f.mask, vmax=vmax, font_px=font_px, top=top,
                                           bar_width=bar, typeface=typeface))

    def pixels_image(self, panel: Panel, w: int, h: int, unit: int) -> np.ndarray:
        o = panel.options
        bar = max(48, w // 6)
        s = max(16, min(h, w - bar))
        f = self.frame(panel.scene, s)
        values = np.asarray(panel.payload(f), dtype=np.float64)
        if values.ndim == 2 and values.shape[1] == 3:
            img = f.raster.scatter(values, 0.0)
            img[~f.mask] = BACKGROUND
            return draw.to_uint8(img)
        vmax = o.get("vmax")
        if vmax is None:
            vmax = float(np.percentile(values, 99)) if values.size else 1.0
        return draw.heat_map(f.raster.scatter(values, np.nan), f.mask, o.get("vmin", 0.0), vmax, o.get("title", ""),
                             unit)

    def vtk_image(self, scene: Scene, probe, w: int, h: int, panes: str, toggles: dict) -> np.ndarray:
        """The app's off-screen snapshot, its window sized so that the views fill it, its text at the slides' 11 px."""
        from ..app.sizes import SLIDE

        if self._vtk is None:
            self._vtk, self.vtk_source = find_vtk_snapshot()
        toggles = dict(toggles)
        side = bool(toggles.pop("side", False))
        ww, wh = app_window(w, h, panes, side)
        view = min(wh, ww) if not side and panes != "both" else wh
        scene = scene.replace(size=(view, view))  # square views, the CPU pane rendered at its own pixel size
        with deferred_interrupts():  # Ctrl-C / SIGTERM wait for the VTK frame to finish (see explorer.interrupts)
            img = self._vtk(scene, probe_uv=probe, window_size=(ww, wh), panes=panes, caption=None, side=side,
                            sizes=SLIDE, **toggles)
        return draw.to_uint8(img)


def app_window(w: int, h: int, panes: str, side: bool) -> tuple[int, int]:
    """The largest window fitting a w x h slot whose views (square) fill its height, so no empty band is left."""
    n = 2 if panes == "both" else 1
    if not side:
        s = max(64, min(h, w // n))
        return n * s, s
    from ..app.layout import compute_layout

    for hh in range(max(64, h), 63, -2):
        lay = compute_layout(w, hh, 1.0, panes, controls=False, side=True)
        x0, y0, x1, y1 = next(iter(lay.views.values()))
        if y1 - y0 >= hh - 1:
            return max(64, w), hh
    return max(64, w), 64


def overlay_marks(img: np.ndarray, scene: Scene, marks, unit: int):
    """Draw world-space arrows (label, origin, vector, rgb) over the 3D view (the left, square part of ``img``).

    Returns the image, the labels' boxes ({label: (x0, y0, x1, y1)}) and the marks' segments
    ({name: ((x, y), (x, y), half width)}, :data:`explorer.app.onscreen.Segment`), in the
    view's pixels, for :func:`explorer.app.onscreen.label_arrow_hits`.
    """
    from PIL import Image, ImageDraw

    s = img.shape[0]  # the 3D view is the top-left s x s square
    cam = scene_camera(scene)
    out = Image.fromarray(np.ascontiguousarray(img))
    d = ImageDraw.Draw(out)
    f = draw.font(max(draw.MIN_TEXT_PX, int(unit * 0.9)), bold=True)
    width = max(2, s // 150)
    boxes, segments = {}, {}
    for i, (label, origin, vector, rgb) in enumerate(marks):
        a, b = np.asarray(origin, dtype=np.float64), np.asarray(origin, dtype=np.float64) + np.asarray(vector)
        x, y, _ = cam.project(np.stack((a, b)), s, s)
        segments[label or f"mark {i + 1}"] = ((float(x[0]), float(y[0])), (float(x[1]), float(y[1])), width / 2)
        n = 14  # dashed: the mark is drawn over the scene, not part of it
        for k in range(0, n, 2):
            t0, t1 = k / n, (k + 1) / n
            d.line([(x[0] + (x[1] - x[0]) * t0, y[0] + (y[1] - y[0]) * t0),
                    (x[0] + (x[1] - x[0]) * t1, y[0] + (y[1] - y[0]) * t1)], fill=tuple(rgb), width=width)
        if label:
            at = (float(x[1]) + unit * 0.3, float(y[1]))
            box = boxes[label] = d.textbbox(at, label, font=f, anchor="lm", stroke_width=max(1, width // 2))
            if box[0] < 0 or box[1] < 0 or box[2] > s or box[3] > s:
                draw.clipped(f"mark label {label!r} runs outside the 3D view")
            d.text(at, label, fill=tuple(rgb), font=f, anchor="lm", stroke_width=max(1, width // 2),
                   stroke_fill=(10, 10, 14))
    return np.asarray(out), boxes, segments


def find_vtk_snapshot():
    """The desktop app's snapshot function (issue 4) and where it comes from."""
    from ..app import snapshot

    return snapshot, "app"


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
