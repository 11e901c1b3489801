"""Drive an :class:`~explorer.app.window.Explorer` the way VTK delivers user input (tests, benchmarks).

Keys and mouse buttons go through the interactor (``SetEventInformation`` then the
event), so they meet the same observers, widgets and interactor style as a real
user's input; sliders and buttons can also be driven through their representation
and interaction event, as VTK's own widget tests do.
"""

from __future__ import annotations

import numpy as np

def fire(obj, event: str) -> None:
    """Invoke a VTK event by its numeric id (``InvokeEvent`` with some event *names* is silently
    dropped by the Python wrapping, for example ``"LeftButtonReleaseEvent"`` in VTK 9.7)."""
    from vtkmodules.vtkCommonCore import vtkCommand

    obj.InvokeEvent(getattr(vtkCommand, event))


_CHAR = {"question": "?", "bracketleft": "[", "bracketright": "]", "comma": ",", "period": "."}


def press_key(ex, keysym: str) -> None:
    """Press and release a key: KeyPressEvent, CharEvent, KeyReleaseEvent."""
    iren = ex.interactor
    char = _CHAR.get(keysym, keysym if len(keysym) == 1 else "\0")
    iren.SetEventInformation(0, 0, 0, 1 if keysym.isupper() and len(keysym) == 1 else 0, char, 0, keysym)
    fire(iren, "KeyPressEvent")
    fire(iren, "CharEvent")
    fire(iren, "KeyReleaseEvent")


def _move(ex, x, y):
    ex.interactor.SetEventInformation(int(round(x)), int(round(y)), 0, 0, "\0", 0, "")


def mouse(ex, x: float, y: float, event: str) -> None:
    """One mouse event (``MouseMoveEvent``, ``LeftButtonPressEvent``...) at display position (x, y); a drag
    in steps, with the button held between them, is a press, moves and a release."""
    _move(ex, x, y)
    fire(ex.interactor, event)


def click(ex, x: float, y: float) -> None:
    """A left click (press and release without moving) at display position (x, y)."""
    _move(ex, x, y)
    fire(ex.interactor, "MouseMoveEvent")
    fire(ex.interactor, "LeftButtonPressEvent")
    fire(ex.interactor, "LeftButtonReleaseEvent")


def drag(ex, start, end, steps: int = 6, button: str = "Left") -> None:
    """Press at ``start``, move in ``steps`` to ``end``, release."""
    iren = ex.interactor
    _move(ex, *start)
    fire(iren, "MouseMoveEvent")
    fire(iren, f"{button}ButtonPressEvent")
    for t in np.linspace(0, 1, steps + 1)[1:]:
        _move(ex, start[0] + t * (end[0] - start[0]), start[1] + t * (end[1] - start[1]))
        fire(iren, "MouseMoveEvent")
    fire(iren, f"{button}ButtonReleaseEvent")


def wheel(ex, x: float, y: float, forward: bool = True) -> None:
    _move(ex, x, y)
    fire(ex.interactor, "MouseWheelForwardEvent" if forward else "MouseWheelBackwardEvent")


def set_slider(ex, name: str, value, event: str = "EndInteractionEvent") -> None:
    """Set slider ``name`` to ``value`` (a number, or a choice for selectors) and fire its event."""
    ex.sliders[name].drive(value, event)


def set_toggle(ex, name: str, on: bool) -> None:
    """Set toggle ``name`` and fire ``StateChangedEvent``."""
    ex.toggles[name].drive(on)


def world_to_display(renderer, point) -> tuple[float, float]:
    renderer.SetWorldPoint(*[float(c) for c in point], 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    return x, y


def click_image_pixel(ex, col: float, row: float) -> None:
    """Click the CPU image at pixel (column, row from the top)."""
    click(ex, *ex.image_view.pixel_to_display(col, row))


def click_surface_point(ex, point) -> None:
    """Click the 3D view where the world point ``point`` appears."""
    click(ex, *world_to_display(ex.rens.scene, point))
