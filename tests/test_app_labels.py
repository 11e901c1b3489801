"""The 3D view's arrows and labels, read as a class reads them (off screen): no label on any arrow's
shaft or head over every surface, preset camera and amplitude extreme; labels that follow the
legend; each arrow in its label's colour; arrows that never shrink below a readable length."""

import numpy as np
import pytest

pytest.importorskip("vtk")
pytest.importorskip("pyvista")

from app_util import explorer_fixtures  # noqa: E402
from explorer.app import driver  # noqa: E402
from explorer.app.onscreen import READABLE_LABELS, label_arrow_hits  # noqa: E402
from explorer.app.formulas import ARROWS  # noqa: E402
from explorer.render.camera import CAMERA_PRESETS  # noqa: E402
from explorer.surfaces import SURFACES  # noqa: E402

WINDOW = (1000, 520)
ex, fresh = explorer_fixtures(WINDOW)


def drawn_arrows(ex) -> dict:
    """Arrow name -> [shaft, head] segments in display pixels, read from what VTK draws: each visible arrow
    actor's matrix (start, vector, width) and the arrow source's radii, projected through the 3D view's
    renderer; each part only where it is in front of the eye and inside the viewport, its half width the
    widest on-screen radius there (as a pixel-sampled outline would show it)."""
    sv, ren = ex.scene_view, ex.rens.scene
    src = sv._arrow_source
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    cam = ren.GetActiveCamera()
    right = np.cross(np.subtract(cam.GetFocalPoint(), cam.GetPosition()), cam.GetViewUp())
    right /= np.linalg.norm(right)
    out = {}
    for name, actor in sv.arrows.items():
        if not actor.GetVisibility():
            continue
        m = np.array([[actor.GetUserMatrix().GetElement(i, j) for j in range(4)] for i in range(4)])
        start, vector, width = m[:3, 3], m[:3, 0], float(np.linalg.norm(m[:3, 1]))
        parts = []
        for (t0, t1), radius in (((0.0, 1 - src.GetTipLength()), src.GetShaftRadius()),
                                 ((1 - src.GetTipLength(), 1.0), src.GetTipRadius())):
            seen = []
            for t in np.linspace(t0, t1, 41):
                p = start + t * vector
                ren.SetWorldPoint(*p, 1.0)
                ren.WorldToDisplay()
                x, y, z = ren.GetDisplayPoint()
                ex_ = np.array(driver.world_to_display(ren, p + width * right))
                half = radius * float(np.hypot(*(ex_ - (x, y))))
                if 0 <= z <= 1 and vx0 - half <= x <= vx1 + half and vy0 - half <= y <= vy1 + half:
                    seen.append(((x, y), half))
            if seen:
                parts.append((seen[0][0], seen[-1][0], max(h for _, h in seen)))
        if parts:
            out[name] = parts
    return out


def assert_no_label_on_an_arrow(ex, where):
    boxes = ex.scene_view.label_boxes
    hits = label_arrow_hits(boxes, drawn_arrows(ex))
    assert hits == [], (where, hits, ex.glyph_scale)
    return boxes


@pytest.mark.parametrize("surface", list(SURFACES))
def test_no_label_covers_an_arrow_over_every_surface_camera_and_amplitude_extreme(fresh, surface):
    """Every label, L's included, against every drawn arrow's shaft and head (their widths as drawn), at the
    amplitude slider's ends, with and without the mistake (its N' twenty times too long), in every preset
    camera; and the labels that show name what the legend names (n with the mistake)."""
    ex = fresh
    shown = set()
    for camera in CAMERA_PRESETS:
        start = ex.state.with_surface(surface).with_scene(camera=camera)
        lo, hi = start.amplitude_range
        for amplitude in (lo, hi):
            for mistake in (False, True):
                ex.apply(start.with_scene(amplitude=amplitude, mistake=mistake))
                boxes = assert_no_label_on_an_arrow(ex, (camera, amplitude, mistake))
                shown |= set(boxes)
                n = ex.scene_view.labels["N"].GetMapper().GetInput()
                assert n == ("n" if mistake else "N")
                assert any(text.startswith(f"{n} = ") for text, _ in ex.legend_lines)  # the legend's own letter
    assert {"Ou", "Ov", "N", "D", "N'", "L"} <= shown


def test_no_label_covers_an_arrow_after_an_orbit_in_lesson_new_normal_at_the_largest_amplitude():
    from explorer.lesson.live import open_lesson

    e, stepper = open_lesson("new-normal", window_size=WINDOW, off_screen=True)
    try:
        driver.set_slider(e, "amplitude", e.state.amplitude_range[1])
        vx0, vy0, vx1, vy1 = e.layout.views["scene"]
        cx, cy = (vx0 + vx1) / 2, (vy0 + vy1) / 2
        for dx, dy in ((120, 0), (0, 80), (-200, -40)):
            driver.drag(e, (cx, cy), (cx + dx, cy + dy))
            assert "L" in e.scene_view.label_boxes or not e.scene_view.labels["L"].GetVisibility()
            assert_no_label_on_an_arrow(e, (dx, dy))
    finally:
        e.close()


def test_each_arrow_is_drawn_in_its_labels_colour(fresh):
    """One colour per arrow (formulas.ARROWS) for the actor and its label, and mostly ambient: the L arrow, whose
    sides face away from the lamp it points at, shows its pale yellow on screen, as its label does."""
    ex = fresh
    sv = ex.scene_view
    for name, (colour, _) in ARROWS.items():
        assert np.allclose(sv.arrows[name].GetProperty().GetColor(), colour)
        assert np.allclose(sv.labels[name].GetMapper().GetTextProperty().GetColor(), colour)
    img = ex.screenshot().astype(np.float64) / 255
    (x0, y0), (x1, y1), _ = drawn_arrows(ex)["L"][0]
    h = img.shape[0]
    samples = [img[int(round(h - 1 - (y0 + t * (y1 - y0)))), int(round(x0 + t * (x1 - x0)))] for t in (0.4, 0.5, 0.6)]
    seen = np.median(samples, axis=0)
    assert np.max(np.abs(seen - np.asarray(ARROWS["L"][0]))) < 0.2, seen


def test_after_a_pan_the_arrows_keep_a_readable_length_or_say_they_leave_the_view(fresh):
    """A pan that takes the probe towards the edge used to shrink every arrow 20x (a few pixels): N keeps
    READABLE_LABELS label heights on screen, and when that no longer fits the legend says the arrows leave
    the view; panning back brings them to full length."""
    ex = fresh
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    cx, cy = (vx0 + vx1) / 2, (vy0 + vy1) / 2
    full = drawn_arrows(ex)["N"]
    readable = READABLE_LABELS * 1.25 * ex.scene_view._label_px  # pixels
    for step in range(5):
        driver.drag(ex, (cx, cy), (cx + 60, cy), button="Middle")
        sv = ex.scene_view
        assert ex.glyph_scale == 1.0 or ex.glyph_scale * _side_on_n(ex) >= readable - 0.5, (step, ex.glyph_scale)
        assert sv.glyphs_outside == any("out of view" in text for text, _ in ex.legend_lines)
    assert ex.scene_view.glyphs_outside  # five pans of 60 px take the default probe past the edge
    for step in range(5):
        driver.drag(ex, (cx + 60, cy), (cx, cy), button="Middle")
    assert not ex.scene_view.glyphs_outside and not any("out of view" in t for t, _ in ex.legend_lines)
    np.testing.assert_allclose(drawn_arrows(ex)["N"][1][1], full[1][1], atol=2.0)


def _side_on_n(ex) -> float:
    """N's length on screen at scale 1, seen side-on at the probe (display pixels)."""
    sv = ex.scene_view
    start, vector, _ = sv._draws["N"]
    cam = ex.rens.scene.GetActiveCamera()
    right = np.cross(np.subtract(cam.GetFocalPoint(), cam.GetPosition()), cam.GetViewUp())
    right /= np.linalg.norm(right)
    a = driver.world_to_display(ex.rens.scene, start)
    b = driver.world_to_display(ex.rens.scene, start + np.linalg.norm(vector) * right)
    return float(np.hypot(b[0] - a[0], b[1] - a[1]))
