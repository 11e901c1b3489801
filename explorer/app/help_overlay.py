"""The key help: a dark box listing every key and mouse action, never across part of the legend.

Drawn in its own renderer on a layer above the others; that renderer draws only while
the help is shown (under llvmpipe even an empty overlay layer adds to the cost of every
frame). The rows come from :func:`explorer.app.keymap.help_lines`; sizes from the
layout's base font, shrunk only to fit the window, in one column or two (whichever lets
the text be larger: a projector's larger font takes two).
"""

from __future__ import annotations

from .colours import ACCENT, CAPTION, TEXT
from .keymap import help_lines
from .sizes import Sizes
from .typeset import plain, style_text


class HelpOverlay:
    """The help box, its keys column and its descriptions column."""

    def __init__(self, renderer, unicode_ok: bool, sizes: Sizes):
        import vtk

        self.renderer = renderer
        self.sizes = sizes
        pts = vtk.vtkPoints()
        for p in ((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)):
            pts.InsertNextPoint(*p)
        quad = vtk.vtkCellArray()
        quad.InsertNextCell(4, [0, 1, 2, 3])
        poly = vtk.vtkPolyData()
        poly.SetPoints(pts)
        poly.SetPolys(quad)
        self._points, self._poly = pts, poly
        m = vtk.vtkPolyDataMapper2D()
        m.SetInputData(poly)
        self.box = vtk.vtkActor2D()
        self.box.SetMapper(m)
        self.box.GetProperty().SetColor(0.05, 0.055, 0.07)
        self.box.GetProperty().SetOpacity(0.97)
        self.keys, self.text, self.keys2, self.text2 = (vtk.vtkTextActor() for _ in range(4))
        self.title = vtk.vtkTextActor()
        self.title.SetInput("Keyboard and mouse")
        self.rows = help_lines()
        self.unicode_ok = unicode_ok
        for a, colour in ((self.keys, ACCENT), (self.text, TEXT), (self.keys2, ACCENT), (self.text2, TEXT),
                          (self.title, CAPTION)):
            style_text(a.GetTextProperty(), 14, colour)
            a.GetTextProperty().SetVerticalJustificationToTop()
            a.GetTextProperty().SetLineSpacing(LINE_SPACING)
        self.columns = 1
        self.font = 0  # the help's font size, as laid out
        self._fill([self.rows], None)
        self.actors = (self.box, self.keys, self.text, self.keys2, self.text2, self.title)
        for a in self.actors:
            a.SetPickable(False)
            a.VisibilityOff()
            renderer.AddViewProp(a)

    def show(self, on: bool) -> None:
        for a in self.actors:
            a.SetVisibility(on and (self.columns == 2 or a not in (self.keys2, self.text2)))
        self.renderer.SetDraw(on)

    def _fill(self, columns, chars: int | None) -> None:
        """The rows of each column into its keys and text actors; descriptions wrapped at ``chars`` characters
        (a key's further lines blank), or one line each (None)."""
        for (keys, text), rows in zip(((self.keys, self.text), (self.keys2, self.text2)), [*columns, []]):
            k_lines, t_lines = [], []
            for key, desc in rows:
                parts = _wrap_chars(desc, chars) if chars else [desc]
                k_lines += [key] + [""] * (len(parts) - 1)
                t_lines += parts
            keys.SetInput(plain("\n".join(k_lines), self.unicode_ok))
            text.SetInput(plain("\n".join(t_lines), self.unicode_ok))

    def layout(self, lay) -> None:
        """The largest help that fits, at the base font or smaller: one column of rows, or two with their
        descriptions wrapped at :data:`WRAP_CHARS`; over the views and the widget strip, left of the legend
        and readout, or across the window's whole width where that alone lets it be larger (never across
        a part of the legend)."""
        w, h = lay.size
        f = lay.font
        regions = [(0.0, 0.0, float(w), float(h))]
        if lay.side is not None and lay.side[0] > 0.3 * w:
            regions.insert(0, (0.0, 0.0, float(lay.side[0]), float(h)))
        key_col = 2 + max(len(k) for k, _ in self.rows) * 0.62  # in font sizes
        best = None
        for region in regions:
            rw, rh = region[2] - region[0], region[3] - region[1]
            for columns in (1, 2):
                split, chars = _columns(self.rows, columns)
                text_col = (max(len(t) for _, t in self.rows) if chars is None else chars) * 0.56
                lines = max(sum(len(_wrap_chars(t, chars)) if chars else 1 for _, t in col) for col in split)
                need_w = (columns * (key_col + text_col) + (columns - 1) * 1.5 + 2.2) * f
                need_h = (lines + 3.2) * 1.2 * f * 1.15
                size = max(8, int(f * min(1.0, (rw - 2 * f) / need_w, (rh - f) / need_h)))
                fits = need_w * size / f <= rw and need_h * size / f <= rh  # not at the floor past its region
                if best is None or (fits, size) > best[0]:
                    best = ((fits, size), region, columns, split, chars, need_w, need_h, text_col)
        (_, size), (rx0, ry0, rx1, ry1), columns, split, chars, need_w, need_h, text_col = best
        self.columns = columns
        self._fill(split, chars)
        box_w, box_h = need_w * size / f, need_h * size / f
        x0, y0 = rx0 + (rx1 - rx0 - box_w) / 2, ry0 + (ry1 - ry0 - box_h) / 2
        if len(regions) > 1 and (rx1 - rx0) == w:  # over the legend: all of it (the whole window), not across it
            x0, box_w = 0.0, float(w)
            y0, box_h = 0.0, float(h)
        for i, (px, py) in enumerate(((x0, y0), (x0 + box_w, y0), (x0 + box_w, y0 + box_h), (x0, y0 + box_h))):
            self._points.SetPoint(i, px, py, 0.0)
        self._points.Modified()
        self._poly.Modified()
        self.font = size
        self.title.GetTextProperty().SetFontSize(round(self.sizes.help_title * size))
        self.title.SetDisplayPosition(int(x0 + size), int(y0 + box_h - 0.8 * size))
        top = y0 + box_h - 2.6 * size if box_h < h else (h + need_h * size / f) / 2 - 2.6 * size
        if box_h >= h:
            self.title.SetDisplayPosition(int(x0 + size), int(top + 1.8 * size))
        for c, (keys, text) in enumerate(((self.keys, self.text), (self.keys2, self.text2))):
            cx = x0 + size + c * (key_col + text_col + 1.5) * size
            for a in (keys, text):
                a.GetTextProperty().SetFontSize(size)
            keys.SetDisplayPosition(int(cx), int(top))
            text.SetDisplayPosition(int(cx + key_col * size), int(top))
        if self.box.GetVisibility():
            self.show(True)


LINE_SPACING = 1.2
WRAP_CHARS = 30  # a description's line in the two-column help, in characters


def _wrap_chars(text: str, chars: int | None) -> list[str]:
    """``text`` in lines of at most ``chars`` characters, broken at spaces (None: one line)."""
    if not chars:
        return [text]
    out, line = [], ""
    for word in text.split(" "):
        trial = f"{line} {word}" if line else word
        if line and len(trial) > chars:
            out.append(line)
            line = word
        else:
            line = trial
    return out + [line]


def _columns(rows, columns: int):
    """(the rows in ``columns`` columns of about as many lines, the wrap width: None for one column)."""
    if columns == 1:
        return [list(rows)], None
    lines = [len(_wrap_chars(t, WRAP_CHARS)) for _, t in rows]
    cut = min(range(1, len(rows)), key=lambda c: max(sum(lines[:c]), sum(lines[c:])))
    return [list(rows[:cut]), list(rows[cut:])], WRAP_CHARS
