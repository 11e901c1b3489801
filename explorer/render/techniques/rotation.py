"""The bump as a rotation of the normal, stored per texel as a quaternion (slide "Bump Mapping Representation").

"An alternative representation of bump maps can be viewed as a rotation of the
normal. The rotation axis is the cross-product of N and N'." Each texel stores the
unit quaternion q taking the tangent-space z axis (n) to the baked N'
(:func:`explorer.representations.rotation_map` of the normal map); each pixel blends
the four nearest quaternions bilinearly, renormalizes them (nlerp), rotates z and
takes the result to world space with the pixel's frame. Approximation: nlerp of
blended quaternions instead of slerp; otherwise equal to the float normal map.
"""

from __future__ import annotations

import math

import numpy as np
from .. import kernels
from ..jit import njit, prange

from ...representations import normalize_quat, quat_rotate, rotation_map as rotation_map_reference
from ...texture import TextureMap
from ..context import derived
from .base import Technique, light_world, light_world_fast


def rotated_reference(rotation_map, stencil, frame) -> np.ndarray:
    """World N' = frame(q z q*), q the nlerp-blended quaternion map at each pixel, by numpy: (P, 3)."""
    quat = normalize_quat(rotation_map.sample(None, stencil))
    z = np.zeros((len(quat), 3))
    z[:, 2] = 1.0
    return frame.world_from_tangent(quat_rotate(quat, z))


@njit(cache=True, parallel=True)
def _quaternions(normals, out):
    """Per texel the unit quaternion (w, x, y, z) taking +z to the unit normal: normalize(1 + n_z, z x n).

    The compiled twin of ``rotation_between(z, normals)`` (180 degrees: about +y).
    """
    for k in prange(out.shape[0]):
        w, x, y = 1.0 + normals[k, 2], -normals[k, 1], normals[k, 0]
        if w < 1e-12:  # n = -z: any perpendicular axis; rotation_between picks +y
            w, x, y = 0.0, 0.0, 1.0
        r = math.sqrt(w * w + x * x + y * y)
        out[k, 0], out[k, 1], out[k, 2], out[k, 3] = w / r, x / r, y / r, 0.0


@njit(cache=True, inline="always")
def _rotated_z(quats, uv, width, height, p):
    """Tangent-space N' at pixel p: the bilinear blend (wrapping) of the four quaternions of a W x H map
    around (u, v), renormalized (identity if zero), rotating +z (v + 2w (r x v) + 2 r x (r x v))."""
    st = kernels.texel_stencil(uv[p, 0], uv[p, 1], width, height, True, True)
    q0, q1 = kernels.blend(quats, st, 0), kernels.blend(quats, st, 1)
    q2, q3 = kernels.blend(quats, st, 2), kernels.blend(quats, st, 3)
    length = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    if length > 1e-300:
        w, x, y, z = q0 / length, q1 / length, q2 / length, q3 / length
    else:
        w, x, y, z = 1.0, 0.0, 0.0, 0.0
    tx, ty = 2.0 * y, -2.0 * x  # t = 2 r x (0, 0, 1)
    return w * tx + (y * 0.0 - z * ty), w * ty + (z * tx - x * 0.0), 1.0 + (x * ty - y * tx)


@njit(cache=True, parallel=True)
def _rotate_z(quats, uv, width, height, t, b, n, out):
    """World N' per pixel: :func:`_rotated_z` taken to world space with the pixel's frame (t, b, n)."""
    for p in prange(out.shape[0]):
        vx, vy, vz = _rotated_z(quats, uv, width, height, p)
        for c in range(3):
            out[p, c] = vx * t[p, c] + vy * b[p, c] + vz * n[p, c]


@njit(cache=True, parallel=True)
def _rotate_z_framed(quats, uv, width, height, ou, n, w, out):
    """:func:`_rotate_z` with each pixel's frame computed where it is used (kernels.frame_at: the frame
    quantity's bits, without its two (P, 3) arrays). Returns how many pixels had no frame (Ou without a
    direction off n); then the caller redoes them all with the frame quantity's fallbacks."""
    lost = 0
    for p in prange(out.shape[0]):
        tx, ty, tz, bx, by, bz = kernels.frame_at(p, ou, n, w[p])
        if tx != tx:
            lost += 1
            continue
        vx, vy, vz = _rotated_z(quats, uv, width, height, p)
        out[p, 0] = vx * tx + vy * bx + vz * n[p, 0]
        out[p, 1] = vx * ty + vy * by + vz * n[p, 1]
        out[p, 2] = vx * tz + vy * bz + vz * n[p, 2]
    return lost


@derived(uses=("normal_map",))
def rotation_map(q) -> TextureMap:
    """Per-texel quaternions taking z to the normal map's N' (compiled twin of ``rotation_map``)."""
    texels = q.normal_map.texels
    if not q.options.compiled:
        return rotation_map_reference(texels)
    h, w = texels.shape[:2]
    out = np.empty((h * w, 4))
    _quaternions(texels.reshape(-1, 3), out)
    return TextureMap(out.reshape(h, w, 4), copy=False)  # a new array, handed over


@derived(uses=("rotation_map", "map_stencil", "uv", "geometry", "frame", "dtype"))
def rotated_normal(q) -> np.ndarray:
    """World N' = frame(q z q*) with q the nlerp-blended quaternion map at each pixel (compiled twin of
    :func:`rotated_reference`)."""
    uv, g = q.uv, q.geometry
    if not (q.options.compiled and uv.dtype == np.float64 and g.n.dtype == np.float64):
        return rotated_reference(q.rotation_map, q.map_stencil, q.frame).astype(q.dtype)
    quats = q.rotation_map.texels
    flat, (h, w) = quats.reshape(-1, 4), quats.shape[:2]
    out = np.empty((len(uv), 3))
    hand = np.ones(len(uv)) if g.handedness is None else np.ascontiguousarray(g.handedness[:, 0], dtype=np.float64)
    if _rotate_z_framed(flat, uv, w, h, g.ou, g.n, hand, out):  # a pixel on a pole: the frame's fallbacks
        f = q.frame
        _rotate_z(flat, uv, w, h, f.t, f.b, f.n, out)
    return out.astype(q.dtype, copy=False)


def shade(ctx):
    """N' = R n, lit in world space."""
    return light_world(ctx, ctx.rotated_normal)


def fast(ctx, out) -> None:
    light_world_fast(ctx, ctx.rotated_normal, ctx.geometry.n, 0.0, out)


def inputs(ctx) -> list:
    return [ctx.rotated_normal, ctx.geometry.n, ctx.geometry.n, ctx.view_dirs]


TECHNIQUE = Technique("rotation", "Bump Mapping Representation", "n rotated by a stored quaternion map", shade, fast,
                      inputs=inputs)
