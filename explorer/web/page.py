"""The explorer's web page: a trame app per session (layout, widgets, events), over one AppState.

Each browser page is its own small trame application: a trame ``Server`` object with
its own state and its own wslink protocol on the page's websocket (``/ws/<id>``), so
what the server pushes to one page (an image, the 3D scene) never reaches another, and
no page can change another's state. :class:`Page` builds that app:

* the layout (Vuetify 3): the 3D scene (trame-vtk's ``VtkLocalView``: vtk.js draws it in
  the browser), the CPU image with the probe marker, the legend and the readout, and the
  widgets of :data:`explorer.app.widget_specs.SLIDERS` and ``TOGGLE_CHANGES`` with the
  desktop's names and ranges: sliders for the light and the amplitude, selectors for the
  choices, switches for the toggles; the desktop's keys (:data:`explorer.app.keymap.KEYMAP`)
  on the whole page;
* the 3D scene, serialized by trame-vtk in the render worker and published from the
  event loop (:meth:`Page.scene_delta`, :meth:`Page.scene_full`);
* the events, each turned into a new :class:`~explorer.app.state.AppState` by the same
  pure functions the window uses, and handed to the classroom server's ``on_state``.

The page's protocol (what the bench speaks too): the widgets are trame state keys
(``azimuth``, ``amplitude``, ``technique``, ... ``glyphs``, ``mistake``, ...) sent by
``trame.state.update``; an optional ``event_seq`` sent with them comes back as
``frame_seq`` with the image that shows the change. Keys, clicks, the camera and the lamp are
``trame.trigger`` calls (``key``, ``pick_image``, ``pick_3d``, ``light_drag``: the point of the 3D
view the lamp was dragged to, as fractions, and whether the drag goes on; ``camera``: the camera,
whether the drag goes on (see :data:`CAMERA_MOVING`) and optionally an event number answered
as ``frame_seq``). The server
pushes ``image`` (a JPEG data URL), ``marker``, ``labels`` (the arrows' names, drawn over the
3D view), ``lamp`` (where the lamp's grip goes over it), ``download`` (``s``: a PNG to save), ``readout``,
``legend``, ``notice``, ``camera3d`` (a camera set on the server, which the page gives its vtk.js view:
:data:`SET_CAMERA`) and the widgets' values, and the 3D scene through
trame-vtk.
"""

from __future__ import annotations

import json
import math

from ..app.widget_specs import SLIDERS, widget_values
from ..app.keymap import KEYMAP, WINDOW_KEYS
from ..app.layout import TOGGLE_LABELS, TOGGLES
from . import trame_glue
from .guard import camera_look_at

DEG = "\u00b0"
WIDGET_KEYS = (*SLIDERS, *TOGGLES)
STREAMED = tuple(name for name, spec in SLIDERS.items() if spec.choices is None)
# browser KeyboardEvent.key -> the keysym of KEYMAP / WINDOW_KEYS (the rest are the same string)
BROWSER_KEYS = {"ArrowLeft": "Left", "ArrowRight": "Right", "ArrowUp": "Up", "ArrowDown": "Down", "[": "bracketleft",
                "]": "bracketright", ",": "comma", ".": "period", "?": "question", "Home": "Home"}
PAGE_KEYS = {**{b: k for b, k in BROWSER_KEYS.items()},
             **{k: k for k in KEYMAP if k not in BROWSER_KEYS.values()}, "r": "r", "s": "s"}
SAVE_TEXT = "download the CPU image as a PNG"
TITLE = "bump-explorer: bump mapping, live"

CSS = """
html, body { margin: 0; overflow: auto; }
.bx { font-size: 15px; }
.bx .pane { background: #131a1f; border-radius: 6px; padding: 6px; position: relative; }
.bx .pane-title { font-size: 13px; color: #9fb0bd; margin: 0 0 4px 2px; }
.bx .view3d { width: 100%; aspect-ratio: 1 / 1; position: relative; container-type: inline-size; }
.bx .label3d { position: absolute; transform: translate(-50%, -50%); pointer-events: none; font-weight: 700;
               white-space: nowrap; line-height: 1; text-shadow: 1px 1px 2px #000, 0 0 3px #000; z-index: 2; }
.bx .picture { position: relative; line-height: 0; }
.bx .picture img { width: 100%; height: auto; image-rendering: auto; cursor: crosshair; display: block; }
.bx .marker { position: absolute; width: 18px; height: 18px; margin: -10px 0 0 -10px; border: 2px solid #33f2f2;
              border-radius: 50%; pointer-events: none; }
.bx .marker.hidden { border-color: #8c8c99; }
.bx .lamp-grip { position: absolute; width: 30px; height: 30px; margin: -15px 0 0 -15px; border-radius: 50%;
                 border: 2px dashed rgba(255, 255, 190, 0.75); cursor: grab; z-index: 3; touch-action: none; }
.bx .lamp-grip.held { cursor: grabbing; border-style: solid; }
.bx .legend div, .bx .readout div { font-size: 15px; line-height: 1.45; white-space: pre-wrap; }
.bx .side-title { font-size: 13px; color: #9fb0bd; margin: 6px 0 2px 0; }
.bx .notice { color: #ffd166; min-height: 1.4em; font-size: 15px; }
.bx .keys { font-size: 14px; color: #a9b8c4; line-height: 1.6; }
.bx .keys .key { display: inline-block; white-space: nowrap; margin-right: 1.6em; }
.bx .keys b { color: #e8eef2; font-weight: 600; }
.bx .v-slider .v-label, .bx .v-switch .v-label { font-size: 15px; opacity: 0.95; }
"""


def _keys_script() -> str:
    """The page-wide key listener: known keys (not typed into a field or slider) become ``key`` triggers."""
    return ("window.addEventListener('keydown', (e) => {"
            f" const map = {json.dumps(PAGE_KEYS).replace(chr(34), chr(39))};"  # single quotes: inside an attribute
            " const t = e.target; if (e.ctrlKey || e.metaKey || e.altKey) return;"
            " if (t && t.closest && t.closest('input, textarea, select, [role=slider], .v-field, .v-select')) return;"
            " const k = map[e.key]; if (!k) return; e.preventDefault(); trigger('key', [k]); })")


_CAMERA = "$event.pokedRenderer.getActiveCamera().get()"
CAMERA_RATE = 30
"""Cameras a page sends a second at most while its 3D view is dragged. The CPU image trails the 3D
view by the time since the last camera sent (up to 1/CAMERA_RATE) and that camera's picture's round
trip; each costs the server the class shares a preview (:data:`explorer.web.view.DRAG_PREVIEW`), drawn
only when no other page waits and from the page's latest camera, so a busy server skips cameras rather
than queue them (see ``bump-explorer bench serve --drag``)."""
CAMERA_MOVING = (f"(Date.now() - camera_sent >= {1000 // CAMERA_RATE}) && (camera_sent = Date.now(),"
                 f" trigger('camera', [{_CAMERA}, true]))")
"""vtk.js's ``Animation`` event, every frame of a drag or wheel zoom in the 3D view: the camera, at most
:data:`CAMERA_RATE` times a second (the server draws each page's latest state only, one picture at a time)."""
CAMERA_END = f"trigger('camera', [{_CAMERA}, false])"
"""``EndAnimation``: the camera where the drag or zoom ended."""

SET_CAMERA = "camera3d && trame.refs.scene3d && trame.refs.scene3d.setCamera(camera3d)"
"""A camera the server put on the 3D view (Home, ``r``, a preset, the teacher's) becomes vtk.js's: the
``camera3d`` state key changes (:meth:`Page.push`), and the page sets its view's camera to it."""

CLICK_SLOP = 4
"""Pixels the pointer may move between press and release in the 3D view for a click (a pick); farther, it
was a drag that turned the camera (the browser calls both a click)."""
PRESS_3D = "pressed_3d = [$event.clientX, $event.clientY]"
RELEASE_3D = "moved_3d = Math.hypot($event.clientX - pressed_3d[0], $event.clientY - pressed_3d[1])"

MOUSE = (("click", "on the surface or the image: move the probe (drag on the image: the probe follows)"),
         ("drag", "in the 3D view: turn the camera (the CPU image follows)"),
         ("drag the lamp", "(the small sphere in its dashed ring) to move the light"))

_IN_VIEW = ("[($event.clientX - $event.currentTarget.parentElement.getBoundingClientRect().left)"
            " / $event.currentTarget.parentElement.getBoundingClientRect().width,"
            " ($event.clientY - $event.currentTarget.parentElement.getBoundingClientRect().top)"
            " / $event.currentTarget.parentElement.getBoundingClientRect().height]")
LAMP_PRESS = ("$event.stopPropagation(); $event.preventDefault();"
              " $event.currentTarget.setPointerCapture($event.pointerId); lamp_at = " + _IN_VIEW + "; lamp_held = true")
"""A press on the lamp's grip: the 3D view's camera does not turn (vtk.js never sees it); the grip is held."""
LAMP_MOVE = (f"lamp_held && (lamp_at = {_IN_VIEW}, Date.now() - camera_sent >= {1000 // 15})"
             " && (camera_sent = Date.now(), trigger('light_drag', [lamp_at[0], lamp_at[1], true]))")
"""The held grip follows the pointer at once; the server is sent where, a few times a second (as a camera drag)."""
LAMP_RELEASE = "lamp_held && (lamp_held = false, trigger('light_drag', [lamp_at[0], lamp_at[1], false]))"
DOWNLOAD = ("trame.state.watch(['download'], (d) => { if (!d) return;"
            " const doc = window.document, a = doc.createElement('a'); a.href = d.url; a.download = d.name; doc.body.appendChild(a); a.click(); a.remove(); })")
"""``s``: the server's PNG of the CPU image (``download``: {name, url}) saved by the browser as a download."""


def key_help() -> list[tuple[str, str]]:
    """(keys, what they do) of the page: the desktop's keys (:data:`~explorer.app.keymap.KEYMAP`), reset, the mouse."""
    rows = [(label, text) for label, text, _ in KEYMAP.values() if label and label != "h  or  ?"]
    rows.append(("r", WINDOW_KEYS["r"][1]))
    rows.append(("s", SAVE_TEXT))
    return rows + list(MOUSE)


def page_values(state) -> dict:
    """The widgets' values and titles for ``state`` (what the page's controls show)."""
    values, flags = widget_values(state)
    out = {name: (round(float(v), 6) if isinstance(v, float) else v) for name, v in values.items()}
    out.update(flags)
    out["amplitude_max"] = float(state.amplitude_range[1])
    out["amplitude_step"] = float(state.amplitude_range[1]) / 400
    for name, spec in SLIDERS.items():
        if spec.choices is None:
            out[f"title_{name}"] = spec.title(values[name], DEG)
    uploaded = state.scene.height not in SLIDERS["height"].choices
    out["height_label"] = f"height map (yours: {state.scene.height.rsplit('/', 1)[-1]})" if uploaded else "height map"
    if uploaded:
        out["height"] = None  # the selector shows no bundled height, so that picking one is a change
    return out


def close_enough(a, b) -> bool:
    """Widget values equal up to rounding (a float slider's echo must not jump its thumb)."""
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return math.isclose(float(a), float(b), rel_tol=1e-6, abs_tol=1e-9)
    return a == b


def same_view(a, b, tol: float = 1e-6) -> bool:
    """Two (eye, target, up) show the same view: eye and target agree, and so do the ups across the view
    direction (a camera keeps only the part of its up orthogonal to where it looks)."""
    import numpy as np

    from ..vecmath import normalize

    ea, ta, ua = (np.asarray(x, dtype=np.float64) for x in a)
    eb, tb, ub = (np.asarray(x, dtype=np.float64) for x in b)
    scale = max(1.0, float(np.linalg.norm(ea - ta)))
    if not (np.allclose(ea, eb, atol=tol * scale) and np.allclose(ta, tb, atol=tol * scale)):
        return False
    d = normalize(ta - ea, fallback=(0.0, 0.0, 0.0))  # eye on the target: no direction to take out

    def across(u):
        u = u - (u @ d) * d
        return normalize(u, fallback=u)

    return bool(np.allclose(across(ua), across(ub), atol=1e-5))


class Page:
    """One session's trame app.

    Parameters
    ----------
    sid : str
        The session id (its websocket path and secret).
    view : explorer.web.view.PageView
    state : AppState
        The session's state when the page opens (the widgets start there).
    handlers : object
        The classroom server: ``on_widgets(sid, changes, seq)``, ``on_key(sid, keysym)``,
        ``on_pick_image(sid, fx, fy)``, ``on_pick_3d(sid, event)``, ``on_camera(sid, camera)``,
        ``on_light_drag(sid, fx, fy, moving)``,
        ``on_follow(sid, on)``, ``on_upload(sid, file)``, ``seen(sid)``.
    follow_mode, teacher : bool
        Teacher mode is on; this page is the teacher's.
    """

    def __init__(self, sid: str, view, handlers, state, follow_mode: bool = False, teacher: bool = False):
        import trame_client.module as client_module
        from trame.ui.vuetify3 import VAppLayout
        from trame.widgets import client, html, vtk as vtk_widgets, vuetify3 as v3
        from trame_server import Server

        from . import textures
        from .scene_sync import install

        install()  # the scene's delta at the cost of what changed (explorer.web.scene_sync)
        textures.install()  # a texture replaced in vtk.js, not stacked (explorer.web.textures)
        self.sid = sid
        self.view = view
        self.handlers = handlers
        self.syncing = True  # until ready(): trame calls every change listener once when its server starts
        self.client_camera = None  # (eye, target, up) of the page's vtk.js camera, as last sent or set
        self.cameras_set = 0
        srv = Server(name=f"bump-explorer-{sid[:8]}")
        srv.client_type = "vue3"
        srv.enable_module(client_module)
        self.server = srv
        st = srv.state
        st.trame__title = TITLE
        st.update({"image": "", "image_size": [1, 1], "marker": None, "labels": [], "readout": [], "legend": [],
                   "notice": "", "frame_seq": 0, "event_seq": 0, "following": bool(follow_mode and not teacher),
                   "upload": None, "picking_modes": ["click"], "camera_sent": 0, "pressed_3d": [0, 0], "moved_3d": 0,
                   "lamp": None, "lamp_held": False, "lamp_at": [0, 0], "download": None, "camera3d": None})
        # the page's own bookkeeping, never sent
        st.client_only("camera_sent", "pressed_3d", "moved_3d", "lamp_held", "lamp_at")
        st.update(page_values(state))

        h = handlers
        with VAppLayout(srv, theme="dark") as layout:
            client.Style(CSS)
            client.ClientTriggers(mounted=_keys_script() + "; " + DOWNLOAD)
            client.ClientStateChange(value="camera3d", change=SET_CAMERA)
            with v3.VContainer(fluid=True, classes="bx pa-2"):
                with v3.VRow(dense=True, align="center", classes="mb-1"):
                    html.Div("bump-explorer", classes="text-h6 ml-2")
                    html.Div("Blinn's bump mapping and its successors, live", classes="ml-3 text-medium-emphasis")
                    v3.VSpacer()
                    if teacher:
                        v3.VChip("teacher: the class follows you", color="amber", size="small", classes="mr-2")
                    elif follow_mode:
                        v3.VSwitch(v_model=("following", True), label="follow the teacher", color="amber",
                                   hide_details=True, density="compact", classes="mr-4 flex-grow-0")
                with v3.VRow(dense=True):
                    with v3.VCol(cols=12, md=4):
                        with html.Div(classes="pane"):
                            html.Div("3D scene: drag to turn, click the surface to move the probe",
                                     classes="pane-title")
                            with html.Div(classes="view3d", press_3d=PRESS_3D, release_3d=RELEASE_3D,
                                          __events=[("press_3d", "pointerdown.capture"),
                                                    ("release_3d", "pointerup.capture")]):
                                self.vtk_view = vtk_widgets.VtkLocalView(
                                    view.render_window, ref="scene3d", picking_modes=("picking_modes",),
                                    click=f"moved_3d <= {CLICK_SLOP} && trigger('pick_3d', [$event])",
                                    interactor_events=("events", ["Animation", "EndAnimation"]),
                                    Animation=CAMERA_MOVING, EndAnimation=CAMERA_END)
                                # the arrows' names, where the server placed them apart (vtk.js draws no 2D text)
                                html.Div("{{ l.t }}", v_for="l in labels", key=("l.t",), classes="label3d",
                                         style=("{left: (100 * l.x) + '%', top: (100 * l.y) + '%', color: l.c,"
                                                " fontSize: (100 * l.s) + 'cqw'}",))
                                # the lamp's grip: dragged, it moves the light (the window's light handle)
                                html.Div(v_show=("lamp || lamp_held",), id="lamp-grip", title="drag to move the light",
                                         classes=("lamp_held ? 'lamp-grip held' : 'lamp-grip'",),
                                         style=("lamp_held ? {left: (100 * lamp_at[0]) + '%',"
                                                " top: (100 * lamp_at[1]) + '%'} : lamp ? {left: (100 * lamp.x) + '%',"
                                                " top: (100 * lamp.y) + '%'} : {}",),
                                         lamp_press=LAMP_PRESS, lamp_move=LAMP_MOVE, lamp_release=LAMP_RELEASE,
                                         lamp_cancel=LAMP_RELEASE,
                                         __events=[("lamp_press", "pointerdown"), ("lamp_move", "pointermove"),
                                                   ("lamp_release", "pointerup"), ("lamp_cancel", "pointercancel")])
                    with v3.VCol(cols=12, md=4):
                        with html.Div(classes="pane"):
                            html.Div("CPU image (the desktop app's renderer): click or drag to move the probe",
                                     classes="pane-title")
                            with html.Div(classes="picture"):
                                pick = ("trigger('pick_image', [$event.offsetX / $event.target.clientWidth,"
                                        " $event.offsetY / $event.target.clientHeight])")
                                html.Img(src=("image",), id="cpu-image", alt="the CPU image", draggable="false",
                                         click=pick, mousemove=f"$event.buttons === 1 && {pick}")  # drag: the probe follows
                                html.Div(classes=("marker && marker.seen ? 'marker' : 'marker hidden'",),
                                         style=("marker ? {left: (100 * marker.x) + '%', top: (100 * marker.y) + '%'}"
                                                " : {display: 'none'}",))
                    with v3.VCol(cols=12, md=4):
                        with html.Div(classes="pane"):
                            html.Div("Arrows at the probe", classes="side-title")
                            with html.Div(classes="legend", id="legend"):
                                html.Div("{{ row[0] }}", v_for="row in legend", style=("{color: row[1]}",))
                            html.Div("At the probe", classes="side-title")
                            with html.Div(classes="readout", id="readout"):
                                html.Div("{{ line }}", v_for="line in readout")
                            html.Div("{{ notice }}", classes="notice mt-2", id="notice")
                with html.Div(classes="pane mt-2"):
                    with v3.VRow(dense=True):
                        for name, spec in SLIDERS.items():
                            if spec.choices is not None:
                                continue
                            with v3.VCol(cols=12, md=4):
                                rng = ({"min": 0.0, "max": ("amplitude_max",), "step": ("amplitude_step",)}
                                       if spec.rng is None else {"min": spec.rng[0], "max": spec.rng[1], "step": 1})
                                html.Div(f"{{{{ title_{name} }}}}", classes="text-body-1")
                                with html.Div(id=f"slider-{name}"):
                                    v3.VSlider(v_model=(name,), hide_details=True, density="compact", color="amber",
                                               **rng)
                    with v3.VRow(dense=True):
                        for name, spec in SLIDERS.items():
                            if spec.choices is None:
                                continue
                            label = ("height_label",) if name == "height" else spec.title("", DEG).split(":")[0]
                            with v3.VCol(cols=6, md=2):
                                # the choices in a state variable: a bare list would render as a binding (:items="none")
                                v3.VSelect(v_model=(name,), items=(f"choices_{name}", list(spec.choices)),
                                           label=label, density="compact", hide_details=True, id=f"select-{name}")
                        with v3.VCol(cols=12, md=2):
                            v3.VFileInput(v_model=("upload",), label="your height PNG", accept="image/png",
                                          density="compact", hide_details=True, show_size=True, id="upload")
                    with v3.VRow(dense=True):
                        for name in TOGGLES:
                            with v3.VCol(cols="auto", classes="mr-5"):
                                v3.VSwitch(v_model=(name,), label=TOGGLE_LABELS[name], color="amber",
                                           hide_details=True, density="compact", id=f"toggle-{name}")
                    with html.Div(classes="keys mt-2", id="keys"):
                        for label, text in key_help():
                            with html.Span(classes="key"):
                                html.B(label)
                                html.Span(f" {text}")
        self.layout = layout
        # The 3D scene is serialized in the render worker (scene_delta, scene_full) and only published here:
        # the view's own on-ready update would serialize on the event loop.
        srv.controller.on_server_ready.discard(self.vtk_view.update)
        self.scene_key = "scene_scene3d"  # trame-vtk keeps a local view's whole scene in state "scene_<ref>"

        # client -> server: widget values (v-model), follow, upload; triggers for keys, clicks, camera
        @st.change(*WIDGET_KEYS)
        def _widgets(**kw):
            if self.syncing:
                return
            changes = {k: st[k] for k in st.modified_keys if k in WIDGET_KEYS}
            if changes:
                h.on_widgets(sid, changes, st["event_seq"])

        @st.change("following")
        def _follow(following, **kw):
            if not self.syncing:
                h.on_follow(sid, bool(following))

        @st.change("upload")
        def _upload(upload, **kw):
            if upload and not self.syncing:
                h.on_upload(sid, upload)

        srv.controller.trigger("key")(lambda keysym=None: h.on_key(sid, keysym))
        srv.controller.trigger("pick_image")(lambda fx=None, fy=None: h.on_pick_image(sid, fx, fy))
        srv.controller.trigger("pick_3d")(lambda event=None: h.on_pick_3d(sid, event))
        srv.controller.trigger("light_drag")(lambda fx=None, fy=None, moving=False: h.on_light_drag(sid, fx, fy,
                                                                                                    moving))

        def _camera(camera=None, moving=False, seq=None):
            self.client_camera = camera_look_at(camera)
            h.on_camera(sid, camera, moving, seq)

        srv.controller.trigger("camera")(_camera)

    def ready(self) -> None:
        """From now on the page's changes are events (called once its trame server has started)."""
        self.syncing = False

    # ------------------------------------------------------------ server -> page
    def push(self, page: dict, delta, state, seq=None, notice=None, following=None) -> None:
        """Send the new views, the 3D scene's ``delta`` (or None) and the widgets' values for ``state``."""
        st = self.server.state
        values = {k: v for k, v in page_values(state).items() if not close_enough(st[k], v)}
        values.update(page)
        camera = values.pop("camera3d", None)
        if camera is not None:
            shown = camera_look_at(camera)
            if self.client_camera is None or shown is None or not same_view(shown, self.client_camera):
                self.cameras_set += 1  # numbered: the same camera again (Home twice, a drag between) is a change
                values["camera3d"] = dict(camera, n=self.cameras_set)
            self.client_camera = shown
        if seq is not None:
            values["frame_seq"] = int(seq)
        if notice is not None:
            values["notice"] = notice
        if following is not None:
            values["following"] = bool(following)
        self.syncing = True
        try:
            with st:
                st.update(values)
        finally:
            self.syncing = False
        if delta is not None and self.server.protocol is not None:
            self.server.protocol.publish("trame.vtk.delta", delta)

    def scene_delta(self) -> dict:
        """What changed in the 3D scene since it was last serialized (run where the views are updated)."""
        return trame_glue.scene(self.vtk_view, self.view.render_window, full=False)

    def scene_full(self) -> dict:
        """The whole 3D scene, for a page mounting its view (run where the views are updated)."""
        return trame_glue.scene(self.vtk_view, self.view.render_window, full=True)

    def set_scene(self, full: dict) -> None:
        """Put the whole scene where a (re)connecting page's view mounts it from."""
        self.syncing = True
        try:
            with self.server.state as st:
                st[self.scene_key] = full
        finally:
            self.syncing = False

    def release(self) -> None:
        """Let go of what trame-vtk keeps for this page beyond the page itself (called when its session ends).

        trame-vtk files each trame server's helper in a module-level table by server name, never
        removed: the helper's ``vtkWebApplication`` (its encoder threads) and, through its object
        map and protocols, the page's trame server, VTK scene and last pictures would outlive the
        session. The scene's cached properties in trame-vtk go too (:func:`explorer.web.scene_sync.forget`),
        and the render window is finalized, in case anything gave it an OpenGL context.
        """
        from .scene_sync import forget

        for context in trame_glue.release_helper(self.server):  # the scene's serialization contexts
            forget(context)
        self.vtk_view.release_resources()
        self.view.release()

    def say(self, notice: str, **values) -> None:
        """Show ``notice`` on the page (an error, a refused upload), and set the state ``values`` with it."""
        self.syncing = True
        try:
            with self.server.state as st:
                st.notice = notice
                st.update(values)
        finally:
            self.syncing = False
