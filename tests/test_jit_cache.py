"""numba's disk cache of a kernel goes stale when any file its code comes from changes, not only its own.

numba keys a cached kernel on its own file's mtime and size, but the machine code also holds
the code of every kernel it calls from other files (``kernels.unit`` inside a technique's
kernel). :mod:`explorer.render.fast.jit` adds a digest of those files to the stamp.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

from explorer.render.fast import jit

RENDER = Path(jit.__file__).resolve().parent


def _declared(name):
    import importlib

    module, _, fn = name.rpartition(".")
    return getattr(importlib.import_module(f"explorer.render.{module}"), fn)


def test_a_kernels_sources_are_its_file_and_those_of_the_kernels_it_calls():
    shade = _declared("fast.displacement._shade")  # calls kernels.unit, lighting.lit, ...
    fn = getattr(shade, "fn", None) or shade.py_func
    assert [Path(p).resolve() for p in jit.kernel_sources(fn)] == [RENDER / "displacement.py",
                                                                   RENDER / "kernels.py", RENDER / "lighting.py"]
    unit = _declared("fast.kernels.unit")
    assert [Path(p).resolve() for p in jit.kernel_sources(getattr(unit, "fn", None) or unit.py_func)] == [
        RENDER / "kernels.py"]
    for kernel in jit._DECLARED:  # every kernel's own file is among its sources
        assert kernel.fn.__code__.co_filename in jit.kernel_sources(kernel.fn)


CALLEE = """
from explorer.render.fast.jit import njit

@njit(inline="always", cache=True)
def step(x):
    return x + {inc}

@njit(cache=True)
def helper(x):  # not inlined: numba still links its code into the caller's
    return 10.0 * x
"""

CALLER = """
from explorer.render.fast.jit import njit
from . import callee

@njit(cache=True)
def run(x):
    return callee.step(x) + callee.helper(x)
"""

RUN = """
import sys
sys.path.insert(0, sys.argv[1])
from explorer.render.fast import jit
from pkg import caller
cold = jit.cold_kernels(["caller.run"])
value = caller.run(1.0)
print(value, len(cold), sum(caller.run.stats.cache_hits.values()))
"""


def test_a_kernel_is_recompiled_when_a_kernel_it_calls_changes_in_another_file(tmp_path):
    """Edit only the callee's file: the caller's cached code (same file, same mtime) must not run the old
    callee. numba alone would load it (its stamp is the caller's own file), and print 12 twice."""
    pkg = tmp_path / "pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "caller.py").write_text(textwrap.dedent(CALLER))
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}  # the cache next to the sources

    def run():
        r = subprocess.run([sys.executable, "-c", RUN, str(tmp_path)], capture_output=True, text=True, timeout=300,
                           env=env)
        assert r.returncode == 0, r.stderr
        value, cold, hits = r.stdout.split()[-3:]
        return float(value), int(cold), int(hits)

    caller_stat = None
    for inc, expected in ((1, (12.0, 1, 0)), (1, (12.0, 0, 1)), (2, (13.0, 1, 0)), (2, (13.0, 0, 1))):
        (pkg / "callee.py").write_text(textwrap.dedent(CALLEE.format(inc=inc)))
        # value, whether the caller counted as cold, and whether it came from the cache
        assert run() == expected, inc
        stat = (pkg / "caller.py").stat()
        assert caller_stat is None or (stat.st_mtime_ns, stat.st_size) == caller_stat  # the caller never changed
        caller_stat = (stat.st_mtime_ns, stat.st_size)


def test_an_empty_cache_is_a_first_run_and_a_warm_one_is_not(tmp_path):
    """``first_run`` (what defers the window's first picture) looks for the rasterizer's scan among the declared
    kernels: with numba's cache empty it is True, in a fresh process that imported nothing else first."""
    code = "from explorer.render.fast.jit import first_run; print(first_run())"
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path / "empty"))
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert out.stdout.strip() == "True", out.stderr
    from explorer.render import Renderer
    from explorer.scene import Scene

    Renderer().render(Scene(size=(32, 32)))  # a picture: the scan is compiled and cached now
    assert not jit.first_run()
