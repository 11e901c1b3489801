"""Lesson 6: representations of a bump: height field, offset-vector map, normal map.

Slides "Bump Mapping Representation" and "Bump Mapping in Graphics Hardware".
"""

import numpy as np

from explorer.heights import make_height
from explorer.lesson import Lesson, cpu, error, picture, right, wrong
from explorer.representations import encode_rgb8, normal_map, offset_map
from explorer.surfaces import make_surface
from explorer.texture import texel_centres

SIZE = 512  # texels of each map (the brick image's own resolution)


def height_texture(w, h):
    return make_height("brick").height(texel_centres(SIZE, SIZE))


def offset_texture(w, h):
    """(Bu, Bv) as red and green around mid-grey, one scale for both."""
    buv = offset_map(make_height("brick"), SIZE).texels
    k = 0.5 / np.percentile(np.abs(buv), 99)
    return np.clip(np.concatenate((0.5 + k * buv, np.full(buv.shape[:2] + (1,), 0.5)), axis=-1), 0, 1)


def normal_texture(w, h):
    """The tangent-space normal map of the plane, 8-bit RGB, OpenGL convention (green = +v)."""
    return encode_rgb8(normal_map(make_surface("plane"), make_height("brick"), 0.004, SIZE).texels, "opengl")


class Representations(Lesson):
    name = "representations"
    title = "Storing a bump: height field, offset-vector map, normal map"
    slide = "Bump Mapping Representation"

    def story(self):
        self.set(surface="sphere", height="brick", technique="blinn")
        self.snap("maps", picture(height_texture, label="height field B"),
                  picture(offset_texture, label="offset vectors (Bu, Bv)"),
                  picture(normal_texture, label="normal map (tangent space)"),
                  formula=r"$B \ \to\ (B_u, B_v) \ \to\ "
                          r"N' = \frac{(-a B_u,\ -a B_v,\ 1)}{\Vert\ \Vert} \ \mathrm{(plane)}$",
                  caption="Three ways to store the same bump: 1 number per texel (derivatives by central differences "
                          "at run time), 2 numbers (Bu, Bv, in tangent space), or 3: the unit normal N' itself, "
                          "coded x, y, z -> r, g, b; mostly blue since N' stays close to n.")
        self.snap("same-picture", cpu(label="height field: Blinn per pixel"),
                  cpu(label="offset-vector map", technique="offset-map"),
                  cpu(label="normal map (Dot3)", technique="normal-map"),
                  formula=r"$\mathrm{every\ representation\ decodes\ to\ the\ same\ world\ normal\ } N'$",
                  caption="Shaded from each representation, the sphere looks the same: each decodes to the same "
                          "world-space normal. The normal map is baked for this surface and amplitude.")
        self.snap("errors", error(label="height field = offset map", vmax=0.5),
                  error(label="normal map, float", technique="normal-map", vmax=0.5),
                  error(label="normal map, 8-bit", technique="normal-map", normal_bits=8, vmax=0.5),
                  formula=r"$c = \mathrm{round}(255\,(x/2 + 1/2)), \quad x = 2c/255 - 1$",
                  caption="One scale, 0 to 0.5 deg. The offset map holds the height field's own Bu, Bv: the same "
                          "error. The float normal map matches them below 60 deg of latitude, not near the pole (bright "
                          "dots): texels squeeze there, the baked normals tilt steeply from texel to texel, and blending "
                          "them errs. 8-bit adds quantization everywhere.")
        self.set(surface="plane", camera="top", height="dimples", technique="normal-map", azimuth=90, elevation=40)
        self.snap("green", wrong(cpu(green="directx"), "decoded with DirectX green"),
                  right(cpu(), "decoded as stored (OpenGL)"), key=True,
                  formula=r"$\mathrm{OpenGL:}\ g = +b\ (+v) \qquad \mathrm{DirectX:}\ g = -b$",
                  caption="A map made for OpenGL (green = +v) read with the DirectX convention flips the slopes in v: "
                          "with the light from the top of the picture, the dimples turn into domes.")
