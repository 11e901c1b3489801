"""Every size of the window in one place: text sizes from the window, arrow thickness.

All text in the window is sized from one base font, a fixed share of the window
(:meth:`Sizes.base_font`), so the same layout reads on a laptop and on a projector.
Every other size is a ratio of it, named here: the side panel's small titles, the
arrow labels in the 3D view, the help overlay's title. ``--projector``
(:data:`PROJECTOR`) scales the base font and the arrows' thickness by one factor,
:data:`PROJECTOR_SCALE`, for a room; its layout gives the text the room that takes
(:attr:`Sizes.roomy`). Pure Python; the font itself is :mod:`explorer.app.typeset`'s, the
colours :mod:`explorer.app.colours`'.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Sizes:
    """Text and arrow sizes as ratios of the base font.

    Attributes
    ----------
    scale : float
        Multiplies the base font (1 on a desk, larger for a projector).
    arrow : float
        Multiplies the arrows' shaft and tip radius in the 3D view.
    small : float
        Section titles of the side panel and the key hint, in base fonts.
    label : float
        Arrow labels in the 3D view, in base fonts.
    help_title : float
        The help overlay's title, in help fonts.
    min_px : int
        No text smaller than this, in pixels, where no widget labels set the floor (the
        window without widgets, as lessons draw it into slides: :data:`SLIDE`).
    roomy : bool
        Text keeps its size rather than the layout its shape: the widget strip takes more rows
        (its sliders in fewer columns, its toggles in more rows) where the base font would not
        fit in it, and the side column runs the window's whole height, beside the strip too
        (:func:`explorer.app.layout.compute_layout`).
    slide : bool
        The window drawn into a lesson slide: its probe readout leaves the technique and its
        formula to the slide's own formula strip, and text cut to fit warns
        (:class:`explorer.lesson.draw.TextClipped`) so that the slide's checks see it.
    """

    scale: float = 1.0
    arrow: float = 1.0
    small: float = 0.86
    label: float = 1.05
    help_title: float = 1.15
    min_px: int = 7
    roomy: bool = False
    slide: bool = False

    def base_font(self, width: int, height: int) -> int:
        """Base font size in pixels: about 2.6% of the window's height (1.35% of its width if narrower)."""
        f = self.scale * min(0.026 * height, 0.0135 * width)
        return int(max(10, self.min_px, min(56, round(f))))


DESK = Sizes()
PROJECTOR_SCALE = 1.3
"""``--projector``'s one factor: every text of the window (panel, readout, sliders, toggles, captions, the
arrows' labels) and the arrows' and probe's thickness are this many times their desk size."""
PROJECTOR = Sizes(scale=PROJECTOR_SCALE, arrow=PROJECTOR_SCALE, roomy=True)
SLIDE = Sizes(min_px=11, slide=True)  # the window drawn into a lesson slide: text as legible as the slide's own (11 px)

