"""Compiled z-buffer rasterization (numba): the twin of :func:`explorer.render.raster.rasterize_reference`.

The numpy reference defines the record (pixel centres, boxes, edge functions, inside test, culling,
dropped triangles, perspective-correct barycentrics, nearest depth and on a tie the lowest triangle);
this module computes the same record with loops instead of whole-array temporaries (tests: the same
covered pixels and triangles, the same barycentrics and depths). The steps: project the vertices
(:func:`project`); set up each triangle and bin it into bands of :data:`BAND_ROWS` rows; scan band by
band (in parallel for large images, each band owning its rows, so the result does not depend on the
threads), deciding inside and nearer by division-free keys where the decision clears the rounding by a
wide margin and by the reference's own divisions where it does not (:func:`_exact_wins`), the far side
of a closed surface skipped tile by tile (:func:`_hidden`); gather the covered pixels with the
reference's expressions for their barycentrics and depth.
"""

from __future__ import annotations

import threading
import time

import numpy as np

from ..pixel_rule import CENTRE, INSIDE, MIN_AREA, MIN_DEPTH
from .jit import fresh_array, njit, prange

BAND_ROWS = 32
"""Image rows per band: the unit of parallel work and of triangle binning."""

TILE = 8
"""Pixels a side of the tiles whose farthest depth culls hidden triangles in a band's second pass."""

SCRATCH_BYTES = 16 * 2**20
"""Work arrays up to this size (each) are kept per thread between calls (the z-buffer of a 1024^2 image is 12 MiB)."""

PARALLEL_PIXELS = 256 * 256
"""Images of at least this many pixels are rasterized on numba's threads (see :func:`rasterize_fast`):
the app's 1/2 previews of a 512 x 512 picture included (``bump-explorer bench render`` times both)."""

_EPS = INSIDE  # the pixel rule's constants (explorer.render.pixel_rule)
_MIN_AREA = MIN_AREA
_MIN_Z = MIN_DEPTH
_SURE = 1e-13  # margin of the division-free decisions, >= 30x their worst rounding error
_SPAN_EPS = 2e-9  # row-span tolerance (barycentric units), looser than -_EPS
_SPAN_ERR = 1e-14  # ~90 ulp: 10x the rounding of an edge crossing, relative to its terms (see _edge_line)
_HUGE = 1e300
_TINY_KEY = 1e-300  # trusted |key| range: a depth in it is finite and non-zero
_BIG_KEY = 1e299
_SPAN_MIN = 4  # boxes at least this wide get per-row spans; narrower ones are scanned whole

# numpy's division semantics (no ZeroDivisionError checks), and no reference counting: numba
# increfs and decrefs (atomically) every array an inlined helper takes, at each call, and its
# pruning pass leaves those across branches and loops (numba issues #2345 and #2350), which made up
# most of the serial scan; parallel loops are outlined without them.
# Kernels built this way allocate nothing: their work arrays come from the caller.
_JIT = dict(cache=True, error_model="numpy", _nrt=False)
_JIT_ALLOC = dict(cache=True, error_model="numpy")  # for the one kernel that makes arrays


@njit(inline="always", **_JIT)
def _edge_line(xa, ya, xb, yb, sgn, slack, q):
    """Where one edge lets a row's pixels in: ``sx >= t`` (kind +1) or ``sx <= t`` (kind -1), t = alpha + beta sy.

    The edge's numerator in the reference, ``e = (xa - sx)(yb - sy) - (xb - sx)(ya - sy)``,
    is in exact arithmetic ``c + d sy + k sx`` with ``c = xa yb - xb ya``, ``d = xb - xa``,
    ``k = ya - yb``, and a pixel can pass the exact test only if ``sgn e >= -1e-9 |area|``
    up to rounding; ``slack`` is the looser ``2e-9 |area|``. ``q`` (see :func:`_scan_band`)
    bounds the terms of every rounding involved -- the reference's edge functions at
    any pixel centre of the image, its area and ``b2 = 1 - b0 - b1``, and ``alpha``,
    ``beta`` here -- all below ``_SPAN_ERR q / 10``. The edge is used only if that moves
    the crossing by at most 1/40 pixel (``_SPAN_ERR q <= |k| / 4``); otherwise (an edge
    nearly parallel to the rows, non-finite terms) kind is 0 and the exact test alone
    decides.

    Returns
    -------
    kind : int
        +1, -1 or 0 (no constraint).
    alpha, beta : float
    """
    k = ya - yb
    sk = sgn * k
    if sk != 0.0 and q < _HUGE and _SPAN_ERR * q <= 0.25 * abs(sk):
        inv = 1.0 / sk
        alpha = (-slack - sgn * (xa * yb - xb * ya)) * inv
        beta = -(sgn * (xb - xa)) * inv
        return (1 if sk > 0.0 else -1), alpha, beta
    return 0, 0.0, 0.0


@njit(inline="always", **_JIT)
def _clip_span(kind, alpha, beta, sy, lo, hi):
    """Apply one edge's bound at row centre ``sy`` to the columns [lo, hi], widened by 1/4 pixel.

    ``sx = cx + 1/2 >= t`` needs ``cx >= t - 1/2``; the bound taken is ``ceil(t - 3/4)``
    (and ``floor(t - 1/4)`` for ``sx <= t``): 10x the worst error of ``t`` (1/40 pixel,
    see :func:`_edge_line`). A NaN bound changes nothing.
    """
    if kind > 0:
        v = np.ceil(alpha + beta * sy - 0.75)
        if v > lo:
            lo = v
    elif kind < 0:
        v = np.floor(alpha + beta * sy - 0.25)
        if v < hi:
            hi = v
    return lo, hi


@njit(inline="always", **_JIT)
def _exact(px, py, pz, faces, area, f, sx, sy, orthographic):
    """The reference's numbers for triangle ``f`` at the pixel centre (sx, sy), bit for bit.

    Returns
    -------
    inside : bool
    w0, w1, w2 : float
        Barycentrics (perspective-correct unless ``orthographic``).
    depth : float
    """
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    x0, x1, x2 = px[i0], px[i1], px[i2]
    y0, y1, y2 = py[i0], py[i1], py[i2]
    a = area[f]
    b0 = ((x1 - sx) * (y2 - sy) - (x2 - sx) * (y1 - sy)) / a
    b1 = ((x2 - sx) * (y0 - sy) - (x0 - sx) * (y2 - sy)) / a
    b2 = 1.0 - b0 - b1
    inside = b0 >= _EPS and b1 >= _EPS and b2 >= _EPS
    if orthographic:  # np.sum(b * z, axis=1) adds left to right
        return inside, b0, b1, b2, b0 * pz[i0] + b1 * pz[i1] + b2 * pz[i2]
    p0 = b0 / pz[i0]
    p1 = b1 / pz[i1]
    p2 = b2 / pz[i2]
    depth = 1.0 / (p0 + p1 + p2)
    return inside, p0 * depth, p1 * depth, p2 * depth, depth


@njit(**_JIT)  # not inlined: the rare slow path must not crowd the registers of the scan loop
def _exact_wins(px, py, pz, faces, area, f, t, sx, sy, orthographic):
    """The reference's decision: does triangle ``f`` replace ``t`` (-1: none) at pixel centre (sx, sy)?"""
    r = _exact(px, py, pz, faces, area, f, sx, sy, orthographic)
    if not r[0]:
        return False
    if t < 0:
        return r[4] < np.inf
    d = _exact(px, py, pz, faces, area, t, sx, sy, orthographic)[4]
    return r[4] < d or (r[4] == d and f < t)  # the nearest; on a tie the lower index, in whatever order they come


@njit(inline="always", **_JIT)
def _setup_one(f, px, py, pz, faces, fw, fh, area, box, cull):
    """Triangle ``f``: signed doubled area and pixel box (column0, column1, row0, row1, inclusive).

    A dropped triangle gets row1 < row0: ``|area| <= 1e-12``, a corner at depth <= 1e-6, no
    pixel centre in its box, or with ``cull`` a back (area > 0: clockwise seen from the eye).
    """
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    x0, x1, x2 = px[i0], px[i1], px[i2]
    y0, y1, y2 = py[i0], py[i1], py[i2]
    z0, z1, z2 = pz[i0], pz[i1], pz[i2]
    a = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0)
    area[f] = a
    box[f, 0], box[f, 1], box[f, 2], box[f, 3] = 0, -1, 0, -1
    # NaN coordinates make the area NaN, and a NaN depth fails the comparisons: both dropped.
    if abs(a) > _MIN_AREA and not (cull and a > 0.0) and z0 > _MIN_Z and z1 > _MIN_Z and z2 > _MIN_Z:
        c0 = int(min(max(np.ceil(min(x0, min(x1, x2)) - CENTRE), 0.0), fw))
        c1 = int(min(max(np.floor(max(x0, max(x1, x2)) - CENTRE), -1.0), fw - 1.0))
        r0 = int(min(max(np.ceil(min(y0, min(y1, y2)) - CENTRE), 0.0), fh))
        r1 = int(min(max(np.floor(max(y0, max(y1, y2)) - CENTRE), -1.0), fh - 1.0))
        if c1 >= c0 and r1 >= r0:
            box[f, 0], box[f, 1], box[f, 2], box[f, 3] = c0, c1, r0, r1


@njit(inline="always", **_JIT)
def _setup_chunk(c, nchunks, px, py, pz, pw, faces, width, height, area, box, counts, spreads, sides, cull):
    """Chunk c of the triangles: :func:`_setup_one` for each, live ones counted per band of rows.

    ``counts[c, b]``: the chunk's live triangles touching band b; ``sides[c]``: the sums of
    their screen areas and of their areas times their corners' depth keys, for the positive
    (0, 1) and the negative (2, 3) ones; ``spreads[c]``: their
    largest depth spread max z / min z (NaN if any is NaN, so the maximum does not
    depend on the chunks; it scales the rounding of the depth keys of :func:`_scan_band`).
    """
    nf = faces.shape[0]
    per = (nf + nchunks - 1) // nchunks
    lo, hi = c * per, min(nf, (c + 1) * per)
    fw, fh = float(width), float(height)
    m = 1.0
    for f in range(lo, hi):
        _setup_one(f, px, py, pz, faces, fw, fh, area, box, cull)
        if box[f, 3] >= box[f, 2]:
            j = 0 if area[f] > 0.0 else 2
            weight = abs(area[f])
            sides[c, j] += weight
            sides[c, j + 1] += weight * (pw[faces[f, 0]] + pw[faces[f, 1]] + pw[faces[f, 2]])
            z0, z1, z2 = pz[faces[f, 0]], pz[faces[f, 1]], pz[faces[f, 2]]
            spread = max(z0, max(z1, z2)) / min(z0, min(z1, z2))
            if spread != spread or spread > m:  # NaN sticks
                m = spread
            for b in range(box[f, 2] // BAND_ROWS, box[f, 3] // BAND_ROWS + 1):
                counts[c, b] += 1
    spreads[c] = m


@njit(inline="always", **_JIT)
def _fill_chunk(c, nchunks, box, fill, listed):
    """Chunk c's live triangles into their bands' lists, from ``fill[c, b]`` on (ascending within the chunk)."""
    nf = box.shape[0]
    per = (nf + nchunks - 1) // nchunks
    for f in range(c * per, min(nf, (c + 1) * per)):
        if box[f, 3] >= box[f, 2]:
            for b in range(box[f, 2] // BAND_ROWS, box[f, 3] // BAND_ROWS + 1):
                listed[fill[c, b]] = f
                fill[c, b] += 1


@njit(**_JIT_ALLOC)
def _bin_offsets(counts, spreads):
    """Where each band's list starts (nb + 1,), where each chunk's part of it starts (nchunks, nb), and the
    largest spread. Chunks are contiguous runs of triangles in order, so each band lists its triangles in
    ascending index order whatever the number of chunks."""
    nchunks, nb = counts.shape
    start = np.zeros(nb + 1, dtype=np.int64)
    fill = np.empty_like(counts)
    for b in range(nb):
        k = start[b]
        for c in range(nchunks):
            fill[c, b] = k
            k += counts[c, b]
        start[b + 1] = k
    m = 1.0
    for c in range(nchunks):
        if spreads[c] != spreads[c] or spreads[c] > m:
            m = spreads[c]
    return start, fill, m


@njit(**_JIT)
def _setup_serial(px, py, pz, pw, faces, width, height, area, box, counts, spreads, sides, cull):
    """:func:`_setup_chunk` for every chunk, in order."""
    for c in range(counts.shape[0]):
        _setup_chunk(c, counts.shape[0], px, py, pz, pw, faces, width, height, area, box, counts, spreads, sides,
                     cull)


@njit(parallel=True, **_JIT)
def _setup_parallel(px, py, pz, pw, faces, width, height, area, box, counts, spreads, sides, cull):
    """:func:`_setup_chunk` for every chunk, in parallel (each chunk writes its own triangles and row of counts)."""
    for c in prange(counts.shape[0]):
        _setup_chunk(c, counts.shape[0], px, py, pz, pw, faces, width, height, area, box, counts, spreads, sides,
                     cull)


@njit(**_JIT)
def _fill_serial(box, fill, listed):
    for c in range(fill.shape[0]):
        _fill_chunk(c, fill.shape[0], box, fill, listed)


@njit(parallel=True, **_JIT)
def _fill_parallel(box, fill, listed):
    """:func:`_fill_chunk` for every chunk, in parallel (chunks write disjoint slots of ``listed``)."""
    for c in prange(fill.shape[0]):
        _fill_chunk(c, fill.shape[0], box, fill, listed)


@njit(inline="always", **_JIT)
def _project_one(k, points, eye, r, u, f, sx, sy, width, height, orthographic, px, py, pz):
    """Vertex k of :func:`project`: explorer.render.camera.Camera.project, operation for operation."""
    dx, dy, dz = points[k, 0] - eye[0], points[k, 1] - eye[1], points[k, 2] - eye[2]
    x = dx * r[0] + dy * r[1] + dz * r[2]
    y = dx * u[0] + dy * u[1] + dz * u[2]
    z = dx * f[0] + dy * f[1] + dz * f[2]
    if orthographic:
        nx, ny = x / sx, y / sy
    else:
        zs = z if z > 1e-9 else 1e-9
        nx, ny = x / (zs * sx), y / (zs * sy)
    px[k] = (nx + 1) * 0.5 * width
    py[k] = (1 - ny) * 0.5 * height
    pz[k] = z


@njit(**_JIT)
def _project_serial(points, eye, r, u, f, sx, sy, width, height, orthographic, px, py, pz):
    for k in range(points.shape[0]):
        _project_one(k, points, eye, r, u, f, sx, sy, width, height, orthographic, px, py, pz)


@njit(parallel=True, **_JIT)
def _project_parallel(points, eye, r, u, f, sx, sy, width, height, orthographic, px, py, pz):
    for k in prange(points.shape[0]):
        _project_one(k, points, eye, r, u, f, sx, sy, width, height, orthographic, px, py, pz)


PARALLEL_TRIANGLES = 16384
"""Meshes of at least this many triangles are set up and binned on numba's threads when the image is
rasterized in parallel (below it, waking the threads costs more than it saves)."""

PARALLEL_VERTICES = 32768
"""Meshes of at least this many vertices are projected on numba's threads (see :func:`project`)."""


def project(camera, points, width: int, height: int):
    """Pixel x, pixel y and view depth of (V, 3) world points: the compiled twin of ``Camera.project``
    (the same bits, tested)."""
    points = np.ascontiguousarray(points, dtype=np.float64).reshape(-1, 3)
    r, u, f = camera.basis()
    sx, sy = camera.screen_scale(width, height)
    n = len(points)
    out = np.empty((3, n))
    run = _project_parallel if n >= PARALLEL_VERTICES and numba_threads() > 1 else _project_serial
    run(points, np.asarray(camera.eye, dtype=np.float64), r, u, f, float(sx), float(sy), float(width),
        float(height), bool(camera.orthographic), out[0], out[1], out[2])
    return out[0], out[1], out[2]


@njit(inline="always", **_JIT)
def _scan_triangle(f, row_a, row_b, px, py, pz, pw, faces, area, box, width, fw, fh, orthographic, key, best_tri,
                   margin, fast, ks):
    """Triangle ``f`` over the rows [row_a, row_b) of its band: the z-buffer test at each pixel centre it may cover."""
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    x0, x1, x2 = px[i0], px[i1], px[i2]
    y0, y1, y2 = py[i0], py[i1], py[i2]
    w0, w1, w2 = pw[i0], pw[i1], pw[i2]  # key = w . q: 1 / depth (perspective) or -depth (orthographic)
    a = area[f]
    inv_a = 1.0 / a
    sgn = 1.0 if a > 0.0 else -1.0
    slack = _SPAN_EPS * abs(a)
    # The three edges as bounds on the columns of a row (edge 2 is the reference's
    # b2 = 1 - b0 - b1). Every product of coordinates, or of coordinates less a pixel
    # centre, that any of the roundings involve is at most mag.
    c0, c1 = box[f, 0], box[f, 1]
    if c1 - c0 >= _SPAN_MIN - 1:
        mag = (abs(x0) + abs(x1) + abs(x2) + fw + 1.0) * (abs(y0) + abs(y1) + abs(y2) + fh + 1.0)
        q = 4.0 * mag + abs(a) + slack
        kd0, al0, be0 = _edge_line(x1, y1, x2, y2, sgn, slack, q)
        kd1, al1, be1 = _edge_line(x2, y2, x0, y0, sgn, slack, q)
        kd2, al2, be2 = _edge_line(x0, y0, x1, y1, sgn, slack, q)
    else:  # a box this narrow is scanned whole
        kd0, al0, be0 = 0, 0.0, 0.0
        kd1, al1, be1 = 0, 0.0, 0.0
        kd2, al2, be2 = 0, 0.0, 0.0
    r0 = max(box[f, 2], row_a)
    r1 = min(box[f, 3], row_b - 1)
    for cy in range(r0, r1 + 1):
        sy = cy + CENTRE
        row = cy * width
        flo, fhi = float(c0), float(c1)
        flo, fhi = _clip_span(kd0, al0, be0, sy, flo, fhi)
        flo, fhi = _clip_span(kd1, al1, be1, sy, flo, fhi)
        flo, fhi = _clip_span(kd2, al2, be2, sy, flo, fhi)
        lo, hi = int(flo), int(fhi)
        cx = lo
        while cx <= hi:
            # The common path: a tight loop that leaves at a decision too close to call.
            while cx <= hi:
                sx = cx + CENTRE
                # The reference's edge-function numerators, bit for bit, times 1/a.
                e0 = (x1 - sx) * (y2 - sy) - (x2 - sx) * (y1 - sy)
                e1 = (x2 - sx) * (y0 - sy) - (x0 - sx) * (y2 - sy)
                q0 = e0 * inv_a
                q1 = e1 * inv_a
                q2 = 1.0 - q0 - q1
                if (q0 < _EPS - _SURE) | (q1 < _EPS - _SURE) | (q2 < _EPS - _SURE):
                    cx += 1  # surely outside (NaN is not: it goes on to the exact path)
                    continue
                p = np.uint64(row + cx)  # unsigned: no negative-index wraparound code
                t = best_tri[p]
                kt = key[p]
                # ~ 1/depth (perspective) or -depth (orthographic): larger is nearer. Both are
                # within ~1.2e-14 spread relative of the reference's, which margin covers.
                # A stored key is trusted (sign ks, magnitude in (1e-300, 1e299)), the empty
                # key, or NaN, which no comparison passes: the exact path decides there.
                kc = q0 * w0 + q1 * w1 + q2 * w2
                nearer = kc > kt + margin * (ks * kt)
                farther = kc < kt - margin * (ks * kt)
                inside = (q0 >= _EPS + _SURE) & (q1 >= _EPS + _SURE) & (q2 >= _EPS + _SURE)
                # The candidate's key is trusted in the same range (then so is a depth < inf,
                # which the reference requires to store a candidate).
                trusted = (kc * ks > _TINY_KEY) & (kc * ks < _BIG_KEY)
                if not (inside & fast & trusted & (nearer | farther)):
                    break  # on an edge, too close to call, or not finite
                take = inside & nearer & (not farther)
                key[p] = kc if take else kt  # unconditional stores: no unpredictable branch
                best_tri[p] = f if take else t
                cx += 1
            if cx <= hi:  # the exact path, rare, at the pixel the tight loop left (its sx, p, t, kc, trusted)
                if _exact_wins(px, py, pz, faces, area, f, t, sx, sy, orthographic):
                    key[p] = kc if fast and trusted else np.nan  # NaN: later candidates go exact here
                    best_tri[p] = f
                cx += 1


@njit(inline="always", **_JIT)
def _hidden(f, row_a, row_b, pw, faces, box, tiles, tiles_w, tol):
    """Whether triangle ``f`` is surely behind what every tile of its box (in this band) already shows.

    Its key at any pixel it covers is a blend of its corners' keys with barycentrics
    >= -1e-9 - 1e-13 (the widest the inside test lets through), so at most the largest
    corner key plus 1e-8 of their magnitudes; a tile's farthest stored key less ``tol``
    of it is below every key the tile holds by more than the depth test's margin. So
    each of its pixels would have been *surely farther* (or outside): skipping it
    changes nothing.
    """
    i0, i1, i2 = faces[f, 0], faces[f, 1], faces[f, 2]
    w0, w1, w2 = pw[i0], pw[i1], pw[i2]
    top = max(w0, max(w1, w2)) + 1e-8 * (abs(w0) + abs(w1) + abs(w2))
    r0 = max(box[f, 2], row_a)
    r1 = min(box[f, 3], row_b - 1)
    for ty in range((r0 - row_a) // TILE, (r1 - row_a) // TILE + 1):
        for tx in range(box[f, 0] // TILE, box[f, 1] // TILE + 1):
            m = tiles[ty * tiles_w + tx]
            if not (top < m - tol * abs(m)):  # NaN: not hidden
                return False
    return True


@njit(inline="always", **_JIT)
def _farthest_per_tile(row_a, row_b, width, key, tiles, tiles_w):
    """tiles[t]: the farthest (smallest) key of tile t's pixels in this band; -inf where one is NaN."""
    for t in range(tiles.shape[0]):
        tiles[t] = np.inf
    for cy in range(row_a, row_b):
        base = ((cy - row_a) // TILE) * tiles_w
        row = cy * width
        for cx in range(width):
            k = key[row + cx]
            t = base + cx // TILE
            if k != k:
                tiles[t] = -np.inf
            elif k < tiles[t]:
                tiles[t] = k


@njit(inline="always", **_JIT)  # inlined: faster on large meshes than called from the parallel loop
def _scan_band(b, px, py, pz, pw, faces, area, box, start, listed, width, height, orthographic, key, best_tri,
               covered, margin, fast, ks, first_sign, tiles_all):
    """Band ``b`` of :func:`_scan_serial`: its rows of ``best_tri`` and ``key``, and ``covered[b]``.

    Two passes over the band's triangles, each in ascending index order: first those whose
    screen area has ``first_sign`` (the side facing the camera, for most meshes), then the
    others, each skipped where :func:`_hidden` shows it surely behind what the first pass
    drew (the far side of a closed surface, mostly). Which triangle a pixel keeps does not
    depend on the order: the nearest, and on an exact tie the lowest index
    (:func:`_exact_wins`).
    """
    fw = float(width)
    fh = float(height)
    row_a = b * BAND_ROWS
    row_b = min(row_a + BAND_ROWS, height)  # exclusive
    empty_key = -_HUGE if orthographic else 0.0  # farther than any trusted key
    for p in range(row_a * width, row_b * width):
        best_tri[p] = -1
        key[p] = empty_key
    tiles_w = (width + TILE - 1) // TILE
    per_band = tiles_all.shape[0] // (start.shape[0] - 1)  # each band's own tiles
    tiles = tiles_all[b * per_band:(b + 1) * per_band]
    tol = max(1e-8, 4.0 * margin)
    cull = False
    # one loop for both passes: one inlined copy of _scan_triangle (two would double the parallel scan's
    # compile, the longest of a first run)
    for second in (False, True):
        if second:
            cull = fast and start[b + 1] > start[b]
            if cull:
                _farthest_per_tile(row_a, row_b, width, key, tiles, tiles_w)
        for k in range(start[b], start[b + 1]):
            f = listed[k]
            if ((area[f] > 0.0) == (first_sign > 0.0)) == second:
                continue  # not this pass's side
            if cull and _hidden(f, row_a, row_b, pw, faces, box, tiles, tiles_w, tol):
                continue
            _scan_triangle(f, row_a, row_b, px, py, pz, pw, faces, area, box, width, fw, fh, orthographic, key,
                           best_tri, margin, fast, ks)
    n = 0
    for p in range(row_a * width, row_b * width):
        if best_tri[p] >= 0:
            n += 1
    covered[b] = n


@njit(inline="always", **_JIT)
def _scan_constants(max_spread, orthographic):
    margin = 2.0 * _SURE * max_spread  # ~8x the two keys' rounding (each <= ~1.2e-14 spread, relative)
    # Else every depth comparison is exact (a wildly stretched triangle); below this the
    # depth of a candidate is surely positive, which the relative rounding bounds assume.
    fast = margin < 1e-5
    ks = -1.0 if orthographic else 1.0  # the sign of a key
    return margin, fast, ks


@njit(**_JIT)
def _scan_serial(px, py, pz, pw, faces, area, max_spread, box, start, listed, width, height, orthographic, key,
                 best_tri, covered, first_sign, tiles_all):
    """Visit each band's triangles in ascending order; fill the band's ``best_tri``, ``key``, ``covered[b]``.

    ``key`` is a division-free stand-in for the depth (1/depth for perspective, -depth
    for orthographic: larger is nearer) from ``q = e * (1/area)``, which is within
    3.4e-16 |b| of the reference's ``b = e / area`` (and |b| <= ~1 wherever the exact
    test can pass). Only decisions closer than ``_SURE`` (inside test) or ``2 _SURE``
    times ``max_spread`` (depth test; the largest max z / min z of a live triangle) are
    too close to call; those use :func:`_exact_wins`, so every decision is the
    reference's. Conditions are written so that NaN falls through to the exact path,
    and branch-free on the common path. ``tiles_all`` is work space: an equal part per
    band for the farthest key of each of its :data:`TILE`-square tiles.
    """
    margin, fast, ks = _scan_constants(max_spread, orthographic)
    for b in range(start.shape[0] - 1):
        _scan_band(b, px, py, pz, pw, faces, area, box, start, listed, width, height, orthographic, key, best_tri,
                   covered, margin, fast, ks, first_sign, tiles_all)


@njit(parallel=True, **_JIT)
def _scan_parallel(px, py, pz, pw, faces, area, max_spread, box, start, listed, width, height, orthographic, key,
                   best_tri, covered, first_sign, tiles_all):
    """:func:`_scan_serial` with the bands in parallel (each pixel is still written by one band only)."""
    margin, fast, ks = _scan_constants(max_spread, orthographic)
    for b in prange(start.shape[0] - 1):
        _scan_band(b, px, py, pz, pw, faces, area, box, start, listed, width, height, orthographic, key, best_tri,
                   covered, margin, fast, ks, first_sign, tiles_all)


@njit(**_JIT)  # not inlined: compiled once, called per band
def _gather_band(b, px, py, pz, faces, area, best_tri, width, height, orthographic, offsets, index, tri, bary, depth):
    """Band ``b`` of :func:`_gather_serial`."""
    k = offsets[b]
    for cy in range(b * BAND_ROWS, min((b + 1) * BAND_ROWS, height)):
        sy = cy + CENTRE
        for cx in range(width):
            p = cy * width + cx
            f = best_tri[p]
            if f >= 0:
                _, w0, w1, w2, d = _exact(px, py, pz, faces, area, f, cx + CENTRE, sy, orthographic)
                index[k] = p
                tri[k] = f
                bary[k, 0], bary[k, 1], bary[k, 2] = w0, w1, w2
                depth[k] = d
                k += 1


@njit(**_JIT)
def _gather_serial(px, py, pz, faces, area, best_tri, width, height, orthographic, offsets, index, tri, bary, depth):
    """Covered pixels in row-major order with the winners' exact barycentrics and depth."""
    for b in range(offsets.shape[0] - 1):
        _gather_band(b, px, py, pz, faces, area, best_tri, width, height, orthographic, offsets, index, tri, bary,
                     depth)


@njit(parallel=True, **_JIT)
def _gather_parallel(px, py, pz, faces, area, best_tri, width, height, orthographic, offsets, index, tri, bary, depth):
    """:func:`_gather_serial` with the bands in parallel."""
    for b in prange(offsets.shape[0] - 1):  # int64(b): the serial gather's signature (a parfor index is uint64)
        _gather_band(np.int64(b), px, py, pz, faces, area, best_tri, width, height, orthographic, offsets, index, tri,
                     bary, depth)


_POOL = threading.local()


def numba_threads() -> int:
    """numba's thread count (numba is imported on the kernels' first call anyway)."""
    import numba

    return numba.get_num_threads()


def _scratch(name: str, n: int, dtype) -> np.ndarray:
    """A length-n work array, kept for the next call on this thread while it is at most SCRATCH_BYTES.

    Fresh memory costs a page fault per 4 KiB on first touch -- at 512^2 about as much as
    the scan itself -- so the z-buffer and the per-triangle arrays are reused. Contents
    are arbitrary: every stage writes what it reads later.
    """
    dtype = np.dtype(dtype)
    if n * dtype.itemsize > SCRATCH_BYTES:
        return fresh_array(n, dtype)
    pool = _POOL.__dict__.setdefault("arrays", {})
    buf = pool.get(name)
    if buf is None or len(buf) < n:
        buf = pool[name] = np.empty(n, dtype)
    return buf[:n]


def rasterize_fast(px, py, pz, faces, width: int, height: int, orthographic: bool, parallel: bool | None = None,
                   cull_back: bool = False, stages: dict | None = None):
    """Z-buffer rasterization of projected triangles into covered-pixel arrays.

    Drives the compiled stages (setup, binning, scan, gather); the per-pixel buffers
    and the results are allocated here with numpy.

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
    parallel : bool, optional
        Run the scan and the gather on numba's threads, and the setup and binning too
        from :data:`PARALLEL_TRIANGLES` triangles. The result is the same either way.
        Default: only from :data:`PARALLEL_PIXELS` pixels up and with more than one
        numba thread -- below that a fork-join costs more than it saves, and far more
        on a loaded machine, where a thread waiting at the barrier can lose a whole
        scheduler slice.
    cull_back : bool
        Drop the triangles that turn their back to the eye (see
        :func:`explorer.render.raster.rasterize_reference`).
    stages : dict, optional
        Filled with the seconds of each stage: ``"setup"`` (each triangle read once: its
        area, box and bands, then the bands' lists), ``"scan"`` (the z-buffer test at the
        pixel centres) and ``"gather"`` (each covered pixel's barycentrics and depth, with
        their arrays), for ``bench render``'s split of the cost into its per-triangle and
        per-pixel parts.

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
    Equal to :func:`explorer.render.raster.rasterize_reference`: same pixels, same
    triangles, and barycentrics and depth computed by the same expressions (see the
    module docstring).
    """
    width, height = int(width), int(height)
    if width < 0 or height < 0:
        raise ValueError(f"image size must not be negative, got {width}x{height}")
    px = np.ascontiguousarray(px, dtype=np.float64)
    py = np.ascontiguousarray(py, dtype=np.float64)
    pz = np.ascontiguousarray(pz, dtype=np.float64)
    faces = np.ascontiguousarray(faces, dtype=np.int64).reshape(-1, 3)
    orthographic = bool(orthographic)
    started = time.perf_counter()
    if parallel is None:
        parallel = width * height >= PARALLEL_PIXELS and numba_threads() > 1
    nb = (height + BAND_ROWS - 1) // BAND_ROWS
    nf = len(faces)
    if nf >= 2**31:
        raise ValueError(f"at most 2**31 - 1 triangles, got {nf}")
    chunked = parallel and nf >= PARALLEL_TRIANGLES
    setup, binfill = (_setup_parallel, _fill_parallel) if chunked else (_setup_serial, _fill_serial)
    scan, gather = (_scan_parallel, _gather_parallel) if parallel else (_scan_serial, _gather_serial)
    area = _scratch("area", nf, np.float64)
    box = _scratch("box", 4 * nf, np.int32).reshape(nf, 4)
    # a few chunks per thread: a chunk of the image's dense part costs more than one of its empty part
    nchunks = max(1, min(4 * numba_threads(), nf // 4096)) if chunked else 1
    pw = _scratch("pw", len(pz), np.float64)
    with np.errstate(divide="ignore", invalid="ignore"):  # only live triangles' corners (z > 1e-6) are read
        if orthographic:
            np.negative(pz, out=pw)
        else:
            np.divide(1.0, pz, out=pw)
    counts = np.zeros((nchunks, nb), dtype=np.int64)
    spreads = np.empty(nchunks)
    sides = np.zeros((nchunks, 4))
    setup(px, py, pz, pw, faces, width, height, area, box, counts, spreads, sides, bool(cull_back))
    start, fill, max_spread = _bin_offsets(counts, spreads)
    listed = _scratch("listed", int(start[-1]), np.int64)
    binfill(box, fill, listed)
    pos, neg = sides.sum(axis=0).reshape(2, 2)
    # first the side nearer on average (area-weighted): the one facing the camera on a closed surface
    first_sign = -1.0 if pos[1] * neg[0] < neg[1] * pos[0] else 1.0
    key = _scratch("key", width * height, np.float64)
    best_tri = _scratch("best_tri", width * height, np.int32)
    covered = np.empty(nb, dtype=np.int64)
    tiles = _scratch("tiles", nb * ((BAND_ROWS + TILE - 1) // TILE) * ((width + TILE - 1) // TILE), np.float64)
    set_up = time.perf_counter()
    scan(px, py, pz, pw, faces, area, max_spread, box, start, listed, width, height, orthographic, key, best_tri,
         covered, first_sign, tiles)
    scanned = time.perf_counter()
    offsets = np.zeros(nb + 1, dtype=np.int64)
    np.cumsum(covered, out=offsets[1:])
    n = int(offsets[-1])
    # One block for the four results: one allocation, which the allocator recycles whole.
    block = fresh_array(6 * n, np.float64)
    index, tri = block[:n].view(np.int64), block[n:2 * n].view(np.int64)
    bary, depth = block[2 * n:5 * n].reshape(n, 3), block[5 * n:]
    gather(px, py, pz, faces, area, best_tri, width, height, orthographic, offsets, index, tri, bary, depth)
    if stages is not None:
        stages.update(setup=set_up - started, scan=scanned - set_up, gather=time.perf_counter() - scanned)
    return index, tri, bary, depth
