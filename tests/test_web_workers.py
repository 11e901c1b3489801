"""``serve --workers N``: the class shared over N processes behind the one port (explorer.web.workers).

The server runs as the command a teacher types (a subprocess on a free loopback port). Pages
speak the page's own protocol (PageClient: the launcher POST, then the websocket it names) or
are real chromium pages (tests/web_cdp.py). Skipped without the ``[web]`` extra; the browser
test also without chromium.
"""

import asyncio
import io
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("trame")
pytest.importorskip("trame_vtk")
pytest.importorskip("trame_vuetify")

from explorer.web.client import PageClient, spawn_server, stop_server  # noqa: E402


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 180))


@pytest.fixture(scope="module")
def two_workers():
    proc, base = spawn_server("--size", "96", "--workers", "2", "--max-sessions", "4", "--per-client", "5")
    try:
        yield base
    finally:
        stop_server(proc)


def test_pages_are_shared_over_the_workers_through_the_one_port_and_keep_their_own_states(two_workers):
    async def body():
        pages = [await PageClient(two_workers).open() for _ in range(4)]
        try:
            for p in pages:
                await p.until(lambda st: bool(st.get("image")) and bool(st.get("readout")))
            port = two_workers.rsplit(":", 1)[1].rstrip("/")
            assert all(str(p.ws._response.url.port) == port for p in pages)  # every websocket on the class's port
            workers = sorted(p.ws._response.url.path.split("/")[2] for p in pages)
            assert workers == ["0", "0", "1", "1"]  # two pages on each worker
            for k, p in enumerate(pages):
                await p.update(amplitude=0.01 * (k + 1), event_seq=10 + k)
            for k, p in enumerate(pages):
                st = await p.until(lambda st, k=k: st.get("frame_seq") == 10 + k)
                assert any(line.startswith(f"a = {0.01 * (k + 1):.4f}") for line in st["readout"])
            with pytest.raises(RuntimeError, match="class is full"):  # --max-sessions is the whole class's
                await PageClient(two_workers).open()
        finally:
            for p in pages:
                await p.close()
    run(body())


def test_behind_workers_the_front_holds_the_per_client_limit_and_the_page_tokens():
    """The front counts an address's pages while their websockets are relayed: a third page of one address
    at --per-client 2 is refused, and a page closed gives its place back; a bare POST opens nothing."""
    from aiohttp import ClientSession

    proc, base = spawn_server("--size", "64", "--workers", "2", "--max-sessions", "8", "--per-client", "2")

    async def body():
        pages = [await PageClient(base).open() for _ in range(2)]
        try:
            with pytest.raises(RuntimeError, match="already has 2"):
                await PageClient(base).open()
            await pages.pop().close()
            await asyncio.sleep(0.5)  # the relay sees the close
            pages.append(await PageClient(base).open())
            async with ClientSession() as http:
                async with http.post(base + "paraview/", data="x") as r:
                    assert r.status == 403
        finally:
            for p in pages:
                await p.close()
    try:
        run(body())
    finally:
        stop_server(proc)


def test_a_worker_opens_sessions_only_for_its_front():
    from aiohttp import ClientSession

    from explorer.app.state import AppState
    from explorer.scene import Scene
    from explorer.web.server import Classroom

    async def body():
        c = Classroom(AppState(scene=Scene(size=(64, 64))), port=0, log=io.StringIO(), worker_key="k" * 32)
        await c.start()
        try:
            url = f"http://127.0.0.1:{c.port}/worker/session"
            async with ClientSession() as http:
                for bad in ({"key": "x"}, {}, "x"):
                    async with http.post(url, json=bad) as r:
                        assert r.status == 403
                assert len(c.sessions) == 0
                async with http.post(url, json={"key": "k" * 32}) as r:
                    info = await r.json()
                    assert r.status == 200 and c.sessions.get(info["sid"]) is not None and info["open"] == 1
        finally:
            await c.stop()
    run(body())


@pytest.mark.parametrize("args, says", [(["--follow", "--workers", "2"], "--follow"), (["--workers", "0"], "--workers"),
                                        (["--grace", "0"], "--grace")])
def test_follow_with_workers_and_bad_counts_are_refused_in_one_line(args, says):
    r = subprocess.run([sys.executable, "-m", "explorer.cli", "serve", *args, "--port", "0"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and says in r.stderr and len(r.stderr.strip().splitlines()) == 1, r.stderr


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium not installed (apt-get install chromium)")
def test_a_browser_page_through_the_front_draws_and_follows_a_slider():
    from web_cdp import Browser

    loaded = ("document.querySelector('#cpu-image') && document.querySelector('#cpu-image').src.startsWith('data:')"
              " && document.querySelectorAll('#readout div').length > 3 && document.querySelector('canvas') !== null")

    async def body(base):
        async with Browser(size=(1400, 1000)) as b:
            page = await b.new_page()
            await page.goto(base)
            await page.wait_for(loaded, 60)
            before = await page.eval("document.querySelector('#cpu-image').src")
            r = await page.rect("#slider-amplitude .v-slider-track")
            await page.click(r["x"] + 0.8 * r["width"], r["y"] + r["height"] / 2)
            await page.wait_for(f"document.querySelector('#cpu-image').src !== {before!r}", 30)
            assert page.errors == [], page.errors

    proc, base = spawn_server("--size", "96", "--workers", "2")
    try:
        run(body(base))
    finally:
        stop_server(proc)
