"""Every reach into trame's, trame-vtk's and wslink's internals, in one place, with its start-up check.

The classroom server gives each page its own trame server on its own websocket, in one process
(:mod:`explorer.web.server` says why). trame's public API has no such thing: a trame server is
started by ``start()``, which owns the event loop and one websocket. So the server binds a page's
protocol by hand, serves trame's client folder itself, and amends trame-vtk's serialization of the
3D scene (:mod:`explorer.web.scene_sync`, :mod:`explorer.web.textures`). Each of those steps names
an attribute the packages do not promise to keep; they are all here, as short functions, and
:func:`self_check` (run by ``serve`` before it listens) verifies that each one is there, with the
shape used, on the installed versions. The versions this was tested with are :data:`TESTED` (the
web extra pins them with ``~=``, so a release that moves one is not installed by accident).
"""

from __future__ import annotations

import importlib

TESTED = {"trame": "4.0.0", "trame-client": "4.1.5", "trame-server": "4.2.0", "trame-vtk": "2.11.17",
          "trame-vuetify": "3.3.0", "wslink": "2.7.0"}
"""The versions of the web packages the glue below was tested with (the web extra's ``~=`` pins)."""

_SERIALIZERS = "trame_vtk.modules.vtk.serializers"
_NOTED = "_bump_explorer_noted"  # on trame-vtk's serializers package: the one wrapped ``serialize``


# ================================================================ one trame server per page
class SessionWebApp:
    """What wslink's websocket handler needs of its web app, per session (no timeout, no shutdown)."""

    ws_compress = False  # the images are JPEG: deflating them costs time and saves nothing

    def __init__(self):
        self.last_active_client_id = None

    def shutdown_schedule(self):
        pass

    def shutdown_cancel(self):
        pass

    async def stop(self):
        pass


def static_folder(server) -> str:
    """The folder of trame's client (``index.html`` and its scripts) for ``server``, once its UI is built."""
    return server._www


def page_protocol(server, secret: str):
    """A trame protocol for ``server`` (a page's own trame server), accepting ``secret`` on its hello.

    trame's protocol class takes its server from a class attribute set before it is made; that
    attribute is cleared again at once, or it would keep the last page (and its scene) after it ends.
    """
    from trame_server.protocol import CoreServer

    CoreServer.bind_server(server)
    server._server_options = None  # no options from a start() that never ran
    protocol = CoreServer()
    CoreServer.server = None
    protocol.updateSecret(secret)
    return protocol


def protocol_ready(protocol, port: int) -> None:
    """Tell the page's trame server that its protocol listens on ``port`` (its state becomes ready)."""
    protocol.port_callback(port)


def socket_class():
    """wslink's aiohttp websocket handler class (per connection it keeps ``unchunkers[client_id]``)."""
    from wslink.backends.aiohttp import AioHttpWsHandler

    return AioHttpWsHandler


def set_unchunker(handler, client_id, unchunker) -> None:
    """Put ``unchunker`` in place of the one wslink made for ``client_id``'s connection."""
    handler.unchunkers[client_id] = unchunker


def chunk_header(chunk: bytes):
    """(message id, offset, total size, content) of one of wslink's websocket chunks, or None when the chunk
    is shorter than its header."""
    from wslink.chunking import HEADER_LENGTH, _decode_header

    if len(chunk) < HEADER_LENGTH:
        return None
    return (*_decode_header(chunk[:HEADER_LENGTH]), bytes(chunk[HEADER_LENGTH:]))


# ================================================================ trame-vtk's scene
def scene(vtk_view, render_window, full: bool) -> dict:
    """The 3D scene of ``render_window`` as trame-vtk describes it to vtk.js: whole, or what changed."""
    return vtk_view._helper.scene(render_window, new_state=full)


def release_helper(server) -> list:
    """Drop trame-vtk's helper of ``server`` from its module-level table (it is never removed otherwise),
    and return the serialization contexts of its protocols (a page's scene)."""
    from trame_vtk.modules import vtk as vtk_module

    helper = vtk_module.HELPERS_PER_SERVER.pop(server.name, None)
    root = getattr(helper, "_root_protocol", None)
    return [link.context for link in (root.getLinkProtocols() if root is not None else ()) if hasattr(link, "context")]


def replace_serializer(module: str, name: str, wrap) -> None:
    """Serialize with ``wrap(original)`` where trame-vtk serializes with its ``serializers.<module>.<name>``
    (idempotent).

    trame-vtk registers its serializers again for every page it sets up, from the names in its
    ``initialize`` module: the wrapped one replaces the name there too, and in the registry.
    """
    from trame_vtk.modules.vtk.serializers import initialize
    from trame_vtk.modules.vtk.serializers.registry import SERIALIZERS

    original = getattr(importlib.import_module(f"{_SERIALIZERS}.{module}"), name)
    wrapped = getattr(initialize, name)
    if getattr(wrapped, "__wrapped__", None) is not original:
        wrapped = wrap(original)
        setattr(initialize, name, wrapped)
    for key, fn in list(SERIALIZERS.items()):
        if fn is original:
            SERIALIZERS[key] = wrapped


def _serialize_module():
    """trame-vtk's ``serializers.serialize`` module (the package's attribute of that name is its function)."""
    return importlib.import_module(f"{_SERIALIZERS}.serialize")


def replace_serialize(wrap) -> None:
    """Describe every object of a scene through ``wrap(serialize)`` (trame-vtk's entry for each object;
    every module that imported it by name gets the wrapped one; idempotent)."""
    from trame_vtk.modules.vtk import serializers
    from trame_vtk.modules.vtk.protocols import local_rendering
    from trame_vtk.modules.vtk.serializers import actors, data, mappers, properties, render_windows, textures

    original = _serialize_module().serialize
    noted = getattr(serializers, _NOTED, None)
    if noted is None:
        noted = wrap(original)
        setattr(serializers, _NOTED, noted)
    for module in (serializers, actors, data, mappers, properties, render_windows, textures, local_rendering):
        if getattr(module, "serialize", None) is original:
            module.serialize = noted


def replace_observed(kind) -> None:
    """trame-vtk's list of the objects it observes for deletion replaced by a ``kind()`` (once)."""
    module = _serialize_module()
    if not isinstance(module.DELETE_CALLBACKS, kind):
        module.DELETE_CALLBACKS = kind()


def remove_from_cache(instance_id) -> None:
    """Drop trame-vtk's cached properties of the object ``instance_id``."""
    from trame_vtk.modules.vtk.serializers.cache import remove_from_cache as remove

    remove(instance_id)


def reference_id(obj) -> str:
    """trame-vtk's id of a VTK object (as its serializations refer to it)."""
    from trame_vtk.modules.vtk.serializers.utils import reference_id as ref

    return ref(obj)


def wrap_id(instance_id: str) -> str:
    """An id as trame-vtk writes it in a call's arguments (vtk.js resolves it to the object)."""
    from trame_vtk.modules.vtk.serializers.utils import wrap_id as wrap

    return wrap(instance_id)


# ================================================================ the start-up check
_CALLABLE, _DICT, _SETS = "callable", "dict", "sets"

NEEDED = (
    # (package, module, attribute path, shape): "callable"; "dict"; ("sets", name) = its __init__ sets self.name
    ("trame-server", "trame_server.core", "Server", (_SETS, "_www")),
    ("trame-server", "trame_server.core", "Server", (_SETS, "_server_options")),
    ("trame-server", "trame_server.protocol", "CoreServer.bind_server", _CALLABLE),
    ("trame-server", "trame_server.protocol", "CoreServer.server", None),
    ("trame-server", "trame_server.protocol", "CoreServer.updateSecret", _CALLABLE),
    ("trame-server", "trame_server.protocol", "CoreServer.port_callback", _CALLABLE),
    ("wslink", "wslink.protocol", "AbstractWebApp", None),
    ("wslink", "wslink.backends.aiohttp", "AioHttpWsHandler", (_SETS, "unchunkers")),
    ("wslink", "wslink.backends.aiohttp", "AioHttpWsHandler.onConnect", _CALLABLE),
    ("wslink", "wslink.backends.aiohttp", "AioHttpWsHandler.sendWrappedError", _CALLABLE),
    ("wslink", "wslink.backends.aiohttp", "AioHttpWsHandler.sendWrappedMessage", _CALLABLE),
    ("wslink", "wslink.backends.aiohttp", "AioHttpWsHandler.disconnectClients", _CALLABLE),
    ("wslink", "wslink.chunking", "HEADER_LENGTH", None),
    ("wslink", "wslink.chunking", "_decode_header", _CALLABLE),
    ("trame-vtk", "trame_vtk.widgets.vtk.common", "HtmlElement", (_SETS, "_helper")),
    ("trame-vtk", "trame_vtk.modules.vtk", "HELPERS_PER_SERVER", _DICT),
    ("trame-vtk", "trame_vtk.modules.vtk", "Helper", (_SETS, "_root_protocol")),
    ("trame-vtk", "trame_vtk.modules.vtk", "Helper.scene", _CALLABLE),
    ("trame-vtk", f"{_SERIALIZERS}.synchronization_context", "SynchronizationContext", (_SETS, "data_array_cache")),
    ("trame-vtk", f"{_SERIALIZERS}.synchronization_context", "SynchronizationContext",
     (_SETS, "ignore_last_dependencies")),
    ("trame-vtk", f"{_SERIALIZERS}.initialize", "generic_mapper_serializer", _CALLABLE),
    ("trame-vtk", f"{_SERIALIZERS}.initialize", "generic_actor_serializer", _CALLABLE),
    ("trame-vtk", f"{_SERIALIZERS}.mappers", "generic_mapper_serializer", _CALLABLE),
    ("trame-vtk", f"{_SERIALIZERS}.actors", "generic_actor_serializer", _CALLABLE),
    ("trame-vtk", f"{_SERIALIZERS}.registry", "SERIALIZERS", _DICT),
    ("trame-vtk", f"{_SERIALIZERS}.serialize", "serialize", _CALLABLE),
    ("trame-vtk", f"{_SERIALIZERS}.serialize", "DELETE_CALLBACKS", None),
    ("trame-vtk", f"{_SERIALIZERS}.cache", "remove_from_cache", _CALLABLE),
    ("trame-vtk", f"{_SERIALIZERS}.utils", "reference_id", _CALLABLE),
    ("trame-vtk", f"{_SERIALIZERS}.utils", "wrap_id", _CALLABLE),
    ("trame-vtk", "trame_vtk.modules.vtk.protocols.local_rendering", "vtkWebLocalRendering", None),
)
"""Each internal the functions above use, with the shape they use it in."""


def _sets(cls, name: str) -> bool:
    """Whether the ``__init__`` of ``cls`` or of a class it derives from assigns ``self.<name>``."""
    inits = (klass.__dict__.get("__init__") for klass in getattr(cls, "__mro__", ()))
    return any(name in getattr(init, "__code__", None).co_names for init in inits if hasattr(init, "__code__"))


def _missing(module: str, path: str, shape) -> str | None:
    """What is wrong with ``module.path`` (missing, or not of ``shape``), or None when it is as used."""
    try:
        obj = importlib.import_module(module)
    except ImportError:
        return f"{module} cannot be imported"
    for part in path.split("."):
        if not hasattr(obj, part):
            return f"{module}.{path} is missing"
        obj = getattr(obj, part)
    if shape == _CALLABLE and not callable(obj):
        return f"{module}.{path} is not callable"
    if shape == _DICT and not isinstance(obj, dict):
        return f"{module}.{path} is not a dict"
    if isinstance(shape, tuple) and not _sets(obj, shape[1]):
        return f"{module}.{path} no longer sets {shape[1]}"
    return None


def self_check(needed=NEEDED) -> str | None:
    """None when every internal the glue needs is there as used; else one line naming the first one that is
    not and the package version to install."""
    from importlib.metadata import PackageNotFoundError, version

    for package, module, path, shape in needed:
        wrong = _missing(module, path, shape)
        if wrong is not None:
            try:
                installed = version(package)
            except PackageNotFoundError:
                installed = "none"
            return (f"serve needs {package}~={TESTED[package]} (installed: {installed}; {wrong}): "
                    f"pip install '{package}~={TESTED[package]}'")
    return None
