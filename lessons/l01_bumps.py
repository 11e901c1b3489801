"""Lesson 1: bumps are small deviations along the normal (slides "Basic Idea", "Surface Displacement")."""

import numpy as np

from explorer.heights import make_height
from explorer.lesson import Lesson, cpu, picture, plot
from explorer.texture import texel_centres


def profile(ax):
    """A slice through the sphere: the base circle X and X' = X + a B N, with a few normals."""
    u = np.linspace(0.0, 0.25, 600)
    b = make_height("brick").height(np.stack((u, np.full_like(u, 0.52)), axis=-1))
    phi = 2 * np.pi * u
    a = 0.08  # exaggerated to be seen at this scale
    ax.plot(np.cos(phi), np.sin(phi), color="#8a8f9a", label="X(u): base surface")
    ax.plot((1 + a * b) * np.cos(phi), (1 + a * b) * np.sin(phi), color="#f0b060", label="X' = X + a B N")
    for k in range(0, 600, 60):
        c, s = np.cos(phi[k]), np.sin(phi[k])
        ax.annotate("", xy=((1 + a * b[k]) * c, (1 + a * b[k]) * s), xytext=(c, s),
                    arrowprops=dict(arrowstyle="->", color="#5a96ff", lw=1.2))
    ax.set_aspect("equal")
    ax.set_xlim(-0.05, 1.15)
    ax.set_ylim(-0.05, 1.15)
    ax.set_title("slice through the sphere (bumps x7)")
    ax.legend(loc="lower left")


def height_map(w, h):
    """The brick height field B(u, v) as a gray image, row 0 at v = 1."""
    s = min(w, h)
    return make_height("brick").height(texel_centres(s, s))


class Bumps(Lesson):
    name = "bumps"
    title = "Bumps: small deviations along the normal"
    slide = "Basic Idea; Surface Displacement"

    def story(self):
        self.set(surface="sphere", height="brick", technique="none")
        nu, nv = self.scene.effective_tessellation
        du, dv = self.scene.effective_displace_tessellation
        self.snap("profile", plot(profile), cpu(label="the smooth base surface"),
                  formula=r"$X' = X + B(u,v)\,N$",
                  caption="A bumpy surface is a smooth base surface plus a small height B(u,v) "
                          "measured along the normal N.")
        self.snap("height", picture(height_map, label="B(u,v): a height map"),
                  cpu(technique="displacement", label="X' = X + B N, real triangles"),
                  formula=r"$B(u,v): [0,1]^2 \to \mathbb{R}, \quad X' = X + B\,N$",
                  caption="B(u,v) is an image over the texture coordinates (white = high). Displacing "
                          f"every vertex by B N needs a dense mesh: {2 * du * dv:,} triangles here.")
        self.snap("illusion", cpu(label="smooth: no bumps"), cpu(technique="displacement", label="real displacement"),
                  cpu(technique="blinn", label="bump mapping"), key=True,
                  formula=r"$\mathrm{bump\ mapping:\ keep\ } X \mathrm{,\ shade\ with\ } N' \approx N + D$",
                  caption="Bump mapping alters only the lighting, per fragment: the same look as the real "
                          f"displacement, with the {2 * nu * nv:,} triangles of the smooth sphere.")
        self.set(amplitude=0.06, azimuth=-20, elevation=20)
        self.snap("silhouette", cpu(technique="displacement", label="real displacement"),
                  cpu(technique="blinn", label="bump mapping"),
                  formula=r"$X' = X + B\,N \quad \mathrm{vs} \quad N' \approx N + D$",
                  caption="The illusion has limits: with tall bumps (a = 0.06) the displaced sphere has a ragged "
                          "outline and its relief hides parts of itself; the bump-mapped sphere stays perfectly round.")
