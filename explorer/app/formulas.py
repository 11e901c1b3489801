"""The lecture's formulas as the window shows them: each arrow's (with its colour), each technique's, the
mistake's, and the legend's lines (pure; no VTK; the readout is :mod:`explorer.app.panel_model`'s).

The formulas are the lecture's, with N = Ou x Ov unnormalized and n the unit normal (see
:mod:`explorer.bump`); without a Unicode font they are drawn in ASCII (:func:`explorer.app.typeset.plain`).
"""

from __future__ import annotations

from ..render.techniques import TECHNIQUES
from .colours import DIM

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
        if outside:  # short: the side column is as wide as D's formula
            out.append((f"arrows {glyph_scale:.2f}\u00d7, out of view" if glyph_scale < 0.995 else "arrows out of view",
                        DIM))
        else:
            out.append((f"arrows scaled {glyph_scale:.2f}\u00d7 to fit", DIM))
    return out
