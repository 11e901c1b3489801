"""Pixel filtering (view.samples) and gradient operators for image heights (issue 14)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from explorer.bench.measure import filtered_image_errors, filtered_reference
from explorer.cli import main
from explorer.heights import GRADIENT_NAMES, ImageHeight, Waves, derivative_maps, rasterize_height
from explorer.render import Renderer
from explorer.render.renderer import FilteredFrame, Frame, box_average
from explorer.scene import MAX_PIXELS, Scene
from explorer.texture import texel_centres

REFERENCES = Path(__file__).parent / "reference" / "render"


# ----------------------------------------------------------------------------- samples per pixel


def test_one_sample_is_todays_picture_bit_for_bit():
    """samples=1 takes the pixel-centre path: the same object type and the same bytes as without the field,
    and the stored reference image still matches with its stated tolerance (never rewritten here)."""
    from test_cli_render import REFERENCE_SCENES

    for name, scene in REFERENCE_SCENES.items():
        f = Renderer().render(scene.replace(samples=1))
        assert type(f) is Frame
        assert np.array_equal(f.rgb, Renderer().render(scene).rgb)
        assert np.array_equal(box_average(f.rgb, 1).astype(np.float32), f.rgb)
        stored = np.asarray(Image.open(REFERENCES / f"{name}.png").convert("RGB"), dtype=np.int16)
        diff = np.abs(f.to_uint8().astype(np.int16) - stored)
        assert diff.mean() < 0.5 and np.mean(diff > 23) < 0.002, name


def test_cli_samples_1_writes_the_same_png(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["render", "--size", "48", "-o", str(a)]) == 0
    assert main(["render", "--size", "48", "--samples", "1", "-o", str(b)]) == 0
    assert a.read_bytes() == b.read_bytes()


def test_filtered_frame_is_the_box_average_with_the_background_counted():
    scene = Scene(size=(20, 16), samples=3, height="waves")
    r = Renderer()
    f = r.render(scene)
    fine = r.render(scene.replace(size=(60, 48), samples=1))
    assert isinstance(f, FilteredFrame) and f.rgb.shape == (16, 20, 3) and f.rgb.dtype == np.float32
    blocks = fine.rgb.astype(np.float64).reshape(16, 3, 20, 3, 3).mean(axis=(1, 3))
    assert np.allclose(f.rgb, blocks, atol=1e-6)
    cov = fine.mask.reshape(16, 3, 20, 3).mean(axis=(1, 3))
    assert np.allclose(f.coverage, cov)
    assert np.array_equal(f.mask, cov > 0)
    edge = (cov > 0) & (cov < 1)
    assert edge.any()  # the silhouette: partly covered pixels blend the background in
    # the error map: per pixel, the mean of the per-sample errors over its covered samples
    err_fine = fine.raster.scatter(fine.error_deg, np.nan).reshape(16, 3, 20, 3)
    per_pixel = err_fine.transpose(0, 2, 1, 3).reshape(16, 20, 9)
    hit = ~np.isnan(per_pixel)
    mean = np.nansum(per_pixel, -1)[f.mask] / hit.sum(-1)[f.mask]
    assert np.allclose(f.raster.scatter(f.error_deg, np.nan)[f.mask], mean)
    b = f.buffers()
    assert b["rgb"].shape == (16, 20, 3) and b["coverage"].shape == (16, 20)


def test_samples_are_bounded_and_counted_against_the_memory_budget():
    for bad in (0, 9, 2.5, True):
        with pytest.raises(ValueError, match="samples per pixel"):
            Scene(samples=bad)
    side = int(np.sqrt(MAX_PIXELS)) // 2
    Scene(size=(side, side), samples=2)
    with pytest.raises(ValueError, match="memory budget"):
        Scene(size=(side, side), samples=3)


def _errors_by_samples(scene, ns, technique="blinn"):
    ref = filtered_reference(scene)
    r = Renderer()
    return [filtered_image_errors(r.render(scene.replace(samples=n, technique=technique)).rgb, ref)[0] for n in ns]


@pytest.mark.parametrize("technique", ["blinn", "normal-map"])
def test_error_against_the_filtered_reference_falls_as_samples_grow(technique):
    """Waves of 24 bumps on a 32-pixel plane alias badly at one sample; the box filter converges as N^-2
    (the midpoint rule on a smooth integrand), against 16 x 16 samples of the exact displaced normal."""
    scene = Scene(surface="plane", height="waves", k=24, size=(32, 32))
    ns = (1, 2, 4, 8)
    e = _errors_by_samples(scene, ns, technique)
    assert all(a > b for a, b in zip(e, e[1:])), e
    assert e[0] > 20 * e[-1]
    rate = -np.polyfit(np.log(ns[:3]), np.log(e[:3]), 1)[0]
    assert 1.6 < rate < 2.6, (rate, e)


def test_bricks_on_the_sphere_converge_too():
    e = _errors_by_samples(Scene(height="brick", size=(32, 32)), (1, 2, 4))
    assert e[0] > 2 * e[1] > 2 * e[2] * 0.9 and e[0] > 3.0  # at one sample bricks alias by several 1/255


# ----------------------------------------------------------------------------- gradient operators


def _ramp(w=64, h=32, a=0.7, b=-0.3, wrap=(False, False)):
    uv = texel_centres(w, h)
    return ImageHeight(a * uv[..., 0] + b * uv[..., 1], wrap=wrap), a, b


@pytest.mark.parametrize("operator", GRADIENT_NAMES)
@pytest.mark.parametrize("blur", [0.0, 1.5])
def test_every_operator_gives_the_ramps_slope_exactly(operator, blur):
    """B = a u + b v on a 64 x 32 clamped image: Bu = a and Bv = b at every interior point, whatever the
    operator and blur (the scale 1/(2 sum s) x texels per unit is right in both directions)."""
    img, a, b = _ramp()
    f = img.with_gradient(operator, blur)
    rng = np.random.default_rng(1)
    margin = 0.25 if blur else 0.07  # away from the clamped border (the blur reaches 4 sigma = 6 texels)
    uv = margin + (1 - 2 * margin) * rng.random((200, 2))
    bu, bv = f.gradient(uv)
    assert np.allclose(bu, a, atol=1e-12) and np.allclose(bv, b, atol=1e-12)


def test_operators_match_scikit_images_kernels_after_our_scale():
    """skimage's sobel/scharr/prewitt along an axis are our cross smoothing times [1, 0, -1] / 2
    (unnormalized difference over normalized weights): ours = theirs x W (u) and x H (v), up to sign."""
    from skimage import filters

    rng = np.random.default_rng(2)
    img = rng.random((24, 40))
    for name in ("sobel", "scharr", "prewitt"):
        bu, bv = derivative_maps(img, name, 0.0, (True, True))
        edge = getattr(filters, name)
        su = edge(img, axis=1, mode="wrap")
        sv = edge(img, axis=0, mode="wrap")
        ratio_u = np.polyfit(su.ravel(), bu.ravel(), 1)[0]
        ratio_v = np.polyfit(sv.ravel(), bv.ravel(), 1)[0]
        assert np.allclose(bu, ratio_u * su, atol=1e-9) and np.allclose(bv, ratio_v * sv, atol=1e-9), name
        assert abs(abs(ratio_u) - 40 / 2) < 1e-6 * 40 or abs(abs(ratio_u) - 40) < 1e-6 * 40, (name, ratio_u)


def _wave_error(operator, n, noise=0.0, blur=0.0, seed=0):
    waves = Waves(k=4)
    img = rasterize_height(waves, n).values
    if noise:
        img = img + np.random.default_rng(seed).normal(0.0, noise, img.shape)
    f = ImageHeight(img, operator=operator, blur=blur)
    uv = np.random.default_rng(7).random((4000, 2))
    bu, bv = f.gradient(uv)
    tu, tv = waves.gradient(uv)
    return np.sqrt(np.mean((bu - tu) ** 2 + (bv - tv) ** 2)) / np.sqrt(np.mean(tu ** 2 + tv ** 2))


@pytest.mark.parametrize("operator", GRADIENT_NAMES)
def test_operator_error_on_the_waves_is_second_order(operator):
    ns = (32, 64, 128, 256)
    e = [_wave_error(operator, n) for n in ns]
    order = -np.polyfit(np.log(ns), np.log(e), 1)[0]
    assert 1.9 < order < 2.1, (operator, e)


def test_without_noise_central_wins_with_noise_the_smoothing_operators_do():
    clean = {op: _wave_error(op, 64) for op in GRADIENT_NAMES}
    assert clean["central"] < clean["scharr"] < clean["sobel"] < clean["prewitt"]
    noisy = {op: _wave_error(op, 256, noise=0.01) for op in GRADIENT_NAMES}
    assert noisy["prewitt"] < noisy["sobel"] < noisy["scharr"] < noisy["central"]
    # noise gain sqrt(sum s^2) relative to central: Sobel sqrt(6)/4, as derived in ImageHeight
    noise = np.random.default_rng(3).normal(0.0, 1.0, (256, 256))
    gain = {op: np.std(derivative_maps(noise, op)[0]) / 256 for op in GRADIENT_NAMES}
    assert abs(gain["central"] - 1 / np.sqrt(2)) < 0.01
    for op, s in (("sobel", 6 / 16), ("scharr", 118 / 256), ("prewitt", 3 / 9)):
        assert abs(gain[op] / gain["central"] - np.sqrt(s)) < 0.02, op
    # a blur of one texel costs detail on clean waves but cuts the noise
    assert _wave_error("central", 64, blur=1.0) > clean["central"]
    assert _wave_error("central", 256, noise=0.01, blur=1.0) < noisy["central"]


def test_operator_reaches_blinn_offset_map_and_baked_maps_and_the_compiled_twin_agrees():
    base = Scene(height="brick", size=(40, 40), gradient="sobel", blur=0.8)
    r, rn = Renderer(), Renderer(compiled=False)
    ctx = r.context(base)
    f = ctx.bump_field
    assert f.operator == "sobel" and f.blur == 0.8 and ctx.height.operator == "central"
    bu_c, bv_c = ctx.gradient
    bu_n, bv_n = rn.context(base).gradient
    assert np.allclose(bu_c, bu_n, rtol=0, atol=1e-10) and np.allclose(bv_c, bv_n, rtol=0, atol=1e-10)
    mu, mv = f.derivative_maps
    om = r.context(base.replace(technique="offset-map")).offset_map.texels
    assert np.allclose(om[..., 0], mu) and np.allclose(om[..., 1], mv)
    for t in ("blinn", "offset-map", "normal-map", "rotation"):
        plain = r.render(base.replace(technique=t, gradient="central", blur=0.0)).rgb
        sob = r.render(base.replace(technique=t)).rgb
        assert np.abs(plain - sob).max() > 2 / 255, t  # the operator changes the picture
        assert np.abs(sob - rn.render(base.replace(technique=t)).rgb).max() < 1e-5, t
    # the exact reference keeps the raw image: an operator's error is measured, not hidden
    assert ctx.exact_normal is r.context(base.replace(gradient="central", blur=0.0)).exact_normal


def test_analytic_heights_ignore_the_operator():
    s = Scene(height="waves", size=(24, 24))
    assert np.array_equal(Renderer().render(s).rgb, Renderer().render(s.replace(gradient="prewitt", blur=2.0)).rgb)


@pytest.mark.parametrize("args, message", [
    (["--samples", "9"], "samples per pixel"), (["--samples", "0"], "samples per pixel"),
    (["--gradient", "roberts"], "unknown gradient operator"), (["--blur", "-1"], "blur must be"),
    (["--blur", "nan"], "blur must be"), (["--size", "4096", "--samples", "2"], "memory budget"),
])
def test_bad_filter_options_give_one_error_line_and_exit_2(tmp_path, capsys, args, message):
    assert main(["render", *args, "-o", str(tmp_path / "x.png")]) == 2
    assert not (tmp_path / "x.png").exists()
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


# ----------------------------------------------------------------------------- mip-mapped lookups


def test_footprint_on_the_top_view_is_one_pixel_in_uv():
    """The top view shows the unit square 1 high, pixels square: d(u, v)/dx = (1/H, 0), d(u, v)/dy = (0, -1/H)."""
    ctx = Renderer().context(Scene(surface="plane", camera="top", height="brick", size=(64, 48)))
    fp = ctx.uv_footprint
    assert np.allclose(np.median(fp[:, 0], axis=0), (1 / 48, 0), atol=1e-9)
    assert np.allclose(np.median(fp[:, 1], axis=0), (0, -1 / 48), atol=1e-9)


def test_mip_pyramid_levels_are_box_averages_and_level_zero_is_todays_gradient():
    img = rasterize_height(Waves(k=3), 64)
    levels = img.derivative_pyramid
    assert [lv[0].shape for lv in levels] == [(64 >> i, 64 >> i) for i in range(7)]
    assert np.allclose(levels[1][0], levels[0][0].reshape(32, 2, 32, 2).mean(axis=(1, 3)))
    uv = np.random.default_rng(4).random((500, 2))
    assert np.allclose(img.gradient_lod(uv, np.zeros(500)), img.gradient(uv), atol=1e-9)
    half = img.gradient_lod(uv, np.full(500, 0.5))
    a, b = img.gradient_lod(uv, np.zeros(500)), img.gradient_lod(uv, np.ones(500))
    assert np.allclose(half, 0.5 * (np.asarray(a) + np.asarray(b)))
    # a footprint of a texel or less reads level 0: the top view at the image's own size changes nothing
    s = Scene(surface="plane", camera="top", height="brick", size=(64, 64))
    coarse = s.replace(height=_write(rasterize_height(Waves(k=3), 64)))
    assert np.abs(Renderer().render(coarse.replace(mip=True)).rgb - Renderer().render(coarse).rgb).max() < 1e-5


def test_mip_lookups_by_the_compiled_twin_equal_numpys_and_the_footprint_keeps_its_rule():
    """The renderer reads each mip level by the compiled bilinear lookup: the same (Bu, Bv) as numpy's, at
    every level blend; and its whole picture equals the one rendered with numpy only."""
    from explorer.render.context import level_sampler

    img = rasterize_height(Waves(k=3), 64)
    rng = np.random.default_rng(7)
    uv, lod = rng.random((2000, 2)), rng.uniform(-1, 8, 2000)
    compiled = level_sampler(img.wrap)
    assert compiled is not None  # the fast package's twin, not the reference's None
    for a, b in zip(img.gradient_lod(uv, lod), img.gradient_lod(uv, lod, compiled)):
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)
    scene = Scene(height="brick", size=(96, 96), mip=True)
    np.testing.assert_allclose(Renderer(compiled=True).render(scene).rgb, Renderer(compiled=False).render(scene).rgb,
                               atol=2e-6)


def _write(img):
    import tempfile

    from explorer.bench.measure import write_height_file

    return write_height_file(Path(tempfile.mkdtemp()) / "h.tif", img.values)


def test_mip_lowers_the_aliasing_of_bricks_on_the_sphere_at_one_sample():
    scene = Scene(height="brick", size=(48, 48))
    ref = filtered_reference(scene)
    r = Renderer()
    plain = filtered_image_errors(r.render(scene).rgb, ref)[0]
    mip = filtered_image_errors(r.render(scene.replace(mip=True)).rgb, ref)[0]
    two = filtered_image_errors(r.render(scene.replace(samples=2)).rgb, ref)[0]
    assert mip < 0.95 * plain and two < mip  # it helps, but less than 2 x 2 samples


def test_the_apps_default_picture_filters_the_pole_of_the_sphere_and_m_shows_point_sampling():
    """The app's default scene (the brick on the sphere, blinn) reads the heights at each pixel's footprint:
    at the pole, where the brick's texels shrink below a pixel, its error against the 4 x 4-supersampled render
    of the same scene is about half the raw point sampling's on average and a third at the 99th percentile
    (measured: mean 4.0 against 7.8, p99 27 against 90, of 255); ``P`` shows the point sampling and back."""
    from explorer.app.keymap import apply_key
    from explorer.app.state import AppState

    state = AppState()
    assert state.scene.mip and state.scene.technique == "blinn" and state.scene.surface == "sphere"
    raw = apply_key(state, "P")
    assert not raw.scene.mip and apply_key(raw, "P") == state
    r = Renderer()
    ref = np.asarray(r.render(state.scene.replace(samples=4)).rgb, dtype=np.float64)
    frame = r.render(state.scene)
    uv = np.full((*state.scene.size[::-1], 2), np.nan)
    uv.reshape(-1, 2)[frame.raster.index] = frame.raster.uv
    pole = uv[..., 1] > 0.9  # the top of the sphere, v -> 1
    assert pole.sum() > 2000  # the default camera sees it

    def error(scene):
        e = 255.0 * np.max(np.abs(np.asarray(r.render(scene).rgb, dtype=np.float64) - ref), axis=-1)[pole]
        return e.mean(), np.percentile(e, 99)

    (mean, p99), (raw_mean, raw_p99) = error(state.scene), error(raw.scene)
    assert mean < 0.6 * raw_mean and p99 < 0.4 * raw_p99, (mean, p99, raw_mean, raw_p99)
