"""Blinn's perturbed normal, the exact displaced normal and the 'mistake' variant."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from _core_util import ALL_SURFACES, FAST, SURFACE_IDS, angle_deg, fit_slope, interior, random_uv, unit, unit_interval
from explorer.bump import (
    angle_between,
    blinn_offset,
    bump_vectors,
    displace,
    perturb_blinn,
    perturb_mistake,
    sample_surface,
)
from explorer.heights import Constant, Dimples, Ripples, Waves, rasterize_height
from explorer.surfaces import Plane, Sphere, Torus

HEIGHTS = [Waves(), Ripples(), Dimples()]
amplitudes = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)


def _parts(surface, height, uv):
    g = sample_surface(surface, uv)
    bu, bv = height.gradient(uv)
    return g, bu, bv


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
@FAST
@given(u=unit_interval, v=interior, a=amplitudes, which=st.sampled_from(range(3)))
def test_offset_is_perpendicular_to_normal(surface, u, v, a, which):
    uv = np.array([u, v])
    g, bu, bv = _parts(surface, HEIGHTS[which], uv)
    d = blinn_offset(g.ou, g.ov, g.n, bu, bv, a)
    scale = max(1.0, float(np.linalg.norm(d)))
    assert abs(np.dot(d, g.n)) < 1e-12 * scale
    # And it is what the formula says, evaluated independently.
    expected = a * (bu * np.cross(g.n, g.ov) - bv * np.cross(g.n, g.ou))
    np.testing.assert_allclose(d, expected, atol=1e-12 * scale)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
def test_zero_amplitude_and_constant_height_change_nothing(surface):
    uv = np.concatenate((random_uv(200, seed=30, lo=0, hi=1), [[0.3, 0.0], [0.3, 1.0]]))
    g = sample_surface(surface, uv)
    N = np.cross(g.ou, g.ov)
    for height in HEIGHTS:
        bu, bv = height.gradient(uv)
        np.testing.assert_array_equal(perturb_blinn(g.ou, g.ov, g.n, bu, bv, 0.0), N)
        bv_ = bump_vectors(surface, height, 0.0, uv)
        np.testing.assert_array_equal(bv_.n_blinn, N)
        np.testing.assert_array_equal(bv_.displaced, g.point)
        assert np.all(bv_.d == 0)
    for a in (0.0, 0.5, 1e3):
        bv_ = bump_vectors(surface, Constant(0.7), a, uv)
        np.testing.assert_array_equal(bv_.n_blinn, N)
        np.testing.assert_array_equal(bv_.d, np.zeros_like(N))
        # ... but the displaced point does move along n, by a * 0.7.
        np.testing.assert_allclose(bv_.displaced - g.point, a * 0.7 * g.n, atol=1e-12 * max(1, a))


@pytest.mark.parametrize("a", [0.0, 1e-12, 1e-3, 0.1, 1.0, 7.5, 1e3, -2.0])
@pytest.mark.parametrize("height", HEIGHTS + [rasterize_height(Waves(k=3), 32)], ids=["waves", "ripples", "dimples", "image"])
def test_plane_blinn_equals_exact_for_every_amplitude(a, height):
    plane = Plane()
    uv = random_uv(300, seed=31, lo=0, hi=1)
    bv_ = bump_vectors(plane, height, a, uv)
    nb, ne = bv_.n_blinn, bv_.n_exact
    scale = np.linalg.norm(ne, axis=-1, keepdims=True)
    assert np.max(np.abs(nb - ne) / scale) < 1e-13
    # And both equal the familiar (-a Bu, -a Bv, 1).
    closed = np.stack((-a * bv_.bu, -a * bv_.bv, np.ones_like(bv_.bu)), axis=-1)
    assert np.max(np.abs(nb - closed) / scale) < 1e-13
    assert np.max(bv_.error_deg) < 1e-9


@pytest.mark.parametrize("surface", [Sphere(), Torus()], ids=["sphere", "torus"])
def test_curved_blinn_error_vanishes_as_amplitude_shrinks(surface):
    """The mean angle between Blinn's N' and the exact normal falls to zero with a.

    The dropped a B dn/du, a B dn/dv terms lie in the tangent plane, so alone they only
    rescale Ou x Ov; they tilt the normal only together with D (another factor a). The
    error is therefore second order, error/a^2 roughly constant (not first order).
    """
    height = Waves(k=4)
    rng = np.random.default_rng(32)
    uv = np.stack((rng.uniform(0, 1, 2000), rng.uniform(0.05, 0.95, 2000)), axis=-1)
    amps = np.geomspace(1e-1, 1e-5, 9)
    errs = []
    for a in amps:
        b = bump_vectors(surface, height, a, uv)
        errs.append(np.mean(angle_deg(b.n_blinn, b.n_exact)))
    errs = np.array(errs)
    slope = fit_slope(amps, errs)
    lines = [f"{surface.name}: amplitude  mean_err_deg  err/a  err/a^2"]
    lines += [f"  {a:9.1e}  {e:12.4e}  {e / a:8.3e}  {e / a**2:8.3f}" for a, e in zip(amps, errs)]
    lines.append(f"  fitted order {slope:.3f}")
    table = "\n".join(lines)
    print("\n" + table)  # shown with pytest -s (or on failure); the dots stay clean
    assert np.all(np.diff(errs) < 0), table
    assert errs[-1] < 1e-6, table
    assert abs(slope - 2.0) < 0.2, table
    # err/a^2 settles to a constant for small a (within 5% over the last four).
    tail = errs[-4:] / amps[-4:] ** 2
    assert np.ptp(tail) < 0.05 * np.mean(tail), table
    # At a realistic amplitude the error is visible: it is an approximation.
    assert errs[0] > 0.1, table


def test_sphere_exact_normal_closed_form():
    # On a sphere dn/du = Ou / r, so the exact normal is k (k N + D) with k = 1 + a B / r.
    r = 1.3
    s = Sphere(radius=r)
    h = Ripples()
    uv = random_uv(100, seed=33)
    for a in (0.01, 0.2):
        b = bump_vectors(s, h, a, uv)
        k = (1 + a * b.b / r)[..., None]
        N = b.geometry.normal
        np.testing.assert_allclose(b.n_exact, k * (k * N + b.d), rtol=1e-11, atol=1e-11)


def test_mistake_differs_on_sphere_agrees_on_plane():
    h = Waves(k=4)
    uv = random_uv(500, seed=34)
    for a in (1e-3, 0.05, 1.0, 1e3):
        g, bu, bv = _parts(Plane(), h, uv)
        m = perturb_mistake(g.ou, g.ov, g.n, bu, bv, a)
        bl = perturb_blinn(g.ou, g.ov, g.n, bu, bv, a)
        assert np.max(angle_deg(m, bl)) < 1e-10
        np.testing.assert_allclose(unit(m), unit(bl), atol=1e-12)
    s = Sphere()
    g, bu, bv = _parts(s, h, uv)
    a = 0.05
    m = perturb_mistake(g.ou, g.ov, g.n, bu, bv, a)
    bl = perturb_blinn(g.ou, g.ov, g.n, bu, bv, a)
    got = angle_deg(m, bl)
    # Both lie in the plane of n and D (D is perpendicular to n), so the angle between
    # them is |atan(|D|) - atan(|D| / |Ou x Ov|)|.
    D = np.linalg.norm(blinn_offset(g.ou, g.ov, g.n, bu, bv, a), axis=-1)
    N = np.linalg.norm(g.normal, axis=-1)
    expected = np.degrees(np.abs(np.arctan(D) - np.arctan(D / N)))
    np.testing.assert_allclose(got, expected, atol=1e-9)
    assert np.mean(got) > 1.0, np.mean(got)


def test_displacement_and_exact_normal_match_finite_differences_of_displaced_surface():
    # The exact normal is the cross of the derivatives of O' = O + a B n, checked numerically.
    s, h, a = Torus(), Ripples(), 0.05
    uv = random_uv(50, seed=35)

    def O_(x):
        return displace(s.point(x), s.unit_normal(x), h.height(x), a)

    e = 1e-6
    du, dv = np.array([e, 0]), np.array([0, e])
    tu = (O_(uv + du) - O_(uv - du)) / (2 * e)
    tv = (O_(uv + dv) - O_(uv - dv)) / (2 * e)
    numeric = np.cross(tu, tv)
    b = bump_vectors(s, h, a, uv)
    np.testing.assert_allclose(b.n_exact, numeric, rtol=1e-5, atol=1e-5 * np.max(np.abs(numeric)))
    g = sample_surface(s, uv)
    np.testing.assert_allclose(b.displaced, g.point + a * h.height(uv)[:, None] * g.n, atol=1e-15)


def test_bump_vectors_fields_and_angles():
    s, h = Sphere(), Waves()
    uv = random_uv(64, seed=36).reshape(8, 8, 2)
    b = bump_vectors(s, h, 0.02, uv)
    for arr in (b.d, b.n_blinn, b.n_exact, b.displaced, b.geometry.point):
        assert arr.shape == (8, 8, 3)
    assert b.b.shape == b.bu.shape == (8, 8)
    np.testing.assert_allclose(b.angle_deg, angle_deg(b.geometry.n, b.n_blinn), atol=1e-9)
    np.testing.assert_allclose(b.error_deg, angle_deg(b.n_blinn, b.n_exact), atol=1e-9)
    assert b.amplitude == 0.02


def test_angle_between_precise_and_never_nan():
    # Tiny angles: arccos would lose them; atan2 keeps them.
    t = 1e-9
    a = np.array([0.0, 0.0, 1.0])
    b = np.array([np.sin(t), 0.0, np.cos(t)])
    assert angle_between(a, b) == pytest.approx(np.degrees(t), rel=1e-6)
    assert angle_between(a, -a) == pytest.approx(180.0)
    assert angle_between(a, a) == 0.0
    assert np.isfinite(angle_between(np.zeros(3), a))
