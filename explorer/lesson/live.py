"""Stepping through a lesson live in the desktop app: n for the next step, b for the previous one, r the first.

Each step sets the app's state to what the step's live view shows (the slide's picture it
names: its scene, the app toggles it sets such as the error map, its dashed marks; see
:class:`explorer.lesson.base.LiveView`) and the step's probe, and shows the step's
live caption (:meth:`Stepper.live_caption`: title, position, the caption written for
what the app shows, the formula typeset) across the top of the window, through the
app's ``Explorer.on_step`` and ``Explorer.apply``. A step whose probe the camera does
not see (the far side of the sphere, outside a close-up) gets the probe moved to the
surface point in the middle of the picture, so the arrows and their labels are where
the class looks. Going past the last step (or before the first) says so in the
window. Imports VTK only when called.
"""

from __future__ import annotations

import numpy as np

from . import Stepper


def visible_probe(explorer, state):
    """``state`` with its probe moved to the covered pixel nearest the picture's middle when the CPU
    image does not see it (unchanged when it does, or when the window has no image)."""
    from ..app.view2d import pixel_uv

    iv = explorer.image_view
    if iv is None:
        return state
    frame = explorer.renderer.render(state.scene)
    raster = frame.raster
    vectors = explorer.derived(state).probe_vectors
    from ..render.context import scene_camera

    w, h = state.scene.size
    x, y, depth = scene_camera(state.scene).project(np.asarray(vectors["point"]), w, h)
    if 0 <= x < w and 0 <= y < h and float(depth) > 0:
        uv = pixel_uv(raster, int(x), int(y))
        if uv is not None:
            du = abs(uv[0] - state.probe[0])
            if min(du, 1 - du) < 0.02 and abs(uv[1] - state.probe[1]) < 0.02:
                return state
    if len(raster.index) == 0:
        return state
    rows, cols = np.divmod(np.asarray(raster.index), raster.width)
    k = int(np.argmin((cols - (w - 1) / 2) ** 2 + (rows - (h - 1) / 2) ** 2))
    uv = pixel_uv(raster, int(cols[k]), int(rows[k]))
    return state if uv is None else state.replace(probe=uv)


LIVE_TOGGLES = {"glyphs": True, "field": False, "displaced": False, "texture": "none", "error_map": False}


def step_state(explorer, stepper: Stepper, probe_seen: bool = True):
    """The app state of the stepper's current step: what its :class:`~explorer.lesson.base.LiveView` shows
    (the shown panel's scene, the toggles it sets, the others at their defaults, its dashed marks) with a
    probe the picture sees (``probe_seen``) and the live caption with the step's numbers at that probe."""
    step = stepper.current
    view = step.shown
    state = explorer.state.replace(scene=view.scene, probe=step.probe, notice=None,
                                   **{**LIVE_TOGGLES, **view.toggles})
    if probe_seen:
        state = visible_probe(explorer, state)
    marks = tuple(view.marks(view.scene, state.probe)) if view.marks else ()
    return state.replace(marks=marks, caption=stepper.live_caption(state.probe))


def show_step(explorer, stepper: Stepper) -> None:
    """Put the stepper's current step on the explorer: its live view, a probe it sees, its live caption."""
    # a first run's window, open before its picture: the probe is checked against the picture once there is one
    explorer.apply(step_state(explorer, stepper, probe_seen=not explorer.picture_pending))


def attach(explorer, lesson) -> Stepper:
    """Bind a lesson (name or instance) to an explorer's n / b / r keys and show its first step."""
    stepper = Stepper(lesson)

    def on_step(direction: int) -> None:
        n = len(stepper.steps)
        if direction > 0 and stepper.at_end:
            explorer.notify(f"last step ({n}/{n}): b goes back, r to the first")
            return
        if direction < 0 and stepper.index == 0:
            explorer.notify(f"first step (1/{n}): n goes on")
            return
        if direction == 0:
            stepper.index = 0
        elif direction > 0:
            stepper.next()
        else:
            stepper.previous()
        show_step(explorer, stepper)

    explorer.on_step(on_step)
    show_step(explorer, stepper)
    return stepper


def open_lesson(name: str, window_size=(1400, 860), off_screen: bool = False, step: int = 1,
                projector: bool = False, defer_picture: bool | None = None):
    """An :class:`explorer.app.window.Explorer` showing lesson ``name`` at ``step`` (1-based).

    ``defer_picture`` (None: a window on a first run, see :func:`explorer.render.fast.jit.first_run`)
    opens the window before the first CPU image; the step's probe is then checked against the
    picture once it is made. Returns (explorer, stepper); the explorer's n / b keys walk the stepper.
    """
    from ..app.state import AppState
    from ..app.window import Explorer
    from ..render.fast.jit import announce_first_compile, first_run

    stepper = Stepper(name)
    first = stepper.current
    announce_first_compile()  # a first run compiles for 20 s before the first picture
    ex = Explorer(AppState(scene=first.shown.scene, probe=first.probe), window_size=window_size, off_screen=off_screen,
                  projector=projector, defer_picture=(not off_screen and first_run()) if defer_picture is None
                  else defer_picture)
    st = attach(ex, stepper.lesson)
    for _ in range(max(0, min(step, len(st.steps)) - 1)):
        st.next()
    show_step(ex, st)
    if ex.picture_pending:
        ex.first_picture_hooks.append(lambda: show_step(ex, st))  # the probe the deferred picture sees
    return ex, st
