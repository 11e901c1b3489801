"""The CPU renderer: closed forms, cross-technique equalities, Dot3 renormalization, caching."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from explorer.bump import perturb_blinn
from explorer.heights import Waves
from explorer.lighting import Light, Material, combine
from explorer.render import Renderer
from explorer.render.camera import Camera
from explorer.render.techniques import TECHNIQUES
from explorer.render.techniques.normal_map import cube_map_normalize
from explorer.render.mesh import load_mesh, tessellate
from explorer.render.raster import rasterize
from explorer.scene import TECHNIQUE_NAMES, Scene
from explorer.surfaces import Plane, Sphere
from explorer.vecmath import dot, normalize

LAMBERT = Material(ambient=0.0, diffuse=1.0, specular=0.0, albedo=(1.0, 1.0, 1.0))
PLANE_TOP = Scene(surface="plane", camera="top", height="waves", k=4, amplitude=0.02, material=LAMBERT,
                  size=(96, 96), light=Light.from_angles(30.0, 40.0))


@pytest.fixture(scope="module")
def renderer():
    return Renderer()


def test_plane_top_view_blinn_equals_closed_form(renderer):
    """Plane from +z, orthographic, waves, Lambert only: the image is max(0, N'.L) in closed form."""
    frame = renderer.render(PLANE_TOP.replace(technique="blinn"))
    assert frame.mask.all(), "the top view must show exactly the unit square"
    h, w = frame.mask.shape
    # Pixel centres of the top view are texel centres of a W x H image of the square (row 0 at v = 1).
    u = (np.arange(w) + 0.5) / w
    v = 1.0 - (np.arange(h) + 0.5) / h
    uu, vv = np.meshgrid(u, v)
    uv = np.stack((uu, vv), -1)
    bu, bv = Waves(4).gradient(uv)
    a = PLANE_TOP.amplitude
    n_prime = normalize(np.stack((-a * bu, -a * bv, np.ones_like(bu)), -1))  # exact on the plane
    l = normalize(np.asarray(PLANE_TOP.light.vector))
    expected = np.maximum(0.0, dot(n_prime, l))
    assert np.abs(frame.rgb[..., 0] - expected).max() < 1e-6
    assert np.abs(frame.rgb[..., 1] - expected).max() < 1e-6


BELOW = Camera(eye=(0.5, 0.5, -3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), orthographic=True, ortho_height=1.0)


def test_the_plane_seen_from_below_is_lit_by_its_flipped_normal(renderer):
    """From -z every pixel sees the back of its triangle: it is lit as VTK lights it, by -N' (Blinn's N'
    at the pixel's (u, v), in closed form): dark under a light above, bumps as dents under a light below."""
    from explorer.render.context import facing_of

    for elevation, lit in ((40.0, False), (-40.0, True)):
        s = PLANE_TOP.replace(technique="blinn", look_at=(BELOW.eye, BELOW.target, BELOW.up), ortho_height=1.0,
                              light=Light.from_angles(30.0, elevation))
        frame = renderer.render(s)
        r = frame.raster
        assert frame.mask.all() and np.array_equal(facing_of(r, BELOW), np.full(len(r.index), -1, np.int8))
        bu, bv = Waves(4).gradient(r.uv)
        a = s.amplitude
        n_prime = normalize(np.stack((-a * bu, -a * bv, np.ones_like(bu)), -1))
        expected = np.maximum(0.0, dot(-n_prime, normalize(np.asarray(s.light.vector))))
        got = frame.rgb.reshape(-1, 3)[r.index, 0]
        assert np.abs(got - expected).max() < 1e-6
        assert (got.mean() > 0.3) == lit and (got.max() == 0.0) != lit


def test_only_pixels_that_see_a_back_are_flipped(renderer):
    """A closed surface from outside sees fronts only (nothing computed); the open cylinder shows its
    inside through the top (backs there, fronts on its outer wall); the compiled signs are numpy's."""
    from explorer.render.context import facing_of, facing_reference, scene_camera

    for surface, back in (("sphere", (0.0, 0.0)), ("torus", (0.0, 0.0)), ("cylinder", (0.05, 0.6)),
                          ("plane", (0.0, 0.0))):
        scene = Scene(surface=surface, camera="default" if surface != "cylinder" else "top", size=(64, 64))
        r = renderer.render(scene).raster
        ref = facing_reference(r, scene_camera(scene))
        assert back[0] <= (ref < 0).mean() <= back[1], surface
        fast = facing_of(r, scene_camera(scene))
        assert (fast is None) == (not (ref < 0).any()) and (fast is None or np.array_equal(fast, ref))


def _diff(f1, f2):
    m = f1.mask & f2.mask
    return np.abs(f1.rgb - f2.rgb)[m]


@pytest.mark.parametrize("surface", ["plane", "sphere", "torus", "cylinder"])
@pytest.mark.parametrize("camera", ["default", "top", "front"])
def test_every_camera_preset_shows_the_surface(renderer, surface, camera):
    """No preset looks at a surface edge-on (the open cylinder seen along its axis was an empty picture):
    each covers at least a tenth of the image, lit and in view, in the CPU image and so in the 3D view."""
    frame = renderer.render(Scene(surface=surface, camera=camera, size=(64, 64)))
    covered = frame.raster.mask.mean()
    assert 0.1 <= covered < 1.0 or (surface == "plane" and camera == "top"), covered  # the plane's top: all of it
    assert frame.raster.mask.any() and np.isfinite(frame.rgb).all()


def test_offset_map_equals_blinn_on_image_heights(renderer):
    scene = PLANE_TOP.replace(height="brick", amplitude=0.004)
    blinn = renderer.render(scene.replace(technique="blinn"))
    offset = renderer.render(scene.replace(technique="offset-map"))
    # Central differences of a bilinear map at +-1 texel are the bilinear map of central differences.
    assert _diff(blinn, offset).max() < 1e-6


def test_offset_map_equals_blinn_on_procedural_heights_up_to_interpolation(renderer):
    blinn = renderer.render(PLANE_TOP.replace(technique="blinn"))
    errs = [_diff(blinn, renderer.render(PLANE_TOP.replace(technique="offset-map", map_size=n))).max() for n in (64, 256)]
    assert errs[1] < 2e-3 and errs[1] < errs[0] / 4, errs  # bilinear: error falls ~ 1/n^2


@pytest.mark.parametrize("surface", ["plane", "sphere"])
def test_normal_map_float_within_1e3_of_blinn(renderer, surface):
    scene = PLANE_TOP if surface == "plane" else Scene(surface="sphere", height="waves", k=4, amplitude=0.01,
                                                       material=LAMBERT, size=(96, 96))
    blinn = renderer.render(scene.replace(technique="blinn"))
    nm = renderer.render(scene.replace(technique="normal-map"))
    tol = 1e-3 if surface == "plane" else 1e-2  # on the sphere the per-vertex light of Dot3 differs slightly
    assert _diff(blinn, nm).max() < tol


def test_normal_map_8bit_within_4_over_255_of_blinn(renderer):
    blinn = renderer.render(PLANE_TOP.replace(technique="blinn"))
    nm8 = renderer.render(PLANE_TOP.replace(technique="normal-map", normal_bits=8))
    assert _diff(blinn, nm8).max() < 4 / 255
    assert _diff(blinn, nm8).max() > 1e-4  # quantization is visible in the numbers


def test_rotation_map_equals_normal_map(renderer):
    rot = renderer.render(PLANE_TOP.replace(technique="rotation"))
    nm = renderer.render(PLANE_TOP.replace(technique="normal-map"))
    assert _diff(rot, nm).max() < 1e-3


def test_wrong_green_channel_flips_the_v_slopes(renderer):
    good = renderer.render(PLANE_TOP.replace(technique="normal-map"))
    bad = renderer.render(PLANE_TOP.replace(technique="normal-map", green="directx"))
    assert _diff(good, bad).max() > 0.1
    # Decoding with the wrong green equals the right decode with the light mirrored in y... and Bv negated:
    n_good, n_bad = good.shading.normal, bad.shading.normal
    assert np.allclose(n_good[:, 1], -n_bad[:, 1], atol=1e-9) and np.allclose(n_good[:, [0, 2]], n_bad[:, [0, 2]], atol=1e-9)


def test_emboss_is_first_order_blinn_at_small_amplitude(renderer):
    """(emboss - none) ~ (blinn - none) = (N+D).L - N.L, to first order in a, up to the forward difference."""
    rel = []
    for a in (4e-3, 1e-3, 2.5e-4):
        s = PLANE_TOP.replace(amplitude=a)
        none = renderer.render(s.replace(technique="none"))
        d_blinn = renderer.render(s.replace(technique="blinn")).rgb - none.rgb
        d_emboss = renderer.render(s.replace(technique="emboss")).rgb - none.rgb
        rel.append(np.abs(d_emboss - d_blinn).max() / np.abs(d_blinn).max())
    assert rel[-1] < 0.06, rel  # the 1-texel forward difference of a 512 map: ~ pi k / 512 = 2.5%
    assert rel[-1] <= rel[0], rel


def test_emboss_with_light_along_n_is_defined_and_flat(renderer):
    s = PLANE_TOP.replace(technique="emboss", light=Light("directional", (0.0, 0.0, 1.0)))
    f = renderer.render(s)
    assert np.all(np.isfinite(f.rgb))
    none = renderer.render(s.replace(technique="none"))
    assert np.abs(f.rgb - none.rgb).max() < 1e-12  # no shift: the bumps vanish


@pytest.mark.parametrize("technique", TECHNIQUE_NAMES)
@pytest.mark.parametrize("where", ["plane-top", "sphere"])
def test_zero_amplitude_makes_every_technique_equal_none(renderer, technique, where):
    s = PLANE_TOP.replace(height="brick", material=Material()) if where == "plane-top" else Scene(size=(64, 64))
    s = s.replace(amplitude=0.0)
    none = renderer.render(s.replace(technique="none"))
    f = renderer.render(s.replace(technique=technique))
    tol = 1e-6
    if technique == "displacement":
        tol = 2e-2  # interpolated vertex normals of the tessellation
    elif technique == "normal-map" and where == "sphere":
        tol = 2e-3  # Dot3 interpolates L and H from the vertices; exact where they are constant (plane, top)
    d = _diff(none, f)
    assert d.size > 0.9 * 3 * none.mask.sum()
    assert np.percentile(d, 99) < tol


@pytest.mark.parametrize("technique", [t for t, tech in TECHNIQUES.items() if tech.fast is not None])
@pytest.mark.parametrize("variant", ["default", "point+cube+mistake+8bit", "float32+renorm-none", "waves+cylinder+shift3+8bit-directx",
                                     "mesh", "under-the-plane"])
def test_fused_kernels_equal_the_numpy_reference(renderer, technique, variant):
    s = Scene(technique=technique, size=(72, 64))
    if variant == "point+cube+mistake+8bit":
        s = s.replace(light=Light("point", (2.0, -2.0, 2.0)), renorm="cube", mistake=True, vertex_8bit=True)
    elif variant == "float32+renorm-none":
        s = s.replace(float32=True, renorm="none")
    elif variant == "waves+cylinder+shift3+8bit-directx":
        s = s.replace(surface="cylinder", height="waves", emboss_shift=3.0, normal_bits=8, green="directx")
    elif variant == "mesh":
        s = s.replace(surface="mesh", mesh_path="assets/pebble.obj", height="gravel")
    elif variant == "under-the-plane":  # every pixel sees a back: lit by -N' (the cylinder's top shows some)
        s = s.replace(surface="plane", look_at=((0.3, -0.6, -1.2), (0.5, 0.5, 0.0), (0, 0, 1)),
                      light=Light.from_angles(-50.0, -30.0))
    f = renderer.render(s)
    sh = f.shading  # numpy path, computed on demand
    ref = combine(sh.diffuse, sh.specular, s.material, s.light, sh.extra)
    assert np.abs(f.rgb[f.mask] - ref).max() < 2e-6


@pytest.mark.parametrize("scale", [1.0, 1e-90, 1e-120, 1e-149, 1e-153, 1e-160, 1e95, 1e120, 1e300])
def test_the_kernels_unit_vector_is_numpys_normalize_bit_for_bit(scale):
    """kernels.unit takes one square root where |v|^2 is representable and scales by the largest
    component first elsewhere (tiny and huge vectors), with vecmath's threshold and fallback: on
    every path it gives the core's normalize, bit for bit."""
    from explorer.render.fast import kernels
    from explorer.vecmath import tiny_for

    rng = np.random.default_rng(3)
    for v in rng.normal(size=(200, 3)) * scale:
        got = np.array(kernels.unit(*v, 0.0, 0.0, 1.0))
        np.testing.assert_array_equal(got, normalize(v))
    t = tiny_for(np.float64)
    for v in ((t, 0.0, 0.0), (0.0, -t, t / 2), (0.0, 0.0, 0.0)):  # no direction: the fallback, in both
        assert kernels.unit(*v, 0.3, 0.4, 0.5) == (0.3, 0.4, 0.5)
        np.testing.assert_array_equal(normalize(v, fallback=(0.3, 0.4, 0.5)), (0.3, 0.4, 0.5))
    assert kernels.unit(2 * t, 0.0, 0.0, 0.3, 0.4, 0.5) == (1.0, 0.0, 0.0) == tuple(normalize((2 * t, 0.0, 0.0)))


def _big_triangle_dot3(renorm, cube_size=16):
    # Two triangles over the whole plane, a light close to it: the interpolated L' is far from unit length.
    scene = PLANE_TOP.replace(height="constant", technique="normal-map", tessellation=(1, 1), renorm=renorm,
                              cube_size=cube_size, light=Light("point", (0.5, 0.5, 0.25)))
    return Renderer().render(scene)


def test_dot3_without_renormalization_darkens_the_middle_of_large_triangles():
    exact = _big_triangle_dot3("normalize")
    raw = _big_triangle_dot3("none")
    # Exact N.L with a point light at height 0.25 over the centre: 1 there.
    c = exact.rgb.shape[0] // 2
    assert exact.rgb[c, c, 0] > 0.99
    assert raw.rgb[c, c, 0] < 0.9 * exact.rgb[c, c, 0]
    assert np.all(raw.rgb[..., 0] <= exact.rgb[..., 0] + 1e-6)  # |lerp of unit vectors| <= 1


def test_cube_map_error_falls_with_its_size():
    exact = _big_triangle_dot3("normalize")
    errs = [np.abs(_big_triangle_dot3("cube", c).rgb - exact.rgb).mean() for c in (4, 16, 64)]
    assert errs[0] > errs[1] > errs[2], errs
    assert errs[2] < 0.01


def test_cube_map_normalize_directly():
    rng = np.random.default_rng(1)
    v = rng.normal(size=(2000, 3))
    for size, bound in ((8, 0.2), (64, 0.025)):
        c = cube_map_normalize(v, size)
        assert np.allclose(np.linalg.norm(c, axis=1), 1.0)
        ang = np.arccos(np.clip(dot(c, normalize(v)), -1, 1))
        assert ang.max() < bound  # about half a texel's angle
    assert np.allclose(cube_map_normalize(np.zeros(3), 8), (0, 0, 1))


def test_rasterizer_covers_the_unit_square_exactly():
    mesh = tessellate(Plane(), 3, 5)
    cam = Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), orthographic=True, ortho_height=1.0)
    r = rasterize(mesh, cam, 40, 40)
    assert r.mask.all()
    # Interpolated uv of each pixel centre is the pixel's own position: affine on the plane.
    u = (np.arange(40) + 0.5) / 40
    assert np.allclose(r.scatter(r.uv[:, 0])[0], u, atol=1e-12)
    assert np.allclose(r.scatter(r.uv[:, 1])[:, 0], 1 - u, atol=1e-12)


def test_perspective_barycentrics_are_perspective_correct():
    """uv interpolated on a perspective view of the sphere lands on the surface point the pixel sees."""
    s = Scene(surface="sphere", size=(64, 64), tessellation=(192, 96))
    ctx = Renderer().context(s)
    r = ctx.raster
    p_interp = r.mesh.interpolate(r.mesh.positions, r.tri, r.bary)
    p_uv = Sphere().point(r.uv)
    assert np.abs(p_interp - p_uv).max() < 2e-3  # chord error of the tessellation only


def test_moving_the_light_does_not_rerasterize_or_recompute_geometry():
    r = Renderer()
    s = Scene(size=(64, 64))
    r.render(s)
    before = dict(r.memo.computed)
    for az in (0, 40, 80):
        r.render(s.replace(light=Light.from_angles(az, 20)))
    r.render(s.replace(amplitude=0.02))
    r.render(s.replace(material=Material(shininess=20)))
    after = dict(r.memo.computed)
    for name in ("raster", "geometry", "gradient", "blinn", "mesh", "height"):
        assert after.get(name) == before.get(name), name


def test_changing_the_camera_rerasterizes_but_keeps_the_height():
    r = Renderer()
    s = Scene(size=(64, 64))
    r.render(s)
    r.render(s.replace(camera="front"))
    assert r.memo.computed["raster"] == 2 and r.memo.computed["height"] == 1 and r.memo.computed["mesh"] == 1


def test_hidden_error_map_computes_no_reference():
    r = Renderer()
    r.render(Scene(size=(48, 48)))
    assert r.memo.computed["exact_normal"] == 0


def test_mesh_tangents_from_uv_differences_match_the_analytic_ones(tmp_path):
    """Export a tessellated torus as OBJ, load it back: per-vertex Ou, Ov from edges and uv agree with the analytic ones."""
    from explorer.render.mesh import export_mesh
    from explorer.surfaces import Torus

    errs = []
    for n in (32, 64):
        path = tmp_path / f"torus{n}.obj"
        export_mesh(tessellate(Torus(), 2 * n, n), path)
        mesh = load_mesh(path)
        assert mesh.uv.shape == (len(mesh.positions), 2) and len(mesh.faces) == 4 * n * n
        ou, ov = Torus().tangents(mesh.uv)
        inner = (mesh.uv[:, 0] > 0) & (mesh.uv[:, 0] < 1) & (mesh.uv[:, 1] > 0) & (mesh.uv[:, 1] < 1)  # off the seams
        rel = np.linalg.norm(mesh.ou - ou, axis=1) / np.linalg.norm(ou, axis=1)
        errs.append(np.median(rel[inner]))
        assert np.mean(dot(np.cross(mesh.ou, mesh.ov), mesh.normals) > 0) > 0.99  # consistent orientation
    assert errs[1] < 0.01 and errs[1] < errs[0] / 2.5, errs  # second order, like a central difference


def test_an_objs_own_vertex_normals_are_the_meshs_normals(tmp_path):
    """A file's vn lines are read (unit), not replaced by normals trimesh computes from the faces."""
    lines = ["v 0 0 0", "v 1 0 0", "v 0 1 0", "v 1 1 0", "vt 0 0", "vt 1 0", "vt 0 1", "vt 1 1"]
    tilted = [(0.0, 0.6, 0.8), (0.6, 0.0, 0.8), (0.0, -1.2, 1.6), (-0.6, 0.0, 0.8)]  # one of them not unit
    lines += [f"vn {x} {y} {z}" for x, y, z in tilted]
    lines += ["f 1/1/1 2/2/2 4/4/4", "f 1/1/1 4/4/4 3/3/3"]
    path = tmp_path / "tilted.obj"
    path.write_text("\n".join(lines) + "\n")
    mesh = load_mesh(path)
    want = {tuple(np.round(p, 6)): np.asarray(n) / np.linalg.norm(n) for p, n in
            zip([(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0)], tilted)}
    for p, n in zip(mesh.positions, mesh.normals):
        np.testing.assert_allclose(n, want[tuple(np.round(p, 6))], atol=1e-12)  # the plane's own normal is +z


def test_pebble_asset_loads():
    from pathlib import Path

    mesh = load_mesh(Path(__file__).parent.parent / "assets" / "pebble.obj")
    assert len(mesh.faces) > 1000 and np.all(np.isfinite(mesh.ou)) and np.all(np.isfinite(mesh.ov))


@pytest.mark.parametrize("technique", ["blinn", "normal-map", "rotation", "emboss", "displacement"])
def test_mesh_renders_every_bump_technique(technique):
    from pathlib import Path

    path = str(Path(__file__).parent.parent / "assets" / "pebble.obj")
    s = Scene(surface="mesh", mesh_path=path, technique=technique, size=(64, 64), map_size=64)
    f = Renderer().render(s)
    assert np.all(np.isfinite(f.rgb)) and f.mask.sum() > 500
    none = Renderer().render(s.replace(technique="none"))
    assert _diff(f, none).max() > 0.02  # the bumps show


def test_blinn_shading_normal_matches_core_formula_at_pixels():
    r = Renderer()
    s = Scene(surface="torus", height="ripples", size=(64, 64), amplitude=0.01)
    f = r.render(s)
    ctx = f.context
    g = ctx.geometry
    bu, bv = ctx.gradient
    expected = normalize(perturb_blinn(g.ou, g.ov, g.n, bu, bv, 0.01))
    assert np.abs(f.shading.normal - expected).max() < 1e-12


def test_dot3_8bit_vertex_colours_quantize_the_light_measurably():
    """Passing L' as an 8-bit vertex colour (0.5 L + 0.5) costs at most ~1/255 per component in N.L."""
    s = Scene(surface="sphere", height="waves", technique="normal-map", size=(80, 80), material=LAMBERT)
    exact = Renderer().render(s)
    q = Renderer().render(s.replace(vertex_8bit=True))
    d = _diff(exact, q)
    assert 1e-4 < d.max() < 4 / 255, d.max()


@pytest.mark.parametrize("compiled", [True, False])
def test_amplitude_change_rebakes_maps_but_reuses_the_lookup_stencil(compiled):
    """The numpy path keeps the stencil; the compiled lookups recompute it per pixel from the cached uv."""
    r = Renderer(compiled=compiled)
    s = Scene(technique="normal-map", size=(48, 48), map_size=64)
    r.render(s)
    r.render(s.replace(amplitude=0.02))
    assert r.memo.computed["normal_map"] == 2 and r.memo.computed["map_stencil"] == (0 if compiled else 1)
    assert r.memo.computed["raster"] == 1 and r.memo.computed["uv"] == 1 and r.memo.computed["texel_terms"] == 1


def test_stencil_lookup_equals_direct_bilinear_lookup():
    from explorer.texture import TextureMap, bilinear_stencil

    rng = np.random.default_rng(3)
    tex = TextureMap(rng.normal(size=(5, 7, 3)))
    uv = rng.uniform(-0.2, 1.2, size=(200, 2))
    st = bilinear_stencil(uv, 7, 5, (True, True))
    assert np.allclose(tex.sample(uv), tex.sample(None, st), atol=1e-14)
    with pytest.raises(ValueError, match="wrap"):
        TextureMap(tex.texels, wrap=(False, True)).sample(None, st)


def _mirrored_plane_obj(path, n: int = 8) -> None:
    """The unit square as two UV islands sharing one texture: the left half's u is mirrored (u = 1 - 2x)."""
    lines, base = [], 0
    for x0, mirrored in ((0.0, True), (0.5, False)):
        for j in range(n + 1):
            for i in range(n + 1):
                x, y = x0 + 0.5 * i / n, j / n
                u = 1 - 2 * x if mirrored else 2 * x - 1
                lines += [f"v {x} {y} 0", f"vt {u} {y}"]
        for j in range(n):
            for i in range(n):
                a = base + j * (n + 1) + i + 1
                b, c, d = a + 1, a + n + 2, a + n + 1
                lines += [f"f {a}/{a} {b}/{b} {c}/{c}", f"f {a}/{a} {c}/{c} {d}/{d}"]  # counter-clockwise from +z
        base += (n + 1) ** 2
    Path(path).write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize("technique", ["blinn", "normal-map"])
def test_mirrored_uv_island_gets_the_right_bv_term(tmp_path, technique):
    """A mesh whose left half has mirrored (u, v): the bitangent sign keeps N' equal to the exact displaced normal.

    On the plane O' = (x, y, a B(u(x), y)) has the exact normal (-a dB/dx, -a dB/dy, 1) with
    dB/dx = Bu du/dx (du/dx = -2 on the mirrored half, +2 on the other) and dB/dy = Bv.
    Without the sign, the mirrored half's Bv term comes out with the wrong sign.
    """
    path = tmp_path / "mirrored.obj"
    _mirrored_plane_obj(path)
    a = 0.01
    scene = Scene(surface="mesh", mesh_path=str(path), height="waves", k=1, amplitude=a, technique=technique,
                  size=(96, 96), map_size=256, look_at=((0.5, 0.5, 3.0), (0.5, 0.5, 0.0), (0.0, 1.0, 0.0)))
    f = Renderer().render(scene)
    r = f.raster
    x = r.mesh.interpolate(r.mesh.positions, r.tri, r.bary)[:, 0]
    bu, bv = Waves(k=1).gradient(r.uv)
    dudx = np.where(x < 0.5, -2.0, 2.0)
    exact = normalize(np.stack((-a * bu * dudx, -a * bv, np.ones_like(bu)), axis=-1))
    err = np.degrees(np.arccos(np.clip(dot(f.shading.normal, exact), -1, 1)))
    left, right = x < 0.49, x > 0.51
    assert left.sum() > 1000 and right.sum() > 1000
    tol = 1e-5 if technique == "blinn" else 0.05  # Dot3: the bilinear fetch of a 256^2 map
    assert err[left].max() < tol and err[right].max() < tol, (err[left].max(), err[right].max())
    tilt = np.degrees(np.arccos(np.clip(exact[:, 2], -1, 1)))
    assert tilt.max() > 5.0  # the bumps are there to get wrong


@pytest.mark.parametrize("technique", TECHNIQUE_NAMES)
def test_numpy_reference_path_equals_the_compiled_one(technique):
    """Renderer(compiled=False) (one-shot renders) and the compiled kernels draw the same picture."""
    s = Scene(technique=technique, size=(80, 72), normal_bits=8 if technique == "rotation" else 32)
    a, b = Renderer(compiled=False).render(s), Renderer().render(s)
    np.testing.assert_array_equal(a.mask, b.mask)
    assert np.abs(a.rgb - b.rgb).max() < 2e-6
    if a.error_deg is not None:
        assert np.abs(a.error_deg - b.error_deg).max() < 1e-9


def test_a_small_one_shot_render_never_starts_numba(tmp_path):
    """`bump-explorer render` below ONE_SHOT_PIXELS draws by numpy: numba's ~0.5 s start-up is not paid."""
    import subprocess
    import sys

    code = ("import sys; from explorer.cli import main; rc = main(['render', '--size', '64', '-o', 'x.png']); "
            "print(rc, 'numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True)
    assert out.stdout.split()[-2:] == ["0", "False"], out.stdout + out.stderr
    assert (tmp_path / "x.png").stat().st_size > 0


@pytest.mark.parametrize("where", ["sphere", "torus", "cylinder-gravel", "plane-top", "steps", "waves", "mesh", "float32",
                                   "sphere-pole"])
def test_compiled_per_pixel_inputs_equal_numpys(where):
    """uv, B, Bu, Bv and the normal map's lookup by the compiled kernels are numpy's, to the bit; so are O, Ou,
    Ov, n, Ou x Ov, n x Ov, n x Ou, G, V, the frame and the offset map's G where the surface takes no sine,
    and the baked maps' inputs at the texel centres (offset map, normal map's terms) within a few ulp."""
    kw = {"sphere": {}, "torus": dict(surface="torus"), "cylinder-gravel": dict(surface="cylinder", height="gravel"),
          "plane-top": dict(surface="plane", camera="top"), "steps": dict(tangent_step=1e-3),
          "waves": dict(height="waves"), "mesh": dict(surface="mesh", mesh_path="assets/pebble.obj"),
          "float32": dict(float32=True), "sphere-pole": dict(camera="top")}[where]
    s = Scene(size=(97, 81) if where == "sphere-pole" else (96, 80), **kw)  # odd: a pixel centre on the pole
    a, b = Renderer(compiled=False).context(s), Renderer().context(s)
    for name in ("uv", "heights"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    for x, y in zip(a.gradient, b.gradient):
        np.testing.assert_array_equal(x, y)
    # the normal map's lookup per pixel: the stencil's, on the same map (the maps themselves agree to a few ulp)
    np.testing.assert_array_equal(normalize(b.normal_map.sample(None, a.map_stencil)).astype(a.dtype),
                                  b.map_normal_tangent)

    # Downstream of the surface: the same bits where it takes no sine (plane, meshes); elsewhere within a few
    # ulp, the compiled surface's sines and cosines being kernels.sincos's (within 1 ulp of libm's here)
    def same(x, y):
        if s.surface in ("plane", "mesh"):
            np.testing.assert_array_equal(x, y)
        else:
            np.testing.assert_allclose(x, y, rtol=0, atol=1e-14 * max(1.0, float(np.abs(y).max())))

    for name in ("point", "ou", "ov", "n", "normal", "n_cross_ov", "n_cross_ou"):
        same(getattr(a.geometry, name), getattr(b.geometry, name))
    same(a.blinn.g, b.blinn.g)
    same(a.blinn.base, b.blinn.base)
    same(a.view_dirs, b.view_dirs)
    same(a.offset_blinn.g, b.offset_blinn.g)
    same(a.frame.t, b.frame.t)
    same(a.frame.b, b.frame.b)
    # the baked maps' inputs at the texel centres, by the same compiled passes over the texels
    # (at a texel centre the central difference's u +- 1/W falls within rounding of a texel edge: a few ulp)
    same(a.offset_map.texels, b.offset_map.texels)
    same(a.texel_terms.base, b.texel_terms.base)
    same(a.texel_terms.g, b.texel_terms.g)
    assert a.texel_terms.base.shape == b.texel_terms.base.shape == (*a.map_resolution[::-1], 3)


@pytest.mark.parametrize("chosen", [None, "1"])
def test_rendering_processes_stop_numpy_advising_huge_pages_unless_the_user_chose(chosen):
    """Huge-page advice makes a first touch of fresh memory stall in compaction (jit.no_hugepage_advice): the
    compiled kernels' set-up turns it off, but an explicit NUMPY_MADVISE_HUGEPAGE stands."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k != "NUMPY_MADVISE_HUGEPAGE"}
    if chosen is not None:
        env["NUMPY_MADVISE_HUGEPAGE"] = chosen
    code = "import numpy as np; from explorer.render.fast import jit; jit.compile_all(); print(np._core.multiarray._get_madvise_hugepage())"
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout.split()
    assert out == (["True"] if chosen else ["False"])


def test_only_arrays_mapped_afresh_at_every_call_ask_for_huge_pages(monkeypatch):
    """jit.fresh_array: numpy's advice on for an array of HUGE_BYTES or more and back as it was after it;
    never for a smaller one, nor against the user's NUMPY_MADVISE_HUGEPAGE."""
    from explorer.render.fast import jit

    state, calls = [False], []

    def switch(on):
        calls.append(on)
        before, state[0] = state[0], on
        return before

    monkeypatch.setattr(jit, "_hugepage_switch", lambda: switch)
    monkeypatch.delenv("NUMPY_MADVISE_HUGEPAGE", raising=False)
    big = jit.fresh_array(jit.HUGE_BYTES // 8, np.float64)
    assert big.shape == (jit.HUGE_BYTES // 8,) and big.dtype == np.float64
    assert calls == [True, False] and state == [False]
    calls.clear()
    assert jit.fresh_array(jit.HUGE_BYTES // 8 - 1, np.float64).nbytes < jit.HUGE_BYTES and calls == []
    monkeypatch.setenv("NUMPY_MADVISE_HUGEPAGE", "0")
    jit.fresh_array(jit.HUGE_BYTES, np.int8)
    assert calls == []


def test_compiled_sincos_is_within_two_ulp_of_libm():
    """kernels.sincos (one reduction, fdlibm's polynomials, no call) against numpy's sin and cos: the angles
    the surfaces take (a few turns), far ones up to 2^19, quarter turns, and libm's own answer beyond."""
    from explorer.render.fast import kernels
    from explorer.render.fast.jit import compile_all

    compile_all()
    import numba

    @numba.njit
    def run(x, sn, cs):
        for i in range(x.shape[0]):
            sn[i], cs[i] = kernels.sincos(x[i])

    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(-8, 8, 200_000), rng.uniform(-5e5, 5e5, 20_000), np.arange(-40, 41) * np.pi / 4,
                        [0.0, -0.0, 5e-324, 1e-9, 2 * np.pi * 0.999999, 6e5, -1e300, np.inf, -np.inf, np.nan]])
    sn, cs = np.empty_like(x), np.empty_like(x)
    run(x, sn, cs)
    with np.errstate(invalid="ignore"):
        for got, ref in ((sn, np.sin(x)), (cs, np.cos(x))):
            finite = np.isfinite(ref)
            assert np.array_equal(np.isnan(got), ~finite)
            assert np.all(np.abs(got[finite] - ref[finite]) <= 2 * np.spacing(np.abs(ref[finite])))


@pytest.mark.parametrize("kind, a, b", [(1, 1.0, 0.0), (2, 1.0, 0.35), (3, 0.5, 2.0), (0, 0.0, 0.0),
                                         (1, 1e100, 0.0), (1, 1e-80, 0.0), (2, 1e-80, 3e-81), (1, 1e200, 0.0)])
def test_compiled_surface_pass_is_its_point_by_point_twin(kind, a, b):
    """kernels.surface_geometry computes a block of points at a time in a vectorized loop; every output
    has the bits of the same point computed by itself (kernels._surface_point), for sizes around a
    block, at the poles and seams, with angles beyond the fast reduction's range or NaN, and with
    radii whose |Ou x Ov|^2 overflows or underflows (the normal's scaled path)."""
    from explorer.render.fast import kernels
    from explorer.render.fast.jit import compile_all

    compile_all()
    import numba

    @numba.njit
    def by_point(kind, a, b, uv, point, ou, ov, n, base, w):
        for p in range(uv.shape[0]):
            kernels._surface_point(kind, a, b, uv[p, 0], uv[p, 1], p, point, ou, ov, n, base, w)

    rng = np.random.default_rng(11)
    special = np.array([[0.0, 0.0], [1.0, 1.0], [0.25, 0.0], [0.5, 1.0], [1e6, 0.3], [0.3, -2e5], [np.nan, 0.2],
                        [0.3, np.inf], [-0.75, 0.5], [2.0, 3.0]])
    block = kernels.BLOCK
    for size in (0, 1, block - 1, block, block + 1, 3 * block + 7):
        uv = rng.random((size, 2))
        uv[: min(size, len(special))] = special[: min(size, len(special))]
        fast = [np.empty((size, 3)) for _ in range(5)] + [np.empty(size)]
        slow = [np.empty((size, 3)) for _ in range(5)] + [np.empty(size)]
        kernels.surface_geometry(kind, a, b, uv, *fast)
        by_point(kind, a, b, uv, *slow)
        for x, y in zip(fast, slow):
            np.testing.assert_array_equal(x, y)


@pytest.mark.parametrize("point_light", [False, True])
@pytest.mark.parametrize("amplitude", [0.0, 0.3, 1e120])
def test_vectorized_world_shading_is_its_pixel_by_pixel_twin(point_light, amplitude):
    """kernels.shade_world with the lecture's exponent 8 shades a block of pixels at a time, vectorized; its
    image has the bits of the pixel-by-pixel kernel, with backs lit by -N, a light straight behind the
    eye's view vector (H without a direction), normals without a direction, NaN, and |base + a G|^2
    overflowing (huge amplitude): the pixels that need unit()'s fallbacks or scaling."""
    from explorer.render.fast import kernels
    from explorer.render.fast.jit import compile_all
    from explorer.vecmath import normalize

    compile_all()
    rng = np.random.default_rng(3)
    p = 3 * kernels.BLOCK + 5
    base, bump, points = rng.normal(size=(p, 3)), rng.normal(size=(p, 3)), rng.normal(size=(p, 3))
    fallback, view = normalize(rng.normal(size=(p, 3))), normalize(rng.normal(size=(p, 3)))
    light = np.array([0.3, -0.4, 2.0]) if point_light else np.array([0.0, 0.0, 1.0])
    base[0] = bump[0] = 0.0  # N without a direction: the fallback
    base[1, 0] = np.nan
    # H without a direction (L = (0, 0, 1) exactly, V = -L) on a lit pixel: H falls back to L
    points[2] = light - (0.0, 0.0, 2.0)
    view[2], base[2], bump[2] = (0.0, 0.0, -1.0), (0.1, 0.2, 1.0), 0.0
    facing = np.where(rng.random(p) < 0.3, -1, 1).astype(np.int8)
    facing[2] = 1
    index = rng.permutation(p + 11)[:p]
    material = kernels.material_args(Material(), Light.from_angles(30.0, 40.0))
    for shininess in (8.0, 5.0):
        args = (base, bump, amplitude, fallback, points, light, point_light, view, facing, *material[:3], shininess,
                *material[4:], index)
        fast, slow = np.full((p + 11, 3), -1.0, np.float32), np.full((p + 11, 3), -1.0, np.float32)
        kernels.shade_world(*args, fast)
        kernels._shade_world_any(*args, slow)
        np.testing.assert_array_equal(fast, slow)
        written = np.zeros(p + 11, bool)
        written[index] = True
        assert (fast[~written] == -1.0).all() and not (fast[written] == -1.0).any()  # the listed pixels only


@pytest.mark.parametrize("where", ["sphere", "sphere-pole", "torus", "mesh"])
def test_rotation_lookup_with_its_own_frame_is_the_frame_quantitys(where):
    """The compiled rotation lookup computes each pixel's frame where it uses it; its N' is the one from the
    frame quantity's (t, b, n), to the bit, the pole (where the frame's fallbacks are taken) included."""
    from explorer.render.fast import rotation

    kw = {"sphere": {}, "sphere-pole": dict(camera="top"), "torus": dict(surface="torus"),
          "mesh": dict(surface="mesh", mesh_path="assets/pebble.obj")}[where]
    ctx = Renderer().context(Scene(technique="rotation", size=(97, 81) if where == "sphere-pole" else (96, 80), **kw))
    quats, f, uv = ctx.rotation_map.texels, ctx.frame, ctx.uv
    expected = np.empty((len(uv), 3))
    rotation._rotate_z(quats.reshape(-1, 4), uv, quats.shape[1], quats.shape[0], f.t, f.b, f.n, expected)
    np.testing.assert_array_equal(ctx.rotated_normal, expected)
    # where Ou has no direction off n the kernel leaves the pixel and counts it (the caller then takes the
    # frame quantity's fallbacks for all): here three pixels with Ou zeroed
    g = ctx.geometry
    ou = g.ou.copy()
    ou[[0, 7, len(ou) - 1]] = 0.0
    out = np.full((len(uv), 3), 5.0)
    lost = rotation._rotate_z_framed(quats.reshape(-1, 4), uv, quats.shape[1], quats.shape[0], ou, g.n,
                                     np.ones(len(uv)), out)
    kept = np.ones(len(uv), dtype=bool)
    kept[[0, 7, len(ou) - 1]] = False
    assert lost == 3 and np.all(out[~kept] == 5.0)
    if g.handedness is None:
        np.testing.assert_array_equal(out[kept], expected[kept])


def test_rotation_lookup_by_blocks_is_its_pixel_by_pixel_twin():
    """The rotation lookup computes a block of pixels at a time, its frames and rotations vectorized; every
    pixel has the bits of the same pixel computed by itself (rotation._framed_pixel), with Ou scaled so
    that |t|^2 underflows or overflows (unit's scaled path), Ou along n or zero (no frame: left and
    counted), NaN, and sizes around a block."""
    from explorer.render.fast import kernels
    from explorer.render.fast import rotation
    import numba

    ctx = Renderer().context(Scene(technique="rotation", size=(96, 80)))
    quats, uv, g = ctx.rotation_map.texels, ctx.uv, ctx.geometry
    flat, (h, w) = quats.reshape(-1, 4), quats.shape[:2]

    @numba.njit
    def by_pixel(quats, uv, width, height, ou, n, hand, out):
        lost = 0
        for p in range(out.shape[0]):
            if not rotation._framed_pixel(quats, uv, width, height, ou, n, hand, out, p):
                lost += 1
        return lost

    block = kernels.BLOCK
    for size in (1, block - 1, block + 1, min(len(uv), 3 * block + 7)):
        ou, n, sub = g.ou[:size].copy(), g.n[:size], uv[:size]
        hand = np.where(np.arange(size) % 3 == 0, -1.0, 1.0)
        for i, scale in zip(range(0, size, 37), (1e-160, 1e160, 0.0, np.nan, 1e-300)):
            ou[i] *= scale
        if size > 5:
            ou[5] = 2.5 * n[5]  # along n: no direction off it
        fast, slow = np.full((size, 3), 7.0), np.full((size, 3), 7.0)
        lost = rotation._rotate_z_framed(flat, sub, w, h, ou, n, hand, fast)
        assert lost == by_pixel(flat, sub, w, h, ou, n, hand, slow)
        np.testing.assert_array_equal(fast, slow)


def test_compiled_tangent_frame_marks_exactly_the_points_that_need_fallbacks():
    """Where Ou has no direction off n the kernel leaves NaN (the frame quantity then takes numpy's
    fallbacks there); everywhere else t and b = w (n x t) are TangentFrame.from_tangents', to the bit."""
    from explorer.frame import TangentFrame
    from explorer.render.fast import kernels

    rng = np.random.default_rng(3)
    n = rng.normal(size=(64, 3))
    n /= np.linalg.norm(n, axis=1)[:, None]
    ou, ov = rng.normal(size=(64, 3)), rng.normal(size=(64, 3))
    ou[:8] = 0.0  # a pole: no Ou at all
    ou[8:12] = 3.0 * n[8:12]  # Ou along n: nothing left after Gram-Schmidt
    w = np.where(np.arange(64) % 3 == 0, -1.0, 1.0)
    t, b = np.empty_like(n), np.empty_like(n)
    kernels.tangent_frame(ou, ov, n, w, t, b)
    ref = TangentFrame.from_tangents(ou, ov, n, w)
    lost = np.isnan(t[:, 0])
    assert lost[:8].all() and not lost[12:].any()
    np.testing.assert_array_equal(t[~lost], ref.t[~lost])
    np.testing.assert_array_equal(b[~lost], ref.b[~lost])


@pytest.mark.parametrize("surface, height", [("sphere", "brick"), ("torus", "waves"), ("cylinder", "gravel"),
                                             ("plane", "dimples")])
def test_compiled_displacement_is_numpys_bit_for_bit(surface, height):
    """The amplitude step of ``displacement`` (O' = O + a B n and the exact normal per vertex) by its compiled
    twin equals the numpy reference to the bit, at mirrored vertices (w = -1) and ones without a normal too."""
    import dataclasses

    from explorer.heights import make_height
    from explorer.render.mesh import displacement_grid
    from explorer.surfaces import make_surface

    g = displacement_grid(make_surface(surface), make_height(height), 40, 24)
    assert g.handedness.min() == 1.0  # a parametric surface has no mirrored chart ...
    ov = g.ov.copy()
    ov[::7] *= -1.0  # ... so mirror some vertices (w = -1 there) ...
    ou, b, n = g.ou.copy(), g.b.copy(), g.n.copy()
    ou[3::11], ov[3::11], b[3::11] = 0.0, 0.0, 0.0  # ... and give others no direction at all (the fallback n)
    for samples in (g, dataclasses.replace(g, ou=ou, ov=ov, b=b, n=n)):
        for a in (0.0, 0.012, -0.3, 1e3):
            ref, fast = samples.displace(a), samples.displace(a, compiled=True)
            np.testing.assert_array_equal(fast.positions, ref.positions)
            np.testing.assert_array_equal(fast.normals, ref.normals)
            assert fast.label == ref.label and fast.faces is ref.faces
    mirrored = dataclasses.replace(g, ov=np.where((np.arange(len(ov)) % 7 == 0)[:, None], -g.ov, g.ov)).handedness
    assert (mirrored < 0).any() and np.all(np.flatnonzero(mirrored < 0) % 7 == 0)  # w = -1 exactly where mirrored


@pytest.mark.parametrize("technique, samples", [("blinn", 1), ("blinn", 2), ("displacement", 1)])
def test_a_frames_facing_is_per_pixel_of_its_own_raster(renderer, technique, samples):
    """Frame.facing has one sign per pixel of the frame's raster (the displaced one for displacement, the
    recorded samples of a filtered frame) and is -1 exactly where the image is lit by -N': under the plane."""
    from explorer.render.context import facing_reference, scene_camera

    scene = Scene(surface="plane", technique=technique, size=(48, 40), samples=samples, amplitude=0.01,
                  look_at=((0.5, -0.6, -1.4), (0.5, 0.5, 0.0), (0, 0, 1)))
    frame = renderer.render(scene)
    assert frame.facing is not None and len(frame.facing) == len(frame.raster.index)
    assert (frame.facing == facing_reference(frame.raster, scene_camera(scene))).all()
    assert (frame.facing < 0).mean() > 0.9


def test_a_closed_mesh_is_rasterized_without_its_backs_from_outside_only(renderer):
    """The pebble bounds a solid, so from outside its record is rasterized with the backs culled (the same
    record, half the triangles binned) and no pixel is flipped; from inside it keeps both sides and the
    pixels that see the inside are lit by the flipped normal."""
    from explorer.render.context import scene_camera

    scene = Scene(surface="mesh", mesh_path="assets/pebble.obj", size=(96, 80))
    ctx = renderer.context(scene)
    cam = scene_camera(scene)
    assert ctx.surface is None and ctx.mesh.closed
    culled = rasterize(ctx.mesh, cam, 96, 80, cull_back=True)
    assert np.array_equal(ctx.raster.tri, culled.tri) and np.array_equal(ctx.raster.index, culled.index)
    assert np.array_equal(ctx.raster.tri, rasterize(ctx.mesh, cam, 96, 80).tri) and ctx.facing is None
    c = np.asarray(ctx.mesh.centre)
    inside = scene.replace(look_at=(tuple(c + (0.05, -0.1, 0.02)), tuple(c + (1.0, 0.3, 0.1)), (0, 0, 1)))
    ictx = renderer.context(inside)
    assert len(ictx.raster.index) > 0.9 * 96 * 80 and ictx.facing is not None and (ictx.facing < 0).mean() > 0.9
    # displaced, its seams stay shut (their copies share one height), so it is culled too, changing nothing
    dctx = renderer.context(scene.replace(technique="displacement"))
    assert dctx.displaced_mesh.closed
    assert np.array_equal(dctx.displaced_raster.tri, rasterize(dctx.displaced_mesh, cam, 96, 80).tri)


def test_a_displaced_mesh_is_keyed_by_its_content_with_its_faces_hashed_once():
    """DisplacementSamples.displace hands every displaced mesh the samples' faces key: the key stays the
    mesh's content (equal to a fresh mesh of the same arrays, different for another amplitude)."""
    from explorer.render.mesh import TriMesh, displacement_grid
    from explorer.surfaces import make_surface

    samples = displacement_grid(make_surface("sphere"), Waves(), 12, 6)
    a, b = samples.displace(0.01), samples.displace(0.02, compiled=True)
    assert a.faces_key is samples.faces_key and b.faces_key is samples.faces_key
    fresh = TriMesh(np.array(a.positions), np.array(a.uv), np.array(a.faces), np.array(a.ou), np.array(a.ov),
                    np.array(a.normals), label=a.label)
    assert fresh.key == a.key and hash(fresh) == hash(a) and fresh == a
    assert a.key != b.key


@pytest.mark.parametrize("amplitude", [0.012, 0.05])
def test_displacing_a_loaded_mesh_keeps_its_seams_shut(amplitude):
    """The copies of a vertex that a uv seam or the pole splits move together (the mean of their heights),
    so the displaced pebble still bounds a solid; a vertex with no copy takes its own height, B(u, v)."""
    from explorer.heights import make_height
    from explorer.render.mesh import bounds_a_solid, displace_mesh, displacement_at_vertices

    mesh, height = load_mesh("assets/pebble.obj"), make_height("brick")
    own = height.height(mesh.uv)
    _, group, count = np.unique(np.round(mesh.positions, 9), axis=0, return_inverse=True, return_counts=True)
    split = count[group.ravel()] > 1
    assert 0 < split.sum() < len(split)
    b = displacement_at_vertices(mesh, height).b
    np.testing.assert_array_equal(b[~split], own[~split])
    assert not np.allclose(b[split], own[split])  # the copies disagreed: the pole and the seam
    d = displace_mesh(mesh, height, amplitude)
    first = np.zeros(group.max() + 1, dtype=np.int64)
    first[group.ravel()[::-1]] = np.arange(len(group))[::-1]
    np.testing.assert_allclose(d.positions, d.positions[first[group.ravel()]], atol=1e-12)
    assert bounds_a_solid(d.positions, d.faces) and not bounds_a_solid(
        mesh.positions + amplitude * own[:, None] * mesh.normals, mesh.faces)  # each copy's own height tears it
