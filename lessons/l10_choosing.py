"""Lesson 10: choosing a technique: the measured speed/accuracy trade.

Reads the benchmark's table (``assets/trade/trade.csv``, written by ``bump-explorer bench
trade``) when it exists; otherwise measures a small trade here with the CPU renderer:
per technique, the median time of a re-shade (the light moved, caches warm) and the
mean angle error against the exact displaced normal.
"""

import csv
import statistics
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from explorer.lesson import Lesson, cpu, plot, table
from explorer.render import Renderer
from explorer.resources import asset
from explorer.scene import TECHNIQUE_NAMES, Scene

TRADE_CSV = asset("trade/trade.csv")  # the bundled benchmark table (explorer.resources)
COLOURS = {"none": "#8a8f9a", "blinn": "#5a96ff", "offset-map": "#40c8d8", "normal-map": "#eb5550",
           "rotation": "#c080ff", "emboss": "#f0b060", "displacement": "#6ecd78"}
STORAGE = {"none": "-", "blinn": "B: 1/texel", "offset-map": "Bu,Bv: 2", "normal-map": "N': 3 (8-bit)",
           "rotation": "q: 4", "emboss": "B: 1, 2 passes", "displacement": "mesh"}


def _float(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return float("nan")


def from_benchmark(path=TRADE_CSV):
    """{technique: (full_ms, reshade_ms, err_mean_deg, err_p99_deg)} of the benchmark's sphere with bricks, or None.

    Reads the ``scenes`` rows of ``bench trade``'s table at the amplitude closest to the
    lessons' default (a = 0.012 on the unit sphere).
    """
    if not Path(path).is_file():
        return None
    with open(path, newline="") as f:
        rows = [r for r in csv.DictReader(f) if r.get("group") == "scenes" and r.get("surface") == "sphere"
                and (r.get("height") or "").split("@")[0] == "brick" and r.get("technique") in TECHNIQUE_NAMES]
    amps = {_float(r.get("amp_rel")) for r in rows} - {float("nan")}
    amps = {a for a in amps if a > 0}
    if not amps:
        return None
    target = min(amps, key=lambda a: abs(np.log(a / 0.012)))
    out = {r["technique"]: (_float(r.get("full_ms")), _float(r.get("reshade_ms")), _float(r.get("err_mean_deg")),
                            _float(r.get("err_p99_deg")))
           for r in rows if _float(r.get("amp_rel")) == target}
    return {t: out[t] for t in TECHNIQUE_NAMES if t in out} or None


@lru_cache(maxsize=4)
def measure(size=160, repeats=3):
    """{technique: (full_ms, reshade_ms, err_mean_deg, err_p99_deg)} measured on the sphere with bricks."""
    out = {}
    for t in TECHNIQUE_NAMES:  # warm up: load the brick image, compile the kernels, before any clock starts
        Renderer().render(Scene(technique=t, size=(32, 32)))
    for t in TECHNIQUE_NAMES:
        scene = Scene(technique=t, size=(size, size))
        r = Renderer()
        t0 = time.perf_counter()
        frame = r.render(scene)
        full = (time.perf_counter() - t0) * 1e3
        times = []
        for k in range(repeats):
            lit = scene.replace(light=scene.light.from_angles(-60 + 10 * (k % 2 + 1), 35))
            t0 = time.perf_counter()
            r.render(lit)
            times.append((time.perf_counter() - t0) * 1e3)
        err = frame.error_deg
        e_mean, e_p99 = (float("nan"),) * 2 if err is None else (float(err.mean()), float(np.percentile(err, 99)))
        out[t] = (full, statistics.median(times), e_mean, e_p99)
    return out


def trade():
    """The figures and where they come from."""
    bench = from_benchmark()
    return (bench, "from bench trade (assets/trade/trade.csv)") if bench else (measure(), "measured now, 160 x 160")


def trade_plot(ax):
    data, source = trade()
    for t, (full, reshade, err, p99) in data.items():
        y = err if np.isfinite(err) else None
        if y is None:
            ax.axvline(reshade, color=COLOURS[t], ls=":", lw=1.5)
            ax.text(reshade, 0.02, f" {t}: no normal", color=COLOURS[t], rotation=90, va="bottom",
                    transform=ax.get_xaxis_transform())
            continue
        marker = "s" if t in ("none", "displacement") else "o"
        ax.scatter([reshade], [max(y, 1e-4)], s=70, color=COLOURS[t], marker=marker, zorder=3, label=t)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("re-shade time, ms (light moved, caches warm)")
    ax.set_ylabel("mean angle error, deg")
    ax.set_title(f"sphere with bricks: {source}")
    ax.legend(loc="center left", bbox_to_anchor=(1.01, 0.5), frameon=False)


def trade_rows():
    data, source = trade()
    rows = [f"{'technique':<13}{'full ms':>9}{'re-shade':>10}{'err mean':>10}{'err p99':>9}  stores",
            "-" * 66]
    for t, (full, reshade, err, p99) in data.items():
        e = f"{err:10.3f}{p99:9.2f}" if np.isfinite(err) else f"{'-':>10}{'-':>9}"
        rows.append(f"{t:<13}{full:9.1f}{reshade:10.2f}{e}  {STORAGE[t]}")
    rows += ["", f"source: {source}", "errors: angle to the exact displaced normal, deg"]
    return rows


class Choosing(Lesson):
    name = "choosing"
    title = "Choosing a technique: the speed/accuracy trade"
    slide = "all of the lecture"

    def story(self):
        self.set(surface="sphere", height="brick")
        measured = from_benchmark() is None  # our own timings change from run to run; the benchmark's table does not
        gallery = [cpu(label=t, technique=t) for t in TECHNIQUE_NAMES]
        self.snap("gallery", *gallery, columns=4, key=True,
                  formula=r"$\mathrm{same\ scene,\ seven\ techniques}$",
                  caption="Every technique of the lecture on one scene. All but emboss shade with a normal; all but "
                          "displacement keep the smooth silhouette; the stored data grows from 1 to 4 numbers a texel "
                          "(the table on slide 3 says what each stores).")
        where = ("Measured just now on this machine" if measured else
                 "Measured by bump-explorer bench trade (its table assets/trade/trade.csv, 256 x 256)")
        self.snap("trade", plot(trade_plot), measured=measured,
                  formula=r"$\mathrm{cost\ per\ frame\quad vs\quad angle\ to\ the\ exact\ normal}$",
                  caption=f"{where} (read the ranking, not the digits): left is faster, low is more "
                          "accurate. Displacement pays for its geometry and is only as exact as its mesh; emboss has no "
                          "normal to measure; 'none' shows how far the bumps tilt the normal at all.")
        self.snap("table", table(trade_rows), measured=measured,
                  formula=r"$\mathrm{Blinn\ or\ a\ normal\ map;\ emboss\ if\ cheap;\ displacement\ for\ outlines}$",
                  caption="Per pixel Blinn (or an offset map) is the most accurate bump; a normal map (Dot3) is what "
                          "hardware runs, baked per surface and 8-bit; emboss needs no normal at all but fails with "
                          "the light overhead or grazing; only displacement changes the outline.")
