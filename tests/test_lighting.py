"""Blinn-Phong lighting: N.L diffuse, (N.H)^s specular, ambient, colours, clamping."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from _core_util import FAST, random_unit, unit, vec3
from explorer.lighting import Light, Material, combine, diffuse_specular, direction_from_angles, half_vector

Z = np.array([0.0, 0.0, 1.0])


@FAST
@given(n=vec3(), l=vec3(), v=vec3(), s=st.sampled_from([1.0, 8.0, 32.0]))
def test_diffuse_and_specular_formulas(n, l, v, s):
    n, l, v = map(np.asarray, (n, l, v))
    h = half_vector(l, v)
    d, sp = diffuse_specular(n, l, h, shininess=s)
    ndl = float(np.dot(n, l))
    assert d == pytest.approx(max(0.0, ndl), abs=1e-15)
    if ndl <= 0:
        assert sp == 0.0
    else:
        assert sp == pytest.approx(max(0.0, float(np.dot(n, h))) ** s, abs=1e-14)
    assert 0 <= d <= 1 + 1e-12 and 0 <= sp <= 1 + 1e-12


def test_default_shininess_is_eight():
    n = Z
    h = unit([0.0, np.sin(0.3), np.cos(0.3)])
    _, sp = diffuse_specular(n, Z, h)
    assert sp == pytest.approx(np.cos(0.3) ** 8, rel=1e-14)
    assert Material().shininess == 8.0


@FAST
@given(l=vec3(), v=vec3())
def test_half_vector(l, v):
    l, v = np.asarray(l), np.asarray(v)
    h = half_vector(l, v)
    assert np.all(np.isfinite(h)) and abs(np.linalg.norm(h) - 1) < 1e-12
    if np.linalg.norm(l + v) > 1e-6:
        np.testing.assert_allclose(h, unit(l + v), atol=1e-9)
        # H bisects L and V.
        assert abs(np.dot(h, l) - np.dot(h, v)) < 1e-9


def test_half_vector_opposite_light_and_view():
    l = random_unit(100, seed=60)
    h = half_vector(l, -l)
    assert np.all(np.isfinite(h))
    np.testing.assert_array_equal(h, l)  # documented fallback: H = L


def test_light_below_surface_is_dark():
    for az in (0.0, 45.0, 200.0):
        for el in (-1.0, -30.0, -90.0):
            L = np.asarray(Light.from_angles(az, el).direction_to(np.zeros(3)))
            d, sp = diffuse_specular(Z, L, half_vector(L, Z))
            assert d == 0.0 and sp == 0.0
    # Grazing light: elevation 0 gives L.z = sin(0) = 0, so N.L = 0 on the plane.
    L = np.asarray(direction_from_angles(30.0, 0.0))
    d, sp = diffuse_specular(Z, L, half_vector(L, Z))
    assert d == 0.0 and sp == 0.0


def test_light_along_normal():
    d, sp = diffuse_specular(Z, Z, half_vector(Z, Z))
    assert d == 1.0 and sp == 1.0


def test_direction_from_angles():
    np.testing.assert_allclose(direction_from_angles(0, 90), [0, 0, 1], atol=1e-15)
    np.testing.assert_allclose(direction_from_angles(90, 0), [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(direction_from_angles(180, 45), [-np.sqrt(0.5), 0, np.sqrt(0.5)], atol=1e-15)
    for az, el in ((10, 20), (-170, -80), (300, 5)):
        assert np.linalg.norm(direction_from_angles(az, el)) == pytest.approx(1.0, abs=1e-15)


def test_directional_and_point_lights():
    pts = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 3.0], [5.0, -1.0, 0.5]])
    d = Light("directional", (0.0, 0.0, 5.0)).direction_to(pts)
    np.testing.assert_allclose(d, np.broadcast_to(Z, pts.shape))
    p = Light("point", (1.0, 2.0, 4.0))
    out = p.direction_to(pts)
    np.testing.assert_allclose(out, unit(np.array([1.0, 2.0, 4.0]) - pts), atol=1e-15)
    on_light = p.direction_to(np.array([1.0, 2.0, 4.0]))
    np.testing.assert_array_equal(on_light, Z)  # documented: from +z, no NaN
    # A point light at the origin is legal (only a directional light needs a direction).
    assert Light("point", (0.0, 0.0, 0.0)).vector == (0.0, 0.0, 0.0)
    # Float32 points keep float32.
    assert p.direction_to(pts.astype(np.float32)).dtype == np.float32


@pytest.mark.parametrize(
    "kw",
    [
        dict(vector=(0.0, 0.0, 0.0)),
        dict(vector=(np.nan, 0.0, 1.0)),
        dict(vector=(np.inf, 0.0, 1.0)),
        dict(vector=(1.0, 2.0)),
        dict(kind="spot"),
        dict(kind="point", vector=(np.nan, 0.0, 0.0)),
    ],
)
def test_light_rejects_bad_input(kw):
    with pytest.raises(ValueError):
        Light(**kw)


def test_material_rejects_bad_input():
    for name in ("ambient", "diffuse", "specular", "shininess"):
        with pytest.raises(ValueError, match=name):
            Material(**{name: -1.0})
        with pytest.raises(ValueError):
            Material(**{name: np.nan})


def test_combine_closed_form():
    m = Material(ambient=0.1, diffuse=0.5, specular=0.2, albedo=(0.8, 0.4, 0.2))
    light = Light(colour=(1.0, 0.5, 0.25))
    d, sp = np.array([0.6]), np.array([0.3])
    rgb = combine(d, sp, m, light)
    albedo, lc = np.array(m.albedo), np.array(light.colour)
    expected = (0.1 + 0.5 * 0.6) * albedo * lc + 0.2 * 0.3 * lc
    np.testing.assert_allclose(rgb[0], expected, atol=1e-15)
    # extra (emboss) adds to the intensity.
    rgb = combine(d, sp, m, light, extra=np.array([0.1]))
    np.testing.assert_allclose(rgb[0], (0.1 + 0.5 * 0.6 + 0.1) * albedo * lc + 0.06 * lc, atol=1e-15)


@FAST
@given(
    d=st.floats(0, 1),
    sp=st.floats(0, 1),
    extra=st.floats(-1e6, 1e6),
    ka=st.floats(0, 10),
    kd=st.floats(0, 10),
    ks=st.floats(0, 10),
)
def test_combine_clamped_and_finite(d, sp, extra, ka, kd, ks):
    m = Material(ambient=ka, diffuse=kd, specular=ks)
    rgb = combine(np.array([d]), np.array([sp]), m, Light(), extra=extra)
    assert rgb.shape == (1, 3)
    assert np.all(np.isfinite(rgb)) and np.all(rgb >= 0) and np.all(rgb <= 1)


def test_full_shading_of_vectors_is_finite_and_in_range():
    n = random_unit(3000, seed=61)
    v = random_unit(3000, seed=62)
    for light in (Light(), Light("point", (0.3, 0.1, 2.0)), Light.from_angles(10, 0), Light.from_angles(10, -40)):
        L = light.direction_to(n)  # points on the unit sphere
        d, sp = diffuse_specular(n, L, half_vector(L, v))
        rgb = combine(d, sp, Material(), light)
        assert np.all(np.isfinite(rgb)) and rgb.min() >= 0 and rgb.max() <= 1
        ndl = np.sum(n * L, axis=-1)
        assert np.all(sp[ndl <= 0] == 0) and np.all(d[ndl <= 0] == 0)
