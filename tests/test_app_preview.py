"""Coarser CPU pictures while the camera moves (explorer.app.preview): when, how coarse, what is shown,
and the full picture back on release or after the wheel's pause (issue 10, off screen)."""

import time

import numpy as np
import pytest

from explorer.app.preview import MAX_FACTOR, MIN_PIXELS, PreviewPolicy, preview_size
from explorer.scene import Scene

# ---------------------------------------------------------------- the policy (pure)


def sized(w, h=None, **fields):
    return Scene(size=(w, h or w), **fields)


def policy(full_ms, vtk_ms, scene=None):
    p = PreviewPolicy()
    p.measured(scene or sized(512), full_ms / 1e3)
    p.vtk_frames.extend(t / 1e3 for t in vtk_ms)
    return p


def test_full_picture_unless_moving_and_dearer_than_vtks_frame():
    s = sized(512)
    dear = policy(40.0, [9.0, 10.0, 30.0])  # budget: the median, 10 ms
    assert dear.budget() == pytest.approx(0.010)
    assert dear.factor(True, s) == 2  # ceil(sqrt(40 / 10))
    assert dear.factor(True, s.replace(light=s.light.from_angles(10, 20), amplitude=0.03)) == 2  # same cost
    assert dear.factor(False, s) == 1  # at rest: always the full picture
    assert dear.factor(True, s, error_map=True) == 1  # the error map is read, not glanced at
    assert dear.factor(True, s.replace(technique="normal-map")) == 1  # not measured on this one: full, measured
    assert policy(9.0, [10.0]).factor(True, s) == 1  # within VTK's frame: full
    assert policy(40.0, []).factor(True, s) == 1  # no VTK frame measured yet
    assert PreviewPolicy().factor(True, s) == 1  # no full re-render measured yet
    off = policy(40.0, [10.0])
    off.enabled = False
    assert off.factor(True, s) == 1


def test_the_budget_is_what_vtks_frame_leaves_the_picture():
    """A camera step's other CPU work (the 3D layers, the panel, the copy) comes out of VTK's frame: the whole
    step then costs the CPU no more than VTK's drawing (issue 10: every row <= 2x the bare redraw)."""
    s = sized(512)
    p = policy(9.0, [10.0])
    assert p.factor(True, s) == 1  # 9 ms within VTK's 10
    for seconds, rendering in ((0.013, 0.010), (0.0125, 0.009), (0.020, 0.0175)):  # 3, 3.5 and 2.5 ms besides
        p.step_measured(seconds, rendering)
    assert p.budget() == pytest.approx(0.007)  # 10 ms less the median 3 ms
    assert p.factor(True, s) == 2  # 9 ms no longer fits in 7: ceil(sqrt(9 / 7))
    assert policy(6.9, [10.0]).factor(True, s) == 1
    p.step_measured(0.004, 0.020)  # never less than nothing
    assert min(p.step_extras) == 0.0
    swamped = policy(9.0, [10.0])
    swamped.step_measured(0.011, 0.0)  # the rest of the step alone costs more than VTK's frame: the coarsest
    assert swamped.budget() < 0 and swamped.factor(True, s) == MAX_FACTOR


def test_the_factor_grows_with_the_cost_and_stops_at_the_limits():
    big = sized(4096)
    assert [policy(c, [10.0], big).factor(True, big) for c in (10.1, 40.0, 40.1, 90.1, 1e4)] == \
        [2, 2, 3, 4, MAX_FACTOR]
    narrow = sized(3 * MIN_PIXELS + 5, 4096)
    assert policy(1e4, [10.0], narrow).factor(True, narrow) == 3  # never below MIN_PIXELS a side
    narrower = sized(2 * MIN_PIXELS - 1, 4096)
    assert policy(1e4, [10.0], narrower).factor(True, narrower) == 1


@pytest.mark.parametrize("size, k", [((512, 512), 2), ((511, 300), 2), ((200, 150), 3), ((7, 5), 4)])
def test_a_preview_enlarged_covers_the_picture(size, k):
    w, h = preview_size(size, k)
    assert w * k >= size[0] > (w - 1) * k and h * k >= size[1] > (h - 1) * k


# ---------------------------------------------------------------- in the window

pytest.importorskip("vtk")
pytest.importorskip("pyvista")

from app_util import base_state, explorer_fixtures  # noqa: E402
from explorer.app import driver  # noqa: E402
from explorer.render.context import scene_camera  # noqa: E402

BIG = (200, 150)  # 2 x MIN_PIXELS fits: a 1/2 preview is 100 x 75
ex, fresh = explorer_fixtures((800, 400))


def made_slow(ex, full_cost=1.0):
    """The window's scene costs ``full_cost`` s a full re-render; VTK's frame 10 ms and a camera step's other
    CPU work 1 ms (full deques: the few real frames and steps a test adds do not move the medians)."""
    ex.preview.measured(ex.state.scene, full_cost)
    ex.preview.vtk_frames.clear()
    ex.preview.vtk_frames.extend([0.01] * ex.preview.vtk_frames.maxlen)
    ex.preview.step_extras.clear()
    ex.preview.step_extras.extend([0.001] * ex.preview.step_extras.maxlen)


@pytest.fixture
def slow(fresh):
    """The window on a BIG picture whose full re-render is (made out to be) 100x VTK's frame."""
    fresh.apply(base_state().with_scene(size=BIG))
    fresh.input.throttle = False
    made_slow(fresh)
    yield fresh
    fresh.input.throttle = True
    fresh.input.wheel_until = 0.0
    fresh.preview.enabled = True


def shown(ex):
    """What the image actor shows, as rows from the top: the full buffer, or the preview's."""
    iv = ex.image_view
    image = iv.actor.GetMapper().GetInput()
    return (iv.buffer if image is iv._image else iv.preview_buffer)[::-1]


def rgb8(frame):
    return np.clip(frame.rgb * np.float32(255) + np.float32(0.5), 0, 255).astype(np.uint8)


def assert_preview_over_the_picture(ex, k):
    """The preview's pixel (i, j) sits at the centre of the full pixels it stands for, k i .. k i + k - 1."""
    image, (w, h) = ex.image_view.actor.GetMapper().GetInput(), ex.frame.scene.size
    full_h = ex.state.scene.size[1]
    assert image.GetDimensions()[:2] == (w, h) and image.GetSpacing()[:2] == (k, k)
    for i, j in ((0, 0), (w - 1, h - 1), (3, 5)):
        x, y, _ = image.GetPoint(i + (h - 1 - j) * w)  # buffer rows count from the bottom
        assert x == pytest.approx(k * i + (k - 1) / 2) and y == pytest.approx(full_h - 1 - (k * j + (k - 1) / 2))


def scene_centre(ex):
    vx0, vy0, vx1, vy1 = ex.layout.views["scene"]
    return (vx0 + vx1) / 2, (vy0 + vy1) / 2


def test_an_orbit_shows_previews_while_dragged_and_the_full_picture_on_release(slow):
    ex = slow
    x, y = scene_centre(ex)
    driver.mouse(ex, x, y, "MouseMoveEvent")
    driver.mouse(ex, x, y, "LeftButtonPressEvent")
    driver.mouse(ex, x + 40, y + 5, "MouseMoveEvent")  # the button is still down
    assert ex.preview_factor == 2
    s = ex.state.scene
    assert ex.frame.scene.size == (100, 75) and ex.frame.scene == s.replace(size=(100, 75))  # same camera
    c = ex.rens.scene.GetActiveCamera()
    np.testing.assert_allclose(c.GetPosition(), scene_camera(s).eye, atol=1e-9)  # both views, one camera
    np.testing.assert_array_equal(shown(ex), rgb8(ex.frame))
    assert_preview_over_the_picture(ex, 2)  # the picture keeps its place and size
    driver.mouse(ex, x + 40, y + 5, "LeftButtonReleaseEvent")
    assert ex.preview_factor == 1 and ex.frame.scene == ex.state.scene == s  # the full picture, same camera
    assert ex.image_view.buffer.shape == (150, 200, 3)
    np.testing.assert_array_equal(shown(ex), rgb8(ex.frame))
    assert 0 < ex.preview.full_cost < 1.0  # the release's full re-render measured the real cost


def test_a_wheel_zoom_shows_previews_until_its_pause(slow):
    ex = slow
    x, y = scene_centre(ex)
    driver.wheel(ex, x, y, forward=True)
    driver.wheel(ex, x, y, forward=True)
    assert ex.input.camera_moving and ex.preview_factor == 2
    assert ex.frame.scene == ex.state.scene.replace(size=(100, 75))
    ex.refine()
    assert ex.preview_factor == 2  # the zoom is still going on
    ex.input.end_zoom()  # its pause is over (the window's timer calls this, even if it fires a little early)
    assert ex.preview_factor == 1 and ex.frame.scene == ex.state.scene
    np.testing.assert_array_equal(shown(ex), rgb8(ex.frame))


def test_camera_steps_measure_their_other_cpu_work(slow, monkeypatch):
    """Each step of a drag or zoom records what it cost the CPU besides the renderer (the previews' budget
    takes it out of VTK's frame); a change of anything but the camera records nothing."""
    ex = slow
    x, y = scene_centre(ex)
    ex.preview.step_extras.clear()
    renders = []
    render = ex.renderer.render
    monkeypatch.setattr(ex.renderer, "render", lambda scene: renders.append(scene) or render(scene))
    driver.press_key(ex, "Left")  # the light
    assert not ex.preview.step_extras
    t = time.perf_counter()
    driver.wheel(ex, x, y, forward=True)
    whole = time.perf_counter() - t
    assert len(renders) == 2 and len(ex.preview.step_extras) == 1  # one step, one picture
    assert 0.0 < ex.preview.step_extras[0] < whole - ex.render_seconds  # without its picture nor VTK's frame
    driver.mouse(ex, x, y, "MouseMoveEvent")
    driver.mouse(ex, x, y, "LeftButtonPressEvent")
    for dx in (10, 20, 30):
        driver.mouse(ex, x + dx, y, "MouseMoveEvent")
    driver.mouse(ex, x + 30, y, "LeftButtonReleaseEvent")
    assert len(ex.preview.step_extras) == 1 + 3  # the release's full picture is not a step of the drag


def test_any_change_after_the_pause_brings_the_full_picture(slow):
    ex = slow
    x, y = scene_centre(ex)
    driver.wheel(ex, x, y, forward=False)
    assert ex.preview_factor == 2
    ex.input.wheel_until = 0.0  # no timer off screen: the pause ends, then a light key
    driver.press_key(ex, "Left")
    assert ex.preview_factor == 1 and ex.frame.scene == ex.state.scene


def test_a_click_on_the_image_after_a_zoom_picks_on_the_full_picture(slow):
    ex = slow
    x, y = scene_centre(ex)
    driver.wheel(ex, x, y, forward=True)
    assert ex.preview_factor == 2
    driver.click_image_pixel(ex, 100, 75)
    assert ex.preview_factor == 1 and ex.frame.scene.size == BIG
    assert ex.state.probe != base_state().probe


def test_no_previews_when_the_full_picture_keeps_up_or_the_error_map_is_on(slow):
    ex = slow
    x, y = scene_centre(ex)
    ex.apply(ex.state.replace(error_map=True))
    driver.drag(ex, (x, y), (x + 30, y))
    made_slow(ex)
    driver.wheel(ex, x, y, forward=True)
    assert ex.preview_factor == 1 and ex.frame.scene == ex.state.scene
    ex.apply(ex.state.replace(error_map=False))
    ex.input.wheel_until = 0.0
    made_slow(ex, full_cost=0.005)  # within the 9 ms VTK's 10 ms leave
    driver.wheel(ex, x, y, forward=True)
    assert ex.preview_factor == 1 and ex.frame.scene == ex.state.scene


def test_an_odd_sized_picture_gets_a_preview_in_place(slow):
    """201 x 151: the preview (101 x 76) reaches one full row and column past the picture's edge."""
    ex = slow
    ex.apply(ex.state.with_scene(size=(201, 151)))
    made_slow(ex)
    x, y = scene_centre(ex)
    driver.wheel(ex, x, y, forward=True)
    assert ex.preview_factor == 2 and ex.frame.scene.size == (101, 76)
    assert_preview_over_the_picture(ex, 2)
    np.testing.assert_array_equal(shown(ex), rgb8(ex.frame))
