"""``bench trade --quick``: outputs exist and are complete, and the measured trade has the properties it must.

One quick run (tiny images, ~15 s) is shared by the tests of this module. The
properties are ones the numbers could fail: Blinn's error grows as a^2, Dot3 without
renormalization is darker than with it, cube maps improve with size, central
differences converge as h^2 until round-off, image heights converge with resolution,
the displacement reference converges with its tessellation.
"""

from __future__ import annotations

import contextlib
import csv
import io
import math

import numpy as np
import pytest

from explorer.bench.measure import frame_errors, pareto_front, stats
from explorer.bench.report import SCALING_COLUMNS, TRADE_COLUMNS
from explorer.cli import main

NUMERIC = ("amp_rel", "amplitude", "size", "pixels", "triangles", "full_ms", "reshade_ms", "peak_full_mb", "peak_reshade_mb",
           "err_mean_deg", "err_p99_deg", "err_max_deg", "img_mean", "img_p99", "img_max")


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("trade")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = main(["bench", "trade", "--quick", "--out", str(out)])
    with open(out / "trade.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    with open(out / "scaling.csv", newline="") as f:
        srows = list(csv.DictReader(f))
    return {"status": status, "out": out, "stdout": buf.getvalue(), "rows": rows, "srows": srows}


def _num(x):
    return float(x) if x != "" else math.nan


def pick(rows, **where):
    got = [r for r in rows if all(r[k] == v for k, v in where.items())]
    assert got, f"no row with {where}"
    return got


def value(rows, column, **where):
    return _num(pick(rows, **where)[0][column])


def test_outputs_exist_with_every_column(run):
    assert run["status"] == 0
    out = run["out"]
    for name in ("trade.csv", "scaling.csv", "trade.md", "trade.png"):
        assert (out / name).stat().st_size > 0, name
    assert tuple(run["rows"][0].keys()) == TRADE_COLUMNS
    assert tuple(run["srows"][0].keys()) == SCALING_COLUMNS
    from PIL import Image

    with Image.open(out / "trade.png") as im:
        assert im.format == "PNG" and im.size[0] >= 1000 and im.size[1] >= 500
    md = (out / "trade.md").read_text()
    for heading in ("Every technique on the option scene", "p99 angle error (degrees) against amplitude", "### renorm",
                    "### tangent step", "### image resolution", "### displace tess", "Fitted exponent"):
        assert heading in md
    assert "bench trade (quick)" in run["stdout"] and "p = " in run["stdout"]


def test_every_number_is_finite(run):
    groups = {r["group"] for r in run["rows"]}
    assert {"scenes", "tangent step", "image resolution", "map size", "renorm", "float32", "emboss shift",
            "displace tess"} <= groups
    for r in run["rows"]:
        for c in NUMERIC:
            if r["technique"] == "emboss" and c.startswith("err_"):
                assert r[c] == "", "emboss has no normal, so no angle error"
                continue
            assert math.isfinite(float(r[c])), (r["group"], r["label"], c, r[c])
        assert float(r["full_ms"]) > 0 and float(r["reshade_ms"]) > 0 and float(r["peak_full_mb"]) > 0
    for r in run["srows"]:
        for c in ("pixels", "triangles", "full_ms", "reshade_ms", "peak_full_mb"):
            assert math.isfinite(float(r[c])) and float(r[c]) > 0


def test_blinn_error_grows_as_amplitude_squared(run):
    grid = [r for r in run["rows"] if r["group"] == "scenes" and r["technique"] == "blinn"]
    for surface in ("sphere", "torus"):
        for height in {r["height"] for r in grid}:
            rs = sorted((float(r["amp_rel"]), float(r["err_p99_deg"])) for r in grid
                        if r["surface"] == surface and r["height"] == height)
            errs = [e for _, e in rs]
            assert all(a < b for a, b in zip(errs, errs[1:])), (surface, height, rs)
            # The dropped a B dn/du term times the first-order tilt: error ~ a^2 for small a.
            (a0, e0), (a1, e1) = rs[0], rs[1]
            slope = math.log(e1 / e0) / math.log(a1 / a0)
            assert 1.7 < slope < 2.3, (surface, height, slope)


def test_no_bump_is_the_worst_normal(run):
    grid = [r for r in run["rows"] if r["group"] == "scenes"]
    for key in {(r["surface"], r["height"], r["amp_rel"]) for r in grid}:
        rs = [r for r in grid if (r["surface"], r["height"], r["amp_rel"]) == key and r["err_p99_deg"]]
        none = [float(r["err_p99_deg"]) for r in rs if r["technique"] == "none"][0]
        assert all(float(r["err_p99_deg"]) < none for r in rs if r["technique"] != "none"), key


def test_dot3_without_renormalization_is_worse(run):
    rows = run["rows"]
    for tag in ("", " @12x6"):
        none = value(rows, "img_mean", group="renorm", label=f"renorm none{tag}")
        norm = value(rows, "img_mean", group="renorm", label=f"normalize{tag}")
        assert none > 1.5 * norm, (tag, none, norm)
    # Larger triangles shorten the interpolated L more, so the darkening grows.
    assert value(rows, "img_mean", label="renorm none @12x6") > value(rows, "img_mean", label="renorm none")
    # Renormalizing L changes only the light: the normal, and so its angle error, is the same.
    assert value(rows, "err_p99_deg", label="renorm none") == value(rows, "err_p99_deg", label="normalize")


def test_cube_map_error_falls_with_cube_size(run):
    rows = run["rows"]
    for tag in ("", " @12x6"):
        rs = [r for r in rows if r["group"] == "renorm" and r["label"].startswith("cube ") and r["label"].endswith(tag)
              and (tag or "@" not in r["label"])]
        sizes_errs = sorted((int(r["label"].split()[1]), float(r["img_mean"])) for r in rs)
        assert len(sizes_errs) >= 3
        errs = [e for _, e in sizes_errs]
        assert all(a > b for a, b in zip(errs, errs[1:])), sizes_errs
        assert errs[-1] >= 0.9 * value(rows, "img_mean", label=f"normalize{tag}")  # a cube map only approximates normalize


def test_central_difference_tangents_converge_until_round_off(run):
    rows = run["rows"]
    err = {r["label"]: float(r["err_p99_deg"]) for r in pick(rows, group="tangent step")}
    analytic = value(rows, "err_p99_deg", group="scenes", technique="blinn", surface="sphere", height="waves",
                     amp_rel="0.01")
    assert err["h=0.1"] > err["h=0.03"] > err["h=0.001"]
    assert err["h=0.1"] / err["h=0.03"] > 5  # O(h^2) truncation: (0.1 / 0.03)^2 = 11 above the floor
    assert err["h=0.001"] == pytest.approx(analytic, rel=0.02)  # converged to the analytic tangents
    assert err["h=1e-14"] > 2 * err["h=1e-05"]  # round-off: eps |O| / h grows again


def test_image_heights_converge_with_resolution(run):
    rs = sorted((int(r["label"].split("²")[0]), float(r["err_p99_deg"])) for r in pick(run["rows"], group="image resolution"))
    errs = [e for _, e in rs]
    assert all(a > b for a, b in zip(errs, errs[1:])), rs
    assert all(r["reference"] == "analytic waves" for r in pick(run["rows"], group="image resolution"))


def test_displacement_reference_converges_with_tessellation(run):
    rs = sorted((int(r["label"].split()[1].split("x")[0]), float(r["err_p99_deg"])) for r in pick(run["rows"], group="displace tess"))
    errs = [e for _, e in rs]
    assert all(a > b for a, b in zip(errs, errs[1:])), rs


def test_float32_costs_no_accuracy_at_this_amplitude(run):
    rows = run["rows"]
    f64 = value(rows, "err_p99_deg", group="scenes", technique="blinn", surface="sphere", height="waves", amp_rel="0.01")
    f32 = value(rows, "err_p99_deg", group="float32", label="blinn f32")
    assert f32 == pytest.approx(f64, rel=0.05)


def test_pareto_front_is_marked_on_the_option_scene(run):
    opt = [r for r in run["rows"] if r["option_scene"] == "1"]
    assert all(r["pareto_angle"] in ("0", "1") for r in opt)
    assert all(r["pareto_angle"] == "" for r in run["rows"] if r["option_scene"] == "0")
    for col, err in (("pareto_angle", "err_p99_deg"), ("pareto_image", "img_mean")):
        rs = [r for r in opt if r[err]]
        on = [r for r in rs if r[col] == "1"]
        assert on
        most_accurate = min(float(r[err]) for r in rs)
        assert min(float(r[err]) for r in on) <= most_accurate * 1.02  # the most accurate point is always on it


def test_samples_axis_converges_against_the_filtered_reference(run):
    """More samples per pixel: the box-filtered picture approaches the 16 x 16 reference, for each technique."""
    rows = [r for r in run["rows"] if r["group"] == "samples"]
    assert {r["technique"] for r in rows} >= {"blinn", "normal-map"}
    assert {r["mip"] for r in rows} == {"0", "1"}
    for t in {(r["technique"], r["mip"]) for r in rows}:
        tr = sorted((r for r in rows if (r["technique"], r["mip"]) == t), key=lambda r: int(r["samples"]))
        aa = [_num(r["aa_mean"]) for r in tr]
        assert [int(r["samples"]) for r in tr] == [1, 2, 4]
        assert aa[0] > 2 * aa[1] > 2 * aa[2] and all(math.isfinite(a) for a in aa), (t, aa)
    assert any(r["pareto_filtered"] == "1" for r in rows)
    md = (run["out"] / "trade.md").read_text()
    assert "## Samples per pixel" in md and "rate p" in md


def test_gradient_axis_and_operator_table(run):
    """The operator rows are on the option scene; with noise a smoothing operator beats the central difference
    at 64^2 in the no-render study, while on clean waves the central difference wins."""
    g = [r for r in run["rows"] if r["group"] == "gradient"]
    assert {r["gradient"] for r in g} == {"central", "sobel", "scharr", "prewitt"} and all(r["option_scene"] == "1" for r in g)
    clean = {r["gradient"]: _num(r["err_p99_deg"]) for r in g if r["label"].endswith("64² σ0") and float(r["blur"]) == 0}
    assert min(clean, key=clean.get) == "central", clean
    with open(run["out"] / "operators.csv", newline="") as f:
        orows = list(csv.DictReader(f))
    assert {r["height"] for r in orows} == {"waves", "brick"}
    best = min((r for r in orows if r["height"] == "waves" and r["texels"] == "64" and float(r["noise"]) == 0),
               key=lambda r: float(r["rel_err"]))
    assert best["operator"] == "central" and float(best["blur"]) == 0
    assert "## Gradient operators" in (run["out"] / "trade.md").read_text()


def test_pareto_front_definition():
    t = [1.0, 2.0, 3.0, 4.0, 1.5, 2.0, 1.05]
    e = [10.0, 1.0, 0.999, 0.5, 10.0, 1.0, 12.0]
    # (3, 0.999): within 2% of the error of (2, 1), and slower; (1.5, 10): slower than (1, 10) for the same
    # error; (1.05, 12): as fast as (1, 10) within 10%, and less accurate. Equal points are both on the front.
    assert pareto_front(t, e).tolist() == [True, True, False, True, False, True, False]
    # Equally fast (within 10%) and clearly more accurate wins: the slow-but-equal point drops out.
    assert pareto_front([1.0, 1.05], [10.0, 1.0]).tolist() == [False, True]


def test_scaling_rows_and_exponents(run):
    kinds = {r["kind"] for r in run["srows"]}
    assert kinds == {"size", "tessellation", "displace tessellation"}
    sizes = sorted({int(r["pixels"]) for r in run["srows"] if r["kind"] == "size"})
    assert len(sizes) >= 3
    lines = [line for line in run["stdout"].splitlines() if "p = " in line]
    assert len(lines) >= 6
    assert all(np.isfinite(float(line.split("p = ")[1].split()[0])) for line in lines)


def test_errors_agree_with_the_renderer_and_are_zero_on_the_plane():
    from explorer.render import Renderer
    from explorer.scene import Scene

    frame = Renderer().render(Scene(height="waves", amplitude=0.02, size=(48, 48)))
    e = frame_errors(frame)
    assert e.angle == pytest.approx(stats(frame.error_deg), rel=1e-9, abs=1e-12)
    # Blinn is exact on the plane: no angle error, and the picture equals the reference shading
    # up to the float32 rounding of the colours.
    plane = Renderer().render(Scene(surface="plane", camera="top", height="waves", amplitude=0.02, size=(48, 48)))
    e = frame_errors(plane)
    assert e.angle[2] < 1e-9 and e.image[2] < 1e-3
    # The image difference sees what the angle cannot: emboss has no normal but a picture.
    emb = frame_errors(Renderer().render(Scene(surface="plane", camera="top", height="waves", amplitude=0.02,
                                               size=(48, 48), technique="emboss")))
    assert math.isnan(emb.angle[0]) and emb.image[0] > 0.1


def test_bad_options_are_one_line_and_exit_2(tmp_path, capsys):
    assert main(["bench", "trade", "--quick", "--size", "2", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--size" in err[0]
    f = tmp_path / "file"
    f.write_text("")
    assert main(["bench", "trade", "--quick", "--out", str(f)]) == 2


def test_benchmark_plotters_draw_with_the_samples_asked_whatever_the_theme():
    """The peer frame's multisampling is explicit (under llvmpipe it makes the frame about four times dearer)."""
    import pyvista as pv

    from explorer.bench.peer import PEER_MULTI_SAMPLES, offscreen_plotter

    kept = pv.global_theme.multi_samples
    try:
        for theme, asked in ((0, PEER_MULTI_SAMPLES), (8, 0)):
            pv.global_theme.multi_samples = theme
            plotter = offscreen_plotter(32, asked)
            try:
                plotter.add_mesh(pv.Sphere())
                plotter.show(auto_close=False)
                drawn = plotter.render_window.GetMultiSamples()  # the OpenGL may give fewer (llvmpipe: 4)
                assert drawn == 0 if asked == 0 else drawn > 1
            finally:
                plotter.close()
    finally:
        pv.global_theme.multi_samples = kept


def test_flatness_line_states_growth_floor_and_verdict():
    """bench render's triangle-count verdict: the growth of ours and VTK's, and the floor a free scan and
    gather would leave, (coarsest whole + setup growth) / coarsest whole; flat only within 10 %."""
    from explorer.bench.render import flatness_line

    line = flatness_line([(576, 2.0, 3.0, 0.05), (9216, 2.5, 6.0, 0.10), (147456, 5.0, 18.0, 0.85)])
    assert "576 to 147456" in line and "grown 2.5x (VTK's 6.0x)" in line
    assert "from 0.05 to 0.85 ms" in line and "grown 1.40x" in line and line.endswith("not flat")
    assert flatness_line([(576, 2.0, 3.0, 0.05), (147456, 2.2, 9.0, 0.20)]).endswith("flat within 10 %")
