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
