"""``bump-explorer bench sweep``: every parameter at its extremes, and not one NaN or inf.

Two kinds of case, each counted once:

* **render**: one scene rendered by every technique on every surface (plane, sphere,
  torus, cylinder), with one parameter (or a few together) at an extreme: amplitude
  0, 1e-12, 1e-3, 1, 1e3, -1e3 and 1e6; the light grazing, straight overhead, below the
  surface, a point light on or inside the surface or far away; tiny and odd images (1x1,
  2x2, 1x7, 7x1, a constant zero, 8- and 16-bit), ripples and dimples, k = 4096; 1x1
  baked maps and cube maps; 8-bit maps and vertex colours, the DirectX green channel;
  one- and two-cell tessellations; 1-pixel and 1-row images; degenerate tangents
  (central-difference steps 1e-300, 1e-30, 1e-8, 0.5, 1, 1e3 and 1e308, which make Ou
  or Ov vanish or overflow, and in float32 1e-300, 1e-45 and 1e39, which underflow or
  overflow it); float32, alone and with the other extremes; cameras inside the sphere,
  on it and far away. A case fails if
  rendering raises, or if any number is NaN or inf in the picture, the technique's
  diffuse, specular, N.L and shading normals, the per-pixel geometry, the exact
  normal or the error map.
* **glyph**: :func:`explorer.bump.bump_vectors` (what the 3D view's glyphs and readout
  draw) at probe points that include both poles, the seams and the centre, for every
  surface, height, extreme amplitude and float32 / float64 (u, v); every vector and
  both angles, and the tangent frame built from them, must be finite.

The sweep prints how many cases ran and how many failed, listing the failures, and
exits with status 1 if any failed (0 otherwise). RuntimeWarnings raised on the way
(overflow, division by zero) are counted and reported, not failures: only values
that reach an output count.
"""

from __future__ import annotations

import argparse
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np

from ..scene import TECHNIQUE_NAMES

SURFACES = ("plane", "sphere", "torus", "cylinder")
AMPLITUDES = (0.0, 1e-12, 1e-3, 1.0, 1e3, -1e3, 1e6)


def configure(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.description = __doc__
    p.epilog = "Exit status: 0 if every case is finite, 1 if any case failed, 2 on bad options."
    p.add_argument("--size", type=int, default=24, metavar="N", help="image size of the render cases, N x N (default 24)")
    p.add_argument("--show", type=int, default=20, metavar="K", help="list at most K failures (default 20)")


# ----------------------------------------------------------------------------- height files


def write_heights(folder: Path) -> dict[str, str]:
    """Odd height images as files (Scene.height takes a path): name -> path."""
    from .measure import write_height_file

    rng = np.random.default_rng(7)
    maps = {
        "1x1": (np.array([[0.4]]), "tif"),
        "2x2": (rng.uniform(size=(2, 2)), "tif"),
        "1x7": (rng.uniform(size=(1, 7)), "tif"),
        "7x1": (rng.uniform(size=(7, 1)), "tif"),
        "zero": (np.zeros((3, 3)), "tif"),
        "8-bit": ((rng.uniform(size=(16, 16)) * 255).astype(np.uint8), "png"),
        "16-bit": ((rng.uniform(size=(5, 3)) * 65535).astype(np.uint16), "png"),
    }
    out = {}
    for name, (values, ext) in maps.items():
        out[name] = write_height_file(folder / f"{name}.{ext}", values)
    return out


# ----------------------------------------------------------------------------- cases


def render_variants(size: int, files: dict[str, str]) -> list[tuple[str, dict]]:
    """(label, Scene changes) of every render case, applied to a small base scene."""
    from ..lighting import Light

    n = size
    v: list[tuple[str, dict]] = [("base", {})]
    v += [(f"amplitude {a:g}", {"amplitude": a}) for a in AMPLITUDES]
    lights = {
        "grazing": Light.from_angles(30.0, 0.0),
        "overhead": Light("directional", (0.0, 0.0, 1.0)),
        "overhead (angles)": Light.from_angles(0.0, 90.0),
        "below": Light.from_angles(-60.0, -45.0),
        "straight below": Light("directional", (0.0, 0.0, -1.0)),
        "along x": Light("directional", (1.0, 0.0, 0.0)),
        "point at origin": Light("point", (0.0, 0.0, 0.0)),
        "point on surface": Light("point", (1.0, 0.0, 0.0)),
        "point at plane centre": Light("point", (0.5, 0.5, 0.0)),
        "point far": Light("point", (1e6, -1e6, 1e6)),
    }
    v += [(f"light {k}", {"light": l}) for k, l in lights.items()]
    v += [(f"height {h}", {"height": h}) for h in ("ripples", "dimples", "constant")]
    v += [("waves k=4096", {"height": "waves", "k": 4096}), ("ripples k=1", {"height": "ripples", "k": 1})]
    v += [(f"height image {k}", {"height": p}) for k, p in files.items()]
    v += [("1x1 image, a=1e3", {"height": files["1x1"], "amplitude": 1e3}),
          ("1x7 image, grazing", {"height": files["1x7"], "light": lights["grazing"]})]
    v += [("map_size 1", {"map_size": 1}), ("map_size 1, a=1e3", {"map_size": 1, "amplitude": 1e3}),
          ("cube_size 1", {"renorm": "cube", "cube_size": 1}), ("renorm none", {"renorm": "none"}),
          ("renorm cube 4096", {"renorm": "cube", "cube_size": 4096}),
          ("normal_bits 8", {"normal_bits": 8}), ("normal_bits 8, a=1e3", {"normal_bits": 8, "amplitude": 1e3}),
          ("green directx", {"green": "directx"}), ("vertex 8-bit", {"vertex_8bit": True}),
          ("vertex 8-bit, cube 1", {"vertex_8bit": True, "renorm": "cube", "cube_size": 1}),
          ("mistake", {"mistake": True}), ("mistake, a=1e3", {"mistake": True, "amplitude": 1e3})]
    v += [("emboss shift 1e-6", {"emboss_shift": 1e-6}), ("emboss shift 1e6", {"emboss_shift": 1e6}),
          ("emboss overhead", {"emboss_shift": 1.0, "light": lights["overhead"]})]
    v += [(f"tessellation {t[0]}x{t[1]}", {"tessellation": t}) for t in ((1, 1), (2, 1), (3, 2))]
    v += [(f"displace tessellation {t[0]}x{t[1]}", {"displace_tessellation": t}) for t in ((1, 1), (3, 2))]
    v += [("size 1x1", {"size": (1, 1)}), (f"size 1x{n}", {"size": (1, n)}), (f"size {n}x1", {"size": (n, 1)})]
    v += [(f"tangent step {h:g}", {"tangent_step": h}) for h in (1e-300, 1e-30, 1e-8, 0.5, 1.0, 1e3, 1e308)]
    v += [("float32", {"float32": True}),
          ("float32, a=1e3", {"float32": True, "amplitude": 1e3}),
          ("float32, a=-1e3, below", {"float32": True, "amplitude": -1e3, "light": lights["below"]}),
          ("float32, a=1e-12, grazing", {"float32": True, "amplitude": 1e-12, "light": lights["grazing"]}),
          ("float32, tangent step 1e-8", {"float32": True, "tangent_step": 1e-8}),
          ("float32, tangent step 1", {"float32": True, "tangent_step": 1.0}),
          ("float32, tangent step 1e-300 (underflows)", {"float32": True, "tangent_step": 1e-300}),
          ("float32, tangent step 1e-45 (subnormal)", {"float32": True, "tangent_step": 1e-45}),
          ("float32, tangent step 1e39 (overflows)", {"float32": True, "tangent_step": 1e39}),
          ("float32, 1x1 image, map_size 1", {"float32": True, "height": files["1x1"], "map_size": 1}),
          ("float32, point light on surface", {"float32": True, "light": lights["point on surface"]})]
    v += [("camera top", {"camera": "top"}), ("camera front", {"camera": "front"}),
          ("camera inside", {"look_at": ((0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.0, 1.0))}),
          ("camera far", {"look_at": ((1e6, -1e6, 1e6), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))}),
          ("camera on surface", {"look_at": ((1.0, 0.0, 0.0), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0))})]
    return v


def _bad(name: str, a) -> str | None:
    """A description of the NaN / inf in ``a``, or None if it is all finite."""
    if a is None:
        return None
    arr = np.asarray(a)
    if arr.dtype.kind not in "fc":
        return None
    bad = ~np.isfinite(arr)
    if bad.any():
        return f"{name}: {int(np.isnan(arr).sum())} NaN, {int(bad.sum() - np.isnan(arr).sum())} inf of {arr.size}"
    return None


def check_frame(frame) -> list[str]:
    """Every non-finite array a frame exposes (empty list: all finite)."""
    s = frame.shading
    ctx = frame.context
    arrays = [("rgb", frame.rgb), ("diffuse", s.diffuse), ("specular", s.specular), ("N.L", s.n_dot_l),
              ("extra", s.extra), ("shading normal", s.normal), ("error map", frame.error_deg)]
    if frame.raster is ctx.raster:
        g = ctx.geometry
        arrays += [("point", g.point), ("Ou", g.ou), ("Ov", g.ov), ("n", g.n), ("exact normal", ctx.exact_normal)]
    problems = [p for p in (_bad(k, a) for k, a in arrays) if p]
    rgb = np.asarray(frame.rgb)
    if not problems and rgb.size and (rgb.min() < 0 or rgb.max() > 1):
        problems.append(f"rgb outside [0, 1]: {rgb.min():g}..{rgb.max():g}")
    return problems


def probe_points() -> np.ndarray:
    """(u, v) probes: both poles at several u, the seams, the centre, the corners, and a generic point."""
    pts = [(u, v) for u in (0.0, 0.3, 1.0) for v in (0.0, 1.0)]
    pts += [(0.0, 0.5), (1.0, 0.5), (0.5, 0.5), (0.5, 0.0), (0.5, 1.0), (0.37, 0.61), (1e-12, 1 - 1e-12)]
    return np.array(pts, dtype=np.float64)


def glyph_cases(files: dict[str, str]):
    """(label, surface, height, amplitude, uv) of every glyph case."""
    from ..heights import Constant, Dimples, Ripples, Waves, make_height
    from ..surfaces import make_surface

    heights = {"waves": Waves(), "waves k=4096": Waves(k=4096), "ripples": Ripples(), "dimples": Dimples(),
               "constant": Constant(), **{f"image {k}": make_height(p) for k, p in files.items()}}
    uv = probe_points()
    for sname in SURFACES:
        surface = make_surface(sname)
        for hname, height in heights.items():
            for a in AMPLITUDES:
                for dtype in (np.float64, np.float32):
                    yield (f"glyph {sname}, {hname}, a={a:g}, {np.dtype(dtype).name}", surface, height, a,
                           uv.astype(dtype))


def check_glyph(surface, height, amplitude, uv) -> list[str]:
    from ..bump import bump_vectors
    from ..frame import TangentFrame

    b = bump_vectors(surface, height, amplitude, uv)
    g = b.geometry
    f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
    arrays = [("point", g.point), ("Ou", g.ou), ("Ov", g.ov), ("n", g.n), ("B", b.b), ("Bu", b.bu), ("Bv", b.bv),
              ("D", b.d), ("N'", b.n_blinn), ("exact N", b.n_exact), ("O'", b.displaced), ("tilt angle", b.angle_deg),
              ("error angle", b.error_deg), ("t", f.t), ("b", f.b)]
    return [p for p in (_bad(k, a) for k, a in arrays) if p]


# ----------------------------------------------------------------------------- running


def run_sweep(size: int = 24, progress: bool = True) -> dict:
    """Run every case; returns counts, failures [(case, problem)] and warning messages."""
    from ..render import Renderer
    from ..scene import Scene
    from .measure import Progress

    failures: list[tuple[str, str]] = []
    warned: dict[str, int] = {}
    counts = {"render": 0, "glyph": 0, "covered": 0}
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="bump-sweep-") as tmp:
        files = write_heights(Path(tmp))
        variants = render_variants(size, files)
        glyphs = list(glyph_cases(files))
        bar = Progress(len(SURFACES) * len(TECHNIQUE_NAMES) * len(variants) + len(glyphs), "sweep",
                       stream=None if progress else _Null())

        def attempt(label, fn):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                try:
                    problems = fn()
                except Exception as exc:  # any exception is a failure of the case, with its message
                    problems = [f"raised {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"]
            for w in caught:
                msg = f"{w.category.__name__}: {w.message} ({Path(w.filename).name}:{w.lineno})"
                warned[msg] = warned.get(msg, 0) + 1
            failures.extend((label, p) for p in problems)

        for surface in SURFACES:
            base = Scene(surface=surface, height="waves", size=(size, size), map_size=8, tessellation=(12, 6),
                         displace_tessellation=(24, 12))
            for technique in TECHNIQUE_NAMES:
                renderer = Renderer()  # shared by the variants: also exercises the caches between extremes
                for label, changes in variants:
                    case = f"render {surface}, {technique}, {label}"

                    def one():
                        frame = renderer.render(base.replace(technique=technique, **changes))
                        counts["covered"] += bool(len(frame.raster.index))
                        return check_frame(frame)

                    attempt(case, one)
                    counts["render"] += 1
                    bar.update(f"{surface} {technique}")
        for label, surface, height, a, uv in glyphs:
            attempt(label, lambda: check_glyph(surface, height, a, uv))
            counts["glyph"] += 1
            bar.update("glyphs")
    return {"cases": counts["render"] + counts["glyph"], **counts, "failures": failures, "warnings": warned,
            "failed_cases": len({c for c, _ in failures}), "seconds": time.perf_counter() - t0, "size": size}


class _Null:
    def write(self, _):
        pass

    def flush(self):
        pass


def run(args: argparse.Namespace) -> int:
    from ..options import UsageError

    if not 1 <= args.size <= 1024:
        raise UsageError(f"--size must be in 1..1024, got {args.size}")
    r = run_sweep(args.size)
    print(f"bench sweep: {r['cases']} cases ({r['render']} renders at {r['size']}², {r['covered']} of them with covered "
          f"pixels; {r['glyph']} glyph probe sets) in {r['seconds']:.0f} s; {r['failed_cases']} failed")
    for case, problem in r["failures"][: max(args.show, 0)]:
        print(f"  FAIL {case}: {problem}")
    if len(r["failures"]) > args.show:
        print(f"  ... and {len(r['failures']) - args.show} more")
    if r["warnings"]:
        print(f"{sum(r['warnings'].values())} RuntimeWarnings on the way (not failures), by source:")
        for msg, k in sorted(r["warnings"].items(), key=lambda kv: -kv[1])[:10]:
            print(f"  {k:>5} x {msg}")
    return 1 if r["failures"] else 0
