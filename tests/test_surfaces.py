"""Parametric surfaces: analytic tangents and normal derivatives, orientation, poles."""

import numpy as np
import pytest
from hypothesis import given

from _core_util import ALL_SURFACES, CURVED, FAST, SURFACE_IDS, fit_slope, interior, random_uv, unit, unit_interval
from explorer.bump import sample_surface
from explorer.frame import TangentFrame
from explorer.surfaces import (
    SURFACES,
    Cylinder,
    Plane,
    Sphere,
    Torus,
    central_tangents,
    make_surface,
    unit_normal_from_tangents,
)

STEPS = np.geomspace(1e-1, 1e-3, 7)


def _central_normal_derivatives(surface, uv, h):
    du = np.array([h, 0.0])
    dv = np.array([0.0, h])
    nu = (surface.unit_normal(uv + du) - surface.unit_normal(uv - du)) / (2 * h)
    nv = (surface.unit_normal(uv + dv) - surface.unit_normal(uv - dv)) / (2 * h)
    return nu, nv


def _errors(analytic, approx_fn, uv):
    """Max error of each of the two approximations, for every step in STEPS."""
    a_u, a_v = analytic
    eu, ev = [], []
    for h in STEPS:
        c_u, c_v = approx_fn(uv, h)
        eu.append(np.max(np.linalg.norm(c_u - a_u, axis=-1)))
        ev.append(np.max(np.linalg.norm(c_v - a_v, axis=-1)))
    return np.array(eu), np.array(ev)


def _check_order_two(errors, label):
    errors = np.asarray(errors)
    if np.all(errors < 1e-10):  # linear direction: central differences are exact
        return None
    slope = fit_slope(STEPS, errors)
    table = ", ".join(f"h={h:.1e}: {e:.3e}" for h, e in zip(STEPS, errors))
    assert abs(slope - 2.0) < 0.2, f"{label}: slope {slope:.3f} (want 2): {table}"
    return slope


@pytest.mark.parametrize("surface", CURVED, ids=[s.name for s in CURVED])
def test_tangents_central_differences_converge_at_order_two(surface):
    uv = random_uv(64, seed=1)
    eu, ev = _errors(surface.tangents(uv), lambda x, h: central_tangents(surface, x, h), uv)
    su = _check_order_two(eu, f"{surface.name} Ou")
    sv = _check_order_two(ev, f"{surface.name} Ov")
    # Every curved surface curves in u; the cylinder is straight along v (Ov exact).
    assert su is not None
    if isinstance(surface, Cylinder):
        assert sv is None and np.max(ev) < 1e-10
    else:
        assert sv is not None
    # The leading error term of a central difference of sin(w u) is (w h)^2/6 of the
    # derivative; for u it is w = 2 pi, so at the smallest step the error is tiny.
    assert eu[-1] < 1e-3 * np.max(np.linalg.norm(surface.tangents(uv)[0], axis=-1))


def test_plane_central_tangents_are_exact():
    uv = random_uv(64, seed=2)
    ou, ov = Plane().tangents(uv)
    for h in STEPS:
        cu, cv = central_tangents(Plane(), uv, h)
        assert np.max(np.abs(cu - ou)) < 1e-12
        assert np.max(np.abs(cv - ov)) < 1e-12
    np.testing.assert_array_equal(ou, np.broadcast_to([1.0, 0.0, 0.0], ou.shape))
    np.testing.assert_array_equal(ov, np.broadcast_to([0.0, 1.0, 0.0], ov.shape))


@pytest.mark.parametrize("surface", CURVED, ids=[s.name for s in CURVED])
def test_normal_derivatives_match_central_differences(surface):
    uv = random_uv(64, seed=3)
    analytic = surface.normal_derivatives(uv)
    eu, ev = _errors(analytic, lambda x, h: _central_normal_derivatives(surface, x, h), uv)
    assert _check_order_two(eu, f"{surface.name} dn/du") is not None
    if isinstance(surface, Cylinder):
        assert np.max(ev) < 1e-10 and np.max(np.abs(analytic[1])) == 0.0
    else:
        assert _check_order_two(ev, f"{surface.name} dn/dv") is not None
    # At a small step the two agree closely in absolute terms.
    nu, nv = _central_normal_derivatives(surface, uv, 1e-5)
    np.testing.assert_allclose(nu, analytic[0], atol=1e-7)
    np.testing.assert_allclose(nv, analytic[1], atol=1e-7)


def test_plane_normal_derivatives_are_zero():
    uv = random_uv(16, seed=4)
    nu, nv = Plane().normal_derivatives(uv)
    assert np.all(nu == 0) and np.all(nv == 0)


@pytest.mark.parametrize("surface", CURVED, ids=[s.name for s in CURVED])
def test_unit_normal_derivative_is_tangent(surface):
    # d(n.n)/du = 2 n.nu = 0 for a unit normal.
    uv = random_uv(64, seed=5)
    n = surface.unit_normal(uv)
    for d in surface.normal_derivatives(uv):
        assert np.max(np.abs(np.sum(n * d, axis=-1))) < 1e-12


def _outward_reference(surface, uv):
    """A vector from the 'inside' to the surface point (closed-form per surface)."""
    p = surface.point(uv)
    if isinstance(surface, Plane):
        return np.broadcast_to([0.0, 0.0, 1.0], p.shape)
    if isinstance(surface, Sphere):
        return p
    if isinstance(surface, Torus):
        phi = 2 * np.pi * uv[..., 0]
        centre = np.stack((surface.major * np.cos(phi), surface.major * np.sin(phi), 0 * phi), axis=-1)
        return p - centre
    if isinstance(surface, Cylinder):
        return p * np.array([1.0, 1.0, 0.0])
    raise AssertionError(surface)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
@FAST
@given(u=unit_interval, v=interior)
def test_normal_points_outward_and_normalizes_to_unit_normal(surface, u, v):
    uv = np.array([u, v])
    ou, ov = surface.tangents(uv)
    N = surface.normal(uv)
    np.testing.assert_allclose(N, np.cross(ou, ov), rtol=0, atol=1e-12)
    ref = _outward_reference(surface, uv)
    assert np.dot(N, ref) > 0
    n = surface.unit_normal(uv)
    assert abs(np.linalg.norm(n) - 1) < 1e-12
    np.testing.assert_allclose(unit(N), n, atol=1e-12)
    # The unit normal is exactly the radial direction for the closed forms.
    if not isinstance(surface, Plane):
        np.testing.assert_allclose(n, unit(ref), atol=1e-12)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
def test_surface_geometry_closed_forms(surface):
    uv = random_uv(50, seed=6, lo=0.0, hi=1.0)
    p = surface.point(uv)
    if isinstance(surface, Plane):
        np.testing.assert_array_equal(p[..., :2], uv)
        assert np.all(p[..., 2] == 0)
    elif isinstance(surface, Sphere):
        np.testing.assert_allclose(np.linalg.norm(p, axis=-1), surface.radius, rtol=1e-14)
        # v = (latitude + pi/2) / pi: z = -r cos(pi v).
        np.testing.assert_allclose(p[..., 2], -surface.radius * np.cos(np.pi * uv[..., 1]), atol=1e-14)
    elif isinstance(surface, Torus):
        ring = np.hypot(p[..., 0], p[..., 1])
        np.testing.assert_allclose(np.hypot(ring - surface.major, p[..., 2]), surface.minor, rtol=1e-13)
    elif isinstance(surface, Cylinder):
        np.testing.assert_allclose(np.hypot(p[..., 0], p[..., 1]), surface.radius, rtol=1e-14)
        np.testing.assert_allclose(p[..., 2], surface.height * (uv[..., 1] - 0.5), atol=1e-14)


@pytest.mark.parametrize("surface", [s for s in ALL_SURFACES if s.wrap_u or s.wrap_v], ids=lambda s: s.name)
def test_closed_directions_are_periodic(surface):
    uv = random_uv(20, seed=7, lo=0.0, hi=1.0)
    if surface.wrap_u:
        np.testing.assert_allclose(surface.point(uv + [1.0, 0.0]), surface.point(uv), atol=1e-12)
    if surface.wrap_v:
        np.testing.assert_allclose(surface.point(uv + [0.0, 1.0]), surface.point(uv), atol=1e-12)


def test_sphere_tangent_closed_forms():
    # |Ou| = 2 pi r cos(lat), |Ov| = pi r, Ou . Ov = 0, |Ou x Ov| = 2 pi^2 r^2 cos(lat).
    r = 1.7
    s = Sphere(radius=r)
    uv = random_uv(40, seed=8)
    ou, ov = s.tangents(uv)
    C = np.sin(np.pi * uv[..., 1])  # cos(latitude)
    np.testing.assert_allclose(np.linalg.norm(ou, axis=-1), 2 * np.pi * r * C, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(ov, axis=-1), np.pi * r, rtol=1e-12)
    assert np.max(np.abs(np.sum(ou * ov, axis=-1))) < 1e-12
    np.testing.assert_allclose(np.linalg.norm(s.normal(uv), axis=-1), 2 * np.pi**2 * r**2 * C, rtol=1e-12)


# ------------------------------------------------------------------ sphere poles


@pytest.mark.parametrize("dtype", [np.float64, np.float32])
@pytest.mark.parametrize("v,z", [(0.0, -1.0), (1.0, 1.0)])
def test_sphere_poles_have_finite_defined_normal(v, z, dtype):
    s = Sphere()
    uv = np.stack((np.linspace(0, 1, 13), np.full(13, v)), axis=-1).astype(dtype)
    expected = np.broadcast_to([0.0, 0.0, z], (13, 3))
    tol = 1e-6 if dtype == np.float32 else 1e-12

    n = s.unit_normal(uv)
    assert np.all(np.isfinite(n))
    np.testing.assert_allclose(n, expected, atol=tol)

    # Ou vanishes at the pole: the unnormalized normal degenerates.
    degenerate = 1e-5 if dtype == np.float32 else 1e-12
    assert np.max(np.linalg.norm(s.normal(uv), axis=-1)) < degenerate

    for step in (None, 1e-4):
        g = sample_surface(s, uv, step=step)
        for arr in (g.point, g.ou, g.ov, g.n):
            assert np.all(np.isfinite(arr))
        assert g.n.dtype == dtype
        np.testing.assert_allclose(g.n, expected, atol=tol, err_msg=f"step={step}")

        f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
        for arr in (f.t, f.b, f.n):
            assert np.all(np.isfinite(arr))
        m = f.matrix.astype(np.float64)
        np.testing.assert_allclose(m @ np.swapaxes(m, -1, -2), np.broadcast_to(np.eye(3), m.shape), atol=10 * tol)
        np.testing.assert_allclose(np.cross(f.t, f.b), f.n, atol=10 * tol)


def test_sphere_normal_is_continuous_into_the_pole():
    s = Sphere()
    for v, z in ((0.0, -1.0), (1.0, 1.0)):
        for eps in (1e-3, 1e-6, 1e-9):
            vv = v + eps if v == 0 else v - eps
            g = sample_surface(s, np.array([[0.37, vv]]))
            # The angle to the pole direction is pi * eps (the latitude offset).
            ang = np.arccos(np.clip(g.n[0, 2] * z, -1, 1))
            assert abs(ang - np.pi * eps) < 1e-6 * max(1.0, ang), (v, eps, ang)


def test_unit_normal_from_tangents_fallback_on_degenerate_tangents():
    zero = np.zeros((4, 3))
    fb = np.tile([0.0, 0.0, -1.0], (4, 1))
    out = unit_normal_from_tangents(zero, zero, fb)
    np.testing.assert_array_equal(out, fb)


# ------------------------------------------------------------------ dtypes, shapes, registry


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
@pytest.mark.parametrize("shape", [(2,), (5, 2), (3, 4, 2)])
def test_shapes_and_float32(surface, shape):
    rng = np.random.default_rng(9)
    uv64 = rng.uniform(0, 1, size=shape)
    uv32 = uv64.astype(np.float32)
    outs64 = [surface.point(uv64), *surface.tangents(uv64), surface.unit_normal(uv64), *surface.normal_derivatives(uv64)]
    outs32 = [surface.point(uv32), *surface.tangents(uv32), surface.unit_normal(uv32), *surface.normal_derivatives(uv32)]
    for a64, a32 in zip(outs64, outs32):
        assert a64.shape == shape[:-1] + (3,)
        assert a64.dtype == np.float64
        assert a32.dtype == np.float32
        assert np.all(np.isfinite(a32))
        np.testing.assert_allclose(a32, a64, atol=5e-5 * max(1.0, np.max(np.abs(a64))))
    cu, cv = central_tangents(surface, uv32, 1e-2)
    assert cu.dtype == np.float32 and cv.dtype == np.float32


def test_bad_input_rejected():
    with pytest.raises(ValueError):
        Sphere().point(np.zeros((4, 3)))
    with pytest.raises(ValueError):
        central_tangents(Plane(), np.zeros((1, 2)), h=0.0)
    with pytest.raises(ValueError):
        Sphere(radius=-1.0)
    with pytest.raises(ValueError):
        Torus(major=0.3, minor=0.4)
    with pytest.raises(ValueError):
        Cylinder(radius=0.0)
    with pytest.raises(ValueError, match="plane"):
        make_surface("klein bottle")


def test_registry_names():
    assert set(SURFACES) == {"plane", "sphere", "torus", "cylinder"}
    for name in SURFACES:
        assert make_surface(name).name == name
