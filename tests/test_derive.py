"""Derived quantities read exactly what they declare: generated keys, scoped reads, read-only caches.

For every cached quantity of the renderer and of the app's 3D view, and for every
layer of the window: changing any scene part or field (or app field) that it does
not declare must give back the very same cached object (or the same layer key);
reading an undeclared input must raise.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from explorer.app.layers import APP_QUANTITIES, AppContext, layer_keys, layer_reads
from explorer.app.state import APP_FIELDS, AppState
from explorer.derive import Derived, Registry
from explorer.lighting import Light, Material
from explorer.memo import Memo
from explorer.render import Renderer
from explorer.render.context import QUANTITIES, ShadeContext
from explorer.render.techniques import TECHNIQUES
from explorer.scene import FIELD_PART, PARTS, TECHNIQUE_NAMES, Scene, ScopedScene

# A small scene whose every quantity is cheap, and one other valid value for every part and field.
BASE = dict(surface="sphere", height="waves", size=(32, 28), map_size=16, tessellation=(24, 12),
            displace_tessellation=(32, 16))
OTHER = {
    "surface": "torus", "mesh_path": "assets/pebble.obj", "tessellation": (20, 10), "tangent_step": 1e-3,
    "displace_tessellation": (40, 20), "height": "ripples", "k": 3, "amplitude": 0.02, "mistake": True,
    "map_size": 8, "normal_bits": 8, "green": "directx", "renorm": "cube", "cube_size": 8, "vertex_8bit": True,
    "emboss_shift": 2.0, "camera": "top", "look_at": ((3.0, -2.0, 1.5), (0.0, 0.0, 0.0), (0.0, 0.0, 1.0)),
    "size": (24, 20), "ortho_height": 3.0, "light": Light.from_angles(30.0, 60.0), "material": Material(shininess=16.0),
    "technique": "none", "float32": True, "samples": 2, "gradient": "sobel", "blur": 1.0,
    "mip": True,
}
CHANGES = [name for name in OTHER]  # every flat field and every plain part
CACHED = sorted(name for name, q in QUANTITIES.quantities.items() if q.cached)


def _declared(reads, name: str) -> bool:
    """Whether a declaration covers scene field (or plain part) ``name``."""
    part = FIELD_PART.get(name, name)
    return part in reads or f"{part}.{name}" in reads


def test_other_values_cover_every_part_and_field():
    assert set(OTHER) == set(FIELD_PART) | {p for p, cls in PARTS.items() if cls is None}
    for name, value in OTHER.items():
        assert getattr(Scene(**BASE), name) != value and getattr(Scene(**BASE).replace(**{name: value}), name) == value


@pytest.mark.parametrize("quantity", CACHED)
def test_render_quantity_ignores_every_part_it_does_not_read(quantity):
    memo = Memo(capacity=64)
    base = Scene(**BASE)
    value = getattr(ShadeContext(base, memo), quantity)
    reads = QUANTITIES.reads_of(quantity)
    unread = [c for c in CHANGES if not _declared(reads, c)]
    assert unread, f"{quantity} reads everything?"
    for change in unread:
        other = base.replace(**{change: OTHER[change]})
        again = getattr(ShadeContext(other, memo), quantity)
        assert again is value, f"{quantity} was recomputed when {change!r} changed (it does not read it)"


@pytest.mark.parametrize("quantity", sorted(n for n, q in APP_QUANTITIES.quantities.items() if q.cached))
def test_app_quantity_ignores_every_part_it_does_not_read(quantity):
    memo, renderer = Memo(capacity=64), Renderer(Memo(capacity=64))
    base = AppState(scene=Scene(**BASE))
    value = getattr(AppContext(base, memo, renderer), quantity)
    reads = APP_QUANTITIES.reads_of(quantity)
    app_changes = {"probe": (0.3, 0.6), "glyphs": False, "field": True, "displaced": True, "texture": "height",
                   "error_map": True, "help": True, "caption": "a caption", "notice": "saved x.png",
                   "marks": (("k", (0, 0, 1), (0.5, 0, 0), (250, 250, 250)),)}
    assert set(app_changes) == set(APP_FIELDS)
    for change in [c for c in CHANGES if not _declared(reads, c) and c not in ("mesh_path",)]:
        if change == "surface":
            continue  # the app shows parametric surfaces only; every app quantity reads the surface
        again = getattr(AppContext(base.with_scene(**{change: OTHER[change]}), memo, renderer), quantity)
        assert again is value, f"{quantity} was recomputed when {change!r} changed"
    for change, v in app_changes.items():
        if change not in reads:
            assert getattr(AppContext(base.replace(**{change: v}), memo, renderer), quantity) is value, change


STATES = {
    "default": AppState(scene=Scene(**BASE)),
    "displaced-field-normal": AppState(scene=Scene(**BASE), displaced=True, field=True, texture="normal"),
    "no-glyphs-height": AppState(scene=Scene(**BASE), glyphs=False, texture="height", help=True, caption="c"),
}


@pytest.mark.parametrize("state", STATES, ids=list(STATES))
@pytest.mark.parametrize("panes", ["both", "scene", "image"])
def test_layer_keys_ignore_every_part_a_layer_does_not_read(state, panes):
    s = STATES[state]
    keys, reads = layer_keys(s, panes), layer_reads(s, panes)
    for change in CHANGES:
        if change in ("surface", "mesh_path"):
            continue  # the app's surfaces are parametric (mesh_path is refused with them elsewhere)
        other = layer_keys(s.with_scene(**{change: OTHER[change]}), panes)
        for layer, r in reads.items():
            if r is None or not _declared(r, change):
                assert other[layer] == keys[layer], f"layer {layer} changed with {change!r}"
            else:
                assert other[layer] != keys[layer], f"layer {layer} declares {change!r} but its key ignores it"


def test_every_declared_input_is_read():
    """No idle declaration: each part, field and quantity a computation declares, it reads (in some scene)."""
    trace: dict = {}
    Derived.trace = trace
    try:
        r = Renderer(Memo(capacity=64))
        scenes = [Scene(**BASE, technique=t, float32=f32) for t in TECHNIQUE_NAMES for f32 in (False, True)]
        scenes += [Scene(**{**BASE, "height": "brick"}, technique="normal-map", normal_bits=8),
                   Scene(**{**BASE, "surface": "mesh"}, mesh_path="assets/pebble.obj", technique="displacement"),
                   Scene(**{**BASE, "surface": "mesh"}, mesh_path="assets/pebble.obj", technique="rotation"),
                   Scene(**BASE, technique="normal-map", vertex_8bit=True),
                   Scene(**{**BASE, "height": "brick"}, technique="offset-map", gradient="sobel", blur=1.0),
                   Scene(**{**BASE, "height": "brick"}, technique="blinn", mip=True)]
        numpy_path = Renderer(Memo(capacity=64), compiled=False)  # the reference paths read what they declare too
        for scene in scenes:
            f = r.render(scene)
            f.shading, f.error_deg
            for renderer in (r, numpy_path):
                ctx = renderer.context(scene)
                for name in QUANTITIES.quantities:
                    getattr(ctx, name)
            app = AppContext(AppState(scene=scene), Memo(), r) if scene.surface != "mesh" else None
            for name in APP_QUANTITIES.quantities if app else ():
                getattr(app, name)
            if app:
                AppContext(AppState(scene=scene, displaced=True), Memo(), r).normal_field
    finally:
        Derived.trace = None
    for registry in (QUANTITIES, APP_QUANTITIES):
        for name, q in registry.quantities.items():
            scopes = trace.get((registry.name, name), [])
            if not scopes:
                continue  # the app's shared quantities are computed by the renderer
            touched = set().union(*(sc.scene.touched for sc in scopes))
            used = set().union(*(sc.used for sc in scopes))
            assert set(q.reads) <= touched, f"{name} declares reads it never makes: {set(q.reads) - touched}"
            assert set(q.uses) <= used, f"{name} declares quantities it never uses: {set(q.uses) - used}"


def test_the_amplitude_slider_recomputes_what_reads_the_amplitude():
    """The question 'what does the amplitude slider recompute?' answered from the declarations."""
    readers = set(QUANTITIES.readers("bump.amplitude"))
    assert readers == {n for n in QUANTITIES.quantities if _declared(QUANTITIES.reads_of(n), "amplitude")}
    assert {"exact_normal", "normal_map", "rotation_map", "map_normal_tangent", "rotated_normal",
            "displaced_mesh", "displaced_raster"} <= readers
    assert not readers & {"raster", "mesh", "geometry", "gradient", "blinn", "offset_map", "map_stencil", "heights"}


def test_a_computation_cannot_read_what_it_did_not_declare():
    reg = Registry("test")

    @reg.derived(reads=("light",))
    def sneaky(q):
        return q.scene.amplitude  # not declared

    @reg.derived(reads=("bump.amplitude",))
    def honest(q):
        return q.scene.amplitude

    @reg.derived(uses=("honest",))
    def uses_light(q):
        return q.light_dirs  # a quantity it does not use

    class Ctx(Derived):
        registry = reg

        def scoped_state(self, reads):
            return ScopedScene(self.state, reads)

    ctx = Ctx(Scene(amplitude=0.5), Memo())
    with pytest.raises(AttributeError, match="not declared"):
        ctx.sneaky
    assert ctx.honest == 0.5
    with pytest.raises(AttributeError, match="without declaring"):
        ctx.uses_light
    assert reg.reads_of("uses_light") == ("bump.amplitude",)
    with pytest.raises(ValueError, match="declared twice"):
        reg.derived()(honest)


def test_cached_values_are_read_only_all_the_way_down():
    r = Renderer()
    ctx = r.context(Scene(**BASE, technique="normal-map"))
    r.render(ctx.scene)
    arrays = [ctx.geometry.ou, ctx.blinn.g, ctx.blinn.base, *ctx.gradient, ctx.texel_terms.base, ctx.texel_terms.g,
              ctx.normal_map.texels, ctx.raster.bary, ctx.map_stencil.index, ctx.map_stencil.weight]
    app = AppContext(AppState(scene=ctx.scene), Memo(), r)
    arrays += [v for v in app.probe_vectors.values() if isinstance(v, np.ndarray)]
    for a in arrays:
        assert not a.flags.writeable
        with pytest.raises(ValueError):
            a[...] = 0


def test_technique_list_is_the_registry():
    assert tuple(TECHNIQUES) == TECHNIQUE_NAMES
    for name, t in TECHNIQUES.items():
        assert t.slide and t.summary and callable(t.shade)


def test_renderer_names_no_technique_and_blinn_is_written_once():
    root = Path(__file__).resolve().parents[1] / "explorer"
    renderer = (root / "render" / "renderer.py").read_text()
    for name in TECHNIQUE_NAMES:
        assert f'"{name}"' not in renderer and f"'{name}'" not in renderer
    # Blinn's perturbation, Bu (n x Ov) - Bv (n x Ou), appears in one function of the code
    pattern = re.compile(r"bu\)?\s*\*\s*\S*(n_cross_ov|cross\(\S*n, \S*ov\))", re.IGNORECASE)
    hits = [(p.relative_to(root), i) for p in root.rglob("*.py") for i, line in enumerate(p.read_text().splitlines())
            if pattern.search(line)]
    assert len(hits) == 1 and hits[0][0] == Path("bump.py"), hits


def test_every_quantity_is_a_typed_attribute_of_its_context():
    """The contexts' annotations name exactly their registries' quantities (complete once explorer.render.quantities
    is imported), each an attribute of the class; a name that is no quantity is no attribute."""
    from explorer.derive import QuantityAttribute, typed_quantities
    from explorer.render.quantities import QUANTITIES as COMPLETE

    assert COMPLETE is QUANTITIES
    for cls, registry in ((ShadeContext, QUANTITIES), (AppContext, APP_QUANTITIES)):
        assert sorted(typed_quantities(cls)) == sorted(registry.quantities), cls.__name__
        assert all(isinstance(vars(cls)[name], QuantityAttribute) for name in registry.quantities)
    ctx = Renderer().context(Scene(**BASE))
    assert ctx.raster is ctx.value("raster") is ctx.raster  # computed once per context
    with pytest.raises(AttributeError):
        ctx.no_such_quantity


def test_a_quantity_declared_after_its_context_is_one_of_its_attributes():
    reg = Registry("later")

    class Ctx(Derived):
        registry = reg
        doubled: float

        def scoped_state(self, reads):
            return ScopedScene(self.state, reads)

    with pytest.raises(AttributeError):
        Ctx(Scene(amplitude=0.25), Memo()).doubled  # typed, not declared yet: nothing computes it

    @reg.derived(reads=("bump.amplitude",))
    def doubled(q):
        return 2 * q.scene.amplitude

    assert Ctx(Scene(amplitude=0.25), Memo()).doubled == 0.5
    with pytest.raises(ValueError, match="would hide an attribute"):
        reg.derived(name="scoped_state")(doubled)
    assert "scoped_state" not in reg
