"""Fused per-pixel shading loops compiled with numba: the fast path of the re-shade.

The numpy functions of :mod:`explorer.lighting` and of each technique's module
(:mod:`explorer.render.techniques`) *define* the shading; these kernels compute the
same numbers in one pass over the
pixels, with no whole-array temporaries (the vectorized ones take a block of :data:`BLOCK`
pixels at a time through a small work array), which is what makes moving a slider interactive
(numpy's chain of whole-array operations reads and writes every pixel's arrays many times over;
``bump-explorer bench render`` prints both). Tests assert the two paths
agree to 1e-6 for every technique they cover. Here are the pieces every technique's
kernel shares (the unit vector, Blinn-Phong of one pixel) and the world-space kernel
of ``none``, ``blinn``, ``offset-map`` and ``rotation``; Dot3's own kernel lives in
:mod:`explorer.render.techniques.normal_map`.

The pixel loops run in parallel over the cores (``prange``; each pixel is written by
one iteration only, so the result does not depend on the thread count). Compiled
code is cached on disk by numba (``cache=True``), so only the first run on a machine
pays the compile time; ``bump-explorer bench render`` reports it.
"""

from __future__ import annotations

import math

import numpy as np

from ...vecmath import direct_range, tiny_for
from . import lighting
from .jit import njit, prange

NO_DIRECTION = tiny_for(np.float64)  # explorer.vecmath's rule of normalization, for float64 (see unit)
_DIRECT_LO, _DIRECT_HI = direct_range(np.float64)


@njit(cache=True, inline="always")
def light_and_half(px, py, pz, light, point_light, vx, vy, vz):
    """Unit L towards a directional light (``light`` its direction) or a point light (its position), and H."""
    if point_light:
        lx, ly, lz = unit(light[0] - px, light[1] - py, light[2] - pz, 0.0, 0.0, 1.0)
    else:
        lx, ly, lz = unit(light[0], light[1], light[2], 0.0, 0.0, 1.0)
    hx, hy, hz = unit(lx + vx, ly + vy, lz + vz, lx, ly, lz)
    return lx, ly, lz, hx, hy, hz


@njit(cache=True, parallel=True)
def bilinear(values, uv, wrap_u, wrap_v, out):
    """Bilinear samples of a (H, W) image at (P, 2) uv: the twin of explorer.texture.sample_bilinear.

    Row 0 is v = 1 (explorer.texture.texel_coords); wrap or clamp per direction.
    """
    for p in prange(out.shape[0]):
        out[p] = bilinear_at(values, uv[p, 0], uv[p, 1], wrap_u, wrap_v)


@njit(cache=True, inline="always")
def barycentric(values, faces, tri, bary, p, c):
    """Column c of per-vertex ``values`` (V, C) blended at pixel p by its triangle's barycentrics: the one
    compiled interpolation, :meth:`TriMesh.interpolate <explorer.render.mesh.TriMesh.interpolate>`'s sum in
    its order."""
    f = tri[p]
    return (values[faces[f, 0], c] * bary[p, 0] + values[faces[f, 1], c] * bary[p, 1]) + \
        values[faces[f, 2], c] * bary[p, 2]


@njit(cache=True, parallel=True)
def interpolate(values, faces, tri, bary, out):
    """Barycentric blend of per-vertex rows at pixels: the twin of TriMesh.interpolate."""
    for p in prange(out.shape[0]):
        for c in range(out.shape[1]):
            out[p, c] = barycentric(values, faces, tri, bary, p, c)


@njit(cache=True, inline="always")
def _corners(u, v, w, h, wrap_u, wrap_v):
    """The four texels (columns xa, xb, rows ya, yb) and the fractions (fx, fy) a bilinear lookup at (u, v)
    of a W x H image reads: the twin of explorer.texture.bilinear_stencil (row 0 is v = 1)."""
    x = u * w - 0.5
    y = (1.0 - v) * h - 0.5
    x0, y0 = math.floor(x), math.floor(y)
    fx, fy = x - x0, y - y0
    i0, j0 = int(x0), int(y0)
    if wrap_u:
        xa, xb = _wrap_pair(i0, w)
    else:
        xa, xb = min(max(i0, 0), w - 1), min(max(i0 + 1, 0), w - 1)
    if wrap_v:
        ya, yb = _wrap_pair(j0, h)
    else:
        ya, yb = min(max(j0, 0), h - 1), min(max(j0 + 1, 0), h - 1)
    return xa, xb, ya, yb, fx, fy


@njit(cache=True, inline="always")
def _wrap_pair(i, n):
    """(i mod n, (i + 1) mod n) without an integer division where (u, v) lies in [0, 1], the usual case:
    a division costs as much as the rest of a bilinear lookup."""
    if 0 <= i and i < n - 1:
        return i, i + 1
    if i == n - 1 or i == -1:
        return n - 1, 0
    return i % n, (i + 1) % n


@njit(cache=True, inline="always")
def bilinear_at(values, u, v, wrap_u, wrap_v):
    """One bilinear sample of a (H, W) image at (u, v): a point of explorer.texture.sample_bilinear."""
    h, w = values.shape
    xa, xb, ya, yb, fx, fy = _corners(u, v, w, h, wrap_u, wrap_v)
    a = (1 - fx) * (1 - fy) * values[ya, xa]
    a += fx * (1 - fy) * values[ya, xb]
    a += (1 - fx) * fy * values[yb, xa]
    a += fx * fy * values[yb, xb]
    return a


@njit(cache=True, inline="always")
def texel_stencil(u, v, width, height, wrap_u, wrap_v):
    """The four flat texel indices and weights a bilinear lookup at (u, v) of a W x H map reads: one
    point of explorer.texture.bilinear_stencil (its expressions; the same bits).

    Computed where it is read, per pixel, instead of stored: four indices and four
    weights per pixel cost more to write and read back than to recompute from (u, v).
    """
    xa, xb, ya, yb, fx, fy = _corners(u, v, width, height, wrap_u, wrap_v)
    return (ya * width + xa, ya * width + xb, yb * width + xa, yb * width + xb,
            (1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy)


@njit(cache=True, inline="always")
def blend(texels, st, c):
    """Channel c of the bilinear blend of flat ``texels`` (T, C) with a :func:`texel_stencil` ``st``,
    summed in the order of explorer.texture.apply_stencil."""
    a = st[4] * texels[st[0], c]
    a += st[5] * texels[st[1], c]
    a += st[6] * texels[st[2], c]
    a += st[7] * texels[st[3], c]
    return a


@njit(cache=True, inline="always")
def _blinn_at(p, bu, bv, n, ou, ov, g):
    """g[p] = Bu (n x Ov) - Bv (n x Ou), the crosses written as explorer.vecmath.cross computes them."""
    nx, ny, nz = n[p, 0], n[p, 1], n[p, 2]
    ax, ay, az = ou[p, 0], ou[p, 1], ou[p, 2]
    bx, by, bz = ov[p, 0], ov[p, 1], ov[p, 2]
    g[p, 0] = bu * (ny * bz - nz * by) - bv * (ny * az - nz * ay)
    g[p, 1] = bu * (nz * bx - nx * bz) - bv * (nz * ax - nx * az)
    g[p, 2] = bu * (nx * by - ny * bx) - bv * (nx * ay - ny * ax)


@njit(cache=True, parallel=True)
def lookup_blinn(texels, uv, width, height, n, ou, ov, g):
    """G = Bu (n x Ov) - Bv (n x Ou) with (Bu, Bv) a bilinear lookup (wrapping) of a W x H offset map, flat
    (T, 2), at (P, 2) uv (explorer.bump.blinn_terms of the lookup; the same bits)."""
    for p in prange(g.shape[0]):
        st = texel_stencil(uv[p, 0], uv[p, 1], width, height, True, True)
        _blinn_at(p, blend(texels, st, 0), blend(texels, st, 1), n, ou, ov, g)


@njit(cache=True, parallel=True)
def image_gradient(values, uv, wrap_u, wrap_v, bu, bv):
    """(Bu, Bv) of a (H, W) height image at (P, 2) uv: the twin of explorer.heights.ImageHeight.gradient.

    One-texel central differences of the bilinear height, scaled to (u, v) units.
    """
    h, w = values.shape
    du, dv = 1.0 / w, 1.0 / h
    for p in prange(uv.shape[0]):
        u, v = uv[p, 0], uv[p, 1]
        bu[p] = (bilinear_at(values, u + du, v, wrap_u, wrap_v) - bilinear_at(values, u - du, v, wrap_u, wrap_v)) \
            * (w / 2.0)
        bv[p] = (bilinear_at(values, u, v + dv, wrap_u, wrap_v) - bilinear_at(values, u, v - dv, wrap_u, wrap_v)) \
            * (h / 2.0)


@njit(cache=True, inline="always")
def _frame_at(p, ax, ay, az, bx, by, bz, fx, fy, fz, n, base, w):
    """Point p of :func:`tangent_geometry` from its tangents (a, b) and analytic unit normal f."""
    cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    base[p, 0], base[p, 1], base[p, 2] = cx, cy, cz
    size = (math.sqrt(ax * ax + ay * ay + az * az) + math.sqrt(bx * bx + by * by + bz * bz)) ** 2
    length = math.sqrt(cx * cx + cy * cy + cz * cz)
    if length <= 1e-9 * size:
        nx, ny, nz = fx, fy, fz
    else:
        nx, ny, nz = unit(cx, cy, cz, fx, fy, fz)
    n[p, 0], n[p, 1], n[p, 2] = nx, ny, nz
    mirrored = (cx * nx + cy * ny + cz * nz) < 0 and length > 1e-9 * size
    w[p] = -1.0 if mirrored else 1.0


@njit(cache=True, parallel=True)
def tangent_geometry(ou, ov, fallback, n, base, w):
    """Per point: n from the tangents (explorer.surfaces.unit_normal_from_tangents), Ou x Ov and the
    bitangent sign (explorer.frame.handedness), each as the numpy code computes it."""
    for p in prange(ou.shape[0]):
        _frame_at(p, ou[p, 0], ou[p, 1], ou[p, 2], ov[p, 0], ov[p, 1], ov[p, 2], fallback[p, 0], fallback[p, 1],
                  fallback[p, 2], n, base, w)


# The parametric surfaces the compiled geometry knows (explorer.surfaces; anything else uses numpy).
PLANE, SPHERE, TORUS, CYLINDER = 0, 1, 2, 3
_TWO_PI = 2.0 * math.pi


# fdlibm's split of pi/2 (33 bits, 33 bits, then 53: e_rem_pio2.c) and its minimax polynomials of
# sin and cos on [-pi/4, pi/4] (k_sin.c, k_cos.c; error below one ulp there)
_PIO2_1, _PIO2_2, _PIO2_2T = 1.57079632673412561417e+00, 6.07710050630396597660e-11, 2.02226624879595063154e-21
_S1, _S2, _S3 = -1.66666666666666324348e-01, 8.33333333332248946124e-03, -1.98412698298579493134e-04
_S4, _S5, _S6 = 2.75573137070700676789e-06, -2.50507602534068634195e-08, 1.58969099521155010221e-10
_C1, _C2, _C3 = 4.16666666666666019037e-02, -1.38888888888741095749e-03, 2.48015872894767294178e-05
_C4, _C5, _C6 = -2.75573143513906633035e-07, 2.08757232129817482790e-09, -1.13596475577881948265e-11


_SINCOS_REDUCED = 524288.0  # 2^19: below it :func:`_sincos_reduced` is :func:`sincos`


@njit(cache=True, inline="always")
def sincos(x):
    """(sin x, cos x) within 2 ulp of libm's, in one reduction and two short polynomials with no call (libm's
    sin and cos, a call each, were most of the surface pass of a sphere).

    x = k pi/2 + r with |r| <= pi/4 (Cody and Waite's reduction with fdlibm's three-part pi/2: k times
    each of the first two parts is exact for |x| < 2^19), then fdlibm's kernels without their tail
    term. Beyond 2^19 or for NaN: libm.
    """
    if not abs(x) < _SINCOS_REDUCED:
        return math.sin(x), math.cos(x)
    return _sincos_reduced(x)


@njit(cache=True, inline="always")
def _sincos_reduced(x):
    """:func:`sincos` for |x| < 2^19, without a branch: the quadrant picks its signs and order by selects,
    so that a loop of it vectorizes (4 angles at a time with AVX2; the same bits)."""
    k = math.floor(x * 0.6366197723675814 + 0.5)  # nearest whole number of quarter turns
    r = ((x - k * _PIO2_1) - k * _PIO2_2) - k * _PIO2_2T
    z = r * r
    sn = r + r * z * (_S1 + z * (_S2 + z * (_S3 + z * (_S4 + z * (_S5 + z * _S6)))))
    hz = 0.5 * z
    w = 1.0 - hz
    cs = w + (((1.0 - w) - hz) + z * z * (_C1 + z * (_C2 + z * (_C3 + z * (_C4 + z * (_C5 + z * _C6))))))
    q = int(k) & 3  # (sin, cos) is (sn, cs), (cs, -sn), (-sn, -cs), (-cs, sn) for q = 0 .. 3
    odd = (q & 1) == 1
    first = cs if odd else sn
    second = sn if odd else cs
    return (-first if q >= 2 else first), (-second if (q == 1 or q == 2) else second)


@njit(cache=True, inline="always")
def _angles(kind, u, v):
    """The angles surface ``kind`` takes the sines and cosines of at (u, v) (0 where it has none)."""
    if kind == SPHERE:
        return _TWO_PI * u, math.pi * v - math.pi / 2  # longitude, latitude
    if kind == TORUS:
        return _TWO_PI * u, _TWO_PI * v
    if kind == CYLINDER:
        return _TWO_PI * u, 0.0
    return 0.0, 0.0


@njit(cache=True, inline="always")
def _surface_from(kind, a, b, u, v, s, c, S, C):
    """:func:`_surface_at` given the sine and cosine of its first angle (s, c) and second (S, C)."""
    if kind == SPHERE:  # a = radius
        return (a * C * c, a * C * s, a * S, -_TWO_PI * a * C * s, _TWO_PI * a * C * c, 0.0,
                -math.pi * a * S * c, -math.pi * a * S * s, math.pi * a * C, C * c, C * s, S)
    if kind == TORUS:  # a = major, b = minor radius
        ring = a + b * C
        return (ring * c, ring * s, b * S, -_TWO_PI * ring * s, _TWO_PI * ring * c, 0.0,
                -_TWO_PI * b * S * c, -_TWO_PI * b * S * s, _TWO_PI * b * C, C * c, C * s, S)
    if kind == CYLINDER:  # a = radius, b = height
        return (a * c, a * s, b * (v - 0.5), -_TWO_PI * a * s, _TWO_PI * a * c, 0.0, 0.0, 0.0, b, c, s, 0.0)
    return (u, v, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)  # PLANE


@njit(cache=True, inline="always")
def _surface_at(kind, a, b, u, v):
    """O, Ou, Ov and the analytic unit normal of surface ``kind`` (dimensions a, b) at (u, v): 12 numbers.

    The twin of the ``point``, ``tangents`` and ``unit_normal`` methods of
    :mod:`explorer.surfaces` (the same expressions in the same order; the sines and
    cosines are :func:`sincos`'s, within 2 ulp of numpy's).
    """
    x1, x2 = _angles(kind, u, v)
    (s, c), (S, C) = sincos(x1), sincos(x2)
    return _surface_from(kind, a, b, u, v, s, c, S, C)


def surface_code(surface):
    """(kind, a, b) of a surface :func:`surface_geometry` evaluates, or None (then numpy does)."""
    from ...surfaces import Cylinder, Plane, Sphere, Torus

    t = type(surface)
    if t is Plane:
        return PLANE, 0.0, 0.0
    if t is Sphere:
        return SPHERE, float(surface.radius), 0.0
    if t is Torus:
        return TORUS, float(surface.major), float(surface.minor)
    if t is Cylinder:
        return CYLINDER, float(surface.radius), float(surface.height)
    return None


BLOCK = 256
"""Points a block of the vectorized kernels takes at a time (:func:`surface_geometry`, :func:`_shade_world8`,
the rotation lookup): its rows of work (at most 19 x 256 doubles) stay in the core's own caches."""


@njit(cache=True, inline="always")
def unit_lanes(x, y, z):
    """:func:`unit`'s v / |v| without a branch (so that a loop of it vectorizes), and whether it does
    not apply (|v|^2 out of range, or NaN: then :func:`unit` itself is needed)."""
    sq = x * x + y * y + z * z
    r = math.sqrt(sq)
    return x / r, y / r, z / r, not ((sq > _DIRECT_LO) & (sq < _DIRECT_HI))


@njit(cache=True, inline="always")
def _frame_lanes(ax, ay, az, bx, by, bz, fx, fy, fz):
    """:func:`_frame_at`'s Ou x Ov, n and sign without a branch (so that a loop of it vectorizes), and
    whether they need :func:`unit`'s scaled path (|Ou x Ov|^2 out of range, or NaN): then they are
    not its, and the caller computes that point by :func:`_frame_at`."""
    cx, cy, cz = ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx
    size = (math.sqrt(ax * ax + ay * ay + az * az) + math.sqrt(bx * bx + by * by + bz * bz)) ** 2
    length = math.sqrt(cx * cx + cy * cy + cz * cz)
    flat = length <= 1e-9 * size
    ux, uy, uz, scaled = unit_lanes(cx, cy, cz)
    nx = fx if flat else ux
    ny = fy if flat else uy
    nz = fz if flat else uz
    mirrored = ((cx * nx + cy * ny + cz * nz) < 0) & (length > 1e-9 * size)
    return cx, cy, cz, nx, ny, nz, (-1.0 if mirrored else 1.0), (not flat) & scaled


@njit(cache=True, inline="always")
def _surface_lanes(kind, a, b, m, t):
    """Rows 2 .. 18 of a block ``t`` of :func:`surface_geometry` from its rows 0 and 1 (u, v): O, Ou,
    Ov, Ou x Ov, n, the sign, and 1 where the point must be computed again point by point.

    ``t`` is flat, row r at r * BLOCK: constant offsets, which the vectorizer needs (a 2D
    array's runtime strides, or the (P, 3) arrays' interleaved rows, keep a loop scalar).
    """
    for i in range(m):
        u, v = t[i], t[BLOCK + i]
        x1, x2 = _angles(kind, u, v)
        near = (abs(x1) < _SINCOS_REDUCED) & (abs(x2) < _SINCOS_REDUCED)
        s, c = _sincos_reduced(x1 if near else 0.0)
        S, C = _sincos_reduced(x2 if near else 0.0)
        px, py, pz, ax, ay, az, bx, by, bz, fx, fy, fz = _surface_from(kind, a, b, u, v, s, c, S, C)
        cx, cy, cz, nx, ny, nz, sign, scaled = _frame_lanes(ax, ay, az, bx, by, bz, fx, fy, fz)
        t[2 * BLOCK + i], t[3 * BLOCK + i], t[4 * BLOCK + i] = px, py, pz
        t[5 * BLOCK + i], t[6 * BLOCK + i], t[7 * BLOCK + i] = ax, ay, az
        t[8 * BLOCK + i], t[9 * BLOCK + i], t[10 * BLOCK + i] = bx, by, bz
        t[11 * BLOCK + i], t[12 * BLOCK + i], t[13 * BLOCK + i] = cx, cy, cz
        t[14 * BLOCK + i], t[15 * BLOCK + i], t[16 * BLOCK + i] = nx, ny, nz
        t[17 * BLOCK + i] = sign
        t[18 * BLOCK + i] = 1.0 if (scaled | (not near)) else 0.0


# One compiled loop per surface kind, its kind a constant (no branch left in the loop), each a function
# of its own: inlined into one kernel they compile several times slower than apart.
@njit(cache=True, error_model="numpy")
def _sphere_lanes(a, b, m, t):
    _surface_lanes(SPHERE, a, b, m, t)


@njit(cache=True, error_model="numpy")
def _torus_lanes(a, b, m, t):
    _surface_lanes(TORUS, a, b, m, t)


@njit(cache=True, error_model="numpy")
def _cylinder_lanes(a, b, m, t):
    _surface_lanes(CYLINDER, a, b, m, t)


@njit(cache=True, inline="always")
def _surface_into(kind, a, b, u, v, p, point, ou, ov, n, base, w):
    """Point p of :func:`surface_geometry` by itself: :func:`_surface_at`, then :func:`_frame_at`."""
    px, py, pz, ax, ay, az, bx, by, bz, fx, fy, fz = _surface_at(kind, a, b, u, v)
    point[p, 0], point[p, 1], point[p, 2] = px, py, pz
    ou[p, 0], ou[p, 1], ou[p, 2] = ax, ay, az
    ov[p, 0], ov[p, 1], ov[p, 2] = bx, by, bz
    _frame_at(p, ax, ay, az, bx, by, bz, fx, fy, fz, n, base, w)


@njit(cache=True, error_model="numpy")  # not inlined: rarely called, and compiled once
def _surface_point(kind, a, b, u, v, p, point, ou, ov, n, base, w):
    _surface_into(kind, a, b, u, v, p, point, ou, ov, n, base, w)


@njit(cache=True, error_model="numpy")
def _plane_points(uv, lo, m, point, ou, ov, n, base, w):
    """The plane's block point by point: it takes no sine, and the copies would cost more than it."""
    for p in range(lo, lo + m):
        _surface_into(PLANE, 0.0, 0.0, uv[p, 0], uv[p, 1], p, point, ou, ov, n, base, w)


@njit(cache=True, error_model="numpy")
def _store_block(kind, a, b, lo, m, t, point, ou, ov, n, base, w):
    """A block's rows into the (P, 3) outputs from point ``lo`` on; a point marked for it again point by point."""
    for i in range(m):
        p = lo + i
        if t[18 * BLOCK + i] != 0.0:
            _surface_point(kind, a, b, t[i], t[BLOCK + i], p, point, ou, ov, n, base, w)
            continue
        for c in range(3):
            point[p, c] = t[(2 + c) * BLOCK + i]
            ou[p, c] = t[(5 + c) * BLOCK + i]
            ov[p, c] = t[(8 + c) * BLOCK + i]
            base[p, c] = t[(11 + c) * BLOCK + i]
            n[p, c] = t[(14 + c) * BLOCK + i]
        w[p] = t[17 * BLOCK + i]


@njit(cache=True, parallel=True, error_model="numpy")
def surface_geometry(kind, a, b, uv, point, ou, ov, n, base, w):
    """O, analytic Ou and Ov, then everything :func:`tangent_geometry` computes, over (P, 2) uv.

    The same bits as :func:`_surface_at` and :func:`_frame_at` at every point, computed a
    block of :data:`BLOCK` points at a time (the plane, which takes no sine, point by
    point): the block's u and v copied into rows of a flat work array, a loop without
    branches over them (:func:`_surface_lanes`, which LLVM vectorizes), then the rows stored. The rare point
    whose angle is beyond :func:`_sincos_reduced`'s range (or NaN), or whose normal needs
    :func:`unit`'s scaled path, is computed again by itself.
    """
    m_all = uv.shape[0]
    for blk in prange((m_all + BLOCK - 1) // BLOCK):
        lo = blk * BLOCK
        m = min(m_all - lo, BLOCK)
        if kind == PLANE:
            _plane_points(uv, lo, m, point, ou, ov, n, base, w)
            continue
        t = np.empty(19 * BLOCK)  # rows: u, v, O (3), Ou (3), Ov (3), Ou x Ov (3), n (3), sign, redo
        for i in range(m):
            t[i] = uv[lo + i, 0]
            t[BLOCK + i] = uv[lo + i, 1]
        if kind == SPHERE:
            _sphere_lanes(a, b, m, t)
        elif kind == TORUS:
            _torus_lanes(a, b, m, t)
        else:
            _cylinder_lanes(a, b, m, t)
        _store_block(kind, a, b, lo, m, t, point, ou, ov, n, base, w)


@njit(cache=True, inline="always")
def frame_at(p, ou, n, s):
    """t = normalize(Ou - (Ou.n) n) and b = s (n x t) at point p: 6 numbers (one point of
    TangentFrame.from_tangents; the same bits). t is NaN where Ou has no direction off n."""
    nx, ny, nz = n[p, 0], n[p, 1], n[p, 2]
    d = ou[p, 0] * nx + ou[p, 1] * ny + ou[p, 2] * nz
    tx, ty, tz = unit(ou[p, 0] - d * nx, ou[p, 1] - d * ny, ou[p, 2] - d * nz, math.nan, math.nan, math.nan)
    return tx, ty, tz, s * (ny * tz - nz * ty), s * (nz * tx - nx * tz), s * (nx * ty - ny * tx)


@njit(cache=True, parallel=True)
def tangent_frame(ou, ov, n, w, t, b):
    """t = normalize(Ou - (Ou.n) n) and b = w (n x t) per point (the twin of TangentFrame.from_tangents;
    the same bits). Where Ou has no direction off n, t is NaN: the caller takes the numpy fallbacks there."""
    for p in prange(ou.shape[0]):
        t[p, 0], t[p, 1], t[p, 2], b[p, 0], b[p, 1], b[p, 2] = frame_at(p, ou, n, w[p])


@njit(cache=True, parallel=True)
def blinn_bump(bu, bv, n, ou, ov, g):
    """G = Bu (n x Ov) - Bv (n x Ou) per point (the twin of explorer.bump.blinn_terms; the same bits)."""
    for p in prange(g.shape[0]):
        _blinn_at(p, bu[p], bv[p], n, ou, ov, g)


@njit(cache=True, parallel=True)
def towards(eye, points, out):
    """Unit vectors from each point towards ``eye`` (the twin of Camera.view_vectors; the same bits)."""
    ex, ey, ez = eye[0], eye[1], eye[2]
    for p in prange(points.shape[0]):
        out[p, 0], out[p, 1], out[p, 2] = unit(ex - points[p, 0], ey - points[p, 1], ez - points[p, 2],
                                               0.0, 0.0, 1.0)


@njit(cache=True, parallel=True)
def to_rgb8(rgb, out):
    """(H, W, 3) float32 colours in [0, 1] to uint8 with the rows flipped (VTK's row 0 is the bottom).

    ``out`` is (H, W, 3) or (H, W, 4): only its first three channels are written.

    The twin of the numpy conversion in explorer.app.view2d (float32 x 255 + 0.5, clipped,
    truncated: rounding).
    """
    h = rgb.shape[0]
    scale, half, top = np.float32(255.0), np.float32(0.5), np.float32(255.0)
    for j in prange(h):
        for i in range(rgb.shape[1]):
            for c in range(3):
                x = rgb[j, i, c] * scale + half
                x = min(max(x, np.float32(0.0)), top)
                out[h - 1 - j, i, c] = np.uint8(x)


@njit(cache=True, inline="always")
def unit(x, y, z, fx, fy, fz):
    """:func:`explorer.vecmath.normalize` of one float64 vector, operation for operation (the same bits).

    v / |v| when |v|^2 neither underflows nor overflows; else scaled by the largest
    component first; ``f`` where v has no direction (the rule and its threshold are vecmath's).
    """
    sq = x * x + y * y + z * z
    if sq > _DIRECT_LO and sq < _DIRECT_HI:
        r = math.sqrt(sq)
        return x / r, y / r, z / r
    m = max(abs(x), abs(y), abs(z))
    if not m > NO_DIRECTION:
        return fx, fy, fz
    x, y, z = x / m, y / m, z / m
    r = math.sqrt(x * x + y * y + z * z)
    return x / r, y / r, z / r


@njit(cache=True, parallel=True)
def displace_exact(points, ou, ov, n, dn_du, dn_dv, b, bu, bv, w, amplitude, out_points, out_normals):
    """O' = O + a B n and the unit exact displaced normal at every vertex (slide "Surface Displacement").

    The twin of :meth:`explorer.render.mesh.DisplacementSamples.displace` on a parametric
    surface, operation for operation (the same bits, tested): the normal is
    w (Ou + a (Bu n + B dn/du)) x (Ov + a (Bv n + B dn/dv)) normalized as
    :func:`unit` (n where it has no direction), w the bitangent sign
    (:func:`explorer.frame.handedness`, amplitude-free: computed once per grid).
    Nothing is dropped: this is the reference's normal, not Blinn's.
    """
    a = amplitude
    for k in prange(points.shape[0]):
        nx, ny, nz = n[k, 0], n[k, 1], n[k, 2]
        tux = ou[k, 0] + a * (bu[k] * nx + b[k] * dn_du[k, 0])
        tuy = ou[k, 1] + a * (bu[k] * ny + b[k] * dn_du[k, 1])
        tuz = ou[k, 2] + a * (bu[k] * nz + b[k] * dn_du[k, 2])
        tvx = ov[k, 0] + a * (bv[k] * nx + b[k] * dn_dv[k, 0])
        tvy = ov[k, 1] + a * (bv[k] * ny + b[k] * dn_dv[k, 1])
        tvz = ov[k, 2] + a * (bv[k] * nz + b[k] * dn_dv[k, 2])
        cx = w[k] * (tuy * tvz - tuz * tvy)
        cy = w[k] * (tuz * tvx - tux * tvz)
        cz = w[k] * (tux * tvy - tuy * tvx)
        out_normals[k, 0], out_normals[k, 1], out_normals[k, 2] = unit(cx, cy, cz, nx, ny, nz)
        ab = a * b[k]
        out_points[k, 0] = points[k, 0] + ab * nx
        out_points[k, 1] = points[k, 1] + ab * ny
        out_points[k, 2] = points[k, 2] + ab * nz


@njit(cache=True, parallel=True)
def lookup_unit(texels, uv, width, height, out):
    """Unit vectors of bilinear lookups (wrapping) of a W x H map of vectors, flat (T, 3), at (P, 2) uv:
    normalize(map.sample(uv)) summed in the order of explorer.texture.apply_stencil and normalized as
    :func:`unit` (the same bits)."""
    for p in prange(out.shape[0]):
        st = texel_stencil(uv[p, 0], uv[p, 1], width, height, True, True)
        out[p, 0], out[p, 1], out[p, 2] = unit(blend(texels, st, 0), blend(texels, st, 1),
                                                     blend(texels, st, 2), 0.0, 0.0, 1.0)


NO_FACING = np.ones(0, dtype=np.int8)
"""The ``facing`` of the shading kernels where every pixel sees a front (explorer.render.context.facing)."""


@njit(cache=True, inline="always")
def side(facing, k):
    """+1.0, or -1.0 where pixel k sees its triangle's back (``facing`` empty: every pixel sees a front)."""
    return 1.0 if facing.shape[0] == 0 else float(facing[k])


def shade_world(base, bump, amplitude, fallback, points, light, point_light, view, facing, ka, kd, ks, shin, albedo,
                lc, index, out):
    """Colours of N = normalize(base + a bump) under a directional or point light (-N where the pixel sees
    its triangle's back).

    With the lecture's exponent 8, by :func:`_shade_world8` (vectorized, a block of pixels
    at a time); with any other, pixel by pixel (:func:`_shade_world_any`). The same bits
    either way.

    Parameters
    ----------
    base, bump, fallback, points, view : (P, 3)
        Ou x Ov (or n), G = Bu (n x Ov) - Bv (n x Ou), the unit normal used where N has
        no direction, the surface points and unit view vectors.
    light : (3,)
        Direction towards the light, or its position when ``point_light``.
    facing : (P,) int8 or empty
        -1 where the pixel sees a back (explorer.render.context.facing); empty: fronts only.
    index, out : (P,) int, (H W, 3) float32
        Pixel k is written to out[index[k]] (the flat image), in place.
    """
    run = _shade_world8 if shin == 8.0 else _shade_world_any
    run(base, bump, amplitude, fallback, points, light, point_light, view, facing, ka, kd, ks, shin, albedo, lc,
        index, out)


@njit(cache=True, parallel=True)
def _shade_world_any(base, bump, amplitude, fallback, points, light, point_light, view, facing, ka, kd, ks, shin,
                     albedo, lc, index, out):
    """:func:`shade_world` pixel by pixel, any exponent."""
    lx0, ly0, lz0 = unit(light[0], light[1], light[2], 0.0, 0.0, 1.0)
    for k in prange(base.shape[0]):
        _world_pixel(k, base, bump, amplitude, fallback, points, light, point_light, view, facing, lx0, ly0, lz0,
                     ka, kd, ks, shin, albedo, lc, index, out)


@njit(cache=True, inline="always")
def _world_pixel(k, base, bump, amplitude, fallback, points, light, point_light, view, facing, lx0, ly0, lz0, ka, kd,
                 ks, shin, albedo, lc, index, out):
    """Pixel k of :func:`shade_world`; ``l0`` the unit direction of a directional light."""
    nx, ny, nz = unit(base[k, 0] + amplitude * bump[k, 0], base[k, 1] + amplitude * bump[k, 1],
                      base[k, 2] + amplitude * bump[k, 2], fallback[k, 0], fallback[k, 1], fallback[k, 2])
    if point_light:
        lx, ly, lz = unit(light[0] - points[k, 0], light[1] - points[k, 1], light[2] - points[k, 2], 0.0, 0.0, 1.0)
    else:
        lx, ly, lz = lx0, ly0, lz0
    hx, hy, hz = unit(lx + view[k, 0], ly + view[k, 1], lz + view[k, 2], lx, ly, lz)
    s = side(facing, k)
    lighting.lit(s * nx, s * ny, s * nz, lx, ly, lz, hx, hy, hz, 0.0, ka, kd, ks, shin, albedo, lc, out, index[k])


@njit(cache=True)  # not inlined: rarely called, and compiled once
def _shade_world_pixel(k, base, bump, amplitude, fallback, points, light, point_light, view, facing, lx0, ly0, lz0,
                       ka, kd, ks, shin, albedo, lc, index, out):
    _world_pixel(k, base, bump, amplitude, fallback, points, light, point_light, view, facing, lx0, ly0, lz0, ka, kd,
                 ks, shin, albedo, lc, index, out)


@njit(cache=True, error_model="numpy")
def _world_lanes8(m, t, lx0, ly0, lz0, point_light, light, ka, kd, ks, a0, a1, a2, c0, c1, c2):
    """A block of :func:`_shade_world8` in place, without a branch: rows base + a bump (0-2), view (3-5),
    points (6-8, for a point light), side (10) in; the colour (0-2) out, and row 9 = 1 where the pixel
    needs :func:`unit`'s other paths (then :func:`_shade_world8` computes it pixel by pixel).
    :func:`lighting.lit` with the exponent 8, operation for operation."""
    b = BLOCK
    for i in range(m):
        nx, ny, nz, odd_n = unit_lanes(t[i], t[b + i], t[2 * b + i])
        if point_light:
            lx, ly, lz, odd_l = unit_lanes(light[0] - t[6 * b + i], light[1] - t[7 * b + i], light[2] - t[8 * b + i])
        else:
            lx, ly, lz, odd_l = lx0, ly0, lz0, False
        hx, hy, hz, odd_h = unit_lanes(lx + t[3 * b + i], ly + t[4 * b + i], lz + t[5 * b + i])
        s = t[10 * b + i]
        nx, ny, nz = s * nx, s * ny, s * nz
        diff, spec = lighting.diffuse_specular(nx * lx + ny * ly + nz * lz, nx * hx + ny * hy + nz * hz, 8.0)
        t[i] = lighting.combine(diff, spec, 0.0, ka, kd, ks, a0, c0)
        t[b + i] = lighting.combine(diff, spec, 0.0, ka, kd, ks, a1, c1)
        t[2 * b + i] = lighting.combine(diff, spec, 0.0, ka, kd, ks, a2, c2)
        t[9 * b + i] = 1.0 if (odd_n | odd_l | odd_h) else 0.0


@njit(cache=True, parallel=True, error_model="numpy")
def _shade_world8(base, bump, amplitude, fallback, points, light, point_light, view, facing, ka, kd, ks, shin, albedo,
                  lc, index, out):
    """:func:`shade_world` with the exponent 8, a block of :data:`BLOCK` pixels at a time: the block's
    inputs copied into rows of a flat work array, :func:`_world_lanes8` over them (vectorized), the
    colours stored; a pixel whose vectors need :func:`unit`'s fallbacks or scaling is computed again by
    itself. The same bits as :func:`_shade_world_any`."""
    lx0, ly0, lz0 = unit(light[0], light[1], light[2], 0.0, 0.0, 1.0)
    b = BLOCK
    m_all = base.shape[0]
    for blk in prange((m_all + b - 1) // b):
        lo = blk * b
        m = min(m_all - lo, b)
        t = np.empty(11 * b)
        for i in range(m):
            k = lo + i
            for c in range(3):
                t[c * b + i] = base[k, c] + amplitude * bump[k, c]
                t[(3 + c) * b + i] = view[k, c]
                if point_light:
                    t[(6 + c) * b + i] = points[k, c]
            t[10 * b + i] = side(facing, k)
        _world_lanes8(m, t, lx0, ly0, lz0, point_light, light, ka, kd, ks, albedo[0], albedo[1], albedo[2], lc[0],
                      lc[1], lc[2])
        for i in range(m):
            k = lo + i
            if t[9 * b + i] != 0.0:
                _shade_world_pixel(k, base, bump, amplitude, fallback, points, light, point_light, view, facing,
                                   lx0, ly0, lz0, ka, kd, ks, shin, albedo, lc, index, out)
                continue
            j = index[k]
            out[j, 0], out[j, 1], out[j, 2] = t[i], t[b + i], t[2 * b + i]


@njit(cache=True, parallel=True)
def facing_signs(tri, faces, positions, eye, forward, orthographic, out):
    """Per pixel k: +1 where its triangle turns its front to the eye, -1 where its back; returns how many -1.

    The front is the side its corners wind counter-clockwise seen from, as OpenGL (and
    so VTK) decides: (p1 - p0) x (p2 - p0) . (eye - p0) >= 0, or . (-forward) for an
    orthographic camera. The twin of :func:`explorer.render.context.facing_reference`.
    """
    back = 0
    for k in prange(tri.shape[0]):
        f = tri[k]
        i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
        ax, ay, az = positions[i1, 0] - positions[i0, 0], positions[i1, 1] - positions[i0, 1], \
            positions[i1, 2] - positions[i0, 2]
        bx, by, bz = positions[i2, 0] - positions[i0, 0], positions[i2, 1] - positions[i0, 1], \
            positions[i2, 2] - positions[i0, 2]
        if orthographic:
            dx, dy, dz = -forward[0], -forward[1], -forward[2]
        else:
            dx, dy, dz = eye[0] - positions[i0, 0], eye[1] - positions[i0, 1], eye[2] - positions[i0, 2]
        turn = (ay * bz - az * by) * dx + (az * bx - ax * bz) * dy + (ax * by - ay * bx) * dz
        if turn < 0.0:
            out[k] = -1
            back += 1
        else:
            out[k] = 1
    return back


def material_args(material, light):
    """The scalar lighting arguments of the kernels, in their order."""
    return (float(material.ambient), float(material.diffuse), float(material.specular), float(material.shininess),
            np.asarray(material.albedo, dtype=np.float64), np.asarray(light.colour, dtype=np.float64))
