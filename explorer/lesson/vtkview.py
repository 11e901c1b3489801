"""A small off-screen VTK (PyVista) view for lessons, used while the app provides none.

Same call as the app's ``explorer.app.snapshot``::

    snapshot(scene, probe_uv=(u, v), window_size=(w, h), panes="both" | "scene" | "image", caption=None)

returns (h, w, 3) uint8: on the left the 3D scene, on the right the CPU image
("both"), or either alone. The 3D scene is the surface (truly displaced for
``technique="displacement"``) wearing a texture of Blinn's shading baked at texel
centres by the numpy core (so VTK's lighting is off on it and the colours are exactly
the core's), plus the lecture's glyphs at the probe: Ou and Ov (directions), N,
D drawn from the tip of N, N' = N + D, and the light L. N, D and N' share one
scale (N drawn with length ell, D with ell |D|/|N|), so the glyphs close the triangle
of the slide "Bump Mapping" exactly.
"""

from __future__ import annotations

import os

import numpy as np

from ..bump import bump_vectors, perturb_mistake
from ..heights import make_height, texel_centres
from ..lighting import combine, diffuse_specular, half_vector
from ..render.context import scene_camera
from ..render.mesh import tessellate, tessellate_displaced
from ..scene import Scene
from ..surfaces import make_surface
from ..vecmath import normalize, norm

COLOURS = {"Ou": (235, 85, 80), "Ov": (95, 205, 95), "N": (90, 150, 255), "D": (250, 205, 60),
           "N'": (245, 120, 245), "L": (240, 240, 240)}
_renderer = None


def _pyvista():
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    pv.global_theme.multi_samples = 0
    return pv


def baked_shading(scene: Scene, tw: int, th: int) -> np.ndarray:
    """(th, tw, 3) uint8: the shading at texel centres (row 0 at v = 1), Blinn's N' (or the scene's mistake / none / exact)."""
    surface = make_surface(scene.surface)
    uv = texel_centres(tw, th)
    bv = bump_vectors(surface, make_height(scene.height, scene.k), scene.effective_amplitude, uv)
    g = bv.geometry
    if scene.technique == "none":
        n = g.n
    elif scene.technique == "displacement":
        n = normalize(bv.n_exact, fallback=g.n)
    elif scene.mistake:
        n = normalize(perturb_mistake(g.ou, g.ov, g.n, bv.bu, bv.bv, bv.amplitude), fallback=g.n)
    else:
        n = normalize(bv.n_blinn, fallback=g.n)
    points = bv.displaced if scene.technique == "displacement" else g.point
    l = scene.light.direction_to(points)
    h = half_vector(l, scene_camera(scene).view_vectors(points))
    d, s = diffuse_specular(n, l, h, scene.material.shininess)
    rgb = combine(d, s, scene.material, scene.light)
    return np.rint(rgb * 255).astype(np.uint8)


def glyphs(scene: Scene, probe) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Start and vector of each glyph at the probe, world space, on one scale (see the module docstring)."""
    surface = make_surface(scene.surface)
    uv = np.asarray(probe, dtype=np.float64)
    bv = bump_vectors(surface, make_height(scene.height, scene.k), scene.effective_amplitude, uv)
    g = bv.geometry
    ell = 0.5 * (0.6 if scene.surface == "plane" else surface.scale)
    o = g.point
    big_n = norm(g.normal)
    if big_n > 1e-9:
        d = bv.d / big_n * ell
    else:  # degenerate point (a pole): N vanishes, draw N' by direction
        d = normalize(bv.n_blinn, fallback=g.n) * ell - g.n * ell
    n = g.n * ell
    out = {
        "Ou": (o, normalize(g.ou, fallback=np.array([1.0, 0, 0])) * ell * 0.8),
        "Ov": (o, normalize(g.ov, fallback=np.array([0, 1.0, 0])) * ell * 0.8),
        "N": (o, n),
        "D": (o + n, d),
        "N'": (o, n + d),
        "L": (o, np.asarray(scene.light.direction_to(o)) * ell * 0.9),
    }
    return out


def _mesh(pv, scene: Scene):
    surface = make_surface(scene.surface)
    nu, nv = (96, 96) if scene.surface == "plane" else (192, 96)
    if scene.technique == "displacement":
        m = tessellate_displaced(surface, make_height(scene.height, scene.k), scene.effective_amplitude,
                                 *scene.effective_displace_tessellation)
    else:
        m = tessellate(surface, nu, nv)
    faces = np.hstack((np.full((len(m.faces), 1), 3), m.faces)).ravel()
    poly = pv.PolyData(np.asarray(m.positions, dtype=np.float64), faces)
    poly.active_texture_coordinates = np.asarray(m.uv, dtype=np.float64)
    return poly


def scene_view(scene: Scene, probe, w: int, h: int) -> np.ndarray:
    """The 3D pane alone, (h, w, 3) uint8."""
    pv = _pyvista()
    cam = scene_camera(scene)
    p = pv.Plotter(off_screen=True, window_size=(int(w), int(h)))
    try:
        p.set_background((0.11, 0.12, 0.15))
        tw, th = (512, 512) if scene.surface == "plane" else (1024, 512)
        tex = pv.Texture(baked_shading(scene, tw, th))
        p.add_mesh(_mesh(pv, scene), texture=tex, lighting=False, show_scalar_bar=False)
        if probe is not None:
            labels, tips = [], []
            for name, (start, vec) in glyphs(scene, probe).items():
                length = float(np.linalg.norm(vec))
                if length < 1e-6:
                    continue
                arrow = pv.Arrow(start=start, direction=vec, scale=length, tip_length=0.22, tip_radius=0.07,
                                 shaft_radius=0.025)
                p.add_mesh(arrow, color=np.array(COLOURS[name]) / 255, smooth_shading=True)
                labels.append(name)
                tips.append(start + vec * 1.08)
            p.add_point_labels(np.array(tips), labels, font_size=max(10, int(h / 26)), text_color="white",
                               shape=None, show_points=False, always_visible=True, bold=True)
        c = p.camera
        c.position, c.focal_point, c.up = cam.eye, cam.target, cam.up
        if cam.orthographic:
            c.parallel_projection = True
            c.parallel_scale = cam.ortho_height / 2
        else:
            c.view_angle = cam.fov_deg
        img = p.screenshot(return_img=True)
    finally:
        p.close()
    return np.asarray(img)[..., :3]


def snapshot(scene: Scene, probe_uv=(0.3, 0.62), window_size=(800, 400), panes: str = "both", caption=None) -> np.ndarray:
    """The lesson's VTK snapshot (see the module docstring); ``caption`` is accepted and ignored."""
    global _renderer
    w, h = (int(x) for x in window_size)
    if panes == "scene":
        return scene_view(scene, probe_uv, w, h)
    from ..render import Renderer

    _renderer = _renderer or Renderer()
    if panes == "image":
        return _renderer.render(scene.replace(size=(w, h))).to_uint8()
    if panes != "both":
        raise ValueError(f"panes must be both, scene or image, got {panes!r}")
    half = w // 2
    left = scene_view(scene, probe_uv, half, h)
    right = _renderer.render(scene.replace(size=(w - half, h))).to_uint8()
    return np.concatenate((left, right), axis=1)
