"""One screenshot of the whole explorer window at a fixed size, against a stored reference.

VTK screenshots are bit-identical from run to run on one Mesa version but change with the
window size, so the size is fixed here. The tolerance allows small rasterization and font
differences between Mesa versions: mean absolute difference below 1.5 levels (of 255) and
at most 1% of pixels off by more than 40. A missing reference fails; only
``pytest --update-references`` writes it.
"""

from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("vtk")

from explorer.app.state import AppState  # noqa: E402
from explorer.app.window import Explorer  # noqa: E402
from explorer.scene import Scene  # noqa: E402

REFERENCE = Path(__file__).parent / "reference" / "app" / "app_default.png"
WINDOW = (600, 300)


def _read(path):
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"))


def test_default_window_matches_the_reference(update_references):
    ex = Explorer(AppState(scene=Scene(size=(128, 128))), window_size=WINDOW, off_screen=True)
    try:
        shot = ex.screenshot()
        again = ex.screenshot()
    finally:
        ex.close()
    assert shot.shape == (WINDOW[1], WINDOW[0], 3)
    np.testing.assert_array_equal(shot, again)  # deterministic within a run
    if update_references:
        from explorer.render.image import write_png

        REFERENCE.parent.mkdir(parents=True, exist_ok=True)
        write_png(REFERENCE, shot)
        pytest.skip(f"reference rewritten: {REFERENCE}")
    assert REFERENCE.is_file(), f"missing reference {REFERENCE}; create it with pytest --update-references"
    ref = _read(REFERENCE)
    assert ref.shape == shot.shape
    diff = np.abs(ref.astype(np.int16) - shot.astype(np.int16))
    assert diff.mean() < 1.5, f"mean difference {diff.mean():.2f} levels"
    assert (diff.max(axis=-1) > 40).mean() < 0.01, f"{(diff.max(axis=-1) > 40).mean():.2%} of pixels differ strongly"
