"""Gradient operators for image heights, measured on the gradient itself (no rendering): ``bench trade``'s table.

For every operator of :data:`explorer.heights.GRADIENT_OPERATORS` (and a few gaussian
blurs of the central difference and of Sobel), the relative RMS error of (Bu, Bv) at
4000 random (u, v) points (fixed seed), sqrt(mean |grad - grad_ref|^2 / mean |grad_ref|^2):

* **waves**: the analytic waves (k = 4) sampled as an n x n image, with gaussian noise of
  deviation sigma added to the heights (which span [-1, 1]; fixed seed), against the
  analytic gradient;
* **brick**: the bundled 512^2 brick averaged down to n x n texels, at the n^2 texel
  centres, against the mean over each coarse texel of the central differences of the
  full 512^2 image (the densest sampling we have: the slope a coarse texel should hold).
"""

from __future__ import annotations

import numpy as np

from ..heights import GRADIENT_NAMES, ImageHeight, Waves, derivative_maps, rasterize_height

POINTS = 4000


def relative_error(field_: ImageHeight, reference, uv) -> float:
    bu, bv = field_.gradient(uv)
    tu, tv = reference.gradient(uv)
    return float(np.sqrt(np.mean((bu - tu) ** 2 + (bv - tv) ** 2) / np.mean(tu ** 2 + tv ** 2)))


def variants(blurs) -> list[tuple[str, float]]:
    """(operator, blur) pairs measured: every operator unblurred, central and Sobel after each blur."""
    return [(op, 0.0) for op in GRADIENT_NAMES] + [(op, b) for b in blurs for op in ("central", "sobel")]


def operator_study(resolutions, noises, blurs, brick_resolutions) -> list[dict]:
    """Rows {height, texels, noise, operator, blur, rel_err} (see the module docstring)."""
    from ..heights import bundled_height
    from .measure import downsample

    uv = np.random.default_rng(7).random((POINTS, 2))
    rows = []
    waves = Waves(k=4)
    for n in resolutions:
        clean = rasterize_height(waves, n).values
        for sigma in noises:
            img = clean + np.random.default_rng(11).normal(0.0, sigma, clean.shape) if sigma else clean
            for op, blur in variants(blurs):
                f = ImageHeight(img, operator=op, blur=blur)
                rows.append({"height": "waves", "texels": n, "noise": sigma, "operator": op, "blur": blur,
                             "rel_err": relative_error(f, waves, uv)})
    brick = bundled_height("brick")
    full = np.asarray(brick.values, dtype=np.float64)
    fine_u, fine_v = derivative_maps(full, "central", 0.0, brick.wrap)
    for n in brick_resolutions:
        ref_u, ref_v = downsample(fine_u, n), downsample(fine_v, n)
        norm = np.mean(ref_u ** 2 + ref_v ** 2)
        for op, blur in variants(blurs):
            bu, bv = derivative_maps(downsample(full, n), op, blur, brick.wrap)
            err = float(np.sqrt(np.mean((bu - ref_u) ** 2 + (bv - ref_v) ** 2) / norm))
            rows.append({"height": "brick", "texels": n, "noise": 0.0, "operator": op, "blur": blur, "rel_err": err})
    return rows


def winners(rows) -> dict:
    """(height, texels, noise) -> the (operator, blur) with the smallest error."""
    best: dict = {}
    for r in rows:
        k = (r["height"], r["texels"], r["noise"])
        if k not in best or r["rel_err"] < best[k]["rel_err"]:
            best[k] = r
    return best
