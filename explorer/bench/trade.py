"""``bump-explorer bench trade``: the speed/accuracy trade of every technique and option, measured.

A fixed set of configurations is rendered and measured (times, peak memory, errors;
:mod:`explorer.bench.measure` says exactly what each figure is); the results go to
``DIR/trade.csv``, ``DIR/scaling.csv``, a Markdown report ``DIR/trade.md`` and a log-log
plot ``DIR/trade.png`` of error against re-shade time with the Pareto front marked.

The configurations
------------------
* **scenes**: every technique on the sphere (radius 1) and the torus (tube radius
  0.4), with an analytic height (``waves``, k = 4) and an image height (``brick``, the
  512^2 8-bit image), at amplitudes a = 1e-3, 1e-2, 0.1 and 0.3 times the radius of
  curvature (sphere: 1; torus: its tube radius 0.4).
* **options**, on the *option scene* (sphere, waves, a = 0.01):

  - Blinn with central-difference tangents at h = 1e-1 ... 1e-14 (float64), and a few
    in float32; Blinn's classic mistake (unit n + D);
  - the height given as an image of the analytic waves at 8^2 ... 1024^2 texels (Blinn;
    the error is measured against the *analytic* field, so it shows what the image
    resolution costs);
  - baked-map resolution 32^2 ... 1024^2 for the offset map and the normal map, and
    8-bit against float normal and rotation maps;
  - Dot3 renormalization of the interpolated light: none, normalize, and cube maps of
    4 ... 256 texels, on the default tessellation and on a coarse one (24 x 12); the
    light passed as an 8-bit vertex colour;
  - every technique in float32;
  - the emboss shift, 0.25 ... 8 texels;
  - the tessellation of the displacement reference, 48 x 24 ... 1536 x 768 cells;
  - the **gradient operator** of an image height (central, Sobel, Scharr, Prewitt, and
    central or Sobel after a gaussian blur) on the waves as an image of 32^2 ... 512^2
    texels with gaussian noise of deviation 0, 0.01 and 0.03 added to the heights
    (Blinn; error against the analytic waves).

* **samples per pixel** (group ``samples``, its own scene: the sphere with the brick
  image at 96^2 pixels): every technique at N x N = 1 ... 8 x 8 stratified samples per
  pixel, with the *filtered image error* (``aa_*``): the box-filtered picture against
  the exact displaced normal lit at 16 x 16 samples per pixel and box-filtered
  (:func:`explorer.bench.measure.filtered_reference`), largest channel x 255, over the
  pixels either covers. The angle error of these rows is per sample. Also ``blinn`` with
  mip-mapped lookups of the image's derivatives (``maps.mip``) at every N.
* **operators** (no rendering, ``operators.csv``): the relative RMS gradient error of
  every operator and blur on the noisy waves and on the brick downsampled, against the
  analytic waves and the full 512^2 brick (:mod:`explorer.bench.operators`).

* **scaling**: image sizes 128^2 ... 2048^2 for four techniques, the surface
  tessellation 24 x 12 ... 768 x 384 (Blinn, Dot3) and the displacement tessellation,
  with the exponent p of cost = c work^p fitted by least squares on log-log.

Sizes: the full run renders the trade scenes at 256^2 and takes medians of 5 full
renders and 21 re-shades (scaling points: 3 and 11), which takes minutes. ``--quick`` runs the same machinery at 40^2, with 1 full render and 2 re-shades, fewer options
and a 64^2 version of the brick image, quick enough for CI, with the new axes small too
(samples: 32^2 pixels, N = 1, 2, 4, two techniques; operators: 16^2 and 64^2 texels).
"""

from __future__ import annotations

import argparse
import math
import platform
import tempfile
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from ..scene import TECHNIQUE_NAMES
from ..options import check_folder
from ..outputs import make_folders

# Amplitudes are relative to this radius of curvature of each surface.
RADIUS = {"sphere": 1.0, "torus": 0.4}


@dataclass(frozen=True)
class Plan:
    """The sizes and option values of one run (full or quick)."""

    size: int
    repeats_full: int
    repeats_reshade: int
    amplitudes: tuple
    option_amplitude: float
    map_size: int
    steps: tuple
    steps32: tuple
    image_res: tuple
    map_sizes: tuple
    cube_sizes: tuple
    coarse: tuple
    emboss_shifts: tuple
    displace_tess: tuple
    scale_sizes: tuple
    scale_techniques: tuple
    scale_tess: tuple
    scale_displace_tess: tuple
    scale_tess_size: int
    scale_repeats: tuple  # (full renders, re-shades) per scaling point
    brick_texels: int | None  # None: the bundled 512^2 brick itself
    filter_size: int = 96
    samples: tuple = (1, 2, 3, 4, 6, 8)
    filter_techniques: tuple = TECHNIQUE_NAMES
    grad_res: tuple = (32, 64, 128, 256, 512)
    grad_noise: tuple = (0.0, 0.01, 0.03)
    grad_blurs: tuple = (0.5, 1.0, 2.0)
    brick_res: tuple = (64, 128, 256)


FULL = Plan(
    size=256, repeats_full=5, repeats_reshade=21,
    amplitudes=(1e-3, 1e-2, 0.1, 0.3), option_amplitude=1e-2, map_size=512,
    steps=(1e-1, 3e-2, 1e-2, 1e-3, 1e-5, 1e-8, 1e-11, 1e-13, 1e-14), steps32=(1e-2, 1e-4, 1e-6),
    image_res=(8, 16, 32, 64, 128, 256, 512, 1024), map_sizes=(32, 128, 512, 1024),
    cube_sizes=(4, 8, 16, 32, 64, 256), coarse=(24, 12), emboss_shifts=(0.25, 0.5, 1.0, 2.0, 4.0, 8.0),
    displace_tess=((48, 24), (96, 48), (192, 96), (384, 192), (768, 384), (1536, 768)),
    scale_sizes=(128, 256, 512, 1024, 2048), scale_techniques=("blinn", "normal-map", "emboss", "displacement"),
    scale_tess=((24, 12), (48, 24), (96, 48), (192, 96), (384, 192), (768, 384)),
    scale_displace_tess=((96, 48), (192, 96), (384, 192), (768, 384), (1536, 768)), scale_tess_size=512,
    scale_repeats=(3, 11), brick_texels=None,
)

QUICK = Plan(
    size=40, repeats_full=1, repeats_reshade=2,
    amplitudes=(1e-3, 1e-2, 0.3), option_amplitude=1e-2, map_size=64,
    steps=(1e-1, 3e-2, 1e-3, 1e-5, 1e-14), steps32=(1e-3,),
    image_res=(8, 32, 128), map_sizes=(16, 64), cube_sizes=(2, 8, 64), coarse=(12, 6), emboss_shifts=(0.5, 2.0),
    displace_tess=((24, 12), (96, 48), (384, 192)),
    scale_sizes=(32, 64, 128), scale_techniques=("blinn", "normal-map"),
    scale_tess=((12, 6), (48, 24), (192, 96)), scale_displace_tess=((48, 24), (192, 96)), scale_tess_size=64,
    scale_repeats=(1, 2), brick_texels=64,
    filter_size=32, samples=(1, 2, 4), filter_techniques=("blinn", "normal-map"),
    grad_res=(16, 64), grad_noise=(0.0, 0.05), grad_blurs=(1.0,), brick_res=(64,),
)


@dataclass(frozen=True)
class Config:
    """One measured configuration.

    ``reference`` is the height field the error is measured against when it is not the
    scene's own (an image *of* an analytic field is compared with the field itself).
    """

    group: str
    label: str
    scene: object
    height_label: str
    amp_rel: float
    option_scene: bool = False
    reference: object = None
    reference_label: str = "own field"
    options: str = ""
    filtered: bool = False  # also measure the box-filtered picture against the 16 x 16 filtered reference


def build_configs(plan: Plan, workdir: Path) -> list[Config]:
    """The fixed set of configurations of ``plan`` (image files for custom heights go to ``workdir``)."""
    from ..heights import Waves, rasterize_height
    from ..heights import bundled_height
    from ..scene import Scene
    from .measure import downsample, write_height_file as _write_height

    if plan.brick_texels is None:
        brick, brick_label = "brick", "brick"
    else:
        brick = _write_height(workdir / f"brick{plan.brick_texels}.tif",
                              downsample(bundled_height("brick").values, plan.brick_texels))
        brick_label = f"brick@{plan.brick_texels}"
    base = Scene(size=(plan.size, plan.size), map_size=plan.map_size)
    configs: list[Config] = []

    # Every technique on every scene.
    for surface in ("sphere", "torus"):
        for height, hlabel in (("waves", "waves"), (brick, brick_label)):
            for rel in plan.amplitudes:
                scene = base.replace(surface=surface, height=height, amplitude=rel * RADIUS[surface])
                opt = surface == "sphere" and height == "waves" and rel == plan.option_amplitude
                for t in TECHNIQUE_NAMES:
                    configs.append(Config("scenes", t, scene.replace(technique=t), hlabel, rel, option_scene=opt))

    # Options on the option scene.
    rel = plan.option_amplitude
    o = base.replace(surface="sphere", height="waves", amplitude=rel * RADIUS["sphere"])

    def add(group, label, options, reference=None, reference_label="own field", height_label="waves", **changes):
        configs.append(Config(group, label, o.replace(**changes), height_label, rel, True, reference, reference_label,
                              options))

    for h in plan.steps:
        add("tangent step", f"h={h:g}", f"tangent_step={h:g}", technique="blinn", tangent_step=h)
    for h in plan.steps32:
        add("tangent step", f"h={h:g} f32", f"tangent_step={h:g} float32", technique="blinn", tangent_step=h,
            float32=True)
    add("mistake", "unit n + D", "mistake", technique="blinn", mistake=True)
    waves = Waves()
    for n in plan.image_res:
        path = _write_height(workdir / f"waves{n}.tif", rasterize_height(waves, n).values)
        add("image resolution", f"{n}² img", f"height=waves as {n}x{n} image", reference=waves,
            reference_label="analytic waves", height_label=f"waves@{n}", technique="blinn", height=path)
    for t in ("offset-map", "normal-map"):
        for m in plan.map_sizes:
            add("map size", f"{t.split('-')[0]} {m}²", f"map_size={m}", technique=t, map_size=m)
    add("map bits", "normal 8-bit", "normal_bits=8", technique="normal-map", normal_bits=8)
    add("map bits", "rotation 8-bit", "normal_bits=8", technique="rotation", normal_bits=8)
    for tess, tag in ((None, ""), (plan.coarse, f" @{plan.coarse[0]}x{plan.coarse[1]}")):
        tk = {} if tess is None else {"tessellation": tess}
        to = "" if tess is None else f" tessellation={tess[0]}x{tess[1]}"
        add("renorm", f"renorm none{tag}", f"renorm=none{to}", technique="normal-map", renorm="none", **tk)
        add("renorm", f"normalize{tag}", f"renorm=normalize{to}", technique="normal-map", renorm="normalize", **tk)
        for c in plan.cube_sizes:
            add("renorm", f"cube {c}{tag}", f"renorm=cube cube_size={c}{to}", technique="normal-map", renorm="cube",
                cube_size=c, **tk)
    add("renorm", "8-bit vertex L", "vertex_8bit", technique="normal-map", vertex_8bit=True)
    for t in TECHNIQUE_NAMES:
        add("float32", f"{t} f32", "float32", technique=t, float32=True)
    for s in plan.emboss_shifts:
        add("emboss shift", f"shift {s:g}", f"emboss_shift={s:g}", technique="emboss", emboss_shift=s)
    for tess in plan.displace_tess:
        add("displace tess", f"disp {tess[0]}x{tess[1]}", f"displace_tessellation={tess[0]}x{tess[1]}",
            technique="displacement", displace_tessellation=tess)
    for n in plan.grad_res:
        clean = rasterize_height(waves, n).values
        for sigma in plan.grad_noise:
            img = clean + np.random.default_rng(11).normal(0.0, sigma, clean.shape) if sigma else clean
            path = _write_height(workdir / f"waves{n}-noise{sigma:g}.tif", img)
            for op, blur in _grad_variants(plan, n):
                tag = f"{op}{f' blur {blur:g}' if blur else ''}"
                add("gradient", f"{tag} {n}² σ{sigma:g}", f"gradient={op} blur={blur:g} noise={sigma:g}",
                    reference=waves, reference_label="analytic waves", height_label=f"waves@{n}+noise{sigma:g}",
                    technique="blinn", height=path, gradient=op, blur=blur)

    # Samples per pixel: every technique on the sphere with bricks, at its own (smaller) size.
    f = base.replace(surface="sphere", height=brick, size=(plan.filter_size, plan.filter_size))
    for t in plan.filter_techniques:
        for n in plan.samples:
            configs.append(Config("samples", f"{t} {n}x{n}", f.replace(technique=t, samples=n), brick_label, 0.0,
                                  options=f"samples={n}", filtered=True))
    for n in plan.samples:  # the GPU's answer: mip-mapped lookups of the image height's derivatives (blinn)
        configs.append(Config("samples", f"blinn+mip {n}x{n}", f.replace(technique="blinn", samples=n, mip=True),
                              brick_label, 0.0, options=f"samples={n} mip", filtered=True))
    return configs


def _grad_variants(plan: Plan, texels: int) -> list[tuple[str, float]]:
    """Every operator unblurred; central and Sobel after each blur at one resolution (the second largest)."""
    from ..heights import GRADIENT_NAMES

    out = [(op, 0.0) for op in GRADIENT_NAMES]
    blur_res = sorted(plan.grad_res)[-2] if len(plan.grad_res) > 1 else plan.grad_res[0]
    if texels == blur_res:
        out += [(op, b) for b in plan.grad_blurs for op in ("central", "sobel")]
    return out


@dataclass(frozen=True)
class ScaleConfig:
    kind: str  # "size", "tessellation", "displace tessellation"
    technique: str
    scene: object


def build_scaling(plan: Plan) -> list[ScaleConfig]:
    from ..scene import Scene

    o = Scene(surface="sphere", height="waves", amplitude=plan.option_amplitude, map_size=plan.map_size)
    out = [ScaleConfig("size", t, o.replace(technique=t, size=(n, n))) for t in plan.scale_techniques for n in plan.scale_sizes]
    sz = (plan.scale_tess_size, plan.scale_tess_size)
    out += [ScaleConfig("tessellation", t, o.replace(technique=t, size=sz, tessellation=tess))
            for t in ("blinn", "normal-map") for tess in plan.scale_tess]
    out += [ScaleConfig("displace tessellation", "displacement", o.replace(technique="displacement", size=sz,
                                                                            displace_tessellation=tess))
            for tess in plan.scale_displace_tess]
    return out


# ----------------------------------------------------------------------------- running


def _warm_up() -> None:
    """Load numba's kernels and import everything once, so no configuration pays for it."""
    from ..render import Renderer
    from ..scene import Scene

    for t in TECHNIQUE_NAMES:
        f = Renderer().render(Scene(technique=t, height="waves", size=(16, 16), map_size=8))
        _ = f.shading


def _row(c: Config, m) -> dict:
    s = c.scene
    e = m.errors
    return {
        "group": c.group, "label": c.label, "surface": s.surface, "height": c.height_label,
        "reference": c.reference_label, "amp_rel": c.amp_rel, "amplitude": s.effective_amplitude,
        "technique": s.technique, "options": c.options, "option_scene": int(c.option_scene),
        "size": s.size[0], "tessellation": "x".join(map(str, s.effective_tessellation)),
        "displace_tessellation": "x".join(map(str, s.effective_displace_tessellation)) if s.technique == "displacement" else "",
        "pixels": e.pixels, "triangles": m.triangles,
        "full_ms": m.full_ms, "reshade_ms": m.reshade_ms, "peak_full_mb": m.peak_full_mb, "peak_reshade_mb": m.peak_reshade_mb,
        "err_mean_deg": e.angle[0], "err_p99_deg": e.angle[1], "err_max_deg": e.angle[2],
        "img_mean": e.image[0], "img_p99": e.image[1], "img_max": e.image[2],
        "samples": s.samples, "gradient": s.gradient if s.is_image_height else "", "blur": s.blur, "mip": int(s.mip),
        "aa_mean": m.extra.get("aa", (math.nan,) * 3)[0], "aa_p99": m.extra.get("aa", (math.nan,) * 3)[1],
        "aa_max": m.extra.get("aa", (math.nan,) * 3)[2],
    }


def run_trade(plan: Plan, workdir: Path, progress_label: str = "trade") -> tuple[list[dict], list[dict]]:
    """Measure every configuration and scaling point of ``plan``; returns (trade rows, scaling rows)."""
    from .measure import Progress, filtered_reference, measure

    configs = build_configs(plan, workdir)
    scaling = build_scaling(plan)
    _warm_up()
    bar = Progress(len(configs) + len(scaling), progress_label)
    cache: dict = {}
    references: dict = {}
    rows = []
    for c in configs:
        key = (c.scene, c.reference_label)
        ref = None
        if c.filtered:
            rk = c.scene.replace(samples=1, technique="none")
            if rk not in references:
                references[rk] = filtered_reference(c.scene, c.reference)
            ref = references[rk]
        if key not in cache:  # the same scene in two groups is measured once
            cache[key] = (len(cache), measure(c.scene, c.reference, plan.repeats_full, plan.repeats_reshade,
                                              filtered_reference=ref))
        ident, m = cache[key]
        rows.append({"id": ident, **_row(c, m)})
        bar.update(f"{c.group}: {c.label}")
    srows = []
    for sc in scaling:
        m = measure(sc.scene, None, *plan.scale_repeats, errors=False)
        w, h = sc.scene.size
        srows.append({"kind": sc.kind, "technique": sc.technique, "size": w, "pixels": w * h, "covered": m.errors.pixels,
                      "tessellation": "x".join(map(str, sc.scene.effective_tessellation)),
                      "displace_tessellation": "x".join(map(str, sc.scene.effective_displace_tessellation)),
                      "triangles": m.triangles, "full_ms": m.full_ms, "reshade_ms": m.reshade_ms,
                      "peak_full_mb": m.peak_full_mb, "peak_reshade_mb": m.peak_reshade_mb})
        bar.update(f"scaling {sc.kind}: {sc.technique} {w}² {srows[-1]['tessellation']}")
    return rows, srows


def scaling_fits(srows: list[dict]) -> list[dict]:
    """Fitted exponents p of cost = c work^p per (kind, technique, cost)."""
    from .measure import fit_exponent

    fits = []
    groups = sorted({(r["kind"], r["technique"]) for r in srows}, key=lambda k: (k[0] != "size", k))
    for kind, tech in groups:
        rs = [r for r in srows if r["kind"] == kind and r["technique"] == tech]
        if len(rs) < 2:
            continue
        work_name = "pixels" if kind == "size" else "triangles"
        work = [r[work_name] for r in rs]
        for cost in ("full_ms", "reshade_ms", "peak_full_mb"):
            p, _ = fit_exponent(work, [max(r[cost], 1e-9) for r in rs])
            fits.append({"kind": kind, "technique": tech, "work": work_name, "cost": cost, "exponent": p,
                         "range": f"{min(work):.3g}..{max(work):.3g}"})
    return fits


# ----------------------------------------------------------------------------- command


def configure(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.description = __doc__
    p.add_argument("--out", default="trade-out", metavar="DIR",
                   help="folder for trade.csv, scaling.csv, trade.md and trade.png (created; default ./trade-out)")
    p.add_argument("--quick", action="store_true", help="tiny sizes and fewer options: checks the machinery (CI)")
    p.add_argument("--size", type=int, help="image size of the trade scenes (default 256, quick 40; scaling has its own)")
    p.add_argument("--repeats", type=int, help="full renders per configuration, median taken (default 5, quick 1); "
                                               "re-shades: 4N + 1 (scaling points: 3 and 11)")


def run(args: argparse.Namespace) -> int:
    from ..options import UsageError
    from .report import write_outputs

    plan = QUICK if args.quick else FULL
    if args.size is not None:
        if not 8 <= args.size <= 4096:
            raise UsageError(f"--size must be in 8..4096, got {args.size}")
        plan = replace(plan, size=args.size)
    if args.repeats is not None:
        if args.repeats < 1:
            raise UsageError("--repeats must be at least 1")
        plan = replace(plan, repeats_full=args.repeats, repeats_reshade=4 * args.repeats + 1)
    out = check_folder(args.out)  # created when the tables are written, as every command's output folder

    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="bump-trade-") as tmp:
        rows, srows = run_trade(plan, Path(tmp))
    fits = scaling_fits(srows)
    from .operators import operator_study

    orows = operator_study(plan.grad_res, plan.grad_noise, plan.grad_blurs, plan.brick_res)
    meta = {
        "mode": "quick" if args.quick else "full", "size": plan.size, "repeats_full": plan.repeats_full,
        "repeats_reshade": plan.repeats_reshade, "seconds": time.perf_counter() - t0,
        "machine": f"{platform.machine()}, {__import__('os').cpu_count()} cores, Python {platform.python_version()}, "
                   f"numpy {np.__version__}",
        "option_amplitude": plan.option_amplitude, "scale_repeats": plan.scale_repeats,
    }
    make_folders(out)
    paths = write_outputs(out, rows, srows, fits, meta, orows)
    _print_summary(rows, fits, meta, paths)
    return 0


def _fmt(x, spec=".3g"):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _print_summary(rows, fits, meta, paths) -> None:
    print(f"bench trade ({meta['mode']}): {len(rows)} configurations at {meta['size']}², medians of "
          f"{meta['repeats_full']} full renders and {meta['repeats_reshade']} re-shades, {meta['seconds']:.0f} s")
    print(f"option scene: sphere, waves, a = {meta['option_amplitude']:g}; error: p99 angle vs the exact displaced normal; "
          "image: mean |rgb - reference| in 1/255")
    hdr = f"{'technique':<14}{'re-shade ms':>12}{'full ms':>10}{'peak MB':>9}{'p99 deg':>10}{'max deg':>10}{'img /255':>10}"
    print(hdr)
    print("-" * len(hdr))
    for r in rows:
        if r["group"] == "scenes" and r["option_scene"]:
            print(f"{r['technique']:<14}{r['reshade_ms']:>12.2f}{r['full_ms']:>10.1f}{r['peak_full_mb']:>9.1f}"
                  f"{_fmt(r['err_p99_deg']):>10}{_fmt(r['err_max_deg']):>10}{_fmt(r['img_mean']):>10}")
    print("scaling, fitted exponent p of cost = c work^p (least squares on log-log):")
    for f in fits:
        if f["cost"] != "peak_full_mb":
            print(f"  {f['kind']:<22} {f['technique']:<13} {f['cost']:<11} vs {f['work']:<9} p = {f['exponent']:.2f}"
                  f"  ({f['range']})")
    print("wrote " + ", ".join(str(p) for p in paths))
