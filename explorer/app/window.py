"""The explorer window: one :class:`AppState`, two views that follow it, widgets that change it.

This module is the composition. :class:`Explorer` owns a PyVista plotter whose render
window holds the renderers (:mod:`~explorer.app.renderers`) the
:class:`~explorer.app.layout.Layout` places: the 3D scene (:mod:`~explorer.app.view3d`), the CPU image (:mod:`~explorer.app.view2d`),
the side column (:mod:`~explorer.app.side_panel`), the caption band, the control
strip (:mod:`~explorer.app.vtk_widgets`) and the help overlay
(:mod:`~explorer.app.help_overlay`). Input goes through :mod:`~explorer.app.events`;
sizes come from :mod:`~explorer.app.sizes`, the font from :mod:`~explorer.app.typeset`.

Every input builds a new state and calls :meth:`Explorer.apply`, which compares
:func:`~explorer.app.layers.layer_keys` of the old and new states and updates only
the layers whose inputs changed. The CPU image comes from one
:class:`~explorer.render.Renderer`, whose cache keeps the raster: moving the light or
the amplitude re-shades, it never re-rasterizes. Window actions (quit, save, full
screen, reset) are methods here, bound to keys by :data:`explorer.app.keymap.WINDOW_KEYS`.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import os
import sys
import time
import traceback
import weakref
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ..memo import Memo
from ..render.context import scene_camera
from ..scene import Scene
from .sizes import DESK, PROJECTOR, Sizes
from .layers import AppContext, layer_keys, layers_to_update
from .layout import compute_layout
from .preview import PreviewPolicy, preview_size
from .renderers import Renderers
from .state import AppState, is_finite_state
from .timers import Timers
from .panel_model import panel_legend, panel_model
from .typeset import font_file

DEFAULT_WINDOW = (1280, 680)
NOTICE_SECONDS = 2.5
FIRST_RUN_MESSAGE = ("First run on this machine:\ncompiling the CPU renderer (20-30 s).\n"
                     "Later runs start in seconds.")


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


@dataclass(frozen=True)
class Options:
    """What a window is built with: its panes, whether it has the widget strip and the text column, off
    screen or not, and its text and arrow sizes (see :class:`Explorer`'s parameters)."""

    panes: str
    controls: bool
    side: bool
    off_screen: bool
    sizes: Sizes


@dataclass
class Screen:
    """The window on screen: shown yet, its size when last laid out, full screen (and the size and
    place it had before), a quit asked for (``q``, ``Esc``)."""

    shown: bool = False
    size: tuple | None = None
    fullscreen: bool = False
    windowed: tuple | None = None
    quit_requested: bool = False


_OPEN: "weakref.WeakSet[Explorer]" = weakref.WeakSet()
"""The explorers whose window is open (:meth:`Explorer.close` takes them out)."""


@atexit.register
def _close_open_windows() -> None:
    """At interpreter exit, close what a script left open (see :meth:`Explorer.close`)."""
    for ex in list(_OPEN):
        ex.close()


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
        Build the text column (legend, readout; the caption without the strip).
    msaa : int
        Multisamples (0 = anti-aliasing off: under Mesa's software renderer any
        multisampling costs 2-4x per frame).
    projector : bool
        Bigger text and thicker arrows for a room (:data:`explorer.app.sizes.PROJECTOR`).
    save_dir : path
        Where ``s`` saves the window.
    sizes : explorer.app.sizes.Sizes, optional
        Text and arrow sizes; overrides ``projector`` (lessons draw the window into slides
        with :data:`explorer.app.sizes.SLIDE`, text never under 11 px).
    defer_picture : bool
        Open the window before the first CPU image (a first run, whose picture waits
        for numba to compile the renderer): until :meth:`show` has put the
        window on screen, the image view says what is happening instead
        (:data:`FIRST_RUN_MESSAGE`), then the picture is made in the event loop.

    Attributes
    ----------
    state : AppState
    options : Options
        What the window was built with.
    screen : Screen
        The window on screen (shown, full screen, quit asked for).
    rens : explorer.app.renderers.Renderers
        The VTK renderers of the window's regions (``rens.scene``, ``rens.image``, ...).
    timers : explorer.app.timers.Timers
        One-shot callbacks in the event loop (:meth:`later`).
    renderer : explorer.render.Renderer
        The CPU renderer (its ``memo.computed`` counts rasterizations and the rest).
    memo : Memo
        The 3D view's cache (meshes, textures, probe vectors, N' field).
    updates : Counter
        How many times each layer was updated.
    errors : list of str
        Errors raised inside callbacks (shown on stderr; tests assert there are none).
    saved : list of Path
        Files written by ``s``.
    picture_pending : bool
        A deferred window's first CPU image is still to be made (:meth:`make_first_picture`).
    first_picture_hooks : list of callables
        Called once that picture is made (a lesson checks its step's probe against it).
    """

    def __init__(self, state=None, window_size=DEFAULT_WINDOW, off_screen: bool = False, panes: str = "both",
                 controls: bool = True, side: bool = True, msaa: int = 0, title: str = "bump-explorer",
                 projector: bool = False, save_dir=None, sizes=None, defer_picture: bool = False):
        if off_screen:
            prepare_offscreen()
        import pyvista as pv

        from ..render import Renderer
        from .help_overlay import HelpOverlay
        from .events import Input
        from .side_panel import CaptionBand, SidePanel
        from .view2d import ImageView
        from .view3d import SceneView

        state = as_state(state)
        w, h = (int(x) for x in window_size)
        self.options = Options(panes, controls, side, off_screen, sizes or (PROJECTOR if projector else DESK))
        compute_layout(w, h, panes=panes, controls=controls, side=side, sizes=self.options.sizes)  # validate early
        self.save_dir = Path(save_dir) if save_dir is not None else Path.cwd()
        self.errors: list[str] = []
        self.updates: Counter = Counter()
        self.memo = Memo(capacity=3)
        self.renderer = Renderer()
        self.frame = None
        self.state: AppState | None = None
        self.start_state = state
        self.saved: list[Path] = []
        self.screen = Screen()
        self.applying = False
        self.glyph_scale = 1.0
        self.panel_model = None  # the last PanelModel (explorer.app.panel_model): readout and the picture's reading
        self._suppress_render = False
        self._keys: dict = {}
        self._step_callbacks: list[Callable[[int], None]] = []
        self.preview = PreviewPolicy()
        self.render_seconds = 0.0  # the CPU renderer's share of the last update (the previews' budget)
        self.preview_factor = 1  # the picture shown: 1 full, k a preview with 1/k of the pixels a side

        pv.global_theme.multi_samples = int(msaa)
        self.plotter = pv.Plotter(off_screen=off_screen, window_size=[w, h], lighting="none", border=False,
                                  title=title)
        _OPEN.add(self)
        self.render_window = self.plotter.render_window
        self.render_window.SetMultiSamples(int(msaa))
        self.interactor = self.plotter.iren.interactor
        self.rens = Renderers(self.plotter)
        self.timers = Timers(self.interactor, self.guard)

        self.scene_view = SceneView(self.rens.scene, self.memo, self.derived, self.options.sizes) \
            if panes in ("both", "scene") else None
        self.image_view = ImageView(self.rens.image) if panes in ("both", "image") else None
        self.picture_pending = bool(defer_picture) and self.image_view is not None  # see make_first_picture
        self.first_picture_hooks: list[Callable[[], None]] = []  # run once the deferred picture is made
        self.rens.drop(scene=self.scene_view is not None, image=self.image_view is not None, side=side)
        unicode_ok = font_file() is not None
        self.panel = SidePanel(self.rens.side, unicode_ok, self.options.sizes, hint=controls)
        self.band = CaptionBand(self.rens.caption, unicode_ok)
        self.help = HelpOverlay(self.rens.overlay, unicode_ok, self.options.sizes)
        self.ui = None
        if controls:
            from .vtk_widgets import Controls

            self.ui = Controls(self.interactor, self.rens.controls, lambda: self.state,
                               lambda new: self.guard(lambda: self.apply(new)))
        self.sliders = self.ui.sliders if self.ui else {}
        self.toggles = self.ui.toggles if self.ui else {}
        self.input = Input(self)
        self.light_handle = None
        if self.scene_view is not None:
            self.input.make_light_handle()
            self.light_handle = self.input.light_handle
        self.state = state
        self.relayout(force=True)
        self.apply(state)

    # ================================================================ state
    def apply(self, new: AppState, redo=()) -> None:
        """Make the window show ``new``, updating only the layers whose inputs changed (and ``redo``)."""
        if not isinstance(new, AppState):
            raise ValueError(f"apply needs an AppState, got {type(new).__name__}")
        keys = layer_keys(new, self.options.panes)
        changed = layers_to_update(self._keys, keys, redo, full_picture=self._preview_at_rest())
        old, self.state = self.state, new
        sv, iv = self.scene_view, self.image_view
        probe = functools.cache(lambda: self.derived(new).probe_vectors)  # computed once, if a layer needs it
        started, self.render_seconds = time.perf_counter(), 0.0

        self.applying = True
        try:
            if "caption" in changed and (old is None or old.caption != new.caption):
                self.relayout(force=True)  # the caption band's height changes the layout
            if "camera" in changed:
                self._apply_camera(new.scene)
            if sv is not None:
                sv.apply_layers(new, changed, probe, place_handle=not self.input.dragging_handle)
            if iv is not None and self.picture_pending:
                iv.say(FIRST_RUN_MESSAGE, round(self.layout.font * 1.2))
            elif iv is not None:
                if "image" in changed:
                    self._update_image(new, camera_changed="camera" in changed or self.preview_factor > 1)
                if "marker" in changed or "image" in changed:
                    self._update_marker(new, probe())
            if sv is not None and {"labels", "glyphs", "light", "camera", "marker", "image", "marks"} & set(changed):
                self._fit_glyphs()
            if self.options.side:
                if "readout" in changed or "marker" in changed or "image" in changed:
                    self._update_readout(new, probe())
                if "legend" in changed:
                    self._update_legend()
            if "help" in changed:
                self.help.show(bool(new.help))
            if {"readout", "marker", "image", "legend", "help", "caption", "notice"} & set(changed):
                self._layout_panel()
            if "notice" in changed and new.notice:
                self._clear_notice_later(new.notice)
            if self.ui is not None:
                self.ui.sync(new)
            self._keys = keys
            self.updates.update(changed)
        finally:
            self.applying = False
        if "camera" in changed and self.input.camera_moving:  # the previews' budget: the step's other CPU work
            self.preview.step_measured(time.perf_counter() - started, self.render_seconds)
        self.render()

    def set_caption(self, text: str | None) -> None:
        """Show a caption (lessons) across the top of the window; None removes it."""
        self.apply(self.state.replace(caption=text or None))

    def notify(self, text: str) -> None:
        """Show ``text`` for a moment in place of the key hint."""
        self.apply(self.state.replace(notice=text))

    def on_step(self, callback: Callable[[int], None]) -> None:
        """Call ``callback(+1)`` on key ``n``, ``callback(-1)`` on ``b`` and ``callback(0)`` on ``r`` (reset)."""
        self._step_callbacks.append(callback)

    def step(self, direction: int) -> None:
        """A lesson's next / back / first step (``n``, ``b``, ``r``); without a lesson ``n`` and ``b`` say so."""
        if not self._step_callbacks and direction:
            from .keymap import NO_LESSON

            self.notify(NO_LESSON)
            return
        for cb in self._step_callbacks:
            self.guard(lambda cb=cb: cb(direction))

    # ================================================================ window actions
    def quit(self) -> None:
        """Leave the event loop (``q``, ``Esc``); :meth:`close` then closes the window."""
        self.screen.quit_requested = True
        if self.screen.shown:
            self.interactor.TerminateApp()

    def save(self, path=None) -> Path:
        """Write the window to ``path`` (default: the next free ``bump-explorer-NNN.png`` in ``save_dir``)."""
        if path is None:
            n = 1
            while (self.save_dir / f"bump-explorer-{n:03d}.png").exists():
                n += 1
            path = self.save_dir / f"bump-explorer-{n:03d}.png"
        path = Path(path)
        self.screenshot(path)
        self.saved.append(path)
        print(f"bump-explorer: saved {path}")
        self.notify(f"saved {path.name}")
        return path

    def toggle_fullscreen(self) -> None:
        """Full screen on / off (``f``): the window moved to the screen's corner at the screen's size, then back
        to the size and place it had; off screen only the flag changes.

        VTK's ``SetFullScreen`` is not used: on X it destroys and re-creates the window under the running
        interactor, which crashes in libX11 without a window manager and, with a second ``f``, leaves an
        override-redirect window that takes no input. The one window keeps its events: a window manager
        is asked for its full-screen state (:func:`explorer.app.x11.request_fullscreen`; it resizes the
        window and gives the old size back), and without one the window is moved and sized here.
        """
        from .x11 import request_fullscreen, window_id

        screen = self.screen
        screen.fullscreen = not screen.fullscreen
        if not screen.shown:
            return
        rw = self.render_window
        if request_fullscreen(window_id(rw), screen.fullscreen):
            pass  # the window manager resizes the window: its ConfigureEvent lays it out again
        elif screen.fullscreen:
            screen.windowed = (tuple(rw.GetSize()), tuple(rw.GetPosition()))
            rw.SetPosition(0, 0)
            rw.SetSize(*rw.GetScreenSize())
        elif screen.windowed is not None:
            size, position = screen.windowed
            rw.SetSize(*size)
            rw.SetPosition(*position)
        self.relayout()
        self.render()

    def reset(self) -> None:
        """Everything back to the start (``r``): a lesson goes back to its first step."""
        if self._step_callbacks:
            self.step(0)
        else:
            self.apply(self.start_state)

    def _clear_notice_later(self, text: str) -> None:
        def clear():
            if self.state.notice == text:
                self.apply(self.state.replace(notice=None))

        self.later("notice", NOTICE_SECONDS, clear)

    def later(self, name: str, seconds: float, fn: Callable[[], None]) -> None:
        """Run ``fn`` once, ``seconds`` from now, in the event loop (shown windows only); a later call with the
        same ``name`` replaces the pending one."""
        if self.screen.shown:
            self.timers.later(name, seconds, fn)

    def refine(self) -> None:
        """Replace a preview by the full picture once the camera has come to rest (:mod:`explorer.app.preview`)."""
        if self._preview_at_rest():
            self.apply(self.state)  # apply adds the image to what changed

    def _preview_at_rest(self) -> bool:
        """A preview is shown though the camera no longer moves."""
        return self.preview_factor > 1 and not self.input.camera_moving

    # ================================================================ derived quantities
    def derived(self, state: AppState) -> AppContext:
        """The 3D view's derived data for ``state`` (probe vectors, N' field; meshes and maps from the CPU renderer's cache)."""
        return AppContext(state, self.memo, self.renderer)

    # ================================================================ layers
    def _apply_camera(self, scene: Scene) -> None:
        """The scene's camera on the 3D view, framing the layout's picture rectangle exactly."""
        if self.scene_view is None:
            return
        lay = getattr(self, "layout", None)
        if lay is not None and "scene" in lay.views:
            self.scene_view.apply_camera(scene_camera(scene), lay.views["scene"], lay.pictures["scene"])
        else:
            self.scene_view.apply_camera(scene_camera(scene))
        self.input.camera_applied = self.input.camera_tuple()

    def _update_image(self, state: AppState, camera_changed: bool = False) -> None:
        """Render the CPU image of ``state``: a preview while the camera moves and the full picture would lag
        VTK's frame (:mod:`explorer.app.preview`), else the full picture (its cost after a camera change is
        what that decision reads)."""
        from .view2d import frame_picture

        s = state.scene
        moving, refining = self.input.camera_moving, self.preview_factor > 1
        k = self.preview.factor(moving, s, state.error_map) if camera_changed else 1
        t = time.perf_counter()
        if k > 1:
            self.frame = self.renderer.render(s.replace(size=preview_size(s.size, k)))
            self.render_seconds = time.perf_counter() - t
            self.image_view.show(self.frame.rgb, s.size, enlarge=k)
        else:
            self.frame = self.renderer.render(s)
            self.render_seconds = time.perf_counter() - t
            if camera_changed and (moving or refining):  # not a first picture's compile
                self.preview.measured(s, self.render_seconds)
            # the error map's colour bar goes over the picture's edge
            self.image_view.show(frame_picture(self.frame, state.error_map), s.size)
        self.preview_factor = k

    def _update_marker(self, state: AppState, vectors: dict) -> None:
        s = state.scene
        point = vectors["displaced"] if s.technique == "displacement" else vectors["point"]
        self.image_view.update_marker(scene_camera(s), point, s.size, self.frame.raster, state.probe)

    def _fit_glyphs(self) -> None:
        """Arrows scaled to stay in the 3D view, labels placed apart (hidden for a probe out of sight)."""
        lay = getattr(self, "layout", None)
        if self.scene_view is None or lay is None or not self.state.glyphs:
            self.glyph_scale = 1.0
            return
        seen = self.image_view.marker_visible if self.image_view is not None and self.frame is not None else None
        self.glyph_scale = self.scene_view.fit(self.state, lay.pictures["scene"], lay.views["scene"], seen)
        if self._legend() != self.panel.legend_lines:  # the legend says how much the arrows were scaled
            self._update_legend()
            self._layout_panel()

    def _marker(self):
        """The probe's marker as (x, y, seen) in image pixels, or None (no image, or not placed)."""
        iv = self.image_view
        return None if iv is None or iv.marker_pixel is None else (*iv.marker_pixel, iv.marker_visible)

    def probe_pixel_error(self):
        """The technique's angle error at the probe's pixel, only while the error map is shown
        (:func:`explorer.app.view2d.probe_pixel_error`)."""
        from .view2d import probe_pixel_error

        return probe_pixel_error(self.frame, self.state.error_map, self._marker())

    def _update_readout(self, state: AppState, vectors: dict) -> None:
        """The readout of :func:`~explorer.app.panel_model.panel_model`: the picture's N' at the probe's pixel."""
        frame = None if self.image_view is None else self.frame
        outside = self.scene_view is not None and self.scene_view.glyphs_outside
        self.panel_model = panel_model(state, vectors, frame, self._marker(), self.glyph_scale, state.scene.size,
                                       outside=outside, slide=self.options.sizes.slide)
        self.panel.set_readout(self.panel_model.readout)

    def _legend(self) -> list:
        outside = self.scene_view is not None and self.scene_view.glyphs_outside
        return panel_legend(self.state, self.glyph_scale, outside)

    def _update_legend(self) -> None:
        self.panel.set_legend(self._legend())

    @property
    def readout_lines(self) -> list[str]:
        return self.panel.readout_lines

    @property
    def legend_lines(self) -> list:
        return self.panel.legend_lines

    # ================================================================ layout
    def relayout(self, force: bool = False) -> None:
        """Place every renderer, widget and text for the window's current size (and caption)."""
        size = tuple(self.render_window.GetSize())
        if size[0] < 64 or size[1] < 64:
            return
        if not force and size == self.screen.size:
            return
        self.screen.size = size
        st = self.state
        s = st.scene if st is not None else Scene()
        opt = self.options
        lay = compute_layout(size[0], size[1], aspect=s.size[0] / s.size[1], panes=opt.panes,
                             controls=opt.controls, side=opt.side, caption=st.caption if st else None,
                             sizes=opt.sizes)
        self.layout = lay
        self.rens.place(lay)
        self.band.layout(lay)
        if self.ui is not None:
            self.ui.place(lay)
        if self.scene_view is not None:
            self.scene_view.set_label_size(round(opt.sizes.label * lay.font))
        self.help.layout(lay)
        if self.image_view is not None:
            self.image_view.fit_camera()
        if st is not None:
            self._apply_camera(s)
            self._fit_glyphs()
            self._layout_panel()

    def _layout_panel(self) -> None:
        lay, st = getattr(self, "layout", None), self.state
        if lay is None or st is None:
            return
        self.panel.layout(lay, st.caption, legend=self.scene_view is not None, help_shown=st.help, notice=st.notice)

    # ================================================================ callbacks
    def guard(self, fn: Callable) -> None:
        """Run ``fn``; an error is recorded and printed, never raised into VTK (it must not kill the window)."""
        try:
            fn()
        except Exception as exc:  # noqa: BLE001
            msg = f"{type(exc).__name__}: {exc}".splitlines()[0]
            self.errors.append(msg)
            if not isinstance(exc, ValueError):
                traceback.print_exc()
            print(f"bump-explorer: {msg}", file=sys.stderr)

    # ================================================================ rendering
    @contextlib.contextmanager
    def rendering(self):
        """Inside a redraw VTK already started: changes made here draw in it (no nested render)."""
        self._suppress_render = True
        try:
            yield
        finally:
            self._suppress_render = False

    def render(self) -> None:
        """Redraw the window (off screen always; on screen once shown)."""
        if (self.options.off_screen or self.screen.shown) and not self._suppress_render:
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
        """Open the window and run its event loop until it is closed or ``q`` / ``Esc`` is pressed."""
        self.screen.shown = True
        self.input.bind_style()
        if self.picture_pending:
            self.later("first picture", 0.05, self.make_first_picture)  # the window is drawn first
        self.plotter.show(auto_close=False)

    def make_first_picture(self) -> None:
        """The CPU image a deferred window was opened without (see ``defer_picture``)."""
        if not self.picture_pending:
            return
        self.picture_pending = False
        self.image_view.say(None)
        self.apply(self.state, redo=("image", "marker"))
        for hook in self.first_picture_hooks:
            self.guard(hook)

    def close(self) -> None:
        """Close the window (again: nothing). Run at exit for a window still open, which VTK's teardown
        would otherwise crash on in the middle of an interaction (a button still held in the 3D view)."""
        if self not in _OPEN:
            return
        _OPEN.discard(self)
        if self.ui is not None:
            self.ui.off()
        if self.light_handle is not None:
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
