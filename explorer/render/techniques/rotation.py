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

from ...representations import normalize_quat, quat_rotate, rotation_map as bake_rotation_map
from ..context import derived
from .base import Technique, light_world, light_world_fast


@derived(uses=("normal_map",))
def rotation_map(q):
    """Per-texel quaternions taking z to the normal map's N'."""
    return bake_rotation_map(q.normal_map.texels)


@derived(uses=("rotation_map", "map_stencil", "frame", "dtype"))
def rotated_normal(q) -> np.ndarray:
    """World N' = frame(q z q*) with q the nlerp-blended quaternion map at each pixel."""
    quat = normalize_quat(q.rotation_map.sample(None, q.map_stencil))
    z = np.zeros((len(quat), 3))
    z[:, 2] = 1.0
    return q.frame.world_from_tangent(quat_rotate(quat, z)).astype(q.dtype)


def shade(ctx):
    """N' = R n, lit in world space."""
    return light_world(ctx, ctx.rotated_normal)


def fast(ctx, out) -> None:
    light_world_fast(ctx, ctx.rotated_normal, ctx.geometry.n, 0.0, out)


def inputs(ctx) -> list:
    return [ctx.rotated_normal, ctx.geometry.n, ctx.geometry.n, ctx.view_dirs]


TECHNIQUE = Technique("rotation", "Bump Mapping Representation", "n rotated by a stored quaternion map", shade, fast,
                      inputs=inputs)
