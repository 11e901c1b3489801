"""``bump-explorer bench app``: time from a user's change to both viewports redrawn.

Builds the explorer window off screen (default 1200x600, a 512x512 CPU image),
then for each kind of change drives the input the way VTK delivers it (a slider's
value and ``EndInteractionEvent``; a mouse move with the button down in the 3D view,
one step of an orbit; a wheel step; the technique and surface selectors) and times
until the window has been redrawn and the GPU has finished (``WaitForCompletion``).
The orbit and zoom rows include the CPU image following the camera in the same
frame (see :mod:`explorer.app.events`): first as the app runs (a coarser preview
while the camera moves when the full picture costs more than VTK's frame leaves it,
see :mod:`explorer.app.preview`), then with the full picture at every step. Beside
it: the time VTK alone takes to redraw the same window with nothing changed, and
where the update's time went (the CPU renderer's shading, the copy into the image
buffer, the rest: VTK's redraw and the 3D layers), and the CPU side of the step (the
window's update without the redraws it asks for) against the rest of it (VTK's drawing
of that change, dearer than an unchanged redraw: a new texture, a moved slider, new
text): the reason the "everything live" issue gives for its 2x rule, read directly.
Medians of ``--repeats`` runs after one warm-up change each. A benchmark prints
figures; it asserts nothing.
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import time

import numpy as np

from ..options import window_size

GOAL_MS = 33.0
MSAA_CHOICES = (0, 2, 4, 8)  # what OpenGL multisampled framebuffers offer; VTK takes any int silently


def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--window-size", type=window_size, default=(1200, 600), metavar="WxH",
                   help="window size, 200x150 to 8192x8192 (default 1200x600)")
    p.add_argument("--size", type=int, default=512, metavar="N", help="CPU image size N x N (default 512)")
    p.add_argument("--repeats", type=int, default=15, metavar="N", help="timed changes per kind (default 15)")
    p.add_argument("--msaa", type=int, default=0, choices=MSAA_CHOICES, metavar="N",
                   help="multisamples: 0 (default, anti-aliasing off), 2, 4 or 8")
    p.add_argument("--technique", default="blinn", help="technique shown while timing (default blinn)")
    p.add_argument("--surface", default="sphere", help="surface (default sphere)")


def _gl_renderer(render_window) -> str:
    try:
        caps = render_window.ReportCapabilities() or ""
    except Exception:  # noqa: BLE001 - only for the report line
        return "unknown OpenGL renderer"
    m = re.search(r"OpenGL renderer string:\s*(.+)", caps)
    return m.group(1).strip() if m else "unknown OpenGL renderer"


def run(args: argparse.Namespace) -> int:
    from ..app.window import prepare_offscreen

    prepare_offscreen()
    from ..app import driver
    from ..app.state import AppState, app_scene
    from ..app.window import Explorer
    from ..scene import TECHNIQUE_NAMES

    w, h = args.window_size
    if not (16 <= args.size <= 4096):
        raise ValueError(f"--size must be in 16..4096, got {args.size}")
    if args.repeats < 1:
        raise ValueError("--repeats must be at least 1")
    if args.technique not in TECHNIQUE_NAMES:
        raise ValueError(f"unknown technique {args.technique!r}; choose one of {', '.join(TECHNIQUE_NAMES)}")
    state = AppState(scene=app_scene(surface=args.surface, technique=args.technique, size=(args.size, args.size)))
    ex = Explorer(state, window_size=(w, h), off_screen=True, msaa=args.msaa)
    rw = ex.render_window

    # where the time goes: wrap the CPU renderer, the buffer copy, and the window's update less the redraws it
    # asks for (the CPU side of a step; the rest of the step is VTK's drawing)
    spent = {"shade": 0.0, "upload": 0.0, "update": 0.0, "drawn": 0.0}

    def timed(fn, key):
        def inner(*a, **k):
            t = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                spent[key] += time.perf_counter() - t

        return inner

    ex.renderer.render = timed(ex.renderer.render, "shade")
    ex.image_view.show = timed(ex.image_view.show, "upload")
    ex.apply = timed(ex.apply, "update")
    ex.render = timed(ex.render, "drawn")

    def finish():
        rw.WaitForCompletion()

    def measure(change, n, warm=1, record=None):
        for i in range(warm):
            change(-i)  # warm-up (first use of each value, caches)
        finish()
        total, parts, bare_here = [], [], []
        for i in range(1, n + 1):
            for k in spent:
                spent[k] = 0.0
            t = time.perf_counter()
            change(i)
            finish()
            total.append(time.perf_counter() - t)
            cpu = spent["update"] - spent["drawn"]
            parts.append((spent["shade"], spent["upload"], cpu / max(total[-1] - cpu, 1e-9)))
            if record is not None:
                record.append(ex.preview_factor)
            bare_here.append(bare_redraw())  # the same window redrawn unchanged, right after: this row's yardstick
        bare.extend(bare_here)
        return (np.median(total) * 1e3, np.median([p[0] for p in parts]) * 1e3, np.median([p[1] for p in parts]) * 1e3,
                np.median(bare_here) * 1e3, float(np.median([p[2] for p in parts])))

    def bare_redraw() -> float:
        kept = list(ex.preview.vtk_frames)  # a frame of no change is not what a drag's previews are budgeted on
        t = time.perf_counter()
        rw.Render()
        finish()
        dt = time.perf_counter() - t
        ex.preview.vtk_frames.clear()
        ex.preview.vtk_frames.extend(kept)
        return dt

    for _ in range(3):
        rw.Render()
    finish()
    bare = [bare_redraw() for _ in range(max(args.repeats, 10))]

    lo, hi = ex.state.amplitude_range
    rasters_before = ex.renderer.memo.computed["raster"]
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    cx, cy = (vx0 + vx1) / 2, (vy0 + vy1) / 2

    def orbit(i):  # one mouse move of a drag that goes back and forth
        driver.mouse(ex, cx + 12 * ((i % 8) - 4), cy + 3 * ((i % 4) - 2), "MouseMoveEvent")

    def start_orbit():
        driver.mouse(ex, cx, cy, "MouseMoveEvent")
        driver.mouse(ex, cx, cy, "LeftButtonPressEvent")

    surfaces = [n for n in ("torus", "sphere") if n != args.surface] + [args.surface]
    others = [t for t in TECHNIQUE_NAMES if t != "displacement"]
    kinds = [
        ("light azimuth slider", lambda i: driver.set_slider(ex, "azimuth", -170.0 + (i * 37) % 340)),
        ("light elevation slider", lambda i: driver.set_slider(ex, "elevation", 10.0 + (i * 13) % 70)),
        ("amplitude slider", lambda i: driver.set_slider(ex, "amplitude", lo + (hi - lo) * (0.1 + 0.8 * ((i * 7) % 10) / 10))),
        ("probe moved (image click)", lambda i: driver.click_image_pixel(
            ex, args.size * (0.35 + 0.3 * ((i * 3) % 7) / 7), args.size * (0.35 + 0.3 * ((i * 5) % 7) / 7))),
    ]
    rows = [(name, *measure(change, args.repeats)) for name, change in kinds]
    rasters = ex.renderer.memo.computed["raster"] - rasters_before
    ex.input.throttle = False  # time every step of the drag with the CPU image following it
    previews = []  # the preview factor of each timed camera step (1: the full picture)

    def camera_rows(full: bool) -> None:
        ex.preview.enabled = not full
        what = ", full picture" if full else ""
        driver.press_key(ex, "Home")  # both passes from the preset view (the zoom row ends closer)
        start_orbit()
        rows.append((f"orbit step (3D drag){what}", *measure(orbit, args.repeats, record=previews)))
        driver.mouse(ex, cx, cy, "LeftButtonReleaseEvent")
        # out for the warm-up, then in at every timed step: each step a camera never rendered before
        rows.append((f"wheel zoom step{what}", *measure(lambda i: driver.wheel(ex, cx, cy, forward=i > 0),
                                                        args.repeats, warm=args.repeats // 2 + 1, record=previews)))
        ex.input.end_zoom()  # the pause after the last wheel step: the full picture comes back

    camera_rows(full=False)
    preview_factors = list(previews)
    camera_rows(full=True)
    ex.preview.enabled = True
    ex.input.throttle = True
    rows.append(("technique switch", *measure(
        lambda i: driver.set_slider(ex, "technique", others[i % len(others)]), args.repeats, warm=len(others))))
    rows.append(("surface switch", *measure(
        lambda i: driver.set_slider(ex, "surface", surfaces[i % len(surfaces)]), args.repeats, warm=len(surfaces))))
    errors = list(ex.errors)
    gl = _gl_renderer(rw)
    ex.close()

    aa = "anti-aliasing off (multi_samples=0)" if args.msaa == 0 else f"multisampling on (multi_samples={args.msaa})"
    cores = os.cpu_count() or 0
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"bench app: window {w}x{h}, CPU image {args.size}x{args.size} ({args.surface}, {state.scene.height}, {args.technique}), {aa}")
    print(f"  OpenGL: {gl}; {cores} cores, load average {load:.1f} at the end; Python {platform.python_version()}")
    bare_ms = float(np.median(bare) * 1e3)
    print(f"  {'change':<36} {'median':>9}  {'vs bare':>7}  {'CPU shading':>11}  {'image copy':>10}  {'VTK and 3D':>10}"
          f"  {'CPU/VTK':>7}")
    print(f"  {'VTK redraw, nothing changed (all)':<36} {bare_ms:7.1f} ms  {1.0:6.2f}x  {'':>11}  {'':>10}  "
          f"{bare_ms:7.1f} ms")
    for name, total, shade, upload, bare_row, cpu_vtk in rows:
        rest = max(0.0, total - shade - upload)
        print(f"  {name:<36} {total:7.1f} ms  {total / bare_row:6.2f}x  {shade:8.1f} ms  {upload:7.1f} ms  "
              f"{rest:7.1f} ms  {cpu_vtk:6.2f}x")
    print("  (vs bare: against the unchanged redraw timed right after each step of the row; CPU/VTK: the window's "
          "update without the redraws it asks for, against the rest of the same step, VTK's drawing of that change; "
          "medians)")
    budget = ex.preview.budget()
    shown = ", ".join(f"{preview_factors.count(k)} at {f'1/{k}' if k > 1 else 'full'} size"
                      for k in sorted(set(preview_factors)))
    extra = float(np.median(ex.preview.step_extras)) * 1e3 if ex.preview.step_extras else 0.0
    print(f"  camera steps: first as the app runs (of {len(preview_factors)} timed steps, {shown}: a preview when a "
          f"full re-render costs more than VTK's frame leaves it, {ex.preview.full_cost * 1e3:.1f} against "
          f"{(budget or 0) * 1e3:.1f} ms at the end: VTK's frames less the steps' other CPU work, {extra:.1f} ms), "
          "then always the full picture")
    worst = max(r[1] for r in rows[:3])
    verdict = "met" if worst <= GOAL_MS else "NOT met"
    print(f"  goal <= {GOAL_MS:.0f} ms per slider update: {verdict} (slowest slider {worst:.1f} ms, of which "
          f"{rows[[r[1] for r in rows].index(worst)][2]:.1f} ms is the CPU renderer)")
    over = [r[0] for r in rows if (r[1] > 2 * r[4] or r[1] > GOAL_MS) and "full picture" not in r[0]]
    print(f"  goal every row <= 2x the bare redraw and <= {GOAL_MS:.0f} ms (the app as it "
          "runs; the full-picture rows for comparison): " + ("met" if not over else "NOT met by " + ", ".join(over)))
    dearest = max((r for r in rows if "full picture" not in r[0]), key=lambda r: r[5])
    print("  the same goal read as its reason, the CPU side of every step costing no more than VTK's drawing of it: "
          + ("met" if dearest[5] <= 1.0 else "NOT met") + f" (dearest {dearest[0]}, {dearest[5]:.2f}x)")
    print(f"  rasterizations during the light and amplitude changes: {rasters} (the light never re-rasterizes)")
    if load > 0.75 * cores:
        print(f"  note: other processes were busy (load {load:.1f} on {cores} cores); the times are inflated, the ratios less so")
    if errors:
        print(f"  errors in callbacks: {len(errors)}; first: {errors[0]}")
        return 1
    return 0
