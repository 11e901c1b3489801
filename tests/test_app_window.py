"""The explorer window driven off screen as a user would: sliders, selectors, toggles, picks, keys.

Assertions are on data: the state after each event, the glyph vectors against the core's
:func:`explorer.bump.bump_vectors` at the probe, the image buffer, and the caches' counters
(nothing recomputed that does not read the changed input).
"""

import numpy as np
import pytest

pytest.importorskip("vtk")
pytest.importorskip("pyvista")

from app_util import SIZE, base_state, explorer_fixtures  # noqa: E402
from explorer.app import driver  # noqa: E402
from explorer.app.keymap import KEYMAP, WINDOW_KEYS  # noqa: E402
from explorer.app.state import AppState, DEFAULT_PROBE, surface_centre  # noqa: E402
from explorer.app.window import Explorer  # noqa: E402
from explorer.bump import bump_vectors, perturb_mistake  # noqa: E402
from explorer.heights import make_height  # noqa: E402
from explorer.render import Renderer  # noqa: E402
from explorer.render.context import scene_camera  # noqa: E402
from explorer.render.mesh import tessellate  # noqa: E402
from explorer.scene import TECHNIQUE_NAMES  # noqa: E402
from explorer.surfaces import SURFACES, make_surface  # noqa: E402

WINDOW = (600, 300)
ex, fresh = explorer_fixtures(WINDOW)


def image(ex) -> np.ndarray:
    return ex.image_view.buffer.copy()


def core_vectors(state: AppState):
    s = state.scene
    return bump_vectors(make_surface(s.surface), make_height(s.height, s.k), s.effective_amplitude, np.asarray(state.probe))


# ---------------------------------------------------------------- sliders


def test_light_sliders_move_the_light_and_never_rerasterize(fresh):
    ex = fresh
    before = image(ex)
    raster, mesh = ex.renderer.memo.computed["raster"], dict(ex.memo.computed)
    driver.set_slider(ex, "azimuth", 30.0)
    assert ex.state.light_angles[0] == pytest.approx(30.0)
    driver.set_slider(ex, "elevation", 60.0, event="InteractionEvent")  # streaming while dragging
    assert ex.state.light_angles == pytest.approx((30.0, 60.0))
    assert not np.array_equal(image(ex), before)
    assert ex.renderer.memo.computed["raster"] == raster  # the light never re-rasterizes
    assert dict(ex.memo.computed) == mesh  # nor rebuilds the mesh, the probe vectors or anything else in 3D
    np.testing.assert_allclose(ex.scene_view.glyph_vectors["L"], ex.state.scene.light.direction_to(np.zeros(3)))
    ray = ex.scene_view.ray  # the dashed line out to the light's handle follows it
    np.testing.assert_allclose(ray.GetPoint(1), ex.scene_view.light_handle_centre, rtol=1e-6, atol=1e-6)
    handle = np.subtract(ex.scene_view.light_handle_centre, ray.GetPoint(0))
    np.testing.assert_allclose(handle / np.linalg.norm(handle), ex.state.scene.light.direction_to(np.zeros(3)),
                               atol=1e-6)


def test_amplitude_slider_scales_d_and_keeps_the_raster(fresh):
    ex = fresh
    d0 = ex.scene_view.glyph_vectors["D"].copy()
    a0 = ex.state.scene.effective_amplitude
    raster = ex.renderer.memo.computed["raster"]
    samples, vectors = ex.memo.computed["probe_samples"], ex.memo.computed["probe_vectors"]
    before = image(ex)
    driver.set_slider(ex, "amplitude", 2 * a0)
    assert ex.state.scene.amplitude == pytest.approx(2 * a0)
    np.testing.assert_allclose(ex.scene_view.glyph_vectors["D"], 2 * d0, rtol=1e-9, atol=1e-12)
    assert ex.renderer.memo.computed["raster"] == raster
    assert not np.array_equal(image(ex), before)
    # the probe's vectors are recomputed from its amplitude-free samples, which are not: the core's vectors
    assert ex.memo.computed["probe_samples"] == samples and ex.memo.computed["probe_vectors"] == vectors + 1
    core = core_vectors(ex.state)
    np.testing.assert_array_equal(ex.derived(ex.state).probe_vectors["N'"], core.n_prime)
    np.testing.assert_array_equal(ex.derived(ex.state).probe_vectors["exact"], core.n_exact)


def test_slider_dragged_with_the_mouse(fresh):
    ex = fresh
    s = ex.sliders["elevation"]
    driver.drag(ex, s.display_position(s.value), s.display_position(70.0))
    assert ex.state.light_angles[1] == pytest.approx(70.0, abs=2.0)  # within a pixel of the track


@pytest.mark.parametrize("technique", TECHNIQUE_NAMES)
def test_technique_selector_shows_every_technique(fresh, technique):
    ex = fresh
    driver.set_slider(ex, "technique", "none")
    plain = image(ex)
    driver.set_slider(ex, "technique", technique)
    assert ex.state.scene.technique == technique
    assert ex.sliders["technique"].value == technique
    expected = Renderer().render(ex.state.scene).to_uint8()
    np.testing.assert_array_equal(image(ex)[::-1], expected)  # the very CPU picture, rows flipped
    if technique != "none":
        assert not np.array_equal(image(ex), plain)


@pytest.mark.parametrize("surface", sorted(SURFACES))
def test_surface_selector_sets_camera_mesh_and_probe(fresh, surface):
    ex = fresh
    driver.set_slider(ex, "surface", surface)
    s = ex.state.scene
    assert s.surface == surface and ex.state.probe == DEFAULT_PROBE[surface]
    cam, c = scene_camera(s), ex.rens.scene.GetActiveCamera()
    np.testing.assert_allclose(c.GetPosition(), cam.eye)
    np.testing.assert_allclose(c.GetFocalPoint(), cam.target)
    assert c.GetViewAngle() == pytest.approx(cam.fov_deg) and bool(c.GetParallelProjection()) == cam.orthographic
    expected = tessellate(make_surface(surface), *s.effective_tessellation)
    np.testing.assert_allclose(ex.scene_view.surface_poly.points, expected.positions)


def test_height_selector_and_texture_selector(fresh):
    ex = fresh
    for name in ("waves", "ripples", "gravel"):
        driver.set_slider(ex, "height", name)
        assert ex.state.scene.height == name and ex.state.scene.amplitude is None
        np.testing.assert_allclose(ex.scene_view.glyph_vectors["D"], core_vectors(ex.state).d)
    assert ex.scene_view.surface_actor.GetTexture() is None
    for tex in ("height", "normal"):
        driver.set_slider(ex, "texture", tex)
        assert ex.state.texture == tex and ex.scene_view.surface_actor.GetTexture() is not None
    driver.set_slider(ex, "texture", "none")
    assert ex.scene_view.surface_actor.GetTexture() is None


def test_renorm_selector_changes_the_dot3_picture(fresh):
    ex = fresh
    ex.apply(ex.state.with_scene(technique="normal-map", tessellation=(8, 4)))
    driver.set_slider(ex, "renorm", "normalize")
    good = image(ex)
    driver.set_slider(ex, "renorm", "none")
    assert ex.state.scene.renorm == "none"
    assert not np.array_equal(image(ex), good)  # unnormalized L' darkens the middle of big triangles


# ---------------------------------------------------------------- toggles


def test_toggles(fresh):
    ex = fresh
    driver.set_toggle(ex, "glyphs", False)
    assert not ex.state.glyphs and not ex.scene_view.arrows["N"].GetVisibility()
    driver.set_toggle(ex, "glyphs", True)
    assert ex.scene_view.arrows["N"].GetVisibility()

    assert ex.memo.computed["normal_field"] == 0
    driver.set_toggle(ex, "field", True)
    assert ex.state.field and ex.scene_view.field_actor.GetVisibility() and ex.memo.computed["normal_field"] == 1
    assert np.allclose(np.linalg.norm(ex.scene_view.field_vectors, axis=1), 1.0)
    driver.set_toggle(ex, "field", False)

    flat = np.array(ex.scene_view.surface_poly.points)
    driver.set_toggle(ex, "displaced", True)
    assert ex.state.displaced and len(ex.scene_view.surface_poly.points) != len(flat)
    np.testing.assert_allclose(ex.scene_view.glyph_starts["N"], core_vectors(ex.state).displaced)
    driver.set_toggle(ex, "displaced", False)

    driver.set_toggle(ex, "error_map", True)
    assert ex.state.error_map and ex.image_view.bar.GetVisibility()  # the heat map's colour bar
    driver.set_toggle(ex, "error_map", False)
    assert ex.image_view.buffer.shape[:2] == SIZE[::-1] and not ex.image_view.bar.GetVisibility()

    driver.set_toggle(ex, "mistake", True)
    assert ex.state.scene.mistake
    driver.set_toggle(ex, "directx", True)
    assert ex.state.scene.green == "directx"
    driver.set_toggle(ex, "normal8", True)
    assert ex.state.scene.normal_bits == 8

    driver.set_toggle(ex, "point", True)  # raw point sampling of the heights: another picture
    assert not ex.state.scene.mip
    point = image(ex).copy()
    driver.set_toggle(ex, "point", False)
    assert ex.state.scene.mip and not np.array_equal(image(ex), point)


def test_image_buffer_is_the_frame_rounded_with_rows_flipped(fresh):
    """The compiled float32 -> uint8 copy is numpy's x 255 + 1/2, clipped, truncated, bottom row first."""
    ex = fresh
    driver.set_slider(ex, "azimuth", 40.0)
    rgb = ex.frame.rgb
    assert rgb.dtype == np.float32
    expected = np.clip(rgb * np.float32(255) + np.float32(0.5), 0, 255).astype(np.uint8)[::-1]
    np.testing.assert_array_equal(image(ex), expected)
    from explorer.render.fast import kernels

    edges = (np.arange(256, dtype=np.float32) + np.float32(0.5)) / np.float32(255)  # halfway between levels
    x = np.concatenate([edges, np.nextafter(edges, np.float32(0)), np.nextafter(edges, np.float32(1)),
                        np.array([-1.0, -0.0, 0.0, 1.0, 1.5, 1e30], dtype=np.float32)])
    x = np.resize(x, 3 * 4 * 71).reshape(4, 71, 3)
    out = np.empty(x.shape, dtype=np.uint8)
    kernels.to_rgb8(x, out)
    np.testing.assert_array_equal(out, np.clip(x * np.float32(255) + np.float32(0.5), 0, 255).astype(np.uint8)[::-1])


def test_a_deferred_window_says_what_it_waits_for_then_shows_the_same_picture(ex):
    """A first run opens the window before the CPU image (its kernels compile for 20 s): until the
    first picture is made the image view holds the message and the renderer has drawn nothing."""
    from explorer.app.window import FIRST_RUN_MESSAGE

    d = Explorer(base_state(), window_size=WINDOW, off_screen=True, defer_picture=True)
    try:
        assert d.picture_pending and d.frame is None and d.renderer.memo.computed["raster"] == 0
        iv = d.image_view
        assert iv.message.GetVisibility() and iv.message.GetInput() == FIRST_RUN_MESSAGE
        assert not iv.actor.GetVisibility()
        assert not any("hidden" in line for line in d.panel.readout.GetInput().splitlines())  # no verdict yet
        driver.set_slider(d, "azimuth", 40.0)  # changes before the picture: still the message
        assert d.frame is None and iv.message.GetVisibility()
        assert np.asarray(d.screenshot()).std() > 0  # the 3D view, panel and words are drawn meanwhile
        d.make_first_picture()
        assert not d.picture_pending and not iv.message.GetVisibility() and iv.actor.GetVisibility()
        ex.apply(d.state)
        np.testing.assert_array_equal(image(d), image(ex))
        assert d.image_view.marker_visible == ex.image_view.marker_visible
        assert d.errors == []
    finally:
        d.close()


# ---------------------------------------------------------------- glyphs = the core at the probe


@pytest.mark.parametrize("surface, probe, mistake", [
    ("sphere", None, False), ("sphere", (0.3, 0.55), True), ("plane", (0.3, 0.7), False),
    ("torus", None, False), ("cylinder", (0.1, 0.5), True),
])
def test_glyph_vectors_equal_the_core(fresh, surface, probe, mistake):
    ex = fresh
    state = base_state(surface=surface, mistake=mistake)
    if probe is not None:
        state = state.replace(probe=probe)
    ex.apply(state)
    bv = core_vectors(state)
    g = bv.geometry
    got = ex.scene_view.glyph_vectors
    np.testing.assert_allclose(got["Ou"], g.ou, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got["Ov"], g.ov, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(got["D"], bv.d, rtol=1e-12, atol=1e-12)
    if mistake:
        np.testing.assert_allclose(got["N"], g.n, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(got["N'"], perturb_mistake(g.ou, g.ov, g.n, bv.bu, bv.bv, bv.amplitude), rtol=1e-12)
    else:
        np.testing.assert_allclose(got["N"], g.normal, rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(got["N'"], bv.n_blinn, rtol=1e-12, atol=1e-12)
    # the arrows drawn: each along its vector, D starting at the tip of N so that N + D = N'
    sv = ex.scene_view
    for name in ("Ou", "Ov", "N", "D", "N'"):
        m = sv.arrows[name].GetUserMatrix()
        axis = np.array([m.GetElement(i, 0) for i in range(3)])
        start = np.array([m.GetElement(i, 3) for i in range(3)])
        np.testing.assert_allclose(axis / np.linalg.norm(axis), got[name] / np.linalg.norm(got[name]), atol=1e-9)
        np.testing.assert_allclose(start, sv.glyph_starts[name], atol=1e-12)
    n_len = np.linalg.norm(np.array([sv.arrows["N"].GetUserMatrix().GetElement(i, 0) for i in range(3)]))
    k = n_len / np.linalg.norm(got["N"])
    np.testing.assert_allclose(sv.glyph_starts["D"], sv.glyph_starts["N"] + k * got["N"], atol=1e-9)


def test_readout_shows_the_core_numbers(fresh):
    ex = fresh
    bv = core_vectors(ex.state)
    text = "\n".join(ex.readout_lines)
    assert f"Bu = {float(bv.bu):.2f}" in text and f"{float(bv.angle_deg):.2f}" in text  # Blinn's arrows
    col, row = (int(c) for c in ex.image_view.marker_pixel)
    ndl = ex.frame.buffers()["n_dot_l"][row, col]  # the picture's own N'.L at the probe's pixel
    assert f"N\u2032\u00b7L = {ndl:.3f}" in text and "technique: blinn" in text


# ---------------------------------------------------------------- picking


def test_click_on_the_image_moves_the_probe_to_that_pixel(fresh):
    ex = fresh
    col, row = 30, 62
    driver.click_image_pixel(ex, col, row)
    r = ex.frame.raster
    k = int(np.searchsorted(r.index, row * r.width + col))
    expected = r.mesh.interpolate(r.mesh.uv, r.tri[k:k + 1], r.bary[k:k + 1])[0]
    assert ex.state.probe == pytest.approx(tuple(expected), abs=1e-12)
    x, y = ex.image_view.marker_pixel
    assert abs(x - (col + 0.5)) < 0.75 and abs(y - (row + 0.5)) < 0.75 and ex.image_view.marker_visible
    np.testing.assert_allclose(ex.scene_view.glyph_vectors["Ou"], core_vectors(ex.state).geometry.ou)


def test_drag_on_the_image_moves_the_probe_and_not_the_image_camera(fresh):
    ex = fresh
    cam = ex.rens.image.GetActiveCamera()
    before = (cam.GetPosition(), cam.GetParallelScale())
    a, b = ex.image_view.pixel_to_display(30, 40), ex.image_view.pixel_to_display(60, 50)
    driver.drag(ex, a, b)
    assert ex.state.probe != DEFAULT_PROBE["sphere"]
    x, y = ex.image_view.marker_pixel
    assert abs(x - 60.5) < 1 and abs(y - 50.5) < 1
    assert (cam.GetPosition(), cam.GetParallelScale()) == before
    driver.wheel(ex, *b)
    assert (cam.GetPosition(), cam.GetParallelScale()) == before


def test_click_on_the_surface_moves_the_probe(fresh):
    ex = fresh
    uv = np.array([0.80, 0.55])
    point = make_surface("sphere").point(uv)
    images = ex.updates["image"]
    driver.click_surface_point(ex, point)
    assert np.allclose(ex.state.probe, uv, atol=0.01)
    assert ex.updates["image"] == images  # the probe is not an input of the picture


@pytest.mark.parametrize("surface, camera", [("sphere", "default"), ("plane", "top"), ("torus", "front")])
def test_the_two_views_share_one_camera(fresh, surface, camera):
    """The probe projects to the same place in the 3D view and in the CPU image (perspective and orthographic)."""
    ex = fresh
    ex.apply(base_state(surface=surface, camera=camera))
    p = core_vectors(ex.state).geometry.point
    x, y = driver.world_to_display(ex.rens.scene, p)
    vx0, vy0, vx1, vy1 = ex.layout.pictures["scene"]
    u = (x - vx0) / (vx1 - vx0) * SIZE[0]
    v = (vy1 - y) / (vy1 - vy0) * SIZE[1]
    px, py, _ = scene_camera(ex.state.scene).project(p, *SIZE)
    assert abs(u - px) < 0.6 and abs(v - py) < 0.6


def test_camera_drag_in_3d_becomes_the_scene_camera(fresh):
    ex = fresh
    raster = ex.renderer.memo.computed["raster"]
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    ex.input.throttle = False  # on a busy machine a dear re-render may skip frames of a drag
    driver.drag(ex, (vx0 + 20, (vy0 + vy1) / 2), (vx0 + 90, (vy0 + vy1) / 2 + 10))
    look = ex.state.scene.look_at
    assert look is not None
    c = ex.rens.scene.GetActiveCamera()
    np.testing.assert_allclose(c.GetPosition(), look[0], atol=1e-9)
    # the CPU image followed the camera on every step of the drag (6 moves), not only on release
    assert ex.renderer.memo.computed["raster"] >= raster + 6
    ex.input.throttle = True
    driver.press_key(ex, "Home")
    assert ex.state.scene.look_at is None


def test_light_handle_drag_moves_the_light(fresh):
    ex = fresh
    h = ex.light_handle
    h.SetCenter(0.0, 1.5, 1.5)
    driver.fire(h, "InteractionEvent")
    driver.fire(h, "EndInteractionEvent")
    az, el = ex.state.light_angles
    assert az == pytest.approx(90.0) and el == pytest.approx(45.0)
    np.testing.assert_allclose(h.GetCenter(), ex.scene_view.light_handle_centre)


# ---------------------------------------------------------------- keys


def test_shortcuts(fresh):
    ex = fresh
    s0 = ex.state
    driver.press_key(ex, "Right")
    assert ex.state.light_angles[0] == pytest.approx(s0.light_angles[0] + 10)
    driver.press_key(ex, "Up")
    assert ex.state.light_angles[1] == pytest.approx(s0.light_angles[1] + 5)
    driver.press_key(ex, "period")
    assert ex.state.scene.technique == "offset-map"
    driver.press_key(ex, "comma")
    assert ex.state.scene.technique == "blinn"
    driver.press_key(ex, "bracketright")
    assert ex.state.scene.effective_amplitude == pytest.approx(1.25 * s0.scene.effective_amplitude)
    for key, field in (("g", "glyphs"), ("y", "field"), ("d", "displaced"), ("x", "error_map"), ("h", "help")):
        was = getattr(ex.state, field)
        driver.press_key(ex, key)
        assert getattr(ex.state, field) != was, key
        driver.press_key(ex, key)
    driver.press_key(ex, "k")
    assert ex.state.scene.mistake
    driver.press_key(ex, "o")
    assert ex.state.scene.surface == "torus"
    driver.press_key(ex, "i")
    assert ex.state.scene.height == "gravel"
    driver.press_key(ex, "l")
    assert ex.state.texture == "height"
    driver.press_key(ex, "z")
    assert ex.state.scene.renorm == "cube"
    driver.press_key(ex, "G")
    assert ex.state.scene.green == "directx"
    # the widgets follow the keys
    assert ex.sliders["surface"].value == "torus" and ex.toggles["mistake"].value


def test_vtk_default_keys_do_nothing(fresh):
    ex = fresh
    state, cam = ex.state, ex.rens.scene.GetActiveCamera()
    pos = cam.GetPosition()
    for key in ("3", "w", "e", "p", "j", "t", "c", "a", "u", "m", "v", "C", "plus", "minus"):
        driver.press_key(ex, key)
    assert ex.state == state
    assert not ex.render_window.GetStereoRender()
    assert ex.scene_view.surface_actor.GetProperty().GetRepresentation() == 2  # still surface, not wireframe
    assert cam.GetPosition() == pos


def test_help_overlay_lists_every_shortcut(fresh):
    ex = fresh
    driver.press_key(ex, "question")
    assert ex.state.help and ex.rens.overlay.GetDraw() and ex.help.text.GetVisibility()
    h = ex.help
    keys_text = h.keys.GetInput() + "\n" + (h.keys2.GetInput() if h.columns == 2 else "")
    texts = " ".join((h.text.GetInput() + "\n" + (h.text2.GetInput() if h.columns == 2 else "")).split())
    for label, text, _ in (*KEYMAP.values(), *WINDOW_KEYS.values()):
        if label:
            assert label in keys_text and " ".join(text.split()) in texts
    driver.press_key(ex, "h")
    assert not ex.state.help and not ex.rens.overlay.GetDraw()


def test_lesson_hooks_next_back_and_caption(fresh):
    ex = fresh
    steps = []
    ex.on_step(steps.append)
    driver.press_key(ex, "n")
    driver.press_key(ex, "b")
    assert steps == [1, -1]
    ex._step_callbacks.clear()
    ex.set_caption("Blinn tilts the normal by D.")
    first = ex.band.actors[0]
    assert ex.state.caption and first.GetVisibility() and "Blinn" in first.GetInput() and ex.rens.caption.GetDraw()
    ex.set_caption(None)
    assert not first.GetVisibility() and not ex.rens.caption.GetDraw()


# ---------------------------------------------------------------- computing only what is needed


def test_unrelated_changes_recompute_nothing(fresh):
    ex = fresh
    ex.apply(ex.state.replace(field=True))
    counts3d, counts_cpu = dict(ex.memo.computed), dict(ex.renderer.memo.computed)
    ex.apply(ex.state.with_scene(technique="emboss"))  # the 3D view reads no technique
    ex.apply(ex.state.with_light_angles(10, 20))  # no mesh, no probe vectors, no field
    assert dict(ex.memo.computed) == counts3d
    images = ex.updates["image"]
    ex.apply(ex.state.replace(probe=(0.8, 0.5)))  # the picture reads no probe
    ex.apply(ex.state.replace(glyphs=False))
    assert ex.updates["image"] == images
    assert ex.renderer.memo.computed["raster"] == counts_cpu["raster"]


def test_hidden_panes_compute_nothing():
    scene_only = Explorer(base_state(), window_size=(400, 300), off_screen=True, panes="scene", controls=False)
    try:
        # only what the 3D view shares with the CPU image (height field, surface mesh): no raster, no shading
        assert ex_computed(scene_only.renderer) == {"height", "mesh"}
        assert scene_only.frame is None
    finally:
        scene_only.close()
    image_only = Explorer(base_state(), window_size=(400, 300), off_screen=True, panes="image", controls=False)
    try:
        # the probe's vectors and their amplitude-free samples (marker and readout), and nothing of the
        # 3D view: no poly data, texture or field
        assert ex_computed(image_only) == {"probe_samples", "probe_vectors"}
        assert "mesh" in ex_computed(image_only.renderer)  # the CPU image's own mesh
        assert image_only.renderer.memo.computed["raster"] == 1
    finally:
        image_only.close()


def ex_computed(renderer) -> set:
    return {k for k, v in renderer.memo.computed.items() if v}


def test_both_views_light_the_back_of_the_plane_alike(fresh):
    """Under the plane the 3D view (VTK lights a back by its flipped normal) and the CPU image agree:
    dark under a light above, lit under a light below; before, the CPU image lit the back as the front."""
    ex = fresh
    lay = ex.layout
    seen = {}
    for elevation in (40.0, -40.0):
        ex.apply(ex.state.with_surface("plane").replace(glyphs=False)
                 .with_camera((0.5, -0.6, -1.4), (0.5, 0.5, 0.0), (0, 0, 1))
                 .with_light_angles(azimuth=30.0, elevation=elevation))
        shot = np.asarray(ex.screenshot(), dtype=np.float64) / 255.0
        x0, y0, x1, y1 = (int(round(c)) for c in lay.pictures["scene"])
        crop = shot[shot.shape[0] - y1:shot.shape[0] - y0, x0:x1].reshape(-1, 3)
        surface = crop[np.abs(crop - np.array([0.11, 0.12, 0.15])).max(axis=1) > 0.03]  # not the background
        assert ex.state.scene.surface == "plane" and ex.frame.raster.mesh.positions[:, 2].max() == 0.0
        cpu = ex.frame.rgb[ex.frame.mask]
        assert len(surface) > 0.05 * len(crop) and len(cpu) > 0
        seen[elevation] = (surface.mean(), cpu.mean())
    (vtk_above, cpu_above), (vtk_below, cpu_below) = seen[40.0], seen[-40.0]
    assert vtk_above < 0.5 * vtk_below and cpu_above < 0.5 * cpu_below, seen


def test_from_inside_the_sphere_both_views_show_its_lit_inside(fresh):
    """With the eye inside the sphere the CPU image lights the inside (each pixel sees a back, lit by the
    flipped normal); the 3D view stops culling back faces there, so it shows the same wall, lit alike.
    Outside again, the 3D view culls the backs it cannot show."""
    ex = fresh
    lay = ex.layout
    light = np.array([np.cos(np.radians(30)) * np.cos(np.radians(40)), np.sin(np.radians(30)) * np.cos(np.radians(40)),
                      np.sin(np.radians(40))])
    ex.apply(ex.state.with_surface("sphere").replace(glyphs=False)
             .with_camera(tuple(0.3 * light), (0.0, 0.0, 0.0), (0, 0, 1))
             .with_light_angles(azimuth=30.0, elevation=40.0))
    prop = ex.scene_view.surface_actor.GetProperty()
    assert not prop.GetBackfaceCulling()
    shot = np.asarray(ex.screenshot(), dtype=np.float64) / 255.0
    x0, y0, x1, y1 = (int(round(c)) for c in lay.pictures["scene"])
    crop = shot[shot.shape[0] - y1:shot.shape[0] - y0, x0:x1].reshape(-1, 3)
    wall = crop[np.abs(crop - np.array([0.11, 0.12, 0.15])).max(axis=1) > 0.03]  # not the background
    cpu = ex.frame.rgb[ex.frame.mask]
    assert len(wall) > 0.9 * len(crop) and len(cpu) > 0.9 * ex.frame.mask.size  # the wall fills both views
    assert wall.mean() > 0.3 and cpu.mean() > 0.3, (wall.mean(), cpu.mean())  # lit: the wall faces the light
    ex.apply(ex.state.with_camera((3.0, -3.0, 2.0), (0.0, 0.0, 0.0), (0, 0, 1)))
    assert prop.GetBackfaceCulling()


def test_the_readout_says_when_the_probe_is_seen_from_the_back(fresh):
    """Its N'.L is the front's; where the image lights the probe's pixel by -N' (the plane seen from below)
    the readout says so, and says nothing of it from above."""
    ex = fresh
    for eye, back in (((0.5, -0.6, -1.4), True), ((0.5, -0.6, 1.4), False)):
        ex.apply(ex.state.with_surface("plane").replace(probe=(0.5, 0.5)).with_camera(eye, (0.5, 0.5, 0.0), (0, 0, 1)))
        assert ex.image_view.marker_visible
        said = any("back is seen" in line for line in ex.readout_lines)
        assert said == back, ex.readout_lines


@pytest.mark.parametrize("surface", ["plane", "sphere", "torus", "cylinder"])
def test_the_default_probe_is_seen_from_every_preset_camera(fresh, surface):
    """A room switching views sees the probe's marker in each, at the app's picture size (the cylinder's sat
    on the seam, out of sight from its top and front). The torus's sits near the top of its tube, where the
    default view sees N from the side; its front view sees that edge-on and hides it."""
    ex = fresh
    ex.apply(ex.state.with_surface(surface).with_scene(size=(512, 512)))
    for preset in ("default", "top") if surface == "torus" else ("default", "top", "front"):
        ex.apply(ex.state.with_scene(camera=preset, look_at=None))
        assert ex.state.probe == DEFAULT_PROBE[surface]
        assert ex.image_view.marker_visible, (surface, preset)
        assert not any("hidden" in line for line in ex.readout_lines)


def test_a_script_that_leaves_a_drag_open_exits_cleanly(tmp_path):
    """A script that presses a button in the 3D view, moves, and exits without Explorer.close(): the window
    is closed at exit (VTK's teardown in the middle of an interaction crashed the interpreter, rc 139)."""
    import os
    import subprocess
    import sys

    script = tmp_path / "drag.py"
    script.write_text(
        "from explorer.app.window import prepare_offscreen\n"
        "prepare_offscreen()\n"
        "from explorer.app import driver\n"
        "from explorer.app.state import AppState\n"
        "from explorer.app.window import Explorer\n"
        "from explorer.scene import Scene\n"
        "ex = Explorer(AppState(scene=Scene(size=(64, 64))), window_size=(600, 300), off_screen=True)\n"
        "x0, y0, x1, y1 = ex.layout.views['scene']\n"
        "x, y = (x0 + x1) / 2, (y0 + y1) / 2\n"
        "driver.mouse(ex, x, y, 'MouseMoveEvent')\n"
        "driver.mouse(ex, x, y, 'LeftButtonPressEvent')\n"
        "driver.mouse(ex, x + 20, y, 'MouseMoveEvent')\n"
        "print('left mid-drag')\n")
    env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow")
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 0 and r.stdout.strip() == "left mid-drag", (r.returncode, r.stderr[-800:])


def test_closing_twice_does_nothing_the_second_time(fresh):
    from explorer.app.window import _OPEN

    assert fresh in _OPEN
    fresh.close()
    assert fresh not in _OPEN

    def again():
        raise AssertionError("the window was closed a second time")

    fresh.plotter.close = again
    fresh.close()


def test_the_3d_views_poly_data_holds_the_meshs_triangles_normals_and_uv():
    """polydata_from_mesh (offsets and connectivity, not VTK's legacy cell list): the same triangles in the
    same order and winding, the same points, unit normals and (u, v)."""
    from explorer.app.view3d import polydata_from_mesh

    mesh = tessellate(make_surface("torus"), 8, 4)
    poly = polydata_from_mesh(mesh)
    assert poly.n_cells == len(mesh.faces) and np.array_equal(poly.regular_faces, mesh.faces)
    assert np.array_equal(poly.points, mesh.positions)
    assert np.array_equal(poly.point_data["Normals"], mesh.normals)
    assert np.array_equal(poly.active_texture_coordinates, mesh.uv)


def test_the_light_handle_stays_on_its_sphere_while_dragged_and_does_not_jump_on_release(fresh):
    ex = fresh
    h = ex.light_handle
    centre = np.asarray(surface_centre(ex.state.scene.surface))
    radius = ex.scene_view.handle_radius(ex.state)
    driver.fire(h, "StartInteractionEvent")
    for c in ((0.0, 1.5, 1.5), (0.4, 2.6, 0.9), (-0.3, 0.5, 0.7)):  # where the drag put it: off its sphere
        h.SetCenter(*c)
        driver.fire(h, "InteractionEvent")
        during = np.asarray(h.GetCenter())
        assert np.linalg.norm(during - centre) == pytest.approx(radius, rel=1e-9)
        towards = np.subtract(c, centre)
        np.testing.assert_allclose((during - centre) / radius, towards / np.linalg.norm(towards), atol=1e-9)
    driver.fire(h, "EndInteractionEvent")
    np.testing.assert_allclose(h.GetCenter(), during, atol=1e-12)  # the release leaves it where it was


def test_the_help_box_leaves_the_legend_and_readout_uncovered(fresh):
    ex = fresh
    driver.press_key(ex, "h")
    assert ex.state.help
    xs, ys = ([ex.help._points.GetPoint(i)[j] for i in range(4)] for j in (0, 1))
    w, h = ex.layout.size
    clear = max(xs) <= ex.layout.side[0] + 0.5 and min(xs) >= 0
    assert clear or (min(xs), max(xs), min(ys), max(ys)) == (0, w, 0, h)  # clear of the legend, or over all of it


def test_the_error_bar_has_a_backing_behind_its_numbers(fresh):
    from vtkmodules.util.numpy_support import vtk_to_numpy

    ex = fresh
    ex.apply(ex.state.replace(error_map=True))
    data = ex.image_view.bar.GetMapper().GetInput()
    w, h, _ = data.GetDimensions()
    rgba = vtk_to_numpy(data.GetPointData().GetScalars()).reshape(h, w, 4)
    alpha = rgba[..., 3]
    ink = alpha == 255
    assert ink.any() and (alpha == 0).any()
    # every pixel next to the ink (its numbers, the bar) is backed: none of them is see-through
    near = np.zeros_like(ink)
    near[1:, :] |= ink[:-1, :]
    near[:-1, :] |= ink[1:, :]
    near[:, 1:] |= ink[:, :-1]
    near[:, :-1] |= ink[:, 1:]
    assert np.all(alpha[near & ~ink] > 128)
