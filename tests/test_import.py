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
from explorer.render.fast import jit, raster_kernels

class Terminal(io.StringIO):
    def isatty(self):
        return True

quiet = io.StringIO()
assert not jit.announce_first_compile(quiet) and quiet.getvalue() == ""  # not a terminal: nothing said
first = ("raster_kernels._bin_offsets",)  # a cheap kernel stands for the first picture's
said = Terminal()
told = jit.announce_first_compile(said, first)
assert said.getvalue().count("\\n") == int(told) and (not told or "compiling" in said.getvalue())
cold = jit.cold_kernels()
assert set(jit.FIRST_PICTURE) <= {jit._name(k) for k in jit._DECLARED}  # the real sentinels are kernels
if sys.argv[2] == "compile":
    raster_kernels._bin_offsets(np.zeros((1, 2), dtype=np.int64), np.ones(1))  # one kernel compiled and cached
    assert jit.cold_kernels() == [k for k in cold if k != first[0]]
    assert not jit.announce_first_compile(Terminal(), first)  # no longer a first run
print(len(cold), int(told))
"""


def test_a_first_run_says_it_compiles_once_and_a_warm_cache_is_recognized(tmp_path):
    """On a terminal, a first run (its first picture's kernels not cached) announces its 20 s of numba
    compiling in one line; scripts hear nothing; a kernel compiled once (cached on disk) no longer counts,
    in this process or the next, and with it cached the next start says nothing."""
    def run(mode):
        r = subprocess.run([sys.executable, "-c", FIRST_RUN, str(tmp_path), mode], capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 0, r.stderr
        return [int(x) for x in r.stdout.split()[-2:]]

    cold, told = run("compile")
    assert cold > 10 and told == 1  # an empty cache: every cached kernel is cold, and it is a first run
    assert run("look") == [cold - 1, 0]
