"""Outputs of ``bench trade``: CSV files, a Markdown report and the error-against-time plot.

The plot has four log-log panels over the configurations of the option scene, one
point per distinct configuration, coloured by technique: the p99 angle error
(degrees) and the mean image difference (1/255) against the median re-shade time
(the light moved: the interactive cost) and against the median full-render time
(a fresh renderer: what a change of amplitude, map or tessellation costs). Options
that change only the light (Dot3 renormalization, the emboss shift) leave the
normal alone, so they appear only in the image panels. The Pareto front of each
panel (no other point both faster and more accurate, errors within 2% counting as
equal) is joined by a line, its points ringed and their labels bold. Points that
coincide are labelled once, with the number of others under the same label; the many
``gradient`` points (operator x resolution x noise) are labelled only on a front.

A third row shows the samples-per-pixel axis (its own scene, the sphere with bricks): the
filtered image error against the 16 x 16 filtered reference against the full-render
time and against the peak memory, one line per technique through N = 1 ... 8, with the
Pareto front across every technique and N.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from ..render.techniques import TECHNIQUES
from .measure import pareto_front

TRADE_COLUMNS = ("id", "group", "label", "surface", "height", "reference", "amp_rel", "amplitude", "technique", "options",
                 "option_scene", "size", "tessellation", "displace_tessellation", "pixels", "triangles", "full_ms",
                 "reshade_ms", "peak_full_mb", "peak_reshade_mb", "err_mean_deg", "err_p99_deg", "err_max_deg",
                 "img_mean", "img_p99", "img_max", "samples", "gradient", "blur", "mip", "aa_mean", "aa_p99", "aa_max",
                 "pareto_angle", "pareto_image", "pareto_angle_full",
                 "pareto_image_full", "pareto_filtered")
SCALING_COLUMNS = ("kind", "technique", "size", "pixels", "covered", "tessellation", "displace_tessellation", "triangles",
                   "full_ms", "reshade_ms", "peak_full_mb", "peak_reshade_mb")
DPI = 96
COLOURS = {name: t.colour for name, t in TECHNIQUES.items()}  # each technique module's own


def _finite(x) -> bool:
    return isinstance(x, (int, float)) and math.isfinite(x)


def _cell(x) -> str:
    """CSV cell: floats with 6 significant digits, NaN (not applicable) as empty."""
    if isinstance(x, float):
        return f"{x:.6g}" if math.isfinite(x) else ""
    return str(x)


def write_csv(path: Path, rows: list[dict], columns) -> Path:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(columns)
        for r in rows:
            w.writerow([_cell(r.get(c, "")) for c in columns])
    return path


ANGLE_ONLY_NORMAL = {"renorm", "emboss shift"}
QUIET_GROUPS = {"gradient"}  # option groups whose points are labelled on the plot only where on a Pareto front  # option groups that do not change the shading normal
PANELS = (("err_p99_deg", "reshade_ms", "pareto_angle"), ("img_mean", "reshade_ms", "pareto_image"),
          ("err_p99_deg", "full_ms", "pareto_angle_full"), ("img_mean", "full_ms", "pareto_image_full"))


def panel_points(rows: list[dict], error: str) -> list[dict]:
    """The distinct option-scene configurations shown in a panel of ``error``."""
    pts = plot_points(rows)
    if error == "err_p99_deg":
        pts = [r for r in pts if r["group"] not in ANGLE_ONLY_NORMAL]
    return [r for r in pts if _finite(r[error])]


def mark_pareto(rows: list[dict]) -> None:
    """Set the Pareto flags (1 or 0) of every panel on the option-scene rows, "" elsewhere.

    A row that is not drawn in a panel (a duplicate, or a light-only option in an angle
    panel) takes the flag of the configuration it duplicates, or 0.
    """
    for error, time_, key in PANELS:
        pts = panel_points(rows, error)
        front = pareto_front([r[time_] for r in pts], [r[error] for r in pts])
        on = {r["id"] for r, f in zip(pts, front) if f}
        shown = {r["id"] for r in pts}
        for r in rows:
            if not r["option_scene"]:
                r[key] = ""
            else:
                r[key] = 1 if r["id"] in on and (r["group"] not in ANGLE_ONLY_NORMAL or error != "err_p99_deg") else 0
                if r["id"] not in shown:
                    r[key] = 0


def mark_pareto_filtered(rows: list[dict]) -> None:
    """``pareto_filtered``: 1 on the front of filtered image error against full-render time (samples rows)."""
    pts = [r for r in rows if r["group"] == "samples" and _finite(r.get("aa_mean"))]
    front = pareto_front([r["full_ms"] for r in pts], [r["aa_mean"] for r in pts]) if pts else []
    on = {id(r) for r, f in zip(pts, front) if f}
    for r in rows:
        r["pareto_filtered"] = (1 if id(r) in on else 0) if r["group"] == "samples" else ""


def convergence_rates(rows: list[dict]) -> dict:
    """Per technique of the samples group: the exponent p of aa_mean = c N^-p (least squares on log-log, N < 16)."""
    from .measure import fit_exponent

    out = {}
    for t in dict.fromkeys(_series(r) for r in rows if r["group"] == "samples"):
        rs = [r for r in rows if r["group"] == "samples" and _series(r) == t and _finite(r["aa_mean"])
              and r["aa_mean"] > 0]
        if len(rs) >= 2:
            out[t] = -fit_exponent([r["samples"] for r in rs], [r["aa_mean"] for r in rs])[0]
    return out


def _series(r) -> str:
    """A samples-axis series: the technique, ``+mip`` with mip-mapped lookups."""
    return r["technique"] + ("+mip" if r.get("mip") == 1 else "")


def samples_table(rows) -> list[str]:
    rs = [r for r in rows if r["group"] == "samples"]
    ns = sorted({r["samples"] for r in rs})
    body = []
    for t in dict.fromkeys(_series(r) for r in rs):
        cells = []
        for n in ns:
            m = [r for r in rs if _series(r) == t and r["samples"] == n]
            cells.append(f"{_g(m[0]['aa_mean'])} ({_g(m[0]['full_ms'])} ms, {_g(m[0]['peak_full_mb'])} MB)"
                         + (" *" if m[0].get("pareto_filtered") == 1 else "") if m else "")
        rate = convergence_rates(rows).get(t, math.nan)
        body.append([f"`{t}`"] + cells + [_g(rate)])
    return _table(["technique"] + [f"N = {n}" for n in ns] + ["rate p (err ~ N^-p)"], body)


def operator_table(orows) -> list[str]:
    """Relative RMS gradient error per (height, texels, noise) row and (operator, blur) column; best in bold."""
    from .operators import winners

    cols = list(dict.fromkeys((r["operator"], r["blur"]) for r in orows))
    keys = list(dict.fromkeys((r["height"], r["texels"], r["noise"]) for r in orows))
    best = winners(orows)
    body = []
    for k in keys:
        cells = []
        for op, b in cols:
            m = [r for r in orows if (r["height"], r["texels"], r["noise"], r["operator"], r["blur"]) == (*k, op, b)]
            v = _g(m[0]["rel_err"]) if m else ""
            if m and best[k] is m[0]:
                v = f"**{v}**"
            cells.append(v)
        body.append([k[0], f"{k[1]}²", _g(k[2])] + cells)
    return _table(["height", "texels", "noise σ"] + [f"{op}{f' b{b:g}' if b else ''}" for op, b in cols], body)


def plot_points(rows: list[dict]) -> list[dict]:
    """One row per distinct measured configuration of the option scene (first label wins)."""
    seen, out = set(), []
    for r in rows:
        if r["option_scene"] and r["id"] not in seen:
            seen.add(r["id"])
            out.append(r)
    return out


# ----------------------------------------------------------------------------- Markdown


def _g(x, digits=3) -> str:
    if not _finite(x):
        return "–"
    if x == 0:
        return "0"
    if abs(x) >= 100:
        return f"{x:.0f}"
    return f"{x:.{digits}g}"


def _table(header, body) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" if i == 0 else "--:" for i in range(len(header))) + "|"]
    out += ["| " + " | ".join(row) + " |" for row in body]
    return out


def _config_cells(r) -> list[str]:
    star = " ".join(tag for key, tag in (("pareto_angle", "A"), ("pareto_image", "I"), ("pareto_angle_full", "Af"),
                                         ("pareto_image_full", "If")) if r.get(key) == 1)
    return [_g(r["reshade_ms"]), _g(r["full_ms"]), _g(r["peak_full_mb"]), _g(r["err_mean_deg"]), _g(r["err_p99_deg"]),
            _g(r["err_max_deg"]), _g(r["img_mean"]), _g(r["img_p99"]), star]


CONFIG_HEADER = ["re-shade ms", "full ms", "peak MB", "err mean °", "err p99 °", "err max °", "img mean", "img p99",
                 "Pareto"]


def technique_table(rows) -> list[str]:
    body = [[f"`{r['technique']}`"] + _config_cells(r) for r in rows if r["group"] == "scenes" and r["option_scene"]]
    return _table(["technique"] + CONFIG_HEADER, body)


def amplitude_table(rows, value: str) -> list[str]:
    """Rows scene x technique, columns the amplitudes: ``value`` (a column name) per cell."""
    grid = [r for r in rows if r["group"] == "scenes"]
    amps = sorted({r["amp_rel"] for r in grid})
    scenes = []
    for r in grid:
        k = (r["surface"], r["height"])
        if k not in scenes:
            scenes.append(k)
    body = []
    for surface, height in scenes:
        for t in dict.fromkeys(r["technique"] for r in grid):
            cells = []
            for a in amps:
                m = [r for r in grid if (r["surface"], r["height"], r["technique"], r["amp_rel"]) == (surface, height, t, a)]
                cells.append(_g(m[0][value]) if m else "")
            if any(c not in ("", "–") for c in cells):
                body.append([f"{surface}, {height}", f"`{t}`"] + cells)
    return _table(["scene", "technique"] + [f"a = {a:g} r" for a in amps], body)


def option_tables(rows) -> list[str]:
    out = []
    groups = [g for g in dict.fromkeys(r["group"] for r in rows) if g != "scenes"]
    for g in groups:
        rs = [r for r in rows if r["group"] == g]
        out += [f"### {g}", ""]
        out += _table(["configuration", "technique"] + CONFIG_HEADER,
                      [[r["label"], f"`{r['technique']}`"] + _config_cells(r) for r in rs])
        out.append("")
    return out


def scaling_tables(srows, fits) -> list[str]:
    body = [[r["kind"], f"`{r['technique']}`", f"{r['size']}²", r["tessellation"] if r["kind"] != "displace tessellation"
             else r["displace_tessellation"], str(r["pixels"]), str(r["triangles"]), _g(r["full_ms"]), _g(r["reshade_ms"]),
             _g(r["peak_full_mb"])] for r in srows]
    out = _table(["kind", "technique", "image", "tessellation", "pixels", "triangles", "full ms", "re-shade ms", "peak MB"],
                 body)
    out += ["", "Fitted exponent p of cost = c · work^p (least squares on log-log):", ""]
    kinds = list(dict.fromkeys((f["kind"], f["technique"], f["work"], f["range"]) for f in fits))
    fbody = []
    for kind, tech, work, rng in kinds:
        p = {f["cost"]: f["exponent"] for f in fits if (f["kind"], f["technique"]) == (kind, tech)}
        fbody.append([kind, f"`{tech}`", f"{work} {rng}", f"{p.get('full_ms', math.nan):.2f}",
                      f"{p.get('reshade_ms', math.nan):.2f}", f"{p.get('peak_full_mb', math.nan):.2f}"])
    out += _table(["varied", "technique", "work", "p full render", "p re-shade", "p peak memory"], fbody)
    return out


def markdown(rows, srows, fits, meta, orows=()) -> str:
    lines = [
        f"# Speed and accuracy: `bump-explorer bench trade` ({meta['mode']})",
        "",
        f"{meta['machine']}; images {meta['size']}²; times are medians of {meta['repeats_full']} full renders "
        f"(fresh renderer) and {meta['repeats_reshade']} re-shades (light moved, warm cache); peak memory is "
        "tracemalloc's peak over one full render, MB. Errors: angle between the shading normal and the exact "
        "displaced-surface normal per covered pixel (degrees); image difference: largest channel of "
        "|rgb − reference| × 255, where the reference is the exact displaced normal lit the same way at the same "
        "pixels. Pareto: on the front of p99 angle error (A) or mean image difference (I) against re-shade time, "
        "and against full-render time (Af, If); errors within 2% count as equal; light-only options (renorm, "
        "emboss shift) are not on the angle fronts. "
        f"Run time {meta['seconds']:.0f} s.",
        "",
        f"## Every technique on the option scene (sphere, waves, a = {meta['option_amplitude']:g})",
        "",
        *technique_table(rows),
        "",
        "## p99 angle error (degrees) against amplitude (r: radius of curvature, sphere 1, torus tube 0.4)",
        "",
        *amplitude_table(rows, "err_p99_deg"),
        "",
        "## Max angle error (degrees) against amplitude",
        "",
        *amplitude_table(rows, "err_max_deg"),
        "",
        "## Mean image difference (1/255) against amplitude",
        "",
        *amplitude_table(rows, "img_mean"),
        "",
        f"## Options, on the option scene (sphere, waves, a = {meta['option_amplitude']:g})",
        "",
        *option_tables(rows),
        "## Scaling (sphere, waves)",
        "",
        f"Medians of {meta['scale_repeats'][0]} full renders and {meta['scale_repeats'][1]} re-shades per point. "
        "Work is the image's pixel count for sizes, the triangle count for tessellations.",
        "",
        *scaling_tables(srows, fits),
        "",
    ]
    if any(r["group"] == "samples" for r in rows):
        lines += [
            "## Samples per pixel (sphere, bricks, its own size)",
            "",
            "Filtered image error (mean over the pixels either picture covers, 1/255): the picture at N x N "
            "stratified samples per pixel, box-filtered, against the exact displaced normal lit at 16 x 16 samples "
            "and box-filtered; in brackets the full-render time and peak memory; * on the Pareto front of filtered "
            "error against full-render time across every technique and N. The rate p is fitted over the N measured "
            "(the reference's own 16 x 16 sampling error is not removed, so the last N flatter).",
            "",
            *samples_table(rows),
            "",
        ]
    if orows:
        lines += [
            "## Gradient operators (no rendering)",
            "",
            "Relative RMS error of (Bu, Bv) at 4000 random points: the waves (k = 4) as an n² image with gaussian "
            "noise σ on the heights, against the analytic gradient; the brick averaged down to n², against the "
            "central difference of the full 512² image. Columns: operator, `b` = gaussian blur in texels before it; "
            "the smallest error of each row in bold.",
            "",
            *operator_table(orows),
            "",
        ]
    return "\n".join(lines)


# ----------------------------------------------------------------------------- plot


def plot(path: Path, rows: list[dict], meta) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    has_samples = any(r["group"] == "samples" and _finite(r.get("aa_mean")) for r in rows)
    fig, axes = plt.subplots(3 if has_samples else 2, 2, figsize=(15, 19.5 if has_samples else 13), dpi=DPI,
                             squeeze=False)
    ylabels = {"err_p99_deg": "p99 angle error vs exact displaced normal (°)",
               "img_mean": "mean image difference vs reference shading (1/255)"}
    xlabels = {"reshade_ms": "median re-shade time, ms (light moved, warm cache)",
               "full_ms": "median full-render time, ms (fresh renderer)"}
    for ax, (error, time_, key) in zip((axes[0, 0], axes[0, 1], axes[1, 0], axes[1, 1]), PANELS):
        sel = [r for r in panel_points(rows, error) if _finite(r[time_])]
        t = np.array([r[time_] for r in sel])
        e = np.maximum(np.array([r[error] for r in sel]), 1e-7)
        front = np.array([r[key] == 1 for r in sel], dtype=bool)
        order = np.argsort(t[front])
        ax.step(t[front][order], e[front][order], where="post", color="black", lw=1.0, alpha=0.5, zorder=2)
        ax.scatter(t[front], e[front], s=95, facecolors="none", edgecolors="black", linewidths=1.1, zorder=4)
        colours = [COLOURS.get(r["technique"], "black") for r in sel]
        ax.scatter(t, e, s=26, c=colours, zorder=3, edgecolors="white", linewidths=0.5)
        ax.set_xscale("log")
        ax.set_yscale("log")
        _pad_limits(ax, t, e)
        ax.set_xlabel(xlabels[time_], fontsize=11)
        ax.set_ylabel(ylabels[error], fontsize=11)
        ax.grid(True, which="major", alpha=0.3)
        ax.grid(True, which="minor", alpha=0.08)
        _labels(fig, ax, t, e, sel, colours, front)
    if has_samples:
        _plot_samples(axes[2], rows)
    handles = [Line2D([], [], ls="", marker="o", color=c, label=tech) for tech, c in COLOURS.items()]
    handles.append(Line2D([], [], ls="-", marker="o", color="black", mfc="none", ms=9, alpha=0.7,
                          label="Pareto front (nothing both faster and more accurate)"))
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=11, frameon=False)
    fig.suptitle(f"Speed against accuracy: every configuration on a sphere with waves, a = {meta['option_amplitude']:g}, "
                 f"{meta['size']}² pixels ({meta['mode']} run; +n: n more configurations at the same spot)", fontsize=12)
    fig.tight_layout(rect=(0, 0.025 if not has_samples else 0.017, 1, 1))
    buf = io.BytesIO()
    fig.savefig(buf, dpi=DPI, format="png")
    plt.close(fig)
    _write_small_png(path, buf)
    return path


def _plot_samples(axes, rows) -> None:
    """Filtered image error against full-render time and peak memory, a line per technique through N."""
    rs = [r for r in rows if r["group"] == "samples" and _finite(r.get("aa_mean"))]
    for ax, cost, xlabel in ((axes[0], "full_ms", "median full-render time, ms (samples rendered as pixels)"),
                             (axes[1], "peak_full_mb", "peak memory of one full render, MB")):
        for t in dict.fromkeys(_series(r) for r in rs):
            tr = sorted((r for r in rs if _series(r) == t), key=lambda r: r["samples"])
            x = [max(r[cost], 1e-6) for r in tr]
            y = [max(r["aa_mean"], 1e-6) for r in tr]
            ax.plot(x, y, "--s" if t.endswith("+mip") else "-o", color=COLOURS.get(tr[0]["technique"], "black"), ms=5,
                    lw=1.2, label=t)
            if t.endswith("+mip"):
                ax.annotate("blinn+mip", (x[0], y[0]), xytext=(-60, -12), textcoords="offset points", fontsize=8,
                            color=COLOURS["blinn"])
            for r, xi, yi in zip(tr, x, y):
                ax.annotate(f"{r['samples']}²", (xi, yi), xytext=(4, 3), textcoords="offset points", fontsize=8,
                            color=COLOURS.get(r["technique"], "black"),
                            fontweight="bold" if r.get("pareto_filtered") == 1 else "normal")
        if cost == "full_ms":
            front = [r for r in rs if r.get("pareto_filtered") == 1]
            front.sort(key=lambda r: r[cost])
            ax.step([r[cost] for r in front], [r["aa_mean"] for r in front], where="post", color="black", lw=1.0,
                    alpha=0.5)
            ax.scatter([r[cost] for r in front], [r["aa_mean"] for r in front], s=95, facecolors="none",
                       edgecolors="black", linewidths=1.1, zorder=4)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(xlabel, fontsize=11)
        ax.set_ylabel("filtered image error vs 16×16 reference (1/255)", fontsize=11)
        ax.set_title(f"samples per pixel N×N: sphere with bricks, {rs[0]['size']}² pixels (dashed: blinn, mip-mapped)",
                     fontsize=11)
        ax.grid(True, which="major", alpha=0.3)
        ax.grid(True, which="minor", alpha=0.08)


def _write_small_png(path: Path, buf) -> None:
    """Save the plot with an adaptive 256-colour palette: a third of the size, no visible loss for a chart."""
    from PIL import Image

    buf.seek(0)
    with Image.open(buf) as im:
        im.convert("RGB").quantize(colors=256, method=Image.Quantize.MEDIANCUT).save(path, format="PNG", optimize=True)


def _pad_limits(ax, t, e) -> None:
    """Log-axis limits with room for labels on the right."""
    lt, le = np.log10(t), np.log10(e)
    ax.set_xlim(10 ** (lt.min() - 0.15), 10 ** (lt.max() + 0.4 * max(lt.max() - lt.min(), 0.5)))
    ax.set_ylim(10 ** (le.min() - 0.25), 10 ** (le.max() + 0.25))


def _clusters(xy: np.ndarray, sel: list[dict], radius: float = 11.0) -> list[list[int]]:
    """Greedy clusters of points of one technique closer than ``radius`` pixels; defaults (group "scenes") lead."""
    order = sorted(range(len(sel)), key=lambda i: (sel[i]["group"] != "scenes", i))
    clusters: list[list[int]] = []
    for i in order:
        for c in clusters:
            if sel[c[0]]["technique"] == sel[i]["technique"] and np.hypot(*(xy[i] - xy[c[0]])) < radius:
                c.append(i)
                break
        else:
            clusters.append([i])
    return clusters


def _labels(fig, ax, t, e, sel, colours, front) -> None:
    """Label every cluster of points, pushing overlapping labels apart (a small repulsion in pixels).

    Each label starts just right of its point; labels that overlap another label or
    sit on another point are pushed apart vertically (and a little sideways) while a
    spring pulls each back to its point. A thin leader joins a label moved away.
    """
    fig.canvas.draw()
    size = 8.0
    px = size * fig.dpi / 72.0
    xy_all = ax.transData.transform(np.column_stack((t, e)))
    groups = _clusters(xy_all, sel)
    lead = [g[0] for g in groups]
    texts = [sel[g[0]]["label"] + (f" +{len(g) - 1}" if len(g) > 1 else "") for g in groups]
    bold = [bool(front[g].any()) for g in groups]
    xy = xy_all[lead]
    wh = np.array([[0.56 * px * len(s) + 2, 1.3 * px] for s in texts])
    anchor = xy + np.array([7.0, 0.0])
    pos = anchor.copy()
    pos[:, 0] += wh[:, 0] / 2
    target = pos.copy()
    bbox = ax.get_window_extent()
    n = len(texts)
    idx = np.arange(n)
    for _ in range(500):
        force = 0.05 * (target - pos)
        d = pos[:, None, :] - pos[None, :, :]
        overlap_x = (wh[:, None, 0] + wh[None, :, 0]) / 2 + 1 - np.abs(d[..., 0])
        overlap_y = (wh[:, None, 1] + wh[None, :, 1]) / 2 + 1 - np.abs(d[..., 1])
        hit = (overlap_x > 0) & (overlap_y > 0) & (idx[:, None] != idx[None, :])
        side = np.where(d[..., 1] != 0, np.sign(d[..., 1]), np.sign(idx[:, None] - idx[None, :]))
        force[:, 1] += np.sum(np.where(hit, 0.45 * overlap_y * side, 0.0), axis=1)
        force[:, 0] += np.sum(np.where(hit, 0.05 * overlap_x * np.sign(d[..., 0] + 1e-9), 0.0), axis=1)
        dp = pos[:, None, :] - xy_all[None, :, :]  # label i against every point j
        ox = wh[:, None, 0] / 2 + 4 - np.abs(dp[..., 0])
        oy = wh[:, None, 1] / 2 + 4 - np.abs(dp[..., 1])
        on = (ox > 0) & (oy > 0)
        force[:, 1] += np.sum(np.where(on, 0.4 * oy * np.where(dp[..., 1] >= 0, 1.0, -1.0), 0.0), axis=1)
        pos += np.clip(force, -5, 5)
        pos[:, 0] = np.clip(pos[:, 0], bbox.x0 + wh[:, 0] / 2, bbox.x1 - wh[:, 0] / 2)
        pos[:, 1] = np.clip(pos[:, 1], bbox.y0 + wh[:, 1] / 2, bbox.y1 - wh[:, 1] / 2)
    for k in range(n):
        i = lead[k]
        if sel[i]["group"] in QUIET_GROUPS and not bold[k]:
            continue  # many points of one sweep: only its Pareto points are named (every row is in trade.md)
        left = pos[k] - np.array([wh[k, 0] / 2, 0.0])
        offset = (left - xy[k]) * 72.0 / fig.dpi
        far = np.hypot(*(left - anchor[k])) > 5
        ax.annotate(texts[k], (t[i], e[i]), xytext=tuple(offset), textcoords="offset points", fontsize=size,
                    color=colours[i], va="center", ha="left", fontweight="bold" if bold[k] else "normal",
                    arrowprops=dict(arrowstyle="-", lw=0.4, color="0.6", shrinkA=0, shrinkB=3) if far else None)


OPERATOR_COLUMNS = ("height", "texels", "noise", "operator", "blur", "rel_err")


def write_outputs(out: Path, rows, srows, fits, meta, orows=()) -> list[Path]:
    mark_pareto(rows)
    mark_pareto_filtered(rows)
    paths = [write_csv(out / "trade.csv", rows, TRADE_COLUMNS), write_csv(out / "scaling.csv", srows, SCALING_COLUMNS)]
    if orows:
        paths.append(write_csv(out / "operators.csv", list(orows), OPERATOR_COLUMNS))
    md = out / "trade.md"
    md.write_text(markdown(rows, srows, fits, meta, orows))
    paths.append(md)
    paths.append(plot(out / "trade.png", rows, meta))
    return paths
