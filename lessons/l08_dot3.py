"""Lesson 8: Dot3 bump mapping in hardware: the tangent frame t, b, n and M; per-vertex light vectors,
their interpolation, and why L' must be renormalized (none, normalize, a normalization cube map).

Slides "Bump Mapping in Graphics Hardware", "Dot3 Bump Mapping", "Light Vector in Tangent Space".
"""

import numpy as np

from explorer.bump import sample_surface
from explorer.frame import TangentFrame
from explorer.heights import make_height
from explorer.lesson import Lesson, cpu, pixels, plot, right, table, vtk, wrong
from explorer.lighting import Light
from explorer.representations import tangent_normals
from explorer.surfaces import make_surface


def vec(v):
    return "(" + ", ".join(f"{float(x):+.3f}" for x in v) + ")"


def frame_numbers(scene, probe):
    """Rows of the numeric panel: t, b, n and M at the probe, the light before and after M, and N'.L'."""
    s = make_surface(scene.surface)
    uv = np.asarray(probe, dtype=np.float64)
    g = sample_surface(s, uv)
    f = TangentFrame.from_tangents(g.ou, g.ov, g.n)
    light = np.asarray(scene.light.direction_to(g.point))
    l_ts = f.tangent_from_world(light)
    n_ts = tangent_normals(s, make_height(scene.height, scene.k), scene.effective_amplitude, uv)
    return [
        f"probe (u, v) = ({probe[0]:.3f}, {probe[1]:.3f})",
        f"t = Ou/|Ou|, made \u22a5 n = {vec(f.t)}",
        f"b = n \u00d7 t              = {vec(f.b)}",
        f"n                      = {vec(f.n)}",
        "",
        f"M = [t; b; n] = [{' '.join(f'{x:+.3f}' for x in f.t)}]",
        f"                [{' '.join(f'{x:+.3f}' for x in f.b)}]",
        f"                [{' '.join(f'{x:+.3f}' for x in f.n)}]",
        "",
        f"L, world          = {vec(light)}",
        f"L' = M L, tangent = {vec(l_ts)}",
        f"N' from the map   = {vec(n_ts)}",
        f"N'.L' = {float(n_ts @ l_ts):.4f}  (same in any frame)",
    ]


def lerp_lengths(ax):
    """|lerp(L1, L2, s)| along an edge whose end vectors are unit and some angle apart."""
    s = np.linspace(0, 1, 201)
    for deg, colour in ((20, "#6ecd78"), (60, "#f0b060"), (100, "#eb5550"), (140, "#c080ff")):
        a = np.radians(deg)
        l1, l2 = np.array([1.0, 0.0]), np.array([np.cos(a), np.sin(a)])
        ax.plot(s, np.linalg.norm((1 - s)[:, None] * l1 + s[:, None] * l2, axis=1), color=colour,
                label=f"{deg} deg apart: min cos({deg // 2}) = {np.cos(a / 2):.2f}")
    ax.set_xlabel("along the edge, vertex 1 -> 2")
    ax.set_ylabel("|L'| (should be 1)")
    ax.set_ylim(0, 1.05)
    ax.legend(loc="lower center")


def light_length(frame):
    """|L'| at each pixel: the per-vertex tangent-space light vectors, interpolated, before any renormalization."""
    ctx = frame.context
    l_v, _ = ctx.vertex_light_tangent
    r = frame.raster
    return np.linalg.norm(ctx.mesh.interpolate(l_v, r.tri, r.bary), axis=1)


class Dot3(Lesson):
    name = "dot3"
    title = "Dot3: tangent frame, per-vertex light, renormalizing L'"
    slide = "Dot3 Bump Mapping"

    def story(self):
        self.set(surface="sphere", height="brick", technique="normal-map", probe=(0.985, 0.78))
        self.snap("frame", vtk(panes="scene"), table(frame_numbers(self.scene, self.probe)),
                  formula=r"$(l'_x, l'_y, l'_z) = M\,(l_x, l_y, l_z), \qquad M = [\,t;\ b;\ n\,]$",
                  caption="The normal map stores N' in each point's tangent frame: t along u, n the normal, b = n x t "
                          "(on the sphere Ou and Ov are already perpendicular: t, b, n point along the arrows Ou, Ov, N). "
                          "Dot3 moves the light into that frame with M and lights with N'.L' there.")
        self.set(surface="plane", camera="top", tessellation=(2, 2), light=Light("point", (0.3, 0.7, 0.12)))
        self.snap("interpolation", plot(lerp_lengths), pixels(light_length, label="|L'| over 8 big triangles",
                  title="|L'|", vmin=0.4, vmax=1.0),
                  formula=r"$L' = \mathrm{lerp}(L_{v_1}, L_{v_2}, L_{v_3}), \quad \Vert L' \Vert < 1$",
                  caption="The light vector is computed per vertex and interpolated by the rasterizer (as a vertex "
                          "colour). A blend of unit vectors is shorter than 1: here a point light close to a plane "
                          "of 8 triangles, so L changes a lot from vertex to vertex.")
        self.snap("renormalize", wrong(cpu(renorm="none"), "L' as interpolated"),
                  right(cpu(renorm="normalize"), "L' / |L'| per pixel"),
                  cpu(label="cube map, 4 x 4 per face", renorm="cube", cube_size=4),
                  cpu(label="cube map, 16 x 16", renorm="cube", cube_size=16), columns=4, key=True,
                  formula=r"$N' \cdot \frac{L'}{\Vert L' \Vert} \quad \mathrm{not} \quad N' \cdot L'$",
                  caption="Without renormalization the middle of each triangle goes dark and the highlight vanishes. "
                          "Fixed-function hardware renormalized with a cube map (texel d stores d/|d|): a coarse one "
                          "shows its texels as facets, a 16 x 16 one is close to exact.")
