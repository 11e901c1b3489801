"""Where everything goes in the window, from its size alone (pure; no VTK).

The window is split into rectangles that never overlap, so no text or widget ever
covers the surface::

    +---------------------------------------+
    |  caption band (lessons; formulas      |
    |  typeset)                             |
    +-------------+-------------+-----------+
    |  3D scene   |  CPU image  |  legend   |
    |  (picture   |  (same      |  readout  |
    |   centred   |   camera)   |           |
    |   in height)|             |           |
    +-------------+-------------+-----------+
    |  sliders, selectors and toggles       |
    +---------------------------------------+

The two pictures have the aspect of the CPU image (``scene.size``), so with the same
camera they frame exactly the same picture; in the live window the viewports take
all the height the widget strip and the caption leave (the 3D view shows more of the
scene above and below, the image view its background). The base font size follows
the window (see :mod:`explorer.app.sizes`), so the same layout reads on a laptop and
on a projector.
Rectangles are in pixels, origin at the bottom-left corner (VTK's display coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .sizes import DESK, Sizes
from .typeset import caption_height, caption_lines

Rect = tuple[float, float, float, float]  # x0, y0, x1, y1 in pixels

SLIDERS = (("azimuth", "elevation", "amplitude", "technique"), ("surface", "height", "texture", "renorm"))
TOGGLES = ("glyphs", "field", "displaced", "error_map", "mistake", "directx", "normal8", "point")
TOGGLE_LABELS = {
    "glyphs": "arrows",
    "field": "N\u2032 field",
    "displaced": "displaced 3D",
    "error_map": "error map",
    "mistake": "mistake n + D",
    "directx": "DirectX green",
    "normal8": "8-bit normals",
    "point": "point sampling",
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
        ``scene`` and/or ``image`` -> Rect of its viewport. With the widget strip the
        viewports take all the height the strip and the caption leave.
    pictures : dict
        ``scene`` and/or ``image`` -> Rect of the picture inside its viewport: the CPU
        image's aspect, as wide as the viewport, centred in its height. Both views frame
        exactly this rectangle with the scene's camera.
    side : Rect or None
        The text column (legend and readout; the caption too without the widget strip).
    controls : Rect or None
        The widget strip; without widgets, the filler under the views (or None).
    caption : Rect or None
        The caption band across the top of the window (a caption with the widget strip).
    caption_lines : list of (kind, text)
        The caption as drawn in the band (see :func:`explorer.app.typeset.caption_lines`).
    caption_font : int
        Font size of the caption band (never below ``control_font``).
    filler : Rect or None
        Room beside the views that nothing uses (a roomy layout's views narrower than the strip
        under them): the window paints it the panel's colour.
    sliders : dict
        Slider name -> (title position (x, top y), slider end points ((x0, y), (x1, y))).
    toggles : dict
        Toggle name -> (button Rect, label position (x, middle y)).
    control_font : int
        Font size of slider titles and toggle labels (the base font, or smaller where
        the strip is too narrow for it). No text of the window is smaller.
    """

    size: tuple[int, int]
    font: int
    views: dict = field(default_factory=dict)
    side: Rect | None = None
    controls: Rect | None = None
    sliders: dict = field(default_factory=dict)
    toggles: dict = field(default_factory=dict)
    control_font: int = 12
    pictures: dict = field(default_factory=dict)
    caption: Rect | None = None
    caption_lines: list = field(default_factory=list)
    caption_font: int = 12
    filler: Rect | None = None

    def normalized(self, rect: Rect) -> tuple[float, float, float, float]:
        """A pixel rectangle as a VTK viewport (fractions of the window)."""
        w, h = self.size
        return (rect[0] / w, rect[1] / h, rect[2] / w, rect[3] / h)


def base_font(width: int, height: int, sizes: Sizes = DESK) -> int:
    """Base font size in pixels: legible on a projector, proportional to the window."""
    return sizes.base_font(width, height)


STRIP_FONTS = 9.0  # height of the widget strip, in base fonts (two slider rows, the toggles, margins)
CAPTION_SHARE = 0.4  # the caption band takes at most this share of the height above the strip
STRIP_SHARE = 0.6  # a roomy strip (Sizes.roomy) takes at most this share of the window's height


def toggle_rows(rows: int) -> list[tuple[str, ...]]:
    """:data:`TOGGLES` in ``rows`` rows of consecutive toggles, as even in length as can be."""
    n = len(TOGGLES)
    cuts = [round(i * n / rows) for i in range(rows + 1)]
    return [TOGGLES[a:b] for a, b in zip(cuts, cuts[1:])]


def control_font(width: int, f: int, columns: int = 4, rows: int = 1) -> int:
    """Font of slider titles and toggle labels in a ``width``-pixel strip with base font ``f``, its sliders in
    ``columns`` columns and its toggles in ``rows`` rows."""
    cw = (width - 1.2 * f) / columns
    chars = max(sum(len(TOGGLE_LABELS[n]) for n in row) for row in toggle_rows(rows))
    per_row = max(len(row) for row in toggle_rows(rows))
    fit = (width - 1.2 * f) / (per_row * 2.2 + EM * chars)  # boxes and gaps ~2.2 em each
    return int(max(8, min(f, (cw - 0.7 * f) / (EM * TITLE_CHARS), fit)))


def strip_grid(width: int, f: int) -> tuple[int, int]:
    """(slider columns, toggle rows) of a strip that keeps its text at the base font ``f`` where it can:
    the most columns (4 to 2) whose titles fit at ``f``, then the fewest rows (1 to 3) whose toggles do."""
    columns = next((c for c in (4, 3) if control_font(width, f, c, 3) >= f), 2)
    rows = next((r for r in (1, 2) if control_font(width, f, columns, r) >= f), 3)
    return columns, rows


def _caption_band(caption, width, room, f, floor):
    """(lines, font, band height) of the caption across the window: the base font, smaller (not below
    ``floor``) only when it would take more than :data:`CAPTION_SHARE` of ``room``."""
    for cf in range(f, floor - 1, -1):
        pad = 0.5 * cf
        lines = caption_lines(caption, width - 2 * 1.2 * cf, cf)
        band = caption_height(lines, cf) + 2 * pad
        if band <= CAPTION_SHARE * room or cf == floor:
            return lines, cf, min(band, CAPTION_SHARE * room if cf == floor else band)
    raise AssertionError("unreachable")


def compute_layout(width: int, height: int, aspect: float = 1.0, panes: str = "both",
                   controls: bool = True, side: bool = True, caption: str | None = None,
                   sizes: Sizes = DESK) -> Layout:
    """The layout of a ``width`` x ``height`` window.

    Parameters
    ----------
    aspect : float
        Width / height of the CPU image; both pictures get this aspect.
    panes : {"both", "scene", "image"}
    controls : bool
        Reserve the bottom strip for the widgets (the live window). The views then take
        all the height the strip and the caption leave.
    side : bool
        Reserve the right column for legend and readout.
    caption : str, optional
        With ``controls``: a caption drawn in a band across the top of the window
        (lines that are one ``$...$`` formula are typeset). Without: in the side column.
    sizes : Sizes
        Text and arrow sizes (:data:`~explorer.app.sizes.PROJECTOR` for a room).
    """
    if panes not in ("both", "scene", "image"):
        raise ValueError(f"panes must be both, scene or image, got {panes!r}")
    if width < 64 or height < 64:
        raise ValueError(f"window size must be at least 64x64, got {width}x{height}")
    f = sizes.base_font(width, height)
    names = ("scene", "image") if panes == "both" else (panes,)
    side_w = min(max(round(18.5 * f), round(0.2 * width)), width // 2) if side else 0
    tall_side = controls and side and sizes.roomy  # the side column beside the strip too, from top to bottom
    strip_w = width - side_w if tall_side else width

    def strip_of(strip_w):
        """(columns, toggle rows, slider rows, control font, height) of a ``strip_w``-wide widget strip."""
        columns, rows = strip_grid(strip_w, f) if sizes.roomy else (4, 1)
        slider_rows = -(-sum(len(r) for r in SLIDERS) // columns)
        need = round((STRIP_FONTS + 3.0 * (slider_rows - 2) + 1.7 * (rows - 1)) * f)
        return columns, rows, slider_rows, control_font(strip_w, f, columns, rows), \
            min(need, int(STRIP_SHARE * height) if sizes.roomy else height // 2)

    columns, rows, slider_rows, cf, strip = strip_of(strip_w) if controls else (4, 1, 2, f, 0)
    cap_rect, cap_lines, cap_font, band, filler = None, [], cf, 0.0, None
    if controls and caption:
        cap_lines, cap_font, band = _caption_band(caption, width, height - strip, f, cf)
        cap_rect = (0, height - band, width, height)
    top = height - band
    if controls:
        free = top - strip
        view_w = max(1.0, min((strip_w if tall_side else width - side_w) / len(names), free * aspect))
        views = {name: (i * view_w, strip, (i + 1) * view_w, top) for i, name in enumerate(names)}
        pic_h = view_w / aspect
        y0 = strip + (free - pic_h) / 2
        pictures = {name: (r[0], y0, r[2], y0 + pic_h) for name, r in views.items()}
        x_side = len(names) * view_w
        side_rect = ((strip_w, 0, width, top) if tall_side else (x_side, strip, width, top)) if side else None
        if tall_side and x_side < strip_w - 0.5:  # views narrower than the strip under them
            filler = (x_side, strip, strip_w, top)
        bottom = (0, 0, strip_w, strip)
    else:
        view_h = max(1.0, min(height, (width - side_w) / (len(names) * aspect)))
        view_w = view_h * aspect
        views = {name: (i * view_w, height - view_h, (i + 1) * view_w, height) for i, name in enumerate(names)}
        pictures = dict(views)
        x_side = len(names) * view_w
        side_rect = (x_side, 0, width, height) if side else None
        bottom = (0, 0, x_side if side else width, height - view_h) if height - view_h > 1e-6 else None
    lay_sliders, lay_toggles = {}, {}
    if controls:
        m = 0.6 * f
        cw = (strip_w - 1.2 * f) / columns
        row_h = 3.0 * f
        for i, name in enumerate(n for row in SLIDERS for n in row):
            r, c = divmod(i, columns)
            y_title = strip - m - r * row_h  # top of the title text
            y_line = y_title - 1.95 * f
            x0 = 0.6 * f + c * cw
            lay_sliders[name] = ((x0 + 0.35 * f, y_title), ((x0 + 0.6 * f, y_line), (x0 + cw - 0.9 * f, y_line)))
        box = 1.15 * cf
        for r, row in enumerate(toggle_rows(rows)):
            y_box = strip - m - slider_rows * row_h - 0.5 * f - box - r * 1.7 * f
            widths = [box + 0.4 * cf + EM * cf * len(TOGGLE_LABELS[n]) for n in row]
            gap = max(0.0, (strip_w - 1.2 * f - sum(widths)) / len(row))
            x0 = 0.6 * f + gap / 2
            for name, tw in zip(row, widths):
                lay_toggles[name] = ((x0, y_box, x0 + box, y_box + box), (x0 + box + 0.4 * cf, y_box + box / 2))
                x0 += tw + gap
    return Layout((int(width), int(height)), f, views, side_rect, bottom, lay_sliders, lay_toggles, cf,
                  pictures, cap_rect, cap_lines, cap_font, filler)
