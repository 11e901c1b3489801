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

import numpy as np

from ...representations import normalize_quat, quat_rotate, rotation_map as rotation_map_reference
from ...texture import TextureMap
from ..context import derived
from ..twins import accelerated
from .base import BLINN_MISTAKE, Technique, light_world


def rotated_reference(rotation_map, stencil, frame) -> np.ndarray:
    """World N' = frame(q z q*), q the nlerp-blended quaternion map at each pixel, by numpy: (P, 3)."""
    quat = normalize_quat(rotation_map.sample(None, stencil))
    z = np.zeros((len(quat), 3))
    z[:, 2] = 1.0
    return frame.world_from_tangent(quat_rotate(quat, z))


@derived(uses=("normal_map",))
@accelerated
def rotation_map(q) -> TextureMap:
    """Per-texel quaternions taking z to the normal map's N'."""
    return rotation_map_reference(q.normal_map.texels)


@derived(uses=("rotation_map", "map_stencil", "uv", "geometry", "frame", "dtype"))
@accelerated
def rotated_normal(q) -> np.ndarray:
    """World N' = frame(q z q*) with q the nlerp-blended quaternion map at each pixel."""
    return rotated_reference(q.rotation_map, q.map_stencil, q.frame).astype(q.dtype)


def shade(ctx):
    """N' = R n, lit in world space."""
    return light_world(ctx, ctx.rotated_normal)


def inputs(ctx) -> list:
    return [ctx.rotated_normal, ctx.geometry.n, ctx.geometry.n, ctx.view_dirs]


TECHNIQUE = Technique("rotation", "Bump Mapping Representation", "n rotated by a stored quaternion map", shade,
                      inputs=inputs, formula="N′ = R(q) n, q stored", mistake_formula=BLINN_MISTAKE, colour="#9467bd",
                      order=4)
