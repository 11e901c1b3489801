"""Where everything goes in the window, from its size alone (pure; no VTK).

The window is split into rectangles that never overlap, so no text or widget ever
covers the surface::

    +-------------+-------------+-----------+
    |  3D scene   |  CPU image  |  caption  |
    |  (square    |  (same      |  legend   |
    |   like the  |   camera)   |  readout  |
    |   image)    |             |           |
    +-------------+-------------+-----------+
    |  sliders, selectors and toggles       |
    +---------------------------------------+

Both views have the aspect of the CPU image (``scene.size``), so with the same camera
they frame exactly the same picture. The base font size follows the window (about
2.6% of its height), so the same layout reads on a laptop and on a projector.
Rectangles are in pixels, origin at the bottom-left corner (VTK's display coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass, field

Rect = tuple[float, float, float, float]  # x0, y0, x1, y1 in pixels

SLIDERS = (("azimuth", "elevation", "amplitude", "technique"), ("surface", "height", "texture", "renorm"))
TOGGLES = ("glyphs", "field", "displaced", "error_map", "mistake", "directx", "normal8")
TOGGLE_LABELS = {
    "glyphs": "arrows",
    "field": "N\u2032 field",
    "displaced": "true displacement",
    "error_map": "error map",
    "mistake": "mistake n + D",
    "directx": "DirectX green",
    "normal8": "8-bit normal map",
}
EM = 0.62  # average advance of DejaVu Sans (with spaces), in font sizes
TITLE_CHARS = 24  # longest slider title, characters


@dataclass(frozen=True)
class Layout:
    """Pixel rectangles of every part of the window.

    Attributes
    ----------
    size : (int, int)
        Window width and height.
    font : int
        Base font size in pixels.
    views : dict
        ``scene`` and/or ``image`` -> Rect.
    side : Rect or None
        The text column (caption, legend, readout).
    controls : Rect or None
        The widget strip; without widgets, the filler under the views (or None).
    sliders : dict
        Slider name -> (title position (x, top y), slider end points ((x0, y), (x1, y))).
    toggles : dict
        Toggle name -> (button Rect, label position (x, middle y)).
    control_font : int
        Font size of slider titles and toggle labels (the base font, or smaller where
        the strip is too narrow for it).
    """

    size: tuple[int, int]
    font: int
    views: dict = field(default_factory=dict)
    side: Rect | None = None
    controls: Rect | None = None
    sliders: dict = field(default_factory=dict)
    toggles: dict = field(default_factory=dict)
    control_font: int = 12

    def normalized(self, rect: Rect) -> tuple[float, float, float, float]:
        """A pixel rectangle as a VTK viewport (fractions of the window)."""
        w, h = self.size
        return (rect[0] / w, rect[1] / h, rect[2] / w, rect[3] / h)


def base_font(width: int, height: int) -> int:
    """Base font size in pixels: legible on a projector, proportional to the window."""
    return int(max(10, min(42, round(min(0.026 * height, 0.0135 * width)))))


def compute_layout(width: int, height: int, aspect: float = 1.0, panes: str = "both",
                   controls: bool = True, side: bool = True) -> Layout:
    """The layout of a ``width`` x ``height`` window.

    Parameters
    ----------
    aspect : float
        Width / height of the CPU image; both views get this aspect.
    panes : {"both", "scene", "image"}
    controls : bool
        Reserve the bottom strip for the widgets.
    side : bool
        Reserve the right column for caption, legend and readout.
    """
    if panes not in ("both", "scene", "image"):
        raise ValueError(f"panes must be both, scene or image, got {panes!r}")
    if width < 64 or height < 64:
        raise ValueError(f"window size must be at least 64x64, got {width}x{height}")
    f = base_font(width, height)
    strip = min(round(9.2 * f), height // 2) if controls else 0
    side_w = min(max(round(18.5 * f), round(0.2 * width)), width // 2) if side else 0
    names = ("scene", "image") if panes == "both" else (panes,)
    view_h = max(1.0, min(height - strip, (width - side_w) / (len(names) * aspect)))
    view_w = view_h * aspect
    views = {name: (i * view_w, height - view_h, (i + 1) * view_w, height) for i, name in enumerate(names)}
    x_side = len(names) * view_w
    if controls:
        strip = height - view_h  # the strip takes any height the views leave: no uncovered gap
        side_rect = (x_side, strip, width, height) if side else None
        bottom = (0, 0, width, strip)
    else:
        side_rect = (x_side, 0, width, height) if side else None
        bottom = (0, 0, x_side if side else width, height - view_h) if height - view_h > 1e-6 else None
    lay_sliders, lay_toggles = {}, {}
    cf = f
    if controls:
        block = 0.6 * f + len(SLIDERS) * 3.0 * f + 0.5 * f + 1.15 * f + 0.6 * f  # sliders, toggles, margins
        m = 0.6 * f + max(0.0, strip - block) / 2  # centre the widgets in a strip taller than they need
        cw = (width - 1.2 * f) / 4
        chars = sum(len(TOGGLE_LABELS[n]) for n in TOGGLES)
        fit = (width - 1.2 * f) / (len(TOGGLES) * 2.2 + EM * chars)  # boxes and gaps ~2.2 em each
        cf = int(max(8, min(f, (cw - 0.7 * f) / (EM * TITLE_CHARS), fit)))
        row_h = 3.0 * f
        for r, row in enumerate(SLIDERS):
            y_title = strip - m - r * row_h  # top of the title text
            y_line = y_title - 1.95 * f
            for c, name in enumerate(row):
                x0 = 0.6 * f + c * cw
                lay_sliders[name] = ((x0 + 0.35 * f, y_title), ((x0 + 0.6 * f, y_line), (x0 + cw - 0.9 * f, y_line)))
        box = 1.15 * cf
        y_box = strip - m - len(SLIDERS) * row_h - 0.5 * f - box
        widths = [box + 0.4 * cf + EM * cf * len(TOGGLE_LABELS[n]) for n in TOGGLES]
        gap = max(0.0, (width - 1.2 * f - sum(widths)) / len(TOGGLES))
        x0 = 0.6 * f + gap / 2
        for name, tw in zip(TOGGLES, widths):
            lay_toggles[name] = ((x0, y_box, x0 + box, y_box + box), (x0 + box + 0.4 * cf, y_box + box / 2))
            x0 += tw + gap
    return Layout((int(width), int(height)), f, views, side_rect, bottom, lay_sliders, lay_toggles, cf)
