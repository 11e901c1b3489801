"""Z-buffer rasterization into a per-pixel record (the renderer's first pass).

:func:`rasterize` runs the compiled kernel of :mod:`explorer.render.fast.raster_kernels`;
:func:`rasterize_reference`, the vectorized numpy version, is
the reference it is tested against (identical covered pixels and triangles,
barycentrics and depth to 1e-9). In the reference, for every triangle the pixels
whose centres fall in its screen bounding box are enumerated at once (numpy
``repeat``, no loop over pixels), their edge functions give barycentrics, and the
nearest candidate per pixel wins. Triangles are taken in chunks so memory stays
bounded whatever the tessellation. Barycentrics are
perspective-correct (divided by view depth and renormalized) for perspective
cameras, as GPUs interpolate varyings, and affine for orthographic ones.

The record depends only on the mesh, the camera and the image size (and whether back
faces are culled: for a closed surface seen from outside, as the 3D view culls them):
moving the light or the amplitude never re-rasterizes.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from .camera import Camera
from .mesh import TriMesh
from .pixel_rule import CENTRE, INSIDE, MIN_AREA, MIN_DEPTH

CHUNK_CANDIDATES = 4_000_000


@dataclass(frozen=True)
class Raster:
    """What each pixel sees. Arrays over *covered* pixels only (P of them), row-major order.

    Attributes
    ----------
    width, height : int
    index : (P,) int64
        Flat pixel index (row * width + column) of each covered pixel.
    tri : (P,) int64
        Triangle seen.
    bary : (P, 3)
        Perspective-correct barycentrics of the triangle's three corners.
    depth : (P,)
        View depth.
    mesh : TriMesh
    """

    width: int
    height: int
    index: np.ndarray
    tri: np.ndarray
    bary: np.ndarray
    depth: np.ndarray
    mesh: TriMesh

    @cached_property
    def mask(self) -> np.ndarray:
        """(H, W) bool, True where the surface covers the pixel (read-only)."""
        m = np.zeros(self.width * self.height, dtype=bool)
        m[self.index] = True
        m.setflags(write=False)
        return m.reshape(self.height, self.width)

    @cached_property
    def uv(self) -> np.ndarray:
        """(P, 2) interpolated (u, v) of each covered pixel (read-only)."""
        uv = self.mesh.interpolate(self.mesh.uv, self.tri, self.bary)
        uv.setflags(write=False)
        return uv

    def scatter(self, values, background=0.0, out=None) -> np.ndarray:
        """Covered-pixel values (P, ...) -> a full image (H, W, ...) with ``background`` elsewhere.

        ``background`` may be a scalar or a per-channel tuple; ``out`` reuses a buffer.
        """
        values = np.asarray(values)
        shape = (self.width * self.height,) + values.shape[1:]
        if out is None:
            out = np.empty(shape, dtype=values.dtype)
        flat = out.reshape(shape)
        flat[...] = background
        flat[self.index] = values
        return flat.reshape((self.height, self.width) + values.shape[1:])


def rasterize(mesh: TriMesh, camera: Camera, width: int, height: int, cull_back: bool = False) -> Raster:
    """Rasterize ``mesh`` seen by ``camera`` into a W x H :class:`Raster` (compiled kernel).

    Parameters
    ----------
    mesh : TriMesh
    camera : Camera
    width, height : int
        Image size in pixels.
    cull_back : bool
        Drop the triangles that turn their back to the eye (see :func:`rasterize_reference`).

    Returns
    -------
    Raster
        The same record as :func:`rasterize_reference` (see
        :mod:`explorer.render.fast.raster_kernels`).
    """
    from .fast.raster_kernels import project, rasterize_fast

    px, py, pz = project(camera, mesh.positions, width, height)
    index, tri, bary, depth = rasterize_fast(
        px, py, pz, mesh.faces, width, height, camera.orthographic, cull_back=cull_back)
    return Raster(width, height, index, tri, bary, depth, mesh)


def rasterize_reference(mesh: TriMesh, camera: Camera, width: int, height: int, cull_back: bool = False) -> Raster:
    """Rasterize ``mesh`` seen by ``camera`` into a W x H :class:`Raster` (numpy; the reference).

    The pixel rule of :mod:`explorer.render.pixel_rule` (centres, boxes, inside test, dropped
    triangles, nearest depth and on a tie the lowest index), both windings kept.

    With ``cull_back`` the triangles that turn their back to the eye are dropped: those
    whose corners wind clockwise on the screen (signed doubled area > 0 with pixel rows
    downwards), OpenGL's back-face culling. For a closed surface seen from outside, the
    only case it is used in (:func:`explorer.render.context.sees_only_fronts`, where the 3D
    view culls them too), a back is always behind a front, except where a pixel centre
    grazes the silhouette within the inside test's tolerance; on a closed surface it halves
    the triangles to bin and scan.
    """
    px, py, pz = camera.project(mesh.positions, width, height)
    f = mesh.faces
    x, y, z = px[f], py[f], pz[f]  # (F, 3) each
    # Signed doubled area in screen space; both windings are kept (open surfaces show their back).
    area = (x[:, 1] - x[:, 0]) * (y[:, 2] - y[:, 0]) - (x[:, 2] - x[:, 0]) * (y[:, 1] - y[:, 0])
    x0 = np.clip(np.ceil(x.min(1) - CENTRE), 0, width).astype(np.int64)
    x1 = np.clip(np.floor(x.max(1) - CENTRE), -1, width - 1).astype(np.int64)
    y0 = np.clip(np.ceil(y.min(1) - CENTRE), 0, height).astype(np.int64)
    y1 = np.clip(np.floor(y.max(1) - CENTRE), -1, height - 1).astype(np.int64)
    live = (np.abs(area) > MIN_AREA) & (z.min(1) > MIN_DEPTH) & (x1 >= x0) & (y1 >= y0)
    if cull_back:
        live &= ~(area > 0.0)
    tris = np.flatnonzero(live)
    bw = (x1 - x0 + 1)[tris]
    bh = (y1 - y0 + 1)[tris]
    counts = bw * bh

    best_depth = np.full(width * height, np.inf)
    best_tri = np.full(width * height, -1, dtype=np.int64)
    best_bary = np.zeros((width * height, 3))

    # Chunk triangles so that no more than CHUNK_CANDIDATES pixel candidates exist at once.
    ends = np.cumsum(counts)
    start = 0
    while start < len(tris):
        base = ends[start - 1] if start else 0
        stop = max(start + 1, int(np.searchsorted(ends, base + CHUNK_CANDIDATES, side="right")))
        sel = slice(start, stop)
        t = np.repeat(tris[sel], counts[sel])
        first = np.repeat(np.cumsum(counts[sel]) - counts[sel], counts[sel])
        local = np.arange(len(t)) - first
        w_ = np.repeat(bw[sel], counts[sel])
        cx = x0[t] + local % w_
        cy = y0[t] + local // w_
        sx, sy = cx + CENTRE, cy + CENTRE
        X, Y, A = x[t], y[t], area[t]
        # Edge functions: b0 is the weight of corner 0, etc.
        b0 = ((X[:, 1] - sx) * (Y[:, 2] - sy) - (X[:, 2] - sx) * (Y[:, 1] - sy)) / A
        b1 = ((X[:, 2] - sx) * (Y[:, 0] - sy) - (X[:, 0] - sx) * (Y[:, 2] - sy)) / A
        b2 = 1.0 - b0 - b1
        inside = (b0 >= INSIDE) & (b1 >= INSIDE) & (b2 >= INSIDE)
        t, cx, cy = t[inside], cx[inside], cy[inside]
        b = np.stack((b0[inside], b1[inside], b2[inside]), axis=1)
        zz = z[t]
        if camera.orthographic:  # attributes are affine in screen space
            pw = b
            depth = np.sum(b * zz, axis=1)
        else:  # perspective-correct: screen barycentrics over depth, renormalized
            pw = b / zz
            depth = 1.0 / pw.sum(1)
            pw *= depth[:, None]
        pix = cy * width + cx
        # Nearest candidate per pixel in this chunk, then merge with the running buffer.
        order = np.lexsort((depth, pix))
        pix_s = pix[order]
        keep = np.ones(len(order), dtype=bool)
        keep[1:] = pix_s[1:] != pix_s[:-1]
        win = order[keep]
        pix_w = pix[win]
        closer = depth[win] < best_depth[pix_w]
        win, pix_w = win[closer], pix_w[closer]
        best_depth[pix_w] = depth[win]
        best_tri[pix_w] = t[win]
        best_bary[pix_w] = pw[win]
        start = stop

    index = np.flatnonzero(best_tri >= 0)
    return Raster(width, height, index, best_tri[index], best_bary[index], best_depth[index], mesh)
