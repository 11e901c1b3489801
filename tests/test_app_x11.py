"""The real window under an X server (Xvfb), driven with xdotool as a teacher would use it.

Skipped cleanly where ``Xvfb`` or ``xdotool`` is not installed (``.ci/run`` installs them
from Debian packages when it can). Each test starts its own Xvfb on a free display and
runs the app in a subprocess with VTK's X window (the EGL default of the other tiers
is unset there).
"""

import json
import os
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("vtk")

if not (shutil.which("Xvfb") and shutil.which("xdotool")):
    pytest.skip("the X tier needs Xvfb and xdotool (apt-get install xvfb xdotool)", allow_module_level=True)

PROBE = Path(__file__).parent / "x11" / "window_probe.py"
ROOT = Path(__file__).parent.parent


@pytest.fixture
def display():
    n = next(d for d in range(171, 260) if not Path(f"/tmp/.X11-unix/X{d}").exists() and not Path(f"/tmp/.X{d}-lock").exists())
    server = subprocess.Popen(["Xvfb", f":{n}", "-screen", "0", "1600x1000x24", "-nolisten", "tcp"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 10
    while not Path(f"/tmp/.X11-unix/X{n}").exists():
        if server.poll() is not None or time.time() > deadline:
            server.kill()
            pytest.skip("Xvfb did not start")
        time.sleep(0.05)
    yield f":{n}"
    server.terminate()
    server.wait(timeout=5)


def app_env(display):
    env = dict(os.environ, DISPLAY=display, MPLBACKEND="Agg")
    env.pop("VTK_DEFAULT_OPENGL_WINDOW", None)
    env["PYTHONPATH"] = str(ROOT) + os.pathsep + env.get("PYTHONPATH", "")
    return env


def xdo(display, *args, check=True, timeout=20):
    return subprocess.run(["xdotool", *args], env=dict(os.environ, DISPLAY=display), capture_output=True, text=True,
                          timeout=timeout, check=check).stdout.strip()


def window_id(display, proc, timeout=60):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if proc.poll() is not None:
            raise AssertionError(f"the app exited early: {proc.stderr.read() if proc.stderr else ''}")
        out = xdo(display, "search", "--onlyvisible", "--name", "^bump-explorer", check=False)
        if out:
            time.sleep(0.5)  # first frame drawn
            return out.splitlines()[0]
        time.sleep(0.2)
    raise AssertionError("no bump-explorer window appeared")


def launch(display, args, cwd):
    return subprocess.Popen([sys.executable, *args], cwd=cwd, env=app_env(display), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)


def stop(proc):
    if proc.poll() is None:
        proc.kill()
    proc.wait(timeout=5)


CLI = ["-c", "import sys; from explorer.cli import main; sys.exit(main())"]


def test_q_quits_within_two_seconds(display, tmp_path):
    proc = launch(display, CLI, tmp_path)
    try:
        wid = window_id(display, proc)
        xdo(display, "mousemove", "--window", wid, "300", "300")
        t = time.time()
        xdo(display, "key", "--window", wid, "q")
        proc.wait(timeout=2.0)
        assert time.time() - t < 2.0 and proc.returncode == 0
    finally:
        stop(proc)


def test_s_writes_a_png(display, tmp_path):
    proc = launch(display, CLI, tmp_path)
    try:
        wid = window_id(display, proc)
        xdo(display, "key", "--window", wid, "s")
        deadline = time.time() + 10
        while not list(tmp_path.glob("bump-explorer-*.png")) and time.time() < deadline:
            time.sleep(0.1)
        shots = list(tmp_path.glob("bump-explorer-*.png"))
        assert len(shots) == 1 and shots[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        xdo(display, "key", "--window", wid, "Escape")
        proc.wait(timeout=5)
    finally:
        stop(proc)


def run_probe(display, tmp_path, args, drive):
    proc = launch(display, [str(PROBE), *args], tmp_path)
    try:
        ready = json.loads(proc.stdout.readline())
        wid = window_id(display, proc)
        drive(wid, ready)
        xdo(display, "key", "--window", wid, "q")
        out, err = proc.communicate(timeout=30)
        final = json.loads(out.strip().splitlines()[-1])
        assert final["quit"] and final["errors"] == [], err
        return ready, final
    finally:
        stop(proc)


def test_dragging_the_amplitude_slider_to_its_maximum_keeps_every_arrow_in_the_3d_view(display, tmp_path):
    def drive(wid, ready):
        h = ready["size"][1]
        (kx, ky), (fx, _) = ready["knob"], ready["far"]
        xdo(display, "mousemove", "--window", wid, str(int(kx)), str(int(h - ky)))
        xdo(display, "mousedown", "1")
        for t in (0.25, 0.5, 0.75, 1.0):
            xdo(display, "mousemove", "--window", wid, str(int(kx + t * (fx + 40 - kx))), str(int(h - ky)))
            time.sleep(0.2)
        xdo(display, "mouseup", "1")
        time.sleep(0.5)

    ready, final = run_probe(display, tmp_path, ["explore", "1280x680"], drive)
    assert final["amplitude"] == pytest.approx(final["max"], rel=1e-6)
    vx0, vy0, vx1, vy1 = final["scene_view"]
    boxes = final["glyph_boxes"]
    assert {"N", "D", "N'"} <= set(boxes)
    for name, (x0, y0, x1, y1) in boxes.items():
        assert vx0 - 0.5 <= x0 and x1 <= vx1 + 0.5 and vy0 - 0.5 <= y0 and y1 <= vy1 + 0.5, (name, boxes[name])


def test_p_shows_point_sampling_and_a_pan_keeps_the_arrows_readable_and_their_labels_off_them(display, tmp_path):
    def drive(wid, ready):
        xdo(display, "key", "--window", wid, "P")
        w, h = ready["size"]
        x, y = int(0.19 * w), int(0.37 * h)  # inside the 3D view, in X's pixels (y down)
        xdo(display, "mousemove", "--window", wid, str(x), str(y))
        xdo(display, "mousedown", "2")
        for t in range(1, 9):
            xdo(display, "mousemove", "--window", wid, str(x + 12 * t), str(y))
            time.sleep(0.15)
        xdo(display, "mouseup", "2")
        time.sleep(1.0)

    ready, final = run_probe(display, tmp_path, ["explore", "1280x680"], drive)
    assert final["mip"] is False  # P: the raw point sampling
    assert final["glyph_scale"] < 1  # the pan took the arrows to the edge...
    assert final["glyph_scale"] > 0.3 or any("out of view" in t for t in final["legend"])  # ...not to a few pixels
    assert final["label_arrow_hits"] == []


def test_lesson_steps_set_the_scene_their_captions_describe(display, tmp_path):
    def drive(wid, ready):
        for _ in range(4):
            xdo(display, "key", "--window", wid, "n")
            time.sleep(0.8)

    ready, final = run_probe(display, tmp_path, ["lesson", "new-normal", "1400x860"], drive)
    assert "[5/5 mistake-error]" in final["caption"] and "|Ou x Ov| = 1" in final["caption"]
    assert final["mistake"] and final["error_map"]


def test_lesson_caption_text_is_at_least_as_tall_as_the_slider_labels(display, tmp_path):
    ready, final = run_probe(display, tmp_path, ["lesson", "emboss", "1400x860"], lambda wid, ready: time.sleep(0.3))
    assert ready["size"] == [1400, 860]
    assert final["caption_font"] >= final["slider_font"]
    assert final["caption_heights"] and min(final["caption_heights"]) >= 0.9 * max(final["slider_heights"])


def test_a_wheel_zoom_shows_previews_then_the_full_picture_after_its_pause(display, tmp_path):
    """In the event loop: wheel steps over the 3D view show previews (the full picture made out to cost a
    second); 0.3 s after the last one the window's timer brings the full picture back with no other input."""
    def drive(wid, ready):
        w, h = ready["size"]
        xdo(display, "mousemove", "--window", wid, str(w // 5), str(h // 3))
        for _ in range(3):
            xdo(display, "click", "4")
            time.sleep(0.05)
        time.sleep(1.5)  # the pause, and the full re-render after it

    ready, final = run_probe(display, tmp_path, ["previews", "1280x680"], drive)
    full = final["scene_size"]
    sizes = final["picture_sizes"]
    assert any(s[0] < full[0] for s in sizes), sizes  # previews while zooming
    assert sizes[-1] == full, sizes  # then the full picture, from the timer alone


def test_a_first_run_opens_the_window_before_its_compile_ends(display, tmp_path):
    """With numba's cache empty the first picture waits for the renderer's compile (20 s here): the
    window is on screen before that, saying so, and the picture follows in the same window."""
    env = dict(app_env(display), NUMBA_CACHE_DIR=str(tmp_path / "numba-cache"))
    t0 = time.time()
    proc = subprocess.Popen([sys.executable, str(PROBE), "first", "1200x640"], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ready = json.loads(proc.stdout.readline())
        assert ready["pending"]  # an empty cache is a first run: the picture is deferred
        wid = window_id(display, proc, timeout=60)
        shown_at = time.time()
        xdo(display, "key", "--window", wid, "q")  # handled once the picture is made
        out, err = proc.communicate(timeout=240)
        final = json.loads(out.strip().splitlines()[-1])
        assert final["quit"] and final["errors"] == [], err
        assert final["picture"] and not final["pending"]
        assert len(final["picture_at"]) == 1 and shown_at < final["picture_at"][0], (t0, shown_at, final["picture_at"])
    finally:
        stop(proc)


@pytest.fixture(params=["bare", "openbox"])
def desktop(request, display):
    """The display bare (no window manager), or under openbox (skipped where it is not installed)."""
    if request.param == "bare":
        yield display
        return
    if not shutil.which("openbox"):
        pytest.skip("the window-manager variant needs openbox (apt-get install openbox)")
    wm = subprocess.Popen(["openbox"], env=dict(os.environ, DISPLAY=display), stdout=subprocess.DEVNULL,
                          stderr=subprocess.DEVNULL)
    code = "from explorer.app.x11 import window_manager_running as r; print(r())"
    deadline = time.time() + 15
    while subprocess.run([sys.executable, "-c", code], env=app_env(display), capture_output=True,
                         text=True).stdout.strip() != "True":
        if wm.poll() is not None or time.time() > deadline:
            wm.kill()
            pytest.skip("openbox did not start")
        time.sleep(0.2)
    yield display
    wm.terminate()
    wm.wait(timeout=5)


def geometry(display, wid):
    out = xdo(display, "getwindowgeometry", "--shell", wid)
    g = dict(line.split("=", 1) for line in out.splitlines() if "=" in line)
    return int(g["WIDTH"]), int(g["HEIGHT"])


def test_f_twice_goes_full_screen_and_back_and_a_click_still_moves_the_probe(desktop, tmp_path):
    """``f`` fills the screen without crashing, a second ``f`` gives the window its size back, and the
    mouse still works: a click on the picture moves the probe to the (u, v) under it. Bare and under openbox."""
    seen = {}

    def drive(wid, ready):
        h = ready["size"][1]
        xdo(desktop, "mousemove", "--window", wid, "300", "300")
        xdo(desktop, "key", "--window", wid, "f")
        deadline = time.time() + 10
        while geometry(desktop, wid) != (1600, 1000) and time.time() < deadline:
            time.sleep(0.1)
        seen["full"] = geometry(desktop, wid)
        xdo(desktop, "key", "--window", wid, "f")
        deadline = time.time() + 10
        while geometry(desktop, wid) != tuple(ready["size"]) and time.time() < deadline:
            time.sleep(0.1)
        seen["back"] = geometry(desktop, wid)
        time.sleep(0.5)
        x, y = ready["click"]["display"]
        xdo(desktop, "mousemove", "--window", wid, str(int(round(x))), str(int(round(h - y))))
        xdo(desktop, "click", "1")
        time.sleep(1.0)

    ready, final = run_probe(desktop, tmp_path, ["explore", "1280x680"], drive)
    assert seen["full"] == (1600, 1000) and seen["back"] == (1280, 680), seen
    assert not final["fullscreen"] and final["window_size"] == [1280, 680] and final["layout_size"] == [1280, 680]
    assert ready["click"]["uv"] is not None and final["probe"] != ready["probe"]
    assert final["probe"] == pytest.approx(ready["click"]["uv"], abs=0.02)
