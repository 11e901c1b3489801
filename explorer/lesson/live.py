"""Stepping through a lesson live in the desktop app: n for the next step, b for the previous one.

Each step sets the app's state to the step's scene and probe and shows the lesson's
caption (title, step, caption text and formula) in the app's text column, through
the app's ``Explorer.on_step`` and ``Explorer.apply``. Imports VTK only when called.
"""

from __future__ import annotations

from . import Stepper


def show_step(explorer, stepper: Stepper) -> None:
    """Put the stepper's current step on the explorer: its scene, probe and caption."""
    step = stepper.current
    explorer.apply(explorer.state.replace(scene=step.scene, probe=step.probe, caption=stepper.caption()))


def attach(explorer, lesson) -> Stepper:
    """Bind a lesson (name or instance) to an explorer's n / b keys and show its first step."""
    stepper = Stepper(lesson)

    def on_step(direction: int) -> None:
        stepper.next() if direction > 0 else stepper.previous()
        show_step(explorer, stepper)

    explorer.on_step(on_step)
    show_step(explorer, stepper)
    return stepper


def open_lesson(name: str, window_size=(1400, 860), off_screen: bool = False, step: int = 1):
    """An :class:`explorer.app.window.Explorer` showing lesson ``name`` at ``step`` (1-based).

    Returns (explorer, stepper); the explorer's n / b keys walk the stepper.
    """
    from ..app.state import AppState
    from ..app.window import Explorer

    stepper = Stepper(name)
    first = stepper.current
    ex = Explorer(AppState(scene=first.scene, probe=first.probe), window_size=window_size, off_screen=off_screen)
    st = attach(ex, stepper.lesson)
    for _ in range(max(0, min(step, len(st.steps)) - 1)):
        st.next()
    show_step(ex, st)
    return ex, st
