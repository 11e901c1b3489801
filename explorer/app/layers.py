"""What each layer of the window reads, and the 3D view's derived data (pure; no VTK).

The window is drawn in layers (``camera``, ``surface``, ``texture``, ``glyphs``, ...).
:data:`LAYERS` says, per layer, which parts of the :class:`~explorer.app.state.AppState`
it reads (app fields such as ``probe`` or scene parts such as ``light`` and
``shape.surface``, see :mod:`explorer.scene`), or that it is hidden (``None``: it
computes nothing). :func:`layer_keys` turns those declarations into the keys the
window compares; a layer updates only when its key changes.

The 3D view's data (the probe's vectors, the N' field) are derived quantities of
:data:`APP_QUANTITIES` over the same state; those it shares with the CPU image (the
height field, meshes, the baked normal map) are the renderer's own quantities,
fetched through its cache with the reads the renderer declares for them
(:data:`explorer.render.quantities.QUANTITIES`), so both views compute them once.
"""

from __future__ import annotations

import numpy as np

from ..bump import BumpSamples, bump_samples, bump_vectors
from ..derive import Derived, Registry
from ..heights import HeightField
from ..render.mesh import TriMesh, grid_uv
from ..render.quantities import QUANTITIES as RENDER
from ..representations import encode_rgb8
from ..scene import PARTS, ScopedScene
from ..surfaces import Surface, make_surface
from ..texture import TextureMap, texel_centres
from ..vecmath import normalize
from .state import APP_FIELDS

WHOLE_SCENE = tuple(PARTS)
TEXTURE_SIZE = 512
FIELD_GRID = {"plane": (12, 12), "sphere": (24, 12), "torus": (24, 10), "cylinder": (24, 8)}

# ---------------------------------------------------------------- the 3D view's derived data

APP_QUANTITIES = Registry("app")
derived = APP_QUANTITIES.derived


class ScopedAppState:
    """An app state seen through a declaration: declared app fields and scene parts only."""

    __slots__ = ("_state", "_reads", "_scene")

    def __init__(self, state, reads):
        self._state = state
        self._reads = frozenset(reads)
        self._scene = ScopedScene(state.scene, self._reads)

    @property
    def touched(self) -> set:
        return self._scene.touched

    def __getattr__(self, name):
        if name in APP_FIELDS:
            if name in self._reads:
                self._scene.touched.add(name)
                return getattr(self._state, name)
            raise AttributeError(f"reading app state {name!r} that was not declared")
        return getattr(self._scene, name)


SHARED = ("surface", "height", "mesh", "displaced_mesh", "normal_map")  # the renderer's quantities the 3D view uses


class AppContext(Derived):
    """The 3D view's quantities for one app state; ``render`` is the CPU renderer whose cache it shares."""

    registry = APP_QUANTITIES

    # Its quantities: the renderer's (SHARED), and those declared by ``@derived`` below.
    surface: Surface | None
    height: HeightField
    mesh: TriMesh
    displaced_mesh: TriMesh
    normal_map: TextureMap
    probe_samples: BumpSamples
    probe_vectors: dict
    normal_field: tuple[np.ndarray, np.ndarray]
    height_texture: np.ndarray
    normal_texture: np.ndarray

    def __init__(self, state, memo, render):
        super().__init__(state, memo)
        self.render = render

    def scoped_state(self, reads):
        return ScopedAppState(self.state, reads)

    def value(self, name: str):
        if name in SHARED:  # computed (once) by the renderer, in its cache
            return getattr(self.render.context(self.state.scene), name)
        return super().value(name)


def _computed_by_the_renderer(q):
    raise AssertionError("shared quantities are fetched from the renderer")  # never called: see AppContext


for _name in SHARED:  # declared with exactly the reads the renderer declares for them
    derived(reads=RENDER.reads_of(_name), cached=False, name=_name)(_computed_by_the_renderer)


@derived(reads=("shape.surface", "probe"), uses=("height",))
def probe_samples(q) -> BumpSamples:
    """The amplitude-free samples at the probe (:func:`explorer.bump.bump_samples`): an amplitude step reuses them."""
    return bump_samples(make_surface(q.state.surface), q.height, np.asarray(q.state.probe, dtype=np.float64))


@derived(reads=("shape.surface", "bump"), uses=("probe_samples",))
def probe_vectors(q) -> dict:
    """The probe's vectors: ``Ou``, ``Ov``, ``N`` (the base normal: Ou x Ov, or the unit n in the
    mistake), ``n``, ``D``, ``N'``, ``exact``, ``point`` (O), ``displaced`` (O') as (3,) arrays, and
    floats ``bu``, ``bv``, ``b``, ``angle`` (degrees between n and N') and ``error`` (N' to exact)."""
    s = q.state
    bv = q.probe_samples.vectors(s.effective_amplitude, mistake=s.mistake)
    g = bv.geometry
    return {
        "Ou": np.array(g.ou), "Ov": np.array(g.ov), "N": np.array(bv.base), "n": np.array(g.n), "D": np.array(bv.d),
        "N'": np.array(bv.n_prime), "exact": np.array(bv.n_exact), "point": np.array(g.point),
        "displaced": np.array(bv.displaced), "bu": float(bv.bu), "bv": float(bv.bv), "b": float(bv.b),
        "angle": float(bv.angle_deg), "error": float(bv.error_deg),
    }


@derived(reads=("shape.surface", "bump", "displaced"), uses=("height",))
def normal_field(q) -> tuple[np.ndarray, np.ndarray]:
    """A sparse field of unit N' (the one in use) at cell centres: (points, unit vectors), each (K, 3)."""
    s = q.state
    surface = make_surface(s.surface)
    nu, nv = FIELD_GRID[s.surface]
    uv = grid_uv(nu, nv)[:, :-1].reshape(-1, 2) if surface.wrap_u else grid_uv(nu, nv).reshape(-1, 2)
    uv = uv + 0.5 / np.array([nu, nv])  # cell centres: never on a pole or an edge
    uv = uv[(uv[:, 0] < 1) & (uv[:, 1] < 1)]
    bv = bump_vectors(surface, q.height, s.effective_amplitude, uv, mistake=s.mistake)
    points = bv.displaced if s.displaced else bv.geometry.point
    return np.ascontiguousarray(points), normalize(bv.n_prime, fallback=bv.geometry.n)


def height_image(height, size: int = TEXTURE_SIZE) -> np.ndarray:
    """B as an 8-bit grey RGB image, row 0 at v = 1 (the image convention of :mod:`explorer.texture`)."""
    values = getattr(height, "values", None)
    if values is None:
        values = height.height(texel_centres(size, size))
    b = np.asarray(values, dtype=np.float64)
    lo, hi = float(b.min()), float(b.max())
    t = (b - lo) / (hi - lo) if hi > lo else np.full_like(b, 0.5)
    g = np.rint(40 + 200 * t).astype(np.uint8)
    return np.repeat(g[..., None], 3, axis=-1)


@derived(uses=("height",))
def height_texture(q) -> np.ndarray:
    """The height field shown on the 3D surface (texture ``height``)."""
    return height_image(q.height)


@derived(uses=("normal_map",))
def normal_texture(q) -> np.ndarray:
    """The baked normal map as 8-bit OpenGL RGB on the 3D surface (texture ``normal``)."""
    return encode_rgb8(q.normal_map.texels, "opengl")


# ---------------------------------------------------------------- what each layer reads


def _probe_reads(state):
    return APP_QUANTITIES.reads_of("probe_vectors")


def _surface(state):
    reads = ("shape.surface", "shape.tessellation", "displaced")
    return reads + RENDER.reads_of("displaced_mesh") if state.displaced else reads


def _texture(state):
    if state.texture == "none":
        return None
    return ("texture",) + APP_QUANTITIES.reads_of(f"{state.texture}_texture")


def _light(state):
    return ("light", "shape.surface", "glyphs", "displaced") + (_probe_reads(state) if state.glyphs else ())


# layer -> (panes it belongs to, what it reads given the state; None when hidden)
LAYERS = {
    "camera": (None, lambda st: ("shape.surface", "view")),
    "surface": ("scene", _surface),
    "texture": ("scene", _texture),
    "probe": (None, _probe_reads),
    "glyphs": ("scene", lambda st: (("glyphs", "displaced") + _probe_reads(st)) if st.glyphs else None),
    "light": ("scene", _light),
    "field": ("scene", lambda st: ("field",) + APP_QUANTITIES.reads_of("normal_field") if st.field else None),
    "image": ("image", lambda st: ("error_map",) + WHOLE_SCENE),
    "marker": ("image", lambda st: ("probe", "error_map") + WHOLE_SCENE),
    "readout": (None, lambda st: ("probe",) + WHOLE_SCENE),
    "legend": ("scene", lambda st: ("bump.mistake", "displaced", "glyphs", "field")),
    "help": (None, lambda st: ("help",) if st.help else None),
    "caption": (None, lambda st: ("caption",) if st.caption else None),
    "notice": (None, lambda st: ("notice",) if st.notice else None),
    "marks": ("scene", lambda st: ("marks",) if st.marks else None),
    "labels": ("scene", lambda st: (("glyphs", "displaced", "shape.surface", "view") + _probe_reads(st))
               if st.glyphs else None),
}


def layer_reads(state, panes: str = "both") -> dict[str, tuple | None]:
    """What each layer reads in ``state`` (None: hidden, or its pane is not shown)."""
    out = {}
    for name, (pane, reads) in LAYERS.items():
        shown = pane is None or panes in ("both", pane)
        out[name] = reads(state) if shown else None
    return out


def layer_keys(state, panes: str = "both") -> dict[str, tuple | None]:
    """The key of each layer: the values of everything it reads; ``None`` for a hidden layer.

    Layers: ``camera`` (both views' camera), ``surface`` (the 3D mesh, displaced or not),
    ``texture``, ``probe`` (Ou, Ov, N, D, N' at the probe, for glyphs and readout),
    ``glyphs``, ``light`` (light arrow, handle and the 3D view's lamp), ``field``,
    ``image`` (the CPU picture), ``marker`` (the probe on the image), ``readout``,
    ``legend``, ``help``, ``caption``, ``notice``, ``labels`` (the arrows' fit to the
    view and their labels, which read the camera).
    """
    return {name: None if reads is None else state.key(reads) for name, reads in layer_reads(state, panes).items()}


_NEVER_SHOWN = object()


def layers_to_update(shown: dict, keys: dict, redo=(), full_picture: bool = False) -> list[str]:
    """The layers a view updates to go from the layer keys it last drew, ``shown`` (empty at first), to ``keys``.

    Each layer whose key changed (a layer never drawn counts as changed, hidden or not), those named in
    ``redo``, and the image when ``full_picture``: a preview is on screen and the camera came to rest.
    The window (:meth:`explorer.app.window.Explorer.apply`) and the web page
    (:meth:`explorer.web.view.PageView.update`) both decide with it.
    """
    changed = [k for k, v in keys.items() if shown.get(k, _NEVER_SHOWN) != v or k in redo]
    if full_picture and "image" not in changed:
        changed.append("image")
    return changed
