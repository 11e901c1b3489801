"""The 3D scene's sync to vtk.js at the cost of what changed: trame-vtk's mapper serialization memoized.

Every picture a page gets comes with the 3D scene's delta for vtk.js
(:meth:`explorer.web.page.Page.scene_delta`). trame-vtk builds it by serializing the
whole render window: for each of the scene's dozen mappers it copies the input through
a ``vtkDataSetSurfaceFilter``, re-exports the cells, hashes every array (MD5) and reads
its ranges -- a large share of a slider move's draw on the server, though a
slider move changes one mapper at most (the light's ray): the arrows move by their
actors' matrices.

:func:`install` wraps trame-vtk's mapper serializer so that a mapper whose own state,
input data and lookup table are unchanged since its last serialization (VTK's
modification times) returns that serialization again. That is what the serializer
would compute, but for the mapper's properties: trame-vtk sends only those that changed,
so the repeat re-sends the last ones, and vtk.js setting a property to its value is a
no-op. A page mounting its scene (``new_state``: every property sent) is always
serialized afresh, and so is a mapper any of whose arrays trame-vtk has let go of (it
drops arrays unused for 20 s; a page missing one could not fetch it). The arrays' use
times are refreshed as the serializer would, so trame-vtk keeps them.

Deletion without Python. trame-vtk puts a Python observer on the deletion of every VTK
object it serializes, to drop the object's entry in its module-level property cache (keyed
by the object's address). Python code run inside VTK's deletion is what a server with a
render worker cannot afford: VTK holds its garbage collector's lock while the observer waits
for the interpreter lock, and a thread holding that one and making or freeing any VTK
object waits for the first (a deadlock); and a page's objects collected as a Python cycle
call the observer half torn down (a crash). :func:`install` therefore keeps trame-vtk from
adding the observer, and does its work at the times that need it: a page's context holds
the objects of the scene it described last (no other object can take their addresses), an
object new to it starts without a cached entry (all its properties are sent, as for a new
object), an object gone from the scene is let go with its entry, and :func:`forget` drops
the entries of a page that ends.
"""

from __future__ import annotations

import time

from .trame_glue import remove_from_cache, replace_observed, replace_serialize, replace_serializer

_MEMO = "_bump_explorer_mappers"  # on trame-vtk's synchronization context (one per page): mapper id -> (stamp, result)
_SEEN = "_bump_explorer_serialized"  # on the same context: object id -> the object, as last described
_WALK = "_bump_explorer_walk"  # on the same context, during a description: the ids described so far


def _stamp(mapper) -> tuple | None:
    """What the mapper serialization reads: the mapper (its lookup table included), and its input's points,
    cells and arrays; None for an input other than polygonal data (not memoized)."""
    algorithm = mapper.GetInputAlgorithm()
    if algorithm is not None:
        algorithm.Update()  # as the serializer does first: an upstream filter's output is current
    data = mapper.GetInputDataObject(0, 0)
    if data is None or not data.IsA("vtkPolyData"):
        return None
    points = data.GetPoints()
    cells = (data.GetVerts(), data.GetLines(), data.GetPolys(), data.GetStrips())
    # an object's identity is its VTK address (a Python wrapper's id() changes between calls)
    return (mapper.GetMTime(), data.__this__, None if points is None else (points.__this__, points.GetMTime()),
            tuple((c.__this__, c.GetMTime()) for c in cells),
            data.GetPointData().GetMTime(), data.GetCellData().GetMTime(), data.GetFieldData().GetMTime())


def _hashes(result) -> list[str]:
    """The array hashes a serialized mapper refers to (its dataset's points, cells and fields)."""
    out = []
    for dep in result.get("dependencies", ()):
        for value in dep.get("properties", {}).values():
            for item in value if isinstance(value, list) else [value]:
                if isinstance(item, dict) and "hash" in item:
                    out.append(item["hash"])
    return out


def memoized(serializer):
    """``serializer`` (trame-vtk's generic mapper serializer) answering unchanged mappers from memory."""

    def serialize_mapper(parent, mapper, mapper_id, context, depth):
        if not hasattr(mapper, "GetInputDataObject"):
            return serializer(parent, mapper, mapper_id, context, depth)
        memo = context.__dict__.setdefault(_MEMO, {})
        held = memo.get(mapper_id)
        stamp = _stamp(mapper)
        if held is not None and stamp is not None and not context.ignore_last_dependencies and held[0] == stamp:
            cache, now = context.data_array_cache, time.time()
            hashes = _hashes(held[1])
            if all(h in cache for h in hashes):
                for h in hashes:
                    cache[h]["ts"] = now
                return held[1]
        result = serializer(parent, mapper, mapper_id, context, depth)
        stamp = _stamp(mapper)  # again: a first serialization gives the mapper its default lookup table
        if result is None or stamp is None:
            memo.pop(mapper_id, None)
        else:
            memo[mapper_id] = (stamp, result)
        return result

    serialize_mapper.__wrapped__ = serializer
    return serialize_mapper


class _Observed:
    """In place of trame-vtk's list of observed objects: every object counts as observed, so it adds no observer."""

    def __contains__(self, instance_id) -> bool:
        return True

    def append(self, instance_id) -> None:
        pass

    def remove(self, instance_id) -> None:
        pass


def noting(serialize):
    """``serialize`` (trame-vtk's entry for every object of a scene), with the cache care its observers took.

    The context holds each object of the scene it last described (so no other object can take
    its address meanwhile); an object not held starts without cached properties. At the end of
    each description from the render window down, the objects no longer in the scene are let go,
    their entries dropped.
    """
    def serialize_noted(parent, instance, instance_id, context, depth):
        held = context.__dict__.setdefault(_SEEN, {})
        if held.get(instance_id) is not instance:  # new here, or another object at a freed one's address
            remove_from_cache(instance_id)
            held[instance_id] = instance
        if parent is not None:
            walk = context.__dict__.get(_WALK)
            if walk is not None:  # (None: a part described on its own, outside a whole description)
                walk.add(instance_id)
            return serialize(parent, instance, instance_id, context, depth)
        context.__dict__[_WALK] = {instance_id}  # the render window: a whole description begins
        try:
            return serialize(parent, instance, instance_id, context, depth)
        finally:
            walked = context.__dict__.pop(_WALK)
            for gone in [i for i in held if i not in walked]:
                del held[gone]
                remove_from_cache(gone)

    serialize_noted.__wrapped__ = serialize
    return serialize_noted


def forget(context) -> None:
    """Drop trame-vtk's cached properties of the objects a page's ``context`` serialized (the page ended)."""
    for instance_id in context.__dict__.pop(_SEEN, {}):
        remove_from_cache(instance_id)
    context.__dict__.pop(_MEMO, None)


def install() -> None:
    """Memoize trame-vtk's serialization of every polygonal mapper class; describe every object through
    :func:`noting`, with no deletion observers (idempotent)."""
    replace_serializer("mappers", "generic_mapper_serializer", memoized)
    replace_observed(_Observed)
    replace_serialize(noting)
