"""The panel model: the readout states the picture's own N' at the probe's pixel, for every technique.

No VTK: the model is pure, and the window and the web page both draw it.
"""

import subprocess
import sys

import numpy as np
import pytest

from explorer.app.layers import AppContext
from explorer.app.panel_model import label_texts, panel_model
from explorer.app.state import AppState
from explorer.bump import angle_between
from explorer.memo import Memo
from explorer.render import Renderer
from explorer.scene import TECHNIQUE_NAMES

OPTIONS = [{}, {"normal_bits": 8}, {"green": "directx"}, {"renorm": "none"}, {"renorm": "cube"},
           {"vertex_8bit": True}, {"mip": True}, {"mistake": True}, {"samples": 2}]


@pytest.fixture(scope="module")
def views():
    return Renderer(), Memo(capacity=8)


def model_of(views, state):
    renderer, memo = views
    frame = renderer.render(state.scene)
    return frame, panel_model(state, AppContext(state, memo, renderer).probe_vectors, frame, "place")


def base(**scene):
    return AppState().with_scene(size=(128, 128), **scene)


def test_the_model_imports_no_vtk():
    code = "import sys, explorer.app.panel_model; print(any(m.split('.')[0] == 'vtk' or m.startswith('vtkmodules') " \
           "or m.startswith('pyvista') for m in sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "False"


@pytest.mark.parametrize("technique", TECHNIQUE_NAMES)
def test_the_readout_equals_the_pictures_buffers_at_the_probes_pixel(views, technique):
    for option in OPTIONS:
        state = base(technique=technique, **option)
        frame, model = model_of(views, state)
        rd = model.reading
        assert rd is not None and model.marker[2], option
        x, y, _ = model.marker
        assert (rd.col, rd.row) == (int(x), int(y))
        buf = frame.buffers()
        row, col = rd.row, rd.col
        assert buf["mask"][row, col]
        text = "\n".join(model.readout)
        assert rd.n_dot_l == pytest.approx(buf["n_dot_l"][row, col], abs=1e-12)
        assert f"in the picture: N\u2032\u00b7L = {rd.n_dot_l:.3f}" in text or f"shift = {rd.n_dot_l:.3f}" in text
        assert model.readout[1] == f"technique: {technique}"
        if technique == "emboss":
            assert rd.normal is None and "N_prime" not in buf and "no normal" in text
            continue
        np.testing.assert_allclose(rd.normal, buf["N_prime"][row, col], atol=1e-12)
        assert rd.error_deg == pytest.approx(buf["error_deg"][row, col], abs=1e-6), option
        assert f"\u2220(N\u2032, exact) = {rd.error_deg:.2f}\u00b0" in text.split("Blinn's arrows:")[0]
        if "N" in buf:  # the unbumped unit normal the picture was built on
            assert rd.base_angle == pytest.approx(float(angle_between(buf["N"][row, col], rd.normal)), abs=1e-9)
        assert f"\u2220(n, N\u2032) = {rd.base_angle:.2f}\u00b0" in text


def test_none_reads_n_and_every_option_moves_the_reading_where_it_moves_the_picture(views):
    _, none = model_of(views, base(technique="none"))
    assert none.reading.base_angle == pytest.approx(0.0, abs=1e-6)
    assert "\u2220(n, N\u2032) = 0.00\u00b0" in "\n".join(none.readout)
    for technique in ("blinn", "offset-map", "normal-map", "rotation", "displacement"):
        frame0, m0 = model_of(views, base(technique=technique))
        assert m0.reading.base_angle > 0.1, technique
        for option in OPTIONS[1:-1]:
            frame1, m1 = model_of(views, base(technique=technique, **option))
            r0, r1 = m0.reading, m1.reading
            here = (r0.row, r0.col) == (r1.row, r1.col)
            picture_moved = here and not np.array_equal(frame0.rgb[r0.row, r0.col], frame1.rgb[r1.row, r1.col])
            reading_moved = not np.allclose(r0.normal, r1.normal, atol=1e-9) or abs(r0.n_dot_l - r1.n_dot_l) > 1e-9
            if here:
                assert reading_moved == picture_moved, (technique, option)
    # the options the lecture names move the picture's N' (or its N'.L) on the normal map
    _, nm = model_of(views, base(technique="normal-map"))
    for option in ({"normal_bits": 8}, {"green": "directx"}, {"mistake": True}):
        assert not np.allclose(model_of(views, base(technique="normal-map", **option))[1].reading.normal,
                               nm.reading.normal, atol=1e-6), option
    ndl = {mode: model_of(views, base(technique="normal-map", renorm=mode))[1].reading.n_dot_l
           for mode in ("none", "normalize", "cube")}
    assert len({round(v, 6) for v in ndl.values()}) == 3


def test_the_arrows_stay_blinns_whatever_the_technique(views):
    lines = {t: model_of(views, base(technique=t))[1].readout for t in TECHNIQUE_NAMES}
    arrows = {t: ls[ls.index(next(x for x in ls if x.startswith("Blinn's arrows:"))):] for t, ls in lines.items()}
    assert all(a == arrows["blinn"] for a in arrows.values())
    assert arrows["blinn"][0] == "Blinn's arrows: N + D = N\u2032"


def test_a_hidden_probe_reads_no_pixel_and_says_so(views):
    state = base()
    renderer, memo = views
    frame = renderer.render(state.scene)
    vectors = AppContext(state, memo, renderer).probe_vectors
    model = panel_model(state, vectors, frame, (10.0, 10.0, False))
    assert model.reading is None and "(the probe is hidden in the image)" in model.readout
    assert not any(line.startswith("in the picture") for line in model.readout)
    assert panel_model(state, vectors, None, None).reading is None  # no picture shown: nothing to read


def test_labels_follow_the_legend_under_the_mistake(views):
    _, plain_model = model_of(views, base())
    _, mistake = model_of(views, base(mistake=True))
    assert plain_model.labels["N"] == "N" and mistake.labels["N"] == "n"
    assert mistake.legend[2][0].startswith("n = ") and plain_model.legend[2][0].startswith("N = ")
    assert label_texts(False, unicode_ok=False)["N'"] == "N'"


def test_a_preview_is_read_at_its_own_pixel_under_the_marker(views):
    """While the camera moves the picture is a preview with fewer pixels (explorer.app.preview): the marker,
    placed on the full-size picture, is read at the preview's pixel under it."""
    from explorer.app.panel_model import reading_at_marker

    renderer, memo = views
    state = base()
    full = renderer.render(state.scene)
    vectors = AppContext(state, memo, renderer).probe_vectors
    marker = panel_model(state, vectors, full, "place").marker
    preview = renderer.render(state.scene.replace(size=(64, 64)))
    rd = reading_at_marker(preview, marker, state.scene.size)
    assert (rd.col, rd.row) == (int(marker[0] / 2), int(marker[1] / 2))
    np.testing.assert_allclose(rd.normal, preview.buffers()["N_prime"][rd.row, rd.col], atol=1e-12)


@pytest.mark.parametrize("technique", TECHNIQUE_NAMES)
def test_the_one_pixel_shading_is_that_row_of_the_whole_pictures(views, technique):
    """explorer.render.pixel.shading_at runs the technique on one pixel alone (the whole picture's numpy
    shading is not computed for it, except for displacement's own raster) and gives that row of it."""
    from explorer.render.pixel import shading_at

    renderer, _ = views
    scene = base(technique=technique, surface="torus", mip=True).scene
    frame = renderer.render(scene)
    rows = np.random.default_rng(3).choice(len(frame.raster.index), 40, replace=False)
    got = [shading_at(frame, int(k)) for k in rows]
    assert ("shading" in frame.__dict__) == (technique == "displacement")
    full, facing = frame.shading, frame.facing
    for k, (s, sign) in zip(rows, got):
        assert s.n_dot_l[0] == pytest.approx(full.n_dot_l[k], abs=1e-12)
        assert s.diffuse[0] == pytest.approx(full.diffuse[k], abs=1e-12)
        if full.normal is not None:
            np.testing.assert_allclose(s.normal[0], full.normal[k], atol=1e-12)
        assert sign == (1.0 if facing is None else facing[k])
