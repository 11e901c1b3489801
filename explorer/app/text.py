"""Words on screen: the legend's formulas, the probe readout, key help, font lookup (pure; no VTK).

The formulas are the lecture's, with N = Ou x Ov unnormalized and n the unit normal
(see :mod:`explorer.bump`). Text uses a DejaVu Sans font file when one is found (it
has the symbols x, partial, prime, dot); otherwise VTK's built-in Arial and ASCII
spellings of the same formulas.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np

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

# Technique -> the formula its picture shades with.
FORMULAS = {
    "none": "N\u2032 = n  (no bump)",
    "blinn": "N\u2032 = Ou\u00d7Ov + D per pixel",
    "offset-map": "N\u2032 = Ou\u00d7Ov + D, (Bu,Bv) stored",
    "normal-map": "N\u2032\u00b7L in tangent space",
    "rotation": "N\u2032 = R(q) n, q stored",
    "emboss": "N\u00b7L + k[B(u,v) \u2212 B(u+\u0394)]",
    "displacement": "O\u2032 = O + aBn, own normal",
}
MISTAKE_FORMULA = "N\u2032 = n + D  (the mistake)"
# The techniques whose picture the mistake changes (their N' is Blinn's, baked or not; see
# explorer.bump.BlinnTerms.normal). Emboss has no normal, displacement its own, none no bump:
# the mistake moves only the arrows there, and the readout says so.
MISTAKE_TECHNIQUES = ("blinn", "offset-map", "normal-map", "rotation")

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


def plain(text: str, unicode_ok: bool) -> str:
    """``text`` as is, or with its symbols spelled in ASCII when no Unicode font is available."""
    if unicode_ok:
        return text
    return "".join(_ASCII.get(ch, ch) for ch in text)


def legend_lines(mistake: bool, displaced: bool, glyphs: bool, field: bool,
                 glyph_scale: float = 1.0) -> list[tuple[str, tuple]]:
    """(text, colour) lines naming each arrow shown, with its formula (and the arrows' scale when
    they are drawn shorter than to scale, to fit the view)."""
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
    if glyphs and glyph_scale < 0.995:  # what rounds to 1.00 is drawn to scale
        from .fonts import DIM

        out.append((f"arrows scaled {glyph_scale:.2f}\u00d7 to fit", DIM))
    return out


def _fmt(x: float, digits: int = 3) -> str:
    x = float(x)
    if not math.isfinite(x):
        return "nan"
    if x != 0 and (abs(x) >= 1e4 or abs(x) < 10 ** -digits):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}f}"


def readout_lines(probe, vectors: dict, scene, seen: bool | None, error_deg: float | None,
                  back: bool = False, technique: bool = True) -> list[str]:
    """The live numbers at the probe.

    Parameters
    ----------
    probe : (u, v)
    vectors : dict
        The probe's ``point``, ``bu``, ``bv``, ``D``, ``N``, ``N'``, ``angle`` (degrees between n and
        N') and ``error`` (degrees between N' and the exact displaced normal).
    scene : Scene
        Its light gives L at the probe's point.
    seen : bool or None
        Whether the CPU image sees the probe (None: no image shown).
    error_deg : float or None
        The technique's angle error at the probe's pixel (shown with the error map).
    back : bool
        The probe's pixel sees the surface's back: the image lights it by -N', as VTK does.
    technique : bool
        End with the technique's name and formula.
    """
    u, v = probe
    light_dir = np.asarray(scene.light.direction_to(vectors["point"]), dtype=np.float64)  # unit L at the probe
    n_p = np.asarray(vectors["N'"], dtype=np.float64)
    length = float(np.linalg.norm(n_p))
    ndl = float(np.dot(n_p / length, light_dir)) if length > 0 else 0.0
    lines = [
        f"u = {u:.3f}   v = {v:.3f}",
        f"Bu = {_fmt(vectors['bu'], 2)}   Bv = {_fmt(vectors['bv'], 2)}",
        f"a = {_fmt(scene.effective_amplitude, 4)}   \u2016D\u2016 = {_fmt(np.linalg.norm(vectors['D']))}",
        f"\u2220(N, N\u2032) = {vectors['angle']:.2f}\u00b0",
        f"\u2220(N\u2032, exact) = {vectors['error']:.2f}\u00b0",
        f"N\u2032\u00b7L = {ndl:.3f}",
    ]
    if back:
        lines.append("(the back is seen here: lit by \u2212N\u2032)")
    if seen is False:
        lines.append("(the probe is hidden in the image)")
    elif error_deg is not None:
        lines.append(f"image error here: {error_deg:.2f}\u00b0")
    if technique:
        formula = MISTAKE_FORMULA if scene.mistake and scene.technique in MISTAKE_TECHNIQUES else FORMULAS[scene.technique]
        lines.append(f"technique: {scene.technique}")
        lines.append(f"  {formula}")
    if scene.mistake and scene.technique not in MISTAKE_TECHNIQUES:
        lines.append(f"(the mistake moves the arrows only: {scene.technique} has no N = Ou \u00d7 Ov to mistake)")
    return lines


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
