"""Offset map, tangent-space normal maps (float and 8-bit), rotations; the full chain."""

import numpy as np
import pytest
from hypothesis import given

from _core_util import ALL_SURFACES, FAST, SURFACE_IDS, angle_deg, random_unit, random_uv, unit, vec3
from explorer.bump import perturb_blinn, sample_surface
from explorer.frame import TangentFrame
from explorer.heights import Ripples, Waves, rasterize_height
from explorer.representations import (
    decode_rgb8,
    encode_rgb8,
    euler_to_matrix,
    green_sign,
    matrix_to_euler,
    matrix_to_quat,
    normal_map,
    normalize_quat,
    offset_map,
    quat_rotate,
    quat_to_matrix,
    range_compress_8bit,
    rotation_between,
    rotation_map,
    tangent_normals,
)
from explorer.surfaces import Plane
from explorer.texture import TextureMap, texel_centres

Z = np.array([0.0, 0.0, 1.0])


def _upper_unit(n, seed):
    v = random_unit(n, seed)
    v[:, 2] = np.abs(v[:, 2]) + 1e-3
    return unit(v)


def _rodrigues(axis, angle):
    k = unit(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def _random_rotations(n, seed):
    rng = np.random.default_rng(seed)
    q = rng.normal(size=(n, 4))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return q


# ------------------------------------------------------------------ 8-bit normal maps


def test_rgb8_round_trip_angle_bound():
    n = _upper_unit(20000, seed=50)
    for conv in ("opengl", "directx"):
        rgb = encode_rgb8(n, conv)
        assert rgb.dtype == np.uint8 and rgb.shape == n.shape
        back = decode_rgb8(rgb, conv)
        np.testing.assert_allclose(np.linalg.norm(back, axis=-1), 1.0, atol=1e-12)
        err = angle_deg(n, back)
        # Each component is off by at most 1/255: |error| <= sqrt(3)/255 rad ~ 0.39 deg.
        assert np.max(err) < 0.5, np.max(err)
        assert np.max(err) < np.degrees(np.sqrt(3) / 255) * 1.05
        assert np.max(np.abs(rgb.astype(float) / 255 * 2 - 1 - n * [1, green_sign(conv), 1])) <= 1 / 255 + 1e-12


def test_rgb8_flat_normal_and_extremes():
    np.testing.assert_array_equal(encode_rgb8(Z), [128, 128, 255])
    np.testing.assert_array_equal(encode_rgb8([[1.0, 0, 0], [-1.0, 0, 0]]), [[255, 128, 128], [0, 128, 128]])
    np.testing.assert_array_equal(encode_rgb8([0.0, 1.0, 0.0], "opengl"), [128, 255, 128])
    np.testing.assert_array_equal(encode_rgb8([0.0, 1.0, 0.0], "directx"), [128, 0, 128])
    # Out-of-range input clips instead of wrapping around uint8.
    np.testing.assert_array_equal(encode_rgb8([[2.0, -2.0, 1.5]]), [[255, 0, 255]])


def test_rgb8_codes_a_zero_component_128_whatever_the_sign_of_its_rounding_noise():
    """x = +-1e-16 (a flat texel's tangent-space x on a curved surface, 0 up to rounding) sits on the tie
    127.5: snapped to 2^-40 first, it always gets 128, so a flat region bakes to one colour."""
    noisy = [[1e-16, -3e-17, 1.0], [-1e-16, 4e-17, 1.0], [-5.5e-17, 5.5e-17, 1.0], [2e-13, -2e-13, 1.0]]
    np.testing.assert_array_equal(encode_rgb8(noisy), [[128, 128, 255]] * 4)
    np.testing.assert_array_equal(range_compress_8bit(np.array(noisy)[:, :2]), np.full((4, 2), 128 * (2 / 255) - 1))
    # away from a tie nothing moves: the codes of unsnapped values, on 20000 random unit normals
    n = _upper_unit(20000, seed=51)
    np.testing.assert_array_equal(encode_rgb8(n), np.clip(np.rint((n * 0.5 + 0.5) * 255), 0, 255).astype(np.uint8))


def test_an_8bit_normal_map_of_a_curved_surface_is_one_colour_where_the_height_is_flat():
    from explorer.render import Renderer
    from explorer.scene import Scene

    for compiled in (False, True):
        ctx = Renderer(compiled=compiled).context(Scene(surface="sphere", technique="normal-map", normal_bits=8))
        flat = np.all(ctx.texel_terms.g == 0, axis=-1)  # the brick's faces: G = 0 exactly
        assert flat.mean() > 0.05
        codes = encode_rgb8(ctx.texel_terms.unit_normal(ctx.amplitude))[flat]
        assert np.all(codes[:, :2] == 128), np.unique(codes[:, :2], return_counts=True)
        np.testing.assert_array_equal(ctx.normal_map.texels[flat], np.broadcast_to(decode_rgb8([128, 128, 255]),
                                                                                   (flat.sum(), 3)))


@FAST
@given(n=vec3())
def test_opengl_and_directx_differ_by_green_flip(n):
    n = np.asarray(n)
    gl, dx = encode_rgb8(n, "opengl"), encode_rgb8(n, "directx")
    flipped = n * [1, -1, 1]
    np.testing.assert_array_equal(dx, encode_rgb8(flipped, "opengl"))
    assert gl[0] == dx[0] and gl[2] == dx[2]
    # Green is mirrored about 127.5; only an exact tie (y = 0) may round both to 128.
    assert abs(int(gl[1]) + int(dx[1]) - 255) <= 1
    if abs(n[1]) > 1e-3:
        assert int(gl[1]) + int(dx[1]) == 255
    # Decoding: the same bytes mean the green-mirrored normal.
    rgb = encode_rgb8(n)
    np.testing.assert_array_equal(decode_rgb8(rgb, "directx"), decode_rgb8(rgb, "opengl") * [1, -1, 1])


def test_unknown_convention():
    with pytest.raises(ValueError, match="opengl"):
        green_sign("vulkan")


# ------------------------------------------------------------------ rotations


@FAST
@given(a=vec3(), b=vec3())
def test_rotation_between_rotates_a_to_b(a, b):
    a, b = np.asarray(a), np.asarray(b)
    q = rotation_between(a, b)
    assert np.all(np.isfinite(q))
    assert abs(np.linalg.norm(q) - 1) < 1e-12 and q[0] >= 0
    np.testing.assert_allclose(quat_rotate(q, a), b, atol=2e-6)  # 2e-6: the anti-parallel cut-off
    # Shortest rotation: the axis is a x b, angle acos(a.b).
    ang = 2 * np.arctan2(np.linalg.norm(q[1:]), q[0])
    assert abs(ang - np.arccos(np.clip(np.dot(a, b), -1, 1))) < 1e-6
    if np.linalg.norm(np.cross(a, b)) > 1e-6:
        np.testing.assert_allclose(unit(q[1:]), unit(np.cross(a, b)), atol=1e-6)
    np.testing.assert_allclose(quat_to_matrix(q) @ a, b, atol=2e-6)


def test_rotation_between_parallel_and_antiparallel():
    n = random_unit(500, seed=51)
    q = rotation_between(n, n)
    np.testing.assert_array_equal(q, np.broadcast_to([1.0, 0.0, 0.0, 0.0], q.shape))  # exactly identity
    q = rotation_between(n, 3.0 * n)  # parallel, different length
    assert np.all(np.isfinite(q))
    np.testing.assert_allclose(q, np.broadcast_to([1.0, 0.0, 0.0, 0.0], q.shape), atol=1e-15)
    q = rotation_between(n, -n)
    assert np.all(np.isfinite(q))
    np.testing.assert_allclose(q[:, 0], 0.0, atol=1e-15)
    np.testing.assert_allclose(quat_rotate(q, n), -n, atol=1e-12)
    # Nearly parallel: stable tiny rotations.
    t = 1e-10
    b = np.array([np.sin(t), 0, np.cos(t)])
    q = rotation_between(Z, b)
    np.testing.assert_allclose(quat_rotate(q, Z), b, atol=1e-16)
    assert q[2] == pytest.approx(np.sin(t / 2), rel=1e-6)


def test_quaternion_matrix_round_trip():
    q = _random_rotations(2000, seed=52)
    q = np.where(q[:, :1] < 0, -q, q)
    m = quat_to_matrix(q)
    np.testing.assert_allclose(m @ np.swapaxes(m, -1, -2), np.broadcast_to(np.eye(3), m.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(m), 1.0, atol=1e-12)
    q2 = matrix_to_quat(m)
    np.testing.assert_allclose(q2, q, atol=1e-12)
    # The matrix agrees with quat_rotate and with Rodrigues' formula.
    v = random_unit(2000, seed=53)
    np.testing.assert_allclose(np.einsum("nij,nj->ni", m, v), quat_rotate(q, v), atol=1e-12)
    for qi, mi in zip(q[:20], m[:20]):
        ang = 2 * np.arctan2(np.linalg.norm(qi[1:]), qi[0])
        np.testing.assert_allclose(mi, _rodrigues(qi[1:], ang), atol=1e-12)


def test_matrix_to_quat_half_turns():
    # 180-degree rotations (w = 0): Shepperd's method must not divide by zero.
    for axis in ([1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 0], [1, -2, 3]):
        m = _rodrigues(np.array(axis, float), np.pi)
        q = matrix_to_quat(m)
        assert np.all(np.isfinite(q))
        np.testing.assert_allclose(quat_to_matrix(q), m, atol=1e-12)
    np.testing.assert_allclose(matrix_to_quat(np.eye(3)), [1, 0, 0, 0], atol=0)


def test_euler_round_trip():
    rng = np.random.default_rng(54)
    e = np.stack((rng.uniform(-np.pi, np.pi, 2000), rng.uniform(-1.5, 1.5, 2000), rng.uniform(-np.pi, np.pi, 2000)), axis=-1)
    m = euler_to_matrix(e)
    np.testing.assert_allclose(matrix_to_euler(m), e, atol=1e-10)
    # R = Rz(yaw) Ry(pitch) Rx(roll), built independently.
    for (r, p, y), mi in zip(e[:20], m[:20]):
        expected = _rodrigues(np.array([0, 0, 1.0]), y) @ _rodrigues(np.array([0, 1.0, 0]), p) @ _rodrigues(np.array([1.0, 0, 0]), r)
        np.testing.assert_allclose(mi, expected, atol=1e-12)
    # Matrix -> Euler -> matrix for arbitrary rotations, gimbal lock included.
    m = quat_to_matrix(_random_rotations(2000, seed=55))
    np.testing.assert_allclose(euler_to_matrix(matrix_to_euler(m)), m, atol=1e-9)
    for pitch in (np.pi / 2, -np.pi / 2):
        ml = euler_to_matrix(np.array([0.3, pitch, -0.4]))
        np.testing.assert_allclose(euler_to_matrix(matrix_to_euler(ml)), ml, atol=1e-9)


def test_normalize_quat():
    q = np.array([[2.0, 0, 0, 0], [0, 0, 0, 0], [1, 1, 1, 1]])
    out = normalize_quat(q)
    np.testing.assert_allclose(out, [[1, 0, 0, 0], [1, 0, 0, 0], [0.5, 0.5, 0.5, 0.5]])


# ------------------------------------------------------------------ maps


def test_offset_map_is_gradient_at_texel_centres():
    f = Waves(k=3)
    om = offset_map(f, 16, 8)
    assert om.texels.shape == (8, 16, 2) and om.resolution == (16, 8)
    bu, bv = f.gradient(texel_centres(16, 8))
    np.testing.assert_allclose(om.texels[..., 0], bu, atol=1e-12)
    np.testing.assert_allclose(om.texels[..., 1], bv, atol=1e-12)
    np.testing.assert_allclose(om.sample(texel_centres(16, 8)), om.texels, atol=1e-12)
    # For an image of the same size: exactly the image's central differences.
    img = rasterize_height(Ripples(), 12, 10)
    om = offset_map(img, 12, 10)
    v = img.values
    W, H = 12, 10
    cd_u = (np.roll(v, -1, axis=1) - np.roll(v, 1, axis=1)) * W / 2
    cd_v = (np.roll(v, 1, axis=0) - np.roll(v, -1, axis=0)) * H / 2  # row 0 is v = 1
    np.testing.assert_allclose(om.texels[..., 0], cd_u, atol=1e-10)
    np.testing.assert_allclose(om.texels[..., 1], cd_v, atol=1e-10)


def test_texture_map_read_only_and_validated():
    t = TextureMap(np.zeros((2, 2, 3)))
    with pytest.raises(ValueError):
        t.texels[0, 0, 0] = 1
    bad = np.zeros((2, 2, 3))
    bad[0, 0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        TextureMap(bad)


@pytest.mark.parametrize("a", [0.0, 0.01, 0.3, 1e3])
def test_plane_tangent_normals_closed_form(a):
    f = Waves(k=4)
    uv = random_uv(300, seed=56)
    bu, bv = f.gradient(uv)
    expected = unit(np.stack((-a * bu, -a * bv, np.ones_like(bu)), axis=-1))
    np.testing.assert_allclose(tangent_normals(Plane(), f, a, uv), expected, atol=1e-12)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
def test_zero_bump_gives_identity(surface):
    nm = normal_map(surface, Waves(), 0.0, 16, 8)
    np.testing.assert_allclose(nm.texels, np.broadcast_to(Z, nm.texels.shape), atol=1e-15)
    rm = rotation_map(nm.texels)
    assert np.all(np.isfinite(rm.texels))
    np.testing.assert_allclose(rm.texels, np.broadcast_to([1.0, 0, 0, 0], rm.texels.shape), atol=1e-15)
    if isinstance(surface, Plane):  # exactly, where the frame is exactly the identity
        np.testing.assert_array_equal(nm.texels, np.broadcast_to(Z, nm.texels.shape))
        np.testing.assert_array_equal(rm.texels, np.broadcast_to([1.0, 0, 0, 0], rm.texels.shape))


def _blinn_unit(surface, height, a, uv):
    g = sample_surface(surface, uv)
    bu, bv = height.gradient(uv)
    return unit(perturb_blinn(g.ou, g.ov, g.n, bu, bv, a)), g


@pytest.mark.parametrize("height", [Waves(k=3), rasterize_height(Ripples(k=3), 32, 24)], ids=["waves", "image"])
@pytest.mark.parametrize("a", [0.0, 0.02, 0.1])
def test_full_chain_on_plane(height, a):
    W, H = 32, 24
    uv = texel_centres(W, H)
    # height -> offset map -> tangent normals normalize(-a Bu, -a Bv, 1)
    om = offset_map(height, W, H)
    tn = unit(np.concatenate((-a * om.texels, np.ones((H, W, 1))), axis=-1))
    # -> the baked normal map has the same texels
    nm = normal_map(Plane(), height, a, W, H)
    np.testing.assert_allclose(nm.texels, tn, atol=1e-12)
    # -> rotation map -> rotate z -> world (the plane's frame is the identity)
    rm = rotation_map(nm.texels)
    world = quat_rotate(rm.sample(uv), np.broadcast_to(Z, (H, W, 3)))
    expected, _ = _blinn_unit(Plane(), height, a, uv)
    assert np.max(np.abs(world - expected)) < 1e-9
    # With 8-bit encoding in the chain.
    nm8 = decode_rgb8(encode_rgb8(nm.texels))
    world8 = quat_rotate(rotation_map(nm8).sample(uv), np.broadcast_to(Z, (H, W, 3)))
    err = angle_deg(world8, expected)
    assert np.max(err) < 0.5, np.max(err)


@pytest.mark.parametrize("surface", ALL_SURFACES, ids=SURFACE_IDS)
@pytest.mark.parametrize("convention", ["opengl", "directx"])
def test_full_chain_on_every_surface(surface, convention):
    W, H, a = 24, 16, 0.03
    height = Waves(k=2)
    uv = texel_centres(W, H)
    expected, g = _blinn_unit(surface, height, a, uv)
    frame = TangentFrame.from_tangents(g.ou, g.ov, g.n)
    nm = normal_map(surface, height, a, W, H)
    np.testing.assert_allclose(np.linalg.norm(nm.texels, axis=-1), 1.0, atol=1e-12)
    # Decoding in the same frame gives Blinn's N' back at texel centres.
    np.testing.assert_allclose(frame.world_from_tangent(nm.texels), expected, atol=1e-9)
    # Rotation map route: rotate z by the stored quaternion, then to world.
    q = rotation_map(nm.texels).sample(uv)
    world = frame.world_from_tangent(quat_rotate(q, np.broadcast_to(Z, q.shape[:-1] + (3,))))
    assert np.max(np.abs(world - expected)) < 1e-9
    # Matrix and Euler routes agree with the quaternion route.
    m = quat_to_matrix(q)
    np.testing.assert_allclose(frame.world_from_tangent(m[..., :, 2]), expected, atol=1e-9)
    m_e = euler_to_matrix(matrix_to_euler(m))
    np.testing.assert_allclose(frame.world_from_tangent(m_e[..., :, 2]), expected, atol=1e-8)
    # 8-bit route.
    dec = decode_rgb8(encode_rgb8(nm.texels, convention), convention)
    err = angle_deg(frame.world_from_tangent(dec), expected)
    assert np.max(err) < 0.5, np.max(err)


def test_normal_map_error_between_texels_shrinks_with_resolution():
    # Bilinearly sampled normal map vs Blinn's N' between texel centres: error ~ 1/W^2.
    f, a = Waves(k=2), 0.02
    rng = np.random.default_rng(57)
    uv = rng.uniform(0, 1, size=(2000, 2))
    expected = tangent_normals(Plane(), f, a, uv)
    errs = []
    for W in (16, 32, 64, 128):
        nm = normal_map(Plane(), f, a, W)
        errs.append(np.max(angle_deg(unit(nm.sample(uv)), expected)))
    errs = np.array(errs)
    ratios = errs[:-1] / errs[1:]
    assert np.all(ratios > 3.0), (errs, ratios)
