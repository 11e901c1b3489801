"""Compiled twins of :mod:`explorer.render.context`'s per-pixel quantities (same names, same steps).

Each returns exactly the reference's numbers (tests/test_fast.py), or ``NotImplemented`` where it does
not apply (float32 shading, an orthographic view); then the reference runs.
"""

from __future__ import annotations

import numpy as np

from ...bump import SurfaceSample, blinn_terms_of, surface_tangents
from ...frame import TangentFrame
from ..twins import register
from . import kernels


@register("context.uv")
def uv(q) -> np.ndarray:
    """Raster.uv by :func:`kernels.interpolate` (the same barycentric sum)."""
    r = q.raster
    out = np.empty((len(r.index), 2))
    kernels.interpolate(r.mesh.uv, r.mesh.faces, r.tri, r.bary, out)
    return out if q.surface is None else out.astype(q.dtype, copy=False)


@register("context.geometry_at")
def geometry_at(surface, uv, tangent_step=None, compiled: bool = True):
    """n, Ou x Ov and the bitangent sign in one pass (:func:`kernels.tangent_geometry`, the same numbers as
    :func:`explorer.bump.sample_surface` and the sample's own properties); with analytic tangents on the four
    built-in surfaces, O, Ou and Ov in the same pass (:func:`kernels.surface_geometry`; its sines and cosines
    are :func:`kernels.sincos`'s, within 1 ulp of numpy's at these angles). Float64 only."""
    if uv.dtype != np.float64:
        return NotImplemented
    code = kernels.surface_code(surface) if tangent_step is None else None
    point, ou, ov, n, base = (np.empty((len(uv), 3)) for _ in range(5))
    w = np.empty(len(uv))
    if code is not None:  # analytic tangents: the surface itself evaluated in the same pass
        kernels.surface_geometry(*code, uv, point, ou, ov, n, base, w)
    else:
        ou, ov = surface_tangents(surface, uv, tangent_step)
        point = surface.point(uv)
        kernels.tangent_geometry(ou, ov, surface.unit_normal(uv), n, base, w)
    g = SurfaceSample(uv, point, ou, ov, n)
    # seed the sample's cached properties (n x Ov and n x Ou are left to whoever needs them: the compiled
    # G of blinn and offset-map computes them in its own pass)
    g.__dict__.update(normal=base, handedness=None if np.all(w > 0) else w[:, None])
    return g


@register("context.frame_of")
def frame_of(g, compiled: bool = True) -> TangentFrame:
    """:meth:`TangentFrame.from_tangents` by :func:`kernels.tangent_frame` (the same bits), whose
    fallbacks it takes at the few points that need them. Float64 only."""
    if g.n.dtype != np.float64:
        return NotImplemented
    w = np.ones(len(g.n), dtype=g.n.dtype) if g.handedness is None else g.handedness[:, 0]
    t, b = np.empty_like(g.n), np.empty_like(g.n)
    kernels.tangent_frame(g.ou, g.ov, g.n, np.ascontiguousarray(w, dtype=np.float64), t, b)
    lost = np.isnan(t[:, 0])  # Ou without a direction off n (a pole): numpy's fallbacks, point by point
    if np.any(lost):
        f = TangentFrame.from_tangents(g.ou[lost], g.ov[lost], g.n[lost], w[lost])
        t[lost], b[lost] = f.t, f.b
    return TangentFrame(t=t, b=b, n=g.n, w=w)


def _image_values(field, uv):
    """``field``'s image texels when the compiled lookups apply (float64 image and uv), else None."""
    values = getattr(field, "values", None)
    if values is not None and values.dtype == np.float64 and uv.dtype == np.float64:
        return values
    return None


@register("context.heights")
def heights(q) -> np.ndarray:
    """B of an image height by :func:`kernels.bilinear` (the twin of ``sample_bilinear``)."""
    values = _image_values(q.height, q.uv)
    if values is None:
        return NotImplemented
    out = np.empty(len(q.uv))
    kernels.bilinear(values, q.uv, *q.height.wrap, out)
    return out


@register("context.level_sampler")
def level_sampler(wrap, compiled: bool = True):
    """Bilinear lookups of a float64 mip level by :func:`kernels.bilinear` (the twin of
    :func:`explorer.texture.sample_bilinear`, the same bits)."""

    def sample(values, uv):
        out = np.empty(len(uv))
        kernels.bilinear(np.ascontiguousarray(values, dtype=np.float64), np.ascontiguousarray(uv), *wrap, out)
        return out

    return sample


@register("context.gradient_at")
def gradient_at(field, uv, compiled: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(Bu, Bv) of an image height: the per-pixel central difference (:func:`kernels.image_gradient`) at
    the default operator, bilinear lookups of the operator's texel-centre derivative maps otherwise."""
    values = _image_values(field, uv)
    if values is None:
        return NotImplemented
    bu, bv = np.empty(len(uv)), np.empty(len(uv))
    if field.filtered:  # the operator's maps, read bilinearly (never the central-difference kernel)
        mu, mv = field.derivative_maps
        kernels.bilinear(mu, uv, *field.wrap, bu)
        kernels.bilinear(mv, uv, *field.wrap, bv)
    else:
        kernels.image_gradient(values, uv, *field.wrap, bu, bv)
    return bu, bv


@register("context.blinn_at")
def blinn_at(g, bu, bv, compiled: bool = True):
    """:func:`explorer.bump.blinn_terms` with G by :func:`kernels.blinn_bump` (the same bits). Float64 only."""
    if not (bu.dtype == np.float64 and g.n.dtype == np.float64):
        return NotImplemented
    bump = np.empty_like(g.n)
    kernels.blinn_bump(bu, bv, g.n, g.ou, g.ov, bump)
    return blinn_terms_of(g, bump)


@register("context.facing_signs")
def facing_signs(raster, camera, compiled: bool = True) -> np.ndarray | None:
    """The facing signs by :func:`kernels.facing_signs`, or None where no pixel sees a back."""
    out = np.empty(len(raster.index), dtype=np.int8)
    eye, forward = (np.asarray(v, dtype=np.float64) for v in (camera.eye, camera.basis()[2]))
    back = kernels.facing_signs(raster.tri, raster.mesh.faces, np.asarray(raster.mesh.positions, dtype=np.float64),
                                eye, forward, bool(camera.orthographic), out)
    return out if back else None


@register("context.view_dirs")
def view_dirs(q) -> np.ndarray:
    """V by :func:`kernels.towards` (the same bits as Camera.view_vectors); perspective, float64 only."""
    points, cam = q.geometry.point, q.camera
    if points.dtype != np.float64 or cam.orthographic:
        return NotImplemented
    out = np.empty_like(points)
    kernels.towards(np.asarray(cam.eye, dtype=np.float64), points, out)
    return out
