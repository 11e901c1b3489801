"""The app's pure parts: its one state, what each layer reads, the key map and the layout (no VTK)."""

import math

import numpy as np

import pytest

from _core_util import assert_no_vtk_after
from explorer.app.keymap import KEYMAP, RESERVED, VTK_DEFAULT_KEYS, apply_key, help_lines
from explorer.app.layout import STRIP_FONTS, TOGGLES, compute_layout
from explorer.app.layers import layer_keys, layers_to_update
from explorer.app.state import DEFAULT_PROBE, AppState, is_finite_state
from explorer.scene import Scene


def _changed(a: AppState, b: AppState, panes="both") -> set:
    ka, kb = layer_keys(a, panes), layer_keys(b, panes)
    return {k for k in ka if ka[k] != kb[k]}


def test_app_package_and_explore_command_import_without_vtk():
    assert_no_vtk_after("import explorer.app, explorer.app.state, explorer.app.layout, explorer.app.keymap, "
                        "explorer.app.typeset, explorer.app.formulas, explorer.app.window, "
                        "explorer.commands.explore, explorer.bench.app, explorer.app.sizes, explorer.app.colours, "
                        "explorer.app.onscreen, explorer.app.side_panel, explorer.app.help_overlay, "
                        "explorer.app.widget_specs, explorer.app.vtk_widgets, explorer.app.events, "
                        "explorer.app.view3d, explorer.app.view2d, "
                        "explorer.cli\nexplorer.cli.build_parser().format_help()\n")


def test_layers_to_update_from_the_keys_last_drawn():
    s = AppState()
    keys = layer_keys(s, "scene")
    assert layers_to_update({}, keys) == list(keys)  # the first drawing: every layer, hidden ones too
    assert keys["image"] is None and layers_to_update(keys, keys) == []
    lit = s.with_light_angles(azimuth=20.0)
    new = layer_keys(lit, "scene")
    assert set(layers_to_update(keys, new)) == _changed(s, lit, "scene") and "light" in _changed(s, lit, "scene")
    assert layers_to_update(keys, keys, redo=("marker", "image")) == ["image", "marker"]  # in the layers' order
    both = layer_keys(s)
    assert layers_to_update(both, both, full_picture=True) == ["image"]  # a preview at rest: the full picture
    assert layers_to_update(both, both, redo=("image",), full_picture=True) == ["image"]


def test_moving_the_light_touches_only_light_dependent_layers():
    s = AppState()
    changed = _changed(s, s.with_light_angles(azimuth=20.0, elevation=50.0))
    assert changed == {"light", "image", "marker", "readout"}


def test_moving_the_probe_does_not_touch_the_image_or_the_surface():
    s = AppState()
    changed = _changed(s, s.replace(probe=(0.2, 0.4)))
    assert "image" not in changed and "surface" not in changed and "camera" not in changed
    assert {"probe", "glyphs", "marker", "readout"} <= changed


def test_changing_the_technique_touches_neither_mesh_nor_glyphs():
    s = AppState()
    changed = _changed(s, s.with_scene(technique="emboss"))
    assert changed == {"image", "marker", "readout"}


def test_hidden_layers_have_no_key():
    s = AppState(glyphs=False, field=False, texture="none")
    keys = layer_keys(s)
    assert keys["glyphs"] is None and keys["field"] is None and keys["texture"] is None
    assert layer_keys(s, panes="scene")["image"] is None
    assert layer_keys(s, panes="image")["surface"] is None
    # a hidden layer stays unchanged whatever its inputs do
    assert layer_keys(s.with_scene(amplitude=0.05))["field"] is None


def test_displaced_surface_key_follows_the_amplitude_only_when_shown():
    s = AppState()
    assert layer_keys(s)["surface"] == layer_keys(s.with_scene(amplitude=0.03))["surface"]
    d = s.replace(displaced=True)
    assert layer_keys(d)["surface"] != layer_keys(d.with_scene(amplitude=0.03))["surface"]


def test_state_validates_its_fields():
    with pytest.raises(ValueError, match="probe"):
        AppState(probe=(float("nan"), 0.5))
    with pytest.raises(ValueError, match="texture"):
        AppState(texture="bump")
    with pytest.raises(ValueError, match="parametric surface"):
        AppState(scene=Scene(surface="mesh", mesh_path="x.obj"))
    assert AppState(probe=(2.0, -1.0)).probe == (1.0, 0.0)  # clamped into [0, 1]^2
    assert AppState(scene=Scene(surface="torus")).probe == DEFAULT_PROBE["torus"]


@pytest.mark.parametrize("az, el", [(-60, 35), (0, 0), (179, 89), (-179.5, -10), (90, 90)])
def test_light_angles_round_trip(az, el):
    s = AppState().with_light_angles(az, el)
    a, e = s.light_angles
    assert math.isclose(e, el, abs_tol=1e-9)
    if abs(el) < 90:
        assert math.isclose((a - az + 180) % 360 - 180, 0.0, abs_tol=1e-9)


def test_surface_change_resets_camera_amplitude_and_probe():
    s = AppState().with_scene(amplitude=0.02, look_at=((3, 0, 0), (0, 0, 0), (0, 0, 1)))
    t = s.with_surface("plane")
    assert t.scene.look_at is None and t.scene.amplitude is None and t.probe == DEFAULT_PROBE["plane"]


def test_keymap_avoids_vtk_and_pyvista_defaults_and_reserves_lesson_keys():
    assert not set(KEYMAP) & set(VTK_DEFAULT_KEYS)
    assert not set(KEYMAP) & set(RESERVED)
    labels = " ".join(k for k, _ in help_lines())
    assert "n  b" in labels and "h" in labels


@pytest.mark.parametrize("key", sorted(KEYMAP))
def test_every_shortcut_gives_a_valid_finite_state(key):
    s = AppState()
    for _ in range(12):  # cycling keys wrap around, stepping keys clamp
        s = apply_key(s, key)
        assert isinstance(s, AppState) and is_finite_state(s)
    assert apply_key(AppState(), "F13") is None


def test_amplitude_keys_stay_in_the_slider_range():
    s = AppState()
    lo, hi = s.amplitude_range
    for _ in range(40):
        s = apply_key(s, "bracketright")
    assert math.isclose(s.scene.effective_amplitude, hi)
    for _ in range(200):
        s = apply_key(s, "bracketleft")
    assert lo <= s.scene.effective_amplitude < hi / 1000


def _overlap(a, b):
    return min(a[2], b[2]) - max(a[0], b[0]) > 0.5 and min(a[3], b[3]) - max(a[1], b[1]) > 0.5


@pytest.mark.parametrize("size", [(600, 300), (1200, 600), (1280, 680), (1920, 1080), (1024, 768), (800, 800),
                                  (1600, 1000)])
@pytest.mark.parametrize("panes", ["both", "scene", "image"])
@pytest.mark.parametrize("controls", [True, False])
def test_layout_parts_never_overlap_and_pictures_keep_the_image_aspect(size, panes, controls):
    for aspect, caption in ((1.0, None), (4 / 3, None), (1.0, "7. A lesson  [2/5 x]\nA caption that wraps " * 4)):
        lay = compute_layout(*size, aspect=aspect, panes=panes, controls=controls, caption=caption)
        rects = list(lay.views.values()) + [r for r in (lay.side, lay.controls, lay.caption) if r is not None]
        for i, a in enumerate(rects):
            assert 0 <= a[0] < a[2] <= size[0] + 1e-6 and 0 <= a[1] < a[3] <= size[1] + 1e-6
            for b in rects[i + 1:]:
                assert not _overlap(a, b), (a, b)
        for name, r in lay.pictures.items():
            v = lay.views[name]
            assert math.isclose((r[2] - r[0]) / (r[3] - r[1]), aspect, rel_tol=1e-9)
            assert v[0] == r[0] and v[2] == r[2] and v[1] <= r[1] + 1e-9 and r[3] <= v[3] + 1e-9
            assert math.isclose(r[1] - v[1], v[3] - r[3], abs_tol=1e-6)  # centred in the view's height
        # every pixel belongs to some part (no unpainted gap)
        area = sum((r[2] - r[0]) * (r[3] - r[1]) for r in rects)
        assert math.isclose(area, size[0] * size[1], rel_tol=1e-6)
        if controls:
            cx0, cy0, cx1, cy1 = lay.controls
            # the strip is as tall as its widgets need: the views take the rest of the height
            assert cy1 - cy0 <= STRIP_FONTS * lay.font + 1
            for v in lay.views.values():
                assert v[1] == cy1 and v[3] == (lay.caption[1] if lay.caption else size[1])
            for name, (title, (p0, p1)) in lay.sliders.items():
                assert cx0 <= p0[0] < p1[0] <= cx1 and cy0 <= p0[1] <= cy1 and title[1] <= cy1
            boxes = [lay.toggles[n][0] for n in TOGGLES]
            assert all(b[0] >= 0 and b[2] <= size[0] and b[1] >= 0 for b in boxes)
            ends = [lay.toggles[n][1][0] for n in TOGGLES]
            assert ends == sorted(ends)
            if caption:
                assert lay.caption_font >= lay.control_font and lay.caption_lines


def test_font_grows_with_the_window():
    small, big = compute_layout(600, 300).font, compute_layout(1920, 1080).font
    assert big >= 2.5 * small and compute_layout(1200, 600).font >= 15


def test_fit_scale_is_the_largest_that_keeps_every_tip_inside():
    from explorer.app.onscreen import fit_scale, project
    from explorer.render.context import scene_camera
    from explorer.scene import Scene

    cam = scene_camera(Scene())
    origin = np.array([0.0, 0.0, 1.0])
    starts = {"N": origin, "D": origin + np.array([0.0, 0.0, 0.6]), "N'": origin}
    vectors = {"N": np.array([0.0, 0.0, 0.6]), "D": np.array([2.5, 0.0, 0.0]), "N'": np.array([2.5, 0.0, 0.6])}
    bounds = (0.0, 0.0, 200.0, 200.0)
    k = fit_scale(cam, starts, vectors, (200, 200), bounds)
    assert 0.05 < k < 1

    def tips(scale):
        return project(cam, [origin + scale * (starts[n] - origin + vectors[n]) for n in vectors], (200, 200))

    inside = lambda p: bool(np.all((p >= 0) & (p <= 200)))  # noqa: E731
    assert inside(tips(k)) and not inside(tips(min(1.0, 1.02 * k)))
    small = {n: 0.01 * v for n, v in vectors.items()}
    small_starts = {"N": origin, "D": origin + small["N"], "N'": origin}
    assert fit_scale(cam, small_starts, small, (200, 200), bounds) == 1.0  # nothing to shrink


@pytest.mark.parametrize("k, says", [(1.0, None), (0.997, None), (0.994, "0.99"), (0.5, "0.50")])
def test_the_legend_names_the_arrows_scale_only_when_it_shows_below_one(k, says):
    """'arrows scaled 1.00x to fit' would contradict itself: a scale that rounds to 1.00 is drawn to scale."""
    from explorer.app.formulas import legend_lines

    scaled = [t for t, _ in legend_lines(False, False, True, False, k) if "scaled" in t]
    assert scaled == ([] if says is None else [f"arrows scaled {says}\u00d7 to fit"])
