"""Compiled twins of :mod:`explorer.render.techniques.rotation` (same names, same steps)."""

from __future__ import annotations

import math

import numpy as np

from ...texture import TextureMap
from ..twins import register
from . import kernels
from .base import light_world_fast
from .jit import njit, prange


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
def _blended(quats, uv, width, height, p):
    """The bilinear blend (wrapping) of the four quaternions of a W x H map around pixel p's (u, v)."""
    st = kernels.texel_stencil(uv[p, 0], uv[p, 1], width, height, True, True)
    return kernels.blend(quats, st, 0), kernels.blend(quats, st, 1), kernels.blend(quats, st, 2), \
        kernels.blend(quats, st, 3)


@njit(cache=True, inline="always")
def _rotate_by(q0, q1, q2, q3):
    """+z rotated by the quaternion q renormalized (identity if zero): v + 2w (r x v) + 2 r x (r x v). No
    branch: the identity is picked by selects, so that a loop of it vectorizes."""
    length = math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    some = length > kernels.NO_DIRECTION  # normalize_quat's rule
    w = q0 / length if some else 1.0
    x = q1 / length if some else 0.0
    y = q2 / length if some else 0.0
    z = q3 / length if some else 0.0
    tx, ty = 2.0 * y, -2.0 * x  # t = 2 r x (0, 0, 1)
    return w * tx + (y * 0.0 - z * ty), w * ty + (z * tx - x * 0.0), 1.0 + (x * ty - y * tx)


@njit(cache=True, inline="always")
def _rotated_z(quats, uv, width, height, p):
    """Tangent-space N' at pixel p: the blended quaternion (:func:`_blended`) rotating +z (:func:`_rotate_by`)."""
    q0, q1, q2, q3 = _blended(quats, uv, width, height, p)
    return _rotate_by(q0, q1, q2, q3)


@njit(cache=True, parallel=True)
def _rotate_z(quats, uv, width, height, t, b, n, out):
    """World N' per pixel: :func:`_rotated_z` taken to world space with the pixel's frame (t, b, n)."""
    for p in prange(out.shape[0]):
        vx, vy, vz = _rotated_z(quats, uv, width, height, p)
        for c in range(3):
            out[p, c] = vx * t[p, c] + vy * b[p, c] + vz * n[p, c]


@njit(cache=True, inline="always")
def _framed_pixel(quats, uv, width, height, ou, n, w, out, p):
    """Pixel p of :func:`_rotate_z_framed` by itself; False (``out`` untouched) where it has no frame."""
    tx, ty, tz, bx, by, bz = kernels.frame_at(p, ou, n, w[p])
    if tx != tx:
        return False
    vx, vy, vz = _rotated_z(quats, uv, width, height, p)
    out[p, 0] = vx * tx + vy * bx + vz * n[p, 0]
    out[p, 1] = vx * ty + vy * by + vz * n[p, 1]
    out[p, 2] = vx * tz + vy * bz + vz * n[p, 2]
    return True


@njit(cache=True, error_model="numpy")
def _framed_lanes(m, t):
    """A block of :func:`_rotate_z_framed` in place, without a branch (vectorized): rows q (0-3), Ou
    (4-6), n (7-9), the bitangent sign (10) in; N' (0-2) out, and row 11 = 1 where the frame's t needs
    :func:`kernels.unit`'s other paths (then the caller computes the pixel by itself).
    :func:`kernels.frame_at` and :func:`_rotate_by`, operation for operation."""
    b = kernels.BLOCK
    for i in range(m):
        nx, ny, nz = t[7 * b + i], t[8 * b + i], t[9 * b + i]
        ax, ay, az = t[4 * b + i], t[5 * b + i], t[6 * b + i]
        d = ax * nx + ay * ny + az * nz
        tx, ty, tz, odd = kernels.unit_lanes(ax - d * nx, ay - d * ny, az - d * nz)
        s = t[10 * b + i]
        bx, by, bz = s * (ny * tz - nz * ty), s * (nz * tx - nx * tz), s * (nx * ty - ny * tx)
        vx, vy, vz = _rotate_by(t[i], t[b + i], t[2 * b + i], t[3 * b + i])
        t[i] = vx * tx + vy * bx + vz * nx
        t[b + i] = vx * ty + vy * by + vz * ny
        t[2 * b + i] = vx * tz + vy * bz + vz * nz
        t[11 * b + i] = 1.0 if odd else 0.0


@njit(cache=True, parallel=True, error_model="numpy")
def _rotate_z_framed(quats, uv, width, height, ou, n, w, out):
    """:func:`_rotate_z` with each pixel's frame computed where it is used (kernels.frame_at: the frame
    quantity's bits, without its two (P, 3) arrays). Returns how many pixels had no frame (Ou without a
    direction off n), which it leaves untouched; then the caller redoes them all with the frame
    quantity's fallbacks.

    A block of :data:`kernels.BLOCK` pixels at a time: the blended quaternions (the map's
    lookups) and the pixels' Ou, n and sign copied into rows of a flat work array,
    :func:`_framed_lanes` over them (vectorized), then N' stored; a pixel whose t needs
    unit's scaling, or has no direction, is computed again by itself.
    """
    b = kernels.BLOCK
    lost = 0
    for blk in prange((out.shape[0] + b - 1) // b):
        lost += _framed_block(quats, uv, width, height, ou, n, w, out, blk * b, min(out.shape[0] - blk * b, b))
    return lost


@njit(cache=True, error_model="numpy")
def _framed_block(quats, uv, width, height, ou, n, w, out, lo, m):
    """The m pixels of :func:`_rotate_z_framed` from ``lo`` on; returns how many had no frame."""
    b = kernels.BLOCK
    t = np.empty(12 * b)
    for i in range(m):
        p = lo + i
        q0, q1, q2, q3 = _blended(quats, uv, width, height, p)
        t[i], t[b + i], t[2 * b + i], t[3 * b + i] = q0, q1, q2, q3
        for c in range(3):
            t[(4 + c) * b + i] = ou[p, c]
            t[(7 + c) * b + i] = n[p, c]
        t[10 * b + i] = w[p]
    _framed_lanes(m, t)
    missing = 0
    for i in range(m):
        p = lo + i
        if t[11 * b + i] != 0.0:
            if not _framed_pixel(quats, uv, width, height, ou, n, w, out, p):
                missing += 1
            continue
        out[p, 0], out[p, 1], out[p, 2] = t[i], t[b + i], t[2 * b + i]
    return missing


@register("techniques.rotation.rotation_map")
def rotation_map(q) -> TextureMap:
    """Per-texel quaternions taking z to the normal map's N' by :func:`_quaternions`."""
    texels = q.normal_map.texels
    h, w = texels.shape[:2]
    out = np.empty((h * w, 4))
    _quaternions(texels.reshape(-1, 3), out)
    return TextureMap(out.reshape(h, w, 4), copy=False)  # a new array, handed over


@register("techniques.rotation.rotated_normal")
def rotated_normal(q) -> np.ndarray:
    """World N' by :func:`_rotate_z_framed` (each pixel's frame where it is used), :func:`_rotate_z` with the
    frame quantity where a pixel on a pole needs its fallbacks. Float64 only."""
    uv, g = q.uv, q.geometry
    if not (uv.dtype == np.float64 and g.n.dtype == np.float64):
        return NotImplemented
    quats = q.rotation_map.texels
    flat, (h, w) = quats.reshape(-1, 4), quats.shape[:2]
    out = np.empty((len(uv), 3))
    hand = np.ones(len(uv)) if g.handedness is None else np.ascontiguousarray(g.handedness[:, 0], dtype=np.float64)
    if _rotate_z_framed(flat, uv, w, h, g.ou, g.n, hand, out):  # a pixel on a pole: the frame's fallbacks
        f = q.frame
        _rotate_z(flat, uv, w, h, f.t, f.b, f.n, out)
    return out.astype(q.dtype, copy=False)


@register("technique.rotation")
def rotation(ctx, out) -> None:
    light_world_fast(ctx, ctx.rotated_normal, ctx.geometry.n, 0.0, out)

