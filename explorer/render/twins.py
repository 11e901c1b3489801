"""Compiled twins of the numpy reference, looked up by name.

The numpy functions of the renderer are the definition of what it draws. A function marked
:func:`accelerated` may have a compiled twin in :mod:`explorer.render.fast`, registered under the
reference's name (:func:`register`) and tested equal to it beside it. The twin takes the same
arguments and returns the same result, or ``NotImplemented`` where it does not apply (another dtype,
a case it leaves to numpy); then the reference runs. Without the fast package, or with
``compiled=False``, only the reference ever runs.
"""

from __future__ import annotations

import inspect
from functools import wraps
from importlib import import_module
from typing import Callable

_TWINS: dict[str, Callable] = {}
_ACCELERATED: dict[str, Callable] = {}
_FAST: list[bool] = []  # [whether the fast package imports], once it was tried


def twin_name(fn: Callable) -> str:
    """The name a reference's twin is registered under: its module below ``explorer.render`` and its own."""
    return f"{fn.__module__.removeprefix('explorer.render.')}.{fn.__name__}"


def register(name: str) -> Callable[[Callable], Callable]:
    """Declare ``fn`` the compiled twin of the reference ``name`` (see :func:`twin_name`)."""

    def declare(fn: Callable) -> Callable:
        if name in _TWINS:
            raise ValueError(f"a twin of {name!r} is registered twice")
        _TWINS[name] = fn
        return fn

    return declare


def fast_available() -> bool:
    """Whether the compiled engine (:mod:`explorer.render.fast`) imports; it registers its twins when it does."""
    if not _FAST:
        try:
            import_module(f"{__package__}.fast")
            _FAST.append(True)
        except ImportError:
            _FAST.append(False)
    return _FAST[0]


def twin(name: str, compiled: bool = True) -> Callable | None:
    """The registered twin of the reference ``name``, or None (not ``compiled``, no fast package, no twin)."""
    if not compiled or not fast_available():
        return None
    return _TWINS.get(name)


def twins() -> dict[str, Callable]:
    """Every registered twin by name (the fast package imported)."""
    fast_available()
    return dict(_TWINS)


def accelerated_references() -> dict[str, Callable]:
    """Every reference marked :func:`accelerated`, by its twin's name."""
    return dict(_ACCELERATED)


def accelerated(fn: Callable) -> Callable:
    """Mark ``fn`` a reference whose twin runs in its place where one is registered and applies.

    Whether the twin may run is ``fn``'s own ``compiled`` argument, or, for a quantity ``fn(q)``
    without one, the render options of its context (``q.options.compiled``).
    """
    name = twin_name(fn)
    signature = inspect.signature(fn)
    params = list(signature.parameters)
    at = params.index("compiled") if "compiled" in params else None
    default = signature.parameters["compiled"].default if at is not None else None

    @wraps(fn)
    def run(*args, **kwargs):
        if at is None:
            compiled = args[0].options.compiled
        else:
            compiled = kwargs.get("compiled", args[at] if len(args) > at else default)
        fast = twin(name, compiled)
        if fast is not None:
            out = fast(*args, **kwargs)
            if out is not NotImplemented:
                return out
        return fn(*args, **kwargs)

    _ACCELERATED[name] = run
    return run
