"""``bump-explorer bench serve --churn N``: a day of pages in a few minutes, and what the server keeps of them.

Starts ``bump-explorer serve`` as its own process with a short ``--grace`` (so a closed
page's session is freed seconds after, not a minute), reads its resident memory and native
threads (``VmRSS`` and ``Threads`` of ``/proc/PID/status``), then opens N pages a few at a
time through the page's own protocol (:class:`explorer.web.client.PageClient`). Each page
waits for its first picture, moves the amplitude slider, drags the 3D view a few steps
and lets go, as a student's first minute does, and closes. Once every session has been
freed it reads the two figures again. A freed session that kept its VTK scene, its
trame-vtk helper or its encoder threads shows here as memory and threads per page.
"""

from __future__ import annotations

import asyncio
import os
import time

CHURN_GRACE = 1.0
"""Seconds the churned server keeps a closed page's session (``serve --grace``)."""
AT_ONCE = 4
"""Pages open at the same time during a churn."""
HOLD = 2.0
"""Seconds a page stays open after its moves (200 pages take a few minutes)."""
MAX_SESSIONS = 40
"""The server's ``--max-sessions`` (its default: the renderer's cache is sized from it)."""
GOAL_MB, GOAL_THREADS = 50.0, 4


def proc_status(pid: int) -> tuple[float, int]:
    """(resident memory in MB, native threads) of process ``pid``, from ``/proc/PID/status``."""
    rss = threads = None
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith("VmRSS:"):
                rss = int(line.split()[1]) / 1024
            elif line.startswith("Threads:"):
                threads = int(line.split()[1])
    if rss is None or threads is None:
        raise OSError(f"no VmRSS or Threads in /proc/{pid}/status")
    return rss, threads


async def use_page(base: str, http, hold: float = HOLD) -> None:
    """Open a page, wait for its picture, move the slider twice, drag the 3D view and let go, wait ``hold`` s, close.

    Every page makes the same moves, as a class following one lesson does: the renderer's cache
    (bounded, shared by the pages) then holds the same scenes before and after, and what the
    server keeps beyond them is what the pages left behind.
    """
    from ..web.client import PageClient
    from .serve_common import orbit_camera

    page = await PageClient(base).open(http)
    try:
        await page.until(lambda st: bool(st.get("image")), 60)
        hi = float(page.state["amplitude_max"])
        for n, a in ((1, 0.2 * hi), (2, 0.6 * hi)):
            await page.update(amplitude=a, event_seq=n)
            await page.until(lambda st, n=n: st.get("frame_seq") == n, 60)
        for n in range(3, 7):
            await page.trigger("camera", orbit_camera(0, n), n < 6, n)
        await page.until(lambda st: st.get("frame_seq") == 6, 60)
        await asyncio.sleep(hold)
    finally:
        await page.close()


async def churn(base: str, pages: int, at_once: int = AT_ONCE, hold: float = HOLD) -> list[str]:
    """Use ``pages`` pages (:func:`use_page`), ``at_once`` at a time; returns the errors (one line each)."""
    import aiohttp

    errors: list[str] = []
    slots = asyncio.Semaphore(at_once)

    async def one(k):
        async with slots:
            try:
                await use_page(base, http, hold)
            except Exception as exc:  # noqa: BLE001 - counted, the churn goes on
                errors.append(f"page {k}: {type(exc).__name__}: {(str(exc).splitlines() or [''])[0]}")

    async with aiohttp.ClientSession(connector=aiohttp.TCPConnector(limit=0)) as http:
        await asyncio.gather(*(one(k) for k in range(pages)))
    return errors


def settle(pid: int, seconds: float) -> tuple[float, int]:
    """The process's figures once its freed sessions are gone: after ``seconds``, then until threads stop falling."""
    time.sleep(seconds)
    last = proc_status(pid)
    for _ in range(20):
        time.sleep(1.0)
        now = proc_status(pid)
        if now[1] >= last[1] and abs(now[0] - last[0]) < 2.0:
            return now
        last = now
    return last


def run_churn(pages: int, size: int, surface: str, technique: str) -> int:
    from ..web.client import spawn_server, stop_server
    from ..web.server import REAP_SECONDS
    from .serve_common import print_tail

    env = dict(os.environ)
    env.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    try:
        server, base = spawn_server("--max-sessions", str(MAX_SESSIONS), "--grace", str(CHURN_GRACE),
                                    "--size", str(size), "--surface", surface, "--technique", technique, env=env)
    except RuntimeError as exc:
        raise ValueError(str(exc)) from None
    try:
        fresh = settle(server.pid, 1.0)
        asyncio.run(churn(base, 1, hold=0.0))  # the first page starts the render worker and its kernels' threads
        before = settle(server.pid, CHURN_GRACE + 2 * REAP_SECONDS)
        t0 = time.perf_counter()
        peak = [before]

        async def watched():
            task = asyncio.create_task(churn(base, pages))
            while not task.done():
                peak.append(proc_status(server.pid))
                await asyncio.wait({task}, timeout=1.0)
            return task.result()

        errors = asyncio.run(watched())
        wall = time.perf_counter() - t0
        after = settle(server.pid, CHURN_GRACE + 2 * REAP_SECONDS)
    finally:
        stop_server(server)
    d_mb, d_threads = after[0] - before[0], after[1] - before[1]  # from after the first page
    print(f"bench serve --churn: {pages} pages, {AT_ONCE} at a time, each opened, its slider moved, its 3D view "
          f"dragged, and closed, in {wall:.0f} s; {size}x{size} {technique} on the {surface}")
    print(f"  server started: {fresh[0]:.0f} MB resident, {fresh[1]} threads; after its first page (once): "
          f"{before[0]:.0f} MB, {before[1]} threads")
    print(f"  while in use (peak): {max(p[0] for p in peak):.0f} MB, {max(p[1] for p in peak)} threads")
    print(f"  after every session was freed: {after[0]:.0f} MB, {after[1]} threads")
    ok = d_mb <= GOAL_MB and d_threads <= GOAL_THREADS
    print(f"  kept: {d_mb:+.0f} MB and {d_threads:+d} threads ({d_mb / pages * 1024:+.0f} kB a page; goal at most "
          f"+{GOAL_MB:.0f} MB and +{GOAL_THREADS} threads: {'met' if ok else 'missed'})")
    print(f"  errors: {len(errors)}")
    print_tail(errors)
    return 0
