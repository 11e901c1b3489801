"""Lesson 5: the new normal N' = N + D; the glyph of D, and what dropping the B dN terms costs.

Slides "The New Normal" and "Bump Mapping".
"""

import numpy as np

from explorer.bump import bump_vectors
from explorer.heights import make_height
from explorer.lesson import Lesson, cpu, equations, error, plot, right, vtk, wrong
from explorer.render.image import deg_text
from explorer.surfaces import make_surface
from explorer.vecmath import norm

DERIVATION = [
    r"$O'(u,v) = O + B\,n, \qquad n = N / \Vert N \Vert$",
    r"$O'_u = O_u + B_u\,n + B\,n_u \ \approx\ O_u + B_u\,n$",
    r"$O'_v = O_v + B_v\,n + B\,n_v \ \approx\ O_v + B_v\,n$",
    r"$N' = O'_u \times O'_v = O_u \times O_v + B_u\,(n \times O_v) - B_v\,(n \times O_u) + B_u B_v\,(n \times n)$",
    r"$\quad\ = N + D, \qquad D = B_u\,(n \times O_v) - B_v\,(n \times O_u)$",
]


def sphere_errors(amplitude, mistake=False, n=257):
    """Angle between the approximate and the exact displaced normal over the sphere, weighted by area: (mean, max)."""
    s, hgt = make_surface("sphere"), make_height("brick")
    t = (np.arange(n) + 0.5) / n
    uv = np.stack(np.meshgrid(t, t), axis=-1)
    bv = bump_vectors(s, hgt, amplitude, uv, mistake=mistake)
    err = bv.error_deg
    w = norm(bv.geometry.normal)
    return float(np.sum(err * w) / np.sum(w)), float(err.max())


def error_vs_amplitude(ax):
    amps = np.geomspace(0.002, 0.2, 9)
    errs = np.array([sphere_errors(a, n=129) for a in amps])
    ax.loglog(amps, errs[:, 0], "o-", color="#f0b060", label="mean")
    ax.loglog(amps, errs[:, 1], "s-", color="#eb5550", label="max")
    ax.loglog(amps, errs[0, 0] * amps / amps[0], ":", color="#9aa0aa", label="~ a")
    ax.loglog(amps, errs[0, 0] * (amps / amps[0]) ** 2, "--", color="#e0e0e0", label="~ a^2")
    ax.set_xlabel("amplitude a (radius 1)")
    ax.set_ylabel("error (deg)")
    ax.set_title("error of Blinn's N'")
    ax.legend(loc="upper left")


class NewNormal(Lesson):
    name = "new-normal"
    title = "The new normal N' = N + D"
    slide = "The New Normal; Bump Mapping"

    def story(self):
        self.set(surface="sphere", height="brick", technique="blinn", amplitude=0.03, probe=(0.769, 0.63))
        self.snap("glyphs", vtk(panes="both", side=True),
                  formula=r"$N' = N + D, \quad D = a\,[B_u\,(n \times O_v) - B_v\,(n \times O_u)], \quad "
                          r"n = N / \Vert N \Vert$",
                  caption="At the probe on a brick's edge: D (yellow) lies in the tangent plane, drawn from the tip of "
                          "N = Ou x Ov; N' = N + D (magenta) leans away from the rising height. D uses the unit n, "
                          "because the height displaces along n (O' = O + a B n): the lecture's 'N = N / |N|'.")
        self.snap("derivation", equations(DERIVATION), vtk(panes="scene"),
                  formula=r"$\mathrm{if\ } B \mathrm{\ is\ small:\ drop\ } B\,n_u,\ B\,n_v$",
                  caption="Differentiate the displaced surface, drop the two terms that carry B itself (the bending "
                          "of n), and the cross product leaves N plus the offset D; the n x n term is zero.")
        a = 0.012
        self.set(amplitude=a)
        self.snap("dropped-terms", error(label=f"a = {a:g}", vmax=2.0), error(label=f"a = {4 * a:g}", amplitude=4 * a,
                  vmax=2.0), plot(error_vs_amplitude),
                  formula=r"$N'_{\mathrm{exact}} = (O_u + B_u n + B n_u) \times (O_v + B_v n + B n_v)$",
                  caption="What the approximation costs: the angle between Blinn's N' and the exact normal. On the "
                          "sphere n_u = Ou / r, so the dropped a B n_u only stretch the tangents by (1 + a B / r): the "
                          "error grows as a^2, and it is zero on the plane, where n_u = n_v = 0.")
        m_mean, m_max = sphere_errors(a, mistake=True)
        b_mean, b_max = sphere_errors(a)
        self.snap("mistake", wrong(cpu(mistake=True), "unit n + D"), right(cpu(), "N + D, N = Ou x Ov"), key=True,
                  formula=r"$N' = (O_u \times O_v) + D \quad \mathrm{not} \quad \frac{N}{\Vert N \Vert} + D$",
                  caption=f"The classic mistake: adding D to the unit normal. D carries the length of the tangents, so "
                          f"the bumps come out up to 20x too strong: {m_mean:.1f} deg of error on average, against "
                          f"{b_mean:.3f} deg for Blinn's N'.")
        self.snap("mistake-error", wrong(error(mistake=True, vmax=30.0, top=m_max), "unit n + D"),
                  right(error(vmax=30.0, top=b_max), "N + D"),
                  formula=r"$\Vert O_u \times O_v \Vert = 2\pi^2 r^2 \cos(\mathrm{lat}) \neq 1$",
                  caption=f"Angle to the exact normal on one scale (0 to 30 deg), over the sphere (257 x 257 samples, "
                          f"by area): mean {deg_text(m_mean)}, max {deg_text(m_max)} deg for unit n + D; mean "
                          f"{deg_text(b_mean)}, max {deg_text(b_max)} deg for N + D. On the unit plane |Ou x Ov| = 1 "
                          "and the two agree.")
