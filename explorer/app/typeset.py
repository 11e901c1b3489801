"""Setting text in the window's font: finding DejaVu Sans, a VTK text property set to it, ASCII
spellings without it, measuring and wrapping lines and the sizes of typeset formulas (pure but for
:func:`style_text`, which sets a VTK text property; VTK is imported by the caller).

Text uses a DejaVu Sans font file when one is found (it has the symbols x, partial, prime, dot);
otherwise VTK's built-in Arial and ASCII spellings of the same text (:func:`plain`).
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

_ASCII = {"\u2202": "d", "\u00d7": "x", "\u2212": "-", "\u2032": "'", "\u00b7": ".", "\u0394": "d", "\u00b0": " deg",
          "\u2220": "angle", "\u2016": "|", "\u2014": "-", "\u2190": "<-", "\u2192": "->", "\u2191": "up", "\u2193": "down"}

_FONT_PLACES = (
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/Library/Fonts/DejaVuSans.ttf",
)


@lru_cache(maxsize=1)
def font_file() -> str | None:
    """A Unicode-capable TrueType font: DejaVu Sans from the system or from matplotlib, else None."""
    for p in _FONT_PLACES:
        if Path(p).is_file():
            return p
    try:
        import matplotlib

        p = Path(matplotlib.get_data_path()) / "fonts" / "ttf" / "DejaVuSans.ttf"
        if p.is_file():
            return str(p)
    except Exception:  # matplotlib missing or broken: fall back to ASCII text
        pass
    return None


def style_text(tp, size: int, colour, bold: bool = False) -> None:
    """Set a VTK text property: DejaVu Sans if found, ``size`` in pixels, ``colour``."""
    path = font_file()
    if path:
        import vtk

        tp.SetFontFamily(vtk.VTK_FONT_FILE)
        tp.SetFontFile(path)
    tp.SetFontSize(int(size))
    tp.SetColor(*colour)
    tp.SetBold(bold)


# VTK reads a plain "|" in a text actor's string as MathText's column separator and drops it ("N / |N|" drew
# as "N /N"); the Latin letter dental click draws the same upright bar in DejaVu Sans and is left alone.
BAR = "\u01c0"


def plain(text: str, unicode_ok: bool) -> str:
    """``text`` as VTK should draw it: as is but for "|" (drawn as :data:`BAR`), or with its symbols
    spelled in ASCII when no Unicode font is available."""
    if unicode_ok:
        return text.replace("|", BAR)
    return "".join(_ASCII.get(ch, ch) for ch in text)


@lru_cache(maxsize=8)
def _pil_font(px: int):
    path = font_file()
    if path is None:
        return None
    from PIL import ImageFont

    return ImageFont.truetype(path, int(px))


@lru_cache(maxsize=4096)
def text_width(text: str, font_px: float) -> float:
    """Width in pixels of one line of ``text`` in DejaVu Sans at ``font_px`` (about 0.55 em a character without it)."""
    f = _pil_font(max(1, int(round(font_px))))
    if f is None:
        return 0.55 * font_px * len(text)
    return float(f.getlength(text))


def is_formula(line: str) -> bool:
    """A line that is one mathtext formula, ``$...$`` (typeset, never wrapped)."""
    line = line.strip()
    return len(line) > 2 and line.startswith("$") and line.endswith("$")


@lru_cache(maxsize=256)
def formula_size(tex: str, font_px: int) -> tuple[float, float]:
    """(width, height) in pixels of the mathtext ``tex`` typeset at ``font_px`` (as VTK draws it, 72 dpi)."""
    try:
        from matplotlib.font_manager import FontProperties
        from matplotlib.mathtext import MathTextParser

        w, h, _d, *_ = MathTextParser("path").parse(tex, dpi=72, prop=FontProperties(size=font_px,
                                                                                        math_fontfamily="dejavusans"))
        return float(w), float(h)
    except Exception:  # no matplotlib, or a formula it cannot parse: measured as its plain spelling
        return text_width(tex.replace("$", ""), font_px), 1.2 * font_px


def split_formula(tex: str, width_px: float, font_px: int) -> list[str]:
    """A formula too wide for ``width_px`` split at its ``\\quad`` gaps into formulas that fit (as far as they can)."""
    if formula_size(tex, font_px)[0] <= width_px:
        return [tex]
    body = tex.strip()[1:-1]
    parts = [p.strip().strip("\\,").strip() for p in body.replace("\\qquad", "\\quad").split("\\quad")]
    parts = [p for p in parts if p]
    if len(parts) < 2:
        return [tex]
    out, cur = [], ""
    for p in parts:
        trial = f"{cur} \\quad {p}" if cur else p
        if cur and formula_size(f"${trial}$", font_px)[0] > width_px:
            out.append(f"${cur}$")
            cur = p
        else:
            cur = trial
    out.append(f"${cur}$")
    return out


def wrap(text: str, width_px: float, font_px: float) -> list[str]:
    """Greedy word wrap of ``text`` into lines no wider than ``width_px`` (measured in DejaVu Sans)."""
    out = []
    for para in str(text).splitlines() or [""]:
        words, line = para.split(" "), ""
        for w in words:
            trial = f"{line} {w}" if line else w
            if line and text_width(trial, font_px) > width_px:
                out.append(line)
                line = w
            else:
                line = trial
        out.append(line)
    return out


def caption_lines(caption: str | None, width_px: float, font_px: int) -> list[tuple[str, str]]:
    """The caption as drawn: ("text", line) wrapped to ``width_px`` and ("formula", tex) lines, in order."""
    if not caption:
        return []
    out = []
    for para in str(caption).splitlines():
        if is_formula(para):
            out.extend(("formula", f) for f in split_formula(para.strip(), width_px, formula_font(font_px)))
        else:
            out.extend(("text", line) for line in wrap(para, width_px, font_px))
    return out


TEXT_LINE = 1.3  # line pitch of text, in font sizes
FORMULA_PAD = 0.4  # space above and below a typeset formula, in font sizes
FORMULA_SCALE = 1.3  # typeset formulas are this much larger than the text around them (as on the slides)


def formula_font(font_px: int) -> int:
    """Font size of a typeset formula beside text of ``font_px``."""
    return int(round(FORMULA_SCALE * font_px))


def caption_height(lines, font_px: int) -> float:
    """Height in pixels of :func:`caption_lines` ``lines`` drawn at ``font_px``."""
    h = 0.0
    for kind, line in lines:
        h += TEXT_LINE * font_px if kind == "text" else formula_size(line, formula_font(font_px))[1] + 2 * FORMULA_PAD * font_px
    return h
