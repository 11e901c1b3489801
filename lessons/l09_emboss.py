"""Lesson 9: emboss bump mapping: shift, subtract, add; and where it fails (light overhead, grazing light).

Slides "Emboss Bump Mapping" and "Shifting (u,v) in the light direction?" (I and II).
"""

import numpy as np

from explorer.heights import make_height
from explorer.lesson import Lesson, cpu, picture, right, wrong
from explorer.texture import texel_centres

CROP = 48  # texels of the brick map shown in the close-ups (of 512)
AZIMUTH = -60.0


def crop_uv(shift_texels=0.0):
    """(u, v) of a CROP x CROP patch of texel centres, shifted towards the light by ``shift_texels``."""
    uv = texel_centres(512, 512)[200:200 + CROP, 60:60 + CROP]
    d = np.array([np.cos(np.radians(AZIMUTH)), np.sin(np.radians(AZIMUTH))])  # on the plane t = x, b = y
    return uv + d * shift_texels / 512


def crop_camera():
    """An orthographic camera from above framing exactly the close-ups' patch (the plane is (u, v, 0))."""
    uv = crop_uv()
    cx, cy = (float(uv[..., 0].mean()), float(uv[..., 1].mean()))
    return {"look_at": ((cx, cy, 2.0), (cx, cy, 0.0), (0.0, 1.0, 0.0)), "ortho_height": CROP / 512}


OVERHEAD_VIEW = ((0.5, -0.6, 0.9), (0.5, 0.45, 0.0), (0.0, 0.0, 1.0))  # oblique: the flats do not mirror the light


def first_pass(w, h):
    return make_height("brick").height(crop_uv())


def second_pass(w, h):
    return make_height("brick").height(crop_uv(1.0))


def difference(w, h):
    b = make_height("brick")
    e = b.height(crop_uv()) - b.height(crop_uv(1.0))
    return np.clip(0.5 + 2.5 * e, 0, 1)


class Emboss(Lesson):
    name = "emboss"
    title = "Emboss bump mapping: shift, subtract, add"
    slide = "Emboss Bump Mapping; Shifting (u,v)"

    def story(self):
        self.set(surface="plane", camera="top", height="brick", technique="emboss", azimuth=AZIMUTH, elevation=35)
        self.snap("passes", picture(first_pass, label="pass 1: B(u, v)"),
                  picture(second_pass, label="pass 2: shifted"),
                  picture(difference, label="pass 1 - pass 2"), cpu(label="+ smooth lighting", multiple=CROP, **crop_camera()),
                  columns=4,
                  formula=r"$E = B(u,v) - B(u + \Delta u,\ v + \Delta v), \quad (\Delta u, \Delta v) = "
                          r"\frac{(l'_x,\ l'_y)}{\Vert (l'_x, l'_y) \Vert}\,\frac{1}{r}$",
                  caption="Render the height twice, the second time with (u, v) moved one texel (1/r) towards the light "
                          "in tangent space, and subtract: slopes facing the light turn bright, slopes facing away dark. "
                          "Add that to ordinary N.L lighting (close-ups: 48 x 48 texels).")
        self.snap("compare", cpu(label="emboss"), cpu(label="Blinn", technique="blinn"),
                  formula=r"$E \approx -\nabla B \cdot \frac{(l'_x, l'_y)}{r} \ \propto\ D \cdot L$",
                  caption="On the plane, emboss equals Blinn's first-order term D.L: the two pictures agree. It is not "
                          "really bump mapping: there is no normal, so no bumpy highlight and no error map.",
                  live="The picture is emboss. Pick blinn on the technique selector (or press , four times): on the "
                       "plane the two pictures agree, since emboss is Blinn's first-order term D.L. It has no normal, "
                       "so no bumpy highlight and no error map.")
        self.set(elevation=90, height="dimples", look_at=OVERHEAD_VIEW)
        self.snap("overhead", wrong(cpu(), "emboss, light overhead"), right(cpu(technique="blinn"), "Blinn, light overhead"),
                  key=True,
                  formula=r"$(l'_x, l'_y) = (0, 0) \ \Rightarrow\ \Delta u = \Delta v = 0 \ \Rightarrow\ E = 0$",
                  caption="With the light straight above, the light has no direction in the tangent plane: the shift is "
                          "zero, the two passes cancel and the bumps vanish. Real bumps still show: their slopes turn "
                          "away from the light and lose the highlight.",
                  live="The flat, pale picture is the failure, not a broken render: with the light straight above, "
                       "emboss's shift is zero, the two passes cancel and every bump vanishes. Pick blinn on the technique "
                       "selector (or press , four times), same light: real bumps still show, their slopes lose the light.")
        self.set(surface="sphere", camera="default", look_at=None, height="brick", amplitude=None, azimuth=30,
                 elevation=10)
        self.snap("grazing", wrong(cpu(), "emboss, light from the side"),
                  right(cpu(technique="blinn"), "Blinn"), cpu(label="true displacement", technique="displacement"),
                  formula=r"$\mathrm{emboss:}\ \ k_d\,\max(0,\ n \cdot L) + E \qquad "
                          r"E \neq 0 \ \mathrm{even\ where}\ n \cdot L < 0$",
                  caption="Towards grazing light the shift is a full texel while N.L fades, so the relief dominates; past "
                          "the terminator emboss still adds it and lights bricks on the dark side. (It also ignores the "
                          "stretch of Ou, Ov: on the sphere its bumps come out several times too strong.)")
        self.set(surface="plane", camera="default", azimuth=AZIMUTH, elevation=35,
                 look_at=((0.3, 0.3, 0.25), (0.3, 0.3, 0.0), (0.0, 1.0, 0.0)))
        self.snap("shift", cpu(label="shift 1 texel"), cpu(label="shift 6 texels", emboss_shift=6.0),
                  cpu(label="Blinn", technique="blinn"),
                  formula=r"$(\Delta u, \Delta v) = \frac{k}{r}\,\frac{(l'_x, l'_y)}{\Vert (l'_x, l'_y) \Vert}$",
                  caption="The shift must stay near one texel: at several texels the difference no longer measures the "
                          "slope, and edges smear into wide double bands (close-up of the plane).")
