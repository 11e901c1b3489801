"""Lesson 2: surface parametrization and the tangents Ou, Ov, analytic against central differences.

Slides "Surface Parameterization" and "The Original Normal".
"""

import numpy as np

from explorer.lesson import Lesson, error, pixels, plot, vtk
from explorer.surfaces import central_tangents, make_surface


def uv_colours(frame):
    """(u, v) of each pixel as a colour: red grows with u, green with v; a grid every 1/8."""
    uv = frame.raster.uv
    lines = np.any(np.abs(uv * 8 - np.rint(uv * 8)) < 0.04, axis=1)
    rgb = np.stack((uv[:, 0], uv[:, 1], np.full(len(uv), 0.35)), axis=1)
    return np.where(lines[:, None], 1.0, rgb)


def cd_error(ax):
    """Relative error of the central-difference Ou against the analytic one, as the step h shrinks."""
    h = np.logspace(-9, -0.7, 60)
    for name, colour in (("sphere", "#f0b060"), ("torus", "#5a96ff")):
        s = make_surface(name)
        uv = np.array([0.13, 0.37])
        exact = s.tangents(uv)[0]
        err = [np.linalg.norm(central_tangents(s, uv, hh)[0] - exact) / np.linalg.norm(exact) for hh in h]
        ax.loglog(h, err, color=colour, label=f"{name}: |Ou(h) - Ou| / |Ou|")
    ax.loglog(h, (2 * np.pi * h) ** 2 / 6, "--", color="#9aa0aa", label="(2 pi h)^2 / 6: order 2")
    ax.loglog(h, 1.1e-16 / h, ":", color="#9aa0aa", label="eps / h: round-off")
    ax.axvline(1 / 512, color="#6ecd78", lw=1)
    ax.text(1 / 512 * 1.3, 1e-12, "h = 1 texel\nof a 512 map", color="#6ecd78")
    ax.set_xlabel("step h (in u)")
    ax.set_ylabel("relative error")
    ax.set_ylim(1e-17, 1)
    ax.legend(loc="upper left")


class Parametrization(Lesson):
    name = "parametrization"
    title = "Parametrization and the tangents Ou, Ov"
    slide = "Surface Parameterization; The Original Normal"

    def story(self):
        self.set(surface="sphere", height="brick", technique="blinn", probe=(0.86, 0.62))
        self.snap("uv", pixels(uv_colours, label="sphere: (u, v) as red, green"),
                  pixels(uv_colours, label="torus", surface="torus"),
                  pixels(uv_colours, label="plane", surface="plane"),
                  formula=r"$(x,y,z) = O(u,v), \quad (u,v) \in [0,1]^2$",
                  caption="Every surface point has coordinates (u, v): red grows with u, green with v, white lines "
                          "every 1/8. The same (u, v) are the texture coordinates where B(u, v) is looked up.")
        self.snap("tangents", vtk(panes="both", side=True),
                  formula=r"$O_u = \partial O / \partial u, \quad O_v = \partial O / \partial v$",
                  caption="At the probe, Ou (red) and Ov (green) span the tangent plane. On the sphere u is the "
                          "longitude and v the latitude: |Ou| = 2 pi r cos(lat), |Ov| = pi r.")
        self.snap("central-differences", plot(cd_error),
                  formula=r"$O_u \approx \frac{O(u+h,v) - O(u-h,v)}{2h}$",
                  caption="Central differences lose to the analytic tangent by h^2/6 times the third derivative, "
                          "until round-off (eps/h) takes over below h ~ 1e-5. The lecture's step of one texel is "
                          "already accurate to 2.5e-5.")
        self.snap("step-size", error(label="analytic Ou, Ov", vmax=3.0),
                  error(label="central, h = 0.05", tangent_step=0.05, vmax=3.0),
                  error(label="central, h = 0.2", tangent_step=0.2, vmax=3.0), key=True,
                  formula=r"$|O_u(h)| = |O_u| \, \frac{\sin 2\pi h}{2\pi h}$",
                  caption="On the sphere a large step keeps the tangents' directions but shortens them, and Blinn's "
                          "N' = Ou x Ov + D then weighs the bumps wrongly: angle error in degrees, one colour scale.")
