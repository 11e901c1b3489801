"""Live lessons show what their captions say (off screen, the n key as a user presses it): each step's
scene, technique and toggles are those of the slide picture it declares it shows
(:class:`explorer.lesson.base.LiveView`), a caption that speaks of the error map, the mistake, a dashed
axis or the rotation's numbers gets them on screen, and the caption band keeps every character."""

import numpy as np
import pytest

pytest.importorskip("vtk")
pytest.importorskip("pyvista")

from explorer.app import driver  # noqa: E402
from explorer.app.onscreen import label_arrow_hits  # noqa: E402
from explorer.app.typeset import BAR  # noqa: E402
from explorer.lesson import discover  # noqa: E402
from explorer.lesson.live import LIVE_TOGGLES, attach  # noqa: E402
from test_app_labels import drawn_arrows  # noqa: E402

WINDOW = (1000, 560)
LESSONS = [cls.name for cls in discover()]

# words of a caption -> what the live state must then show (checked beside the declared view)
SAYS = {
    "angle to the exact normal": lambda ex: ex.state.error_map,
    "unit n + d": lambda ex: ex.state.scene.mistake,
    "classic mistake": lambda ex: ex.state.scene.mistake,
    "dashed": lambda ex: bool(ex.state.marks) and all(line.GetVisibility() for line, _ in ex.scene_view.mark_actors)
    and any(n.startswith("mark") for n in ex.scene_view.label_boxes),
    "euler": lambda ex: "quaternion q (4) = (" in ex.state.caption and "matrix R (9 numbers) = [" in ex.state.caption,
}


@pytest.fixture(scope="module")
def ex():
    from explorer.app.state import AppState
    from explorer.app.window import Explorer

    e = Explorer(AppState(), window_size=WINDOW, off_screen=True)
    yield e
    e.close()


@pytest.mark.parametrize("name", LESSONS)
def test_every_live_step_sets_the_scene_and_toggles_its_caption_names(ex, name):
    stepper = attach(ex, name)
    for i, step in enumerate(stepper.steps):
        if i:
            driver.press_key(ex, "n")
        assert stepper.index == i
        view = step.shown
        where = (name, step.name)
        assert ex.state.scene == view.scene, where  # technique, mistake, green, samples... of the shown picture
        for toggle, value in {**LIVE_TOGGLES, **view.toggles}.items():
            assert getattr(ex.state, toggle) == value, (where, toggle)
        if view.marks is not None:
            assert ex.state.marks == ex.state.replace(marks=view.marks(view.scene, ex.state.probe)).marks, where
        else:
            assert ex.state.marks == () and ex.scene_view.mark_actors == [], where
        if view.numbers is not None:
            for line in view.numbers(view.scene, ex.state.probe):
                assert line in ex.state.caption, where
        caption = step.live_caption.lower()
        for words, shown in SAYS.items():
            if words in caption:
                assert shown(ex), (where, words)
        pictures = [p for p in step.panels if p.kind in ("cpu", "error", "pixels", "vtk", "picture", "plot")]
        if len(pictures) > 1 and not step.live:  # the caption says which of the slide's pictures is live
            assert f"Live: {view.label or 'this step'}" in ex.state.caption, where
        assert_caption_drawn_whole(ex, where)
        assert label_arrow_hits(ex.scene_view.label_boxes, drawn_arrows(ex)) == [], where  # the marks' labels too


def assert_caption_drawn_whole(ex, where):
    """Every character of the caption's text lines reaches VTK, "|" as the bar VTK does not eat (a plain "|"
    is MathText's column separator there)."""
    band = ex.band
    texts = [line for kind, line in band.shown if kind == "text"]
    drawn = [a.GetInput() for a, (kind, _) in zip(band.actors, band.shown) if kind == "text"]
    assert not any("|" in d for d in drawn), where
    assert [d.replace(BAR, "|") for d in drawn] == texts, where
    words = " ".join(texts).split()
    expected = " ".join(x for x in ex.state.caption.splitlines() if not x.strip().startswith("$")).split()
    assert words == expected[:len(words)] and len(words) >= min(len(expected), 20), where


def test_new_normal_steps_4_and_5_show_the_mistake_and_its_error_map(ex):
    stepper = attach(ex, "new-normal")
    for _ in range(3):
        driver.press_key(ex, "n")
    assert stepper.current.name == "mistake" and ex.state.scene.mistake and not ex.state.error_map
    shaded = ex.image_view.buffer.copy()
    driver.press_key(ex, "n")
    assert stepper.current.name == "mistake-error" and ex.state.scene.mistake and ex.state.error_map
    assert not np.array_equal(shaded, ex.image_view.buffer)  # the error map on screen, not the shaded picture


def test_a_bar_in_the_caption_is_drawn_as_a_bar():
    """VTK draws 'N / |N|' as 'N /N' (it drops a plain bar); the band's text is as wide as with the bar glyph and
    wider than without bars."""
    import vtk

    from explorer.app.typeset import plain, style_text

    ren = vtk.vtkRenderer()
    rw = vtk.vtkRenderWindow()
    rw.SetOffScreenRendering(1)
    rw.AddRenderer(ren)
    rw.SetSize(400, 100)

    def width(text):
        a = vtk.vtkTextActor()
        a.SetInput(text)
        style_text(a.GetTextProperty(), 24, (1, 1, 1))
        ren.AddViewProp(a)
        rw.Render()
        box = [0.0] * 4
        a.GetBoundingBox(ren, box)
        ren.RemoveViewProp(a)
        return box[1] - box[0]

    with_bars, without = width(plain("N / |N|", True)), width("N / N")
    assert with_bars > without + 6
