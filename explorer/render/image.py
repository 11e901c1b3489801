"""Images out of the renderer: error heat maps with a colour bar, captions, atomic PNG writes.

Text is drawn with Pillow (already a dependency of PyVista, declared explicitly in
``pyproject.toml`` because we use it directly): its built-in scalable font needs no
font files on the machine.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..lighting import BACKGROUND

# A perceptually ordered ramp (inferno-like), from black through purple and orange to pale yellow.
_RAMP = np.array(
    [[0.0, 0.0, 0.02], [0.26, 0.04, 0.41], [0.58, 0.15, 0.40], [0.87, 0.32, 0.23], [0.99, 0.65, 0.04], [0.99, 1.0, 0.64]]
)


def colormap(t) -> np.ndarray:
    """Map t in [0, 1] (any shape) to RGB (..., 3) along the ramp."""
    t = np.clip(np.nan_to_num(np.asarray(t, dtype=np.float64)), 0, 1) * (len(_RAMP) - 1)
    i = np.minimum(t.astype(int), len(_RAMP) - 2)
    f = (t - i)[..., None]
    return _RAMP[i] * (1 - f) + _RAMP[i + 1] * f


def font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has only the fixed bitmap font
        return ImageFont.load_default()


def heatmap(values_image, mask, vmin: float, vmax: float, title: str, font_px: int, bar_width: int,
            bar_top: float = 0.08, text=(235, 235, 235), background=BACKGROUND, typeface=None,
            top_note: str | None = None) -> np.ndarray:
    """An (H, W + bar_width, 3) uint8 image: scalars through :func:`colormap`, with a labelled colour bar.

    Values outside [vmin, vmax] saturate; pixels outside ``mask`` get ``background``.
    The bar is labelled at vmin, the middle and vmax, with ``title`` (one line per
    ``\\n``) above it and ``top_note`` (what vmax is, e.g. ``p99``) under the vmax label, in
    ``typeface`` (a PIL font; Pillow's own at ``font_px`` by default).
    """
    from PIL import Image, ImageDraw

    h, w = values_image.shape
    span = max(vmax - vmin, 1e-12)
    img = colormap((np.nan_to_num(values_image) - vmin) / span)
    img[~mask] = background
    canvas = np.empty((h, w + bar_width, 3))
    canvas[:, :w] = img
    canvas[:, w:] = background
    titles = title.split("\n")
    y0 = min(max(int(bar_top * h), int((1.2 * len(titles) + 1.0) * font_px) + 1), h // 2)  # room for the title
    y1 = max(int(0.92 * h), y0 + 1)
    x0 = w + max(4, bar_width // 9)
    bw = max(5, bar_width // 7)
    if y1 <= h:
        canvas[y0:y1, x0 : x0 + bw] = colormap(np.linspace(1, 0, y1 - y0))[:, None, :]
    pil = Image.fromarray(np.rint(canvas * 255).astype(np.uint8))
    d = ImageDraw.Draw(pil)
    f = typeface or font(font_px)
    for frac in (0.0, 0.5, 1.0):
        y = y1 - frac * (y1 - y0)
        d.text((x0 + bw + 3, y - font_px * 0.55), f"{vmin + frac * span:.3g}", fill=text, font=f)
    if top_note:
        d.text((x0 + bw + 3, y0 + font_px * 0.6), top_note, fill=text, font=f)
    for k, line in enumerate(titles):
        d.text((w + 3, max(1, y0 - font_px * (1.2 * (len(titles) - k) + 0.9))), line, fill=text, font=f)
    return np.asarray(pil)


def deg_text(x: float) -> str:
    """An angle in degrees as the error maps print it (three significant digits): the one format for a
    number a slide's caption quotes from its error map, so the two read the same."""
    return f"{float(x):.3g}"


def error_scale(errors, vmax: float | None = None) -> tuple[float, str | None]:
    """The top of an error map's colour scale and what the bar says of it: ``vmax`` as given (no note),
    or the 99th percentile of ``errors`` (at least 0.01 degree), noted ``p99``."""
    if vmax is not None:
        return float(vmax), None
    errors = np.asarray(errors)
    return max(float(np.percentile(errors, 99)) if errors.size else 1.0, 0.01), "p99"


def error_heatmap(error_deg_image, mask, vmax: float | None = None, background=BACKGROUND,
                  font_px: int | None = None, top: float | None = None, bar_width: int | None = None,
                  typeface=None) -> np.ndarray:
    """An (H, W + bar, 3) float image: the angle error as colours, with a labelled colour bar in degrees.

    ``vmax`` defaults to the 99th percentile of the error (at least 0.01 degree), so a
    few outliers do not wash out the picture; values above it saturate. The bar says
    so: its top is labelled ``p99`` (when it is the percentile), and the largest error
    is written under the title, ``max ...`` (:func:`deg_text`): the largest of the pixels, or
    ``top`` (a measurement over the whole surface that a caption quotes as well). ``bar_width``
    and ``typeface`` (a PIL font) size the bar and its text.
    """
    err = np.where(mask, np.nan_to_num(error_deg_image), 0.0)
    vmax, note = error_scale(err[mask], vmax)
    if top is None:
        top = float(err[mask].max()) if mask.any() else 0.0
    h, w = err.shape
    font_px = font_px or max(9, h // 28)
    bar = bar_width or max(60, w // 6, int(5.5 * font_px))
    img = heatmap(err, mask, 0.0, vmax, f"error, deg\nmax {deg_text(top)}", font_px, bar,
                  background=background, top_note=note, typeface=typeface)
    return img.astype(np.float64) / 255.0


def caption(image, lines, scale: float = 1.0) -> np.ndarray:
    """Draw text lines on a strip under ``image`` (float (H, W, 3) or uint8); returns uint8."""
    from PIL import Image, ImageDraw

    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = np.rint(np.clip(a, 0, 1) * 255).astype(np.uint8)
    h, w = a.shape[:2]
    size = max(10, int(scale * max(w, 400) / 42))
    f = font(size)
    strip = int(len(lines) * size * 1.35 + size * 0.6)
    out = Image.new("RGB", (w, h + strip), (20, 22, 27))
    out.paste(Image.fromarray(a[..., :3]), (0, 0))
    d = ImageDraw.Draw(out)
    for i, line in enumerate(lines):
        d.text((size // 2, h + size // 3 + i * size * 1.35), line, fill=(240, 240, 240), font=f)
    return np.asarray(out)


def as_uint8(image) -> np.ndarray:
    """An image as uint8 (floats in [0, 1] rounded, NaN as 0)."""
    a = np.asarray(image)
    if a.dtype != np.uint8:
        a = np.rint(np.clip(np.nan_to_num(a), 0, 1) * 255).astype(np.uint8)
    return a


def png_bytes(image) -> bytes:
    """The bytes of a PNG of an RGB image (float in [0, 1] or uint8), for :func:`explorer.outputs.write_files`."""
    import io

    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(as_uint8(image)).save(buf, format="PNG")
    return buf.getvalue()


def write_png(path, image) -> Path:
    """Write an RGB image atomically (temp file, then rename): nothing half-written on failure."""
    from ..outputs import write_files

    path = Path(path)
    write_files({path: png_bytes(image)})  # a missing folder is created (and removed again on failure)
    return path
