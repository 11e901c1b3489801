"""Stability: explicit extremes and hypothesis sweeps; every output must be finite."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from _core_util import ALL_SURFACES, FAST, SURFACE_IDS, uv_grid
from explorer.bump import bump_vectors, sample_surface
from explorer.frame import TangentFrame
from explorer.heights import Constant, Dimples, ImageHeight, Ripples, Waves, rasterize_height
from explorer.lighting import Light, Material, combine, diffuse_specular, half_vector
from explorer.representations import (
    decode_rgb8,
    encode_rgb8,
    normal_map,
    quat_rotate,
    rotation_between,
    rotation_map,
    tangent_normals,
)
from explorer.surfaces import Plane, Sphere

AMPLITUDES = [0.0, 1e-12, 1e-3, 1.0, 1e3, -1e3]
rng0 = np.random.default_rng(70)
MAPS = {
    "1x1": ImageHeight(np.array([[0.4]])),
    "2x2": ImageHeight(rng0.uniform(size=(2, 2))),
    "3x5": ImageHeight(rng0.uniform(size=(3, 5)), wrap=(False, True)),
    "5x3": ImageHeight(rng0.uniform(size=(5, 3)), wrap=(False, False)),
    "const": ImageHeight(np.full((4, 6), 0.8)),
    "const_zero": ImageHeight(np.zeros((3, 3))),
}
HEIGHTS = {"waves": Waves(), "ripples": Ripples(), "dimples": Dimples(), "constant": Constant(), **MAPS}


def _all_finite(*arrays):
    return all(np.all(np.isfinite(np.asarray(a))) for a in arrays)


def _check_bump_vectors(b):
    g = b.geometry
    arrays = (g.point, g.ou, g.ov, g.n, b.b, b.bu, b.bv, b.d, b.n_blinn, b.n_exact, b.displaced, b.angle_deg, b.error_deg)
    assert _all_finite(*arrays)
    np.testing.assert_allclose(np.linalg.norm(g.n.astype(np.float64), axis=-1), 1.0, atol=1e-5)


def _check_frame(f, tol):
    assert _all_finite(f.t, f.b, f.n)
    m = f.matrix.astype(np.float64)
    np.testing.assert_allclose(m @ np.swapaxes(m, -1, -2), np.broadcast_to(np.eye(3), m.shape), atol=tol)


# A grid that includes both sphere poles, the seams u = 0, 1, and the map borders.
GRID = uv_grid(11)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
@pytest.mark.parametrize("height_name", list(HEIGHTS))
@pytest.mark.parametrize("a", AMPLITUDES)
def test_bump_chain_finite_at_extremes(surface, height_name, a):
    height = HEIGHTS[height_name]
    b = bump_vectors(surface, height, a, GRID)
    _check_bump_vectors(b)
    f = TangentFrame.from_tangents(b.geometry.ou, b.geometry.ov, b.geometry.n)
    _check_frame(f, 1e-12)
    tn = tangent_normals(surface, height, a, GRID)
    assert _all_finite(tn)
    np.testing.assert_allclose(np.linalg.norm(tn, axis=-1), 1.0, atol=1e-12)
    assert np.all(tn[..., 2] >= -1e-12)  # Blinn's N' never flips below the tangent plane
    q = rotation_between(np.broadcast_to([0.0, 0.0, 1.0], tn.shape), tn)
    assert _all_finite(q)
    np.testing.assert_allclose(np.linalg.norm(q, axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(quat_rotate(q, np.broadcast_to([0.0, 0.0, 1.0], tn.shape)), tn, atol=1e-9)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
def test_tiny_amplitude_is_a_tiny_change(surface):
    uv = uv_grid(9, 0.05, 0.95)
    b0 = bump_vectors(surface, Waves(), 0.0, uv)
    b1 = bump_vectors(surface, Waves(), 1e-12, uv)
    assert np.max(b1.angle_deg) < 1e-8
    assert np.max(np.abs(b1.n_blinn - b0.n_blinn)) < 1e-9


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
def test_huge_amplitude_normal_tends_to_d(surface):
    # For a -> infinity, N' / a -> D / a: the normal lies (almost) in the tangent plane.
    uv = uv_grid(9, 0.05, 0.95)
    b = bump_vectors(surface, Waves(), 1e3, uv)
    slope = np.hypot(b.bu, b.bv) > 1.0
    n_unit = b.n_blinn / np.linalg.norm(b.n_blinn, axis=-1, keepdims=True)
    assert np.all(np.abs(np.sum(n_unit * b.geometry.n, axis=-1))[slope] < 0.05)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
def test_float32_inputs(surface):
    uv32 = GRID.astype(np.float32)
    for name in ("waves", "ripples", "dimples", "2x2", "3x5", "const"):
        b = bump_vectors(surface, HEIGHTS[name], 0.05, uv32)
        _check_bump_vectors(b)
        b64 = bump_vectors(surface, HEIGHTS[name], 0.05, GRID)
        # float32 is close to float64 except where Ou x Ov vanishes (the sphere's poles).
        ok = np.linalg.norm(b64.geometry.normal, axis=-1) > 1e-3
        n32 = b.n_blinn.astype(np.float64) / np.linalg.norm(b.n_blinn.astype(np.float64), axis=-1, keepdims=True)
        n64 = b64.n_blinn / np.linalg.norm(b64.n_blinn, axis=-1, keepdims=True)
        assert np.max(np.abs(n32 - n64)[ok]) < 1e-3, name
        np.testing.assert_allclose(b.geometry.n.astype(np.float64), b64.geometry.n, atol=1e-5)
        tn = tangent_normals(surface, HEIGHTS[name], 0.05, uv32)
        assert _all_finite(tn)
    g = sample_surface(surface, uv32)
    for arr in (g.point, g.ou, g.ov, g.n):
        assert arr.dtype == np.float32
    assert surface.point(uv32).dtype == np.float32
    assert all(t.dtype == np.float32 for t in surface.tangents(uv32))
    assert surface.unit_normal(uv32).dtype == np.float32
    assert all(t.dtype == np.float32 for t in surface.normal_derivatives(uv32))
    assert Waves().height(uv32).dtype == np.float32
    f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
    _check_frame(f, 1e-5)
    assert f.t.dtype == np.float32


def test_float32_sphere_poles_point_outward():
    # Regression: in float32, cos(latitude) rounded to -4e-8 at v = 0 and v = 1, which
    # flipped Ou and made the tangent-derived normal point into the sphere.
    s = Sphere()
    uv = np.array([[0.25, 0.0], [0.25, 1.0], [0.0, 0.0], [0.9, 1.0]], dtype=np.float32)
    for step in (None, 1e-3):
        n = sample_surface(s, uv, step=step).n
        np.testing.assert_allclose(n[:, 2], [-1, 1, -1, 1], atol=1e-6)
    b = bump_vectors(s, Waves(), 0.05, uv)
    assert np.all(np.sign(b.n_exact[:, 2]) == [-1, 1, -1, 1])


@pytest.mark.parametrize("name", list(MAPS))
def test_tiny_maps_in_representations(name):
    h = MAPS[name]
    W, H = h.resolution
    for surface in (Plane(), Sphere()):
        nm = normal_map(surface, h, 0.1, W, H)
        assert _all_finite(nm.texels)
        rm = rotation_map(nm.texels)
        assert _all_finite(rm.texels)
        assert _all_finite(decode_rgb8(encode_rgb8(nm.texels)))
        if name.startswith("const"):
            np.testing.assert_allclose(nm.texels[..., 2], 1.0, atol=1e-12)
            np.testing.assert_allclose(rm.texels[..., 0], 1.0, atol=1e-12)


@pytest.mark.parametrize("kind", ["along_n", "grazing", "below"])
@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
def test_lighting_extremes(kind, surface):
    b = bump_vectors(surface, Waves(), 0.02, GRID)
    n = b.n_blinn / np.linalg.norm(b.n_blinn, axis=-1, keepdims=True)
    n0 = b.geometry.n
    if kind == "along_n":
        L = n0
    elif kind == "grazing":
        L = TangentFrame.from_tangents(b.geometry.ou, b.geometry.ov, n0).t  # in the tangent plane
    else:
        L = -n0
    for V in (n0, L, -L):
        H = half_vector(L, V)
        d, sp = diffuse_specular(n, L, H)
        rgb = combine(d, sp, Material(), Light())
        assert _all_finite(H, d, sp, rgb)
        assert rgb.min() >= 0 and rgb.max() <= 1
        assert np.all(sp[np.sum(n * L, axis=-1) <= 0] == 0)
        # Unperturbed normal: exact values.
        d0, sp0 = diffuse_specular(n0, L, H)
        if kind == "along_n":
            np.testing.assert_allclose(d0, 1.0, atol=1e-12)
        elif kind == "grazing":
            np.testing.assert_allclose(d0, 0.0, atol=1e-12)
        else:
            assert np.all(d0 == 0) and np.all(sp0 == 0)


@FAST
@given(
    u=st.floats(-0.5, 1.5),
    v=st.floats(0.0, 1.0),
    a=st.one_of(st.sampled_from([0.0, 1e-12, 1e3, -1e3]), st.floats(-1e3, 1e3)),
    which=st.sampled_from(sorted(HEIGHTS)),
    si=st.integers(0, 3),
    f32=st.booleans(),
)
def test_hypothesis_everything_finite(u, v, a, which, si, f32):
    surface = ALL_SURFACES[si]
    uv = np.array([u, v], dtype=np.float32 if f32 else np.float64)
    b = bump_vectors(surface, HEIGHTS[which], a, uv)
    _check_bump_vectors(b)
    g = b.geometry
    f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
    _check_frame(f, 1e-5 if f32 else 1e-12)
    tn = tangent_normals(surface, HEIGHTS[which], a, uv)
    assert _all_finite(tn)
    q = rotation_between(np.array([0.0, 0.0, 1.0]), tn)
    assert _all_finite(q)
    q2 = rotation_between(g.n, b.n_blinn)
    assert _all_finite(q2)


def test_rasterized_maps_any_size_are_finite():
    for w, h in ((1, 1), (1, 2), (2, 1), (2, 2), (3, 5), (7, 2)):
        img = rasterize_height(Ripples(), w, h)
        bu, bv = img.gradient(GRID)
        assert _all_finite(img.height(GRID), bu, bv)
