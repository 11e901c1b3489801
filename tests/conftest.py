"""Shared pytest options: ``--update-references`` is the only way to rewrite stored images.

Every test gets its tiers here (markers ``gui``, ``web``, ``browser``, ``slow``, registered in
pyproject.toml) from its file's name and the fixtures it uses, so a new test file in the same
family is tiered without saying so. ``pytest -m "not slow"`` is the quick loop of an edit.
"""

import fnmatch
import os

import pytest

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


# file-name patterns and fixture names of each tier; gui, web and browser tests are slow too
TIERS = {
    "gui": (("test_app_window*", "test_app_x11*", "test_app_preview*", "test_app_screenshot*", "test_app_teacher*",
             "test_app_random*", "test_onscreen*"), {"ex", "fresh", "display", "window", "explorer"}),
    "web": (("test_web_*", "test_classroom*"), {"server", "page", "web_server"}),
    "browser": (("test_web_browser*", "test_deck*"), {"browser", "chromium", "cdp", "deck_run"}),
    "slow": (("test_lessons*", "test_examples*", "test_jit_cache*", "test_trade*", "test_sweep*",
              "test_reliability*", "test_stability*", "test_identity*", "test_import*"),
             {"rendered"}),
}


def tiers_of(file_name: str, fixtures) -> set[str]:
    """The tiers of a test in ``file_name`` that uses ``fixtures`` (every gui, web or browser test is slow)."""
    fixtures = set(fixtures)
    found = {tier for tier, (patterns, names) in TIERS.items()
             if any(fnmatch.fnmatch(file_name, p) for p in patterns) or fixtures & names}
    return found | {"slow"} if found else found


def pytest_collection_modifyitems(config, items):
    for item in items:
        for tier in sorted(tiers_of(item.path.name, getattr(item, "fixturenames", ()))):
            item.add_marker(getattr(pytest.mark, tier))


def pytest_addoption(parser):
    parser.addoption("--update-references", action="store_true", default=False,
                     help="rewrite the stored reference images instead of comparing against them")


@pytest.fixture
def update_references(request) -> bool:
    """True only when the run was started with --update-references."""
    return bool(request.config.getoption("--update-references"))


@pytest.fixture
def match_reference(update_references):
    """Compare an RGB uint8 image with a stored PNG, or rewrite it under --update-references.

    ``check(image, path, mean_tol, outlier_level=255, outlier_share=0.0)`` asserts that
    the mean absolute difference is at most ``mean_tol`` levels (of 255) and that at most
    ``outlier_share`` of the pixels differ by more than ``outlier_level`` in some channel.
    A missing reference fails.
    """

    def check(image, path, mean_tol, outlier_level=255, outlier_share=0.0):
        import numpy as np
        from PIL import Image

        from explorer.render.image import write_png

        image = np.asarray(image)
        if update_references:
            path.parent.mkdir(parents=True, exist_ok=True)
            write_png(path, image)
            pytest.skip(f"rewrote {path}")
        assert path.is_file(), f"missing reference {path}: create it with pytest --update-references"
        ref = np.asarray(Image.open(path).convert("RGB"))
        assert ref.shape == image.shape, (ref.shape, image.shape)
        diff = np.abs(ref.astype(np.int16) - image.astype(np.int16))
        assert diff.mean() <= mean_tol, f"{path.name}: mean difference {diff.mean():.2f} > {mean_tol} levels"
        share = (diff.max(axis=-1) > outlier_level).mean()
        assert share <= outlier_share, f"{path.name}: {share:.2%} of pixels differ by more than {outlier_level}"

    return check
