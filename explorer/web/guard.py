"""What the classroom server lets in: page tokens, sessions per client, websocket messages, errors out.

* :class:`PageTokens`: a session is opened only by a page that was served: the page's HTML
  carries a short-lived single-use token that its launcher POST (``POST /paraview/``) must
  hand back, so a script that never loaded the page cannot take the class's places.
* :class:`ClientLimit`: at most ``per_client`` sessions open at once from one client address.
* :class:`BoundedUnChunker`: wslink's chunks joined as their bytes arrive, not reserved at the
  size a chunk's header claims; a message over the limit is dropped (its later chunks too) and
  reported, the connection stays.
* :func:`one_line_rpc_error`: what a client is told of an event that failed (one line, no
  traceback, no path); :class:`OneLineLog`: a library's error with a traceback (a malformed
  HTTP request, a failed RPC) written as one line.
"""

from __future__ import annotations

import logging
import math
import re
import secrets
import time
from collections import OrderedDict

TOKEN_SECONDS = 120.0
"""How long a served page's token opens a session (the page posts it as it loads)."""
MAX_TOKENS = 2000
"""Tokens kept at most (the oldest unused go first: serving pages never grows the server)."""
DEFAULT_PER_CLIENT = 4
MAX_PENDING_MESSAGES = 8
"""Messages of one websocket whose chunks are still arriving."""
LAUNCH_BODY_BYTES = 4096
"""The largest launcher POST body read (a page sends a few dozen bytes)."""


def finite_triple(x) -> tuple[float, float, float] | None:
    """``x`` as three finite floats (a point or a vector a page sent), or None."""
    try:
        t = tuple(float(v) for v in x)
    except (TypeError, ValueError):
        return None
    return t if len(t) == 3 and all(math.isfinite(v) for v in t) else None


def camera_look_at(camera) -> tuple | None:
    """(eye, target, up) of a vtk.js camera's properties, or None if they are not three finite points."""
    if not isinstance(camera, dict):
        return None
    t = tuple(finite_triple(camera.get(k)) for k in ("position", "focalPoint", "viewUp"))
    return t if all(t) else None


class PageTokens:
    """Single-use tokens for served pages.

    Parameters
    ----------
    seconds : float
        A token's life.
    clock : callable
    """

    def __init__(self, seconds: float = TOKEN_SECONDS, clock=time.monotonic, limit: int = MAX_TOKENS):
        self.seconds = float(seconds)
        self.clock = clock
        self.limit = int(limit)
        self._issued: OrderedDict[str, float] = OrderedDict()

    def issue(self) -> str:
        self._expire()
        token = secrets.token_hex(16)
        self._issued[token] = self.clock() + self.seconds
        while len(self._issued) > self.limit:
            self._issued.popitem(last=False)
        return token

    def take(self, token) -> bool:
        """Whether ``token`` was issued and is still good; it is used up either way."""
        self._expire()
        if not isinstance(token, str):
            return False
        end = self._issued.pop(token, None)
        return end is not None and end >= self.clock()

    def _expire(self) -> None:
        now = self.clock()
        while self._issued and next(iter(self._issued.values())) < now:
            self._issued.popitem(last=False)


class ClientLimit:
    """Sessions per client address, at most ``per_client`` open at once.

    ``alive(sid)`` says whether a session counted is still open (the session table's lookup).
    """

    def __init__(self, per_client: int, alive):
        if int(per_client) < 1:
            raise ValueError(f"--per-client must be at least 1, got {per_client}")
        self.per_client = int(per_client)
        self.alive = alive
        self._by_client: dict[str, set[str]] = {}

    def open_here(self, client: str) -> set[str]:
        """The sessions of ``client`` still open."""
        sids = {sid for sid in self._by_client.get(client, set()) if self.alive(sid)}
        if sids:
            self._by_client[client] = sids
        else:
            self._by_client.pop(client, None)
        return sids

    def has_room(self, client: str) -> bool:
        return len(self.open_here(client)) < self.per_client

    def add(self, client: str, sid: str) -> None:
        self._by_client.setdefault(client, set()).add(sid)

    def message(self) -> str:
        return (f"This computer already has {self.per_client} explorer pages open: close one "
                "(or ask the teacher to start the server with a larger --per-client).")


class BoundedUnChunker:
    """wslink's :class:`~wslink.chunking.UnChunker` that stores only the bytes that arrived.

    A chunk is ``id (4 bytes), offset (4), total size (4)`` and the content (see
    :mod:`wslink.chunking`). A message whose declared size exceeds ``max_message_size``
    is never stored: ``too_big(size, rpc_id)`` is called once (``rpc_id`` read from the
    message's start, or None), its chunks are dropped, and the websocket goes on. At most
    :data:`MAX_PENDING_MESSAGES` messages are assembled at once (a further one drops the oldest).
    """

    def __init__(self, max_message_size: int, too_big=None):
        self.max_message_size = int(max_message_size)
        self.too_big = too_big
        self.pending: OrderedDict[int, list] = OrderedDict()  # id -> [total, received, [(offset, bytes)]]
        self.dropped: OrderedDict[int, list] = OrderedDict()  # id -> [total, received]

    def set_max_message_size(self, size) -> None:  # what wslink calls after the hello: our limit stays
        pass

    def release_pending_messages(self) -> None:
        self.pending.clear()
        self.dropped.clear()

    def process_chunk(self, chunk: bytes):
        import msgpack

        from .trame_glue import chunk_header

        parts = chunk_header(chunk)
        if parts is None:
            raise ValueError("a websocket chunk shorter than its header")
        mid, offset, total, content = parts
        if mid in self.dropped:
            gone = self.dropped[mid]
            gone[1] += len(content)
            if gone[1] >= gone[0]:
                del self.dropped[mid]
            return None
        held = self.pending.get(mid)
        if held is None:
            if total > self.max_message_size:
                self.dropped[mid] = [total, len(content)]
                while len(self.dropped) > MAX_PENDING_MESSAGES:
                    self.dropped.popitem(last=False)
                if self.too_big is not None:
                    self.too_big(total, rpc_id(content) if offset == 0 else None)
                return None
            held = self.pending[mid] = [total, 0, []]
            while len(self.pending) > MAX_PENDING_MESSAGES:
                self.pending.popitem(last=False)
        if total != held[0] or offset < 0 or offset + len(content) > total:
            del self.pending[mid]
            raise ValueError("a websocket chunk that does not fit its message")
        held[1] += len(content)
        held[2].append((offset, content))
        if held[1] < total:
            return None
        del self.pending[mid]
        full = bytearray(total)
        for at, part in held[2]:
            full[at:at + len(part)] = part
        return msgpack.unpackb(bytes(full))


def rpc_id(head: bytes) -> str | None:
    """The ``id`` of the wslink message whose first bytes are ``head`` (it comes before the arguments), or None."""
    import msgpack

    try:
        unpacker = msgpack.Unpacker(raw=False)
        unpacker.feed(head[:4096])
        for _ in range(min(unpacker.read_map_header(), 4)):
            key, value = unpacker.unpack(), unpacker.unpack()
            if key == "id":
                return value if isinstance(value, str) else None
    except Exception:  # noqa: BLE001 - not a message's start
        return None
    return None


_PATH = re.compile(r"(?:[A-Za-z]:)?(?:[\\/][\w.\-+~]+){2,}[\\/]?")


def scrub(text, limit: int = 200) -> str:
    """``text`` as one line (its lines joined, at most ``limit`` characters) with file paths replaced by ``<path>``."""
    line = " ".join(str(text).split())
    line = _PATH.sub("<path>", line)
    return line if len(line) <= limit else line[:limit - 3] + "..."


def one_line_rpc_error(data):
    """wslink's error data for a failed RPC (``method``, ``exception``, ``trace``) without the trace or paths."""
    if not isinstance(data, dict):
        return None if data is None else scrub(data)
    out = {k: v for k, v in data.items() if k not in ("trace", "exception")}
    if "exception" in data:
        out["exception"] = scrub(data["exception"])
    return out


class OneLineLog(logging.Handler):
    """A library logger's errors as one line each on ``out`` (``prefix`` first), traceback left out."""

    def __init__(self, out, prefix: str):
        super().__init__(logging.ERROR)
        self.out = out
        self.prefix = prefix

    def emit(self, record: logging.LogRecord) -> None:
        try:
            message = str(record.getMessage())
            if message == "Exception raised" or message.startswith("Traceback"):
                return  # wslink's RPC failure comes in three records: the exception's repr is the one line
            exc = record.exc_info[1] if record.exc_info else None
            what = scrub(record.getMessage())
            if exc is not None:
                what = f"{what}: {type(exc).__name__}: {scrub(exc) or '-'}"
            print(f"{self.prefix}{what}", file=self.out, flush=True)
        except Exception:  # noqa: BLE001 - logging never raises
            pass


def quiet_library_logs(out, prefix: str) -> None:
    """aiohttp's and wslink's error logs (a malformed request, a failed RPC) as one line each on ``out``."""
    for name in ("aiohttp.server", "aiohttp.web", "wslink.protocol", "wslink.backends.aiohttp"):
        log = logging.getLogger(name)
        for h in [h for h in log.handlers if isinstance(h, OneLineLog)]:
            log.removeHandler(h)
        log.addHandler(OneLineLog(out, prefix))
        log.propagate = False


def page_socket(protocol, web_app, max_message: int, too_big):
    """wslink's aiohttp websocket handler for one page, with a :class:`BoundedUnChunker` per connection
    (``too_big(size)`` told of a message over ``max_message`` bytes, whose call is answered as done:
    trame's client keeps the values of a call that failed and sends them again with every later change)
    and one-line RPC errors."""
    import asyncio

    from .trame_glue import set_unchunker, socket_class

    class PageSocket(socket_class()):
        async def onConnect(self, request, client_id):
            await super().onConnect(request, client_id)

            def refused(size, rid):
                too_big(size)
                if rid is not None:  # answered, as a refused change is: the page's client would resend it
                    asyncio.ensure_future(self.sendWrappedMessage(rid, None, client_id=client_id))

            set_unchunker(self, client_id, BoundedUnChunker(max_message, refused))

        async def sendWrappedError(self, rpcid, code, message, data=None, client_id=None):
            await super().sendWrappedError(rpcid, code, scrub(message), one_line_rpc_error(data), client_id)

    return PageSocket(protocol, web_app)
