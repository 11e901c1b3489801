"""The key help: a dark box over the views listing every key and mouse action.

Drawn in its own renderer on a layer above the others; that renderer draws only while
the help is shown (an empty overlay layer still costs about 10 ms a frame under
llvmpipe). The rows come from :func:`explorer.app.keys.help_lines`; sizes from the
layout's base font, shrunk only to fit the window.
"""

from __future__ import annotations

from .fonts import ACCENT, CAPTION, TEXT, Sizes, style_text
from .keys import help_lines
from .text import plain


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
        self.keys = vtk.vtkTextActor()
        self.text = vtk.vtkTextActor()
        self.title = vtk.vtkTextActor()
        self.title.SetInput("Keyboard and mouse")
        self.rows = help_lines()
        self.keys.SetInput(plain("\n".join(k for k, _ in self.rows), unicode_ok))
        self.text.SetInput(plain("\n".join(t for _, t in self.rows), unicode_ok))
        for a, colour in ((self.keys, ACCENT), (self.text, TEXT), (self.title, CAPTION)):
            style_text(a.GetTextProperty(), 14, colour)
            a.GetTextProperty().SetVerticalJustificationToTop()
            a.GetTextProperty().SetLineSpacing(1.2)
        self.actors = (self.box, self.keys, self.text, self.title)
        for a in self.actors:
            a.SetPickable(False)
            a.VisibilityOff()
            renderer.AddViewProp(a)

    def show(self, on: bool) -> None:
        for a in self.actors:
            a.SetVisibility(on)
        self.renderer.SetDraw(on)

    def layout(self, lay) -> None:
        """The box centred over the views and the widget strip, left of the legend and readout (which it
        never covers), its text at the base font or smaller to fit."""
        w, h = lay.size
        if lay.side is not None and lay.side[0] > 0.3 * w:
            w = lay.side[0]
        f = lay.font
        rows = len(self.rows)
        key_col = 2 + max(len(k) for k, _ in self.rows) * 0.62  # in font sizes
        text_col = max(len(t) for _, t in self.rows) * 0.56
        need_w, need_h = (key_col + text_col + 2.2) * f, (rows + 3.2) * 1.2 * f * 1.15
        size = max(8, int(f * min(1.0, (w - 2 * f) / need_w, (h - f) / need_h)))
        box_w, box_h = need_w * size / f, need_h * size / f
        x0, y0 = (w - box_w) / 2, (h - box_h) / 2
        for i, (px, py) in enumerate(((x0, y0), (x0 + box_w, y0), (x0 + box_w, y0 + box_h), (x0, y0 + box_h))):
            self._points.SetPoint(i, px, py, 0.0)
        self._points.Modified()
        self._poly.Modified()
        self.title.GetTextProperty().SetFontSize(round(self.sizes.help_title * size))
        self.title.SetDisplayPosition(int(x0 + size), int(y0 + box_h - 0.8 * size))
        for a in (self.keys, self.text):
            a.GetTextProperty().SetFontSize(size)
        top = y0 + box_h - 2.6 * size
        self.keys.SetDisplayPosition(int(x0 + size), int(top))
        self.text.SetDisplayPosition(int(x0 + (1 + key_col) * size), int(top))
