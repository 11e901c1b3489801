"""Lesson 3: the original normal N = Ou x Ov, and where it degenerates (slide "The Original Normal")."""

import numpy as np

from explorer.bump import angle_between
from explorer.lesson import Lesson, cpu, pixels, plot, right, vtk, wrong
from explorer.lighting import combine
from explorer.surfaces import make_surface
from explorer.vecmath import cross, norm


def normal_length(frame):
    """|N| = |Ou x Ov| at each pixel (not normalized)."""
    g = frame.context.geometry
    return norm(cross(g.ou, g.ov))


def tilt(frame):
    """Angle in degrees between the unbumped n and Blinn's N' at each pixel."""
    return angle_between(frame.context.geometry.n, frame.shading.normal)


def unnormalized_shade(frame):
    """The mistake: Lambert shading with the raw N = Ou x Ov instead of the unit normal."""
    ctx = frame.context
    g = ctx.geometry
    big_n = cross(g.ou, g.ov)
    diffuse = np.maximum(np.sum(big_n * ctx.light_dirs, axis=-1), 0.0)
    return combine(diffuse, 0.0, ctx.scene.material, ctx.scene.light)


def lengths(ax):
    """|Ou|, |Ov| and |N| along a meridian of the unit sphere."""
    v = np.linspace(0, 1, 401)
    uv = np.stack((np.full_like(v, 0.3), v), axis=-1)
    ou, ov = make_surface("sphere").tangents(uv)
    lat = np.degrees(np.pi * v - np.pi / 2)
    ax.plot(lat, norm(ou), color="#eb5550", label="|Ou| = 2 pi r cos(lat)")
    ax.plot(lat, norm(ov), color="#5fcd5f", label="|Ov| = pi r")
    ax.plot(lat, norm(cross(ou, ov)), color="#5a96ff", label="|N| = |Ou x Ov|")
    ax.set_xlabel("latitude (deg)")
    ax.set_xlim(-90, 90)
    ax.set_xticks([-90, -45, 0, 45, 90])
    ax.legend(loc="upper left")


class OriginalNormal(Lesson):
    name = "original-normal"
    title = "The original normal N = Ou x Ov, and the sphere's poles"
    slide = "The Original Normal"

    def story(self):
        self.set(surface="sphere", height="brick", technique="blinn", probe=(0.985, 0.78))
        self.snap("normal", vtk(panes="both", technique="none", amplitude=0.0),
                  formula=r"$N = O_u \times O_v, \quad n = N / \Vert N \Vert$",
                  caption="The normal is the cross product of the two tangents: perpendicular to the tangent plane, "
                          "pointing outwards. It is not a unit vector: its length is the area stretch of (u, v).")
        self.snap("length", plot(lengths), pixels(normal_length, label="|N| over the sphere", title="|N|", vmax=20),
                  pixels(normal_length, label="|N| over the torus", title="|N|", vmax=20, surface="torus"),
                  formula=r"$\Vert O_u \times O_v \Vert = 2\pi^2 r^2 \cos(\mathrm{lat})$",
                  caption="On the sphere |Ou| shrinks to 0 at the poles: every u meets at one point, so N = Ou x Ov "
                          "vanishes there and N/|N| is 0/0. The torus never degenerates.")
        self.set(camera="top")
        self.snap("pole", pixels(normal_length, label="|N|, looking down on the pole", title="|N|", vmax=20),
                  cpu(label="bump mapped"), pixels(tilt, label="tilt of N' away from n", title="deg", vmax=30),
                  key=True,
                  formula=r"$N' = N + D, \quad N \to 0 \ \mathrm{at\ the\ pole}$",
                  caption="Near the pole the texture is squeezed and N is tiny, so D dominates N' and the bumps grow "
                          "steep; at the pole itself n must come from the limit (the radial direction), not N/|N|.")
        self.set(camera="default", technique="none")
        self.snap("normalize", wrong(pixels(unnormalized_shade), "lit with N = Ou x Ov"),
                  right(cpu(), "lit with n = N / |N|"),
                  formula=r"$\max(0,\ n \cdot L), \quad n = N / \Vert N \Vert$",
                  caption="N carries the stretch of the parametrization, 2 pi^2 = 19.7 times a unit vector at the "
                          "equator: lit without normalizing, the sphere burns out and only the poles stay dark.")
