"""The trame glue's start-up check (explorer.web.trame_glue): it passes on the installed versions, names one
missing internal in one line, and `serve` stops with that line and exit status 2."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

pytest.importorskip("trame")
pytest.importorskip("trame_vtk")
pytest.importorskip("trame_vuetify")

from explorer.web import trame_glue  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent


def test_the_check_passes_on_the_installed_versions():
    assert trame_glue.self_check() is None


@pytest.mark.parametrize("entry", trame_glue.NEEDED, ids=lambda e: f"{e[1]}.{e[2]}:{e[3]}")
def test_each_internal_taken_away_fails_the_check_in_one_line_naming_its_package(entry, monkeypatch):
    import importlib

    package, module, path, shape = entry
    *parents, last = path.split(".")
    owner = importlib.import_module(module)
    for part in parents:
        owner = getattr(owner, part)
    if isinstance(shape, tuple):  # an attribute the class's __init__ sets: an __init__ that no longer does
        def init(self, *args, **kwargs):
            pass
        monkeypatch.setattr(getattr(owner, last), "__init__", init)
        for base in getattr(owner, last).__mro__[1:]:
            if "__init__" in base.__dict__ and base is not object:
                monkeypatch.setattr(base, "__init__", init)
    else:  # gone from the class that defines it (a method may be inherited)
        where = next((k for k in getattr(owner, "__mro__", ()) if last in k.__dict__), owner)
        monkeypatch.delattr(where, last)
    line = trame_glue.self_check()
    assert line is not None and "\n" not in line
    assert f"{package}~={trame_glue.TESTED[package]}" in line and path.split(".")[0] in line, line


def test_a_changed_shape_fails_the_check(monkeypatch):
    from trame_vtk.modules import vtk as vtk_module

    monkeypatch.setattr(vtk_module, "HELPERS_PER_SERVER", [])
    line = trame_glue.self_check()
    assert line is not None and "HELPERS_PER_SERVER is not a dict" in line and "trame-vtk~=" in line


def test_the_web_extra_pins_the_tested_versions_to_their_patch_releases():
    extra = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]["web"]
    pins = dict(re.fullmatch(r"([a-z-]+)~=([0-9.]+)", pin).groups() for pin in extra)
    assert pins == trame_glue.TESTED
    assert all(version.count(".") == 2 for version in pins.values())  # ~=X.Y.Z: no new minor release


SERVE_WITHOUT = """
import sys
from wslink import protocol
del protocol.WslinkHandler.sendWrappedError  # where wslink's aiohttp handler inherits it from
from explorer.cli import main
sys.exit(main(["serve", "--port", "0"]))
"""


def test_serve_with_an_internal_gone_exits_2_with_that_one_line():
    r = subprocess.run([sys.executable, "-c", SERVE_WITHOUT], capture_output=True, text=True, timeout=120)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "wslink~=2.7.0" in lines[0] and "sendWrappedError is missing" in lines[0], lines[0]
    assert "students open" not in r.stdout
