"""The hardware side of Dot3 bump mapping: interpolated light vectors and their renormalization.

Slide "Dot3 Bump Mapping": the light vector is moved into each *vertex's* tangent
space, passed to the rasterizer (as a vertex colour), and interpolated across the
triangle: L' = lerp(L at v1, L at v2, L at v3). "Remember L' has to be normalized
for lighting calculation - how?" Three answers are offered:

* ``none``: use L' as interpolated; it is shorter than 1 inside the triangle, so
  the middle of large triangles comes out too dark;
* ``normalize``: per-fragment L'/|L'|, exact (what fragment shaders do today);
* ``cube``: a normalization cube map, the fixed-function answer: a cube texture
  whose texel in direction d stores d/|d|, looked up with L' (nearest texel here);
  its error is about half a texel's angle and falls as the cube grows.
"""

from __future__ import annotations

import numpy as np

from ..vecmath import normalize


def range_compress_8bit(v) -> np.ndarray:
    """What an 8-bit vertex colour carries: c = round(255 (v/2 + 1/2)), read back as 2c/255 - 1."""
    c = np.clip(np.rint((np.asarray(v) * 0.5 + 0.5) * 255.0), 0, 255)
    return c * (2.0 / 255.0) - 1.0


def cube_map_normalize(v, size: int) -> np.ndarray:
    """Look ``v`` (..., 3) up in a ``size``^3 normalization cube map (nearest texel).

    The face is chosen by the major axis; the two other coordinates, divided by the
    major one, pick a texel on that face; the texel stores the unit direction of its
    centre. A zero vector returns +z.
    """
    v = np.asarray(v, dtype=np.float64)
    a = np.abs(v)
    major = np.argmax(a, axis=-1)
    m = np.take_along_axis(a, major[..., None], axis=-1)
    safe = np.where(m > 0, m, 1.0)
    s = v / safe  # major component becomes +-1, the others in [-1, 1]
    # Snap the two minor coordinates to texel centres of a size x size face.
    snapped = (np.floor((s + 1.0) * 0.5 * size).clip(0, size - 1) + 0.5) / size * 2.0 - 1.0
    onehot = np.arange(3) == major[..., None]
    d = np.where(onehot, np.sign(s), snapped)
    return np.where(m > 0, normalize(d), np.array([0.0, 0.0, 1.0]))


def renormalize(v, mode: str, cube_size: int = 16) -> np.ndarray:
    """Renormalize interpolated vectors by ``mode`` (none, normalize, cube)."""
    if mode == "none":
        return np.asarray(v)
    if mode == "normalize":
        return normalize(v)
    if mode == "cube":
        return cube_map_normalize(v, cube_size)
    raise ValueError(f"unknown renormalization {mode!r}; choose none, normalize or cube")
