"""The window's words: the caption band, the side column (legend, readout) and the notice line.

:class:`CaptionBand` draws a lesson's caption across the top of the window (text
wrapped to the band, formula lines ``$...$`` typeset by VTK's matplotlib mathtext, as
the PNG slides are). :class:`SidePanel` lays the legend ("Arrows at the probe") and
the readout ("At the probe") from the top of the right column in the largest font
that fits, never smaller than the widget labels (the layout's ``control_font``);
without the widget strip it also carries the caption, as before. Its last line is the
key hint, replaced for a moment by a notice (a saved file's name, "last step").
Every size comes from the :class:`~explorer.app.layout.Layout` and
:mod:`explorer.app.sizes`; colours from :mod:`explorer.app.colours`.
"""

from __future__ import annotations

from .colours import CAPTION, DIM, NOTICE, TEXT
from .sizes import Sizes
from .typeset import TEXT_LINE, FORMULA_PAD, formula_font, formula_size, plain, style_text, wrap

LEGEND_ROWS = 9


def _text_actor(renderer, colour, size=14):
    import vtk

    a = vtk.vtkTextActor()
    style_text(a.GetTextProperty(), size, colour)
    a.GetTextProperty().SetVerticalJustificationToTop()
    a.SetPickable(False)
    renderer.AddViewProp(a)
    return a


class CaptionBand:
    """Caption lines across the top of the window, formulas typeset.

    Parameters
    ----------
    renderer : vtkRenderer
        The band's own viewport (its rectangle is the layout's ``caption``).
    unicode_ok : bool
        A Unicode font was found (else symbols are spelled in ASCII).
    """

    MAX_LINES = 14

    def __init__(self, renderer, unicode_ok: bool):
        self.renderer = renderer
        self.unicode_ok = unicode_ok
        self.actors = [_text_actor(renderer, CAPTION) for _ in range(self.MAX_LINES)]
        self.shown: list[tuple[str, str]] = []
        self.font = 0

    def layout(self, lay) -> None:
        """Draw ``lay.caption_lines`` in ``lay.caption`` (hidden without a caption band)."""
        if lay.caption is None:
            for a in self.actors:
                a.VisibilityOff()
            self.shown = []
            self.renderer.SetDraw(False)
            return
        self.renderer.SetDraw(True)
        self.renderer.SetViewport(*lay.normalized(lay.caption))
        x0, y0, x1, y1 = lay.caption
        f = lay.caption_font
        x, y = x0 + 1.2 * f, y1 - 0.5 * f
        lines = lay.caption_lines[:self.MAX_LINES]
        for i, a in enumerate(self.actors):
            if i >= len(lines):
                a.VisibilityOff()
                continue
            kind, text = lines[i]
            tp = a.GetTextProperty()
            tp.SetFontSize(f)
            if kind == "formula":
                y -= FORMULA_PAD * f
                a.SetInput(text)
                tp.SetColor(*TEXT)
                tp.SetBold(False)
                tp.SetFontSize(formula_font(f))
                h = formula_size(text, formula_font(f))[1]
            else:
                a.SetInput(plain(text, self.unicode_ok))
                tp.SetColor(*(CAPTION if i == 0 else TEXT))
                tp.SetBold(i == 0)
                h = TEXT_LINE * f
            a.SetDisplayPosition(int(x), int(y))
            a.VisibilityOn()
            y -= h + (FORMULA_PAD * f if kind == "formula" else 0)
        self.shown = lines
        self.font = f

    def heights(self) -> list[float]:
        """Pixel heights of the caption lines as VTK drew them (tests: legibility)."""
        out = []
        for a, _ in zip(self.actors, self.shown):
            box = [0.0] * 4
            a.GetBoundingBox(self.renderer, box)
            out.append(box[3] - box[2])
        return out


class SidePanel:
    """Legend, readout, key hint and notice in the right column (and the caption without the strip).

    Parameters
    ----------
    renderer : vtkRenderer
        The column's viewport.
    unicode_ok : bool
    sizes : Sizes
    hint : bool
        Show "h: keys and help" at the bottom (the live window).
    """

    def __init__(self, renderer, unicode_ok: bool, sizes: Sizes, hint: bool):
        self.renderer = renderer
        self.unicode_ok = unicode_ok
        self.sizes = sizes
        self.with_hint = hint
        self.caption = _text_actor(renderer, CAPTION)
        self.legend_title = _text_actor(renderer, DIM)
        self.legend_title.SetInput("Arrows at the probe")
        self.legend = [_text_actor(renderer, (1, 1, 1)) for _ in range(LEGEND_ROWS)]
        self.readout_title = _text_actor(renderer, DIM)
        self.readout_title.SetInput("At the probe")
        self.readout = _text_actor(renderer, TEXT)
        self.readout.GetTextProperty().SetLineSpacing(1.15)
        self.hint = _text_actor(renderer, DIM)
        self.hint.SetInput("h: keys and help")
        self.hint.GetTextProperty().SetVerticalJustificationToBottom()
        self.notice = _text_actor(renderer, NOTICE)
        self.notice.GetTextProperty().SetVerticalJustificationToBottom()
        self.notice.VisibilityOff()
        self.legend_lines: list = []
        self.readout_lines: list[str] = []
        self.font = 0

    def set_legend(self, lines) -> None:
        """(text, colour) lines of the legend."""
        for i, actor in enumerate(self.legend):
            if i < len(lines):
                text, colour = lines[i]
                actor.SetInput(plain(text, self.unicode_ok))
                actor.GetTextProperty().SetColor(*colour)
                actor.VisibilityOn()
            else:
                actor.VisibilityOff()
        self.legend_lines = list(lines)

    def set_readout(self, lines) -> None:
        self.readout_lines = list(lines)

    def layout(self, lay, caption: str | None, legend: bool, help_shown: bool, notice: str | None) -> None:
        """Place everything from the top of ``lay.side``: the largest font from the base font down to the
        widget labels' that fits (the caption is here only when the layout has no caption band)."""
        if lay.side is None:
            return
        x0, y0, x1, y1 = lay.side
        caption = caption if lay.caption is None else None
        legend_rows = (self.legend_lines or [("", (1, 1, 1))] * 6) if legend else []
        self.legend_title.SetVisibility(bool(legend_rows))
        if not legend_rows:
            for a in self.legend:
                a.VisibilityOff()
        hint = self.with_hint and not help_shown
        widgets = lay.controls is not None and lay.sliders
        floor = lay.control_font if widgets else max(8, self.sizes.min_px)
        for f in range(max(lay.font, floor), floor - 1, -1):
            pad = 0.8 * f
            width = x1 - x0 - 2 * pad
            small = max(floor if widgets else self.sizes.min_px, round(self.sizes.small * f))
            cap = wrap(caption, width, f) if caption else []
            readout = [w for line in self.readout_lines for w in wrap(line, width, f)]
            need = (pad + (len(cap) * 1.25 * f + 0.8 * f if cap else 0)
                    + (1.45 * small + len(legend_rows) * 1.3 * f + 0.7 * f if legend_rows else 0)
                    + 1.45 * small + len(readout) * 1.36 * f + (2.0 * small if hint or notice else 0.3 * f))
            if need <= y1 - y0:
                break
        titles = True
        if need > y1 - y0:  # even at the floor it does not fit: first the section titles go (the rows speak for
            # themselves), then the readout keeps the whole lines that fit, and says so
            titles = False
            need -= 1.45 * small * (2 if legend_rows else 1)
            room = int((y1 - y0 - (need - len(readout) * 1.36 * f)) // (1.36 * f))
            if room < len(readout):
                if self.sizes.slide:
                    from ..lesson.draw import clipped

                    clipped(f"{len(readout) - max(room - 1, 0)} of {len(readout)} lines of the probe readout")
                readout = readout[:max(room - 1, 0)] + ["\u2026" if self.unicode_ok else "..."]
        y = y1 - pad
        if cap:
            self.caption.SetInput(plain("\n".join(cap), self.unicode_ok))
            self.caption.GetTextProperty().SetFontSize(f)
            self.caption.SetDisplayPosition(int(x0 + pad), int(y))
            self.caption.VisibilityOn()
            y -= len(cap) * 1.25 * f + 0.8 * f
        else:
            self.caption.VisibilityOff()
        self.legend_title.SetVisibility(bool(legend_rows) and titles)
        self.readout_title.SetVisibility(titles)
        if legend_rows:
            self.legend_title.GetTextProperty().SetFontSize(small)
            self.legend_title.SetDisplayPosition(int(x0 + pad), int(y))
            y -= 1.45 * small if titles else 0
            for i, a in enumerate(self.legend):
                a.GetTextProperty().SetFontSize(f)
                a.SetDisplayPosition(int(x0 + pad), int(y))
                if i < len(legend_rows):
                    y -= 1.3 * f
            y -= 0.7 * f
        self.readout_title.GetTextProperty().SetFontSize(small)
        self.readout_title.SetDisplayPosition(int(x0 + pad), int(y))
        y -= 1.45 * small if titles else 0
        self.readout.SetInput(plain("\n".join(readout), self.unicode_ok))
        self.readout.GetTextProperty().SetFontSize(f)
        self.readout.SetDisplayPosition(int(x0 + pad), int(y))
        for a in (self.hint, self.notice):
            a.GetTextProperty().SetFontSize(small if a is self.hint else f)
            a.SetDisplayPosition(int(x0 + pad), int(y0 + 0.5 * small))
        self.hint.SetVisibility(hint and not notice)
        if notice:
            self.notice.SetInput(plain("\n".join(wrap(notice, x1 - x0 - 2 * pad, f)), self.unicode_ok))
        self.notice.SetVisibility(bool(notice))
        self.font = f
