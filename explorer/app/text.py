"""Words on screen: the legend's formulas, key help, font lookup (pure; no VTK; the readout is
:mod:`explorer.app.panel_model`'s).

The formulas are the lecture's, with N = Ou x Ov unnormalized and n the unit normal
(see :mod:`explorer.bump`). Text uses a DejaVu Sans font file when one is found (it
has the symbols x, partial, prime, dot); otherwise VTK's built-in Arial and ASCII
spellings of the same formulas.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from ..render.techniques import TECHNIQUES

# Arrow name -> (colour, legend text with the formula). Colours: u red and v green as on axes,
# normals blue, the offset amber, the perturbed normal magenta, the light pale yellow.
ARROWS = {
    "Ou": ((0.96, 0.33, 0.28), "Ou = \u2202O/\u2202u"),
    "Ov": ((0.35, 0.86, 0.38), "Ov = \u2202O/\u2202v"),
    "N": ((0.36, 0.62, 1.00), "N = Ou \u00d7 Ov"),
    "D": ((1.00, 0.78, 0.16), "D = a[Bu (n\u00d7Ov) \u2212 Bv (n\u00d7Ou)]"),
    "N'": ((0.98, 0.42, 0.95), "N\u2032 = N + D"),
    "L": ((1.00, 1.00, 0.80), "L  towards the light"),
    "exact": ((0.72, 0.72, 0.72), "exact normal of O + aBn"),
}
MISTAKE_LEGEND = {"N": "n = N/\u2016N\u2016  (the mistake)", "N'": "N\u2032 = n + D  (the mistake)"}

# Technique -> the formula its picture shades with, and with the mistake where it changes the picture
# (each technique module's own lines; see explorer.render.techniques.base.Technique).
FORMULAS = {name: t.formula for name, t in TECHNIQUES.items()}
MISTAKE_FORMULAS = {name: t.mistake_formula for name, t in TECHNIQUES.items() if t.mistake_formula}
MISTAKE_TECHNIQUES = tuple(MISTAKE_FORMULAS)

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


# VTK reads a plain "|" in a text actor's string as MathText's column separator and drops it ("N / |N|" drew
# as "N /N"); the Latin letter dental click draws the same upright bar in DejaVu Sans and is left alone.
BAR = "\u01c0"


def plain(text: str, unicode_ok: bool) -> str:
    """``text`` as VTK should draw it: as is but for "|" (drawn as :data:`BAR`), or with its symbols
    spelled in ASCII when no Unicode font is available."""
    if unicode_ok:
        return text.replace("|", BAR)
    return "".join(_ASCII.get(ch, ch) for ch in text)


def legend_lines(mistake: bool, displaced: bool, glyphs: bool, field: bool,
                 glyph_scale: float = 1.0, outside: bool = False) -> list[tuple[str, tuple]]:
    """(text, colour) lines naming each arrow shown, with its formula (and the arrows' scale when
    they are drawn shorter than to scale, to fit the view; ``outside``: that even the shortest
    readable arrows leave the view)."""
    if not glyphs and not field:
        return [("arrows hidden (g shows them)", (0.7, 0.7, 0.7))]
    names = ["Ou", "Ov", "N", "D", "N'", "L"] if glyphs else ["N'"]
    if displaced and glyphs:
        names.append("exact")
    out = []
    for name in names:
        colour, text = ARROWS[name]
        if mistake and name in MISTAKE_LEGEND:
            text = MISTAKE_LEGEND[name]
        out.append((text, colour))
    if field:
        out.append(("field: unit N\u2032 over the surface", ARROWS["N'"][0]))
    if glyphs and (glyph_scale < 0.995 or outside):  # what rounds to 1.00 is drawn to scale
        from .fonts import DIM

        if outside:  # short: the side column is as wide as D's formula
            out.append((f"arrows {glyph_scale:.2f}\u00d7, out of view" if glyph_scale < 0.995 else "arrows out of view",
                        DIM))
        else:
            out.append((f"arrows scaled {glyph_scale:.2f}\u00d7 to fit", DIM))
    return out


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
