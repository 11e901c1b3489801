"""Height fields: procedural gradients, image sampling conventions, loading."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from _core_util import FAST, fit_slope, random_uv
from explorer.heights import (BUNDLED_IMAGES, Constant, Dimples, ImageHeight, Ripples, Waves, bundled_height,
                              load_image_height, make_height, rasterize_height)
from explorer.images import to_gray
from explorer.texture import sample_bilinear, texel_centres, texel_coords

PROCEDURAL = [Waves(), Waves(k=1), Ripples(), Dimples(), Dimples(k=3, radius=0.3)]
PROC_IDS = ["waves4", "waves1", "ripples", "dimples", "dimples3"]


def _central_gradient(field, uv, h):
    du = np.array([h, 0.0])
    dv = np.array([0.0, h])
    return (
        (field.height(uv + du) - field.height(uv - du)) / (2 * h),
        (field.height(uv + dv) - field.height(uv - dv)) / (2 * h),
    )


# ------------------------------------------------------------------ procedural fields


@pytest.mark.parametrize("field", PROCEDURAL, ids=PROC_IDS)
def test_analytic_gradient_matches_central_differences(field):
    uv = random_uv(400, seed=11, lo=0.0, hi=1.0)
    bu, bv = field.gradient(uv)
    cu, cv = _central_gradient(field, uv, 1e-6)
    scale = max(1.0, float(np.max(np.abs(np.concatenate((bu, bv))))))
    assert np.max(np.abs(cu - bu)) < 1e-6 * scale
    assert np.max(np.abs(cv - bv)) < 1e-6 * scale
    # Not vacuous: the fields really do slope.
    assert np.max(np.abs(bu)) > 1.0 and np.max(np.abs(bv)) > 1.0


@pytest.mark.parametrize("field", PROCEDURAL, ids=PROC_IDS)
@FAST
@given(u=st.floats(0, 1), v=st.floats(0, 1))
def test_analytic_gradient_matches_central_differences_hypothesis(field, u, v):
    uv = np.array([u, v])
    bu, bv = field.gradient(uv)
    cu, cv = _central_gradient(field, uv, 1e-6)
    scale = 2 * np.pi * getattr(field, "k", 1)
    scale = scale**2 if isinstance(field, (Ripples, Dimples)) else scale
    assert abs(cu - bu) < 1e-5 * scale and abs(cv - bv) < 1e-5 * scale


def test_waves_closed_form():
    uv = random_uv(50, seed=12, lo=0, hi=1)
    w = 2 * np.pi * 3
    f = Waves(k=3)
    np.testing.assert_allclose(f.height(uv), np.sin(w * uv[:, 0]) * np.sin(w * uv[:, 1]), atol=1e-15)
    # Zero on the grid lines u = i / (2k).
    assert np.max(np.abs(f.height(np.array([[1 / 6, 0.3], [0.5, 0.77], [0.2, 1 / 3]])))) < 1e-14


def test_ripples_smooth_at_centre():
    f = Ripples()
    bu, bv = f.gradient(np.array([0.5, 0.5]))
    assert bu == 0.0 and bv == 0.0
    assert f.height(np.array([0.5, 0.5])) == 1.0


def test_dimples_profile_and_periodicity():
    f = Dimples(k=5, radius=0.4)
    centres = (np.arange(5) + 0.5) / 5
    uu, vv = np.meshgrid(centres, centres)
    c = np.stack((uu, vv), axis=-1)
    np.testing.assert_allclose(f.height(c), -1.0, atol=1e-12)  # deepest at the cell centre
    assert np.all(f.height(np.array([[0.0, 0.0], [0.2, 0.4]])) == 0.0)  # cell corners and edges flat
    uv = random_uv(50, seed=13, lo=0, hi=1)
    np.testing.assert_allclose(f.height(uv + [0.2, 0.0]), f.height(uv), atol=1e-12)
    h = f.height(random_uv(1000, seed=14, lo=0, hi=1))
    assert h.min() >= -1.0 and h.max() <= 0.0


def test_constant_field():
    f = Constant(0.3)
    uv = random_uv(10)
    assert np.all(f.height(uv) == 0.3)
    bu, bv = f.gradient(uv)
    assert np.all(bu == 0) and np.all(bv == 0)


# ------------------------------------------------------------------ image conventions


def test_texel_centres_and_coords_agree():
    W, H = 5, 3
    c = texel_centres(W, H)
    assert c.shape == (H, W, 2)
    x, y = texel_coords(c, W, H)
    jj, ii = np.mgrid[0:H, 0:W]
    np.testing.assert_allclose(x, ii, atol=1e-12)
    np.testing.assert_allclose(y, jj, atol=1e-12)
    # Row 0 is near v = 1, column 0 near u = 0.
    assert c[0, 0, 1] == pytest.approx(1 - 0.5 / H) and c[0, 0, 0] == pytest.approx(0.5 / W)
    assert c[-1, 0, 1] == pytest.approx(0.5 / H)


def test_image_row_zero_is_v_one():
    img = np.zeros((6, 4))
    img[0, :] = 1.0
    f = ImageHeight(img, wrap=(False, False))
    u = np.linspace(0.0, 1.0, 9)
    top = f.height(np.stack((u, np.full_like(u, 0.99)), axis=-1))
    bottom = f.height(np.stack((u, np.full_like(u, 0.01)), axis=-1))
    np.testing.assert_allclose(top, 1.0)
    np.testing.assert_allclose(bottom, 0.0)
    # At texel centres the bilinear sample is exactly the texel.
    np.testing.assert_allclose(f.height(texel_centres(4, 6)), img, atol=1e-12)
    # Going up in v increases the height near the top: Bv > 0 there.
    _, bv = f.gradient(np.array([0.5, 1 - 1.5 / 6]))
    assert bv > 0


def test_wrap_versus_clamp_at_borders():
    row = np.array([[0.0, 1.0, 2.0, 3.0]])  # W = 4, H = 1
    wrap = ImageHeight(row, wrap=(True, True))
    clamp = ImageHeight(row, wrap=(False, False))
    edges = np.array([[0.0, 0.5], [1.0, 0.5]])
    np.testing.assert_allclose(wrap.height(edges), [1.5, 1.5])  # half col 3, half col 0
    np.testing.assert_allclose(clamp.height(edges), [0.0, 3.0])
    col = row.T.copy()  # H = 4, row 0 at v = 1
    wrap = ImageHeight(col, wrap=(True, True))
    clamp = ImageHeight(col, wrap=(True, False))
    edges = np.array([[0.5, 1.0], [0.5, 0.0]])
    np.testing.assert_allclose(wrap.height(edges), [1.5, 1.5])
    np.testing.assert_allclose(clamp.height(edges), [0.0, 3.0])
    # Clamp: the gradient across the border is the one-sided slope, not a jump of -3.
    bu_w, _ = ImageHeight(row, wrap=(True, True)).gradient(np.array([0.125, 0.5]))
    bu_c, _ = ImageHeight(row, wrap=(False, False)).gradient(np.array([0.125, 0.5]))
    assert bu_c == pytest.approx(0.5 * 4)  # (1 - 0) * W / 2
    assert bu_w == pytest.approx((1 - 3) * 4 / 2)


@FAST
@given(u=st.floats(-2, 2), v=st.floats(-2, 2))
def test_wrap_is_periodic(u, v):
    rng = np.random.default_rng(15)
    f = ImageHeight(rng.uniform(size=(3, 5)), wrap=(True, True))
    a = f.height(np.array([u, v]))
    for shift in ([1.0, 0.0], [0.0, 1.0], [-1.0, 1.0]):
        assert abs(f.height(np.array([u, v]) + shift) - a) < 1e-9


def test_sample_bilinear_channels_and_exact_interpolation():
    rng = np.random.default_rng(16)
    img = rng.uniform(size=(4, 6, 3))
    c = texel_centres(6, 4)
    np.testing.assert_allclose(sample_bilinear(img, c), img, atol=1e-15)
    # Midway between two horizontal centres: the average.
    mid = (c[1, 2] + c[1, 3]) / 2
    np.testing.assert_allclose(sample_bilinear(img, mid), (img[1, 2] + img[1, 3]) / 2, atol=1e-15)


def test_nonsquare_ramp_gradient_scaled_by_resolution():
    W, H = 5, 3
    c = texel_centres(W, H)
    fu = ImageHeight(c[..., 0], wrap=(False, False))  # B = u
    fv = ImageHeight(c[..., 1], wrap=(False, False))  # B = v
    inner = np.stack(np.meshgrid(np.linspace(1.5 / W, 1 - 1.5 / W, 7), np.linspace(1.5 / H, 1 - 1.5 / H, 5)), axis=-1)
    bu, bv = fu.gradient(inner)
    np.testing.assert_allclose(bu, 1.0, atol=1e-12)
    np.testing.assert_allclose(bv, 0.0, atol=1e-12)
    bu, bv = fv.gradient(inner)
    np.testing.assert_allclose(bu, 0.0, atol=1e-12)
    np.testing.assert_allclose(bv, 1.0, atol=1e-12)
    np.testing.assert_allclose(fu.height(inner), inner[..., 0], atol=1e-12)
    np.testing.assert_allclose(fv.height(inner), inner[..., 1], atol=1e-12)


@pytest.mark.parametrize("shape", [(1, 1), (2, 2), (3, 5), (5, 3), (1, 7)])
@pytest.mark.parametrize("wrap", [(True, True), (False, False), (True, False)])
def test_tiny_and_nonsquare_maps_finite(shape, wrap):
    rng = np.random.default_rng(17)
    f = ImageHeight(rng.uniform(size=shape), wrap=wrap)
    uv = np.concatenate((random_uv(50, seed=18, lo=-0.5, hi=1.5), [[0, 0], [1, 1], [0, 1], [1, 0]]))
    h = f.height(uv)
    bu, bv = f.gradient(uv)
    assert h.shape == bu.shape == bv.shape == (54,)
    assert np.all(np.isfinite(h)) and np.all(np.isfinite(bu)) and np.all(np.isfinite(bv))
    assert h.min() >= f.values.min() - 1e-12 and h.max() <= f.values.max() + 1e-12
    assert f.resolution == (shape[1], shape[0])


@pytest.mark.parametrize("shape", [(1, 1), (2, 2), (3, 5), (64, 32)])
@pytest.mark.parametrize("value", [0.0, 0.37, 1.0])
def test_constant_maps_zero_gradient(shape, value):
    for wrap in ((True, True), (False, False)):
        f = ImageHeight(np.full(shape, value), wrap=wrap)
        uv = random_uv(100, seed=19, lo=-0.2, hi=1.2)
        bu, bv = f.gradient(uv)
        assert np.max(np.abs(bu)) < 1e-12 * shape[1] and np.max(np.abs(bv)) < 1e-12 * shape[0]
        np.testing.assert_allclose(f.height(uv), value, atol=1e-15)


def test_rasterized_gradient_converges_at_order_two():
    field = Waves(k=2)
    uv = random_uv(500, seed=20, lo=0.0, hi=1.0)  # wrap mode: the field is periodic
    bu, bv = field.gradient(uv)
    sizes = np.array([16, 32, 64, 128, 256])
    errs = []
    for W in sizes:
        img = rasterize_height(field, int(W))
        assert img.resolution == (W, W)
        cu, cv = img.gradient(uv)
        errs.append(max(np.max(np.abs(cu - bu)), np.max(np.abs(cv - bv))))
    errs = np.array(errs)
    ratios = errs[:-1] / errs[1:]
    slope = -fit_slope(sizes, errs)
    table = "; ".join(f"W={w}: {e:.3e}" for w, e in zip(sizes, errs))
    msg = f"order {slope:.3f}, ratios {np.round(ratios, 2)}; {table}"
    print(msg)
    assert abs(slope - 2.0) < 0.2, msg
    assert np.all((ratios > 3.3) & (ratios < 4.7)), msg
    assert errs[-1] < 0.01 * np.max(np.abs(bu)), msg


def test_rasterize_nonsquare_and_heights_at_centres():
    f = Ripples()
    img = rasterize_height(f, 7, 4)
    assert img.resolution == (7, 4)
    np.testing.assert_allclose(img.values, f.height(texel_centres(7, 4)), atol=0)
    with pytest.raises(ValueError):
        rasterize_height(f, 0)


@pytest.mark.parametrize("bad,word", [(np.nan, "NaN"), (np.inf, "infinite"), (-np.inf, "infinite")])
def test_non_finite_image_rejected(bad, word):
    img = np.zeros((4, 4))
    img[2, 1] = bad
    with pytest.raises(ValueError, match=word):
        ImageHeight(img)
    with pytest.raises(ValueError, match=word):
        ImageHeight(img.astype(np.float32))


def test_empty_image_rejected():
    with pytest.raises(ValueError, match="empty"):
        ImageHeight(np.zeros((0, 4)))
    with pytest.raises(ValueError):
        ImageHeight(np.zeros((2, 2, 2)))


def test_image_values_read_only_and_hash_by_content():
    a = np.arange(6.0).reshape(2, 3)
    f, g = ImageHeight(a), ImageHeight(a.copy())
    assert f == g and hash(f) == hash(g)
    assert f != ImageHeight(a + 1)
    a[0, 0] = 99  # a copy is held
    assert f.values[0, 0] == 0
    with pytest.raises(ValueError):
        f.values[0, 0] = 1


# ------------------------------------------------------------------ loading


def test_load_missing_file(tmp_path):
    with pytest.raises(ValueError, match="does not exist"):
        load_image_height(tmp_path / "nope.png")


def test_load_corrupt_file(tmp_path):
    p = tmp_path / "x.png"
    p.write_bytes(b"\x89PNG garbage, not an image \x00\x01\x02" * 10)
    with pytest.raises(ValueError, match="cannot read"):
        load_image_height(p)


def _imsave(path, arr):
    from skimage import io

    io.imsave(str(path), arr, check_contrast=False)


def test_load_8bit_png(tmp_path):
    arr = np.array([[0, 64, 128], [192, 255, 1]], dtype=np.uint8)
    _imsave(tmp_path / "g8.png", arr)
    f = load_image_height(tmp_path / "g8.png")
    np.testing.assert_allclose(f.values, arr / 255.0, atol=1e-15)
    assert f.values.min() >= 0 and f.values.max() <= 1
    # Row 0 of the file is v = 1 (top-left texel centre).
    assert f.height(np.array([0.5 / 3, 1 - 0.5 / 2])) == pytest.approx(0.0)
    assert f.height(np.array([1.5 / 3, 0.5 / 2])) == pytest.approx(1.0)


def test_load_16bit_png(tmp_path):
    arr = np.array([[0, 1, 32768], [40000, 65535, 12345]], dtype=np.uint16)
    _imsave(tmp_path / "g16.png", arr)
    f = load_image_height(tmp_path / "g16.png")
    np.testing.assert_allclose(f.values, arr / 65535.0, atol=1e-15)
    # 16-bit resolution survives: 1/65535 is not rounded away.
    assert f.values[0, 1] == pytest.approx(1 / 65535, rel=1e-12)


def test_load_rgb_png_by_luminance(tmp_path):
    from skimage.color import rgb2gray

    rng = np.random.default_rng(21)
    arr = rng.integers(0, 256, size=(5, 7, 3), dtype=np.uint8)
    arr[0, 0] = (255, 0, 0)
    arr[0, 1] = (0, 255, 0)
    arr[0, 2] = (0, 0, 255)
    _imsave(tmp_path / "rgb.png", arr)
    f = load_image_height(tmp_path / "rgb.png")
    assert f.values.shape == (5, 7)
    np.testing.assert_allclose(f.values, rgb2gray(arr), atol=1e-12)
    np.testing.assert_allclose(f.values[0, :3], [0.2125, 0.7154, 0.0721], atol=1e-12)
    # RGBA: alpha is ignored.
    rgba = np.concatenate((arr, np.full((5, 7, 1), 7, np.uint8)), axis=-1)
    _imsave(tmp_path / "rgba.png", rgba)
    np.testing.assert_allclose(load_image_height(tmp_path / "rgba.png").values, f.values, atol=1e-12)


def test_load_float_tiff_with_nan_rejected(tmp_path):
    arr = np.zeros((5, 6), dtype=np.float32)  # not (4, 4): tifffile would guess RGBA
    arr[1, 1] = np.nan
    _imsave(tmp_path / "nan.tif", arr)
    with pytest.raises(ValueError, match="NaN"):
        load_image_height(tmp_path / "nan.tif")


def test_to_gray_integer_scaling():
    np.testing.assert_allclose(to_gray(np.array([[0, 255]], np.uint8)), [[0, 1]])
    np.testing.assert_allclose(to_gray(np.array([[0, 65535]], np.uint16)), [[0, 1]])
    np.testing.assert_allclose(to_gray(np.ones((2, 2, 3))), np.ones((2, 2)), atol=1e-12)  # weights sum to 1


@pytest.mark.parametrize("name", BUNDLED_IMAGES)
def test_bundled_heights(name):
    f = bundled_height(name)
    assert f.values.shape == (512, 512)
    assert f.values.min() >= 0.0 and f.values.max() <= 1.0
    assert f.values.max() - f.values.min() > 0.2  # a real texture, not a constant
    assert np.all(np.isfinite(f.values))
    assert make_height(name) == f


def test_make_height():
    assert make_height("waves", k=3) == Waves(k=3)
    with pytest.raises(ValueError, match="waves"):
        make_height("not-a-height")
    with pytest.raises(ValueError):
        make_height("waves", k=0)


@pytest.mark.parametrize("name", BUNDLED_IMAGES)
def test_bundled_photos_read_without_skimage_io_are_skimage_s_own(name):
    from skimage import data

    from explorer.images import _bundled_pixels

    np.testing.assert_array_equal(_bundled_pixels(name), getattr(data, name)())


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_a_map_with_any_non_finite_value_is_refused_and_a_huge_finite_one_is_not(dtype):
    """check_map looks at every value only when their sum is not finite: a NaN, an inf, +inf beside -inf
    (their sum is NaN) are each found and counted; finite values whose sum overflows pass."""
    from explorer.texture import check_map

    for bad, says in ((np.nan, "1 NaN"), (np.inf, "1 infinite"), (-np.inf, "1 infinite")):
        a = np.zeros((5, 7, 3), dtype=dtype)
        a[2, 3, 1] = bad
        with pytest.raises(ValueError, match=says):
            check_map(a, "texture")
    a = np.zeros((4, 4), dtype=dtype)
    a[0, 0], a[3, 3] = np.inf, -np.inf
    with pytest.raises(ValueError, match="2 infinite"):
        check_map(a)
    huge = np.full((64, 64, 3), np.finfo(dtype).max / 2, dtype=dtype)  # the sum overflows; every value is finite
    assert check_map(huge) is huge


def test_a_texture_map_copies_what_it_is_given_unless_handed_over():
    from explorer.texture import TextureMap

    a = np.random.default_rng(1).random((8, 6, 3))
    kept = TextureMap(a)
    assert not np.shares_memory(kept.texels, a) and a.flags.writeable and not kept.texels.flags.writeable
    given = TextureMap(a, copy=False)
    assert np.shares_memory(given.texels, a) and not given.texels.flags.writeable
    assert kept == given  # equal contents, equal maps (copy is no field)
