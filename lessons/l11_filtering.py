"""Lesson 11: pixel filtering and gradient operators: aliasing at one sample per pixel, and Bu, Bv of a noisy image.

Slide "Bump Mapping Representation" (Bu, Bv from the height image by differences) and the
sampling the renderer adds: each pixel shaded once at its centre, or at N x N stratified
samples whose colours are box-averaged (``samples``). Figures: README, "Speed and accuracy".
"""

import tempfile
from pathlib import Path

import numpy as np

from explorer.heights import Waves, rasterize_height
from explorer.lesson import Lesson, cpu, right, wrong

NOISE = 0.03  # deviation of the gaussian noise added to the waves' heights (which span [-1, 1])
TEXELS = 256


def noisy_waves() -> str:
    """A 256^2 image of the waves (k = 4) plus gaussian noise (fixed seed), as a float TIFF; its path."""
    from explorer.bench.measure import write_height_file

    path = Path(tempfile.gettempdir()) / f"bump-explorer-noisy-waves-{TEXELS}-{NOISE:g}.tif"
    if not path.exists():
        img = rasterize_height(Waves(k=4), TEXELS).values
        img = img + np.random.default_rng(11).normal(0.0, NOISE, img.shape)
        write_height_file(path, img)
    return str(path)


GRAZING = ((0.5, -0.35, 0.22), (0.5, 0.6, 0.0), (0.0, 0.0, 1.0))


class Filtering(Lesson):
    name = "filtering"
    title = "Pixel filtering and gradient operators"
    slide = "Bump Mapping Representation; sampling"

    def story(self):
        self.set(surface="plane", height="waves", k=80, amplitude=0.0015, technique="blinn", look_at=GRAZING,
                 azimuth=-60, elevation=35)
        self.snap("aliasing", wrong(cpu(samples=1), "1 sample per pixel"), right(cpu(samples=4), "4 x 4 samples, box filter"),
                  key=True,
                  formula=r"$I_{pixel} \approx \mathrm{mean}_{\,i,\,j\, <\, N}\ I(x + (i + 0.5)/N,\ y + (j + 0.5)/N)$",
                  caption="At a grazing angle many of the 80 x 80 bumps fall into one far pixel: shading only its centre "
                          "picks one at random and the rows break into moire. N x N stratified samples (--samples N) "
                          "average the pixel: the moire fades, except at the horizon, where a pixel holds more bumps "
                          "than 4 x 4 samples can tell apart.")
        self.set(surface="sphere", height="brick", k=None, amplitude=None, look_at=None, camera="default")
        pole = (0.35, 0.09, 0.65, 0.39)  # the north pole and the silhouette beside it
        self.snap("silhouette", cpu(label="1 sample per pixel: close-up", samples=1, crop=pole),
                  cpu(label="3 x 3 samples: close-up", samples=3, crop=pole),
                  formula=r"$\mathrm{coverage} = \frac{\#\ \mathrm{samples\ on\ the\ surface}}{N^2}$",
                  caption="Close-ups of the sphere's north pole, each pixel drawn as a block. The bricks shrink towards "
                          "the pole until several fall into one pixel: 1 sample breaks them into noise and the edge "
                          "into stairs. 3 x 3 samples average both; samples that miss the surface count the background, "
                          "so the edge is smoothed too.")
        path = noisy_waves()
        self.set(surface="plane", camera="top", height=path, amplitude=0.004, azimuth=-60, elevation=40)
        close = (0.3, 0.3, 0.7, 0.7)  # the middle of the image, each pixel a block: the grain is a pixel's size
        self.snap("operators", wrong(cpu(gradient="central", crop=close), "central difference"),
                  cpu(label="Sobel", gradient="sobel", crop=close), cpu(label="Prewitt", gradient="prewitt", crop=close),
                  right(cpu(gradient="sobel", blur=2.0, crop=close), "Sobel after blur 2"),
                  columns=4,
                  formula=r"$B_u \approx W \sum_k s_k\,\frac{B_{i+k,\,j+1} - B_{i+k,\,j-1}}{2}, \quad "
                          r"s = [1]\ (\mathrm{central}),\ \frac{[1\ 2\ 1]}{4}\ (\mathrm{Sobel}),\ "
                          r"\frac{[1\ 1\ 1]}{3}\ (\mathrm{Prewitt})$",
                  caption=f"Waves as a {TEXELS}x{TEXELS} image with noise of {NOISE:g} added (close-ups): the central difference "
                          "turns the noise into grain (Bu noise ~ sigma W / sqrt 2); Sobel and Prewitt smooth across "
                          "and cut it by 0.61 and 0.58; a blur first removes most, at the cost of detail. On a clean "
                          "image the central difference is the most accurate.")
