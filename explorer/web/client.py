"""A page without a browser: the websocket protocol the explorer's page speaks, for the bench and tests.

It does what a browser and trame's client do on load: GET the page, POST to the launcher
URL the page names (``./paraview/`` with the page's single-use token) for a session
(``sessionURL``, ``secret``), open that websocket, say ``wslink.hello`` with the secret,
fetch the state (``trame.state.get``), then send ``trame.state.update`` (widget values)
and ``trame.trigger`` (keys, clicks) and receive ``trame.state.topic`` pushes. Messages
are msgpack, in wslink's chunks (:mod:`wslink.chunking`).
"""

from __future__ import annotations

import asyncio
import itertools
import re
import subprocess
import sys
import threading
from collections import deque

import msgpack
from wslink.chunking import UnChunker, generate_chunks


class PageClient:
    """One simulated page.

    Parameters
    ----------
    base : str
        The server's URL, ``http://host:port/``.
    teacher : str, optional
        The teacher token (a teacher page).

    Attributes
    ----------
    state : dict
        The page's copy of its state (initial state, then every push applied).
    pushes : asyncio.Queue
        Every ``trame.state.topic`` push, as (arrival time, dict).
    """

    def __init__(self, base: str, teacher: str | None = None):
        self.base = base.rstrip("/") + "/"
        self.teacher = teacher
        self.state: dict = {}
        self.pushes: asyncio.Queue = asyncio.Queue()
        self._ids = itertools.count(1)
        self._pending: dict[str, asyncio.Future] = {}
        self._unchunker = UnChunker()
        self._unchunker.set_max_message_size(1 << 30)
        self.session = None
        self.ws = None
        self.sid = None

    async def open(self, http=None) -> "PageClient":
        """Ask for a session and connect to it (raises RuntimeError with the server's message if refused)."""
        import aiohttp

        self._own_http = http is None
        self.session = http or aiohttp.ClientSession()
        body = {"application": "trame"}
        if self.teacher:
            body["teacher"] = self.teacher
        async with self.session.get(self.base + (f"?teacher={self.teacher}" if self.teacher else "")) as r:
            page = await r.text()
            if r.status != 200:
                raise RuntimeError(re.sub(r"<[^>]+>", " ", page).split("bump-explorer", 2)[-1].strip()
                                   or f"HTTP {r.status}")
        launcher = re.search(r'data-session-manager-url="([^"]+)"', page)
        async with self.session.post(self.base + (launcher.group(1) if launcher else "paraview/"), json=body) as r:
            info = await r.json()
            if r.status != 200:
                raise RuntimeError(info.get("error", f"HTTP {r.status}"))
        url = info["sessionURL"].replace("USE_HOST", self.base.split("//", 1)[1].rstrip("/"))
        self.sid = info["secret"]
        self.ws = await self.session.ws_connect(url, max_msg_size=0, compress=0)
        self._reader = asyncio.create_task(self._read())
        await self._call("wslink.hello", [{"secret": info["secret"]}], rpc_id="system:c0:0")
        self.state = dict((await self.call("trame.state.get"))["state"])
        return self

    async def close(self) -> None:
        if self.ws is not None:
            await self.ws.close()
        if getattr(self, "_reader", None) is not None:
            self._reader.cancel()
        if self.session is not None and self._own_http:
            await self.session.close()

    async def __aenter__(self):
        return await self.open()

    async def __aexit__(self, *exc):
        await self.close()

    async def _read(self) -> None:
        loop = asyncio.get_running_loop()
        async for msg in self.ws:
            if msg.type.name != "BINARY":
                continue
            full = self._unchunker.process_chunk(msg.data)
            if full is None:
                continue
            rid = str(full.get("id", ""))
            if rid.startswith("publish:trame.state.topic"):
                self.state.update(full["result"])
                self.pushes.put_nowait((loop.time(), full["result"]))
            elif rid in self._pending:
                fut = self._pending.pop(rid)
                if "error" in full:
                    fut.set_exception(RuntimeError(str(full["error"])))
                else:
                    fut.set_result(full.get("result"))

    async def _call(self, method, args=(), kwargs=None, rpc_id=None, wait=True):
        rid = rpc_id or f"rpc:c0:{next(self._ids)}"
        fut = asyncio.get_running_loop().create_future()
        if wait:
            self._pending[rid] = fut
        packed = msgpack.packb({"wslink": "1.0", "id": rid, "method": method, "args": list(args),
                                "kwargs": kwargs or {}})
        for chunk in generate_chunks(packed, 4 * 1024 * 1024):
            await self.ws.send_bytes(chunk)
        return await asyncio.wait_for(fut, 60) if wait else None

    async def call(self, method, *args):
        """An RPC and its result."""
        return await self._call(method, args)

    async def update(self, **values) -> None:
        """Set state keys as the page's widgets do (``trame.state.update``)."""
        self.state.update(values)
        await self._call("trame.state.update", [[{"key": k, "value": v} for k, v in values.items()]])

    async def trigger(self, name: str, *args) -> None:
        """A page event (``trame.trigger``): ``key``, ``pick_image``..."""
        await self._call("trame.trigger", [name, list(args), {}])

    async def until(self, predicate, timeout: float = 30.0) -> dict:
        """Wait for a push after which ``predicate(state)`` holds; returns the state."""
        loop = asyncio.get_running_loop()
        end = loop.time() + timeout
        while not predicate(self.state):
            left = end - loop.time()
            if left <= 0:
                raise TimeoutError("the page's state never became what was expected")
            await asyncio.wait_for(self.pushes.get(), left)
        return self.state


def spawn_server(*args: str, env=None) -> tuple[subprocess.Popen, str]:
    """Start ``bump-explorer serve --port 0 ARGS...`` as its own process; returns it and the students' URL.

    Raises
    ------
    RuntimeError
        The server exited before printing its URL (with its last line of stderr).
    """
    proc = subprocess.Popen([sys.executable, "-m", "explorer.cli", "serve", "--port", "0", *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    for line in proc.stdout:
        m = re.search(r"students open (http://\S+)", line)
        if m:
            # its error lines are read as they come (a full pipe would stop the server), the last ones kept
            proc.stderr_tail = deque(maxlen=50)
            threading.Thread(target=proc.stderr_tail.extend, args=(proc.stderr,), daemon=True).start()
            return proc, m.group(1)
    proc.wait()
    last = (proc.stderr.read().strip().splitlines() or ["no output"])[-1]
    raise RuntimeError(f"the server did not start: {last}")


def stop_server(proc: subprocess.Popen) -> None:
    """Stop a server from :func:`spawn_server` (SIGTERM, then SIGKILL after 20 s)."""
    proc.terminate()
    try:
        proc.wait(20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.wait()
