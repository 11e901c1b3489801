"""Ways to store a bump: offset-vector map, tangent-space normal map, rotations.

Slides "Bump Mapping Representation" (three of them) and "Bump Mapping in Graphics
Hardware". In sum a bump can be stored as

* the height field itself (:mod:`explorer.heights`);
* the offset-vector map: the two numbers (Bu, Bv) per texel, in tangent space;
* the tangent-space normal map: N' expressed in the frame (t, b, n), 8-bit RGB in
  hardware;
* the rotation that takes n to N' (axis n x N'), as a matrix, a quaternion or
  Euler angles.

Every representation decodes to the same thing, a world-space shading normal, so
the techniques that read them can be compared pixel for pixel (pbrt-v4's
BumpMap and NormalMap likewise return the same perturbed frame).

Conventions
-----------
* Normal maps use the OpenGL convention by default: green = +b (towards +v).
  DirectX maps store green = -b; :func:`green_sign` owns the switch.
* 8-bit encoding is c = round(255 (x/2 + 1/2)) per component; decoding is x = 2 c/255 - 1
  followed by renormalization.
* Quaternions are (w, x, y, z), unit, w >= 0.
* Euler angles are (roll, pitch, yaw) about x, y, z with R = Rz(yaw) Ry(pitch) Rx(roll)
  (intrinsic z-y'-x'', equivalently extrinsic x, y, z), in radians.
"""

from __future__ import annotations

import numpy as np

from .bump import BlinnTerms, SurfaceSample, blinn_terms, sample_surface
from .frame import TangentFrame
from .heights import HeightField
from .surfaces import Surface
from .texture import TextureMap, texel_centres
from .vecmath import any_perpendicular, cross, dot, normalize, tiny_for

NORMAL_CONVENTIONS = ("opengl", "directx")


def green_sign(convention: str) -> float:
    """+1 for OpenGL (green = +b, towards +v), -1 for DirectX (green = -b)."""
    if convention == "opengl":
        return 1.0
    if convention == "directx":
        return -1.0
    raise ValueError(f"unknown normal-map convention {convention!r}; choose opengl or directx")


# ---------------------------------------------------------------- offset-vector map


def offset_map(height: HeightField, width: int, height_px: int | None = None, wrap=(True, True)) -> TextureMap:
    """The offset-vector map: (Bu, Bv) at every texel centre, a 2-channel texture.

    Slide "Bump Mapping Representation": "we can store Bu and Bv in a 2-component
    texture map ... oriented in tangent space". For an image height of the same size
    these are exactly its central differences; for a procedural field the analytic
    derivatives.
    """
    height_px = width if height_px is None else height_px
    uv = texel_centres(width, height_px)
    bu, bv = height.gradient(uv)
    return TextureMap(np.stack((bu, bv), axis=-1), wrap=wrap)


# ---------------------------------------------------------------- tangent-space normals


def tangent_terms(surface: Surface, height: HeightField, uv) -> BlinnTerms:
    """Blinn's terms at ``uv`` in each point's tangent frame (t, b, n): M (Ou x Ov) and M G.

    Amplitude-free, so re-baking a normal map for a new amplitude is one multiply-add
    and a normalization (:meth:`~explorer.bump.BlinnTerms.unit_normal`).
    """
    return tangent_terms_at(sample_surface(surface, uv), height)


def tangent_terms_at(g: SurfaceSample, height: HeightField) -> BlinnTerms:
    """:func:`tangent_terms` for geometry already sampled (a mesh's, for instance)."""
    bu, bv = height.gradient(g.uv)
    return blinn_terms(g, bu, bv).in_frame(TangentFrame.from_tangents(g.ou, g.ov, g.n))


def tangent_normals(surface: Surface, height: HeightField, amplitude: float, uv, mistake: bool = False) -> np.ndarray:
    """Blinn's N' at ``uv`` expressed in the local frame (t, b, n), unit, (..., 3).

    Where N' has no direction (a pole of the sphere with no bump) the result is +z.
    """
    return tangent_terms(surface, height, uv).unit_normal(amplitude, mistake)


def normal_map(surface: Surface, height: HeightField, amplitude: float, width: int,
               height_px: int | None = None, wrap=(True, True), terms: BlinnTerms | None = None,
               mistake: bool = False) -> TextureMap:
    """Bake the tangent-space normal map (float, unit vectors) at texel centres.

    On the plane (orthonormal unit tangents) this is the familiar
    normalize(-a Bu, -a Bv, 1); on curved surfaces it includes the stretch of Ou and Ov,
    so decoding it in the same frame gives back Blinn's N' exactly at texel centres.
    ``terms`` (from :func:`tangent_terms` at the texel centres) skips the geometry;
    ``mistake`` bakes the classic unit-n + D instead.
    """
    height_px = width if height_px is None else height_px
    if terms is None:
        terms = tangent_terms(surface, height, texel_centres(width, height_px))
    return TextureMap(terms.unit_normal(amplitude, mistake), wrap=wrap)


SNAP8 = 2.0 ** -40
"""8-bit codes are taken of components first rounded to a multiple of this (exact in binary).

A component that is 0 up to rounding noise (the x and y of a flat texel's normal on a curved
surface: about 1e-16, of either sign) sits on the tie 127.5 between two codes: unsnapped, the
noise's sign picked 127 or 128 (5-10 % of the brick's flat texels on the sphere got 127, a
faint dither of +-0.23 degrees). Snapped, it is exactly 0 and always 128. Noise is far below
2^-40 (~1e-12) and codes are 1/255 apart, so no other value changes code but one within
1e-12 of a tie.
"""


def codes8(v) -> np.ndarray:
    """c = round(255 (x/2 + 1/2)) in [0, 255] (float), x first snapped to a multiple of :data:`SNAP8`."""
    x = np.rint(np.asarray(v, dtype=np.float64) * (1.0 / SNAP8)) * SNAP8
    return np.clip(np.rint((x * 0.5 + 0.5) * 255.0), 0, 255)


def encode_rgb8(normals, convention: str = "opengl") -> np.ndarray:
    """Unit tangent-space normals (..., 3) -> uint8 RGB, c = round(255 (x/2 + 1/2)) (see :func:`codes8`)."""
    v = np.array(normals, dtype=np.float64)
    v[..., 1] *= green_sign(convention)
    return codes8(v).astype(np.uint8)


def range_compress_8bit(v) -> np.ndarray:
    """What an 8-bit colour carries of a vector in [-1, 1]: c = round(255 (v/2 + 1/2)) (:func:`codes8`), read
    back as 2c/255 - 1.

    Dot3 passes its per-vertex light vectors this way (slide "Dot3 Bump Mapping":
    "pass the light vector as the vertex color"); no renormalization.
    """
    return codes8(v) * (2.0 / 255.0) - 1.0


def decode_float(normals, convention: str = "opengl") -> np.ndarray:
    """Float tangent-space normals stored OpenGL, read back as ``convention`` says (green times its sign)."""
    v = np.array(normals)
    v[..., 1] *= green_sign(convention)
    return v


def decode_rgb8(rgb, convention: str = "opengl") -> np.ndarray:
    """uint8 RGB -> unit tangent-space normals, x = 2 c/255 - 1 then renormalized.

    Quantization: each component is off by at most 1/255 before renormalization.
    """
    v = np.asarray(rgb, dtype=np.float64) * (2.0 / 255.0) - 1.0
    v[..., 1] *= green_sign(convention)
    return normalize(v)


# ---------------------------------------------------------------- rotations


def rotation_between(a, b) -> np.ndarray:
    """The unit quaternion (w, x, y, z) of the shortest rotation taking a to b.

    Slide "Bump Mapping Representation": the rotation axis is a x b (n x N'). Built as
    normalize(1 + a.b, a x b) for unit a, b, which is stable for small angles and
    exact for a = b (the identity, no NaN). For b = -a the axis is any perpendicular.
    """
    a = normalize(a)
    b = normalize(b)
    w = 1.0 + dot(a, b)
    xyz = cross(a, b)
    anti = w < 1e-12
    if np.any(anti):
        xyz = np.where(anti[..., None], any_perpendicular(a), xyz)
        w = np.where(anti, 0.0, w)
    q = np.concatenate((w[..., None], xyz), axis=-1)
    return q / np.sqrt(np.sum(q * q, axis=-1, keepdims=True))  # |q|^2 = 2 (1 + a.b) >= 2e-12 here: no 0/0


def quat_rotate(q, v) -> np.ndarray:
    """Rotate v (..., 3) by unit quaternion q (..., 4): v + 2w (r x v) + 2 r x (r x v)."""
    q = np.asarray(q)
    w = q[..., :1]
    r = q[..., 1:]
    t = 2.0 * cross(r, v)
    return v + w * t + cross(r, t)


def quat_to_matrix(q) -> np.ndarray:
    """Unit quaternion (..., 4) -> rotation matrix (..., 3, 3)."""
    q = np.asarray(q)
    w, x, y, z = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    m = np.stack(
        (
            1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
            2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
            2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y),
        ),
        axis=-1,
    )
    return m.reshape(q.shape[:-1] + (3, 3))


def matrix_to_quat(m) -> np.ndarray:
    """Rotation matrix (..., 3, 3) -> unit quaternion (..., 4), w >= 0.

    Uses the largest of the four diagonal combinations per matrix (Shepperd's method),
    so it is stable for every rotation, including 180 degrees.
    """
    m = np.asarray(m, dtype=np.float64)
    tr = m[..., 0, 0] + m[..., 1, 1] + m[..., 2, 2]
    cands = np.stack((tr, m[..., 0, 0], m[..., 1, 1], m[..., 2, 2]), axis=-1)
    k = np.argmax(cands, axis=-1)
    q = np.empty(m.shape[:-2] + (4,))
    s = [
        np.sqrt(np.maximum(1 + tr, 0)) * 2,
        np.sqrt(np.maximum(1 + m[..., 0, 0] - m[..., 1, 1] - m[..., 2, 2], 0)) * 2,
        np.sqrt(np.maximum(1 - m[..., 0, 0] + m[..., 1, 1] - m[..., 2, 2], 0)) * 2,
        np.sqrt(np.maximum(1 - m[..., 0, 0] - m[..., 1, 1] + m[..., 2, 2], 0)) * 2,
    ]
    with np.errstate(divide="ignore", invalid="ignore"):
        options = [
            (s[0] / 4, (m[..., 2, 1] - m[..., 1, 2]) / s[0], (m[..., 0, 2] - m[..., 2, 0]) / s[0], (m[..., 1, 0] - m[..., 0, 1]) / s[0]),
            ((m[..., 2, 1] - m[..., 1, 2]) / s[1], s[1] / 4, (m[..., 0, 1] + m[..., 1, 0]) / s[1], (m[..., 0, 2] + m[..., 2, 0]) / s[1]),
            ((m[..., 0, 2] - m[..., 2, 0]) / s[2], (m[..., 0, 1] + m[..., 1, 0]) / s[2], s[2] / 4, (m[..., 1, 2] + m[..., 2, 1]) / s[2]),
            ((m[..., 1, 0] - m[..., 0, 1]) / s[3], (m[..., 0, 2] + m[..., 2, 0]) / s[3], (m[..., 1, 2] + m[..., 2, 1]) / s[3], s[3] / 4),
        ]
    for i, opt in enumerate(options):
        sel = k == i
        q[sel] = np.stack(opt, axis=-1)[sel]
    q = np.where(q[..., :1] < 0, -q, q)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def matrix_to_euler(m) -> np.ndarray:
    """Rotation matrix -> (roll, pitch, yaw) with R = Rz(yaw) Ry(pitch) Rx(roll), radians.

    At gimbal lock (|pitch| = 90 degrees) roll is set to 0 and yaw absorbs the rest.
    """
    m = np.asarray(m, dtype=np.float64)
    sp = np.clip(-m[..., 2, 0], -1.0, 1.0)
    pitch = np.arcsin(sp)
    cp = np.sqrt(m[..., 2, 1] ** 2 + m[..., 2, 2] ** 2)
    locked = cp < 1e-9
    roll = np.where(locked, 0.0, np.arctan2(m[..., 2, 1], m[..., 2, 2]))
    yaw = np.where(locked, np.arctan2(-m[..., 0, 1], m[..., 1, 1]), np.arctan2(m[..., 1, 0], m[..., 0, 0]))
    return np.stack((roll, pitch, yaw), axis=-1)


def euler_to_matrix(e) -> np.ndarray:
    """(roll, pitch, yaw) (..., 3) -> R = Rz(yaw) Ry(pitch) Rx(roll), (..., 3, 3)."""
    e = np.asarray(e, dtype=np.float64)
    cr, sr = np.cos(e[..., 0]), np.sin(e[..., 0])
    cp, sp = np.cos(e[..., 1]), np.sin(e[..., 1])
    cy, sy = np.cos(e[..., 2]), np.sin(e[..., 2])
    m = np.stack(
        (
            cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr,
            sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr,
            -sp, cp * sr, cp * cr,
        ),
        axis=-1,
    )
    return m.reshape(e.shape[:-1] + (3, 3))


def rotation_map(normals_tangent, wrap=(True, True)) -> TextureMap:
    """Per-texel quaternions taking the tangent-space z axis to each stored normal.

    Parameters
    ----------
    normals_tangent : ndarray, (H, W, 3)
        Unit tangent-space normals (for example ``normal_map(...).texels``).
    """
    z = np.zeros_like(normals_tangent)
    z[..., 2] = 1.0
    return TextureMap(rotation_between(z, normals_tangent), wrap=wrap)


def normalize_quat(q) -> np.ndarray:
    """Unit quaternions (renormalizes bilinearly blended ones); one of no length (not above
    :func:`~explorer.vecmath.tiny_for`, the threshold of every normalization) becomes the identity."""
    q = np.asarray(q, dtype=np.float64)
    length = np.linalg.norm(q, axis=-1, keepdims=True)
    ident = np.zeros_like(q)
    ident[..., 0] = 1.0
    some = length > tiny_for(np.float64)
    return np.where(some, q / np.where(some, length, 1.0), ident)
