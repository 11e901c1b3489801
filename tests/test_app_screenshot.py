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


def test_default_window_matches_the_reference(match_reference):
    ex = Explorer(AppState(scene=Scene(size=(128, 128))), window_size=WINDOW, off_screen=True)
    try:
        shot = ex.screenshot()
        again = ex.screenshot()
    finally:
        ex.close()
    assert shot.shape == (WINDOW[1], WINDOW[0], 3)
    np.testing.assert_array_equal(shot, again)  # deterministic within a run
    match_reference(shot, REFERENCE, mean_tol=1.5, outlier_level=40, outlier_share=0.01)
