"""Serve the explorer to a class: one page per student, in any browser (needs the ``[web]`` extra).

Students open the printed URL: each page is its own explorer (one state per student).
With ``--follow`` the server also prints a teacher URL; pages follow the teacher's
page live until a student changes something (or turns "follow the teacher" off) to
explore alone. It listens on 127.0.0.1 unless ``--host`` says otherwise.
"""

from __future__ import annotations

import argparse

from ..options import UsageError


def _number(cast, ok, what: str):
    """An argparse type: ``cast(text)`` if ``ok`` of it, else one line saying what was expected."""
    def parse(text: str):
        try:
            x = cast(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
        if not ok(x):
            raise argparse.ArgumentTypeError(f"expected {what}, got {text}")
        return x

    return parse


_port = _number(int, lambda p: 0 <= p <= 65535, "a port 0..65535")
_positive = _number(int, lambda n: n >= 1, "a whole number of at least 1")
_seconds = _number(float, lambda t: 0 < t < float("inf"), "a positive number of seconds")


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--host", default="127.0.0.1",
                   help="address to listen on (default 127.0.0.1: this machine only; 0.0.0.0 for the room's network)")
    p.add_argument("--port", type=_port, default=8080, help="port (default 8080; 0 picks a free one)")
    p.add_argument("--max-sessions", type=_positive, default=40, metavar="N",
                   help="students at once (default 40; one more is told the class is full)")
    p.add_argument("--per-client", type=_positive, default=4, metavar="N",
                   help="pages open at once from one address (default 4; behind a proxy every page shares one)")
    p.add_argument("--follow", action="store_true",
                   help="teacher mode: print a teacher URL; students follow that page live and can detach")
    p.add_argument("--idle-timeout", type=_seconds, default=900.0, metavar="S",
                   help="free a page's session after S seconds without input (default 900; followers are kept)")
    p.add_argument("--grace", type=_seconds, default=60.0, metavar="S",
                   help="keep a closed page's session S seconds for a reload (default 60)")
    p.add_argument("--workers", type=_positive, default=1, metavar="N",
                   help="processes that render (default 1; N shares the class out over N processes behind the one "
                        "port, for a class larger than one core can draw for)")
    p.add_argument("--size", type=int, default=512, metavar="N", help="CPU image size N x N (default 512)")
    p.add_argument("--surface", default="sphere", help="surface the pages start on (default sphere)")
    p.add_argument("--technique", default="blinn", help="technique the pages start with (default blinn)")


def run(args: argparse.Namespace) -> int:
    from importlib.util import find_spec

    if any(find_spec(name) is None for name in ("trame", "trame_vtk", "trame_vuetify")):
        raise UsageError("serve needs the web extra: pip install 'bump-explorer[web]'")
    from ..web.trame_glue import self_check

    wrong = self_check()  # the trame internals the server binds pages through (explorer.web.trame_glue)
    if wrong is not None:
        raise UsageError(wrong)
    if not 16 <= args.size <= 2048:
        raise ValueError(f"--size must be in 16..2048, got {args.size}")
    from ..app.window import prepare_offscreen

    prepare_offscreen()
    import asyncio
    import os
    import signal

    from ..app.state import AppState, app_scene
    from ..web.server import Classroom, serve_forever
    from ..web.workers import KEY_VARIABLE, Workers

    if args.workers > 1 and args.follow:
        raise UsageError("--follow needs one process (the class follows one lesson state): leave out --workers")
    start = AppState(scene=app_scene(surface=args.surface, technique=args.technique, size=(args.size, args.size)))
    workers = None
    if args.workers > 1:
        workers = Workers(args.workers, args.max_sessions,
                          ["--size", str(args.size), "--surface", args.surface, "--technique", args.technique,
                           "--idle-timeout", repr(args.idle_timeout), "--grace", repr(args.grace)])
        try:
            workers.start()
        except RuntimeError as exc:
            raise UsageError(str(exc)) from None
    classroom = Classroom(start, host=args.host, port=args.port, max_sessions=args.max_sessions,
                          follow=args.follow, idle_timeout=args.idle_timeout, grace=args.grace, workers=workers,
                          per_client=args.per_client,
                          worker_key=os.environ.pop(KEY_VARIABLE, None))
    if workers is None:
        classroom.warm_up()  # the workers warm up their own renderers

    async def main():
        stop = asyncio.Event()
        loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            loop.add_signal_handler(sig, stop.set)
        try:
            await serve_forever(classroom, stop=stop)
        except OSError as exc:
            raise UsageError(f"cannot listen on {args.host}:{args.port}: {exc.strerror or exc}") from None

    try:
        asyncio.run(main())
    finally:
        if workers is not None:
            workers.stop()  # already stopped unless the front could not listen
    return 0
