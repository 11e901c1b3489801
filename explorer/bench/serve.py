"""``bump-explorer bench serve``: N simulated students on one classroom server, over loopback.

Starts ``bump-explorer serve`` as its own process (so that its CPU time and memory are
its own), opens N pages through the page's own protocol (:class:`explorer.web.client.PageClient`:
the launcher POST, the websocket, ``trame.state.update``), and has every student move the
amplitude slider twice a second (``--rate``) for ``--seconds``, each at a random phase;
``--drag K`` of them drag the 3D view instead, sending the camera as often as the page does
during a drag (:data:`explorer.web.page.CAMERA_RATE` times a second), along an orbit, in
drags of :data:`DRAG_HOLD` seconds each ended by a release. For them it prints how far the
CPU image (the drag's preview) trails the 3D view: from a camera sent to the picture at that
camera, plus the page's interval between cameras (the 3D view turns on meanwhile), and the time
from a release to the full picture.
Every move carries an ``event_seq`` (a camera its ``seq``); the latency of a move is the time
from sending it to receiving the pushed image whose ``frame_seq`` reaches it (a move the
server skipped, because a newer one of the same student came first, is answered by that
newer image). The server's own share, from receiving an event to pushing its picture, is
what it prints when it stops (:func:`explorer.web.server.answer_summary`); the rest is
loopback and this client process, which decodes every page's pushes on the same cores.

State sharing is checked on every push: each student's two amplitudes are its own
(no other student sends them), and the readout ("a = ...") pushed with each image must
show one of the values this student sent. It prints the median and p95 latency, the
server's CPU (cores busy, from /proc) and peak memory (VmHWM), errors (pushed error
notices, moves never answered) and the state-sharing verdict. It asserts nothing.
"""

from __future__ import annotations

import argparse
import asyncio
import os
import random
import re
import time

import numpy as np

from .serve_common import orbit_camera, print_tail

GOAL_P95_MS = 150.0
GOAL_DRAG_TRAIL_MS = 100.0
"""During a drag the CPU image (a preview) trails the 3D view by at most this, at p95."""
GOAL_RELEASE_MS = 150.0
"""The full picture arrives within this of the drag's release, at p95."""
DRAG_HOLD, DRAG_PAUSE = 1.1, 0.4
"""A dragging student holds the button this long (s), lets go, and drags again after the pause."""


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--students", type=int, default=30, metavar="N", help="simulated students (default 30)")
    p.add_argument("--seconds", type=float, default=30.0, metavar="S", help="how long they move (default 30)")
    p.add_argument("--size", type=int, default=512, metavar="N", help="CPU image size N x N (default 512)")
    p.add_argument("--rate", type=float, default=2.0, metavar="HZ", help="slider moves per student per second (default 2)")
    p.add_argument("--surface", default="sphere", help="surface (default sphere)")
    p.add_argument("--technique", default="blinn", help="technique (default blinn)")
    p.add_argument("--drag", type=int, default=0, metavar="K",
                   help="of the students, K drag the 3D view (as the page sends cameras) instead of the slider "
                        "(default 0)")
    p.add_argument("--workers", type=int, default=1, metavar="N",
                   help="the server's render processes (serve --workers, default 1)")
    p.add_argument("--churn", type=int, nargs="?", const=200, default=None, metavar="N",
                   help="instead: N pages (default 200) opened, used and closed a few at a time; the server's "
                        "memory and threads before and after (explorer.bench.churn)")


def _tree(pid: int) -> list[int]:
    """``pid`` and its child processes (a front's workers), from /proc."""
    out = [pid]
    try:
        for task in os.listdir(f"/proc/{pid}/task"):
            with open(f"/proc/{pid}/task/{task}/children") as f:
                out += [int(c) for c in f.read().split()]
    except OSError:
        pass
    return out


def _proc_cpu_seconds(pid: int) -> float | None:
    """CPU seconds of ``pid`` and its children."""
    try:
        total = 0.0
        for p in _tree(pid):
            fields = open(f"/proc/{p}/stat").read().rsplit(")", 1)[1].split()
            total += (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")
        return total
    except (OSError, IndexError, ValueError):
        return None


def _proc_peak_mb(pid: int) -> float | None:
    """Peak resident memory (VmHWM) of ``pid`` and its children, added."""
    try:
        total = 0.0
        for p in _tree(pid):
            for line in open(f"/proc/{p}/status"):
                if line.startswith("VmHWM:"):
                    total += int(line.split()[1]) / 1024
        return total
    except (OSError, ValueError):
        return None


def _amplitudes(k: int, hi: float) -> tuple[float, float]:
    """Two amplitudes only student k sends, distinct at the readout's 4 decimals."""
    step = hi / 400
    return round((40 + 2 * k) * step, 4), round((200 + 2 * k) * step, 4)


_A = re.compile(r"^a = ([0-9.e+-]+)")


def _readout_amplitude(readout) -> float | None:
    for line in readout or ():
        m = _A.match(line)
        if m:
            return float(m.group(1))
    return None


async def _student(k: int, base: str, seconds: float, rate: float, http, out: dict, start_at: float,
                   drag: bool = False) -> None:
    from ..web.client import PageClient
    from ..web.page import CAMERA_RATE

    page = await PageClient(base).open(http)
    try:
        await page.until(lambda st: bool(st.get("image")), 60)
        hi = float(page.state["amplitude_max"])
        mine = _amplitudes(k, hi)
        initial = _readout_amplitude(page.state.get("readout"))
        allowed = {round(v, 4) for v in mine} | ({round(initial, 4)} if initial is not None else set())
        sent: dict[int, float] = {}
        released: dict[int, float] = {}  # a drag's end: its number, when the button was let go
        loop = asyncio.get_running_loop()

        async def reader():
            while True:
                t, push = await page.pushes.get()
                if "image" in push and "frame_seq" in push:
                    seq = int(push["frame_seq"])
                    for n in [n for n in sent if n <= seq]:
                        out["drag_latency" if drag else "latency"].append(t - sent.pop(n))
                    for n in [n for n in released if n <= seq]:
                        out["release_latency"].append(t - released.pop(n))
                    a = _readout_amplitude(push.get("readout", page.state.get("readout")))
                    if a is not None and round(a, 4) not in allowed:
                        out["shared"].append((k, a))
                notice = push.get("notice")
                if notice:
                    out["errors"].append(f"student {k}: {notice}")

        task = asyncio.create_task(reader())
        await asyncio.sleep(max(0.0, start_at - loop.time()) + random.random() / rate)
        end = start_at + seconds
        n = 0
        held = loop.time()  # a drag student's button went down then
        while loop.time() < end:
            n += 1
            sent[n] = loop.time()
            if drag:
                await page.trigger("camera", orbit_camera(k, n), True, n)
            else:
                await page.update(amplitude=mine[n % 2], event_seq=n)
            out["drags" if drag else "events"] += 1
            await asyncio.sleep(1.0 / (CAMERA_RATE if drag else rate))
            if drag and (loop.time() - held >= DRAG_HOLD or loop.time() >= end):
                n += 1
                released[n] = loop.time()
                await page.trigger("camera", orbit_camera(k, n - 1), False, n)  # let go: the full picture
                await asyncio.sleep(DRAG_PAUSE)
                held = loop.time()
        grace = loop.time() + 10.0
        while (sent or released) and loop.time() < grace:
            await asyncio.sleep(0.05)
        out["unanswered"] += len(sent) + len(released)
        task.cancel()
        last, expected = _readout_amplitude(page.state.get("readout")), initial if drag else mine[n % 2]
        if last is None or expected is None or round(last, 4) != round(expected, 4):
            out["shared"].append((k, last))
    finally:
        await page.close()


async def _run_students(base: str, args, out: dict) -> float:
    import aiohttp

    async with aiohttp.ClientSession(connector=aiohttp.TCPConnector(limit=0)) as http:
        loop = asyncio.get_running_loop()
        start_at = loop.time() + 3.0 + 0.05 * args.students  # every page open before anyone moves
        t0 = time.perf_counter()
        results = await asyncio.gather(*(_student(k, base, args.seconds, args.rate, http, out, start_at, k < args.drag)
                                         for k in range(args.students)), return_exceptions=True)
        for r in results:
            if isinstance(r, BaseException):
                out["errors"].append(f"{type(r).__name__}: {str(r).splitlines()[0] if str(r) else ''}")
        return time.perf_counter() - t0


def run(args: argparse.Namespace) -> int:
    if args.churn is not None:
        if args.churn < 1:
            raise ValueError(f"--churn must be at least 1, got {args.churn}")
        if not 16 <= args.size <= 2048:
            raise ValueError(f"--size must be in 16..2048, got {args.size}")
        from .churn import run_churn

        return run_churn(args.churn, args.size, args.surface, args.technique)
    if args.students < 1 or args.seconds <= 0 or args.rate <= 0:
        raise ValueError("--students, --seconds and --rate must be positive")
    if not 0 <= args.drag <= args.students:
        raise ValueError(f"--drag must be in 0..{args.students} (the students), got {args.drag}")
    if not 16 <= args.size <= 2048:
        raise ValueError(f"--size must be in 16..2048, got {args.size}")
    if args.workers < 1:
        raise ValueError(f"--workers must be at least 1, got {args.workers}")
    from importlib.util import find_spec

    if find_spec("trame") is None:
        raise ValueError("bench serve needs the web extra: pip install 'bump-explorer[web]'")
    from ..web.client import spawn_server, stop_server
    from ..web.page import CAMERA_RATE

    env = dict(os.environ)
    env.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    out = {"latency": [], "drag_latency": [], "release_latency": [], "errors": [], "shared": [], "events": 0,
           "drags": 0, "unanswered": 0}
    try:
        server, base = spawn_server("--max-sessions", str(args.students + 2), "--per-client", str(args.students + 2),
                                    "--workers", str(args.workers),
                                    "--size", str(args.size),
                                    "--surface", args.surface, "--technique", args.technique, env=env)
    except RuntimeError as exc:
        raise ValueError(str(exc)) from None
    try:
        cpu0, mine0 = _proc_cpu_seconds(server.pid), time.process_time()
        t0 = time.perf_counter()
        asyncio.run(_run_students(base, args, out))
        wall = time.perf_counter() - t0
        mine = time.process_time() - mine0
        cpu = _proc_cpu_seconds(server.pid)
        peak = _proc_peak_mb(server.pid)
    finally:
        stop_server(server)
    printed = server.stdout.read() if server.stdout else ""
    said = re.findall(r"answered \d+ numbered events, (.*)", printed)
    stages = re.findall(r"per picture on the server, over (\d+): (.*)", printed)
    errors = len(out["errors"]) + out["unanswered"]
    sliding = args.students - args.drag
    print(f"bench serve: {args.students} students x {args.seconds:g} s, {sliding} moving the amplitude slider "
          f"{args.rate:g} times a second, {args.drag} dragging the 3D view ({CAMERA_RATE} cameras a second); "
          f"{args.size}x{args.size} {args.technique} on the {args.surface}, loopback, "
          f"{args.workers} server process{'es' if args.workers > 1 else ''}")
    for what, key, n, goal in (("slider move -> updated image", "latency", sliding, GOAL_P95_MS),
                               ("CPU image behind the 3D view in a drag: camera sent -> its picture", "drag_latency",
                                args.drag,
                                GOAL_DRAG_TRAIL_MS),
                               ("drag released -> full picture", "release_latency", args.drag, GOAL_RELEASE_MS)):
        lat = np.asarray(out[key]) * 1e3
        if lat.size and key == "drag_latency":  # the 3D view runs ahead of the last camera sent by up to this
            lat = lat + 1e3 / CAMERA_RATE
            what += f" + the page's {1e3 / CAMERA_RATE:.0f} ms between cameras"
        if lat.size:
            p50, p95 = np.percentile(lat, [50, 95])
            verdict = "met" if p95 <= goal else f"missed by {p95 - goal:.0f} ms"
            print(f"  {what}: median {p50:.1f} ms, p95 {p95:.1f} ms, max {lat.max():.1f} ms "
                  f"over {lat.size} answered (goal p95 <= {goal:.0f} ms: {verdict})")
        elif n:
            print(f"  {what}: no image arrived")
    for k, line in enumerate(said):  # what the client's figures include besides the server: loopback, decoding
        print(f"  server side, all events{f' (process {k + 1})' if len(said) > 1 else ''}: {line}")
    for k, (n, line) in enumerate(stages):
        print(f"  where a picture's server time goes{f' (process {k + 1})' if len(stages) > 1 else ''}: {line}")
    pictures = sum(int(n) for n, _ in stages)
    if cpu is not None and cpu0 is not None:
        cores = (cpu - cpu0) / wall
        print(f"  server CPU: {cpu - cpu0:.1f} s in {wall:.1f} s of wall time = {cores:.2f} cores "
              f"of {os.cpu_count()}; peak memory {peak:.0f} MB (VmHWM); the simulated students' own process: "
              f"{mine / wall:.2f} cores (on the same machine)")
        if pictures:
            print(f"  server CPU per picture, all of it (the stages above and the event loop: websockets, events): "
                  f"{1e3 * (cpu - cpu0) / pictures:.1f} ms over {pictures} pictures")
        lat = np.asarray(out["latency"] or out["drag_latency"]) * 1e3
        if lat.size and cores > 0:
            met = np.percentile(lat, 95) <= GOAL_P95_MS
            print(f"  students per busy server core: {args.students / cores:.1f} "
                  f"({args.students} students on {cores:.2f} cores, p95 {'within' if met else 'over'} "
                  f"{GOAL_P95_MS:.0f} ms)")
    print(f"  errors: {errors} ({len(out['errors'])} reported, {out['unanswered']} never answered) of "
          f"{out['events']} slider moves and {out['drags']} drag steps")
    print("  state shared between students: " + ("none (every readout showed the student's own amplitude)"
                                                 if not out["shared"] else f"{len(out['shared'])} readouts showed "
                                                 f"another amplitude, e.g. {out['shared'][:3]}"))
    print_tail(out["errors"])
    return 0
