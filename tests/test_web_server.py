"""The classroom server through the page's own protocol (no browser): explorer.web.server with PageClient.

Each test starts a :class:`~explorer.web.server.Classroom` on a free loopback port and
talks to it as pages do (the launcher POST, the websocket, ``trame.state.update``,
``trame.trigger``). Skipped without the ``[web]`` extra.
"""

import asyncio
import contextlib
import io
import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("trame")
pytest.importorskip("trame_vtk")
pytest.importorskip("trame_vuetify")

from explorer.app.state import AppState  # noqa: E402
from explorer.render.context import scene_camera  # noqa: E402
from explorer.scene import Scene  # noqa: E402
from explorer.web.client import PageClient  # noqa: E402
from explorer.web.server import MAX_UPLOAD_BYTES, Classroom, serve_forever  # noqa: E402

START = AppState(scene=Scene(size=(96, 96)))


@contextlib.asynccontextmanager
async def classroom(start=START, **kw):
    c = Classroom(start, host="127.0.0.1", port=0, log=io.StringIO(), **kw)
    await c.start()
    try:
        yield c, f"http://127.0.0.1:{c.port}/"
    finally:
        await c.stop()


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 120))


def amplitude_of(state):
    return next(float(line.split()[2]) for line in state["readout"] if line.startswith("a = "))


async def first_image(page):
    return await page.until(lambda st: bool(st.get("image")) and bool(st.get("readout")))


def test_two_pages_keep_separate_states():
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as a, PageClient(base) as b:
                await first_image(a)
                await first_image(b)
                assert a.sid != b.sid
                image_b, readout_b = b.state["image"], list(b.state["readout"])
                a_before = a.state["image"]
                await a.update(amplitude=0.03, event_seq=7)
                st = await a.until(lambda st: st.get("frame_seq") == 7)
                assert amplitude_of(st) == pytest.approx(0.03) and st["image"] != a_before
                await asyncio.sleep(0.3)  # give a wrongly shared state time to show
                assert b.state["image"] == image_b and b.state["readout"] == readout_b
                assert c.sessions.get(b.sid).state == START and c.sessions.get(a.sid).state != START
    run(body())


def test_the_page_after_max_sessions_is_told_the_class_is_full():
    async def body():
        import aiohttp

        async with classroom(max_sessions=1) as (c, base):
            async with PageClient(base):
                with pytest.raises(RuntimeError, match="class is full"):
                    await PageClient(base).open()
                async with aiohttp.ClientSession() as http:
                    async with http.get(base) as r:
                        assert r.status == 503 and "class is full" in await r.text()
            assert len(c.sessions) == 1  # the refused page opened nothing
    run(body())


def test_serves_no_files_beyond_its_own():
    async def body():
        import aiohttp

        async with classroom() as (c, base):
            async with aiohttp.ClientSession() as http:
                async with http.get(base + "index.html") as r:
                    assert r.status == 200 and "<div id=\"app\">" in await r.text()
                for path in ("../pyproject.toml", "%2e%2e/%2e%2e/etc/passwd", "ws/0123abcd", "explorer/cli.py",
                             "assets/"):
                    async with http.get(base + path) as r:
                        assert r.status in (403, 404), (path, r.status)
    run(body())


def test_the_page_cannot_name_a_file_or_an_unknown_value():
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as a:
                await first_image(a)
                await a.update(height="/etc/hostname.png")
                await a.until(lambda st: "unknown height" in st.get("notice", ""))
                assert c.sessions.get(a.sid).state.scene.height == "brick"
                await a.update(azimuth="NaN")
                await a.until(lambda st: "finite" in st.get("notice", "") or "must be" in st.get("notice", ""))
                assert c.sessions.get(a.sid).state == START
    run(body())


def _png(array) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    Image.fromarray(array).save(buf, "PNG")
    return buf.getvalue()


def test_an_uploaded_png_becomes_the_height_and_bad_uploads_are_refused():
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as a:
                await first_image(a)
                await a.update(upload={"name": "x.txt", "content": b"not a png at all"})
                await a.until(lambda st: "not a PNG" in st.get("notice", ""))
                await a.update(upload={"name": "big.png", "content": b"\x89PNG\r\n\x1a\n" + bytes(MAX_UPLOAD_BYTES)})
                await a.until(lambda st: "at most" in st.get("notice", ""))
                assert c.sessions.get(a.sid).state.scene.height == "brick"
                ramp = np.tile(np.linspace(0, 255, 64).astype(np.uint8), (64, 1))
                before = a.state["image"]
                await a.update(upload={"name": "ramp.png", "content": _png(ramp)})
                st = await a.until(lambda st: "yours" in st.get("height_label", ""))
                height = c.sessions.get(a.sid).state.scene.height
                assert height.endswith(".png") and str(c._upload_dir) in height  # our file, in our folder
                await a.until(lambda st: st["image"] != before)
                assert st["height"] is None
            await asyncio.sleep(0)
        assert not c._upload_dir.exists()  # uploads go with the server
    run(body())


def test_a_click_on_the_image_moves_the_probe_and_a_key_changes_the_state():
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as a:
                st = await first_image(a)
                uv_before = st["readout"][0]
                await a.trigger("pick_image", 0.5, 0.5)
                st = await a.until(lambda st: st["readout"][0] != uv_before)
                u, v = c.sessions.get(a.sid).state.probe
                assert st["readout"][0].startswith(f"u = {u:.3f}") and st["marker"]["x"] == pytest.approx(0.5, abs=0.02)
                await a.trigger("pick_image", 0.01, 0.01)  # the background: nothing moves
                await a.trigger("key", "period")
                st = await a.until(lambda st: st.get("technique") == "offset-map")
                assert c.sessions.get(a.sid).state.probe == (u, v)
                await a.trigger("key", "r")
                await a.until(lambda st: st.get("technique") == "blinn")
                assert c.sessions.get(a.sid).state == START
    run(body())


def test_a_click_in_the_3d_view_moves_the_probe_to_the_surface_under_it():
    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as a:
                await first_image(a)
                # the ray along -x through the sphere hits it at (1, 0, 0): u = 0, v = 1/2
                await a.trigger("pick_3d", [{"ray": [[5.0, 0.0, 0.0], [4.0, 0.0, 0.0]], "worldPosition": [1, 0, 0]}])
                await a.until(lambda st: st["readout"][0].startswith("u = "))
                await asyncio.sleep(0.2)
                u, v = c.sessions.get(a.sid).state.probe
                assert min(u, 1 - u) < 0.02 and v == pytest.approx(0.5, abs=0.02)
    run(body())


def test_a_turned_or_zoomed_top_view_stays_orthographic():
    """The browser's camera after a drag in the top (orthographic) view: the CPU image keeps the projection
    and takes the height of vtk.js's parallel scale; a perspective view stays perspective."""
    top = AppState(scene=Scene(size=(96, 96), camera="top"))

    async def body():
        async with classroom(start=top) as (c, base):
            async with PageClient(base) as a:
                await first_image(a)
                cam = {"position": [0.3, 0.2, 5.0], "focalPoint": [0.0, 0.0, 0.0], "viewUp": [0.0, 1.0, 0.0],
                       "parallelProjection": True, "parallelScale": 0.8}
                await a.trigger("camera", cam)
                await a.until(lambda st: c.sessions.get(a.sid).state.scene.look_at is not None)
                after = scene_camera(c.sessions.get(a.sid).state.scene)
                assert after.orthographic and after.ortho_height == pytest.approx(1.6)
                assert after.eye == pytest.approx((0.3, 0.2, 5.0))
        async with classroom() as (c, base):
            async with PageClient(base) as a:
                await first_image(a)
                await a.trigger("camera", {"position": [4.0, -2.0, 2.0], "focalPoint": [0, 0, 0], "viewUp": [0, 0, 1]})
                await a.until(lambda st: c.sessions.get(a.sid).state.scene.look_at is not None)
                assert not scene_camera(c.sessions.get(a.sid).state.scene).orthographic
    run(body())


def test_a_camera_still_moving_turns_the_cpu_image_and_not_the_pages_own_3d_camera():
    """During the page's drag (``moving``) the CPU image follows the camera as a 1/2 preview, but the
    page's VTK view keeps its camera (sent back, a camera one round trip old would pull the drag back);
    the drag's end puts it there and brings the full picture, also when the end is where the drag's
    last step was."""
    import base64

    from PIL import Image

    def vtk_eye(c, sid):
        return c.sessions.get(sid).data["page"].view.scene_view.renderer.GetActiveCamera().GetPosition()

    def picture_size(st):
        return Image.open(io.BytesIO(base64.b64decode(st["image"].split(",", 1)[1]))).size

    async def body():
        async with classroom() as (c, base):
            async with PageClient(base) as a:
                st = await first_image(a)
                eye0, image0 = vtk_eye(c, a.sid), st["image"]
                cam = {"position": [4.0, -2.0, 2.0], "focalPoint": [0, 0, 0], "viewUp": [0, 0, 1]}
                await a.trigger("camera", cam, True)
                st = await a.until(lambda st: st["image"] != image0)
                assert c.sessions.get(a.sid).state.scene.look_at[0] == pytest.approx((4.0, -2.0, 2.0))
                assert vtk_eye(c, a.sid) == pytest.approx(eye0)  # the page's own 3D view left alone
                assert picture_size(st) == (48, 48) and st["image_size"] == [96, 96]  # a preview, shown enlarged
                pushes = c.renders
                await a.trigger("camera", cam, False)  # released where the last step was
                deadline = asyncio.get_running_loop().time() + 10
                while vtk_eye(c, a.sid) != pytest.approx((4.0, -2.0, 2.0)) or c.renders == pushes:  # drawn and sent
                    assert asyncio.get_running_loop().time() < deadline, "the drag's end never reached the 3D view"
                    await asyncio.sleep(0.05)
                st = await a.until(lambda st: picture_size(st) == (96, 96))  # the full picture again
                assert st["marker"] is not None
    run(body())


def test_a_drag_step_changes_no_3d_scene_and_its_end_does():
    """A moving camera's update draws the preview and moves the marker but leaves the VTK scene (camera,
    arrows) as it was, so nothing is serialized for vtk.js; the end applies the camera and refits."""
    from explorer.render import Renderer
    from explorer.web.view import PageView

    v = PageView(Renderer())
    v.update(START)
    arrows = {n: a.GetUserMatrix().GetElement(0, 3) for n, a in v.scene_view.arrows.items() if a.GetUserMatrix()}
    moved = START.with_camera((4.0, -2.0, 2.0), (0, 0, 0), (0, 0, 1))
    page, scene_changed = v.update(moved, camera_moving=True)
    assert not scene_changed and "image" in page and page["marker"] is not None
    assert v.frame.scene.size == (48, 48) and v.vtk_camera != scene_camera(moved.scene)
    assert arrows == {n: a.GetUserMatrix().GetElement(0, 3) for n, a in v.scene_view.arrows.items()
                      if a.GetUserMatrix()}
    page, scene_changed = v.update(moved, camera_moving=False)
    assert scene_changed and v.vtk_camera == scene_camera(moved.scene) and v.frame.scene.size == (96, 96)


def test_the_page_gets_the_arrows_labels_where_the_desktop_places_them():
    """vtk.js draws no 2D text, so the page draws the labels: the same names at the same places (fractions of
    the picture) as the desktop window's fit; none while the page's own camera turns, back at the drag's end,
    none with the arrows off."""
    from explorer.render import Renderer
    from explorer.web.view import PageView

    v = PageView(Renderer())
    page, _ = v.update(START)
    marks = {m["t"]: m for m in page["labels"]}
    assert {"Ou", "Ov", "L"} <= set(marks) and len(marks) == len(v.scene_view.label_boxes)
    w, h = START.scene.size
    for name, (x0, y0, x1, y1) in v.scene_view.label_boxes.items():
        m = marks[v.scene_view.labels[name].GetMapper().GetInput()]
        assert m["x"] == pytest.approx((x0 + x1) / 2 / w) and m["y"] == pytest.approx(1 - (y0 + y1) / 2 / h)
        assert 0 <= m["x"] <= 1 and 0 <= m["y"] <= 1 and m["c"].startswith("#") and 0 < m["s"] < 0.5
    moved = START.with_camera((4.0, -2.0, 2.0), (0, 0, 0), (0, 0, 1))
    assert v.update(moved, camera_moving=True)[0]["labels"] == []
    ended = v.update(moved, camera_moving=False)[0]["labels"]
    assert ended and ended != page["labels"]
    assert v.update(moved.replace(glyphs=False))[0]["labels"] == []


def test_a_dragging_page_is_drawn_only_when_no_other_page_waits():
    """The render worker takes the queued pages in turn, a page whose camera is being dragged (up to 15
    pictures a second) only when no other is waiting, and never a page whose picture is still being sent."""
    c = Classroom(START, host="127.0.0.1", port=0, log=io.StringIO())
    a, b, d = (c.sessions.open() for _ in range(3))
    a.data["camera_moving"] = True

    async def order():
        c._wake = asyncio.Event()
        for s in (a, b, d):
            c.schedule(s.id)
        c._busy.add(d.id)  # its last picture is still being sent
        first = await c._next()
        c._busy.discard(d.id)
        picked = first, await c._next(), await c._next()
        await c.stop()
        return picked

    assert asyncio.run(order()) == (b.id, d.id, a.id)


def test_teacher_mode_students_follow_and_detach():
    async def body():
        async with classroom(follow=True) as (c, base):
            async with PageClient(base, teacher=c.sessions.teacher_token) as t, PageClient(base) as s:
                await first_image(t)
                await first_image(s)
                assert c.sessions.get(t.sid).teacher and c.sessions.get(s.sid).following
                await t.update(technique="emboss")
                await s.until(lambda st: st.get("technique") == "emboss")
                await s.update(amplitude=0.03)
                await s.until(lambda st: st.get("following") is False)
                await t.update(technique="normal-map")
                await t.until(lambda st: st.get("technique") == "normal-map")
                await asyncio.sleep(0.3)
                assert c.sessions.get(s.sid).state.scene.technique == "emboss"
                await s.update(following=True)
                await s.until(lambda st: st.get("technique") == "normal-map")
    run(body())


def test_after_the_warm_up_a_technique_switch_compiles_nothing():
    """Every kernel a student's switch (technique, Dot3 renormalization, 8-bit map, mistake) needs is
    compiled before the server listens: nothing new is compiled while the class works."""
    from explorer.render.fast import jit
    from explorer.scene import RENORM_MODES, TECHNIQUE_NAMES

    c = Classroom(START, host="127.0.0.1", port=0, log=io.StringIO())
    try:
        c.warm_up()
        compiled = lambda: {k.__name__: len(k.dispatcher.signatures) for k in jit._DECLARED}  # noqa: E731
        before = compiled()
        s = START.scene.replace(amplitude=0.02)  # new maps to bake, not cache hits
        scenes = [s.replace(technique=t) for t in TECHNIQUE_NAMES]
        scenes += [s.replace(technique="normal-map", renorm=m, normal_bits=b) for m in RENORM_MODES for b in (8, 32)]
        scenes += [s.replace(technique=t, mistake=True) for t in ("blinn", "offset-map")]
        for scene in scenes:
            c.renderer.render(scene)
        assert compiled() == before
    finally:
        run(c.stop())


def test_an_idle_session_is_freed_with_its_views():
    async def body():
        async with classroom(grace=0.3) as (c, base):
            c.reap_every = 0.1
            a = await PageClient(base).open()
            await first_image(a)
            sid = a.sid
            page = c.sessions.get(sid).data["page"]
            assert page.view.frame is not None
            await a.close()
            for _ in range(50):
                if c.sessions.get(sid) is None:
                    break
                await asyncio.sleep(0.1)
            assert c.sessions.get(sid) is None and len(c.sessions) == 0
    run(body())


def test_another_host_prints_the_url_and_a_warning():
    async def body():
        out = io.StringIO()
        c = Classroom(START, host="127.0.0.2", port=0, log=io.StringIO())
        stop = asyncio.Event()
        task = asyncio.create_task(serve_forever(c, out=out, stop=stop))
        for _ in range(100):
            if "warning" in out.getvalue():
                break
            await asyncio.sleep(0.05)
        stop.set()
        await task
        return out.getvalue()

    text = run(body())
    lines = text.splitlines()
    assert lines[0].startswith("bump-explorer serve: students open http://127.0.0.2:")
    assert len([x for x in lines if "warning" in x]) == 1 and "no password" in text


def test_the_command_refuses_bad_options_in_one_line():
    for args in (["--port", "70000"], ["--max-sessions", "0"], ["--idle-timeout", "-1"]):
        r = subprocess.run([sys.executable, "-m", "explorer.cli", "serve", *args], capture_output=True, text=True,
                           timeout=60)
        assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1, (args, r.stderr)
