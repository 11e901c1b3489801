"""Input routing: keys, mouse, the light handle, and the camera kept in step with the scene.

:class:`Input` observes the interactor of an :class:`~explorer.app.window.Explorer`
and turns every event into a new :class:`~explorer.app.state.AppState` (or a window
action: quit, save, full screen, reset) for it.

Mouse
-----
* click (press and release without moving) on the 3D surface: move the probe there;
* press or drag on the image: move the probe to the surface point under the cursor;
* drag in the 3D view: turn the camera (right button: zoom, middle: pan); the wheel zooms
  (a perspective camera dollies; an orthographic one, the ``top`` preset, shows less height
  and stays orthographic, as it does while turned);
* drag the small light sphere: move the light.

Camera sync
-----------
VTK's interactor style moves the 3D view's camera and asks for a redraw. Before every
redraw (the render window's ``StartEvent``) a camera that differs from the one the
scene last applied is read back as the scene's ``look_at`` and applied, so the CPU
image follows *during* the drag, in the same frame: the scene's look-at stays the
single source of truth and the CPU image renders exactly ``state.scene``. When a
re-render costs more than the frame budget, intermediate frames skip the sync (at most
half of the time goes to it); the release always syncs. While the camera moves (a
button held in the 3D view, or less than :data:`WHEEL_PAUSE` after a wheel step) the
image may be a coarser preview (:mod:`explorer.app.preview`); the release, or the pause
after the wheel, shows the full picture.

The image, text and control viewports never move their cameras: their mouse events
are consumed after the widgets have seen them.
"""

from __future__ import annotations

import time

import numpy as np

from ..render.context import scene_camera
from .keymap import RESERVED, WINDOW_KEYS, apply_key
from .state import surface_centre

MOUSE_EVENTS = ("LeftButtonPressEvent", "LeftButtonReleaseEvent", "MouseMoveEvent", "RightButtonPressEvent",
                "MiddleButtonPressEvent", "MouseWheelForwardEvent", "MouseWheelBackwardEvent")
FRAME_BUDGET = 1 / 30  # seconds: a sync cheaper than this runs on every frame of a drag
WHEEL_FACTOR = 1.1  # a wheel step's dolly (VTK's trackball style takes the same)
WHEEL_PAUSE = 0.3  # seconds without a wheel step after which the zoom is over (the full picture comes back)


class Input:
    """The explorer's event observers.

    Parameters
    ----------
    explorer : Explorer
    """

    def __init__(self, explorer):
        self.ex = explorer
        self.press = None
        self.dragging_probe = False
        self.dragging_handle = False
        self.camera_drag = False  # a button is held in the 3D view (orbit, zoom or pan)
        self.wheel_until = 0.0  # perf_counter() time until which a wheel zoom counts as going on
        self._frame_start = None
        self.camera_applied = None
        self.syncs = 0  # camera syncs so far (tests: the image followed during a drag)
        self.throttle = True  # skip syncs of a drag that cost more than the frame budget (the benchmark turns it off)
        self._sync_cost = 0.0
        self._last_sync = 0.0
        self._tags = {}
        self._style = None
        self.light_handle = None
        iren = explorer.interactor

        def add(event, fn, priority):
            self._tags[(event, priority)] = iren.AddObserver(event, fn, priority)

        add("CharEvent", self._on_char, 2.0)
        add("KeyPressEvent", self._on_key, 1.5)
        # Below the widgets (0.5) and above the interactor style (0.0): what no widget took.
        for ev in MOUSE_EVENTS:
            add(ev, self._on_mouse, 0.25)
        for ev in ("MouseWheelForwardEvent", "MouseWheelBackwardEvent"):
            add(ev, self.after_camera_interaction, -1.0)
        add("ConfigureEvent", lambda o, e: explorer.guard(explorer.relayout), 0.0)
        explorer.render_window.AddObserver("WindowResizeEvent", lambda o, e: explorer.guard(explorer.relayout))
        explorer.render_window.AddObserver("StartEvent", self._before_render)
        explorer.render_window.AddObserver("EndEvent", self._after_render)
        for key in ("Up", "Down", "v", "b", "C", "plus", "minus", "q", "e"):
            explorer.plotter.clear_events_for_key(key, raise_on_missing=False)
        self.bind_style()

    # ------------------------------------------------------------ the interactor style
    def bind_style(self) -> None:
        """Button releases after a camera drag reach only the style (it grabs the mouse): watch them there."""
        style = self.ex.interactor.GetInteractorStyle()
        if style is None or style is self._style:
            return
        self._style = style
        style.AddObserver("LeftButtonReleaseEvent", self._on_style_release, -1.0)  # PyVista's own calls OnLeftButtonUp
        for button in ("Right", "Middle"):
            # an observer on the style replaces its handler: call the handler, then look at the camera
            style.AddObserver(f"{button}ButtonReleaseEvent",
                              lambda o, e, b=button: (getattr(o, f"On{b}ButtonUp")(), self.after_camera_interaction(o, e)))

    def _on_style_release(self, obj, event) -> None:
        x, y = self.ex.interactor.GetEventPosition()
        self.camera_drag = False
        press, self.press = self.press, None
        if press is not None and not self.dragging_handle and abs(press[0] - x) + abs(press[1] - y) <= 4 \
                and self.poked(x, y) == "scene":
            self.ex.guard(lambda: self._probe_from_scene(x, y))
        else:
            self.after_camera_interaction(obj, event)

    def _abort(self, event: str, priority: float) -> None:
        self.ex.interactor.GetCommand(self._tags[(event, priority)]).SetAbortFlag(1)

    # ------------------------------------------------------------ keys
    def _on_char(self, obj, event) -> None:
        self._abort("CharEvent", 2.0)  # no VTK default shortcut (3 stereo, w wireframe, r reset, ...)

    def _on_key(self, obj, event) -> None:
        ex = self.ex
        key = ex.interactor.GetKeySym()
        if key in RESERVED:
            ex.step(1 if key == "n" else -1)
            return
        if key in WINDOW_KEYS:
            action = WINDOW_KEYS[key][2]
            ex.guard(getattr(ex, {"quit": "quit", "save": "save", "fullscreen": "toggle_fullscreen",
                                  "reset": "reset"}[action]))
            return
        def act():
            new = apply_key(ex.state, key)
            if new is not None:
                ex.apply(new)

        ex.guard(act)

    # ------------------------------------------------------------ mouse
    def poked(self, x, y):
        ex = self.ex
        for name, ren in (("image", ex.rens.image), ("scene", ex.rens.scene), ("side", ex.rens.side),
                          ("controls", ex.rens.controls)):
            if ren.GetDraw() and ren.IsInViewport(int(x), int(y)):
                return name
        return None

    def _on_mouse(self, obj, event) -> None:
        x, y = self.ex.interactor.GetEventPosition()
        where = self.poked(x, y)
        if event == "MouseMoveEvent":
            if self.dragging_probe:
                self.ex.guard(lambda: self._probe_from_image(x, y))
                self._abort(event, 0.25)
            return
        if event == "LeftButtonReleaseEvent":  # only seen when the style did not grab the mouse
            self.camera_drag = False
            if self.dragging_probe:
                self.dragging_probe = False
                self._abort(event, 0.25)
            return
        if where == "image" and event == "LeftButtonPressEvent":
            self.dragging_probe = True
            self.ex.guard(lambda: self._probe_from_image(x, y))
            self._abort(event, 0.25)
            return
        if where == "scene":
            if event == "LeftButtonPressEvent":
                self.press = (x, y)
            if event.endswith("ButtonPressEvent"):
                self.camera_drag = True
            elif event.startswith("MouseWheel") and self.ex.scene_view is not None:
                self.wheel_until = time.perf_counter() + WHEEL_PAUSE
                self.ex.guard(lambda: self._zoom(WHEEL_FACTOR if "Forward" in event else 1 / WHEEL_FACTOR))
                self.ex.later("wheel", WHEEL_PAUSE, self.end_zoom)
                self._abort(event, 0.25)  # one redraw (the style's zoom redraws twice)
            return
        self._abort(event, 0.25)  # image, text and control viewports keep their cameras

    def _zoom(self, factor: float) -> None:
        """A wheel step: the camera moves ``factor`` closer to its focal point (an orthographic one
        keeps its place and shows ``factor`` times less height); the scene takes it."""
        ex = self.ex
        cam = scene_camera(ex.state.scene)
        if cam.orthographic:  # VTK's Dolly does nothing to a parallel projection
            ex.apply(ex.state.with_camera(cam.eye, cam.target, cam.up, ortho_height=cam.ortho_height / factor))
            return
        c = ex.rens.scene.GetActiveCamera()
        c.Dolly(factor)
        ex.rens.scene.ResetCameraClippingRange()
        self.sync_camera()

    def _probe_from_scene(self, x, y) -> None:
        uv = self.ex.scene_view.pick_uv(x, y)
        if uv is not None:
            self.ex.apply(self.ex.state.replace(probe=uv))

    def _probe_from_image(self, x, y) -> None:
        ex = self.ex
        self.end_zoom()  # a click on the image ends a zoom: the probe is picked on the full picture
        if ex.frame is None:
            return
        px = ex.image_view.display_to_pixel(x, y)
        if px is None:
            return
        from .view2d import pixel_uv

        uv = pixel_uv(ex.frame.raster, *px)
        if uv is not None:
            ex.apply(ex.state.replace(probe=uv))

    # ------------------------------------------------------------ camera
    def camera_tuple(self):
        c = self.ex.rens.scene.GetActiveCamera()
        return (*c.GetPosition(), *c.GetFocalPoint(), *c.GetViewUp(), c.GetParallelScale(), c.GetViewAngle())

    @property
    def camera_moving(self) -> bool:
        """Whether the user is moving the camera: a button held in the 3D view, or a wheel zoom going on."""
        return self.camera_drag or time.perf_counter() < self.wheel_until

    def end_zoom(self) -> None:
        """The pause after the last wheel step (the window's timer): the zoom is over, the full picture back.
        (The timer may fire a little before ``wheel_until``; a later wheel step would have replaced it.)"""
        self.wheel_until = 0.0
        self.ex.refine()

    def camera_moved(self) -> bool:
        return self.camera_applied is not None and self.camera_tuple() != self.camera_applied

    def sync_camera(self) -> None:
        """The 3D view's camera becomes the scene's look-at (both views then show it)."""
        ex = self.ex
        if ex.scene_view is None or not self.camera_moved():
            return
        t = time.perf_counter()
        c = ex.rens.scene.GetActiveCamera()
        # an orthographic view keeps its projection, zoomed as VTK's style zoomed it
        height = scene_camera(ex.state.scene).ortho_height * c.GetParallelScale() / self.camera_applied[9]
        ex.guard(lambda: ex.apply(ex.state.with_camera(c.GetPosition(), c.GetFocalPoint(), c.GetViewUp(), height)))
        self.syncs += 1
        self._last_sync = time.perf_counter()
        self._sync_cost = self._last_sync - t

    def _before_render(self, obj, event) -> None:
        """Every redraw VTK starts (the style's orbit, pan, zoom) first brings the scene to its camera."""
        ex = self.ex
        self._frame_start = None
        if not ex.applying and self.camera_moved() and not (
                self.throttle and self._sync_cost > FRAME_BUDGET
                and time.perf_counter() - self._last_sync < self._sync_cost):  # too dear for every frame: skip
            with ex.rendering():
                self.sync_camera()
        self._frame_start = time.perf_counter()

    def _after_render(self, obj, event) -> None:
        """VTK's own share of the redraw just finished: the budget of the CPU image's previews."""
        if self._frame_start is not None:
            self.ex.preview.vtk_frames.append(time.perf_counter() - self._frame_start)
            self._frame_start = None

    def after_camera_interaction(self, obj=None, event=None) -> None:
        """A button released after moving the camera: the last sync, and the full picture."""
        self.camera_drag = False
        self.sync_camera()
        self.ex.guard(self.ex.refine)

    # ------------------------------------------------------------ the light handle
    def make_light_handle(self) -> None:
        import vtk

        ex = self.ex
        w = vtk.vtkSphereWidget()
        w.SetInteractor(ex.interactor)
        w.SetDefaultRenderer(ex.rens.scene)
        w.SetCurrentRenderer(ex.rens.scene)
        w.SetPriority(0.6)
        w.SetRepresentationToSurface()
        w.SetThetaResolution(20)
        w.SetPhiResolution(12)
        w.ScaleOff()
        w.TranslationOn()
        w.HandleVisibilityOff()
        w.GetSphereProperty().SetColor(1.0, 1.0, 0.75)
        w.GetSphereProperty().SetAmbient(0.5)
        w.GetSelectedSphereProperty().SetColor(1.0, 0.85, 0.3)
        w.PlaceWidget(-0.1, 0.1, -0.1, 0.1, -0.1, 0.1)
        w.AddObserver("StartInteractionEvent", lambda o, e: self._handle_drag(True))
        w.AddObserver("InteractionEvent", lambda o, e: ex.guard(self._handle_moved))
        w.AddObserver("EndInteractionEvent", lambda o, e: self._handle_drag(False))
        self.light_handle = w
        ex.scene_view.light_handle = w
        w.On()

    def _handle_drag(self, on: bool) -> None:
        self.dragging_handle = on
        if not on:
            self.ex.guard(lambda: self._handle_moved(final=True))

    def _handle_moved(self, final: bool = False) -> None:
        ex = self.ex
        c = np.asarray(self.light_handle.GetCenter(), dtype=np.float64)
        d = c - np.asarray(surface_centre(ex.state.scene.surface))
        if np.linalg.norm(d) < 1e-9:
            return
        new = ex.state.with_light_direction(d)
        if final:
            self.dragging_handle = False
        ex.apply(new, redo=("light",) if final else ())
        if not final:  # the handle kept on its sphere while it moves, so the release does not make it jump there
            self.light_handle.SetCenter(*ex.scene_view.light_handle_centre)
