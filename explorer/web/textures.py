"""An actor's texture replaced in vtk.js, not stacked: trame-vtk's actor serialization, amended.

trame-vtk tells vtk.js an actor's texture with an ``addTexture`` call, and vtk.js adds it to the
actor's list of textures and draws the first one; nothing ever removes one. So on the page the 3D
texture (``l``, the 3D texture selector) showed the first texture picked for good: from height to
normal map nothing changed, and back to none the surface kept it, tinted.

:func:`install` wraps the actor serializer: each actor's serialization also removes, with
``removeTexture`` calls, every texture this page was sent for it before but the current one (a
removal of a texture the actor does not hold is a no-op in vtk.js).
"""

from __future__ import annotations

from .trame_glue import reference_id, replace_serializer, wrap_id

_SENT = "_bump_explorer_textures"  # on trame-vtk's synchronization context (one per page): actor id -> texture ids


def replacing(serializer):
    """``serializer`` (trame-vtk's generic actor serializer), removing the textures an actor no longer has."""

    def serialize_actor(parent, actor, actor_id, context, depth):
        result = serializer(parent, actor, actor_id, context, depth)
        texture = actor.GetTexture() if hasattr(actor, "GetTexture") else None
        sent = context.__dict__.setdefault(_SENT, {})
        current = reference_id(texture) if texture is not None else None
        before = sent.setdefault(actor_id, set())
        if result is not None:
            result["calls"] = [["removeTexture", [wrap_id(t)]] for t in sorted(before - {current})] + \
                list(result.get("calls", []))
        if current is not None:
            before.add(current)
        return result

    serialize_actor.__wrapped__ = serializer
    return serialize_actor


def install() -> None:
    """Serialize actors through :func:`replacing` of trame-vtk's generic actor serializer (idempotent)."""
    replace_serializer("actors", "generic_actor_serializer", replacing)
