"""Compiled kernels without paying for numba until one runs.

Importing numba costs about 0.2 s, and loading the first compiled kernel from its
cache about 0.3 s more (LLVM starts up): more than a whole 256 x 256 render by
numpy. So the kernels are declared with :func:`njit` from here, which only records
them; the first *call* of any kernel imports numba, compiles (or loads from numba's
on-disk cache) every declared kernel's dispatcher and puts it in place of the
declaration in its module, so kernels that call each other (``kernels.unit`` inside
a technique's kernel) resolve to compiled code. ``prange`` is ``range`` until then,
and numba's own ``prange`` after.

A command that renders once (``bump-explorer render`` at a small size) uses the
numpy reference path and never imports numba; the app, the lessons and the benches
render many frames and use the kernels.
"""

from __future__ import annotations

import os
import sys
from typing import Callable

prange = range  # replaced by numba.prange in every module that imported it, when the kernels are made

_DECLARED: list["Kernel"] = []
_READY = False


class Kernel:
    """A declared kernel: the Python function and its numba options, compiled on first call."""

    def __init__(self, fn: Callable, options: dict):
        self.fn = fn
        self.options = options
        self.dispatcher = None
        self.__doc__ = fn.__doc__
        self.__name__ = fn.__name__
        self.__wrapped__ = fn

    def __call__(self, *args):
        if self.dispatcher is None:
            compile_all()
        return self.dispatcher(*args)


def njit(**options) -> Callable[[Callable], Kernel]:
    """Declare a numba kernel (``numba.njit(**options)`` on first use of any kernel)."""

    def declare(fn: Callable):
        if _READY:  # declared after the kernels were made: make this one now
            import numba

            return numba.njit(**options)(fn)
        kernel = Kernel(fn, options)
        _DECLARED.append(kernel)
        return kernel

    return declare


def compile_all() -> None:
    """Import numba and make every declared kernel's dispatcher (compiled lazily by numba itself)."""
    global _READY
    if _READY:
        return
    # Threads that wait for work sleep rather than spin: with libgomp's default (spinning), a
    # parallel kernel on a machine shared with other work loses whole scheduler slices at each
    # barrier (measured: a light change 7.8 ms, against 1.7 ms passive and 2.9 ms on one thread).
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    import numba

    for kernel in _DECLARED:
        kernel.dispatcher = numba.njit(**kernel.options)(kernel.fn)
        module_globals = kernel.fn.__globals__
        if module_globals.get(kernel.fn.__name__) is kernel:
            module_globals[kernel.fn.__name__] = kernel.dispatcher
        if module_globals.get("prange") is range:
            module_globals["prange"] = numba.prange
    _READY = True


FIRST_PICTURE = ("raster_kernels._scan_serial", "raster_kernels._scan_parallel")
"""The kernels any first picture compiles, one of them (the rasterizer's scan, the longest compile):
while neither is in numba's disk cache, this is a first run."""


def _name(kernel: "Kernel") -> str:
    return f"{kernel.fn.__module__.rpartition('.')[2]}.{kernel.fn.__name__}"


def cold_kernels(names=None) -> list[str]:
    """The declared kernels (``module.function``; all of them, or those in ``names``) that numba's on-disk
    cache does not hold yet: their first call compiles.

    Imports numba (the app is about to anyway). Empty where numba's cache layout is not the
    expected one: then nothing is announced.
    """
    compile_all()
    cold = []
    for kernel in _DECLARED:
        if kernel.options.get("inline") == "always" or not kernel.options.get("cache"):
            continue  # inlined into their callers: never cached on their own
        if names is not None and _name(kernel) not in names:
            continue
        try:
            index = kernel.dispatcher._cache._cache_file._index_path
        except AttributeError:
            return []
        if not os.path.exists(index):
            cold.append(_name(kernel))
    return cold


def first_run(first=FIRST_PICTURE) -> bool:
    """Whether none of the kernels ``first`` is in numba's disk cache: the next picture waits for their
    compile (about 20 s on two cores here). Kernels of a technique never used stay uncached and
    compile in a few seconds when it is first chosen: that is not a first run."""
    return len(cold_kernels(first)) == len(first)


def announce_first_compile(stream=None, first=FIRST_PICTURE) -> bool:
    """Say in one line, on an interactive terminal, that a first run compiles the kernels (about 20 s on two
    cores here before the first picture); True if said. The window says it too (``defer_picture`` of
    :class:`explorer.app.window.Explorer`); a screenshot has only this line.

    A first run: see :func:`first_run`. Silent when ``stream`` (default stderr) is not a terminal, so
    scripts and tests see no extra line.
    """
    stream = sys.stderr if stream is None else stream
    if not (hasattr(stream, "isatty") and stream.isatty()):
        return False
    if not first_run(first):
        return False
    print("bump-explorer: first run on this machine: compiling the renderer (20-30 s before the first "
          "picture; later runs start in seconds)", file=stream, flush=True)
    return True


def loaded() -> bool:
    """Whether numba is imported (the kernels then cost no start-up)."""
    return "numba" in sys.modules
