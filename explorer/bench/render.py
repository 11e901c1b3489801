"""``bump-explorer bench render``: what every interaction costs the CPU image, against VTK's own frame.

First the same-machine peer (:mod:`explorer.bench.peer`): VTK's normal-mapped sphere
frame under the same OpenGL (Mesa's llvmpipe here), timed in the same run before and
after the table; every figure is printed in milliseconds and as a ratio to it (the
goals' worst figures also against the same frame drawn with one sample a pixel, as ours
is: the peer's multisampling makes it about four times dearer under llvmpipe). Then
the start-up of a one-shot render against ``import pyvista``, the rasterizer, and for
each image size and technique the median of ``--repeats`` full renders after

* a camera step (an orbit: re-rasterize and recompute every per-pixel input),
* a light step, an amplitude step (re-bakes the maps, re-displaces),
* a technique switch and a height-map switch (both choices cached once),

with the memory floor of the light step (copying its per-pixel inputs once), and
the goals of the "everything live" issue checked at 512^2.

Before the table it times the compiled rasterizer (:mod:`explorer.render.fast.raster_kernels`)
against the numpy reference at 512^2, and checks how it scales: with the image size
(128^2 .. 2048^2, default tessellation) and with the tessellation (24x12 .. 384x192
cells at 512^2, beside VTK's own frame of the same meshes, :func:`~explorer.bench.peer.mesh_frame_ms`),
on the sphere's default view; and its compile time (the first call in
a fresh process with an empty numba cache) and load time (with a warm one).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys

import numpy as np

from ..render.techniques import TECHNIQUES
from .interaction import median_ms as _median_ms

MEASURED = tuple(name for name, t in TECHNIQUES.items() if t.inputs)  # those that name what their re-shade reads



def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--sizes", default="512", help="comma-separated square image sizes (default 512, where the goals are)")
    p.add_argument("--techniques", default=",".join(MEASURED),
                   help="comma-separated techniques (default all that name their re-shade inputs)")
    p.add_argument("--repeats", type=int, default=7, help="runs per figure; the median is printed (default 7)")
    p.add_argument("--surface", default="sphere", help="surface (default sphere)")
    p.add_argument("--height", default="brick", help="height field (default brick)")


def reshade_inputs(ctx) -> list[np.ndarray]:
    """The per-pixel arrays the re-shade of ``ctx.scene.technique`` reads (for the memory floor)."""
    return TECHNIQUES[ctx.scene.technique].inputs(ctx)


def _cold_start() -> tuple[float, float]:
    code = (
        "import time;t=time.perf_counter();import explorer.render.fast.kernels as k;t1=time.perf_counter();"
        "from explorer.render import Renderer;from explorer.scene import Scene;"
        "r=Renderer();s=Scene(size=(64,64));r.context(s).raster;t2=time.perf_counter();r.render(s);"
        "t3=time.perf_counter();print(t1-t,t3-t2)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    return 1e3 * float(out[0]), 1e3 * float(out[1])


def _raster_first_call(cache_dir: str) -> float:
    """ms of the first compiled rasterization in a fresh process whose numba cache is ``cache_dir``."""
    import os

    code = (
        "import time;from explorer.surfaces import make_surface;from explorer.render.mesh import tessellate;"
        "from explorer.render.camera import preset_camera;from explorer.render.raster import rasterize;"
        "m=tessellate(make_surface('sphere'),96,48);c=preset_camera('default','sphere');"
        "t=time.perf_counter();rasterize(m,c,64,64);print(time.perf_counter()-t)"
    )
    env = dict(os.environ, NUMBA_CACHE_DIR=cache_dir)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout
    return 1e3 * float(out.split()[-1])


def raster_report(repeats: int) -> None:
    """Print the compiled rasterizer's compile time, its speed against the reference, and its scaling."""
    import tempfile

    import numba

    from ..render.camera import preset_camera
    from ..render.mesh import tessellate
    from ..render.raster import rasterize, rasterize_reference
    from ..render.fast.raster_kernels import PARALLEL_PIXELS, rasterize_fast
    from ..surfaces import make_surface

    with tempfile.TemporaryDirectory() as cache:
        compile_ms = _raster_first_call(cache)  # empty cache: compiles the serial kernels
        load_ms = _raster_first_call(cache)  # now cached
    print(f"compiled rasterizer: first call {compile_ms:.0f} ms with an empty numba cache (compile), "
          f"{load_ms:.0f} ms with a warm one (load); parallel kernels (from {PARALLEL_PIXELS} pixels) compile "
          "on first use")
    surface = make_surface("sphere")
    cam = preset_camera("default", "sphere")
    mesh = tessellate(surface, 96, 48)

    def compiled(m, n, parallel=None, cull=False, splits=None):
        """One rasterization of ``m`` at n x n; with ``splits`` (a list) each run appends its stage times."""
        px, py, pz = cam.project(m.positions, n, n)

        def run():
            stages = None if splits is None else {}
            rasterize_fast(px, py, pz, m.faces, n, n, False, parallel, cull_back=cull, stages=stages)
            if stages is not None:
                splits.append(stages)
        return run

    for parallel in (False, True):  # compile both outside the timings
        compiled(mesh, 64, parallel)()
    n = 512
    ref_ms = _median_ms(lambda: rasterize_reference(mesh, cam, n, n), max(1, repeats // 2))
    full_ms = _median_ms(lambda: rasterize(mesh, cam, n, n), repeats)
    serial_ms = _median_ms(compiled(mesh, n, False), repeats)
    par_ms = _median_ms(compiled(mesh, n, True), repeats)
    print(f"rasterize sphere 96x48 at {n}², medians ms: reference (numpy) {ref_ms:.1f}, compiled {full_ms:.2f} "
          f"(projection included; {ref_ms / full_ms:.0f}x), kernel alone {serial_ms:.2f} serial, {par_ms:.2f} on "
          f"{numba.get_num_threads()} threads")
    threads = numba.get_num_threads()
    print(f"scaling with the image (sphere 96x48): median ms serial and on {threads} threads, ns per pixel serial")
    for n in (128, 256, 512, 1024, 2048):
        ser = _median_ms(compiled(mesh, n, False), repeats)
        par = _median_ms(compiled(mesh, n, True), repeats)
        print(f"  {n:>5}² {n * n:>9} px {ser:>8.2f} {par:>8.2f} {1e6 * ser / (n * n):>6.1f}")
    print(f"scaling with the tessellation (512²): median ms serial and on {threads} threads, both windings "
          "(as for an open surface), then on the threads with the back faces culled (as the renderer and the "
          "3D view draw this closed sphere seen from outside); beside it VTK's frame of the same mesh and "
          "camera, culled, the camera turned every frame (`peer.mesh_frame_ms`); then each culled figure "
          "and VTK's as a multiple of its own at the coarsest grid; last the culled figure's stages, medians "
          "ms: the setup, which reads each triangle once before any pixel, the scan and the gather")
    from .peer import mesh_frame_ms

    rows = []
    for nu, nv in ((24, 12), (48, 24), (96, 48), (192, 96), (384, 192)):
        m = tessellate(surface, nu, nv)
        ser = _median_ms(compiled(m, 512, False), repeats)
        par = _median_ms(compiled(m, 512, True), repeats)
        splits = []
        cull = _median_ms(compiled(m, 512, True, True, splits), repeats)
        stage = {k: 1e3 * statistics.median(s[k] for s in splits) for k in ("setup", "scan", "gather")}
        vtk_ms = mesh_frame_ms(m.positions, m.faces, cam, 512, max(repeats, 9))
        rows.append((len(m.faces), cull, vtk_ms, stage["setup"]))
        print(f"  {nu:>4}x{nv:<4} {len(m.faces):>7} triangles {ser:>8.2f} {par:>8.2f} {cull:>8.2f}   VTK "
              f"{vtk_ms:>6.2f}   grown {cull / rows[0][1]:4.1f}x, VTK's {vtk_ms / rows[0][2]:4.1f}x   setup "
              f"{stage['setup']:5.2f} scan {stage['scan']:5.2f} gather {stage['gather']:5.2f}")
    print(flatness_line(rows))


def flatness_line(rows) -> str:
    """The verdict on "flat in triangle count" from (triangles, culled ms, VTK ms, setup ms) rows, coarsest first.

    The floor is what the finest grid would cost if only its setup grew: the coarsest grid's whole
    rasterization plus the setup's growth. A rasterizer that reads each triangle once pays at least that.
    Flat is taken as within 10 % of the coarsest grid's figure (the issue sets no tolerance).
    """
    (n0, cull0, vtk0, setup0), (n1, cull1, vtk1, setup1) = rows[0], rows[-1]
    floor = (cull0 + setup1 - setup0) / cull0
    return (f"flat in triangle count, culled, {n0} to {n1} triangles: grown {cull1 / cull0:.1f}x (VTK's "
            f"{vtk1 / vtk0:.1f}x); the setup alone grew from {setup0:.2f} to {setup1:.2f} ms, so with a scan "
            f"and a gather no dearer than at {n0} triangles it would still have grown {floor:.2f}x: "
            + ("flat within 10 %" if cull1 <= 1.1 * cull0 else "not flat"))


GOALS = {"camera": 0.5, "light": 0.25, "amplitude": 0.5, "technique": 1.0, "height": 1.0}  # x the peer frame
GOAL_AMPLITUDE_DISPLACEMENT = 1.0  # it re-displaces and re-rasterizes
GOAL_FLOOR = 3.0  # blinn's light change within 3x its memory floor


def run(args: argparse.Namespace) -> int:
    import os

    from ..memo import Memo
    from ..options import UsageError
    from ..render import Renderer
    from ..scene import Scene
    from .interaction import INTERACTIONS, interaction_costs, startup_seconds
    from .peer import PEER_MULTI_SAMPLES, peer_frame, peer_frame_ms

    try:
        sizes = [int(x) for x in args.sizes.split(",")]
    except ValueError:
        raise UsageError(f"--sizes must be comma-separated integers, got {args.sizes!r}") from None
    techniques = args.techniques.split(",")
    for t in techniques:
        if t not in MEASURED:
            why = "names no re-shade inputs" if t in TECHNIQUES else "is unknown"
            raise UsageError(f"technique {t!r} {why}; choose from {', '.join(MEASURED)}")
    if args.repeats < 1:
        raise UsageError("--repeats must be at least 1")

    print(f"machine: {os.cpu_count()} cores, load average {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    (peer_before, drawn), single_before = peer_frame(512), peer_frame_ms(512, multi_samples=0)
    print(f"peer: VTK's normal-mapped UV sphere (128x64 quads, 2048x1024 normal texture), 512x512, light moved: "
          f"{peer_before:.1f} ms a frame (median of 30), multisampled ({PEER_MULTI_SAMPLES} samples a pixel asked, "
          f"PyVista's default; {drawn} drawn); {single_before:.1f} ms with one sample, as our image and the app's "
          "window are drawn")
    import_ms, first_ms = _cold_start()
    ours, pyvista = startup_seconds()
    print(f"start-up: `render --size 256` {ours:.2f} s, `python -c 'import pyvista'` {pyvista:.2f} s: "
          f"{ours / pyvista:.2f}x (goal <= 1.5x); numba import {import_ms:.0f} ms and first compiled render "
          f"{first_ms:.0f} ms in a process that renders many frames")
    raster_report(args.repeats)
    print(f"\ninteraction costs, {args.surface}, {args.height}: a full render after each change on a warm cache, "
          f"medians of {args.repeats}, ms (x the peer frame)")
    header = (f"{'size':>6} {'technique':<13}" + "".join(f"{name:>16}" for name in INTERACTIONS)
              + f" {'floor':>6} {'L/floor':>7}")
    print(header)
    print("-" * len(header))
    worst: dict[str, float] = {}
    rows = []
    for n in sizes:
        base = Scene(surface=args.surface, height=args.height, size=(n, n))
        for t in techniques:
            renderer = Renderer(Memo(capacity=8))
            scene = base.replace(technique=t)
            costs = interaction_costs(renderer, scene, args.repeats)
            arrays = reshade_inputs(renderer.context(scene))
            floor = _median_ms(lambda: [a.copy() for a in arrays], args.repeats)
            rows.append((n, t, costs, floor))
    peer_after, single_after = peer_frame_ms(512), peer_frame_ms(512, multi_samples=0)
    peer = 0.5 * (peer_before + peer_after)
    single = 0.5 * (single_before + single_after)
    for n, t, costs, floor in rows:
        cells = "".join(f"{costs[k]:>8.1f} ({costs[k] / peer:4.2f}x)" for k in INTERACTIONS)
        print(f"{n:>5}² {t:<13}{cells} {floor:>6.2f} {costs['light'] / floor:>7.1f}")
        if n == 512:
            for k in INTERACTIONS:
                key = "amplitude (displacement)" if (k == "amplitude" and t == "displacement") else k
                worst[key] = max(worst.get(key, 0.0), costs[k] / peer)
            if t == "blinn":
                worst["blinn light / floor"] = costs["light"] / floor
    print(f"peer frame {peer_before:.1f} ms before the table, {peer_after:.1f} ms after; ratios use their mean "
          f"{peer:.1f} ms (with one sample a pixel {single_before:.1f} and {single_after:.1f} ms, mean {single:.1f})")
    print("camera: an orbit step (re-rasterize, every per-pixel input, shade); light, amplitude: a slider step; "
          "technique, height: a switch with both choices cached once; floor: copying the light change's inputs once")
    if worst:
        goals = {**GOALS, "amplitude (displacement)": GOAL_AMPLITUDE_DISPLACEMENT}
        verdicts = []
        for key, value in worst.items():
            goal = GOAL_FLOOR if key == "blinn light / floor" else goals[key]
            verdicts.append(f"{key} {value:.2f}x (goal <= {goal:g}x{'' if value <= goal else ', MISSED'})")
        print("goals at 512², worst technique: " + "; ".join(verdicts))
        scale = peer / single  # the same figures against the one-sample frame
        print(f"the same against the peer drawn with one sample a pixel ({single:.1f} ms): " + "; ".join(
            f"{key} {value * scale:.2f}x" for key, value in worst.items() if key != "blinn light / floor"))
    return 0
