"""Interrupts a command can survive: SIGTERM handled like Ctrl-C, and Ctrl-C held back during a VTK frame.

Python runs a signal handler between two bytecodes of the main thread. Raising
``KeyboardInterrupt`` there while VTK is inside a render (a Python observer called
from C++) or half way through building a render window can leave VTK in a state
that crashes later (a segfault at exit). :func:`deferred_interrupts` records the
signal instead and raises it when the block is done: the current frame finishes,
then the command stops. :func:`terminate_as_interrupt` makes SIGTERM raise
:class:`Terminated`, a ``KeyboardInterrupt``, so every ``try/finally`` cleans up
on it exactly as on Ctrl-C. Pure Python.
"""

from __future__ import annotations

import contextlib
import signal
import threading


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C's KeyboardInterrupt so that cleanup runs (exit status 143)."""


def _raise_terminated(signum, frame):
    raise Terminated()


def _main_thread() -> bool:
    return threading.current_thread() is threading.main_thread()


@contextlib.contextmanager
def terminate_as_interrupt():
    """Within the block, SIGTERM raises :class:`Terminated` (so ``finally`` blocks run)."""
    if not _main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


_held: list[int] | None = None  # signals received while deferring (main thread only), None when not deferring


@contextlib.contextmanager
def deferred_interrupts():
    """Hold SIGINT and SIGTERM back until the block ends, then deliver them to their handlers.

    Use around a unit of work that must not be cut in half: a VTK render, renaming a
    set of files into place. A signal received inside the block is replayed when the
    block exits normally, to the handler that was installed before it (Python's
    default SIGINT handler raises ``KeyboardInterrupt``; under
    :func:`terminate_as_interrupt` SIGTERM raises :class:`Terminated`; a default
    SIGTERM ends the process). A nested block defers to the outermost one. Outside
    the main thread it does nothing (signals only reach the main thread).
    """
    global _held
    if not _main_thread() or _held is not None:
        yield
        return
    _held = []

    def hold(signum, frame):
        _held.append(signum)

    old_int = signal.signal(signal.SIGINT, hold)
    old_term = signal.signal(signal.SIGTERM, hold)
    try:
        yield
    finally:
        received, _held = _held, None
        signal.signal(signal.SIGINT, old_int)
        signal.signal(signal.SIGTERM, old_term)
    for signum, old in ((signal.SIGTERM, old_term), (signal.SIGINT, old_int)):
        if signum in received:
            if callable(old):
                old(signum, None)  # raises KeyboardInterrupt or Terminated
            elif old == signal.SIG_DFL:
                signal.raise_signal(signum)
