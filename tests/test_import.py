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


FIRST_RUN = """
import io, os, sys
os.environ["NUMBA_CACHE_DIR"] = sys.argv[1]  # numba reads it on import
import numpy as np
from explorer.render import jit, raster_kernels

class Terminal(io.StringIO):
    def isatty(self):
        return True

quiet = io.StringIO()
assert not jit.announce_first_compile(quiet) and quiet.getvalue() == ""  # not a terminal: nothing said
cold = jit.cold_kernels()
said = Terminal()
assert (jit.announce_first_compile(said) == (cold > 0)) and said.getvalue().count("\\n") == int(cold > 0)
if sys.argv[2] == "compile":
    raster_kernels._bin_offsets(np.zeros((1, 2), dtype=np.int64), np.ones(1))  # one kernel compiled and cached
    assert jit.cold_kernels() == cold - 1
print(cold)
"""


def test_a_first_run_says_it_compiles_once_and_a_warm_cache_is_recognized(tmp_path):
    """On a terminal, a first run announces its 20 s of numba compiling in one line; scripts hear
    nothing; a kernel compiled once (cached on disk) no longer counts, in this process or the next."""
    def run(mode):
        r = subprocess.run([sys.executable, "-c", FIRST_RUN, str(tmp_path), mode], capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr
        return int(r.stdout.split()[-1])

    cold = run("compile")
    assert cold > 10  # an empty cache: every cached kernel is cold
    assert run("look") == cold - 1
