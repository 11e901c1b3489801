"""What the classroom server lets in and what it lets out (explorer.web.guard, explorer.web.server).

Each test starts a :class:`~explorer.web.server.Classroom` on a free loopback port and speaks to it
as a script or a page would: bare launcher POSTs, raw websocket frames, values no widget can send.
Checked: only a served page gets a session and one address gets at most ``--per-client``; an upload
over any limit gets one notice and the page goes on; a frame header claiming megabytes reserves
nothing; every bad value is refused or clamped and the next good event is drawn; nothing internal
(a traceback, a path) reaches the page or the terminal; event numbers cannot skew the summary.
Skipped without the ``[web]`` extra.
"""

import asyncio
import math

import numpy as np
import pytest

pytest.importorskip("trame")
pytest.importorskip("trame_vtk")
pytest.importorskip("trame_vuetify")

from explorer.web.client import PageClient  # noqa: E402
from explorer.web.guard import BoundedUnChunker, PageTokens, scrub  # noqa: E402
from explorer.web.server import MAX_MESSAGE_BYTES, answer_summary, too_big  # noqa: E402
from test_web_server import START, _png, classroom, first_image, run  # noqa: E402


def rss_mb() -> float:
    with open("/proc/self/status") as f:
        return next(int(line.split()[1]) for line in f if line.startswith("VmRSS:")) / 1024


async def answered(page, seq: int, timeout=30.0) -> dict:
    """The page's state once the picture answering event ``seq`` arrived."""
    return await page.until(lambda st: st.get("frame_seq") == seq, timeout)


async def good_event_renders(page, seq: int, amplitude=0.02) -> None:
    """A good widget event after a bad one is drawn: its picture comes back numbered, with its amplitude."""
    before = page.state["image"]
    await page.update(amplitude=amplitude, event_seq=seq)
    st = await answered(page, seq)
    assert st["image"] != before and any(line.startswith(f"a = {amplitude:.4f}") for line in st["readout"])


# ------------------------------------------------------------------ only a page that loaded gets a session
def test_45_bare_posts_create_no_session_and_a_real_page_still_gets_one():
    async def body():
        import aiohttp

        async with classroom(max_sessions=40) as (c, base):
            async with aiohttp.ClientSession() as http:
                async def bare():
                    async with http.post(base + "paraview/", data=b"x") as r:
                        return r.status
                statuses = await asyncio.gather(*[bare() for _ in range(45)])
                assert set(statuses) == {403} and len(c.sessions) == 0
                async with http.post(base + "paraview/?page=" + "0" * 32, data=b"x") as r:  # a made-up token
                    assert r.status == 403 and len(c.sessions) == 0
                async with http.get(base) as r:  # a served page's token, but a 5 MB body
                    token = (await r.text()).split("paraview/?page=", 1)[1].split('"', 1)[0]
                async with http.post(base + "paraview/?page=" + token, data=bytes(5 * 1024 * 1024)) as r:
                    assert r.status == 413 and len(c.sessions) == 0
            async with PageClient(base) as page:  # a page fetched as a browser does
                await first_image(page)
                assert len(c.sessions) == 1
    run(body())


def test_a_served_token_opens_one_session_and_only_while_fresh():
    now = [0.0]
    tokens = PageTokens(seconds=10, clock=lambda: now[0])
    a, b = tokens.issue(), tokens.issue()
    assert a != b and tokens.take(a) and not tokens.take(a)  # single use
    now[0] = 11.0
    assert not tokens.take(b) and not tokens.take(None) and not tokens.take(123)


def test_one_address_gets_at_most_per_client_sessions():
    async def body():
        async with classroom(per_client=2) as (c, base):
            async with PageClient(base), PageClient(base):
                with pytest.raises(RuntimeError, match="already has 2 explorer pages open"):
                    await PageClient(base).open()
                assert len(c.sessions) == 2
    run(body())


# ------------------------------------------------------------------ limits refuse cleanly
def test_an_upload_over_any_limit_gets_the_one_notice_and_the_page_keeps_its_state():
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                await page.update(technique="emboss", event_seq=1)
                await answered(page, 1)
                png = b"\x89PNG\r\n\x1a\n"
                for n, size in enumerate((5_000_000, 9_000_000, 20_000_000)):  # 9 and 20 MB: over the message limit
                    # the call itself is answered (trame's client would send a failed one's values again)
                    await page.update(upload={"name": "big.png", "content": png + bytes(size - len(png))})
                    st = await page.until(lambda st: st.get("notice", "").startswith("upload refused"))
                    assert st["notice"] == f"upload refused: {too_big(size)}", st["notice"]
                    assert c.sessions.get(page.sid).state.scene.technique == "emboss"
                    await good_event_renders(page, 10 + n, amplitude=0.01 + 0.005 * n)  # the page goes on
                    page.state["notice"] = ""
                    await page.update(notice="")
                assert not page.ws.closed
    run(body())


def test_frame_headers_claiming_megabytes_reserve_nothing():
    """40 frames of 13 bytes (a 12-byte chunk header and one byte), each claiming an 8 MB message, then 40
    claiming just under the message limit: the server's memory grows by under 20 MB, the page goes on."""
    async def body():
        from wslink.chunking import _encode_header

        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                before = rss_mb()
                for claim in (8 * 1024 * 1024, MAX_MESSAGE_BYTES - 1):
                    for k in range(40):
                        await page.ws.send_bytes(_encode_header(1000 + k + (claim & 0xFFFF), 0, claim) + b"x")
                await good_event_renders(page, 5)
                grown = rss_mb() - before
                assert grown < 20, f"RSS grew {grown:.0f} MB"
    run(body())


def test_the_unchunker_joins_chunks_in_any_order_and_drops_a_message_over_its_limit():
    import msgpack
    from wslink.chunking import generate_chunks

    told = []
    un = BoundedUnChunker(1000, lambda size, rid: told.append((size, rid)))
    message = {"id": "x", "payload": "y" * 500}
    chunks = list(generate_chunks(msgpack.packb(message), 100))
    assert all(un.process_chunk(ch) is None for ch in chunks[:0:-1])  # all but the first, last first
    assert un.process_chunk(chunks[0]) == message
    big = list(generate_chunks(msgpack.packb({"wslink": "1.0", "id": "rpc:c0:9", "payload": "z" * 5000}), 1000))
    assert all(un.process_chunk(ch) is None for ch in big) and len(told) == 1
    assert told[0][0] > 5000 and told[0][1] == "rpc:c0:9"  # the call's id, to answer it
    assert not un.pending and not un.dropped  # nothing of it kept once its last chunk went by


# ------------------------------------------------------------------ bad values never stick
CAMERA = {"position": [0.0, -4.0, 1.0], "focalPoint": [0.0, 0.0, 0.0], "viewUp": [0.0, 0.0, 1.0]}


@pytest.mark.parametrize("bad, said", [
    ({"position": [0.0, 0.0, 0.0]}, "eye and target coincide"),
    ({"viewUp": [0.0, 0.0, 0.0]}, "zero length"),
    ({"viewUp": [0.0, -4.0, 1.0]}, "parallel to the viewing direction"),
    ({"position": [math.nan, -4.0, 1.0]}, "finite"),
    ({"viewUp": [0.0, math.inf, 1.0]}, "finite"),
], ids=["eye-at-target", "zero-up", "up-along-view", "nan", "inf"])
def test_a_degenerate_camera_is_refused_with_a_notice_and_the_next_good_one_renders(bad, said):
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                await page.trigger("camera", {**CAMERA, **bad}, False, 1)
                st = await page.until(lambda st: "camera refused" in st.get("notice", ""))
                assert said in st["notice"]
                assert c.sessions.get(page.sid).state.scene.look_at is None  # never stored
                before = page.state["image"]
                await page.trigger("camera", CAMERA, False, 2)  # a good camera after it is drawn
                st = await answered(page, 2)
                assert st["image"] != before
                assert c.sessions.get(page.sid).state.scene.look_at[0] == tuple(CAMERA["position"])
                await good_event_renders(page, 3)
    run(body())


@pytest.mark.parametrize("seq", ["seven", 2.5, [1], True, 2 ** 60, -3], ids=["text", "fraction", "list", "bool",
                                                                           "huge", "negative"])
def test_an_event_number_that_is_no_integer_is_ignored_and_later_events_are_answered(seq):
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                before = page.state["image"]
                await page.update(amplitude=0.03, event_seq=seq)  # the change is made, unnumbered
                st = await page.until(lambda st: st["image"] != before)
                assert st["frame_seq"] in (0, None) and not c.errors
                await good_event_renders(page, 4)
    run(body())


@pytest.mark.parametrize("value, end", [(-1.0, 0), (1.0, 1)], ids=["below", "above"])
def test_an_amplitude_outside_the_slider_is_clamped_to_its_end_with_a_notice(value, end):
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                hi = START.amplitude_range[1]
                await page.update(amplitude=value, event_seq=1)
                st = await answered(page, 1)
                got = c.sessions.get(page.sid).state.scene.effective_amplitude
                assert got == pytest.approx((0.0, hi)[end])
                assert st["amplitude"] == pytest.approx(got) and "outside" in (await page.until(
                    lambda st: "outside" in st.get("notice", "")))["notice"]
                await good_event_renders(page, 2)
    run(body())


@pytest.mark.parametrize("name, value", [("amplitude", math.nan), ("azimuth", math.inf), ("elevation", -math.inf)])
def test_a_non_finite_slider_value_is_refused_with_a_notice_and_the_next_good_one_renders(name, value):
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                await page.update(**{name: value})
                await page.until(lambda st: "must be finite" in st.get("notice", ""))
                assert c.sessions.get(page.sid).state == START
                await good_event_renders(page, 6)
    run(body())


# ------------------------------------------------------------------ nothing internal gets out
def test_a_failed_rpc_tells_the_page_one_line_and_the_terminal_one_line():
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                with pytest.raises(RuntimeError) as err:
                    await page.call("trame.state.update", "not a list of changes")
                said = str(err.value)
                assert "Traceback" not in said and ".py" not in said and "/" not in said.replace("N/A", ""), said
                log = c.log.getvalue()
                assert "Traceback" not in log and ".py" not in log
                lines = [x for x in log.splitlines() if x]
                assert len(lines) == 1 and lines[0].startswith("bump-explorer serve: "), lines
                await good_event_renders(page, 2)
    run(body())


def test_an_upload_notice_names_no_temporary_path():
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                whole = _png(np.zeros((32, 32), dtype=np.uint8))
                await page.update(upload={"name": "cut.png", "content": whole[:40]})  # a header, then nothing
                st = await page.until(lambda st: st.get("notice", "").startswith("upload refused"))
                assert str(c._upload_dir) not in st["notice"] and "/tmp" not in st["notice"], st["notice"]
                assert "/" not in st["notice"]
    run(body())


def test_a_malformed_http_request_logs_one_line():
    async def body():
        async with classroom() as (c, base):
            for raw in (b"GET / HTTP/1.1\r\nHost: x\r\nContent-Length: abc\r\n\r\n", b"GET /\x00 HTTP/1.1\r\n\r\n"):
                reader, writer = await asyncio.open_connection("127.0.0.1", c.port)
                writer.write(raw)
                await writer.drain()
                assert (await reader.read(100)).startswith(b"HTTP/1.0 400")
                writer.close()
            await asyncio.sleep(0.2)
            lines = [x for x in c.log.getvalue().splitlines() if x]
            assert len(lines) == 2 and all(x.startswith("bump-explorer serve: Error handling request") for x in lines)
            assert "Traceback" not in c.log.getvalue()
    run(body())


def test_event_numbers_cannot_skew_the_summary():
    """A page numbering every event (and numbering wildly) counts once a picture, like any other page."""
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as page:
                await first_image(page)
                for k in range(1, 41):  # forty numbered moves at once: the server draws the latest ones
                    await page.update(amplitude=0.001 * k, event_seq=k)
                await answered(page, 40)
                for seq in (2 ** 62, 1e30, 39, "41"):  # too large, backwards, not a number
                    await page.update(event_seq=seq, amplitude=0.05)
                await good_event_renders(page, 41)
            assert 1 <= len(c.answer_seconds) <= c.renders < 41
            assert max(c.answer_seconds) < 30
            said = answer_summary(c.answer_seconds)
            assert said.startswith(f"answered {len(c.answer_seconds)} numbered events")
    run(body())


def test_scrub_keeps_one_line_without_paths():
    assert scrub("cannot read '/tmp/bump-explorer-uploads-x/ab.png':\n  bad") == "cannot read '<path>': bad"
    assert scrub('File "/work/x/explorer/web/server.py", line 3') == 'File "<path>", line 3'
    assert len(scrub("x" * 1000)) == 200


def test_a_reloaded_page_takes_the_place_of_its_closed_one():
    """At the per-client limit a new page from that address frees the address's page that was closed
    (a reload), not another one still open; with every page still open it is refused."""
    async def body():
        async with classroom(per_client=2) as (c, base):
            async with PageClient(base) as kept:
                closed = await PageClient(base).open()
                await first_image(closed)
                await closed.close()
                await asyncio.sleep(0.3)  # the server sees the socket go
                async with PageClient(base) as again:
                    await first_image(again)
                    assert c.sessions.get(closed.sid) is None and c.sessions.get(kept.sid) is not None
                    assert len(c.sessions) == 2
                    with pytest.raises(RuntimeError, match="already has 2"):
                        await PageClient(base).open()
    run(body())
