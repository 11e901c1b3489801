"""One-shot callbacks in a VTK interactor's event loop, by name (a later one of a name replaces the pending one)."""

from __future__ import annotations

import time
from typing import Callable


class Timers:
    """Named one-shot timers on ``interactor``; ``guard`` runs each callback (errors recorded, never raised into VTK)."""

    def __init__(self, interactor, guard: Callable[[Callable[[], None]], None]):
        self.interactor = interactor
        self.guard = guard
        self._observer = None
        self._due: dict[str, tuple[float, Callable[[], None]]] = {}

    def later(self, name: str, seconds: float, fn: Callable[[], None]) -> None:
        """Run ``fn`` once, ``seconds`` from now (replacing what ``name`` had pending)."""
        if self._observer is None:
            self._observer = self.interactor.AddObserver("TimerEvent", lambda o, e: self._fire())
        self._due[name] = (time.perf_counter() + seconds, fn)
        self.interactor.CreateOneShotTimer(max(1, int(seconds * 1000)))

    def _fire(self) -> None:
        now = time.perf_counter() + 0.05  # a timer may fire a little early
        for name, (due, fn) in list(self._due.items()):
            if due <= now:
                del self._due[name]
                self.guard(fn)
