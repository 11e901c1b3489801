"""Small vectorized vector helpers shared by the whole math core.

Every function works on arrays of 3-vectors of any leading shape, ``(..., 3)``,
and keeps the floating dtype it is given (float64 by default, float32 accepted).
No function here returns NaN for finite input: normalizing a zero vector yields
the supplied fallback instead.

**The rule of normalization** (every unit vector of the explorer, in the numpy reference
and in the compiled twins, is made by it). With t = :func:`tiny_for` of the dtype (the
square root of its smallest normal number):

* where |v|^2 lies strictly inside :func:`direct_range`, (3 t^2, the largest float),
  v / |v| with one square root and three divisions (|v|^2 neither underflows nor overflows);
* elsewhere, where the largest component exceeds t, v is first divided by that component,
  then by its length (exact for huge and tiny vectors: a huge or zero amplitude);
* where no component exceeds t, v has no direction: the caller's fallback, unchanged.

:func:`normalize` is the rule for arrays. Its compiled twins, ``explorer.render.fast.kernels.unit``
(one float64 vector) and ``unit_lanes`` (its first case without a branch, so that a loop of it
vectorizes, with a flag where the other cases are needed), follow it operation for operation,
so they give the same bits. Quaternions (:func:`explorer.representations.normalize_quat` and its
compiled twin) are renormalized with the same threshold on their length, the identity their fallback.
"""

from __future__ import annotations

import numpy as np


def as_float(a, dtype=None) -> np.ndarray:
    """Return ``a`` as a floating array (float64 unless ``a`` is float32 or ``dtype`` says)."""
    a = np.asarray(a)
    if dtype is not None:
        return a.astype(dtype, copy=False)
    if a.dtype == np.float32 or a.dtype == np.float64:
        return a
    return a.astype(np.float64)


def result_dtype(*arrays) -> np.dtype:
    """Float32 if every floating input is float32, float64 otherwise."""
    kinds = [np.asarray(a).dtype for a in arrays]
    if kinds and all(k == np.float32 for k in kinds):
        return np.dtype(np.float32)
    return np.dtype(np.float64)


def dot(a, b) -> np.ndarray:
    """Dot product over the last axis: ``(..., 3), (..., 3) -> (...)``."""
    a = np.asarray(a)
    b = np.asarray(b)
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1] + a[..., 2] * b[..., 2]


def cross(a, b) -> np.ndarray:
    """Cross product over the last axis, broadcasting: ``(..., 3), (..., 3) -> (..., 3)``.

    Written out component-wise: it is several times faster than ``np.cross`` on
    small trailing axes and keeps float32 input float32.
    """
    a = np.asarray(a)
    b = np.asarray(b)
    ax, ay, az = a[..., 0], a[..., 1], a[..., 2]
    bx, by, bz = b[..., 0], b[..., 1], b[..., 2]
    return np.stack((ay * bz - az * by, az * bx - ax * bz, ax * by - ay * bx), axis=-1)


def norm(a) -> np.ndarray:
    """Euclidean length over the last axis: ``(..., 3) -> (...)``."""
    return np.sqrt(dot(a, a))


def tiny_for(dtype) -> float:
    """The one threshold of normalization: a vector none of whose components exceeds this has no direction."""
    return float(np.finfo(dtype).tiny) ** 0.5


def direct_range(dtype) -> tuple[float, float]:
    """The open interval of |v|^2 in which v / |v| is computed directly (it neither underflows nor overflows)."""
    t = tiny_for(dtype)
    return 3 * t * t, float(np.finfo(dtype).max)


def normalize(a, fallback=(0.0, 0.0, 1.0)) -> np.ndarray:
    """Unit vectors along ``a``; where ``a`` has no direction, ``fallback`` (the module's rule).

    Parameters
    ----------
    a : array_like, shape (..., 3)
        Vectors to normalize. Non-finite input is the caller's error; finite input
        always gives finite output.
    fallback : array_like, shape (3,) or (..., 3)
        Returned where ``a`` has no direction. It is used as given (the caller
        passes a unit vector).

    Returns
    -------
    ndarray, shape (..., 3)
        Same floating dtype as ``a``.
    """
    a = as_float(a)
    t = tiny_for(a.dtype)
    lo, hi = direct_range(a.dtype)
    with np.errstate(over="ignore"):
        sq = dot(a, a)
    # Fast path: the squared length neither underflows nor overflows (then max |a_i| > t).
    fast = (sq > lo) & (sq < hi)
    out = a / np.sqrt(np.where(fast, sq, 1.0))[..., None]
    if not np.all(fast):
        slow = ~fast
        out[slow] = _normalize_scaled(a[slow], np.broadcast_to(np.asarray(fallback, dtype=a.dtype), a.shape)[slow], t)
    return out


def _normalize_scaled(a, fallback, t) -> np.ndarray:
    """Normalize by scaling with the largest component first: exact for huge and tiny vectors.

    Vectors whose largest component is at most ``t`` have no direction: ``fallback``.
    """
    scale = np.max(np.abs(a), axis=-1, keepdims=True)
    ok = scale > t
    s = a / np.where(ok, scale, 1.0).astype(a.dtype, copy=False)
    length = np.sqrt(dot(s, s))[..., None]
    return np.where(ok, s / np.where(ok, length, 1.0), fallback)


def clamp01(a) -> np.ndarray:
    """Clip to [0, 1] (also maps any stray NaN to 0, a last line of defence)."""
    return np.clip(np.nan_to_num(a, nan=0.0), 0.0, 1.0)


def any_perpendicular(n) -> np.ndarray:
    """A unit vector perpendicular to each unit vector ``n`` (``(..., 3)``).

    Crosses ``n`` with the coordinate axis it is least aligned with, so the
    result is always well conditioned.
    """
    n = as_float(n)
    ax = np.abs(n)
    pick_x = (ax[..., 0] <= ax[..., 1]) & (ax[..., 0] <= ax[..., 2])
    pick_y = ~pick_x & (ax[..., 1] <= ax[..., 2])
    axis = np.zeros(n.shape, dtype=n.dtype)
    axis[..., 0] = pick_x
    axis[..., 1] = pick_y
    axis[..., 2] = ~pick_x & ~pick_y
    return normalize(cross(n, axis))
