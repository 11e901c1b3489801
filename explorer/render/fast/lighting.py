"""The compiled twin of :mod:`explorer.lighting`'s Blinn-Phong, one pixel at a time.

The same formula as :func:`explorer.lighting.diffuse_specular` and :func:`explorer.lighting.combine`:

    colour = (ka + kd max(0, N.L) + extra) albedo light + ks max(0, N.H)^s light,

clamped to [0, 1], the specular term zero where N.L <= 0; the ambient term is tinted by the light's
colour as well. Every kernel that lights a pixel calls these (the branch-free blocks of
:mod:`explorer.render.fast.kernels` too), so the lighting is written once here.
"""

from __future__ import annotations

from .jit import njit


@njit(cache=True, inline="always")
def _pow(x, s):
    """x ** s, by repeated squaring for small whole exponents (the lecture's 8 costs 3 multiplies)."""
    if s == 8.0:
        x2 = x * x
        x4 = x2 * x2
        return x4 * x4
    n = int(s)
    if n == s and 0 < n <= 64:
        r = 1.0
        b = x
        while n:
            if n & 1:
                r *= b
            b *= b
            n >>= 1
        return r
    return x ** s


@njit(cache=True, inline="always")
def clamp01(v):
    """v clamped to [0, 1], a colour's range (NaN stays NaN)."""
    return 0.0 if v < 0.0 else (1.0 if v > 1.0 else v)


@njit(cache=True, inline="always")
def diffuse_specular(ndl, ndh, shininess):
    """max(0, N.L) and max(0, N.H)^s, zero where N.L <= 0, of one pixel from its N.L and N.H.

    Selects rather than branches on the pixel's values, so that a loop of it vectorizes.
    """
    diffuse = ndl if ndl > 0.0 else 0.0
    specular = _pow(ndh, shininess) if ndh > 0.0 else (1.0 if shininess == 0.0 else 0.0)
    return diffuse, (specular if ndl > 0.0 else 0.0)


@njit(cache=True, inline="always")
def combine(diffuse, specular, extra, ka, kd, ks, albedo, light):
    """One channel of the colour from the two terms; ``extra`` is added to the intensity (emboss)."""
    return clamp01((ka + (kd * diffuse + extra)) * albedo * light + ks * specular * light)


@njit(cache=True, inline="always")
def lit(nx, ny, nz, lx, ly, lz, hx, hy, hz, extra, ka, kd, ks, shin, albedo, lc, out, k):
    """Blinn-Phong of one pixel into out[k], ``extra`` added to the diffuse intensity (emboss; 0 elsewhere)."""
    diffuse, specular = diffuse_specular(nx * lx + ny * ly + nz * lz, nx * hx + ny * hy + nz * hz, shin)
    for c in range(3):
        out[k, c] = combine(diffuse, specular, extra, ka, kd, ks, albedo[c], lc[c])
