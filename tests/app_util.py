"""The off-screen explorer the app test modules share: a small default state and its fixtures."""

import pytest

from explorer.app.state import AppState
from explorer.scene import Scene

SIZE = (96, 96)  # the CPU image of every app test


def base_state(**scene) -> AppState:
    """The default app state on a small image (and small baked maps), with scene fields changed."""
    return AppState(scene=Scene(size=SIZE, map_size=64, **scene))


def explorer_fixtures(window):
    """``(ex, fresh)`` fixtures: one off-screen window of size ``window`` per module, and that window back
    at the default state with no recorded errors for each test (and window keys saving under tmp_path)."""
    from explorer.app.window import Explorer

    @pytest.fixture(scope="module")
    def ex():
        e = Explorer(base_state(), window_size=window, off_screen=True)
        yield e
        e.close()

    @pytest.fixture
    def fresh(ex, tmp_path):
        ex.input.camera_drag, ex.input.wheel_until = False, 0.0  # no drag or zoom left going on
        ex.apply(base_state())
        ex.errors.clear()
        ex.save_dir = tmp_path
        yield ex
        assert ex.errors == []
        assert ex.check_finite() == []

    return ex, fresh
