"""The 3D scene's sync to vtk.js answers unchanged mappers from memory (explorer.web.scene_sync), and says
what a fresh serialization says: a page's VTK scene after every kind of change, serialized as the server
does, against trame-vtk's own serializer run afresh on each mapper."""

import copy

import pytest

pytest.importorskip("trame_vtk")

from explorer.app.state import AppState  # noqa: E402
from explorer.scene import Scene  # noqa: E402

MAPPERS = ("vtkMapper",)  # what trame-vtk calls every polygonal mapper (vtk.js's class)


def _walk(node, out):
    """Every serialized mapper in a scene tree, by id."""
    if isinstance(node, dict):
        if node.get("type") in MAPPERS:
            out[node["id"]] = node
        for dep in node.get("dependencies", ()):
            _walk(dep, out)
    return out


def _says_the_same(got, fresh, where):
    """A memoized serialization against a fresh one: the same tree and data; the properties trame-vtk
    sends as deltas (everything but the datasets') may be the last delta again, each value still current."""
    assert {k: v for k, v in got.items() if k not in ("properties", "dependencies")} == \
        {k: v for k, v in fresh.items() if k not in ("properties", "dependencies")}, where
    if got.get("type") == "vtkPolyData":  # points, cells, fields: hashes and ranges, always whole
        assert got["properties"] == fresh["properties"], where
    else:
        assert all(fresh["properties"].get(k) == v for k, v in got["properties"].items() if k != "renderTime"), where
    deps, fresh_deps = got.get("dependencies", []), fresh.get("dependencies", [])
    assert len(deps) == len(fresh_deps), where
    for a, b in zip(deps, fresh_deps):
        _says_the_same(a, b, where)


def _states():
    s = AppState(scene=Scene(size=(64, 64)))
    yield "start", s
    for az in (10.0, 70.0, 10.0):  # back to an earlier light: the ray's points must not come from memory
        s = s.with_light_angles(azimuth=az)
        yield f"light {az}", s
    s = s.with_scene(amplitude=0.03)
    yield "amplitude", s
    s = s.replace(probe=(0.3, 0.6))
    yield "probe", s
    s = s.with_scene(technique="normal-map")
    yield "technique", s
    s = s.with_surface("torus")
    yield "surface", s
    s = s.replace(field=True)
    yield "N' field", s
    s = s.replace(glyphs=False)
    yield "arrows off", s
    s = s.replace(glyphs=True, field=False)
    yield "arrows on", s
    s = s.with_camera((3.0, -3.0, 2.5), (0, 0, 0), (0, 0, 1))
    yield "camera", s


def test_the_memoized_scene_delta_says_what_a_fresh_serialization_says():
    from trame_vtk.modules.vtk.serializers import cache, initialize_serializers, serialize
    from trame_vtk.modules.vtk.serializers.registry import SERIALIZERS
    from trame_vtk.modules.vtk.serializers.synchronization_context import SynchronizationContext
    from trame_vtk.modules.vtk.serializers.utils import reference_id

    from explorer.render import Renderer
    from explorer.web import scene_sync
    from explorer.web.view import PageView

    initialize_serializers()
    scene_sync.install()
    memoized = SERIALIZERS["vtkOpenGLPolyDataMapper"]
    original = memoized.__wrapped__
    assert original is not memoized

    v = PageView(Renderer())
    ctx = SynchronizationContext()
    hits = 0
    for what, state in _states():
        v.update(state)
        rw = v.render_window
        ren = rw.GetRenderers().GetFirstRenderer()
        props = ren.GetViewProps()
        mappers = {}
        for i in range(props.GetNumberOfItems()):
            p = props.GetItemAsObject(i)
            if hasattr(p, "GetMapper") and p.GetMapper() is not None and p.GetMapper().IsA("vtkPolyDataMapper"):
                mappers[reference_id(p.GetMapper())] = (p, p.GetMapper())
        if what == "probe":  # trame-vtk lets go of arrays no one holds (after 20 s): here of all of them
            ctx.check_for_arrays_to_release(time_window=-1)
        held = dict(ctx.__dict__.get(scene_sync._MEMO, {}))
        delta = _walk(serialize(None, rw, "view", ctx, 1), {})
        assert delta, what
        for mid, got in delta.items():
            hits += held.get(mid, (None, None))[1] is got
            saved = copy.deepcopy(cache.PROP_CACHE)
            fresh_ctx = SynchronizationContext()
            fresh_ctx.set_ignore_last_dependencies(True)  # every property, as a mounting page gets them
            fresh = original(*mappers[mid], mid, fresh_ctx, 2)
            cache.PROP_CACHE.clear()
            cache.PROP_CACHE.update(saved)
            _says_the_same(got, fresh, (what, mid))
            for h in scene_sync._hashes(got):  # every array it names can still be fetched
                assert h in ctx.data_array_cache, (what, mid)
    assert hits > 20  # the memory answered most unchanged mappers (else this test proves nothing of it)


def test_described_objects_get_no_python_deletion_observers_and_a_page_that_ends_drops_its_entries():
    """trame-vtk's observers ran Python inside VTK's deletion (a deadlock against the event loop, a crash
    in a collected cycle): none are added, and forget() drops the page's cached properties."""
    import vtk
    from trame_vtk.modules.vtk.serializers import cache, initialize_serializers, serialize
    from trame_vtk.modules.vtk.serializers.synchronization_context import SynchronizationContext

    from explorer.render import Renderer
    from explorer.web import scene_sync
    from explorer.web.view import PageView

    initialize_serializers()
    scene_sync.install()
    v = PageView(Renderer())
    v.update(AppState(scene=Scene(size=(64, 64))))
    ctx = SynchronizationContext()
    serialize(None, v.render_window, "view", ctx, 1)
    objects = dict(ctx.__dict__[scene_sync._SEEN])
    assert len(objects) > 20
    assert not any(o.HasObserver(vtk.vtkCommand.DeleteEvent) for o in objects.values())
    assert any(i in cache.PROP_CACHE for i in objects)
    scene_sync.forget(ctx)
    assert not any(i in cache.PROP_CACHE for i in objects)
