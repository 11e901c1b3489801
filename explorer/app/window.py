"""The explorer window: one :class:`AppState`, two views that follow it, widgets that change it.

:class:`Explorer` owns a PyVista plotter whose render window holds four renderers
(see :mod:`explorer.app.layout`): the 3D scene, the CPU image, a text column and
the control strip, plus an overlay for the key help. Every input (slider, selector,
toggle, key, pick, light handle, camera drag) builds a new state and calls
:meth:`Explorer.apply`, which compares :func:`~explorer.app.layers.layer_keys` of the
old and new states and updates only the layers whose inputs changed. The CPU image
comes from one :class:`~explorer.render.Renderer`, whose cache keeps the raster:
moving the light re-shades, it never re-rasterizes.

Mouse
-----
* click (press and release without moving) on the 3D surface: move the probe there;
* press or drag on the image: move the probe to the surface point under the cursor;
* drag in the 3D view: turn the camera; on release the scene takes the new camera
  (as a look-at camera) and the CPU image follows;
* drag the small light sphere: move the light.

The image, text and control viewports never move their cameras: their mouse events
are consumed after the widgets have seen them.
"""

from __future__ import annotations

import os
import sys
import traceback
from collections import Counter
from typing import Callable

import numpy as np

from ..memo import Memo
from ..render.context import scene_camera
from ..lighting import BACKGROUND
from ..scene import TECHNIQUE_NAMES, Scene
from .keys import apply_key, help_lines, RESERVED
from .layout import TOGGLE_LABELS, TOGGLES, compute_layout
from .layers import AppContext, layer_keys
from .state import CHOICES, ELEVATION_RANGE, AppState, is_finite_state, surface_centre
from .text import font_file, legend_lines, plain, readout_lines, wrap
from .view2d import ImageView, pixel_value
from .view3d import SceneView

DEFAULT_WINDOW = (1280, 680)
PANEL = (0.075, 0.08, 0.10)
_MISSING = object()



def has_display() -> bool:
    """Whether a window can be shown: Windows, macOS, or an X11 / Wayland display."""
    if sys.platform in ("win32", "darwin"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def prepare_offscreen() -> None:
    """Without a display, render through EGL (avoids VTK's "bad X server connection" warning)."""
    if not has_display():
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def as_state(state_or_scene=None, **changes) -> AppState:
    """An AppState from a Scene, an AppState or None, with toggles changed."""
    if state_or_scene is None:
        state = AppState()
    elif isinstance(state_or_scene, Scene):
        state = AppState(scene=state_or_scene)
    elif isinstance(state_or_scene, AppState):
        state = state_or_scene
    else:
        raise ValueError(f"expected a Scene or an AppState, got {type(state_or_scene).__name__}")
    return state.replace(**changes) if changes else state


class Explorer:
    """The interactive explorer.

    Parameters
    ----------
    state : AppState or Scene, optional
    window_size : (int, int)
    off_screen : bool
        Render without a window (screenshots, tests, benchmarks).
    panes : {"both", "scene", "image"}
        Which views to build; a view not built computes nothing.
    controls : bool
        Build the widget strip.
    side : bool
        Build the text column (caption, legend, readout).
    msaa : int
        Multisamples (0 = anti-aliasing off: under Mesa's software renderer any
        multisampling costs 2-4x per frame).

    Attributes
    ----------
    state : AppState
    renderer : explorer.render.Renderer
        The CPU renderer (its ``memo.computed`` counts rasterizations and the rest).
    memo : Memo
        The 3D view's cache (meshes, textures, probe vectors, N' field).
    updates : Counter
        How many times each layer was updated.
    errors : list of str
        Errors raised inside callbacks (shown on stderr; tests assert there are none).
    """

    def __init__(self, state=None, window_size=DEFAULT_WINDOW, off_screen: bool = False, panes: str = "both",
                 controls: bool = True, side: bool = True, msaa: int = 0, title: str = "bump-explorer"):
        if off_screen:
            prepare_offscreen()
        import pyvista as pv
        import vtk

        from ..render import Renderer

        state = as_state(state)
        w, h = (int(x) for x in window_size)
        compute_layout(w, h, panes=panes, controls=controls, side=side)  # validate early
        self.panes = panes
        self.controls = controls
        self.side = side
        self.off_screen = off_screen
        self.msaa = int(msaa)
        self.errors: list[str] = []
        self.updates: Counter = Counter()
        self.memo = Memo(capacity=3)
        self.renderer = Renderer()
        self.frame = None
        self.state: AppState | None = None
        self._keys: dict = {}
        self._step_callbacks: list[Callable[[int], None]] = []
        self._shown = False
        self._press = None
        self._dragging_probe = False
        self._dragging_handle = False
        self._camera_applied = None
        self._size = None

        pv.global_theme.multi_samples = self.msaa
        self.plotter = pv.Plotter(off_screen=off_screen, window_size=[w, h], lighting="none", border=False,
                                  title=title)
        self.render_window = self.plotter.render_window
        self.render_window.SetMultiSamples(self.msaa)
        self.interactor = self.plotter.iren.interactor
        self.scene_ren = self.plotter.renderer
        self.scene_ren.set_background(BACKGROUND)
        self.plotter.camera_set = True  # show() must not reset the camera we set
        self.image_ren = vtk.vtkRenderer()
        self.image_ren.SetBackground(*BACKGROUND)
        self.side_ren = vtk.vtkRenderer()
        self.side_ren.SetBackground(*PANEL)
        self.controls_ren = vtk.vtkRenderer()
        self.controls_ren.SetBackground(*PANEL)
        for r in (self.image_ren, self.side_ren, self.controls_ren):
            self.render_window.AddRenderer(r)
        self.overlay_ren = vtk.vtkRenderer()
        layers = self.render_window.GetNumberOfLayers()
        self.render_window.SetNumberOfLayers(layers + 1)
        self.overlay_ren.SetLayer(layers)
        self.overlay_ren.SetInteractive(False)
        self.overlay_ren.SetViewport(0, 0, 1, 1)
        self.overlay_ren.SetDraw(False)
        self.render_window.AddRenderer(self.overlay_ren)

        self.scene_view = SceneView(self.scene_ren, self.memo, self.derived) \
            if panes in ("both", "scene") else None
        self.image_view = ImageView(self.image_ren) if panes in ("both", "image") else None
        if self.scene_view is None:
            self.scene_ren.SetDraw(False)
            self.scene_ren.SetInteractive(False)
        if self.image_view is None:
            self.image_ren.SetDraw(False)
            self.image_ren.SetInteractive(False)
        if not side:
            self.side_ren.SetDraw(False)
        self._make_texts()
        self.sliders = {}
        self.toggles = {}
        if controls:
            self._make_widgets()
        if self.scene_view is not None:
            self._make_light_handle()
        self._bind_events()
        self._layout(force=True)
        self.apply(state)

    # ================================================================ state
    def apply(self, new: AppState) -> None:
        """Make the window show ``new``, updating only the layers whose inputs changed."""
        if not isinstance(new, AppState):
            raise ValueError(f"apply needs an AppState, got {type(new).__name__}")
        keys = layer_keys(new, self.panes)
        changed = [k for k, v in keys.items() if self._keys.get(k, _MISSING) != v]
        self.state = new
        sv, iv = self.scene_view, self.image_view
        vectors = None

        def probe():
            nonlocal vectors
            if vectors is None:
                vectors = self.derived(new).probe_vectors
            return vectors

        if "camera" in changed:
            self._apply_camera(new.scene)
            self._layout(force=True)
        if sv is not None:
            if "surface" in changed:
                sv.update_surface(new)
            if "texture" in changed or "surface" in changed:
                sv.update_texture(new)
            if "glyphs" in changed:
                sv.update_glyphs(new, probe() if new.glyphs else None)
            if "light" in changed:
                sv.update_light(new, probe() if new.glyphs else None, place_handle=not self._dragging_handle)
            if "field" in changed:
                sv.update_field(new)
        if iv is not None:
            if "image" in changed:
                self._update_image(new)
            if "marker" in changed or "image" in changed:
                self._update_marker(new, probe())
        if self.side:
            if "readout" in changed or "marker" in changed or "image" in changed:
                self._update_readout(new, probe())
            if "legend" in changed:
                self._update_legend(new)
            if "caption" in changed:
                self._layout_side()
        if "help" in changed:
            self._update_help(new)
        if self.controls:
            self._sync_widgets(new)
        self._keys = keys
        self.updates.update(changed)
        self.render()

    def set_caption(self, text: str | None) -> None:
        """Show a caption (lessons) at the top of the text column; None removes it."""
        self.apply(self.state.replace(caption=text or None))

    def on_step(self, callback: Callable[[int], None]) -> None:
        """Call ``callback(+1)`` on key ``n`` and ``callback(-1)`` on ``b`` (lessons: next / back)."""
        self._step_callbacks.append(callback)

    # ================================================================ derived quantities
    def derived(self, state: AppState) -> AppContext:
        """The 3D view's derived data for ``state`` (probe vectors, N' field; meshes and maps from the CPU renderer's cache)."""
        return AppContext(state, self.memo, self.renderer)

    # ================================================================ layers
    def _apply_camera(self, scene: Scene) -> None:
        cam = scene_camera(scene)
        if self.scene_view is not None:
            c = self.scene_ren.GetActiveCamera()
            c.SetPosition(*cam.eye)
            c.SetFocalPoint(*cam.target)
            c.SetViewUp(*cam.up)
            c.SetViewAngle(cam.fov_deg)
            c.SetParallelProjection(bool(cam.orthographic))
            c.SetParallelScale(cam.ortho_height / 2)
            c.OrthogonalizeViewUp()
            self.scene_ren.ResetCameraClippingRange()
            self._camera_applied = self._camera_tuple()

    def _camera_tuple(self):
        c = self.scene_ren.GetActiveCamera()
        return (*c.GetPosition(), *c.GetFocalPoint(), *c.GetViewUp(), c.GetParallelScale(), c.GetViewAngle())

    def _update_image(self, state: AppState) -> None:
        frame = self.renderer.render(state.scene)
        self.frame = frame
        if state.error_map and frame.error_deg is not None:
            from ..render.image import error_heatmap

            image = error_heatmap(frame.raster.scatter(frame.error_deg), frame.mask)
        else:
            image = frame.rgb
        self.image_view.show(image, state.scene.size)  # re-fits its camera only when the buffer's size changes

    def _update_marker(self, state: AppState, vectors: dict) -> None:
        s = state.scene
        point = vectors["displaced"] if s.technique == "displacement" else vectors["point"]
        self.image_view.update_marker(scene_camera(s), point, s.size, self.frame.raster, state.probe)

    def _probe_pixel_error(self):
        """The technique's angle error at the probe's pixel, only while the error map is shown.

        (The error needs the technique's per-pixel normal, which the renderer's fast path
        does not keep; the heat map computes it anyway, so reading it here costs nothing.)
        """
        iv, frame = self.image_view, self.frame
        if not self.state.error_map or iv is None or frame is None or iv.marker_pixel is None \
                or not iv.marker_visible or frame.error_deg is None:
            return None
        err = pixel_value(frame.raster, frame.error_deg, int(iv.marker_pixel[0]), int(iv.marker_pixel[1]))
        return None if err is None else float(err)

    def _update_readout(self, state: AppState, vectors: dict) -> None:
        s = state.scene
        origin = vectors["point"]
        light_dir = np.asarray(s.light.direction_to(origin), dtype=np.float64)
        seen = None if self.image_view is None else self.image_view.marker_visible
        self.readout_lines = readout_lines(state.probe, vectors, light_dir, s, seen, self._probe_pixel_error())
        self._layout_side()

    def _update_legend(self, state: AppState) -> None:
        lines = legend_lines(state.scene.mistake, state.displaced, state.glyphs, state.field)
        for i, actor in enumerate(self._legend):
            if i < len(lines):
                text, colour = lines[i]
                actor.SetInput(plain(text, self._unicode))
                actor.GetTextProperty().SetColor(*colour)
                actor.VisibilityOn()
            else:
                actor.VisibilityOff()
        self.legend_lines = lines
        self._layout_side()

    def _update_help(self, state: AppState) -> None:
        on = bool(state.help)
        for a in self._help_actors:
            a.SetVisibility(on)
        self.overlay_ren.SetDraw(on)  # an empty overlay layer still costs ~10 ms a frame under llvmpipe
        self._layout_side()

    # ================================================================ text actors
    def _make_texts(self) -> None:
        import vtk

        from .view3d import _font

        self._unicode = font_file() is not None
        self._caption = vtk.vtkTextActor()
        self._legend_title = vtk.vtkTextActor()
        self._legend_title.SetInput("Arrows at the probe")
        self._legend = [vtk.vtkTextActor() for _ in range(8)]
        self._readout_title = vtk.vtkTextActor()
        self._readout_title.SetInput("At the probe")
        self._readout = vtk.vtkTextActor()
        self._hint = vtk.vtkTextActor()
        self._hint.SetInput("h: keys and help")
        for a, colour in ((self._caption, (1.0, 0.93, 0.75)), (self._legend_title, (0.62, 0.64, 0.70)),
                          (self._readout_title, (0.62, 0.64, 0.70)), (self._readout, (0.93, 0.93, 0.95)),
                          (self._hint, (0.62, 0.64, 0.70)), *((x, (1, 1, 1)) for x in self._legend)):
            _font(a.GetTextProperty(), 14, colour)
            a.GetTextProperty().SetVerticalJustificationToTop()
            a.SetPickable(False)
            self.side_ren.AddViewProp(a)
        self._readout.GetTextProperty().SetLineSpacing(1.15)
        self.readout_lines: list[str] = []
        self.legend_lines: list = []
        # help overlay: a dark box, the keys column and the descriptions column
        pts = vtk.vtkPoints()
        for p in ((0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)):
            pts.InsertNextPoint(*p)
        quad = vtk.vtkCellArray()
        quad.InsertNextCell(4, [0, 1, 2, 3])
        poly = vtk.vtkPolyData()
        poly.SetPoints(pts)
        poly.SetPolys(quad)
        self._help_box_points = pts
        m = vtk.vtkPolyDataMapper2D()
        m.SetInputData(poly)
        self._help_box_poly = poly
        self._help_box = vtk.vtkActor2D()
        self._help_box.SetMapper(m)
        self._help_box.GetProperty().SetColor(0.05, 0.055, 0.07)
        self._help_box.GetProperty().SetOpacity(0.97)
        self._help_keys = vtk.vtkTextActor()
        self._help_text = vtk.vtkTextActor()
        self._help_title = vtk.vtkTextActor()
        self._help_title.SetInput("Keyboard and mouse")
        rows = help_lines()
        self._help_keys.SetInput(plain("\n".join(k for k, _ in rows), self._unicode))
        self._help_text.SetInput(plain("\n".join(t for _, t in rows), self._unicode))
        self.help_rows = rows
        for a, colour in ((self._help_keys, (0.30, 0.72, 1.0)), (self._help_text, (0.93, 0.93, 0.95)),
                          (self._help_title, (1.0, 0.93, 0.75))):
            _font(a.GetTextProperty(), 14, colour)
            a.GetTextProperty().SetVerticalJustificationToTop()
            a.GetTextProperty().SetLineSpacing(1.2)
        self._help_actors = (self._help_box, self._help_keys, self._help_text, self._help_title)
        for a in self._help_actors:
            a.SetPickable(False)
            a.VisibilityOff()
            self.overlay_ren.AddViewProp(a)
        if not self.controls:
            self._hint.VisibilityOff()

    # ================================================================ widgets
    def _make_widgets(self) -> None:
        from .widgets import Slider, Toggle

        iren, ren = self.interactor, self.controls_ren
        g = self._guarded
        deg = "\u00b0" if font_file() else " deg"
        self.sliders = {
            "azimuth": Slider("azimuth", iren, ren, g(lambda v: self.state.with_light_angles(azimuth=v)),
                              lambda v: f"light azimuth  {v:.0f}{deg}", rng=(-180.0, 180.0), stream=True),
            "elevation": Slider("elevation", iren, ren, g(lambda v: self.state.with_light_angles(elevation=v)),
                                lambda v: f"light elevation  {v:.0f}{deg}", rng=ELEVATION_RANGE, stream=True),
            "amplitude": Slider("amplitude", iren, ren, g(lambda v: self.state.with_scene(amplitude=float(v))),
                                lambda v: f"bump amplitude a  {float(v):.4g}", rng=(0.0, 1.0)),
            "technique": Slider("technique", iren, ren, g(lambda c: self.state.with_scene(technique=c)),
                                lambda c: f"technique:  {c}", choices=TECHNIQUE_NAMES),
            "surface": Slider("surface", iren, ren, g(lambda c: self.state.with_surface(c)),
                              lambda c: f"surface:  {c}", choices=CHOICES["surface"]),
            "height": Slider("height", iren, ren, g(lambda c: self.state.with_height(c)),
                             lambda c: f"height map:  {c}", choices=CHOICES["height"]),
            "texture": Slider("texture", iren, ren, g(lambda c: self.state.replace(texture=c)),
                              lambda c: f"3D texture:  {c}", choices=CHOICES["texture"]),
            "renorm": Slider("renorm", iren, ren, g(lambda c: self.state.with_scene(renorm=c)),
                             lambda c: f"renormalize:  {c}", choices=CHOICES["renorm"]),
        }
        change = {
            "glyphs": lambda on: self.state.replace(glyphs=on),
            "field": lambda on: self.state.replace(field=on),
            "displaced": lambda on: self.state.replace(displaced=on),
            "error_map": lambda on: self.state.replace(error_map=on),
            "mistake": lambda on: self.state.with_scene(mistake=on),
            "directx": lambda on: self.state.with_scene(green="directx" if on else "opengl"),
            "normal8": lambda on: self.state.with_scene(normal_bits=8 if on else 32),
        }
        self.toggles = {name: Toggle(name, iren, ren, g(change[name]), plain(TOGGLE_LABELS[name], self._unicode))
                        for name in TOGGLES}
        for wdg in (*self.sliders.values(), *self.toggles.values()):
            wdg.enable()

    def _guarded(self, make_state: Callable):
        """A widget callback: value -> new state -> apply; errors are recorded, never raised into VTK."""

        def callback(value):
            self._guard(lambda: self.apply(make_state(value)))

        return callback

    def _guard(self, fn: Callable) -> None:
        try:
            fn()
        except Exception as exc:  # an error in a callback must not kill the window
            msg = f"{type(exc).__name__}: {exc}".splitlines()[0]
            self.errors.append(msg)
            if not isinstance(exc, ValueError):
                traceback.print_exc()
            print(f"bump-explorer: {msg}", file=sys.stderr)

    def _sync_widgets(self, state: AppState) -> None:
        s = state.scene
        az, el = state.light_angles
        sl = self.sliders
        rng = state.amplitude_range
        if rng != getattr(self, "_amplitude_range", None):
            sl["amplitude"].set_range(*rng)
            sl["amplitude"]._last = None
            self._amplitude_range = rng
        values = {"azimuth": az, "elevation": min(max(el, ELEVATION_RANGE[0]), ELEVATION_RANGE[1]),
                  "amplitude": s.effective_amplitude, "technique": s.technique, "surface": s.surface,
                  "height": s.height if s.height in CHOICES["height"] else CHOICES["height"][0],
                  "texture": state.texture, "renorm": s.renorm}
        for name, v in values.items():
            if sl[name]._last != v:  # touch only what moved: a VTK text or slider change costs a redraw
                sl[name].set(v)
        flags = {"glyphs": state.glyphs, "field": state.field, "displaced": state.displaced,
                 "error_map": state.error_map, "mistake": s.mistake, "directx": s.green == "directx",
                 "normal8": s.normal_bits == 8}
        for name, on in flags.items():
            if self.toggles[name].value != on:
                self.toggles[name].set(on)

    def _make_light_handle(self) -> None:
        import vtk

        w = vtk.vtkSphereWidget()
        w.SetInteractor(self.interactor)
        w.SetDefaultRenderer(self.scene_ren)
        w.SetCurrentRenderer(self.scene_ren)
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
        w.AddObserver("InteractionEvent", lambda o, e: self._guard(self._handle_moved))
        w.AddObserver("EndInteractionEvent", lambda o, e: self._handle_drag(False))
        self.light_handle = w
        self.scene_view.light_handle = w
        w.On()

    def _handle_drag(self, on: bool) -> None:
        self._dragging_handle = on
        if not on:
            self._guard(lambda: self._handle_moved(final=True))

    def _handle_moved(self, final: bool = False) -> None:
        c = np.asarray(self.light_handle.GetCenter(), dtype=np.float64)
        d = c - np.asarray(surface_centre(self.state.scene.surface))
        if np.linalg.norm(d) < 1e-9:
            return
        new = self.state.with_light_direction(d)
        if final:
            self._dragging_handle = False
            self._keys.pop("light", None)  # re-place the handle on its circle
        self.apply(new)

    # ================================================================ events
    def _bind_events(self) -> None:
        iren = self.interactor
        self._tags = {}

        def add(event, fn, priority):
            self._tags[(event, priority)] = iren.AddObserver(event, fn, priority)

        add("CharEvent", self._on_char, 2.0)
        add("KeyPressEvent", self._on_key, 1.5)
        # Below the widgets (0.5) and above the interactor style (0.0): what no widget took.
        for ev in ("LeftButtonPressEvent", "LeftButtonReleaseEvent", "MouseMoveEvent", "RightButtonPressEvent",
                   "MiddleButtonPressEvent", "MouseWheelForwardEvent", "MouseWheelBackwardEvent"):
            add(ev, self._on_mouse, 0.25)
        for ev in ("MouseWheelForwardEvent", "MouseWheelBackwardEvent"):
            add(ev, self._after_camera_interaction, -1.0)
        add("ConfigureEvent", lambda o, e: self._guard(self._layout), 0.0)
        self.render_window.AddObserver("WindowResizeEvent", lambda o, e: self._guard(self._layout))
        for key in ("Up", "Down", "v", "b", "C", "plus", "minus"):
            self.plotter.clear_events_for_key(key, raise_on_missing=False)
        self._bind_style()

    def _bind_style(self) -> None:
        """Button releases after a camera drag reach only the style (it grabs the mouse): watch them there."""
        style = self.interactor.GetInteractorStyle()
        if style is None or style is getattr(self, "_style", None):
            return
        self._style = style
        style.AddObserver("LeftButtonReleaseEvent", self._on_style_release, -1.0)  # PyVista's own calls OnLeftButtonUp
        for button in ("Right", "Middle"):
            # an observer on the style replaces its handler: call the handler, then look at the camera
            style.AddObserver(f"{button}ButtonReleaseEvent",
                              lambda o, e, b=button: (getattr(o, f"On{b}ButtonUp")(), self._after_camera_interaction(o, e)))

    def _on_style_release(self, obj, event) -> None:
        x, y = self.interactor.GetEventPosition()
        press, self._press = self._press, None
        if press is not None and not self._dragging_handle and abs(press[0] - x) + abs(press[1] - y) <= 4 \
                and self._poked(x, y) == "scene":
            self._guard(lambda: self._probe_from_scene(x, y))
        else:
            self._after_camera_interaction(obj, event)

    def _abort(self, event: str, priority: float) -> None:
        self.interactor.GetCommand(self._tags[(event, priority)]).SetAbortFlag(1)

    def _on_char(self, obj, event) -> None:
        self._abort("CharEvent", 2.0)  # no VTK default shortcut (3 stereo, w wireframe, r reset, ...)

    def _on_key(self, obj, event) -> None:
        key = self.interactor.GetKeySym()
        if key in RESERVED:
            step = 1 if key == "n" else -1
            for cb in self._step_callbacks:
                self._guard(lambda cb=cb: cb(step))
            return
        self._guard(lambda: self._key_state(key))

    def _key_state(self, key: str) -> None:
        new = apply_key(self.state, key)
        if new is not None:
            self.apply(new)

    def _poked(self, x, y):
        for name, ren in (("image", self.image_ren), ("scene", self.scene_ren), ("side", self.side_ren),
                          ("controls", self.controls_ren)):
            if ren.GetDraw() and ren.IsInViewport(int(x), int(y)):
                return name
        return None

    def _on_mouse(self, obj, event) -> None:
        x, y = self.interactor.GetEventPosition()
        where = self._poked(x, y)
        if event == "MouseMoveEvent":
            if self._dragging_probe:
                self._guard(lambda: self._probe_from_image(x, y))
                self._abort(event, 0.25)
            return
        if event == "LeftButtonReleaseEvent":  # only seen when the style did not grab the mouse
            if self._dragging_probe:
                self._dragging_probe = False
                self._abort(event, 0.25)
            return
        if where == "image" and event == "LeftButtonPressEvent":
            self._dragging_probe = True
            self._guard(lambda: self._probe_from_image(x, y))
            self._abort(event, 0.25)
            return
        if where == "scene":
            if event == "LeftButtonPressEvent":
                self._press = (x, y)
            return
        self._abort(event, 0.25)  # image, text and control viewports keep their cameras

    def _after_camera_interaction(self, obj, event) -> None:
        if self.scene_view is None or self._camera_applied is None:
            return
        if self._camera_tuple() == self._camera_applied:
            return

        def sync():
            c = self.scene_ren.GetActiveCamera()
            look_at = (tuple(c.GetPosition()), tuple(c.GetFocalPoint()), tuple(c.GetViewUp()))
            self.apply(self.state.with_scene(look_at=look_at))

        self._guard(sync)

    def _probe_from_scene(self, x, y) -> None:
        uv = self.scene_view.pick_uv(x, y)
        if uv is not None:
            self.apply(self.state.replace(probe=uv))

    def _probe_from_image(self, x, y) -> None:
        if self.frame is None:
            return
        px = self.image_view.display_to_pixel(x, y)
        if px is None:
            return
        from .view2d import pixel_uv

        uv = pixel_uv(self.frame.raster, *px)
        if uv is not None:
            self.apply(self.state.replace(probe=uv))

    # ================================================================ layout
    def _layout(self, force: bool = False) -> None:
        size = tuple(self.render_window.GetSize())
        if size[0] < 64 or size[1] < 64:
            return
        if not force and size == self._size:
            return
        self._size = size
        s = self.state.scene if self.state is not None else Scene()
        lay = compute_layout(size[0], size[1], aspect=s.size[0] / s.size[1], panes=self.panes,
                             controls=self.controls, side=self.side)
        self.layout = lay
        for name, ren in (("scene", self.scene_ren), ("image", self.image_ren)):
            if name in lay.views:
                ren.SetViewport(*lay.normalized(lay.views[name]))
        if lay.side is not None:
            self.side_ren.SetViewport(*lay.normalized(lay.side))
        if lay.controls is not None:
            self.controls_ren.SetViewport(*lay.normalized(lay.controls))
        self.controls_ren.SetDraw(lay.controls is not None)
        f = lay.font
        strip = (lay.controls[2] - lay.controls[0], lay.controls[3] - lay.controls[1]) if lay.controls else (1, 1)
        for name, (title_xy, (p0, p1)) in lay.sliders.items():
            self.sliders[name].place(title_xy, p0, p1, lay.control_font, strip, knob=f)
        for name, (rect, label_xy) in lay.toggles.items():
            self.toggles[name].place(rect, label_xy, lay.control_font)
        if self.scene_view is not None:
            self.scene_view.set_label_size(round(1.05 * f))
        self._layout_side()
        self._layout_help()
        self._fit_image_camera()

    def _fit_image_camera(self) -> None:
        if self.image_view is not None:
            self.image_view.fit_camera()

    def _layout_side(self) -> None:
        """Caption, legend and readout from the top of the text column, in the largest font that fits."""
        lay = getattr(self, "layout", None)
        if lay is None or lay.side is None:
            return
        x0, y0, x1, y1 = lay.side
        caption = self.state.caption if self.state is not None else None
        legend = (self.legend_lines or [("", (1, 1, 1))] * 6) if self.scene_view is not None else []
        self._legend_title.SetVisibility(bool(legend))
        if not legend:
            for a in self._legend:
                a.VisibilityOff()
        hint = self.controls and not (self.state is not None and self.state.help)
        for f in range(lay.font, 7, -1):
            pad = 0.8 * f
            width = x1 - x0 - 2 * pad
            small = max(7, round(0.86 * f))
            cap = wrap(caption, width, f) if caption else []
            readout = [w for line in self.readout_lines for w in wrap(line, width, f)]
            need = (pad + (len(cap) * 1.25 * f + 0.8 * f if cap else 0)
                    + (1.45 * small + len(legend) * 1.3 * f + 0.7 * f if legend else 0) + 1.45 * small + len(readout) * 1.36 * f + (2.0 * small if hint else 0.3 * f))
            if need <= y1 - y0:
                break
        y = y1 - pad
        if cap:
            self._caption.SetInput(plain("\n".join(cap), self._unicode))
            self._caption.GetTextProperty().SetFontSize(f)
            self._caption.SetDisplayPosition(int(x0 + pad), int(y))
            self._caption.VisibilityOn()
            y -= len(cap) * 1.25 * f + 0.8 * f
        else:
            self._caption.VisibilityOff()
        if legend:
            self._legend_title.GetTextProperty().SetFontSize(small)
            self._legend_title.SetDisplayPosition(int(x0 + pad), int(y))
            y -= 1.45 * small
            for i, a in enumerate(self._legend):
                a.GetTextProperty().SetFontSize(f)
                a.SetDisplayPosition(int(x0 + pad), int(y))
                if i < len(legend):
                    y -= 1.3 * f
            y -= 0.7 * f
        self._readout_title.GetTextProperty().SetFontSize(small)
        self._readout_title.SetDisplayPosition(int(x0 + pad), int(y))
        y -= 1.45 * small
        self._readout.SetInput(plain("\n".join(readout), self._unicode))
        self._readout.GetTextProperty().SetFontSize(f)
        self._readout.SetDisplayPosition(int(x0 + pad), int(y))
        self._hint.GetTextProperty().SetFontSize(small)
        self._hint.GetTextProperty().SetVerticalJustificationToBottom()
        self._hint.SetDisplayPosition(int(x0 + pad), int(y0 + 0.5 * small))
        self._hint.SetVisibility(hint)
        self.side_font = f

    def _layout_help(self) -> None:
        lay = self.layout
        w, h = lay.size
        f = lay.font
        rows = len(self.help_rows)
        key_col = 2 + max(len(k) for k, _ in self.help_rows) * 0.62  # in font sizes
        text_col = max(len(t) for _, t in self.help_rows) * 0.56
        need_w, need_h = (key_col + text_col + 2.2) * f, (rows + 3.2) * 1.2 * f * 1.15
        size = max(8, int(f * min(1.0, (w - 2 * f) / need_w, (h - f) / need_h)))
        box_w, box_h = need_w * size / f, need_h * size / f
        x0, y0 = (w - box_w) / 2, (h - box_h) / 2
        for i, (px, py) in enumerate(((x0, y0), (x0 + box_w, y0), (x0 + box_w, y0 + box_h), (x0, y0 + box_h))):
            self._help_box_points.SetPoint(i, px, py, 0.0)
        self._help_box_points.Modified()
        self._help_box_poly.Modified()
        self._help_title.GetTextProperty().SetFontSize(round(1.15 * size))
        self._help_title.SetDisplayPosition(int(x0 + size), int(y0 + box_h - 0.8 * size))
        for a in (self._help_keys, self._help_text):
            a.GetTextProperty().SetFontSize(size)
        top = y0 + box_h - 2.6 * size
        self._help_keys.SetDisplayPosition(int(x0 + size), int(top))
        self._help_text.SetDisplayPosition(int(x0 + (1 + key_col) * size), int(top))

    # ================================================================ rendering
    def render(self) -> None:
        """Redraw the window (off screen always; on screen once shown)."""
        if self.off_screen or self._shown:
            self.render_window.Render()

    def screenshot(self, path=None) -> np.ndarray:
        """The window as an (H, W, 3) uint8 array; also written to ``path`` (PNG) if given."""
        self.render_window.Render()
        import vtk
        from vtkmodules.util.numpy_support import vtk_to_numpy

        grab = vtk.vtkWindowToImageFilter()
        grab.SetInput(self.render_window)
        grab.SetInputBufferTypeToRGB()
        grab.ReadFrontBufferOff()
        grab.ShouldRerenderOff()
        grab.Update()
        out = grab.GetOutput()
        w, h, _ = out.GetDimensions()
        img = vtk_to_numpy(out.GetPointData().GetScalars()).reshape(h, w, -1)[::-1, :, :3].copy()
        if path is not None:
            from ..render.image import write_png

            write_png(path, img)
        return img

    def show(self) -> None:
        """Open the window and run its event loop until it is closed."""
        self._shown = True
        self._bind_style()
        self.plotter.show(auto_close=False)

    def close(self) -> None:
        for wdg in (*self.sliders.values(), *self.toggles.values()):
            wdg.widget.Off()
        if getattr(self, "light_handle", None) is not None:
            self.light_handle.Off()
        self.plotter.close()

    def check_finite(self) -> list[str]:
        """Names of the things holding a NaN or inf: the state, the glyph vectors, the image buffer."""
        bad = []
        if not is_finite_state(self.state):
            bad.append("state")
        if self.scene_view is not None:
            for k, v in self.scene_view.glyph_vectors.items():
                if not np.all(np.isfinite(v)):
                    bad.append(f"glyph {k}")
            if self.scene_view.field_vectors is not None and not np.all(np.isfinite(self.scene_view.field_vectors)):
                bad.append("field")
        if self.frame is not None and not np.all(np.isfinite(self.frame.rgb)):
            bad.append("image")
        return bad
