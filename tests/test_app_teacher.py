"""The window as a teacher uses it (issue 11, off screen): window keys, arrows in view, labels apart,
the mistake in every picture it changes, the error map in place, lessons that say where they are,
and the camera shared by both views during a drag (issue 10)."""

import numpy as np
import pytest

pytest.importorskip("vtk")
pytest.importorskip("pyvista")

from app_util import SIZE, base_state, explorer_fixtures  # noqa: E402
from explorer.app import driver  # noqa: E402
from explorer.app.onscreen import boxes_overlap, place_labels  # noqa: E402
from explorer.app.state import AppState  # noqa: E402
from explorer.app.formulas import MISTAKE_TECHNIQUES  # noqa: E402
from explorer.app.window import Explorer  # noqa: E402
from explorer.lesson import Stepper, discover  # noqa: E402
from explorer.lesson.live import open_lesson  # noqa: E402
from explorer.render.context import scene_camera  # noqa: E402
from explorer.scene import TECHNIQUE_NAMES  # noqa: E402

WINDOW = (800, 400)
ex, fresh = explorer_fixtures(WINDOW)


def assert_glyphs_inside(ex):
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    boxes = ex.scene_view.glyph_screen_boxes()
    assert {"N", "D", "N'"} <= set(boxes)
    for name, (x0, y0, x1, y1) in boxes.items():
        assert vx0 - 0.5 <= x0 and x1 <= vx1 + 0.5 and vy0 - 0.5 <= y0 and y1 <= vy1 + 0.5, (name, boxes[name])


# ---------------------------------------------------------------- defect 1 and the window keys


def test_q_and_escape_quit(fresh):
    for key in ("q", "Escape"):
        fresh.screen.quit_requested = False
        driver.press_key(fresh, key)
        assert fresh.screen.quit_requested, key


def test_s_saves_the_window_and_says_its_name(fresh, tmp_path):
    driver.press_key(fresh, "s")
    assert len(list(tmp_path.glob("bump-explorer-*.png"))) == 1
    path = fresh.saved[-1]
    assert path.stat().st_size > 1000 and fresh.state.notice == f"saved {path.name}"
    assert fresh.panel.notice.GetVisibility() and path.name in fresh.panel.notice.GetInput()
    driver.press_key(fresh, "s")
    assert len(list(tmp_path.glob("bump-explorer-*.png"))) == 2  # never overwrites


def test_r_resets_the_whole_state_and_f_toggles_full_screen(fresh):
    start = fresh.start_state = fresh.state
    for key in ("Right", "period", "o", "g", "x", "k", "bracketright"):
        driver.press_key(fresh, key)
    assert fresh.state != start
    driver.press_key(fresh, "r")
    assert fresh.state == start
    driver.press_key(fresh, "f")
    assert fresh.screen.fullscreen
    driver.press_key(fresh, "f")
    assert not fresh.screen.fullscreen


# ---------------------------------------------------------------- defect 2: arrows stay in view


@pytest.mark.parametrize("surface, probe", [("sphere", None), ("torus", None), ("torus", (0.5, 0.5)),
                                            ("torus", (0.25, 0.02)), ("plane", (0.98, 0.98))])
def test_arrows_stay_in_the_3d_view_at_every_amplitude(fresh, surface, probe):
    ex = fresh
    ex.apply(ex.state.with_surface(surface))
    if probe is not None:
        ex.apply(ex.state.replace(probe=probe))
    lo, hi = ex.state.amplitude_range
    for a in (0.2 * hi, 0.6 * hi, hi):
        driver.set_slider(ex, "amplitude", a)
        assert_glyphs_inside(ex)
    if ex.glyph_scale < 0.995:  # the legend says the arrows were scaled (what rounds to 1.00 is to scale)
        assert any("scaled" in t for t, _ in ex.legend_lines)
    # a small amplitude needs no scaling on the default probe
    if probe is None:
        driver.set_slider(ex, "amplitude", 0.2 * hi)
        assert ex.glyph_scale == 1.0 and not any("scaled" in t for t, _ in ex.legend_lines)


def test_the_scaled_triangle_still_closes(fresh):
    ex = fresh
    driver.set_slider(ex, "amplitude", ex.state.amplitude_range[1])
    assert ex.glyph_scale < 1
    m = {n: np.array([[ex.scene_view.arrows[n].GetUserMatrix().GetElement(i, j) for j in range(4)] for i in range(3)])
         for n in ("N", "D", "N'")}
    tip = {n: m[n][:, 3] + m[n][:, 0] for n in m}  # start + the arrow's x axis (its vector)
    np.testing.assert_allclose(m["D"][:, 3], tip["N"], atol=1e-9)  # D starts at N's tip
    np.testing.assert_allclose(tip["D"], tip["N'"], atol=1e-9)  # and ends at N''s: N + D = N'


def _glyph_placement(ex):
    sv = ex.scene_view
    arrows = {n: (a.GetVisibility(), tuple(a.GetUserMatrix().GetElement(i, j) for i in range(4) for j in range(4)))
              for n, a in sv.arrows.items() if a.GetUserMatrix() is not None}
    labels = {n: (lab.GetVisibility(), lab.GetPositionCoordinate().GetValue()) for n, lab in sv.labels.items()}
    return arrows, labels, dict(sv.label_boxes), ex.glyph_scale


@pytest.mark.parametrize("change", ["technique", "light", "amplitude", "camera", "probe"])
def test_arrows_and_labels_after_a_change_are_where_a_fresh_fit_puts_them(fresh, change):
    """The fit is skipped when nothing it reads moved (a new picture under the same camera): what
    stands then is what fitting again from scratch gives, after every kind of change."""
    ex = fresh
    driver.set_slider(ex, "amplitude", ex.state.amplitude_range[1])  # arrows scaled: k < 1
    apply = {"technique": lambda: driver.set_slider(ex, "technique", "emboss"),
             "light": lambda: driver.set_slider(ex, "azimuth", 40.0),
             "amplitude": lambda: driver.set_slider(ex, "amplitude", 0.7 * ex.state.amplitude_range[1]),
             "camera": lambda: ex.apply(ex.state.with_scene(camera="top")),
             "probe": lambda: ex.apply(ex.state.replace(probe=(0.9, 0.72)))}
    apply[change]()
    shown = _glyph_placement(ex)
    ex.scene_view._fitted = None
    ex._fit_glyphs()
    assert _glyph_placement(ex) == shown
    assert any(vis for vis, _ in shown[1].values())


# ---------------------------------------------------------------- defects 5 and 7: labels


@pytest.mark.parametrize("changes", [
    {}, {"amplitude": 0.072}, {"camera": "top", "surface": "plane"}, {"surface": "torus"},
    {"amplitude": 0.0005},  # N and N' nearly parallel
    {"displaced": True, "amplitude": 0.05},  # the exact normal beside N'
])
def test_labels_never_overlap(fresh, changes):
    ex = fresh
    changes = dict(changes)
    surface = changes.pop("surface", None)
    if surface:
        ex.apply(ex.state.with_surface(surface))
    if changes.pop("displaced", False):
        ex.apply(ex.state.replace(displaced=True))
        assert "exact" in ex.scene_view.glyph_vectors
    ex.apply(ex.state.with_scene(**changes))
    boxes = ex.scene_view.label_boxes
    assert len(boxes) >= 4
    assert boxes_overlap(boxes) == []
    for n, b in boxes.items():
        assert ex.scene_view.labels[n].GetVisibility()


def test_place_labels_separates_labels_at_one_point():
    anchors = {n: (50.0, 50.0) for n in ("N'", "N", "D", "exact")}
    boxes = place_labels(anchors, {n: (0, -1) for n in anchors}, {n: (30, 14) for n in anchors}, (0, 0, 200, 200))
    assert boxes_overlap(boxes) == []
    assert all(0 <= b[0] and b[2] <= 200 and 0 <= b[1] and b[3] <= 200 for b in boxes.values())


def test_labels_of_a_probe_on_the_far_side_are_hidden(fresh):
    ex = fresh
    ex.apply(ex.state.replace(probe=(0.3, 0.62)))  # the back of the default sphere
    assert not ex.image_view.marker_visible
    assert not any(lab.GetVisibility() for lab in ex.scene_view.labels.values())
    ex.apply(ex.state.replace(probe=AppState().probe))
    assert any(lab.GetVisibility() for lab in ex.scene_view.labels.values())


# ---------------------------------------------------------------- defect 6: the mistake in the picture


def test_the_mistake_changes_every_picture_built_on_blinns_normal(fresh):
    ex = fresh
    ex.apply(base_state(surface="torus").replace(error_map=True))
    for technique in TECHNIQUE_NAMES:
        ex.apply(ex.state.with_scene(technique=technique, mistake=False))
        before = ex.image_view.buffer.copy()
        driver.press_key(ex, "k")
        assert ex.state.scene.mistake
        changed = not np.array_equal(before, ex.image_view.buffer)
        assert changed == (technique in MISTAKE_TECHNIQUES), technique
        if technique in MISTAKE_TECHNIQUES:
            arrow = ex.derived(ex.state).probe_vectors["error"]
            image = ex.probe_pixel_error()
            assert image is not None and abs(image - arrow) < 0.05 * arrow + 1.0, (technique, image, arrow)
        else:
            assert any("arrows only" in line for line in ex.readout_lines)


def test_normal_map_mistake_as_in_the_issue(fresh):
    ex = fresh
    ex.apply(base_state(surface="torus", technique="normal-map").replace(error_map=True))
    before, err0 = ex.image_view.buffer.copy(), ex.probe_pixel_error()
    driver.press_key(ex, "k")
    assert not np.array_equal(before, ex.image_view.buffer)
    assert ex.probe_pixel_error() > err0 + 5  # the picture's error grows like the arrow's


# ---------------------------------------------------------------- defect 9: the error map in place


def test_error_map_keeps_the_image_and_the_marker_in_place(fresh):
    ex = fresh
    cam = ex.rens.image.GetActiveCamera()
    before = (cam.GetFocalPoint(), cam.GetParallelScale(), ex.image_view.buffer.shape,
              ex.image_view.marker.GetPosition())
    driver.set_toggle(ex, "error_map", True)
    assert ex.image_view.bar.GetVisibility()
    after = (cam.GetFocalPoint(), cam.GetParallelScale(), ex.image_view.buffer.shape,
             ex.image_view.marker.GetPosition())
    assert after == before
    driver.set_toggle(ex, "error_map", False)


# ---------------------------------------------------------------- issue 10: one camera, live


@pytest.mark.parametrize("button", ["Left", "Middle", "Right"])  # VTK's orbit, pan and zoom drags
def test_a_camera_drag_rerenders_the_cpu_image_before_it_ends(fresh, button):
    """An orbit, pan or zoom drag in the 3D view re-renders the CPU image while the button is held, on the
    3D view's own camera: the orbit and the zoom move the eye about a fixed target, the pan both."""
    ex = fresh
    rasters = ex.renderer.memo.computed["raster"]
    before = scene_camera(ex.state.scene)
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    x, y = (vx0 + vx1) / 2, (vy0 + vy1) / 2
    ex.input.throttle = False  # on a busy machine a dear re-render may skip frames of a drag
    driver.mouse(ex, x, y, "MouseMoveEvent")
    driver.mouse(ex, x, y, f"{button}ButtonPressEvent")
    driver.mouse(ex, x + 30, y + 25, "MouseMoveEvent")  # the button is still down
    assert ex.renderer.memo.computed["raster"] > rasters
    c = ex.rens.scene.GetActiveCamera()
    cam = scene_camera(ex.state.scene)
    np.testing.assert_allclose(c.GetPosition(), cam.eye, atol=1e-9)
    np.testing.assert_allclose(c.GetFocalPoint(), cam.target, atol=1e-9)
    moved_target = np.linalg.norm(np.subtract(cam.target, before.target)) > 1e-6
    assert moved_target == (button == "Middle")
    assert not np.allclose(cam.eye, before.eye)
    driver.fire(ex.interactor, f"{button}ButtonReleaseEvent")
    ex.input.throttle = True


def test_a_wheel_zoom_moves_both_views_identically(fresh):
    ex = fresh
    image0 = ex.image_view.buffer.copy()
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    driver.wheel(ex, (vx0 + vx1) / 2, (vy0 + vy1) / 2, forward=True)
    c = ex.rens.scene.GetActiveCamera()
    cam = scene_camera(ex.state.scene)
    assert ex.state.scene.look_at is not None
    np.testing.assert_allclose(c.GetPosition(), cam.eye, atol=1e-9)
    np.testing.assert_allclose(c.GetFocalPoint(), cam.target, atol=1e-9)
    assert not np.array_equal(image0, ex.image_view.buffer)  # the CPU image zoomed too
    # a point of the surface lands on the same spot of both pictures
    p = ex.derived(ex.state).probe_vectors["point"]
    x, y = driver.world_to_display(ex.rens.scene, p)
    px0, py0, px1, py1 = ex.layout.pictures["scene"]
    u, v, _ = cam.project(p, *SIZE)
    assert abs((x - px0) / (px1 - px0) * SIZE[0] - u) < 0.6 and abs((py1 - y) / (py1 - py0) * SIZE[1] - v) < 0.6


def test_the_top_view_stays_orthographic_when_zoomed_and_turned(fresh):
    """The wheel shrinks an orthographic view's height (VTK's Dolly would do nothing), a turn keeps
    the projection, both views keep the same camera, and Home goes back to the preset."""
    ex = fresh
    ex.apply(base_state(surface="plane", camera="top"))
    h0 = scene_camera(ex.state.scene).ortho_height
    image0 = ex.image_view.buffer.copy()
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    cx, cy = (vx0 + vx1) / 2, (vy0 + vy1) / 2
    driver.wheel(ex, cx, cy, forward=True)
    cam = scene_camera(ex.state.scene)
    c = ex.rens.scene.GetActiveCamera()
    assert cam.orthographic and c.GetParallelProjection()
    assert cam.ortho_height == pytest.approx(h0 / 1.1)
    assert not np.array_equal(image0, ex.image_view.buffer)
    p = ex.derived(ex.state).probe_vectors["point"]  # the same spot of both pictures
    x, y = driver.world_to_display(ex.rens.scene, p)
    px0, py0, px1, py1 = ex.layout.pictures["scene"]
    u, v, _ = cam.project(p, *SIZE)
    assert abs((x - px0) / (px1 - px0) * SIZE[0] - u) < 0.6 and abs((py1 - y) / (py1 - py0) * SIZE[1] - v) < 0.6
    driver.drag(ex, (cx, cy), (cx + 25, cy + 10))
    cam = scene_camera(ex.state.scene)
    assert cam.orthographic and c.GetParallelProjection() and cam.ortho_height == pytest.approx(h0 / 1.1)
    driver.press_key(ex, "Home")
    assert ex.state.scene.look_at is None and ex.state.scene.ortho_height is None


def test_the_amplitude_slider_is_live_while_dragged(fresh):
    ex = fresh
    for technique in ("blinn", "normal-map", "emboss"):
        ex.apply(ex.state.with_scene(technique=technique))
        a = 0.5 * ex.state.amplitude_range[1]
        driver.set_slider(ex, "amplitude", a, event="InteractionEvent")
        assert ex.state.scene.effective_amplitude == pytest.approx(a), technique


# ---------------------------------------------------------------- defects 3, 4, 10: live lessons


def test_lesson_caption_is_at_least_as_large_as_the_widget_labels():
    ex, st = open_lesson("emboss", window_size=(1400, 860), off_screen=True, step=2)
    try:
        ex.screenshot()
        lay = ex.layout
        assert lay.caption is not None and lay.caption_font >= lay.control_font
        assert ex.panel.font >= lay.control_font  # legend and readout too
        label = [0.0] * 4
        ex.sliders["amplitude"].label.GetBoundingBox(ex.rens.controls, label)
        heights = ex.band.heights()
        kinds = [k for k, _ in ex.band.shown]
        assert "formula" in kinds  # the formula is typeset, on a line of its own
        text_heights = [h for h, k in zip(heights, kinds) if k == "text"]
        assert min(text_heights) >= 0.9 * (label[3] - label[2])
        # the caption band lies above the views, across the window
        assert all(v[3] <= lay.caption[1] for v in lay.views.values()) and lay.caption[2] == 1400
    finally:
        ex.close()


def test_live_captions_talk_about_what_is_on_screen():
    for cls in discover():
        for step in Stepper(cls.name).steps:
            pictures = [p for p in step.panels if p.kind in ("cpu", "error", "pixels", "vtk", "picture", "plot")]
            if len(pictures) > 1:
                assert step.live_caption != step.caption, (cls.name, step.name)
    steps = Stepper("emboss").steps
    assert "pictures agree" not in steps[1].live_caption.split("Pick")[0]
    assert "not a broken render" in steps[2].live_caption


def test_past_the_last_step_and_before_the_first_the_window_says_so():
    ex, st = open_lesson("emboss", window_size=WINDOW, off_screen=True, step=1)
    try:
        driver.press_key(ex, "b")
        assert st.index == 0 and "first step" in ex.state.notice
        n = len(st.steps)
        for _ in range(n - 1):
            driver.press_key(ex, "n")
        assert st.index == n - 1 and ex.state.notice is None
        driver.press_key(ex, "n")
        assert st.index == n - 1 and "last step" in ex.state.notice
        assert ex.panel.notice.GetVisibility()
        driver.press_key(ex, "r")
        assert st.index == 0 and ex.state.scene == st.steps[0].shown.scene
        assert ex.errors == []
    finally:
        ex.close()


def test_a_live_step_moves_a_hidden_probe_into_sight():
    for step in (4, 5):  # the far side of the sphere; a close-up of the plane
        ex, st = open_lesson("emboss", window_size=WINDOW, off_screen=True, step=step)
        try:
            assert ex.image_view.marker_visible, step
            assert any(lab.GetVisibility() for lab in ex.scene_view.labels.values())
            assert_glyphs_inside(ex)
        finally:
            ex.close()



def test_a_deferred_lesson_window_moves_the_probe_once_its_first_picture_is_made():
    """A first run's lesson window opens before its picture: the step's probe (here on the far side)
    is checked when the picture comes, and ends where the window opened directly puts it."""
    direct, _ = open_lesson("emboss", window_size=WINDOW, off_screen=True, step=4)
    ex, st = open_lesson("emboss", window_size=WINDOW, off_screen=True, step=4, defer_picture=True)
    try:
        assert ex.picture_pending and ex.frame is None and ex.renderer.memo.computed["raster"] == 0
        assert ex.state.probe == st.current.probe  # not moved yet: no picture to see it in
        ex.make_first_picture()
        assert ex.state == direct.state and ex.image_view.marker_visible
        np.testing.assert_array_equal(ex.image_view.buffer, direct.image_view.buffer)
        assert ex.errors == []
    finally:
        ex.close()
        direct.close()


# ---------------------------------------------------------------- --projector


def test_projector_has_bigger_text_and_thicker_arrows_with_the_same_layout():
    desk = Explorer(base_state(), window_size=WINDOW, off_screen=True, controls=True)
    room = Explorer(base_state(), window_size=WINDOW, off_screen=True, projector=True)
    try:
        assert room.layout.font > desk.layout.font
        assert room.scene_view._arrow_source.GetShaftRadius() > desk.scene_view._arrow_source.GetShaftRadius()
        assert set(room.layout.views) == set(desk.layout.views) and set(room.layout.sliders) == set(desk.layout.sliders)
    finally:
        desk.close()
        room.close()


@pytest.mark.parametrize("window", [(420, 170), (640, 260), (1280, 520)])
def test_the_window_drawn_into_a_slide_has_no_text_under_11_px(window):
    """Issue 13: lessons draw the window into slides with fonts.SLIDE; its texts are never under 11 px,
    and a readout that does not fit keeps whole lines and ends in an ellipsis rather than being cut."""
    from explorer.app.sizes import SLIDE

    e = Explorer(base_state(), window_size=window, off_screen=True, controls=False, side=True, sizes=SLIDE)
    try:
        e.screenshot()
        p = e.panel
        actors = [p.legend_title, p.readout_title, p.readout, *[a for a in p.legend if a.GetVisibility()]]
        actors += [a.GetMapper() for a in e.scene_view.labels.values()]  # text mappers under 2D actors
        assert min(a.GetTextProperty().GetFontSize() for a in actors) >= 11
        lines = p.readout.GetInput().split("\n")
        assert lines[-1] in ("\u2026", "...") or len(lines) >= len(p.readout_lines)
    finally:
        e.close()


def test_n_and_b_outside_a_lesson_say_so(fresh):
    """Without a lesson ``n`` and ``b`` change nothing but say why, in the notice line."""
    from explorer.app.keymap import NO_LESSON

    for key in ("n", "b"):
        fresh.apply(fresh.state.replace(notice=None))
        before = fresh.state.replace(notice=None)
        driver.press_key(fresh, key)
        assert fresh.state.notice == NO_LESSON and fresh.state.replace(notice=None) == before
        assert fresh.panel.notice.GetVisibility() and fresh.panel.notice.GetInput() == NO_LESSON


def test_the_help_lists_every_mouse_button():
    from explorer.app.keymap import help_lines

    rows = dict(help_lines())
    assert "zoom" in rows["wheel"] and "pan" in rows["middle-drag"] and "zoom" in rows["right-drag"]


def _text_heights(ex) -> dict:
    """Rendered heights (pixels) of one text of each kind: panel legend and readout, slider title, toggle label,
    caption line, and the fonts of the arrows' labels in the 3D view and of the help."""
    ex.screenshot()

    def height(actor, renderer):
        b = [0.0] * 4
        actor.GetBoundingBox(renderer, b)
        return b[3] - b[2]

    p = ex.panel
    return {
        "legend": height(p.legend[0], ex.rens.side),
        "readout": p.readout.GetTextProperty().GetFontSize(),
        "slider": height(ex.sliders["azimuth"].label, ex.rens.controls),
        "toggle": height(ex.toggles["glyphs"].text, ex.rens.controls),
        "caption": max(ex.band.heights()),
        "label": ex.scene_view._label_px,
        "help": ex.help.font,
    }


def test_projector_scales_every_text_by_its_one_factor():
    """``--projector`` at a projector's 1920x1080: every text (legend, readout, slider titles, toggle labels,
    the caption, the arrows' labels, the help) is PROJECTOR_SCALE times its desk height, within a pixel's rounding;
    and the arrows and the probe grow by the same factor."""
    from explorer.app.sizes import PROJECTOR_SCALE

    caption = "The lecture's question: what does the picture light with? Its normal, read at the probe's pixel."
    desk = Explorer(base_state().replace(caption=caption), window_size=(1920, 1080), off_screen=True)
    room = Explorer(base_state().replace(caption=caption), window_size=(1920, 1080), off_screen=True, projector=True)
    try:
        d, r = _text_heights(desk), _text_heights(room)
        for kind in d:
            assert r[kind] == pytest.approx(PROJECTOR_SCALE * d[kind], rel=0.06, abs=1.5), (kind, d[kind], r[kind])
        lay = room.layout
        assert lay.font == round(PROJECTOR_SCALE * desk.layout.font) and lay.control_font == lay.font
        assert room.panel.font == lay.font and desk.panel.font == desk.layout.font  # the readout is not shrunk
        ratio = room.scene_view._arrow_source.GetTipRadius() / desk.scene_view._arrow_source.GetTipRadius()
        assert ratio == pytest.approx(PROJECTOR_SCALE) and room.scene_view._thickness == PROJECTOR_SCALE
        x0, y0, x1, y1 = lay.controls  # every widget inside the strip, left of the panel
        for (bx0, by0, bx1, by1), _ in lay.toggles.values():
            assert x0 <= bx0 and bx1 <= x1 and y0 <= by0 and by1 <= y1
        assert lay.side[0] >= x1 and not room.errors and not desk.errors
    finally:
        desk.close()
        room.close()
