"""The page's two views show one camera, and vtk.js shades the surface smoothly: in chromium, as a student sees them.

The server runs as the command a teacher types (a subprocess on a free loopback port); each
page is a separate browser context (tests/web_cdp.py). vtk.js's camera is read from the page
(``trame.refs.scene3d.getCamera()``, the trame-vtk view's own method) through the DevTools
protocol. Checked: after a drag, Home and ``r`` put vtk.js's camera back on the server's (the
start scene's) and the 3D view looks as it did when the page loaded, labels over their
arrows, and ``o`` puts it on the next surface's preset; a following student's vtk.js camera follows the teacher's drag; the sphere in vtk.js
is shaded without facets. Skipped where chromium or the ``[web]`` extra is missing.
"""

import asyncio
import shutil

import numpy as np
import pytest

pytest.importorskip("trame")
pytest.importorskip("trame_vtk")
pytest.importorskip("trame_vuetify")
pytestmark = pytest.mark.skipif(shutil.which("chromium") is None,
                                reason="chromium not installed (apt-get install chromium)")

from explorer.render.context import scene_camera  # noqa: E402
from explorer.scene import Scene  # noqa: E402
from web_cdp import Browser  # noqa: E402

SIZE = 256
LOADED = ("document.querySelector('#cpu-image') && document.querySelector('#cpu-image').src.startsWith('data:')"
          " && document.querySelectorAll('#readout div').length > 3 && document.querySelector('canvas') !== null")
CAMERA = "(() => { const c = trame.refs.scene3d.getCamera(); return [c.position, c.focalPoint, c.viewUp]; })()"


@pytest.fixture(scope="module")
def server():
    from explorer.web.client import spawn_server, stop_server

    proc, base = spawn_server("--size", str(SIZE))
    try:
        yield base
    finally:
        stop_server(proc)


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 240))


def pixels(png: bytes) -> np.ndarray:
    import io

    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)


async def open_page(browser, url):
    page = await browser.new_page()
    await page.goto(url)
    await page.wait_for(LOADED, 60)
    await asyncio.sleep(1.5)  # vtk.js fetches the arrays, then draws
    return page


async def press(page, key, code, vk):
    for kind in ("keyDown", "keyUp"):
        await page.send("Input.dispatchKeyEvent", {"type": kind, "key": key, "code": code, "windowsVirtualKeyCode": vk})


async def turn(page):
    """Drag the 3D view a quarter of its width with the mouse, and let go; returns its rectangle."""
    r = await page.rect("canvas")
    await page.drag((r["x"] + 0.40 * r["width"], r["y"] + 0.55 * r["height"]),
                    (r["x"] + 0.70 * r["width"], r["y"] + 0.45 * r["height"]))
    await asyncio.sleep(1.5)
    return r


def at_eye(eye) -> str:
    """A page expression: vtk.js's camera is at ``eye``."""
    return (f"(() => {{ const c = trame.refs.scene3d.getCamera().position;"
            f" return Math.hypot(c[0] - {eye[0]}, c[1] - {eye[1]}, c[2] - {eye[2]}) < 1e-3; }})()")


def assert_camera(got, eye, target, up, tol=1e-3):
    e, t, u = (np.asarray(x, dtype=float) for x in got)
    assert np.allclose(e, eye, atol=tol) and np.allclose(t, target, atol=tol), (got, eye, target)
    d = (t - e) / np.linalg.norm(t - e)

    def across(v):  # a camera keeps only the part of its up orthogonal to where it looks
        v = np.asarray(v, dtype=float) - (np.asarray(v, dtype=float) @ d) * d
        return v / np.linalg.norm(v)

    assert np.allclose(across(u), across(up), atol=tol), (u, up)


@pytest.mark.parametrize("key", [("Home", "Home", 36), ("r", "KeyR", 82), ("o", "KeyO", 79)],
                         ids=["Home", "r", "o (the next surface's preset)"])
def test_after_a_drag_home_r_and_a_preset_put_vtk_js_on_the_servers_camera(server, key):
    from explorer.app.keymap import apply_key
    from explorer.app.state import AppState

    start = AppState(scene=Scene(size=(SIZE, SIZE)))
    home = scene_camera(start.scene)
    want = scene_camera(apply_key(start, "o").scene) if key[0] == "o" else home

    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            assert_camera(await page.eval(CAMERA), home.eye, home.target, home.up)
            r = await page.rect("canvas")
            loaded = pixels(await page.screenshot(clip=r))
            await turn(page)
            turned = await page.eval(CAMERA)
            assert not np.allclose(turned[0], home.eye, atol=0.1)  # the drag did turn vtk.js's camera
            dragged = pixels(await page.screenshot(clip=r))
            await press(page, *key)
            await page.wait_for(at_eye(want.eye), 30)
            assert_camera(await page.eval(CAMERA), want.eye, want.target, want.up)
            if key[0] != "o":
                await asyncio.sleep(1.0)
                back = pixels(await page.screenshot(clip=r))
                # the 3D view with its HTML labels is the one of the loaded page: the labels sit over their arrows
                off = np.abs(back - loaded).max(axis=-1) > 40
                assert off.mean() < 0.01, off.mean()
            assert (np.abs(dragged - loaded).max(axis=-1) > 40).mean() > 0.05  # the check can see a turned view
            assert page.errors == [], page.errors
    run(body())


def test_a_following_students_vtk_js_camera_follows_the_teachers_drag():
    from explorer.web.client import spawn_server, stop_server

    async def body(student_url, teacher_url):
        async with Browser(size=(1400, 1000)) as b:
            teacher = await open_page(b, teacher_url)
            student = await open_page(b, student_url)
            before = await student.eval(CAMERA)
            await turn(teacher)
            eye, target, up = await teacher.eval(CAMERA)
            assert not np.allclose(eye, before[0], atol=0.1)
            await student.wait_for(at_eye(eye), 30)
            assert_camera(await student.eval(CAMERA), eye, target, up)
            assert teacher.errors == [] and student.errors == []

    proc, base = spawn_server("--size", str(SIZE), "--follow")
    try:
        line = proc.stdout.readline()
        teacher_url = line.split("teacher opens ", 1)[1].split()[0]
        run(body(base, teacher_url))
    finally:
        stop_server(proc)


def test_vtk_js_shades_the_sphere_smoothly_without_facets(server):
    """Across the lit sphere, neighbouring pixels of the 3D view differ by a few levels at most: with
    the normals not reaching vtk.js, every facet was one flat shade, with steps between facets."""
    async def body():
        async with Browser(size=(1400, 1000)) as b:
            page = await open_page(b, server)
            await press(page, "g", "KeyG", 71)  # the arrows off: only the surface under the rows read
            await asyncio.sleep(1.5)
            r = await page.rect("canvas")
            shot = pixels(await page.screenshot(clip=r)).sum(axis=-1) / 3.0
            h, w = shot.shape
            background = shot[2, 2]
            steps = []
            for row in range(int(0.45 * h), int(0.8 * h), 6):
                line = shot[row]
                inside = np.flatnonzero(np.abs(line - background) > 20)
                if inside.size < 0.3 * w:
                    continue
                seg = line[inside[0] + 6: inside[-1] - 6]  # away from the silhouette's antialiasing
                steps.append(np.abs(np.diff(seg)).max())
            assert len(steps) > 5
            assert max(steps) <= 4, steps
            assert page.errors == [], page.errors
    run(body())
