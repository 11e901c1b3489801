"""The strip's VTK widgets: sliders, selectors and toggles bound explicitly to the control strip's renderer.

:class:`Controls` builds one widget per spec of :mod:`explorer.app.widget_specs` in the
control strip's renderer, each bound to its pure ``value -> AppState`` change that it
hands to ``apply``; :meth:`Controls.sync` moves them to a state without firing them
(after every change, whatever its source: key, pick, lesson step);
:meth:`Controls.place` puts them where the :class:`~explorer.app.layout.Layout` says.

Each widget passes one plain value (a float, a choice string, a bool) to its
callback and knows nothing about the app; :meth:`set` moves it without firing (the
window syncs widgets to the state after every change). Widgets are VTK's own
(``vtkSliderWidget``, ``vtkButtonWidget``) so tests can drive them the way VTK
delivers user input: set the representation's value, invoke the interaction
event. Titles are separate text actors, so their size follows the layout's font
and not the slider's length.

Every widget binds its renderer with ``SetDefaultRenderer`` and ``SetCurrentRenderer``
(PyVista's helpers in subplots can act on the last subplot).
"""

from __future__ import annotations

from typing import Callable, Sequence

import numpy as np

from .colours import ACCENT, TEXT
from .layout import TOGGLE_LABELS, TOGGLES
from .state import AppState
from .typeset import font_file, plain, style_text as _setup_font
from .widget_specs import SLIDERS, TOGGLE_CHANGES, widget_values


class Slider:
    """A horizontal slider over [lo, hi] (continuous) or over a list of choices (discrete).

    Parameters
    ----------
    name : str
    interactor, renderer
        The VTK interactor and the control strip's renderer.
    callback : callable
        Receives the new value: a float, or the chosen string for a selector.
    title : callable
        value -> the text shown above the slider.
    rng : (float, float), optional
        Range of a continuous slider.
    choices : sequence of str, optional
        Options of a selector (the slider snaps to them).
    stream : bool
        Also fire while dragging (``InteractionEvent``), not only on release.
    """

    def __init__(self, name: str, interactor, renderer, callback: Callable, title: Callable,
                 rng: tuple[float, float] | None = None, choices: Sequence[str] | None = None, stream: bool = False):
        import vtk

        self.name = name
        self.callback = callback
        self.title = title
        self.choices = tuple(choices) if choices is not None else None
        self.rep = vtk.vtkSliderRepresentation2D()
        rep = self.rep
        lo, hi = (0.0, float(len(self.choices) - 1)) if self.choices else rng
        rep.SetMinimumValue(lo)
        rep.SetMaximumValue(hi if hi > lo else lo + 1e-9)
        rep.SetTitleText("")
        rep.ShowSliderLabelOff()
        rep.GetPoint1Coordinate().SetCoordinateSystemToDisplay()
        rep.GetPoint2Coordinate().SetCoordinateSystemToDisplay()
        rep.GetSliderProperty().SetColor(*TEXT)
        rep.GetSelectedProperty().SetColor(*ACCENT)
        rep.GetTubeProperty().SetColor(0.42, 0.45, 0.52)
        rep.GetCapProperty().SetColor(0.42, 0.45, 0.52)
        rep.SetPickable(False)
        self.widget = vtk.vtkSliderWidget()
        self.widget.SetInteractor(interactor)
        self.widget.SetDefaultRenderer(renderer)
        self.widget.SetCurrentRenderer(renderer)
        self.widget.SetRepresentation(rep)
        self.widget.SetAnimationModeToJump()
        self.widget.AddObserver("EndInteractionEvent", self._fire)
        if stream:
            self.widget.AddObserver("InteractionEvent", self._fire)
        else:  # show the value under the knob while dragging; apply it on release
            self.widget.AddObserver("InteractionEvent", lambda o, e: self.label.SetInput(self.title(self._value_from_rep())))
        self.label = vtk.vtkTextActor()
        self.label.SetPickable(False)
        _setup_font(self.label.GetTextProperty(), 14, TEXT)
        self.label.GetTextProperty().SetVerticalJustificationToTop()
        renderer.AddViewProp(self.label)
        self._last = None
        self._renderer_size = (1, 1)

    # ------------------------------------------------------------ value
    def _value_from_rep(self):
        v = float(self.rep.GetValue())
        if self.choices:
            i = int(np.clip(round(v), 0, len(self.choices) - 1))
            return self.choices[i]
        return v

    def _fire(self, obj=None, event=None):
        value = self._value_from_rep()
        if self.choices and event == "EndInteractionEvent":
            self.rep.SetValue(float(self.choices.index(value)))  # snap
        self.label.SetInput(self.title(value))
        if value != self._last or not self.choices:
            self._last = value
            self.callback(value)

    def set(self, value) -> None:
        """Move the slider (and its title) without firing the callback."""
        if self.choices:
            self.rep.SetValue(float(self.choices.index(value)) if value in self.choices else 0.0)
        else:
            self.rep.SetValue(float(value))
        self._last = value
        self.label.SetInput(self.title(value))

    def set_range(self, lo: float, hi: float) -> None:
        """A new range; the next :meth:`set` moves the knob whatever value it shows."""
        self.rep.SetMinimumValue(float(lo))
        self.rep.SetMaximumValue(float(hi) if hi > lo else float(lo) + 1e-9)
        self._last = None

    @property
    def shown(self):
        """The value the slider shows (set by :meth:`set` or by the user), None after a range change."""
        return self._last

    @property
    def value(self):
        return self._value_from_rep()

    # ------------------------------------------------------------ layout
    def place(self, title_xy, p0, p1, font: int, renderer_size, knob: int | None = None) -> None:
        """Put the slider between display points p0 and p1, its title at ``title_xy``.

        VTK sizes a 2D slider's parts in fractions of its *renderer's* width (along) and
        height (across); they are set here from the font size so the knob keeps its
        shape whatever the strip's proportions.
        """
        rw, rh = (max(1, int(v)) for v in renderer_size)
        k = knob or font
        rep = self.rep
        rep.GetPoint1Coordinate().SetValue(*p0)
        rep.GetPoint2Coordinate().SetValue(*p1)
        rep.SetSliderLength(0.75 * k / rw)
        rep.SetSliderWidth(1.25 * k / rh)
        rep.SetTubeWidth(0.28 * k / rh)
        rep.SetEndCapLength(0.3 * k / rw)
        rep.SetEndCapWidth(0.9 * k / rh)
        self._renderer_size = (rw, rh)
        self.label.SetPosition(*title_xy)
        self.label.GetTextProperty().SetFontSize(int(font))
        rep.Modified()

    def enable(self) -> None:
        self.widget.On()

    # ------------------------------------------------------------ driving (tests, benchmarks)
    def drive(self, value, event: str = "EndInteractionEvent") -> None:
        """Set the representation as a user drag would, then invoke the widget's event."""
        if self.choices:
            value = float(self.choices.index(value)) if isinstance(value, str) else float(value)
        self.rep.SetValue(float(value))
        from .driver import fire

        fire(self.widget, event)

    def display_position(self, value) -> tuple[float, float]:
        """Display coordinates of the slider knob at ``value`` (for mouse-driven tests)."""
        if self.choices:
            value = float(self.choices.index(value)) if isinstance(value, str) else float(value)
        rep = self.rep
        lo, hi = rep.GetMinimumValue(), rep.GetMaximumValue()
        t = min(max((float(value) - lo) / (hi - lo) if hi > lo else 0.0, 0.0), 1.0)
        (x0, y0), (x1, _) = rep.GetPoint1Coordinate().GetValue()[:2], rep.GetPoint2Coordinate().GetValue()[:2]
        rw = self._renderer_size[0]
        cap, knob = rep.GetEndCapLength() * rw, rep.GetSliderLength() * rw
        return x0 + cap + t * (x1 - x0 - 2 * cap - knob) + knob / 2, y0  # the knob's centre (horizontal slider)


def _checkbox_images(px: int = 32):
    """Off and on images of a checkbox as vtkImageData (RGB uint8)."""
    import vtk
    from vtkmodules.util.numpy_support import numpy_to_vtk

    out = []
    yy, xx = np.mgrid[0:px, 0:px]
    border = (xx < 3) | (xx >= px - 3) | (yy < 3) | (yy >= px - 3)
    for on in (False, True):
        img = np.zeros((px, px, 3), dtype=np.uint8)
        img[:] = (40, 43, 52)
        img[border] = (200, 205, 215)
        if on:
            inner = (xx >= 7) & (xx < px - 7) & (yy >= 7) & (yy < px - 7)
            img[inner] = (int(ACCENT[0] * 255), int(ACCENT[1] * 255), int(ACCENT[2] * 255))
        data = vtk.vtkImageData()
        data.SetDimensions(px, px, 1)
        arr = numpy_to_vtk(np.ascontiguousarray(img[::-1]).reshape(-1, 3), deep=True)
        data.GetPointData().SetScalars(arr)
        out.append(data)
    return out


class Toggle:
    """A two-state checkbox button with a text label; passes the new bool to ``callback``."""

    def __init__(self, name: str, interactor, renderer, callback: Callable[[bool], None], label: str):
        import vtk

        self.name = name
        self.callback = callback
        self.rep = vtk.vtkTexturedButtonRepresentation2D()
        self.rep.SetNumberOfStates(2)
        off, on = _checkbox_images()
        self._images = (off, on)
        self.rep.SetButtonTexture(0, off)
        self.rep.SetButtonTexture(1, on)
        self.widget = vtk.vtkButtonWidget()
        self.widget.SetInteractor(interactor)
        self.widget.SetDefaultRenderer(renderer)
        self.widget.SetCurrentRenderer(renderer)
        self.widget.SetRepresentation(self.rep)
        self.widget.AddObserver("StateChangedEvent", self._fire)
        self.text = vtk.vtkTextActor()
        self.text.SetInput(label)
        self.text.SetPickable(False)
        _setup_font(self.text.GetTextProperty(), 14, TEXT)
        self.text.GetTextProperty().SetVerticalJustificationToCentered()
        renderer.AddViewProp(self.text)
        self.rect = (0, 0, 1, 1)

    def _fire(self, obj=None, event=None):
        self.callback(bool(self.rep.GetState()))

    def set(self, on: bool) -> None:
        self.rep.SetState(1 if on else 0)

    @property
    def value(self) -> bool:
        return bool(self.rep.GetState())

    def place(self, rect, label_xy, font: int) -> None:
        x0, y0, x1, y1 = rect
        self.rect = rect
        self.rep.SetPlaceFactor(1.0)
        self.rep.PlaceWidget([x0, x1, y0, y1, 0.0, 0.0])
        self.text.SetPosition(*label_xy)
        self.text.GetTextProperty().SetFontSize(int(font))

    def enable(self) -> None:
        self.widget.On()

    def drive(self, on: bool) -> None:
        """Set the button's state as a click would, then invoke ``StateChangedEvent``."""
        self.rep.SetState(1 if on else 0)
        from .driver import fire

        fire(self.widget, "StateChangedEvent")

    def centre(self) -> tuple[float, float]:
        x0, y0, x1, y1 = self.rect
        return (x0 + x1) / 2, (y0 + y1) / 2


class Controls:
    """Sliders and toggles of the strip.

    Parameters
    ----------
    interactor, renderer
        The window's interactor and the strip's renderer.
    state : callable
        () -> the current AppState.
    apply : callable
        A new AppState -> None (the explorer's guarded apply).
    """

    def __init__(self, interactor, renderer, state: Callable[[], AppState], apply: Callable[[AppState], None]):
        self._state = state
        deg = "\u00b0" if font_file() else " deg"

        def slider(name, spec):
            return Slider(name, interactor, renderer, lambda value: apply(spec.change(state(), value)),
                          lambda v: spec.title(v, deg),
                          rng=None if spec.choices else (spec.rng or (0.0, 1.0)),
                          choices=spec.choices, stream=spec.stream)

        self.sliders = {name: slider(name, spec) for name, spec in SLIDERS.items()}
        unicode_ok = font_file() is not None
        self.toggles = {name: Toggle(name, interactor, renderer,
                                     lambda on, change=TOGGLE_CHANGES[name]: apply(change(state(), on)),
                                     plain(TOGGLE_LABELS[name], unicode_ok))
                        for name in TOGGLES}
        self._amplitude_range = None
        for wdg in self.widgets():
            wdg.enable()

    def widgets(self):
        return (*self.sliders.values(), *self.toggles.values())

    def place(self, lay) -> None:
        """Put every widget where ``lay`` says (titles and labels at the layout's control font)."""
        strip = (lay.controls[2] - lay.controls[0], lay.controls[3] - lay.controls[1]) if lay.controls else (1, 1)
        for name, (title_xy, (p0, p1)) in lay.sliders.items():
            self.sliders[name].place(title_xy, p0, p1, lay.control_font, strip, knob=lay.font)
        for name, (rect, label_xy) in lay.toggles.items():
            self.toggles[name].place(rect, label_xy, lay.control_font)

    def sync(self, state: AppState) -> None:
        """Move every widget to ``state`` without firing it (only those that differ: each change costs a redraw)."""
        sl = self.sliders
        rng = state.amplitude_range
        if rng != self._amplitude_range:
            sl["amplitude"].set_range(*rng)
            self._amplitude_range = rng
        values, flags = widget_values(state)
        for name, v in values.items():
            if sl[name].shown != v:
                sl[name].set(v)
        for name, on in flags.items():
            if self.toggles[name].value != on:
                self.toggles[name].set(on)

    def off(self) -> None:
        for wdg in self.widgets():
            wdg.widget.Off()
