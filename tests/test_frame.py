"""The tangent frame (t, b, n) and the world <-> tangent matrix M."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from _core_util import ALL_SURFACES, FAST, SURFACE_IDS, interior, random_uv, unit, unit_interval, vec3
from explorer.bump import sample_surface
from explorer.frame import TangentFrame
from explorer.surfaces import Plane, Sphere

I3 = np.eye(3)


def _check_frame(f, tol=1e-12):
    """Orthonormal; right-handed, b = n x t, unless the chart is mirrored (w = -1: b = -(n x t), det -1)."""
    m = f.matrix
    w = np.asarray(f.w)[..., None]
    assert m.shape == f.t.shape[:-1] + (3, 3)
    np.testing.assert_array_equal(m[..., 0, :], f.t)
    np.testing.assert_array_equal(m[..., 1, :], f.b)
    np.testing.assert_array_equal(m[..., 2, :], f.n)
    np.testing.assert_allclose(m @ np.swapaxes(m, -1, -2), np.broadcast_to(I3, m.shape), atol=tol)
    np.testing.assert_allclose(np.linalg.det(m), np.asarray(f.w), atol=tol)
    np.testing.assert_allclose(w * np.cross(f.t, f.b), f.n, atol=tol)
    np.testing.assert_allclose(w * np.cross(f.n, f.t), f.b, atol=tol)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
@FAST
@given(u=unit_interval, v=unit_interval)
def test_surface_frames_orthonormal_right_handed(surface, u, v):
    uv = np.array([u, v])
    g = sample_surface(surface, uv)
    f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
    _check_frame(f)
    assert np.all(f.w == 1.0)  # parametric charts are never mirrored, poles included
    np.testing.assert_array_equal(f.n, g.n)
    if np.linalg.norm(g.ou) > 1e-6:  # away from the sphere's poles t follows Ou
        assert np.dot(f.t, g.ou) > 0
        np.testing.assert_allclose(f.t, unit(g.ou), atol=1e-12)  # Ou is perpendicular to n here
        assert np.dot(f.b, g.ov) > 0  # b points along +v on these surfaces


def test_plane_frame_is_identity():
    g = sample_surface(Plane(), random_uv(10))
    f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
    np.testing.assert_array_equal(f.matrix, np.broadcast_to(I3, (10, 3, 3)))


@FAST
@given(ou=vec3(), ov=vec3(), n=vec3(), scale=st.floats(1e-3, 1e3))
def test_gram_schmidt_with_non_perpendicular_tangent(ou, ov, n, scale):
    ou = np.asarray(ou) * scale
    ov = np.asarray(ov)
    n = np.asarray(n)
    if np.linalg.norm(np.cross(ou, n)) < 1e-3 * scale:
        return  # Ou (nearly) along n: covered by the fallback test
    f = TangentFrame.from_tangents(ou, ov, n)
    _check_frame(f, tol=1e-10)
    assert abs(np.dot(f.t, n)) < 1e-12
    # t is Ou minus its normal component: in the plane of Ou and n, on Ou's side.
    assert abs(np.dot(f.t, unit(np.cross(ou, n)))) < 1e-10
    assert np.dot(f.t, ou) > 0
    expected = unit(ou - np.dot(ou, n) * n)
    np.testing.assert_allclose(f.t, expected, atol=1e-10)
    # the bitangent sign: b lies on Ov's side of the plane of t and n, whatever the chart's handedness
    if np.linalg.norm(np.cross(ou, ov)) > 1e-3 * scale * np.linalg.norm(ov) and abs(np.dot(np.cross(ou, ov), n)) > 1e-3:
        assert np.dot(f.b, ov) > 0
        assert f.w == np.sign(np.dot(np.cross(ou, ov), n))


def test_fallbacks_when_ou_degenerates():
    n = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], unit([1.0, 2.0, 3.0])])
    ou = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 5.0], [0.0, 0.0, 0.0]])  # zero, or along n
    ov = np.array([[0.0, 2.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    f = TangentFrame.from_tangents(ou, ov, n)
    _check_frame(f)
    # First row: t from Ov x n = (2, 0, 0) direction.
    np.testing.assert_allclose(f.t[0], [1.0, 0.0, 0.0], atol=1e-15)
    assert np.all(np.isfinite(f.matrix))


@FAST
@given(u=unit_interval, v=interior, w=vec3(), length=st.floats(1e-6, 1e6))
def test_world_tangent_round_trip(u, v, w, length):
    for surface in ALL_SURFACES:
        g = sample_surface(surface, np.array([u, v]))
        f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
        x = np.asarray(w) * length
        local = f.tangent_from_world(x)
        np.testing.assert_allclose(local, f.matrix @ x, atol=1e-12 * length)
        np.testing.assert_allclose(f.world_from_tangent(local), x, atol=1e-12 * length)
        np.testing.assert_allclose(f.world_from_tangent(local), f.matrix.T @ local, atol=1e-12 * length)
        np.testing.assert_allclose(np.linalg.norm(local), length, rtol=1e-12)
        # n goes to +z and t to +x.
        np.testing.assert_allclose(f.tangent_from_world(f.n), [0, 0, 1], atol=1e-12)
        np.testing.assert_allclose(f.tangent_from_world(f.t), [1, 0, 0], atol=1e-12)


def test_frames_vectorized_shapes():
    uv = random_uv(24, seed=40).reshape(2, 3, 4, 2)
    g = sample_surface(Sphere(), uv)
    f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
    assert f.matrix.shape == (2, 3, 4, 3, 3)
    _check_frame(f)
    v = np.ones((2, 3, 4, 3))
    np.testing.assert_allclose(f.world_from_tangent(f.tangent_from_world(v)), v, atol=1e-12)
