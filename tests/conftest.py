"""Shared pytest options: ``--update-references`` is the only way to rewrite stored images."""

import os

import pytest

os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def pytest_addoption(parser):
    parser.addoption("--update-references", action="store_true", default=False,
                     help="rewrite the stored reference images instead of comparing against them")


@pytest.fixture
def update_references(request) -> bool:
    """True only when the run was started with --update-references."""
    return bool(request.config.getoption("--update-references"))
