"""The window's VTK renderers: one per region of the layout, and the help overlay's layer above them.

The 3D scene is the plotter's own renderer; the CPU image, the side column, the control
strip, the caption band and the filler (the room a roomy layout leaves beside the views)
are renderers of the same render window, placed by the
:class:`~explorer.app.layout.Layout` (:meth:`Renderers.place`); the overlay covers the
whole window on a layer of its own and draws only while the help is shown.
"""

from __future__ import annotations

from ..lighting import BACKGROUND

PANEL = (0.075, 0.08, 0.10)


class Renderers:
    """The renderers of a PyVista plotter's window.

    Parameters
    ----------
    plotter : pyvista.Plotter

    Attributes
    ----------
    scene, image, side, controls, caption, filler, overlay : vtkRenderer
    """

    def __init__(self, plotter):
        import vtk

        rw = plotter.render_window
        self.scene = plotter.renderer
        self.scene.set_background(BACKGROUND)
        plotter.camera_set = True  # show() must not reset the camera we set
        self.image, self.side, self.controls, self.caption = (vtk.vtkRenderer() for _ in range(4))
        self.image.SetBackground(*BACKGROUND)
        for r in (self.side, self.controls, self.caption):
            r.SetBackground(*PANEL)
        for r in (self.image, self.side, self.controls, self.caption):
            rw.AddRenderer(r)
        self.caption.SetDraw(False)
        self.caption.SetInteractive(False)
        self.filler = vtk.vtkRenderer()  # the room a roomy layout leaves beside the views (Layout.filler)
        self.filler.SetBackground(*PANEL)
        self.filler.SetInteractive(False)
        self.filler.SetDraw(False)
        rw.AddRenderer(self.filler)
        self.overlay = vtk.vtkRenderer()
        layers = rw.GetNumberOfLayers()
        rw.SetNumberOfLayers(layers + 1)
        self.overlay.SetLayer(layers)
        self.overlay.SetInteractive(False)
        self.overlay.SetViewport(0, 0, 1, 1)
        self.overlay.SetDraw(False)
        rw.AddRenderer(self.overlay)

    def drop(self, scene: bool, image: bool, side: bool) -> None:
        """Stop drawing the regions whose view is not built (``False``), and the views' events there."""
        for built, ren in ((scene, self.scene), (image, self.image)):
            if not built:
                ren.SetDraw(False)
                ren.SetInteractive(False)
        if not side:
            self.side.SetDraw(False)

    def place(self, lay) -> None:
        """Set each region's viewport where ``lay`` puts it; the strip and the filler draw only where it has them."""
        for name, ren in (("scene", self.scene), ("image", self.image)):
            if name in lay.views:
                ren.SetViewport(*lay.normalized(lay.views[name]))
        if lay.side is not None:
            self.side.SetViewport(*lay.normalized(lay.side))
        if lay.controls is not None:
            self.controls.SetViewport(*lay.normalized(lay.controls))
        self.controls.SetDraw(lay.controls is not None)
        if lay.filler is not None:
            self.filler.SetViewport(*lay.normalized(lay.filler))
        self.filler.SetDraw(lay.filler is not None)
