"""A small Chrome DevTools Protocol client for the browser tests, over aiohttp's websocket.

Why not an automation library: Debian's ``chromium`` speaks the DevTools protocol itself,
and aiohttp (already installed with trame) speaks websockets, so ~150 lines drive the
system browser with nothing more to install or download. It starts ``chromium
--headless`` with its own profile folder, opens pages in separate browser contexts
(``Target.createBrowserContext``: no shared cookies or storage), and records console
errors, uncaught exceptions and failed loads per page. WebGL (vtk.js) runs on
SwiftShader (``--use-angle=swiftshader --enable-unsafe-swiftshader``).
"""
import asyncio
import base64
import itertools
import json
import re
import shutil
import subprocess
import tempfile

import aiohttp


class Browser:
    """Headless chromium, as an async context manager; :meth:`new_page` opens a page in a fresh context.

    Parameters
    ----------
    executable : str
    size : (int, int)
        The pages' viewport in CSS pixels.
    """

    def __init__(self, executable="chromium", size=(1280, 800)):
        self.executable = executable
        self.size = size
        self._ids = itertools.count(1)
        self._pending = {}
        self._listeners = []

    async def __aenter__(self):
        self._dir = tempfile.mkdtemp(prefix="bump-cdp-")
        self.proc = subprocess.Popen(
            [self.executable, "--headless", "--no-sandbox", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--remote-debugging-port=0",
             f"--user-data-dir={self._dir}", "--no-first-run", "--hide-scrollbars", "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        url = await asyncio.get_running_loop().run_in_executor(None, self._read_url)
        self._http = aiohttp.ClientSession()
        self.ws = await self._http.ws_connect(url, max_msg_size=0)
        self._reader = asyncio.create_task(self._read())
        return self

    def _read_url(self):
        import threading

        for line in self.proc.stderr:
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                # keep reading what chromium writes, or its stderr pipe fills and it stops
                threading.Thread(target=lambda: [None for _ in self.proc.stderr], daemon=True).start()
                return m.group(1)
        raise RuntimeError("chromium did not start")

    async def __aexit__(self, *exc):
        try:  # a browser closed from inside reaps its own helper processes
            await asyncio.wait_for(self.send("Browser.close"), 5)
        except Exception:  # noqa: BLE001 - already gone
            pass
        self._reader.cancel()
        await self.ws.close()
        await self._http.close()
        self.proc.terminate()
        try:
            self.proc.wait(10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        shutil.rmtree(self._dir, ignore_errors=True)

    async def _read(self):
        async for msg in self.ws:
            data = json.loads(msg.data)
            if "id" in data:
                fut = self._pending.pop(data["id"], None)
                if fut and not fut.done():
                    if "error" in data:
                        fut.set_exception(RuntimeError(str(data["error"])))
                    else:
                        fut.set_result(data.get("result", {}))
            else:
                for fn in list(self._listeners):
                    fn(data)

    async def send(self, method, params=None, session=None):
        i = next(self._ids)
        fut = asyncio.get_running_loop().create_future()
        self._pending[i] = fut
        msg = {"id": i, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        await self.ws.send_str(json.dumps(msg))
        return await asyncio.wait_for(fut, 30)

    async def new_page(self):
        ctx = (await self.send("Target.createBrowserContext"))["browserContextId"]
        target = (await self.send("Target.createTarget", {"url": "about:blank", "browserContextId": ctx}))["targetId"]
        sid = (await self.send("Target.attachToTarget", {"targetId": target, "flatten": True}))["sessionId"]
        page = Page(self, sid)
        page.context = ctx
        self._listeners.append(page._on_event)
        for m in ("Runtime.enable", "Log.enable", "Page.enable"):
            await page.send(m)
        await page.send("Emulation.setDeviceMetricsOverride", {"width": self.size[0], "height": self.size[1],
                                                               "deviceScaleFactor": 1, "mobile": False})
        return page


class Page:
    """One page (tab) of its own browser context; ``errors`` collects console errors, exceptions, failed loads."""

    def __init__(self, browser, session):
        self.browser = browser
        self.session = session
        self.errors = []
        self.console = []
        self._load = asyncio.Event()

    def _on_event(self, data):
        if data.get("sessionId") != self.session:
            return
        m, p = data["method"], data.get("params", {})
        if m == "Runtime.consoleAPICalled":
            text = " ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", []))
            self.console.append((p["type"], text))
            if p["type"] in ("error", "assert"):
                self.errors.append(f"console.{p['type']}: {text}")
        elif m == "Runtime.exceptionThrown":
            d = p["exceptionDetails"]
            self.errors.append(f"exception: {d.get('exception', {}).get('description', d.get('text'))}")
        elif m == "Log.entryAdded" and p["entry"]["level"] == "error":
            self.errors.append(f"log: {p['entry']['text']} {p['entry'].get('url', '')}")
        elif m == "Page.loadEventFired":
            self._load.set()

    async def send(self, method, params=None):
        return await self.browser.send(method, params, self.session)

    async def goto(self, url):
        self._load.clear()
        await self.send("Page.navigate", {"url": url})
        await asyncio.wait_for(self._load.wait(), 30)

    async def eval(self, expression):
        r = await self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True, "awaitPromise": True})
        if "exceptionDetails" in r:
            raise RuntimeError(r["exceptionDetails"].get("exception", {}).get("description", str(r["exceptionDetails"])))
        return r["result"].get("value")

    async def wait_for(self, expression, timeout=30.0, interval=0.05):
        t = asyncio.get_running_loop().time() + timeout
        while True:
            v = await self.eval(expression)
            if v:
                return v
            if asyncio.get_running_loop().time() > t:
                raise TimeoutError(f"timed out waiting for {expression}")
            await asyncio.sleep(interval)

    async def click(self, x, y):
        for kind in ("mousePressed", "mouseReleased"):
            await self.send("Input.dispatchMouseEvent", {"type": kind, "x": x, "y": y, "button": "left", "clickCount": 1})

    async def drag(self, start, end, steps=8, release=True):
        """Press at ``start``, move with the left button held in ``steps`` to ``end``, release (unless not)."""
        (x0, y0), (x1, y1) = start, end
        await self.send("Input.dispatchMouseEvent", {"type": "mousePressed", "x": x0, "y": y0, "button": "left",
                                                     "buttons": 1, "clickCount": 1})
        for k in range(1, steps + 1):
            x, y = x0 + (x1 - x0) * k / steps, y0 + (y1 - y0) * k / steps
            await self.send("Input.dispatchMouseEvent", {"type": "mouseMoved", "x": x, "y": y, "button": "left",
                                                         "buttons": 1})
            await asyncio.sleep(0.03)
        if release:
            await self.release(x1, y1)

    async def release(self, x, y):
        await self.send("Input.dispatchMouseEvent", {"type": "mouseReleased", "x": x, "y": y, "button": "left",
                                                     "buttons": 0, "clickCount": 1})

    async def screenshot(self, path=None, clip=None) -> bytes:
        """The page (or the ``clip`` rectangle {x, y, width, height}) as PNG bytes, also written to ``path``."""
        params = {"format": "png"}
        if clip is not None:
            params["clip"] = {**clip, "scale": 1}
        r = await self.send("Page.captureScreenshot", params)
        data = base64.b64decode(r["data"])
        if path is not None:
            with open(path, "wb") as f:
                f.write(data)
        return data

    async def allow_downloads(self, folder):
        """Save this page's downloads into ``folder`` (its browser context's setting)."""
        await self.browser.send("Browser.setDownloadBehavior", {"behavior": "allow", "downloadPath": str(folder),
                                                                "browserContextId": self.context})

    async def key(self, key, code=None, vk=None):
        """Press and release a key with a text (``s``, ``r``...), as a keyboard does."""
        code = code or f"Key{key.upper()}"
        vk = vk or ord(key.upper())
        await self.send("Input.dispatchKeyEvent", {"type": "keyDown", "key": key, "text": key, "code": code,
                                                   "windowsVirtualKeyCode": vk})
        await self.send("Input.dispatchKeyEvent", {"type": "keyUp", "key": key, "code": code,
                                                   "windowsVirtualKeyCode": vk})

    async def rect(self, selector):
        """The bounding box {x, y, width, height} of the first element matching ``selector``."""
        return await self.eval(f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
                               ".getBoundingClientRect(); return {x: r.x, y: r.y, width: r.width, height: r.height}; })()")


LOADED = ("document.querySelector('#cpu-image') && document.querySelector('#cpu-image').src.startsWith('data:')"
          " && document.querySelectorAll('#readout div').length > 3 && document.querySelector('canvas') !== null")
"""The explorer's page has loaded: its CPU image, its readout and vtk.js's canvas are there."""


async def open_page(browser, url, settle: float = 0.0):
    """A new page of ``browser`` at the explorer's ``url``, once it has loaded (:data:`LOADED`), then
    ``settle`` seconds more (vtk.js fetches the scene's arrays, then draws)."""
    page = await browser.new_page()
    await page.goto(url)
    await page.wait_for(LOADED, 60)
    if settle:
        await asyncio.sleep(settle)
    return page


def pixels(png: bytes):
    """An encoded picture's RGB pixels as an (H, W, 3) int16 array (differences do not wrap)."""
    import io

    import numpy as np
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(np.int16)
