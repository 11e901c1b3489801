"""Words on screen: the legend's formulas, the probe readout, key help, font lookup (pure; no VTK).

The formulas are the lecture's, with N = Ou x Ov unnormalized and n the unit normal
(see :mod:`explorer.bump`). Text uses a DejaVu Sans font file when one is found (it
has the symbols x, partial, prime, dot); otherwise VTK's built-in Arial and ASCII
spellings of the same formulas.
"""

from __future__ import annotations

import math
import textwrap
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


def legend_lines(mistake: bool, displaced: bool, glyphs: bool, field: bool) -> list[tuple[str, tuple]]:
    """(text, colour) lines naming each arrow shown, with its formula."""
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
    return out


def _fmt(x: float, digits: int = 3) -> str:
    x = float(x)
    if not math.isfinite(x):
        return "nan"
    if x != 0 and (abs(x) >= 1e4 or abs(x) < 10 ** -digits):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}f}"


def readout_lines(probe, vectors: dict, light_dir, scene, seen: bool | None, error_deg: float | None) -> list[str]:
    """The live numbers at the probe.

    Parameters
    ----------
    probe : (u, v)
    vectors : dict
        The probe's ``bu``, ``bv``, ``D``, ``N``, ``N'``, ``angle`` (degrees between n and N') and
        ``error`` (degrees between N' and the exact displaced normal).
    light_dir : (3,)
        Unit L at the probe.
    seen : bool or None
        Whether the CPU image sees the probe (None: no image shown).
    error_deg : float or None
        The technique's angle error at the probe's pixel (shown with the error map).
    """
    u, v = probe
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
    if seen is False:
        lines.append("(the probe is hidden in the image)")
    elif error_deg is not None:
        lines.append(f"image error here: {error_deg:.2f}\u00b0")
    formula = MISTAKE_FORMULA if scene.mistake and scene.technique in ("blinn", "offset-map") else FORMULAS[scene.technique]
    lines.append(f"technique: {scene.technique}")
    lines.append(f"  {formula}")
    return lines


def wrap(text: str, width_px: float, font_px: float) -> list[str]:
    """Greedy word wrap for a proportional font about 0.55 em per character."""
    chars = max(8, int(width_px / (0.55 * font_px)))
    out = []
    for para in str(text).splitlines() or [""]:
        out.extend(textwrap.wrap(para, chars) or [""])
    return out
