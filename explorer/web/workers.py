"""``serve --workers N``: N classroom processes behind the one port the class opens.

One process renders for every page it holds on one worker thread, so a class larger
than one core can draw for is split over processes. The process the teacher starts
(the *front*) serves the page and its files as always and answers the page's launcher
request (``POST /paraview/``, trame's own protocol) with a session of one of N *worker*
processes, each a whole :class:`~explorer.web.server.Classroom` with ``--max-sessions``
divided among them, listening on loopback only. The session's websocket URL points back
at the front, ``/w/<worker>/ws/<id>``, which relays the page's websocket to that worker:
students still reach one port, and a reverse proxy in front of it sees one server.

A worker opens a session only for the front: its ``POST /worker/session`` asks for the
key the front gave it in its environment (:data:`KEY_VARIABLE`), so nothing else on the
machine can open sessions there without a page. The front picks the worker with the
fewest open sessions (each answer says how many it holds); a full worker sends the
front to the next. Teacher mode (``--follow``) needs one process: its lesson state lives
in one session table.
"""

from __future__ import annotations

import asyncio
import hmac
import os
import re
import secrets
import subprocess
import sys
import threading
import time

KEY_VARIABLE = "BUMP_EXPLORER_WORKER_KEY"
RELAY_MAX_MESSAGE = 16 * 1024 * 1024
"""The largest websocket message the front relays (a page's upload is the largest it sends)."""
_SID = re.compile(r"[0-9a-f]{16,64}")
CONNECT_SECONDS = 120.0
"""How long a session the front launched counts as a page of its address before its websocket connects."""


class Workers:
    """The front's view of its worker processes.

    Parameters
    ----------
    n : int
        Worker processes.
    max_sessions : int
        Students of the whole class (each worker holds its share, rounded up).
    serve_args : list of str
        Further ``serve`` arguments for every worker (surface, size, timeouts...).
    """

    def __init__(self, n: int, max_sessions: int, serve_args: list[str] = ()):
        self.n = int(n)
        self.per_worker = -(-int(max_sessions) // self.n)
        self.serve_args = list(serve_args)
        self.key = secrets.token_hex(16)
        self.procs: list[subprocess.Popen] = []
        self.ports: list[int] = []
        self.open: list[int] = []  # sessions each worker said it holds, at its last answer
        self.pages: dict[str, list] = {}  # session id -> [launched at (monotonic s), websockets relayed now]
        self._http = None

    # ------------------------------------------------------------ processes
    def start(self) -> None:
        """Start the workers and wait until each listens (each warms up its renderer first)."""
        env = dict(os.environ, **{KEY_VARIABLE: self.key})
        try:
            for _ in range(self.n):
                self.procs.append(subprocess.Popen(
                    [sys.executable, "-m", "explorer.cli", "serve", "--host", "127.0.0.1", "--port", "0",
                     "--max-sessions", str(self.per_worker), *self.serve_args],
                    stdout=subprocess.PIPE, text=True, env=env))
            for proc in self.procs:
                self.ports.append(_read_port(proc))
        except BaseException:
            self.stop()
            raise
        self.open = [0] * self.n

    def stop(self) -> None:
        """Stop every worker (SIGTERM, then SIGKILL after 20 s); each prints its own summary line."""
        for proc in self.procs:
            if proc.poll() is None:
                proc.terminate()
        for proc in self.procs:
            try:
                proc.wait(20)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()
        self.procs = []

    # ------------------------------------------------------------ the front's routes
    def alive(self, sid: str) -> bool:
        """Whether the page of session ``sid`` is open: its websocket relayed now, or launched moments ago."""
        page = self.pages.get(sid)
        if page is not None and (page[1] > 0 or time.monotonic() - page[0] < CONNECT_SECONDS):
            return True
        self.pages.pop(sid, None)
        return False

    async def launch(self, teacher_token=None):
        """(the launcher's answer, the session id or None): a session of the least busy worker with room,
        ``{sessionURL, secret}``, or 503 and why."""
        import aiohttp
        from aiohttp import web

        if self._http is None:
            self._http = aiohttp.ClientSession()
        message = "The class is full."
        for k in sorted(range(self.n), key=lambda i: self.open[i]):
            try:
                async with self._http.post(f"http://127.0.0.1:{self.ports[k]}/worker/session",
                                           json={"key": self.key, "teacher": teacher_token}) as r:
                    info = await r.json()
            except (aiohttp.ClientError, ValueError):
                continue  # a worker gone: the others may have room
            if r.status == 200:
                self.open[k] = int(info["open"])
                self.pages[info["sid"]] = [time.monotonic(), 0]
                return web.json_response({"sessionURL": f"ws://USE_HOST/w/{k}/ws/{info['sid']}",
                                          "secret": info["sid"]}), info["sid"]
            self.open[k] = self.per_worker
            message = info.get("error", message)
        return web.json_response({"error": message}, status=503), None

    async def relay(self, request):
        """``/w/<worker>/ws/<id>``: the page's websocket, relayed to the worker that holds the session."""
        import aiohttp
        from aiohttp import WSMsgType, web

        k, sid = request.match_info["k"], request.match_info["sid"]
        if not (k.isdigit() and int(k) < self.n and _SID.fullmatch(sid)):
            raise web.HTTPNotFound(text="no such session (it ended: reload the page)")
        if self._http is None:
            self._http = aiohttp.ClientSession()
        try:
            upstream = await self._http.ws_connect(f"ws://127.0.0.1:{self.ports[int(k)]}/ws/{sid}",
                                                   max_msg_size=RELAY_MAX_MESSAGE, compress=0)
        except aiohttp.ClientError:
            raise web.HTTPNotFound(text="no such session (it ended: reload the page)") from None
        page = web.WebSocketResponse(max_msg_size=RELAY_MAX_MESSAGE, compress=False)
        await page.prepare(request)
        counted = self.pages.setdefault(sid, [0.0, 0])
        counted[1] += 1

        async def pump(src, dst):
            async for msg in src:
                if msg.type == WSMsgType.BINARY:
                    await dst.send_bytes(msg.data)
                elif msg.type == WSMsgType.TEXT:
                    await dst.send_str(msg.data)
                else:
                    break

        tasks = [asyncio.create_task(pump(page, upstream)), asyncio.create_task(pump(upstream, page))]
        try:
            await asyncio.wait(tasks, return_when=asyncio.FIRST_COMPLETED)
        finally:
            for t in tasks:
                t.cancel()
            counted[1] -= 1
            counted[0] = 0.0  # closed: the address's place is free (a reload launches anew)
            await upstream.close()
            await page.close()
        return page

    async def close(self) -> None:
        if self._http is not None:
            await self._http.close()
            self._http = None


def _read_port(proc: subprocess.Popen) -> int:
    """The port a worker prints in its URL line; its later lines are passed on to this process's output."""
    for line in proc.stdout:
        m = re.search(r"students open http://127\.0\.0\.1:(\d+)/", line)
        if m:
            threading.Thread(target=_pass_on, args=(proc.stdout,), daemon=True).start()
            return int(m.group(1))
    raise RuntimeError("a worker process did not start (its error is above)")


def _pass_on(stream) -> None:
    for line in stream:
        sys.stdout.write(line)
        sys.stdout.flush()


def session_route(classroom, key: str):
    """A worker's ``POST /worker/session`` handler: a new session for the front that holds ``key``."""
    from aiohttp import web

    from .sessions import ClassFull

    async def handler(request):
        try:
            body = await request.json()
        except ValueError:
            body = None
        if not isinstance(body, dict) or not hmac.compare_digest(str(body.get("key", "")), key):
            raise web.HTTPForbidden(text="not a worker's front")
        teacher = body.get("teacher")
        try:
            s = await classroom.open_session(teacher if isinstance(teacher, str) else None)
        except ClassFull as exc:
            return web.json_response({"error": str(exc)}, status=503)
        return web.json_response({"sid": s.id, "open": len(classroom.sessions)})

    return handler
