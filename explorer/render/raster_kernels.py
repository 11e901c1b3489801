"""Compiled z-buffer rasterization (numba): the fast path of :func:`explorer.render.raster.rasterize`.

The numpy function :func:`explorer.render.raster.rasterize_reference` *defines* the
rasterization; this kernel computes the same record with loops instead of whole-array
temporaries, and tests assert the two agree exactly (same covered pixels, same
triangle per pixel, barycentrics and depth to rounding). Only the vertex projection
stays in numpy (per vertex, cheap); everything per triangle and per pixel is here.

Algorithm
---------
1. *Triangle setup*, in parallel over triangles: screen corners, the signed doubled
   area, and the pixel bounding box ``ceil(min - 1/2) .. floor(max - 1/2)`` clipped to
   the image (pixel centres sit at half-integers). Triangles with ``|area| <= 1e-12``,
   a corner at view depth ``<= 1e-6`` or an empty box are dropped. Both windings are
   kept.
2. *Binning*, serial: the image is cut into bands of :data:`BAND_ROWS` rows and each
   live triangle is listed in every band its box touches, in ascending triangle order.
3. *Scan*, in parallel over bands: each band owns its rows of the depth and triangle
   buffers and visits its triangles in ascending index order, testing every pixel
   centre of the (band-clipped) box with the edge functions; a candidate replaces the
   stored one only if it is strictly nearer, so on equal depth the lowest triangle
   index wins, as in the reference. No pixel is written by two bands, hence the
   result does not depend on the number of threads.
4. *Compaction*, in parallel over bands: the covered pixels are gathered in row-major
   order and the winner's barycentrics recomputed (bit-identical to the values the
   depth test saw) -- only winners pay for them, no per-pixel (H, W, 3) buffer.

Every floating-point expression (area, edge functions ``b0``, ``b1``, ``b2 = 1 - b0 -
b1``, the inside test with ``eps = -1e-9``, the perspective weights ``b / z``
renormalized by ``depth = 1 / sum``, the affine ``depth = sum(b z)`` of orthographic
cameras) is evaluated in the same order as in the numpy reference, and numba does not
reassociate or fuse (no ``fastmath``), so pixels on edges and depth ties decide the
same way. Cost is linear in the pixels tested plus the triangle count.

Compiled code is cached on disk by numba (``cache=True``); the first call in a fresh
environment pays the compile (``bump-explorer bench render`` reports it).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

BAND_ROWS = 8
"""Image rows per band: the unit of parallel work and of triangle binning."""

_EPS = -1e-9  # inside test tolerance, as in the reference
_MIN_AREA = 1e-12  # |signed doubled area| at or below this: dropped
_MIN_Z = 1e-6  # a corner at or nearer than this view depth: dropped


@njit(cache=True, inline="always")
def _edge_weights(x0, y0, x1, y1, x2, y2, area, sx, sy):
    """Screen-space barycentrics (b0, b1, b2) of the point (sx, sy), in the reference's operation order."""
    b0 = ((x1 - sx) * (y2 - sy) - (x2 - sx) * (y1 - sy)) / area
    b1 = ((x2 - sx) * (y0 - sy) - (x0 - sx) * (y2 - sy)) / area
    b2 = 1.0 - b0 - b1
    return b0, b1, b2


@njit(cache=True, inline="always")
def _depth_weights(b0, b1, b2, z0, z1, z2, orthographic):
    """(w0, w1, w2, depth): affine for orthographic, else perspective-correct ``b / z`` renormalized."""
    if orthographic:
        return b0, b1, b2, b0 * z0 + b1 * z1 + b2 * z2
    p0 = b0 / z0
    p1 = b1 / z1
    p2 = b2 / z2
    depth = 1.0 / (p0 + p1 + p2)
    return p0 * depth, p1 * depth, p2 * depth, depth


@njit(cache=True, parallel=True)
def rasterize_fast(px, py, pz, faces, width, height, orthographic):
    """Z-buffer rasterization of projected triangles into covered-pixel arrays.

    Parameters
    ----------
    px, py, pz : (V,) float64
        Pixel x, pixel y and view depth of every vertex (``Camera.project``).
    faces : (F, 3) int64
        Vertex indices of the triangles.
    width, height : int
        Image size in pixels.
    orthographic : bool
        Affine barycentrics and depth if True, perspective-correct otherwise.

    Returns
    -------
    index : (P,) int64
        Flat pixel index (row * width + column) of each covered pixel, ascending.
    tri : (P,) int64
        Triangle seen: the nearest; on equal depth the lowest index.
    bary : (P, 3) float64
        Barycentrics of the triangle's corners (perspective-correct for a
        perspective camera).
    depth : (P,) float64
        View depth.

    Notes
    -----
    Equal, up to rounding of the barycentrics and depth, to
    :func:`explorer.render.raster.rasterize_reference`; see the module docstring.
    """
    nf = faces.shape[0]
    tx = np.empty((nf, 3))
    ty = np.empty((nf, 3))
    tz = np.empty((nf, 3))
    area = np.empty(nf)
    box = np.empty((nf, 4), dtype=np.int64)  # column0, column1, row0, row1 (inclusive); row1 < row0: dropped
    fw = float(width)
    fh = float(height)

    # 1. Triangle setup.
    for f in prange(nf):
        i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
        x0, x1, x2 = px[i0], px[i1], px[i2]
        y0, y1, y2 = py[i0], py[i1], py[i2]
        z0, z1, z2 = pz[i0], pz[i1], pz[i2]
        tx[f, 0], tx[f, 1], tx[f, 2] = x0, x1, x2
        ty[f, 0], ty[f, 1], ty[f, 2] = y0, y1, y2
        tz[f, 0], tz[f, 1], tz[f, 2] = z0, z1, z2
        a = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
        area[f] = a
        box[f, 0], box[f, 1], box[f, 2], box[f, 3] = 0, -1, 0, -1
        # NaN coordinates make the area NaN, and a NaN depth fails the comparisons: both dropped.
        if abs(a) > _MIN_AREA and z0 > _MIN_Z and z1 > _MIN_Z and z2 > _MIN_Z:
            xmin = min(x0, min(x1, x2))
            xmax = max(x0, max(x1, x2))
            ymin = min(y0, min(y1, y2))
            ymax = max(y0, max(y1, y2))
            c0 = int(min(max(math.ceil(xmin - 0.5), 0.0), fw))
            c1 = int(min(max(math.floor(xmax - 0.5), -1.0), fw - 1.0))
            r0 = int(min(max(math.ceil(ymin - 0.5), 0.0), fh))
            r1 = int(min(max(math.floor(ymax - 0.5), -1.0), fh - 1.0))
            if c1 >= c0 and r1 >= r0:
                box[f, 0], box[f, 1], box[f, 2], box[f, 3] = c0, c1, r0, r1

    # 2. Binning into bands of rows, ascending triangle index within each band.
    nb = (height + BAND_ROWS - 1) // BAND_ROWS
    start = np.zeros(nb + 1, dtype=np.int64)
    for f in range(nf):
        if box[f, 3] >= box[f, 2]:
            for b in range(box[f, 2] // BAND_ROWS, box[f, 3] // BAND_ROWS + 1):
                start[b + 1] += 1
    for b in range(nb):
        start[b + 1] += start[b]
    listed = np.empty(start[nb], dtype=np.int64)
    fill = start[:nb].copy()
    for f in range(nf):
        if box[f, 3] >= box[f, 2]:
            for b in range(box[f, 2] // BAND_ROWS, box[f, 3] // BAND_ROWS + 1):
                listed[fill[b]] = f
                fill[b] += 1

    # 3. Scan: each band owns its rows of the buffers.
    best_depth = np.empty(width * height)
    best_tri = np.empty(width * height, dtype=np.int64)
    for b in prange(nb):
        row_a = b * BAND_ROWS
        row_b = min(row_a + BAND_ROWS, height)  # exclusive
        for p in range(row_a * width, row_b * width):
            best_depth[p] = np.inf
            best_tri[p] = -1
        for k in range(start[b], start[b + 1]):
            f = listed[k]
            x0, x1, x2 = tx[f, 0], tx[f, 1], tx[f, 2]
            y0, y1, y2 = ty[f, 0], ty[f, 1], ty[f, 2]
            z0, z1, z2 = tz[f, 0], tz[f, 1], tz[f, 2]
            a = area[f]
            c0, c1 = box[f, 0], box[f, 1]
            r0 = max(box[f, 2], row_a)
            r1 = min(box[f, 3], row_b - 1)
            for cy in range(r0, r1 + 1):
                sy = cy + 0.5
                row = cy * width
                for cx in range(c0, c1 + 1):
                    sx = cx + 0.5
                    b0, b1, b2 = _edge_weights(x0, y0, x1, y1, x2, y2, a, sx, sy)
                    if b0 >= _EPS and b1 >= _EPS and b2 >= _EPS:
                        w0, w1, w2, d = _depth_weights(b0, b1, b2, z0, z1, z2, orthographic)
                        p = row + cx
                        if d < best_depth[p]:
                            best_depth[p] = d
                            best_tri[p] = f

    # 4. Compaction, row-major; the winners' weights recomputed exactly as the scan had them.
    counts = np.zeros(nb + 1, dtype=np.int64)
    for b in prange(nb):
        n = 0
        for p in range(b * BAND_ROWS * width, min((b + 1) * BAND_ROWS, height) * width):
            if best_tri[p] >= 0:
                n += 1
        counts[b + 1] = n
    for b in range(nb):
        counts[b + 1] += counts[b]
    npix = counts[nb]
    index = np.empty(npix, dtype=np.int64)
    tri = np.empty(npix, dtype=np.int64)
    bary = np.empty((npix, 3))
    depth = np.empty(npix)
    for b in prange(nb):
        k = counts[b]
        for p in range(b * BAND_ROWS * width, min((b + 1) * BAND_ROWS, height) * width):
            f = best_tri[p]
            if f >= 0:
                sx = (p % width) + 0.5
                sy = (p // width) + 0.5
                b0, b1, b2 = _edge_weights(tx[f, 0], ty[f, 0], tx[f, 1], ty[f, 1], tx[f, 2], ty[f, 2], area[f], sx, sy)
                w0, w1, w2, d = _depth_weights(b0, b1, b2, tz[f, 0], tz[f, 1], tz[f, 2], orthographic)
                index[k] = p
                tri[k] = f
                bary[k, 0], bary[k, 1], bary[k, 2] = w0, w1, w2
                depth[k] = best_depth[p]
                k += 1
    return index, tri, bary, depth
