"""1000 random widget events, seeded: never an error, never a NaN in the state, the glyphs or the image."""

import numpy as np
import pytest

pytest.importorskip("vtk")

from explorer.app import driver  # noqa: E402
from explorer.app.keymap import KEYMAP, VTK_DEFAULT_KEYS  # noqa: E402
from explorer.app.layout import TOGGLES  # noqa: E402
from explorer.app.state import CHOICES, AppState  # noqa: E402
from explorer.app.window import Explorer  # noqa: E402
from explorer.scene import TECHNIQUE_NAMES, Scene  # noqa: E402

EVENTS = 1000
SEED = 20240611


def test_1000_random_widget_events_leave_no_error_and_no_nan(tmp_path):
    rng = np.random.default_rng(SEED)
    # small and cheap: a 64^2 image, coarse meshes, small baked maps
    scene = Scene(size=(64, 64), map_size=48, tessellation=(24, 12), displace_tessellation=(48, 24))
    ex = Explorer(AppState(scene=scene), window_size=(480, 260), off_screen=True, save_dir=tmp_path)
    keys = sorted(KEYMAP) + list(VTK_DEFAULT_KEYS) + ["n", "b", "Escape", "space"]
    w, h = ex.layout.size
    counts = {}
    try:
        for i in range(EVENTS):
            kind = rng.choice(["slider", "selector", "toggle", "key", "click", "drag", "wheel", "handle"],
                              p=[0.24, 0.12, 0.12, 0.22, 0.12, 0.08, 0.04, 0.06])
            counts[kind] = counts.get(kind, 0) + 1
            if kind == "slider":
                name = rng.choice(["azimuth", "elevation", "amplitude"])
                s = ex.sliders[name]
                lo, hi = s.rep.GetMinimumValue(), s.rep.GetMaximumValue()
                value = rng.choice([lo, hi, rng.uniform(lo, hi), rng.uniform(lo - 10, hi + 10)])
                driver.set_slider(ex, name, float(value), event=rng.choice(["InteractionEvent", "EndInteractionEvent"]))
            elif kind == "selector":
                name = rng.choice(["technique", "surface", "height", "texture", "renorm"])
                choices = TECHNIQUE_NAMES if name == "technique" else CHOICES[name]
                driver.set_slider(ex, name, float(rng.uniform(-0.4, len(choices) - 0.6)))
            elif kind == "toggle":
                driver.set_toggle(ex, str(rng.choice(TOGGLES)), bool(rng.integers(2)))
            elif kind == "key":
                driver.press_key(ex, str(rng.choice(keys)))
            elif kind == "click":
                driver.click(ex, rng.uniform(0, w), rng.uniform(0, h))
            elif kind == "drag":
                driver.drag(ex, (rng.uniform(0, w), rng.uniform(0, h)), (rng.uniform(0, w), rng.uniform(0, h)),
                            steps=3, button=str(rng.choice(["Left", "Right", "Middle"])))
            elif kind == "wheel":
                driver.wheel(ex, rng.uniform(0, w), rng.uniform(0, h), forward=bool(rng.integers(2)))
            else:
                c = rng.normal(size=3) * rng.choice([1e-6, 1.0, 3.0])
                ex.light_handle.SetCenter(*c)
                driver.fire(ex.light_handle, "InteractionEvent")
                driver.fire(ex.light_handle, "EndInteractionEvent")
            assert ex.errors == [], (i, kind, ex.errors)
            assert ex.check_finite() == [], (i, kind, ex.check_finite())
        assert np.all(np.isfinite(ex.frame.rgb))
        assert ex.image_view.buffer.dtype == np.uint8 and ex.image_view.uploads > 10
        assert set(counts) == {"slider", "selector", "toggle", "key", "click", "drag", "wheel", "handle"}
    finally:
        ex.close()
