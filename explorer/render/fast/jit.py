"""Compiled kernels without paying for numba until one runs.

Importing numba and loading the first compiled kernel from its cache (LLVM starts up)
costs more than a whole small render by numpy. So the kernels are declared with :func:`njit` from here, which only records
them; the first *call* of any kernel imports numba, compiles (or loads from numba's
on-disk cache) every declared kernel's dispatcher and puts it in place of the
declaration in its module, so kernels that call each other (``kernels.unit`` inside
a technique's kernel) resolve to compiled code. ``prange`` is ``range`` until then,
and numba's own ``prange`` after.

A command that renders once (``bump-explorer render`` at a small size) uses the
numpy reference path and never imports numba; the app, the lessons and the benches
render many frames and use the kernels.

numba's disk cache of a kernel is stale, by numba's own rule, only when the kernel's
own file changes; but its machine code also holds the code of every kernel it calls
(``kernels.unit`` inside a technique's kernel), from other files. So each cached
kernel's stamp here also holds a digest of those files (:func:`kernel_sources`): a
``git pull`` that changes ``kernels.py`` recompiles the techniques that call into it,
instead of running their old copy of it.
"""

from __future__ import annotations

import hashlib
import os
import sys
import types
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
            return _make(fn, options)
        kernel = Kernel(fn, options)
        _DECLARED.append(kernel)
        return kernel

    return declare


HUGE_BYTES = 32 * 2**20
"""Arrays of at least this size keep numpy's huge-page advice (:func:`fresh_array`): glibc maps them afresh
at every allocation (its largest mmap threshold), so they fault in every time."""


def _hugepage_switch():
    """numpy's setter of its huge-page advice (returns the previous setting), or None where it has none."""
    import numpy as np

    core = getattr(np, "_core", None) or getattr(np, "core", None)
    return getattr(getattr(core, "multiarray", None), "_set_madvise_hugepage", None)


def no_hugepage_advice() -> None:
    """Stop numpy asking the kernel for transparent huge pages (unless ``NUMPY_MADVISE_HUGEPAGE`` is set).

    numpy madvises every array of 4 MiB or more for huge pages; where the kernel's THP defrag
    setting is ``madvise`` (Debian's default), a first touch of such memory may stall in direct
    compaction. A process that renders many frames allocates its per-pixel arrays afresh whenever
    they grow (the picture covering more pixels as the camera zooms in), and each such step would
    stall (``bump-explorer bench app`` shows the zoom steps). The very large arrays that are mapped
    afresh at every call anyway ask for it again (:func:`fresh_array`).
    """
    switch = _hugepage_switch()
    if switch is not None and "NUMPY_MADVISE_HUGEPAGE" not in os.environ:  # else the user's choice stands
        switch(False)


def fresh_array(n: int, dtype):
    """``np.empty(n, dtype)``, with numpy's huge-page advice if it is at least :data:`HUGE_BYTES`.

    Such an array is a fresh mapping at every call (above glibc's largest mmap threshold), so
    4 KiB pages would fault in by the thousand each time, and the previous call's freed huge
    pages are there to take (the rasterizer's z-buffer and record at large sizes).
    """
    import numpy as np

    dtype = np.dtype(dtype)
    switch = _hugepage_switch()
    if switch is None or n * dtype.itemsize < HUGE_BYTES or "NUMPY_MADVISE_HUGEPAGE" in os.environ:
        return np.empty(n, dtype)  # small, or the user's choice of advice stands for every array
    before = switch(True)
    try:
        return np.empty(n, dtype)
    finally:
        switch(before)


def compile_all() -> None:
    """Import numba and make every declared kernel's dispatcher (compiled lazily by numba itself)."""
    global _READY
    if _READY:
        return
    # Threads that wait for work sleep rather than spin: with libgomp's default (spinning), a
    # parallel kernel on a machine shared with other work loses whole scheduler slices at each barrier.
    os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
    no_hugepage_advice()
    import numba

    for kernel in _DECLARED:
        kernel.dispatcher = _make(kernel.fn, kernel.options)
        module_globals = kernel.fn.__globals__
        if module_globals.get(kernel.fn.__name__) is kernel:
            module_globals[kernel.fn.__name__] = kernel.dispatcher
        if module_globals.get("prange") is range:
            module_globals["prange"] = numba.prange
    _READY = True


def _make(fn: Callable, options: dict):
    """``numba.njit(**options)(fn)``, its disk cache stamped with every file its code comes from."""
    import numba

    dispatcher = numba.njit(**options)(fn)
    try:
        cache_file = dispatcher._cache._cache_file  # a numba internal; absent when not cached
    except AttributeError:
        return dispatcher
    # numba's stamp: the own file's mtime and size; a cache saved under another stamp is not loaded
    cache_file._source_stamp = (cache_file._source_stamp, _digest(kernel_sources(fn)))
    return dispatcher


def _python_function(obj):
    """The Python function of a declared kernel or of a numba dispatcher; None for anything else."""
    if isinstance(obj, Kernel):
        return obj.fn
    fn = getattr(obj, "py_func", None) if not isinstance(obj, types.ModuleType) else None
    return fn if isinstance(fn, types.FunctionType) else None


def _callees(fn: Callable) -> set:
    """The Python functions of the kernels ``fn`` may call: the globals it names that are kernels, the
    kernels of its package's modules it names as attributes (``kernels.unit``), and kernels in its closure.

    Conservative: a name used for anything else that happens to be a kernel's only adds a file.
    """
    names, codes = set(), [fn.__code__]
    while codes:
        code = codes.pop()
        names.update(code.co_names)
        codes.extend(c for c in code.co_consts if isinstance(c, types.CodeType))
    package = fn.__module__.partition(".")[0]
    found = [fn.__globals__[n] for n in names if n in fn.__globals__]
    for module in [m for m in found if isinstance(m, types.ModuleType) and m.__name__.partition(".")[0] == package]:
        found.extend(vars(module)[n] for n in names if n in vars(module))
    for cell in fn.__closure__ or ():
        try:
            found.append(cell.cell_contents)
        except ValueError:  # an empty cell
            pass
    return {f for f in map(_python_function, found) if f is not None and f is not fn}


def kernel_sources(fn: Callable) -> list[str]:
    """The source files whose code numba compiles into ``fn``'s: its own and those of every kernel it may
    call, transitively (sorted)."""
    files, todo, seen = set(), [fn], set()
    while todo:
        f = todo.pop()
        if f in seen:
            continue
        seen.add(f)
        files.add(f.__code__.co_filename)
        todo.extend(_callees(f))
    return sorted(files)


_FILE_DIGESTS: dict[str, str] = {}


def _digest(paths) -> str:
    """SHA-256 of the files' contents, in order (each file read once a process; unreadable: empty)."""
    h = hashlib.sha256()
    for path in paths:
        d = _FILE_DIGESTS.get(path)
        if d is None:
            try:
                with open(path, "rb") as f:
                    d = hashlib.sha256(f.read()).hexdigest()
            except OSError:
                d = ""
            _FILE_DIGESTS[path] = d
        h.update(d.encode())
    return h.hexdigest()


FIRST_PICTURE = ("raster_kernels._scan_serial", "raster_kernels._scan_parallel")
"""The kernels any first picture compiles, one of them (the rasterizer's scan, the longest compile):
while neither is in numba's disk cache, this is a first run."""


def _name(kernel: "Kernel") -> str:
    return f"{kernel.fn.__module__.rpartition('.')[2]}.{kernel.fn.__name__}"


def cold_kernels(names=None) -> list[str]:
    """The declared kernels (``module.function``; all of them, or those in ``names``) that numba's on-disk
    cache does not hold yet, or holds stale (saved from other sources): their first call compiles.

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
            load_index = kernel.dispatcher._cache._cache_file._load_index
        except AttributeError:
            return []
        try:
            fresh = bool(load_index())  # {} when missing, stale, or of another numba version
        except Exception:  # noqa: BLE001 - an unreadable index: numba recompiles, so does this count
            fresh = False
        if not fresh:
            cold.append(_name(kernel))
    return cold


def first_run(first=FIRST_PICTURE) -> bool:
    """Whether none of the kernels ``first`` is in numba's disk cache: the next picture waits for their
    compile (the longest of a first run). Kernels of a technique never used stay uncached and
    compile when it is first chosen: that is not a first run."""
    return len(cold_kernels(first)) == len(first)


def announce_first_compile(stream=None, first=FIRST_PICTURE) -> bool:
    """Say in one line, on an interactive terminal, that a first run compiles the kernels before the first
    picture; True if said. The window says it too (``defer_picture`` of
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
