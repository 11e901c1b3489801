"""Drawing a snapshot: title bar, a row of labelled panels, the formula and the caption.

Every screenshot of a run has the same size (W x H, 16:9 by default), so they drop
straight onto slides::

    +--------------------------------------------------------------+
    | 5. The new normal            step 2/4        slide: New Normal |  title bar
    |   label 1            label 2 (red: wrong)   label 3 (green)    |
    |   [panel 1]          [panel 2]              [panel 3]          |  panels
    |            N' = N + Bu (N x Ov) - Bv (N x Ou)                  |  formula (mathtext)
    |  caption, wrapped, up to three lines                           |  caption
    +--------------------------------------------------------------+

Text uses the DejaVu fonts that ship with matplotlib (wide Unicode coverage: x, ',
subscripts), falling back to Pillow's built-in font. Formulas are matplotlib
mathtext on the Agg backend. No timestamps or other run-dependent pixels: the same
step at the same size gives the same bytes.
"""

from __future__ import annotations

import warnings
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..lighting import BACKGROUND

BG = (20, 22, 27)
PANEL_BG = (28, 31, 38)
TEXT = (236, 236, 236)
DIM = (150, 156, 168)
WRONG = (240, 96, 86)
RIGHT = (110, 205, 120)
ACCENT = (250, 200, 90)
MIN_TEXT_PX = 11  # no text on a slide is smaller than this (pixels): the layout gives text its room first


class TextClipped(UserWarning):
    """Text on a slide did not fit its room even at :data:`MIN_TEXT_PX`: it was cut (an added \u2026),
    or lines were dropped, or it runs outside its panel. Lesson checks turn it into an error."""


class TextShrunk(UserWarning):
    """A formula had to shrink below :data:`FORMULA_MIN_SCALE` of its strip's type size to fit: too small
    to read from the back of a room (write it flatter, or shorter)."""


FORMULA_MIN_SCALE = 0.7


def clipped(what: str) -> None:
    """Warn that ``what`` (the text, or where it is) did not fit on the slide."""
    warnings.warn(TextClipped(f"text does not fit on the slide: {what}"), stacklevel=3)


# ------------------------------------------------------------------ fonts and text


@lru_cache(maxsize=None)
def _font_path(mono: bool, bold: bool) -> str | None:
    try:
        import matplotlib

        name = "DejaVuSans" + ("Mono" if mono else "") + ("-Bold" if bold else "") + ".ttf"
        p = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / name
        return str(p) if p.is_file() else None
    except ImportError:  # pragma: no cover - matplotlib comes with pyvista
        return None


@lru_cache(maxsize=None)
def font(size: int, mono: bool = False, bold: bool = False):
    from PIL import ImageFont

    size = max(MIN_TEXT_PX, int(size))
    path = _font_path(mono, bold)
    if path:
        return ImageFont.truetype(path, size)
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # pragma: no cover - Pillow < 10.1
        return ImageFont.load_default()


def wrap(text: str, f, width: int) -> list[str]:
    """Greedy word wrap of ``text`` (explicit newlines kept) to ``width`` pixels in font ``f``."""
    lines: list[str] = []
    for para in text.split("\n"):
        line = ""
        for word in para.split(" "):
            trial = f"{line} {word}" if line else word
            if f.getlength(trial) <= width or not line:
                line = trial
            else:
                lines.append(line)
                line = word
        lines.append(line)
    return lines


def fit_lines(text: str, width: int, height: int, size: int, mono: bool = False, min_size: int = MIN_TEXT_PX):
    """The largest font size <= ``size`` at which ``text`` wraps into ``height`` pixels; (font, lines, line height)."""
    s = size
    while True:
        f = font(s, mono)
        lines = wrap(text, f, width)
        lh = int(round(s * 1.3))
        if len(lines) * lh <= height or s <= min_size:
            if len(lines) * lh > height:
                clipped(f"{len(lines)} lines of {text[:40]!r} in {height} px")
            return f, lines, lh
        s -= 1


# ------------------------------------------------------------------ formulas


def formula_image(tex: str, width: int, height: int, colour=TEXT, bg=BG) -> np.ndarray:
    """Render a mathtext formula centred in a (height, width, 3) uint8 strip, shrunk to fit."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    dpi = 100
    fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi, facecolor=np.array(bg) / 255)
    canvas = FigureCanvasAgg(fig)
    size_pt = height * 0.55 * 72 / dpi
    t = fig.text(0.5, 0.5, tex, ha="center", va="center", fontsize=size_pt, color=np.array(colour) / 255,
                 math_fontfamily="dejavusans")
    renderer = canvas.get_renderer()
    nominal = size_pt
    for _ in range(12):
        bb = t.get_window_extent(renderer)
        if bb.width <= 0.96 * width and bb.height <= 0.95 * height:
            break
        size_pt *= min(0.96 * width / max(bb.width, 1), 0.95 * height / max(bb.height, 1), 0.97)
        t.set_fontsize(size_pt)
    if size_pt < FORMULA_MIN_SCALE * nominal:
        warnings.warn(TextShrunk(f"formula drawn at {size_pt / nominal:.0%} of its size: {tex[:50]!r}"), stacklevel=2)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


# ------------------------------------------------------------------ images


def to_uint8(image) -> np.ndarray:
    """An (H, W, 3) uint8 image from float [0, 1] or uint8, gray or RGB(A)."""
    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = np.rint(np.clip(np.nan_to_num(a.astype(np.float64)), 0, 1) * 255).astype(np.uint8)
    if a.ndim == 2:
        a = np.repeat(a[..., None], 3, axis=2)
    return np.ascontiguousarray(a[..., :3])


def fit(image: np.ndarray, width: int, height: int) -> np.ndarray:
    """Scale ``image`` down (never up by more than an integer factor) to fit width x height, keeping its aspect."""
    from PIL import Image

    h, w = image.shape[:2]
    scale = min(width / w, height / h)
    if scale >= 1:
        k = int(scale)
        return np.repeat(np.repeat(image, k, axis=0), k, axis=1) if k > 1 else image
    size = (max(1, int(round(w * scale))), max(1, int(round(h * scale))))
    return np.asarray(Image.fromarray(image).resize(size, Image.LANCZOS))


def text_panel(rows, width: int, height: int, size: int) -> np.ndarray:
    """Monospace rows of text on the panel background, shrunk to fit."""
    from PIL import Image, ImageDraw

    text = "\n".join(rows)
    img = Image.new("RGB", (width, height), PANEL_BG)
    d = ImageDraw.Draw(img)
    pad = max(4, size // 2)
    s = size
    while s > MIN_TEXT_PX:
        f = font(s, mono=True)
        lh = int(round(s * 1.3))
        widest = max((f.getlength(r) for r in rows), default=0)
        if widest <= width - 2 * pad and lh * len(rows) <= height - 2 * pad:
            break
        s -= 1
    f = font(s, mono=True)
    lh = int(round(s * 1.3))
    lines = []  # at the floor, a row too wide wraps (its continuation indented) and rows that do not fit end in ...
    for r in text.split("\n"):
        if f.getlength(r) <= width - 2 * pad:
            lines.append(r)
        else:
            parts = wrap(" ".join(r.split()), f, width - 2 * pad - f.getlength("  "))
            lines += [parts[0]] + ["  " + p for p in parts[1:]]
    room = max(1, (height - 2 * pad) // lh)
    if len(lines) > room:
        clipped(f"{len(lines) - room + 1} of {len(lines)} rows of a text panel")
        lines = lines[:room - 1] + ["\u2026"]
    y = max(pad, (height - lh * len(lines)) // 2)
    for r in lines:
        d.text((pad, y), r, fill=TEXT, font=f)
        y += lh
    return np.asarray(img)


# ------------------------------------------------------------------ the whole snapshot


class Layout:
    """Pixel geometry of a W x H snapshot with ``n`` panels in rows of ``columns``."""

    def __init__(self, width: int, height: int, n: int, columns: int | None = None):
        self.width, self.height, self.n = width, height, n
        self.cols = max(1, min(n, columns or n))
        self.rows = -(-n // self.cols)
        # base text size; the smallest text drawn is 0.85 unit (labels, legends), so unit >= 13 keeps it >= 11 px
        self.unit = max(13, width // 64)
        self.title_h = int(self.unit * 1.9)
        self.label_h = int(self.unit * 1.5)
        self.formula_h = int(self.unit * 2.9)
        self.caption_h = int(self.unit * 1.3 * 3 + self.unit * 0.6)
        self.gap = max(2, width // 160)
        area = height - self.title_h - self.formula_h - self.caption_h - self.gap
        self.slot_h = area // self.rows - self.label_h
        self.slot_w = (width - self.gap * (self.cols + 1)) // self.cols

    @property
    def slot(self) -> tuple[int, int]:
        return max(8, self.slot_w), max(8, self.slot_h)

    def origin(self, i: int) -> tuple[int, int]:
        """Top-left corner of slot ``i`` (below its label)."""
        r, c = divmod(i, self.cols)
        sw, sh = self.slot
        return self.gap + c * (sw + self.gap), self.title_h + r * (sh + self.label_h) + self.label_h

    @property
    def panels_bottom(self) -> int:
        return self.title_h + self.rows * (self.slot[1] + self.label_h)


def compose(width: int, height: int, images, labels, verdicts, title: str, right_title: str,
            formula: str, caption: str, columns: int | None = None) -> np.ndarray:
    """Assemble rendered panel images (uint8) and text into one (height, width, 3) uint8 snapshot."""
    from PIL import Image, ImageDraw

    lay = Layout(width, height, len(images), columns)
    canvas = Image.new("RGB", (width, height), BG)
    d = ImageDraw.Draw(canvas)
    u = lay.unit

    # Title bar: lesson title on the left, step and slide on the right.
    d.rectangle((0, 0, width, lay.title_h - 1), fill=(32, 35, 44))
    ft = font(int(u * 1.05), bold=True)
    fr = font(int(u * 0.9))
    if ft.getlength(title) > width - fr.getlength(right_title) - 2 * u:  # narrow: the step number, not the slide
        right_title = right_title.split("  \u00b7  ")[0]
    rw = int(fr.getlength(right_title))
    d.text((u // 2, (lay.title_h - u * 1.05) / 2 - u * 0.1), _clip(title, ft, width - rw - 2 * u), fill=TEXT, font=ft)
    d.text((width - rw - u // 2, (lay.title_h - u * 0.9) / 2 - u * 0.1), right_title, fill=DIM, font=fr)

    # Panels, centred in their slots, labels above.
    sw, sh = lay.slot
    for i, (img, label, verdict) in enumerate(zip(images, labels, verdicts)):
        img = fit(to_uint8(img), sw, sh)
        x0, y0 = lay.origin(i)
        ih, iw = img.shape[:2]
        px = x0 + (sw - iw) // 2
        py = y0 + (sh - ih) // 2
        canvas.paste(Image.fromarray(img), (px, py))
        if verdict:
            colour = WRONG if verdict == "wrong" else RIGHT
            d.rectangle((px - 2, py - 2, px + iw + 1, py + ih + 1), outline=colour, width=max(1, u // 8))
        else:
            colour = TEXT
        if label or verdict:
            label, fl = panel_label(label, verdict, sw, u)
            lw = fl.getlength(label)
            d.text((x0 + (sw - lw) / 2, py - lay.label_h + (lay.label_h - u) / 2), label, fill=colour, font=fl)

    # Formula strip and caption.
    y = lay.panels_bottom + lay.gap
    if formula:
        strip = formula_image(formula, width - 2 * u, lay.formula_h, colour=ACCENT)
        canvas.paste(Image.fromarray(strip), (u, y))
    y += lay.formula_h
    f, lines, lh = fit_lines(caption, width - 2 * u, lay.caption_h - u // 3, u)
    for k, line in enumerate(lines):
        d.text((u, y + k * lh), line, fill=TEXT, font=f)
    return np.asarray(canvas)


def panel_label(label: str, verdict: str | None, width: int, unit: int):
    """The label drawn above a panel and its font: ``\u2717 WRONG: label`` / ``\u2713 RIGHT: label`` in bold at
    0.95 unit, shrunk to fit ``width`` down to :data:`MIN_TEXT_PX`; where that is not enough the mark stays
    and the word WRONG / RIGHT goes (the colour and the frame still say it); only then is it cut."""
    mark = {"wrong": ("\u2717 WRONG: ", "\u2717 "), "right": ("\u2713 RIGHT: ", "\u2713 ")}.get(verdict, ("", ""))
    for prefix in dict.fromkeys(mark):
        text = prefix + label
        for size in range(max(MIN_TEXT_PX, int(unit * 0.95)), MIN_TEXT_PX - 1, -1):
            f = font(size, bold=True)
            if f.getlength(text) <= width:
                return text, f
    f = font(MIN_TEXT_PX, bold=True)
    return _clip(mark[1] + label, f, width), f


def _clip(text: str, f, width: int) -> str:
    if f.getlength(text) <= width:
        return text
    clipped(repr(text))
    while text and f.getlength(text + "\u2026") > width:
        text = text[:-1]
    return text + "\u2026"


# ------------------------------------------------------------------ plots


def plot_image(draw, width: int, height: int, unit: int, figure: bool = False) -> np.ndarray:
    """Run ``draw(ax)`` (or ``draw(fig)``) on a dark-themed Agg figure of width x height pixels."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    dpi = 100
    fs = max(MIN_TEXT_PX / 0.85, unit * 0.72) * 72 / dpi  # points; the legend (0.85 fs) stays >= MIN_TEXT_PX
    rc = {
        "font.family": "DejaVu Sans", "font.size": fs, "axes.titlesize": fs * 1.05, "axes.labelsize": fs,
        "xtick.labelsize": fs * 0.9, "ytick.labelsize": fs * 0.9, "legend.fontsize": fs * 0.85,
        "text.color": "#ececec", "axes.labelcolor": "#ececec", "xtick.color": "#c8c8c8", "ytick.color": "#c8c8c8",
        "axes.edgecolor": "#8a8f9a", "axes.facecolor": "#1c1f26", "figure.facecolor": "#1c1f26",
        "grid.color": "#3a3f4a", "legend.facecolor": "#262a33", "legend.edgecolor": "#555b66",
        "mathtext.fontset": "dejavusans", "svg.hashsalt": "bump-explorer", "lines.linewidth": max(1.0, unit / 12),
    }
    with matplotlib.rc_context(rc):
        fig = Figure(figsize=(width / dpi, height / dpi), dpi=dpi)
        canvas = FigureCanvasAgg(fig)
        if figure:
            draw(fig)
        else:
            ax = fig.add_subplot(1, 1, 1)
            ax.grid(True, linewidth=0.5)
            draw(ax)
        try:
            with warnings.catch_warnings():  # a too-small figure cannot be laid out; draw it as it is
                warnings.simplefilter("ignore", UserWarning)
                fig.tight_layout(pad=0.4)
        except Exception:  # noqa: BLE001 - as above
            pass
        canvas.draw()
        outside_figure(fig, canvas.get_renderer(), width, height)
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def outside_figure(fig, renderer, width: int, height: int) -> None:
    """Warn (:class:`TextClipped`) where what a drawn figure shows (each axes with its ticks, labels,
    title and legend, as matplotlib lays them out; and the figure's own texts) runs past its edges."""
    boxes = [(ax.get_title() or ax.get_ylabel() or "an axes", ax.get_tightbbox(renderer)) for ax in fig.axes]
    boxes += [(t.get_text(), t.get_window_extent(renderer)) for t in fig.texts if t.get_visible() and t.get_text()]
    for name, bb in boxes:
        if bb is not None and (bb.x0 < -1 or bb.y0 < -1 or bb.x1 > width + 1 or bb.y1 > height + 1):
            clipped(f"the plot {name[:40]!r} runs outside its panel")


# ------------------------------------------------------------------ heat maps and equations


def heat_map(values_image, mask, vmin: float, vmax: float, title: str, unit: int, background=BACKGROUND):
    """(H, W + bar, 3) uint8: a scalar image with a titled colour bar (:func:`explorer.render.image.heatmap`)."""
    from ..render.image import heatmap

    w = values_image.shape[1]
    bar_w = max(48, w // 5)
    font_px = max(MIN_TEXT_PX, int(unit * 0.75))
    f = font(font_px)
    return heatmap(values_image, mask, vmin, vmax, _clip(title, f, bar_w - 4), font_px, bar_w,
                   bar_top=0.12, text=TEXT, background=background, typeface=f)


def heat_map_below(values_image, mask, vmin: float, vmax: float, title: str, font_px: int, typeface,
                   background=BACKGROUND) -> np.ndarray:
    """(H + bar, W, 3) uint8: a scalar image with its colour bar under it, ``title`` on the bar's left and
    the bar labelled at vmin, the middle and vmax, for a slot taller than wide (the bar beside it would
    leave empty bands above and below)."""
    from PIL import Image, ImageDraw

    from ..render.image import colormap

    h, w = values_image.shape
    span = max(vmax - vmin, 1e-12)
    img = colormap((np.nan_to_num(values_image) - vmin) / span)
    img[~mask] = background
    bar_h = int(3.2 * font_px)
    canvas = np.empty((h + bar_h, w, 3))
    canvas[:h] = img
    canvas[h:] = background
    pad = font_px // 2
    tw = int(max(typeface.getlength(t) for t in title.split("\n"))) + 2 * pad
    x0, x1 = tw + pad, w - int(typeface.getlength(f"{vmax:.3g}") / 2) - pad
    y0 = h + pad
    bh = max(5, font_px // 2 + 2)
    if x1 > x0 + 8:
        canvas[y0:y0 + bh, x0:x1] = colormap(np.linspace(0, 1, x1 - x0))[None, :, :]
    pil = Image.fromarray(np.rint(canvas * 255).astype(np.uint8))
    d = ImageDraw.Draw(pil)
    for frac in (0.0, 0.5, 1.0):
        d.text((x0 + frac * (x1 - x0), y0 + bh + 2), f"{vmin + frac * span:.3g}", fill=TEXT, font=typeface, anchor="ma")
    for k, line in enumerate(title.split("\n")):
        d.text((pad, y0 + k * 1.2 * font_px), line, fill=TEXT, font=typeface)
    return np.asarray(pil)


def equations_image(lines, width: int, height: int, unit: int) -> np.ndarray:
    """Lines of mathtext, left-aligned one under the other on the panel background, shrunk to fit."""
    def draw(fig):
        n = max(len(lines), 1)
        size = min(unit * 1.05, height / n / 1.9) * 72 / 100
        texts = [fig.text(0.04, 1 - (k + 0.75) / n * 0.96, line, ha="left", va="center", fontsize=size,
                          color="#ececec") for k, line in enumerate(lines)]
        renderer = fig.canvas.get_renderer()
        widest = max(t.get_window_extent(renderer).width for t in texts)
        if widest > 0.94 * width:
            for t in texts:
                t.set_fontsize(size * 0.94 * width / widest)

    return plot_image(draw, width, height, unit, figure=True)
