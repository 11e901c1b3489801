"""``bump-explorer serve`` in a real browser: Debian's chromium, headless, driven through its DevTools protocol.

The server runs as the command a teacher types (a subprocess on a free loopback port);
each page is a separate browser context (tests/web_cdp.py). Checked: the page loads with
no console errors and vtk.js draws the 3D scene; a slider moved with the mouse changes
the CPU image and the readout; every selector, opened with the mouse, lists its names and each item
picked changes the picture and the readout as that choice should; the lamp dragged moves the light; ``s``
downloads the picture; a file over the limits is refused and the page goes on; bare launcher POSTs leave a
page working; a click on the image moves the probe, a drag drags it; two contexts keep separate states.
Skipped where chromium or the ``[web]`` extra is missing.
"""

import asyncio
import base64
import os
import shutil

import numpy as np
import pytest

pytest.importorskip("trame")
pytest.importorskip("trame_vtk")
pytest.importorskip("trame_vuetify")
pytestmark = pytest.mark.skipif(shutil.which("chromium") is None,
                                reason="chromium not installed (apt-get install chromium)")

from web_cdp import Browser, open_page, pixels  # noqa: E402

SHOTS = os.environ.get("BUMP_EXPLORER_SHOTS")  # a folder for the screenshots the tests take, if set
DEG = "\u00b0"


@pytest.fixture(scope="module")
def server():
    """The classroom server, as ``bump-explorer serve --port 0`` prints it."""
    from explorer.web.client import spawn_server, stop_server

    proc, base = spawn_server("--size", "256", "--per-client", "40")  # every page here comes from this machine
    try:
        yield base
    finally:
        stop_server(proc)


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 180))


async def readout(page):
    return await page.eval("Array.from(document.querySelectorAll('#readout div')).map(d => d.textContent)")


async def image_src(page):
    return await page.eval("document.querySelector('#cpu-image').src")


async def click_slider(page, name, fraction):
    """A real mouse click on the slider's track at ``fraction`` of its width."""
    r = await page.rect(f"#slider-{name} .v-slider-track")
    await page.click(r["x"] + fraction * r["width"], r["y"] + r["height"] / 2)


def test_the_page_loads_without_console_errors_and_vtk_js_draws_the_scene(server):
    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            await asyncio.sleep(1.5)  # vtk.js fetches the arrays, then draws
            r = await page.rect("canvas")
            assert r["width"] > 200 and r["height"] > 200
            shot = pixels(await page.screenshot(clip=r))
            background = shot[2, 2]
            drawn = np.abs(shot - background).sum(axis=-1) > 30
            assert drawn.mean() > 0.05, "the 3D view shows nothing but its background"
            lines = await readout(page)
            assert lines[0].startswith("u = ") and any(x.startswith("technique: blinn") for x in lines)
            legend = await page.eval("Array.from(document.querySelectorAll('#legend div')).map(d => d.textContent)")
            assert legend[:2] == ["Ou = \u2202O/\u2202u", "Ov = \u2202O/\u2202v"]
            labels = await page.eval("Array.from(document.querySelectorAll('.label3d')).map(d => [d.textContent,"
                                     " d.getBoundingClientRect().x, d.getBoundingClientRect().y])")
            assert {"Ou", "Ov", "L"} <= {t for t, _, _ in labels}, labels  # the arrows' names, drawn by the page
            assert all(r["x"] <= x <= r["x"] + r["width"] and r["y"] <= y <= r["y"] + r["height"] for _, x, y in labels)
            assert page.errors == [], page.errors
    run(body())


def test_a_slider_move_changes_the_cpu_image_and_the_readout(server):
    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            before_img, before = await image_src(page), await readout(page)
            title0 = await page.eval("document.querySelector('#slider-amplitude').previousElementSibling.textContent")
            await click_slider(page, "amplitude", 0.8)
            await page.wait_for(f"document.querySelector('#cpu-image').src !== {before_img!r}", 30)
            after = await readout(page)
            a_before = next(x for x in before if x.startswith("a = "))
            a_after = next(x for x in after if x.startswith("a = "))
            assert a_after != a_before
            amp = float(a_after.split()[2])
            hi = float(await page.eval("trame.state.get('amplitude_max')"))
            assert amp == pytest.approx(0.8 * hi, rel=0.05)
            title = await page.eval("document.querySelector('#slider-amplitude').previousElementSibling.textContent")
            assert title != title0 and title.startswith("bump amplitude a") and float(title.split()[-1]) == \
                pytest.approx(amp, abs=1e-4)
            assert page.errors == [], page.errors
    run(body())


def test_a_click_on_the_image_moves_the_probe(server):
    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            before = (await readout(page))[0]
            marker0 = await page.rect("#cpu-image + div")
            r = await page.rect("#cpu-image")
            await page.click(r["x"] + 0.45 * r["width"], r["y"] + 0.55 * r["height"])
            await page.wait_for(f"document.querySelector('#readout div').textContent !== {before!r}", 30)
            marker = await page.rect("#cpu-image + div")
            cx, cy = marker["x"] + marker["width"] / 2, marker["y"] + marker["height"] / 2
            assert abs(cx - (r["x"] + 0.45 * r["width"])) < 6 and abs(cy - (r["y"] + 0.55 * r["height"])) < 6
            assert (marker["x"], marker["y"]) != (marker0["x"], marker0["y"])
            assert page.errors == [], page.errors
    run(body())


def test_a_drag_on_the_image_drags_the_probe_along(server):
    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            r = await page.rect("#cpu-image")
            start = (r["x"] + 0.40 * r["width"], r["y"] + 0.50 * r["height"])
            end = (r["x"] + 0.60 * r["width"], r["y"] + 0.40 * r["height"])
            await page.drag(start, end, release=False)  # the probe follows before the button is let go
            await page.wait_for("(() => { const m = document.querySelector('#cpu-image + div').getBoundingClientRect();"
                                f" return Math.abs(m.x + m.width / 2 - {end[0]}) < 6"
                                f" && Math.abs(m.y + m.height / 2 - {end[1]}) < 6; }})()", 30)
            await page.release(*end)
            assert page.errors == [], page.errors
    run(body())


def test_two_browser_contexts_keep_separate_states(server):
    async def body():
        async with Browser(size=(1400, 1000)) as b:
            one, two = await open_page(b, server), await open_page(b, server)
            img_two, read_two = await image_src(two), await readout(two)
            img_one = await image_src(one)
            await click_slider(one, "azimuth", 0.9)
            await one.wait_for(f"document.querySelector('#cpu-image').src !== {img_one!r}", 30)
            await asyncio.sleep(1.0)
            assert await image_src(two) == img_two and await readout(two) == read_two
            title = "document.querySelector('#slider-azimuth').previousElementSibling.textContent"
            assert await two.eval(title) == "light azimuth  -60\u00b0" != await one.eval(title)
            assert one.errors == [] and two.errors == []
    run(body())


def test_a_drag_in_the_3d_view_turns_the_cpu_image_before_the_button_is_let_go(server):
    """vtk.js's frames of the drag send the camera: the CPU image follows while the button is held, the
    3D view is not pulled back to a camera one round trip old (it stays put while the mouse rests; at
    the release only the arrows, fitted to the view again, move), and the drag moves no probe; a
    click (no drag) in the 3D view does."""
    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            await asyncio.sleep(1.5)  # vtk.js draws the scene
            before, probe = await image_src(page), (await readout(page))[0]
            r = await page.rect("canvas")
            start = (r["x"] + 0.45 * r["width"], r["y"] + 0.55 * r["height"])
            end = (r["x"] + 0.60 * r["width"], r["y"] + 0.50 * r["height"])
            await page.drag(start, end, release=False)
            await page.wait_for(f"document.querySelector('#cpu-image').src !== {before!r}", 30)
            await asyncio.sleep(1.0)  # the pictures of the drag arrive
            held = pixels(await page.screenshot(clip=r))
            await asyncio.sleep(1.0)
            assert np.abs(pixels(await page.screenshot(clip=r)) - held).max() <= 2  # no camera pushed back
            await page.release(*end)
            await asyncio.sleep(1.0)
            # nor at the end: only the arrows, fitted again to the view, may change (not the surface)
            moved = np.abs(pixels(await page.screenshot(clip=r)) - held).max(axis=-1) > 30
            assert moved.mean() < 0.02, moved.mean()
            assert (await readout(page))[0] == probe  # a drag is not a pick
            await page.click(r["x"] + 0.5 * r["width"], r["y"] + 0.5 * r["height"])  # the sphere's middle
            await page.wait_for(f"document.querySelector('#readout div').textContent !== {probe!r}", 30)
            assert page.errors == [], page.errors
    run(body())


def field_rect_js(name):
    return (f"(() => {{ const r = document.querySelector('#select-{name}').closest('.v-field').getBoundingClientRect();"
            " return {x: r.x, y: r.y, width: r.width, height: r.height}; })()")


MENU = "document.getElementById(document.querySelector('#select-{name}').getAttribute('aria-controls'))"


async def open_selector(page, name):
    """Click the selector's field as a user does; returns the names its menu lists."""
    r = await page.eval(field_rect_js(name))
    await page.click(r["x"] + r["width"] / 2, r["y"] + r["height"] / 2)
    menu = MENU.format(name=name)
    await page.wait_for(f"{menu} && {menu}.querySelectorAll('.v-list-item').length > 0", 10)
    await asyncio.sleep(0.4)  # the menu's opening transition
    return await page.eval(f"Array.from({menu}.querySelectorAll('.v-list-item-title')).map(e => e.textContent)")


async def pick_listed(page, name, item):
    """With the selector open, scroll its menu to ``item`` and click it; waits for the menu to close."""
    menu = MENU.format(name=name)
    find = (f"Array.from({menu}.querySelectorAll('.v-list-item')).find("
            f"e => e.querySelector('.v-list-item-title').textContent === {item!r})")
    await page.eval(f"{find}.scrollIntoView({{block: 'nearest'}}); true")
    where = (f"(() => {{ const r = {find}.getBoundingClientRect();"
             " return {x: r.x, y: r.y, width: r.width, height: r.height}; })()")
    r, last = await page.eval(where), None
    while r != last:  # the menu may still be scrolling or moving into place
        await asyncio.sleep(0.15)
        r, last = await page.eval(where), r
    await page.click(r["x"] + r["width"] / 2, r["y"] + r["height"] / 2)
    await page.wait_for(f"!{menu} || {menu}.offsetParent === null", 10)


async def mark_image(page):
    """Remember the CPU image now shown (in the page: data URLs are long)."""
    await page.eval("window.shown_image = document.querySelector('#cpu-image').src; true")


async def image_changed(page, timeout=30):
    """Wait until the CPU image differs from the one :func:`mark_image` remembered."""
    await page.wait_for("document.querySelector('#cpu-image').src !== window.shown_image", timeout)


def decoded(src: str) -> np.ndarray:
    """A ``data:image/jpeg;base64,...`` URL's pixels."""
    return pixels(base64.b64decode(src.split(",", 1)[1]))


async def until_shown(page, expected, timeout=30.0):
    """Wait until the page shows ``expected`` (a :class:`~explorer.web.view.PageView` update of the state
    the page should be in): the same readout lines, the same CPU image up to JPEG noise."""
    want = decoded(expected["image"])
    loop = asyncio.get_running_loop()
    end = loop.time() + timeout
    while True:
        src, lines = await image_src(page), await readout(page)
        got = decoded(src) if src.startswith("data:") else None
        diff = None if got is None or got.shape != want.shape else float(np.abs(got - want).mean())
        if lines == expected["readout"] and diff is not None and diff < 0.5:
            return diff
        if loop.time() > end:
            raise AssertionError(f"the page shows {lines} (image off by {diff}), not {expected['readout']}")
        await asyncio.sleep(0.1)


def test_every_selector_lists_its_names_and_each_pick_changes_the_picture_and_the_readout(server):
    """Each selector is opened with the mouse; it must list the desktop's choices by name (not one letter
    each), and every listed item, clicked, must reach the server: the selector shows it, and the CPU
    image and the readout become those of the state that choice makes (computed here by the page's own
    views, explorer.web.view.PageView, from the desktop's change of that selector): a new picture for
    every pick but the few the lecture says look the same (offset-map draws what blinn draws), the
    readout's technique line, the surface's probe, the height's Bu, Bv. The 3D texture changes the 3D
    view (vtk.js's canvas), not the CPU image."""
    from explorer.app.state import AppState, app_scene
    from explorer.app.widget_specs import SLIDERS
    from explorer.render import Renderer
    from explorer.web.view import PageView

    state = AppState(scene=app_scene(size=(256, 256)))  # the server's start (--size 256)
    views = PageView(Renderer())
    expected, _ = views.update(state)
    changed_pictures = 0

    async def body():
        nonlocal state, expected, changed_pictures
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            await until_shown(page, expected)
            await asyncio.sleep(1.5)  # vtk.js draws the scene
            canvas = await page.rect("canvas")
            order = ["technique", "surface", "height", "texture", ("technique", "normal-map"), "renorm"]
            for entry in order:
                name, only = (entry, None) if isinstance(entry, str) else entry
                listed = await open_selector(page, name)
                assert listed == list(SLIDERS[name].choices), (name, listed)
                k = listed.index(await page.eval(f"document.querySelector('#select-{name}').value"))
                picks = [only] if only else listed[k + 1:] + listed[:k + 1]  # every item, back to the first one
                for n, item in enumerate(picks):
                    if n:
                        assert await open_selector(page, name) == listed
                    view0 = pixels(await page.screenshot(clip=canvas))
                    before = expected
                    state = SLIDERS[name].change(state, item)
                    expected = {**before, **views.update(state)[0]}
                    await pick_listed(page, name, item)
                    assert await page.eval(f"document.querySelector('#select-{name}').value") == item
                    await until_shown(page, expected)
                    if name == "technique":
                        assert f"technique: {item}" in expected["readout"]
                    if expected["image"] != before["image"]:
                        changed_pictures += 1
                    if name == "texture":  # the 3D surface's texture: the CPU image and the numbers stay
                        assert expected["image"] == before["image"] and expected["readout"] == before["readout"]
                        await asyncio.sleep(2.0)
                        moved = np.abs(pixels(await page.screenshot(clip=canvas)) - view0).max(axis=-1) > 30
                        assert moved.mean() > 0.01, (item, moved.mean())
                    assert await page.eval("document.querySelector('#notice').textContent.trim()") == ""
                    if SHOTS and n == 0:
                        await asyncio.sleep(1.0)
                        await page.screenshot(os.path.join(SHOTS, f"selector-{name}-{item}.png"))
            assert page.errors == [], page.errors
    run(body())
    assert changed_pictures >= 15  # of the 23 picks: all but offset-map's, the 3D textures' and renormalize none's


def test_the_lamp_dragged_in_the_3d_view_moves_the_light_and_not_the_camera(server):
    """The desktop moves the light by dragging its small sphere in the 3D view; the page's lamp has a grip
    (a dashed ring over it). Dragged with the mouse, the light comes from where it was dropped (the
    page's views, explorer.web.view.PageView.light_towards, for that point), the lamp is drawn there (the
    grip's place and vtk.js's yellow ball), the sliders show the new angles, the CPU image is relit,
    and the camera did not turn (the probe marker stays)."""
    from explorer.app.widget_specs import SLIDERS
    from explorer.app.state import AppState
    from explorer.render import Renderer
    from explorer.scene import Scene
    from explorer.web.view import PageView

    state = AppState(scene=Scene(size=(256, 256)))
    views = PageView(Renderer())
    views.update(state)

    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            await asyncio.sleep(1.5)  # vtk.js draws the scene
            view = await page.rect(".view3d")
            grip = await page.rect("#lamp-grip")
            marker0 = await page.rect("#cpu-image + div")
            title = "document.querySelector('#slider-{}').previousElementSibling.textContent"
            az0 = await page.eval(title.format("azimuth"))
            await mark_image(page)
            start = (grip["x"] + grip["width"] / 2, grip["y"] + grip["height"] / 2)
            end = (view["x"] + 0.12 * view["width"], view["y"] + 0.55 * view["height"])
            await page.drag(start, end, steps=12)
            await image_changed(page)
            fx, fy = (end[0] - view["x"]) / view["width"], (end[1] - view["y"]) / view["height"]
            want = views.light_towards(state, fx, fy)
            az, el = want.light_angles
            await page.wait_for(f"{title.format('azimuth')} === {SLIDERS['azimuth'].title(az, DEG)!r}", 30)
            assert await page.eval(title.format("azimuth")) != az0
            assert await page.eval(title.format("elevation")) == SLIDERS["elevation"].title(el, DEG)
            lamp = await page.wait_for("trame.state.get('lamp_held') === false && trame.state.get('lamp')", 10)
            assert abs(lamp["x"] - fx) < 0.01 and abs(lamp["y"] - fy) < 0.01  # the lamp is where it was dropped
            await asyncio.sleep(1.5)  # vtk.js draws the moved lamp
            shot = pixels(await page.screenshot(clip={"x": end[0] - 4, "y": end[1] - 4, "width": 9, "height": 9}))
            r, g, bl = shot.reshape(-1, 3).max(axis=0)
            assert r > 200 and g > 200 and bl > 120, (r, g, bl)  # the lamp's pale yellow, under the pointer
            marker = await page.rect("#cpu-image + div")
            assert (marker["x"], marker["y"]) == (marker0["x"], marker0["y"])  # the camera did not turn
            await page.screenshot(SHOTS and os.path.join(SHOTS, "lamp-dragged.png"))
            assert page.errors == [], page.errors
    run(body())


def test_the_key_s_downloads_the_cpu_image_as_a_png(server, tmp_path):
    """``s`` on the page, as the desktop's ``s`` saves its window: the browser downloads
    bump-explorer-001.png, then -002.png: PNGs of the CPU image shown (its size, its pixels up to the
    shown JPEG's noise), and the notice says so."""
    from PIL import Image

    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            await page.allow_downloads(tmp_path)
            shown = decoded(await image_src(page))
            for n in (1, 2):
                await page.key("s")
                name = f"bump-explorer-{n:03d}.png"
                for _ in range(100):
                    if (tmp_path / name).exists() and (tmp_path / name).stat().st_size > 0:
                        break
                    await asyncio.sleep(0.1)
                await asyncio.sleep(0.3)
                with Image.open(tmp_path / name) as img:
                    assert img.format == "PNG" and img.size == tuple(await page.eval("trame.state.get('image_size')"))
                    saved = np.asarray(img.convert("RGB")).astype(np.int16)
                assert saved.shape == shown.shape and np.abs(saved - shown).mean() < 2.0
                assert name in await page.eval("document.querySelector('#notice').textContent")
            assert sorted(p.name for p in tmp_path.iterdir()) == ["bump-explorer-001.png", "bump-explorer-002.png"]
            assert page.errors == [], page.errors
    run(body())


def _big_png(path, size):
    """A file of ``size`` bytes that starts as a PNG (the server refuses it by its size before anything else)."""
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + bytes(size - 8))
    return str(path)


async def choose_file(page, selector, path):
    """Pick ``path`` in the file input ``selector`` (what the file dialog does)."""
    doc = await page.send("DOM.getDocument")
    node = await page.send("DOM.querySelector", {"nodeId": doc["root"]["nodeId"], "selector": selector})
    await page.send("DOM.setFileInputFiles", {"files": [path], "nodeId": node["nodeId"]})


def test_a_png_over_any_limit_is_refused_in_one_line_and_the_page_keeps_its_state(server, tmp_path):
    """Files of 5 MB (over the upload limit) and 9 MB (over the websocket message limit, which used to
    close the page's connection) picked in the page's file input: each gets the one-line notice, the
    technique picked before stays, and a slider moved after it still changes the CPU image."""
    from explorer.web.server import too_big

    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            await asyncio.sleep(1.0)
            await open_selector(page, "technique")
            await pick_listed(page, "technique", "emboss")
            await page.wait_for("Array.from(document.querySelectorAll('#readout div')).some("
                                "d => d.textContent === 'technique: emboss')", 30)
            for n, size in enumerate((5_000_000, 9_000_000)):
                await choose_file(page, "#upload", _big_png(tmp_path / f"big{n}.png", size))
                said = f"upload refused: {too_big(size)}"
                await page.wait_for(f"document.querySelector('#notice').textContent.trim() === {said!r}", 60)
                await mark_image(page)
                await click_slider(page, "azimuth", 0.2 + 0.5 * n)  # the page is alive: a slider still draws
                await image_changed(page)
                assert any(x == "technique: emboss" for x in await readout(page))
                if SHOTS:
                    await page.screenshot(os.path.join(SHOTS, f"upload-refused-{size // 1_000_000}MB.png"))
            assert page.errors == [], page.errors
    run(body())


def test_45_bare_posts_leave_a_real_page_working(server):
    """A script posting to the launcher 45 times (body ``x``, no page loaded) gets no place; a student's
    page opened right after loads and draws as usual."""
    import aiohttp

    async def body():
        async with aiohttp.ClientSession() as http:
            async def bare():
                async with http.post(server + "paraview/", data=b"x") as r:
                    return r.status, await r.text()
            answers = await asyncio.gather(*[bare() for _ in range(45)])
        assert {status for status, _ in answers} == {403}, answers[:3]
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            assert "class is full" not in await page.eval("document.body.textContent")
            before = (await readout(page))[0]
            r = await page.rect("#cpu-image")
            await page.click(r["x"] + 0.45 * r["width"], r["y"] + 0.55 * r["height"])
            await page.wait_for(f"document.querySelector('#readout div').textContent !== {before!r}", 30)
            assert page.errors == [], page.errors
    run(body())
