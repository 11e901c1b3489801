"""``bump-explorer bench render``: rasterization and re-shading times per technique.

For each image size and technique it prints the median of ``--repeats`` runs of

* raster: the first pass alone (tessellation cached), which only a camera, surface
  or size change re-runs;
* re-shade: a full ``Renderer.render`` after the light moved, on a warm cache (what a
  light slider costs), and after the amplitude changed;
* floor: copying the re-shade's per-pixel input arrays once (the memory floor any
  re-shade must pay), and the ratio re-shade / floor.

It also reports the one-off costs of the numba kernels: import time, and the first
call in a fresh process (a compile, or a load from numba's on-disk cache).

Before the table it times the compiled rasterizer (:mod:`explorer.render.raster_kernels`)
against the numpy reference at 512^2, and checks how it scales: with the image size
(128^2 .. 2048^2, default tessellation) and with the tessellation (24x12 .. 384x192
cells at 512^2), on the sphere's default view; and its compile time (the first call in
a fresh process with an empty numba cache) and load time (with a warm one).
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
import time

import numpy as np

from ..scene import TECHNIQUE_NAMES



def configure(p: argparse.ArgumentParser) -> None:
    p.add_argument("--sizes", default="256,512,1024", help="comma-separated square image sizes (default 256,512,1024)")
    p.add_argument("--techniques", default=",".join(TECHNIQUE_NAMES), help="comma-separated techniques (default all)")
    p.add_argument("--repeats", type=int, default=7, help="runs per figure; the median is printed (default 7)")
    p.add_argument("--surface", default="sphere", help="surface (default sphere)")
    p.add_argument("--height", default="brick", help="height field (default brick)")


def _median_ms(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def reshade_inputs(ctx) -> list[np.ndarray]:
    """The per-pixel arrays the re-shade of ``ctx.scene.technique`` reads (for the memory floor)."""
    from ..render.techniques import TECHNIQUES

    return TECHNIQUES[ctx.scene.technique].inputs(ctx)


def _cold_start() -> tuple[float, float]:
    code = (
        "import time;t=time.perf_counter();import explorer.render.kernels as k;t1=time.perf_counter();"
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
    from ..render.raster_kernels import PARALLEL_PIXELS, rasterize_fast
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

    def compiled(m, n, parallel=None):
        px, py, pz = cam.project(m.positions, n, n)
        return lambda: rasterize_fast(px, py, pz, m.faces, n, n, False, parallel)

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
    print("scaling with the image (sphere 96x48): size, pixels, median ms, ns per pixel")
    for n in (128, 256, 512, 1024, 2048):
        ms = _median_ms(compiled(mesh, n), repeats)
        print(f"  {n:>5}² {n * n:>9} {ms:>8.2f} {1e6 * ms / (n * n):>6.1f}")
    print("scaling with the tessellation (512²): cells, triangles, median ms")
    for nu, nv in ((24, 12), (48, 24), (96, 48), (192, 96), (384, 192)):
        m = tessellate(surface, nu, nv)
        ms = _median_ms(compiled(m, 512), repeats)
        print(f"  {nu:>4}x{nv:<4} {len(m.faces):>7} {ms:>8.2f}")


def run(args: argparse.Namespace) -> int:
    from ..lighting import Light
    from ..options import UsageError
    from ..render import Renderer
    from ..scene import Scene

    try:
        sizes = [int(x) for x in args.sizes.split(",")]
    except ValueError:
        raise UsageError(f"--sizes must be comma-separated integers, got {args.sizes!r}") from None
    techniques = args.techniques.split(",")
    for t in techniques:
        if t not in TECHNIQUE_NAMES:
            raise UsageError(f"unknown technique {t!r}; choose from {', '.join(TECHNIQUE_NAMES)}")
    if args.repeats < 1:
        raise UsageError("--repeats must be at least 1")

    import_ms, first_ms = _cold_start()
    print(f"numba kernels: import {import_ms:.0f} ms, first render in a fresh process {first_ms:.0f} ms "
          "(compile, or load from numba's on-disk cache)")
    raster_report(args.repeats)
    print(f"surface {args.surface}, height {args.height}; medians of {args.repeats} runs, ms")
    header = f"{'size':>6} {'technique':<13} {'pixels':>8} {'raster':>8} {'shade(L)':>9} {'shade(a)':>9} {'floor':>7} {'ratio':>6}"
    print(header)
    print("-" * len(header))
    for n in sizes:
        base = Scene(surface=args.surface, height=args.height, size=(n, n))
        raster_ms = None
        for t in techniques:
            renderer = Renderer()
            scene = base.replace(technique=t)
            ctx = renderer.context(scene)
            if raster_ms is None:
                mesh = ctx.mesh
                from ..render.raster import rasterize

                raster_ms = _median_ms(lambda: rasterize(mesh, ctx.camera, n, n), max(1, args.repeats // 2))
            renderer.render(scene)  # warm every cache this technique reads
            lights = iter(range(10**6))

            def reshade_light():
                i = next(lights)
                renderer.render(scene.replace(light=Light.from_angles(-60.0 + (i % 7), 35.0)))

            amps = iter(range(10**6))
            a0 = scene.effective_amplitude

            def reshade_amp():
                renderer.render(scene.replace(amplitude=a0 * (1.0 + 0.01 * (next(amps) % 5 + 1))))

            shade_l = _median_ms(reshade_light, args.repeats)
            shade_a = _median_ms(reshade_amp, max(1, args.repeats // 2))
            arrays = reshade_inputs(renderer.context(scene))
            floor = _median_ms(lambda: [a.copy() for a in arrays], args.repeats)
            pixels = len(ctx.raster.index)
            print(f"{n:>5}² {t:<13} {pixels:>8} {raster_ms:>8.1f} {shade_l:>9.1f} {shade_a:>9.1f} {floor:>7.2f} "
                  f"{shade_l / floor:>6.1f}")
    print("shade(L): re-shade after a light change; shade(a): after an amplitude change (re-bakes maps);"
          " floor: copy of the re-shade's inputs once; ratio = shade(L) / floor")
    return 0
