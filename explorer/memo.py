"""Caching derived quantities on exactly the inputs they read (no dirty flags).

A :class:`Memo` maps ``(name, key)`` to a computed value, where ``key`` is a tuple
of the scene parameters the computation reads. A parameter that is not in the key
cannot trigger a recomputation, and one that is cannot be forgotten. ``computed``
counts real computations per name, so a test can change an unrelated input and
assert that nothing was recomputed. Cached arrays are made read-only.
"""

from __future__ import annotations

from collections import Counter, OrderedDict
from dataclasses import fields, is_dataclass
from functools import cached_property
from typing import Any, Callable

import numpy as np


def _freeze(value):
    """Make every array in ``value`` read-only, all the way down (tuples, lists, dicts, dataclasses)."""
    if isinstance(value, np.ndarray):
        value.setflags(write=False)
    elif isinstance(value, (tuple, list)):
        for v in value:
            _freeze(v)
    elif isinstance(value, dict):
        for v in value.values():
            _freeze(v)
    elif is_dataclass(value) and not isinstance(value, type):
        for f in fields(value):
            _freeze(getattr(value, f.name))
    return value


class Memo:
    """A small least-recently-used cache of named, keyed computations.

    Parameters
    ----------
    capacity : int
        Entries kept per name (the app keeps one or two scenes' worth).
    """

    def __init__(self, capacity: int = 3):
        self.capacity = capacity
        self._store: dict[str, OrderedDict] = {}
        self.computed: Counter = Counter()

    def get(self, name: str, key: tuple, compute: Callable[[], Any]):
        """The value for (name, key), computing and storing it on a miss."""
        slot = self._store.setdefault(name, OrderedDict())
        if key in slot:
            slot.move_to_end(key)
            return slot[key]
        value = _freeze(compute())
        self.computed[name] += 1
        slot[key] = value
        while len(slot) > self.capacity:
            slot.popitem(last=False)
        return value

    def clear(self) -> None:
        self._store.clear()


class ContentKeyed:
    """Mixin: equality and hashing by a content key, computed on first use.

    Lets frozen dataclasses that hold large arrays (height images, texture maps,
    meshes) serve as cache keys: equal contents give equal keys. Subclasses say what
    the key is made of in ``_content()``; it is hashed only when first needed, so a
    map baked and used once (a normal map re-baked per amplitude) never pays for it.
    """

    def _content(self) -> tuple:
        raise NotImplementedError

    @cached_property
    def key(self) -> tuple:
        return self._content()

    def __hash__(self):
        return hash(self.key)

    def __eq__(self, other):
        return type(other) is type(self) and self.key == other.key


def array_key(a: np.ndarray) -> tuple:
    """A hashable digest of an array's shape, dtype and bytes."""
    return (a.shape, a.dtype.str, hash(a.tobytes()))
