"""The classroom server: one aiohttp process, one trame app and one AppState per page.

Why one process with a trame app per page (and not trame's usual one state per
server, nor a launcher with a process per student): a trame server has one state,
shared by every browser connected to it, so a class on one server would move one
explorer together; a process per student costs ~250 MB and a numba warm-up each, too
much for 30 students on a 2-core machine. Here each page gets its own trame ``Server``
object (its own state, controller and wslink protocol) on its own websocket path, in
one process that holds the compiled renderer once; the trame client finds its
websocket the way it finds a launched session (it POSTs to ``./paraview/`` and gets
``sessionURL`` and ``secret`` back), so the page is trame's own, unmodified.

What it serves (and nothing else): ``/`` (the page, or a one-line refusal when the class
is full), trame's client files and the Vuetify and vtk.js bundles from the installed
packages (aiohttp static routes: no listing, no symlinks), ``POST /paraview/`` (a new
session), and ``/ws/<id>`` (a session's websocket; the id is random and also its secret).
The page sends values and events, never paths: a height image is one of the bundled
names, or a PNG uploaded as bytes, at most :data:`MAX_UPLOAD_BYTES` and
:data:`MAX_UPLOAD_PIXELS`, decoded by the command line's own checks
(:func:`explorer.heights.load_image_height`).

More than one process (``serve --workers N``): this server is then the front of N others,
each a whole classroom server holding its share of the class (:mod:`explorer.web.workers`).

Rendering. Every change of a session's state queues the session; one worker thread
renders queued sessions one at a time from their *latest* state (a slider dragged faster
than the server renders skips the intermediate values, never queues them) and
serializes their 3D scenes (trame-vtk), while the event loop only reads, dispatches and
sends. Only the worker touches a page's VTK objects. The CPU renderer (compiled kernels using both
cores) and its cache are shared by all pages; everything a page shows comes from its
own state.
"""

from __future__ import annotations

import asyncio
import hashlib
import shutil
import sys
import tempfile
import time
from collections import Counter, deque
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np

from ..app.widget_specs import SLIDERS, TOGGLE_CHANGES
from ..app.keymap import WINDOW_KEYS, apply_key
from ..app.state import AppState
from ..render.context import scene_camera
from .guard import (LAUNCH_BODY_BYTES, ClientLimit, PageTokens, camera_look_at, finite_triple, page_socket,
                    quiet_library_logs, scrub)
from .sessions import ClassFull, Sessions
from .trame_glue import SessionWebApp, page_protocol, protocol_ready, static_folder

MAX_UPLOAD_BYTES = 4 * 1024 * 1024
MAX_UPLOAD_PIXELS = 2048 * 2048
MAX_MESSAGE_BYTES = MAX_UPLOAD_BYTES + 64 * 1024
"""The largest websocket message a page may send (an upload and its wrapping); a larger one is dropped
as its first chunk arrives (:class:`explorer.web.guard.BoundedUnChunker`) and refused as an upload."""
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
REAP_SECONDS = 5.0
FULL_PAGE = """<!doctype html><html><head><meta charset="utf-8"><title>bump-explorer: the class is full</title></head>
<body style="font: 20px sans-serif; margin: 3em; background: #0b1014; color: #e8eef2"><h1>bump-explorer</h1>
<p>{message}</p></body></html>"""


def static_dirs() -> tuple[str, dict[str, str]]:
    """(trame's client folder, {url prefix: folder}) of the bundles the page loads (Vuetify, vtk.js)."""
    import trame_client.module as client_module
    import vtk
    from trame.ui.vuetify3 import VAppLayout
    from trame.widgets import vtk as vtk_widgets
    from trame_server import Server

    srv = Server(name="bump-explorer-assets")
    srv.client_type = "vue3"
    srv.enable_module(client_module)
    with VAppLayout(srv):
        vtk_widgets.VtkLocalView(vtk.vtkRenderWindow())
    return static_folder(srv), dict(srv.serve)


ANSWERS_KEPT = 200_000
"""The latest numbered events whose server-side answer times are kept (for the line printed at the stop)."""


def _draw(page, state, camera_moving=False, spent=None):
    """In the render worker: a page's views for ``state``, and the 3D scene's delta if it changed.

    ``spent`` (a Counter) gets the seconds of each stage: ``render`` and ``encode`` (the CPU
    picture), ``views`` (the rest of the views: arrows, labels, readout), ``3D serialization``.
    """
    page.view.spent.clear()  # what an update outside this (a session's first) spent is not this picture's
    t0 = time.perf_counter()
    values, scene_changed = page.view.update(state, camera_moving)
    t1 = time.perf_counter()
    delta = page.scene_delta() if scene_changed else None
    if spent is not None:
        inner = page.view.spent
        spent.update(inner)
        spent["views"] += t1 - t0 - sum(inner.values())
        spent["3D serialization"] += time.perf_counter() - t1
    return values, delta


def stage_summary(spent, pictures: int) -> str | None:
    """One line on where a picture's time on the server went (means per picture), or None before any."""
    if not pictures:
        return None
    parts = ", ".join(f"{name} {1e3 * spent[name] / pictures:.1f} ms"
                      for name in ("render", "encode", "views", "3D serialization", "protocol"))
    return f"per picture on the server, over {pictures}: {parts}"


def return_freed_memory() -> None:
    """Collect freed sessions now and give the C heap's free pages back to the system.

    A page's trame server, views and VTK scene refer to each other, so they go only at a
    collection of reference cycles, which Python runs rarely: it is run here (in the render
    worker, the one thread that touches VTK objects). Their memory was allocated from the
    heaps of the threads that made it; glibc keeps what they free for reuse (``malloc_trim``
    returns it; elsewhere nothing is done), so a day of pages coming and going would
    otherwise hold the largest class's memory all day.
    """
    import ctypes
    import ctypes.util
    import gc

    gc.collect()
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        libc.malloc_trim(0)
    except (OSError, AttributeError):
        pass


def _one_line(exc: BaseException) -> str:
    return scrub(str(exc)) or type(exc).__name__


def too_big(nbytes: int) -> str:
    """Why an upload of ``nbytes`` is refused (one line, whichever limit caught it)."""
    return f"the file is {nbytes / 1e6:.1f} MB; at most {MAX_UPLOAD_BYTES / 1e6:.0f} MB"


EVENT_NUMBERS = 2 ** 53
RECEIVED_KEPT = 64
"""A page's numbered events waiting for their picture, kept at most (the oldest go)."""


def event_number(seq, last: int) -> int | None:
    """``seq`` as a page's event number if it is one: an integer above ``last`` (the page's latest), else None."""
    if isinstance(seq, bool) or not isinstance(seq, (int, float)) or not np.isfinite(seq) or seq != int(seq):
        return None
    seq = int(seq)
    return seq if last < seq < EVENT_NUMBERS else None


class Classroom:
    """The server.

    Parameters
    ----------
    start : AppState
        Where every page starts.
    host : str
    port : int
        0 picks a free port (see :attr:`port` once started).
    max_sessions : int
    follow : bool
        Teacher mode (see :mod:`explorer.web.sessions`).
    idle_timeout, grace : float
        Seconds.
    log : file
        Where errors are written (one line each).
    workers : explorer.web.workers.Workers, optional
        This is the front of worker processes: their sessions, through this port.
    worker_key : str, optional
        This is a worker: the key its front opens sessions with.

    Attributes
    ----------
    sessions : Sessions
    errors : list of str
        Errors raised while rendering or handling events (also on ``log``).
    renders : int
        Pages rendered so far.
    """

    def __init__(self, start: AppState | None = None, host: str = "127.0.0.1", port: int = 8080,
                 max_sessions: int = 40, follow: bool = False, idle_timeout: float | None = None,
                 grace: float | None = None, log=None, per_client: int | None = None, workers=None,
                 worker_key: str | None = None):
        from ..memo import Memo
        from ..render import Renderer
        from .sessions import DEFAULT_GRACE, DEFAULT_IDLE_TIMEOUT

        self.sessions = Sessions(start, max_sessions=max_sessions, follow=follow,
                                 idle_timeout=DEFAULT_IDLE_TIMEOUT if idle_timeout is None else idle_timeout,
                                 grace=DEFAULT_GRACE if grace is None else grace)
        self.host, self.port = host, int(port)
        self.log = log or sys.stderr
        self.workers, self.worker_key = workers, worker_key
        from .guard import DEFAULT_PER_CLIENT

        self.tokens = PageTokens()  # a session for a page that was served (its HTML carries one)
        # the pages open from one address: this process's sessions, or behind workers the ones they hold for it
        alive = workers.alive if workers is not None else (lambda sid: self.sessions.get(sid) is not None)
        self.clients = ClientLimit(DEFAULT_PER_CLIENT if per_client is None else per_client, alive)
        quiet_library_logs(self.log, "bump-explorer serve: ")  # a malformed request: one line, no traceback
        # one cache for every page: keys are scenes, so pages on the same surface share one raster
        self.renderer = Renderer(memo=Memo(capacity=max(8, min(int(max_sessions), 48))))
        self.drag_renderer = Renderer(memo=Memo(capacity=16))  # drags' previews: see PageView
        self.errors: list[str] = []
        self.renders = 0
        self.spent: Counter = Counter()  # seconds per stage of the pictures drawn (stage_summary)
        self.answer_seconds: deque[float] = deque(maxlen=ANSWERS_KEPT)  # numbered events: received to pushed
        self.reap_every = REAP_SECONDS
        self._worker = ThreadPoolExecutor(max_workers=1, thread_name_prefix="bump-render")
        self._queue: deque[str] = deque()
        self._queued: set[str] = set()
        self._busy: set[str] = set()
        self._wake: asyncio.Event | None = None
        self._tasks: list[asyncio.Task] = []
        self._runner = None
        self._upload_dir = Path(tempfile.mkdtemp(prefix="bump-explorer-uploads-"))
        self._www, self._serve = static_dirs()
        html = (Path(self._www) / "index.html").read_text(encoding="utf-8")
        self._index_html = html.replace("<html ", '<html data-session-manager-url="paraview/?page={token}" ', 1)

    # ================================================================ life cycle
    def warm_up(self) -> None:
        """Render the start state, then every technique and Dot3 variant on a small picture.

        One render worker serves the whole class, so a kernel numba compiles on a student's
        first switch (in a fresh install) would stall every page; here each one is compiled, or
        loaded from numba's cache, before the URL is printed.
        """
        from ..scene import RENORM_MODES, TECHNIQUE_NAMES
        from .view import PageView

        PageView(self.renderer).update(self.sessions.start)
        small = self.sessions.start.scene.replace(size=(48, 48))
        variants = [small.replace(technique=t) for t in TECHNIQUE_NAMES]
        variants += [small.replace(technique="normal-map", renorm=m) for m in RENORM_MODES]
        variants += [small.replace(technique="normal-map", normal_bits=8), small.replace(technique="blinn", mistake=True)]
        for scene in variants:
            self.renderer.render(scene)

    async def start(self) -> int:
        """Listen; returns the port."""
        from aiohttp import web

        self._wake = asyncio.Event()
        app = web.Application(client_max_size=LAUNCH_BODY_BYTES)  # uploads come over the page's websocket
        app.add_routes([web.get("/", self._index), web.get("/index.html", self._index),
                        web.post("/paraview/", self._launch), web.get("/ws/{sid}", self._websocket)])
        if self.workers is not None or self.worker_key is not None:
            from .workers import session_route

            app.add_routes([web.get("/w/{k}/ws/{sid}", self.workers.relay)] if self.workers is not None else
                           [web.post("/worker/session", session_route(self, self.worker_key))])
        for prefix in sorted(self._serve, reverse=True):
            app.add_routes([web.static(f"/{prefix}", self._serve[prefix], follow_symlinks=False)])
        app.add_routes([web.static("/", self._www, follow_symlinks=False)])
        self._runner = web.AppRunner(app, handle_signals=False, access_log=None)
        await self._runner.setup()
        site = web.TCPSite(self._runner, self.host, self.port)
        await site.start()
        self.port = self._runner.addresses[0][1]
        self._tasks = [asyncio.create_task(self._pump()), asyncio.create_task(self._reap())]
        return self.port

    async def stop(self) -> None:
        for t in self._tasks:
            t.cancel()
        for s in self.sessions:
            await self._free(s.id)
        if self._runner is not None:
            await self._runner.cleanup()
        if self.workers is not None:
            await self.workers.close()
            await asyncio.get_running_loop().run_in_executor(None, self.workers.stop)
        self._worker.shutdown(wait=True, cancel_futures=True)
        shutil.rmtree(self._upload_dir, ignore_errors=True)

    # ================================================================ HTTP
    async def _index(self, request):
        from aiohttp import web

        if not self.sessions.has_room(request.query.get("teacher")):
            return web.Response(status=503, content_type="text/html",
                                text=FULL_PAGE.format(message=self.sessions.full_message))
        # the page's launcher POST hands this token back: only a page that was served opens a session
        return web.Response(text=self._index_html.replace("{token}", self.tokens.issue(), 1), content_type="text/html",
                            headers={"Cache-Control": "no-store"})

    async def _launch(self, request):
        """trame's launcher protocol: a new session, ``{sessionURL, secret}`` (or 503 and why)."""
        from aiohttp import web

        if request.content_length is not None and request.content_length > LAUNCH_BODY_BYTES:
            return web.json_response({"error": "request too large"}, status=413)
        if not self.tokens.take(request.query.get("page")):
            return web.json_response({"error": "open the explorer's page to get a place (reload it)"}, status=403)
        try:
            body = await request.json()
        except Exception:  # noqa: BLE001 - a body that is not JSON (or too large) asks for a plain student session
            body = {}
        token = body.get("teacher") if isinstance(body, dict) else None
        client = request.remote or "?"
        if not self.sessions.is_teacher_token(token) and not self.clients.has_room(client):
            # a page of this address that was closed (or reloaded) gives its place up first (behind workers
            # a closed page's place is free already: it counts while its websocket is relayed)
            gone = [] if self.workers is not None else [
                s for s in map(self.sessions.get, self.clients.open_here(client)) if s.disconnected_at is not None]
            if not gone:
                return web.json_response({"error": self.clients.message()}, status=429)
            await self._free(min(gone, key=lambda s: s.disconnected_at).id)
        if self.workers is not None:  # a worker's session, through this port (explorer.web.workers)
            answer, sid = await self.workers.launch(token)
            if sid is not None:
                self.clients.add(client, sid)
            return answer
        try:
            s = await self.open_session(token)
        except ClassFull as exc:
            return web.json_response({"error": str(exc)}, status=503)
        self.clients.add(client, s.id)
        return web.json_response({"sessionURL": f"ws://USE_HOST/ws/{s.id}", "secret": s.id})

    async def _websocket(self, request):
        from aiohttp import web

        sid = request.match_info["sid"]
        s = self.sessions.get(sid)
        if s is None or "handler" not in s.data:
            raise web.HTTPNotFound(text="no such session (it ended: reload the page)")
        self.sessions.connected(sid)
        page = s.data["page"]  # the page mounts its 3D view from the whole scene as it is now
        page.set_scene(await asyncio.get_running_loop().run_in_executor(self._worker, page.scene_full))
        try:
            return await s.data["handler"].handleWsRequest(request)
        finally:
            self.sessions.disconnected(sid)

    # ================================================================ sessions
    async def open_session(self, teacher_token=None):
        """Open a session with its page and protocol, its first picture and 3D scene already made.

        The first views are computed (in the render worker) before the page can connect, so
        the scene the page's vtk.js view mounts with is complete.
        """
        from .page import Page
        from .view import PageView

        s = self.sessions.open(teacher_token)
        loop = asyncio.get_running_loop()
        try:
            view = await loop.run_in_executor(self._worker, PageView, self.renderer, self.drag_renderer)
            first, _ = await loop.run_in_executor(self._worker, view.update, s.state)
            page = Page(s.id, view, self, s.state, follow_mode=self.sessions.follow_mode, teacher=s.teacher)
            page.server.state.update(first)
            protocol = page_protocol(page.server, s.id)
            handler = page_socket(protocol, SessionWebApp(), MAX_MESSAGE_BYTES,
                                  lambda size, sid=s.id: self._refuse_upload(sid, too_big(size)))
            protocol_ready(protocol, self.port)
            page.set_scene(await loop.run_in_executor(self._worker, page.scene_full))
            page.ready()
        except BaseException:
            self.sessions.close(s.id)
            raise
        s.data.update(page=page, handler=handler, seq=0)
        return s

    async def _free(self, sid: str) -> None:
        s = self.sessions.get(sid)
        if s is None:
            return
        handler = s.data.get("handler")
        upload = s.data.get("upload")
        page = s.data.get("page")
        self.sessions.close(sid)  # drops the page, its trame server and its VTK scene
        self._queued.discard(sid)
        if handler is not None:
            try:
                await handler.disconnectClients()
            except Exception:  # noqa: BLE001 - a socket already gone
                pass
        if upload is not None:
            Path(upload).unlink(missing_ok=True)
        if page is not None:  # in the render worker: only it touches a page's VTK objects
            await asyncio.get_running_loop().run_in_executor(self._worker, page.release)

    async def _reap(self) -> None:
        while True:
            await asyncio.sleep(self.reap_every)
            expired = self.sessions.expired()
            for s in expired:
                await self._free(s.id)
            if expired:
                await asyncio.get_running_loop().run_in_executor(self._worker, return_freed_memory)

    # ================================================================ rendering
    def schedule(self, sid: str, seq=None) -> None:
        """Queue ``sid`` for a new picture of its latest state (``seq``: the event it answers)."""
        s = self.sessions.get(sid)
        if s is None:
            return
        seq = event_number(seq, int(s.data.get("seq", 0)))  # anything else is an event without a number
        if seq is not None:
            s.data["seq"] = seq
            received = s.data.setdefault("received", {})
            received[seq] = time.perf_counter()
            while len(received) > RECEIVED_KEPT:
                received.pop(next(iter(received)))
        if sid not in self._queued:
            self._queued.add(sid)
            self._queue.append(sid)
            if self._wake is not None:
                self._wake.set()

    async def _next(self) -> str:
        """The next page to draw: the first queued one whose last picture has been sent, a page whose
        camera is being dragged only when no other is waiting.

        A drag asks for a picture up to :data:`explorer.web.page.CAMERA_RATE` times a second, a
        slider move a few times: served in plain turns, two students dragging took the render
        worker from the other 28 (``bench serve --drag`` shows it in the others' latency). A drag then gets the worker's spare time, which is most of it in a class.
        """
        while True:
            ready = [sid for sid in self._queue if sid not in self._busy]  # busy: its picture is being sent
            if ready:
                sid = next((x for x in ready if not self._dragging(x)), ready[0])
                self._queue.remove(sid)
                self._queued.discard(sid)
                return sid
            self._wake.clear()
            await self._wake.wait()

    def _dragging(self, sid: str) -> bool:
        s = self.sessions.get(sid)
        return s is not None and bool(s.data.get("camera_moving"))

    async def _pump(self) -> None:
        loop = asyncio.get_running_loop()
        while True:
            sid = await self._next()
            s = self.sessions.get(sid)
            if s is None or "page" not in s.data:
                continue
            page, state, seq, moving = s.data["page"], s.state, s.data.get("seq"), s.data.get("camera_moving", False)
            self._busy.add(sid)
            try:
                result = await loop.run_in_executor(self._worker, _draw, page, state, moving, self.spent)
            except Exception as exc:  # noqa: BLE001 - one page's failure must not stop the class
                self._busy.discard(sid)
                self._error(sid, f"could not draw this state: {_one_line(exc)}")
                continue
            loop.call_soon(self._deliver, sid, page, result, seq)

    def _deliver(self, sid: str, page, result, seq) -> None:
        try:
            s = self.sessions.get(sid)
            if s is None or s.data.get("page") is not page:
                return
            values, delta = result
            t0 = time.perf_counter()
            page.push(values, delta, s.state, seq, following=s.following)
            self.spent["protocol"] += time.perf_counter() - t0
            self.renders += 1
            received = s.data.get("received")
            answered = [received.pop(n) for n in list(received or ()) if seq is not None and n <= seq]
            if answered:  # one figure a picture, its oldest event's: a page cannot outnumber the others
                self.answer_seconds.append(time.perf_counter() - min(answered))
        except Exception as exc:  # noqa: BLE001
            self._error(sid, f"could not send the picture: {_one_line(exc)}")
        finally:
            self._busy.discard(sid)
            if self._queue and self._wake is not None:
                self._wake.set()

    def _error(self, sid: str, message: str) -> None:
        self.errors.append(message)
        print(f"bump-explorer serve: {message}", file=self.log)
        s = self.sessions.get(sid)
        if s is not None and "page" in s.data:
            s.data["page"].say(message)

    # ================================================================ events (the page's, on the event loop)
    def _changed(self, sid: str, new: AppState, seq=None) -> None:
        for moved in self.sessions.change(sid, new):
            self.schedule(moved.id, seq if moved.id == sid else None)

    def _refuse(self, sid: str, message: str) -> None:
        """Say why a change was refused and put the widgets back to the session's state."""
        s = self.sessions.get(sid)
        if s is not None and "page" in s.data:
            s.data["page"].say(message)
            self.schedule(sid)

    def _refuse_upload(self, sid: str, why: str) -> None:
        """An upload refused: the notice, and the page's file input emptied (the same file may be picked again)."""
        s = self.sessions.get(sid)
        if s is not None and "page" in s.data:
            s.data["page"].say(f"upload refused: {why}", upload=None)
            self.schedule(sid)

    def seen(self, sid: str) -> None:
        self.sessions.seen(sid)

    def on_widgets(self, sid: str, changes: dict, seq=None) -> None:
        """Widget values from the page: each through its change of :mod:`explorer.app.widget_specs`."""
        s = self.sessions.get(sid)
        if s is None:
            return
        new, clamped = s.state, []
        try:
            for name, value in changes.items():
                spec = SLIDERS.get(name)
                if spec is None:
                    new = TOGGLE_CHANGES[name](new, bool(value))
                elif spec.choices is not None:
                    if value not in spec.choices:  # names only: never a path or anything else from the page
                        raise ValueError(f"unknown {name} {value!r}")
                    new = spec.change(new, value)
                else:
                    v = float(value)
                    if not np.isfinite(v):
                        raise ValueError(f"{name} must be finite")
                    lo, hi = spec.rng or new.amplitude_range  # the desktop slider's range: it stops at its ends
                    if not lo <= v <= hi:
                        clamped.append(f"{name} {v:g} is outside {lo:g}..{hi:g}: set to {min(max(v, lo), hi):g}")
                        v = min(max(v, lo), hi)
                    new = spec.change(new, v)
        except (ValueError, TypeError, KeyError) as exc:
            self._refuse(sid, _one_line(exc))
            return
        self._changed(sid, new, seq)
        if clamped:
            s.data["page"].say("; ".join(clamped))

    def on_key(self, sid: str, keysym) -> None:
        """A key of :data:`explorer.app.keymap.KEYMAP` (``r``: back to the start)."""
        s = self.sessions.get(sid)
        if s is None or not isinstance(keysym, str):
            return
        if keysym in WINDOW_KEYS and WINDOW_KEYS[keysym][2] == "reset":
            self._changed(sid, self.sessions.start)
            return
        if keysym in WINDOW_KEYS and WINDOW_KEYS[keysym][2] == "save":
            self._save(sid)
            return
        try:
            new = apply_key(s.state, keysym)
        except ValueError as exc:
            self._refuse(sid, _one_line(exc))
            return
        if new is not None:
            self._changed(sid, new)

    def on_pick_image(self, sid: str, fx, fy) -> None:
        s = self.sessions.get(sid)
        if s is None:
            return
        uv = s.data["page"].view.probe_at_pixel(fx, fy)
        if uv is not None:
            self._changed(sid, s.state.replace(probe=uv))
        else:
            self.seen(sid)

    def on_pick_3d(self, sid: str, event) -> None:
        s = self.sessions.get(sid)
        if s is None:
            return
        picks = event if isinstance(event, list) else [event]
        for pick in picks:
            ray = pick.get("ray") if isinstance(pick, dict) else None
            if not isinstance(ray, (list, tuple)) or len(ray) != 2:
                continue
            near, far = finite_triple(ray[0]), finite_triple(ray[1])
            uv = s.data["page"].view.probe_on_ray(near, far) if near and far else None
            if uv is not None:
                self._changed(sid, s.state.replace(probe=uv))
                return
        self.seen(sid)

    def on_light_drag(self, sid: str, fx, fy, moving=False) -> None:
        """The lamp's grip dragged to the 3D view's point (fx, fy): the light shines from there, as the
        window's light handle dragged (:meth:`explorer.web.view.PageView.light_towards`)."""
        s = self.sessions.get(sid)
        if s is None:
            return
        try:
            new = s.data["page"].view.light_towards(s.state, fx, fy)
        except ValueError as exc:
            self._refuse(sid, _one_line(exc))
            return
        if new is None:
            self._refuse(sid, "light refused: the point must be two finite numbers")
        else:
            self._changed(sid, new)

    def _save(self, sid: str) -> None:
        """``s``: the page's CPU image as a PNG download, named as the window names its screenshots."""
        from ..app.view2d import frame_picture
        from .view import encode_jpeg

        s = self.sessions.get(sid)
        view = s.data["page"].view if s is not None else None
        if view is None or view.frame is None:
            return
        n = s.data["saved"] = s.data.get("saved", 0) + 1
        name = f"bump-explorer-{n:03d}.png"
        page = s.data["page"]
        page.push({"download": {"name": name, "url": encode_jpeg(frame_picture(view.frame, s.state.error_map), "PNG")}},
                  None, s.state, notice=f"saved {name} (the browser's downloads)")
        self.seen(sid)

    def on_camera(self, sid: str, camera, moving: bool = False, seq=None) -> None:
        """The page's 3D camera becomes the scene's look-at: the CPU image follows, during a drag
        (``moving``, a few times a second) and at its end.

        While ``moving`` the page's VTK view keeps its camera (see
        :meth:`explorer.web.view.PageView.update`); the drag's end puts it there. An orthographic
        view (the ``top`` preset) stays orthographic, with the height of the vtk.js camera's
        parallel scale (the page's view is the picture: no stretch). ``seq`` (an int) comes back as
        the ``frame_seq`` of the picture that shows this camera, as a widget's ``event_seq`` does.
        """
        s = self.sessions.get(sid)
        if s is None or not isinstance(camera, dict):
            return
        seq = int(seq) if isinstance(seq, (int, float)) and np.isfinite(seq) else None
        was_moving = s.data.get("camera_moving", False)
        s.data["camera_moving"] = bool(moving)
        look_at = camera_look_at(camera)
        if look_at is None:
            self._refuse(sid, "camera refused: its position, focal point and up must be 3 finite numbers each")
            return
        eye, target, up = look_at
        scale = camera.get("parallelScale")  # an orthographic view keeps its projection, zoomed as vtk.js zoomed it
        height = 2.0 * float(scale) if isinstance(scale, (int, float)) and np.isfinite(scale) and scale > 0 else None
        now = scene_camera(s.state.scene)
        if s.state.scene.look_at is not None and np.allclose(np.array(s.state.scene.look_at), [eye, target, up]) \
                and (not now.orthographic or height is None or np.isclose(height, now.ortho_height)):
            if (was_moving and not moving) or seq is not None:
                self.schedule(sid, seq)  # the drag's end puts its camera on the VTK view; a numbered event is answered
            return
        try:
            new = s.state.with_camera(eye, target, up, height)
            scene_camera(new.scene)  # the camera's own checks (eye = target, a zero or parallel up) before it is kept
        except ValueError as exc:
            self._refuse(sid, f"camera refused: {_one_line(exc)}")
            return
        self._changed(sid, new, seq)

    def on_follow(self, sid: str, on: bool) -> None:
        s = self.sessions.get(sid)
        if s is None:
            return
        moved = self.sessions.follow(sid, on)
        self.schedule(sid)
        for m in moved:
            self.schedule(m.id)

    def on_upload(self, sid: str, upload) -> None:
        """A PNG from the page as the height map (checked, then decoded by the command line's own checks)."""
        s = self.sessions.get(sid)
        if s is None:
            return
        try:
            path = self._store_upload(sid, upload)
        except ValueError as exc:
            self._refuse_upload(sid, _one_line(exc))
            return
        old = s.data.get("upload")
        s.data["upload"] = str(path)
        if old and old != str(path):
            Path(old).unlink(missing_ok=True)
        try:
            self._changed(sid, s.state.with_height(str(path)))
        except ValueError as exc:
            self._refuse_upload(sid, _one_line(exc).replace(str(path), "the PNG"))

    def _store_upload(self, sid: str, upload) -> Path:
        from ..heights import load_image_height

        if isinstance(upload, list):
            upload = upload[0] if upload else None
        content = upload.get("content") if isinstance(upload, dict) else None
        if isinstance(content, list):  # large files arrive in chunks
            content = b"".join(bytes(c) for c in content)
        if not isinstance(content, (bytes, bytearray)):
            raise ValueError("no file content")
        if len(content) > MAX_UPLOAD_BYTES:
            raise ValueError(too_big(len(content)))
        if not bytes(content[:8]) == PNG_SIGNATURE:
            raise ValueError("not a PNG file")
        import io

        from PIL import Image

        try:
            with Image.open(io.BytesIO(bytes(content))) as img:
                w, h = img.size
        except Exception as exc:  # noqa: BLE001 - a corrupt header
            raise ValueError(f"cannot read the PNG: {_one_line(exc)}") from None
        if w * h > MAX_UPLOAD_PIXELS:
            raise ValueError(f"the image is {w}x{h}; at most {MAX_UPLOAD_PIXELS} pixels (2048x2048)")
        digest = hashlib.sha256(bytes(content)).hexdigest()[:16]
        path = self._upload_dir / f"{sid[:12]}-{digest}.png"  # our name, our folder: nothing of the page's
        path.write_bytes(bytes(content))
        try:
            load_image_height(path)
        except ValueError as exc:
            path.unlink(missing_ok=True)
            raise ValueError(str(exc).replace(str(path), "the PNG")) from None  # our folder is not the page's
        return path


def lan_address() -> str:
    """This machine's address on its default route (for the URL printed with ``--host 0.0.0.0``)."""
    import socket

    try:
        with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
            s.connect(("192.0.2.1", 9))  # no packet is sent: this only picks the outgoing interface
            return s.getsockname()[0]
    except OSError:
        return socket.gethostname()


def urls(classroom: Classroom) -> tuple[str, str | None]:
    """(the students' URL, the teacher's URL or None)."""
    host = classroom.host
    if host in ("0.0.0.0", "::", ""):
        host = lan_address()
    if ":" in host:
        host = f"[{host}]"
    base = f"http://{host}:{classroom.port}/"
    token = classroom.sessions.teacher_token
    return base, (f"{base}?teacher={token}" if token else None)


async def serve_forever(classroom: Classroom, out=None, stop: asyncio.Event | None = None) -> None:
    """Start ``classroom``, print its URLs, and run until ``stop`` is set (or the task is cancelled)."""
    out = out or sys.stdout
    await classroom.start()
    student, teacher = urls(classroom)
    print(f"bump-explorer serve: students open {student}  (up to {classroom.sessions.max_sessions} at once)",
          file=out, flush=True)
    if teacher:
        print(f"bump-explorer serve: teacher opens {teacher}  (the class follows this page)", file=out, flush=True)
    if classroom.host not in ("127.0.0.1", "localhost", "::1"):
        print(f"bump-explorer serve: warning: listening on {classroom.host}: anyone who can reach this machine "
              f"on port {classroom.port} can open the explorer (no password)", file=out, flush=True)
    try:
        await (stop.wait() if stop is not None else asyncio.Event().wait())
    finally:
        await classroom.stop()
        for said in (answer_summary(classroom.answer_seconds), stage_summary(classroom.spent, classroom.renders)):
            if said:
                print(f"bump-explorer serve: {said}", file=out, flush=True)


def answer_summary(seconds) -> str | None:
    """One line on the numbered events' server-side answer times (received to picture pushed), or None.

    ``seconds`` holds a figure for each picture that answered numbered events: the wait of the oldest of
    them (so a page sending many numbers counts once a picture, as every page does).
    """
    if not seconds:
        return None
    ms = np.asarray(seconds) * 1e3
    p50, p95 = np.percentile(ms, [50, 95])
    return (f"answered {len(ms)} numbered events, received to picture pushed: median {p50:.1f} ms, "
            f"p95 {p95:.1f} ms, max {ms.max():.1f} ms")

