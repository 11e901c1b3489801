"""The math core is pure numpy: importing it must not pull in VTK or PyVista."""

import subprocess
import sys

from _core_util import assert_no_vtk_after

CORE = ("explorer, explorer.surfaces, explorer.heights, explorer.bump, explorer.frame, explorer.representations, "
        "explorer.lighting, explorer.vecmath, explorer.limits, explorer.outputs, explorer.interrupts")


def _run(code):
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)


def test_core_import_does_not_load_vtk_or_pyvista():
    assert_no_vtk_after(f"import {CORE}\n")


def test_brief_one_liner():
    r = _run(
        "import explorer, explorer.bump, explorer.representations, explorer.lighting, sys; "
        "assert 'vtk' not in sys.modules and 'pyvista' not in sys.modules"
    )
    assert r.returncode == 0, r.stderr


def test_check_itself_can_fail():
    # Guard against a vacuous subprocess check: importing pyvista for real is detected.
    r = _run("import pyvista, sys; assert 'pyvista' not in sys.modules")
    assert r.returncode != 0
