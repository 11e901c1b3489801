"""Derived quantities declared with what they read; cache keys generated from the declarations.

A derived quantity (the raster, the per-pixel heights, a baked normal map, the
probe's vectors...) is a function registered with the parts of the state it reads
(``reads``: scene parts such as ``"light"`` or single fields such as
``"shape.surface"``, see :mod:`explorer.scene`) and the other quantities it uses
(``uses``). From that one declaration:

* its cache key is the value of everything it reads, directly or through the
  quantities it uses (:meth:`Registry.reads_of`, a transitive closure);
* its computation sees a *scoped* view that lets it read nothing else: an
  undeclared part or quantity raises, so a key can neither miss an input nor
  name one the computation does not read;
* the tests change every part a quantity does not read and assert that the
  cached object comes back (``tests/test_derive.py``).

Each context class types its registry's quantities as class annotations (``raster: Raster``),
so a reader and a type checker see them; every declared quantity is an attribute of the
context classes bound to its registry (:class:`QuantityAttribute`), and nothing else is.

Nothing here knows about rendering or VTK: the CPU renderer's
:class:`~explorer.render.context.ShadeContext` and the app's 3D layers are two
:class:`Derived` contexts over two registries.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable, ClassVar

from .memo import Memo


@dataclass(frozen=True)
class Quantity:
    """One declared derived quantity.

    Attributes
    ----------
    name : str
    compute : callable
        ``compute(scope) -> value``; ``scope`` exposes ``scope.scene`` (the declared
        parts only) and the declared quantities as attributes.
    reads : tuple of str
        State parts or ``part.field`` names read directly.
    uses : tuple of str
        Other quantities read.
    cached : bool
        Kept in the shared :class:`~explorer.memo.Memo` across states (True), or only
        for the lifetime of one context (False: cheap, or different every time).
    """

    name: str
    compute: Callable[[Any], Any]
    reads: tuple[str, ...] = ()
    uses: tuple[str, ...] = ()
    cached: bool = True


class Registry:
    """A set of declared quantities; :meth:`derived` is the decorator that declares one."""

    def __init__(self, name: str):
        self.name = name
        self.quantities: dict[str, Quantity] = {}
        self.contexts: list[type] = []  # the Derived classes over this registry (they get every quantity)

    def derived(self, reads=(), uses=(), cached: bool = True, name: str | None = None):
        """Declare ``fn(scope)`` as a quantity (named after the function unless ``name`` says)."""

        def register(fn):
            q = Quantity(name or fn.__name__, fn, tuple(reads), tuple(uses), cached)
            if q.name in self.quantities:
                raise ValueError(f"{self.name}: quantity {q.name!r} declared twice")
            for cls in self.contexts:
                _attach(cls, q.name)
            self.quantities[q.name] = q
            self.reads_of.cache_clear()
            return fn

        return register

    def bind(self, cls: type) -> None:
        """Give the context class ``cls`` every quantity of this registry, now and declared later."""
        self.contexts.append(cls)
        for name in self.quantities:
            _attach(cls, name)

    def __contains__(self, name: str) -> bool:
        return name in self.quantities

    def __getitem__(self, name: str) -> Quantity:
        return self.quantities[name]

    @lru_cache(maxsize=None)
    def reads_of(self, name: str) -> tuple[str, ...]:
        """Everything ``name`` reads, directly or through the quantities it uses, sorted."""
        q = self.quantities[name]
        out = set(q.reads)
        for used in q.uses:
            if used not in self.quantities:
                raise KeyError(f"{self.name}: {name!r} uses undeclared quantity {used!r}")
            out.update(self.reads_of(used))
        return tuple(sorted(out))

    def readers(self, name: str) -> tuple[str, ...]:
        """The quantities that read ``name`` (a part, or ``part.field``), directly or not: what changing it recomputes.

        ``QUANTITIES.readers("bump.amplitude")`` answers "what does the amplitude slider recompute?".
        """
        part = name.partition(".")[0]
        return tuple(q for q in self.quantities
                     if any(r in (name, part) or (r.startswith(name + ".") and "." not in name)
                            for r in self.reads_of(q)))

    def __hash__(self):  # lru_cache on a method hashes self: by identity
        return id(self)

    def __eq__(self, other):
        return self is other


class QuantityAttribute:
    """A context's attribute for one quantity: ``context.raster`` is :meth:`Derived.value` of ``raster``."""

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __get__(self, context, owner=None):
        return self if context is None else context.value(self.name)


def _attach(cls: type, name: str) -> None:
    """Make quantity ``name`` an attribute of the context class ``cls``."""
    if name.startswith("_") or not isinstance(getattr(cls, name, QuantityAttribute(name)), QuantityAttribute):
        raise ValueError(f"{cls.__name__}: quantity {name!r} would hide an attribute")
    setattr(cls, name, QuantityAttribute(name))


def typed_quantities(cls: type) -> tuple[str, ...]:
    """The quantities ``cls`` types: its own annotated names (tests hold them equal to its registry's)."""
    return tuple(name for name in cls.__dict__.get("__annotations__", {}) if not name.startswith("_"))


class Scope:
    """What one quantity's computation may read: its declared parts and quantities.

    ``scope.scene`` (for the renderer's quantities) and ``scope.state`` (for the app's)
    are the same scoped view of the state; ``scope.options`` says *how* to compute
    (for example by compiled kernels or by numpy), which may change a result only by
    rounding and so is no part of any key.
    """

    __slots__ = ("_context", "_quantity", "scene", "state", "options", "used")

    def __init__(self, context: "Derived", quantity: Quantity):
        self._context = context
        self._quantity = quantity
        self.scene = self.state = context.scoped_state(quantity.reads)
        self.options = context.options  # how to compute (compiled or numpy), never what: not in the key
        self.used: set[str] = set()  # the declared quantities actually read (tests check none is idle)
        if context.trace is not None:
            context.trace.setdefault((context.registry.name, quantity.name), []).append(self)

    def __getattr__(self, name):
        if name in self._quantity.uses:
            self.used.add(name)
            return getattr(self._context, name)
        raise AttributeError(f"{self._quantity.name!r} reads {name!r} without declaring it "
                             f"(uses: {', '.join(self._quantity.uses) or 'nothing'})")


class Derived:
    """Lazy access to a registry's quantities for one state, through a shared memo.

    ``context.raster`` computes (or fetches) the quantity ``raster``: from the memo
    under the key of what it reads when it is ``cached``, else once per context.
    Subclasses set ``registry``, type its quantities as class annotations, and say
    how the state reads (:meth:`state_key`, :meth:`scoped_state`).
    """

    registry: ClassVar[Registry]
    trace: ClassVar[dict | None] = None  # tests set a dict to collect every Scope computed, by quantity

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if "registry" in cls.__dict__:
            cls.registry.bind(cls)

    def __init__(self, state, memo: Memo, options=None):
        self.state = state
        self.memo = memo
        self.options = options
        self._values: dict[str, Any] = {}

    def state_key(self, reads) -> tuple:
        return self.state.key(reads)

    def scoped_state(self, reads):
        raise NotImplementedError

    def key_of(self, name: str) -> tuple:
        """The cache key of quantity ``name`` in this state."""
        return self.state_key(self.registry.reads_of(name))

    def value(self, name: str):
        """Quantity ``name`` in this state (``context.name`` is this)."""
        values = self._values
        if name not in values:
            q = self.registry[name]
            if q.cached:
                values[name] = self.memo.get(name, self.key_of(name), lambda: q.compute(Scope(self, q)))
            else:
                values[name] = q.compute(Scope(self, q))
        return values[name]
