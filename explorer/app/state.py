"""The app's one state: a :class:`~explorer.scene.Scene`, the probe and the view toggles (pure; no VTK).

Every widget, key and pick builds a new :class:`AppState` with :meth:`AppState.replace`
or one of the small ``with_*`` helpers below, and hands it to
:meth:`explorer.app.window.Explorer.apply`. The explorer compares, per layer, the
:func:`~explorer.app.layers.layer_keys` of the new state with those of the old one
and updates a layer only when its key changed. A key is generated from what the
layer declares it reads (:meth:`AppState.key`), and is ``None`` when the layer is
hidden (a hidden layer computes nothing): there are no dirty flags to forget.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..heights import HEIGHT_NAMES
from ..lighting import Light
from ..scene import RENORM_MODES, TECHNIQUE_NAMES, Scene
from ..surfaces import SURFACES, make_surface

TEXTURES = ("none", "height", "normal")
SURFACE_NAMES = tuple(SURFACES)
HEIGHT_CHOICES = tuple(HEIGHT_NAMES)

# A probe (u, v) that every preset camera of each surface sees (tested at 512 x 512; the torus's front view
# excepted, which sees the top of its tube edge-on), right of the middle of the default picture, where N
# is seen from the side. Each sits on a mortar line of the default brick height, so D is visible.
DEFAULT_PROBE = {"plane": (0.7, 0.6471), "sphere": (0.9425, 0.7822), "torus": (0.91, 0.2274), "cylinder": (0.89, 0.3575)}



def app_scene(**changes) -> Scene:
    """The app's starting scene: :class:`Scene`'s defaults with an image height's (Bu, Bv) filtered by each
    pixel's footprint (``maps.mip``), so the default brick on the sphere shows no point-sampling speckle at
    the pole, where its texels shrink below a pixel. The ``P`` key and the "point sampling" toggle show the
    raw point sampling (a lesson on aliasing)."""
    return Scene(mip=True).replace(**changes) if changes else Scene(mip=True)


APP_FIELDS = ("probe", "glyphs", "field", "displaced", "texture", "error_map", "help", "caption", "notice", "marks")
ELEVATION_RANGE = (-10.0, 90.0)
AMPLITUDE_SPAN = 6.0  # the amplitude slider runs from 0 to this many times the height's default amplitude


@dataclass(frozen=True)
class AppState:
    """Everything the window shows.

    Attributes
    ----------
    scene : Scene
        What both views picture (the CPU image renders exactly this scene); by default
        :func:`app_scene`.
    probe : (float, float)
        The (u, v) where the glyphs stand and the readout is evaluated.
    glyphs : bool
        Show Ou, Ov, N, D, N' and L at the probe.
    field : bool
        Show a sparse field of N' glyphs over the surface.
    displaced : bool
        Show the surface truly displaced, O' = O + a B n, in the 3D view.
    texture : str
        ``none``, ``height`` (B as grey) or ``normal`` (the baked normal map as RGB) on the 3D surface.
    error_map : bool
        Show the angle error against the exact displaced normal instead of the shaded image.
    help : bool
        Show the overlay listing the keyboard shortcuts.
    caption : str or None
        A caption (lessons): across the top of the live window, above the legend in
        snapshots. A line that is one ``$...$`` formula is typeset.
    notice : str or None
        A one-line message shown for a moment in place of the key hint (a saved file's
        name, "last step").
    marks : tuple
        Dashed world-space segments over the 3D view (a lesson's rotation axis): (label or
        None, origin (3,), vector (3,), (r, g, b) in 0..255) tuples, as a lesson's
        :func:`~explorer.lesson.base.vtk` panel gives them.
    """

    scene: Scene = field(default_factory=app_scene)
    probe: tuple[float, float] | None = None
    glyphs: bool = True
    field: bool = False
    displaced: bool = False
    texture: str = "none"
    error_map: bool = False
    help: bool = False
    caption: str | None = None
    notice: str | None = None
    marks: tuple = ()

    def __post_init__(self):
        if not isinstance(self.scene, Scene):
            raise ValueError(f"app state needs a Scene, got {type(self.scene).__name__}")
        if self.scene.surface not in SURFACES:
            raise ValueError("the explorer needs a parametric surface (plane, sphere, torus, cylinder); "
                             "render meshes with `bump-explorer render --mesh`")
        probe = DEFAULT_PROBE[self.scene.surface] if self.probe is None else self.probe
        try:
            u, v = (float(x) for x in probe)
        except (TypeError, ValueError):
            raise ValueError(f"probe must be two numbers (u, v), got {probe!r}") from None
        if not (math.isfinite(u) and math.isfinite(v)):
            raise ValueError(f"probe must be finite, got {probe!r}")
        object.__setattr__(self, "probe", (min(max(u, 0.0), 1.0), min(max(v, 0.0), 1.0)))
        if self.texture not in TEXTURES:
            raise ValueError(f"unknown texture {self.texture!r}; choose one of {', '.join(TEXTURES)}")
        for name in ("glyphs", "field", "displaced", "error_map", "help"):
            object.__setattr__(self, name, bool(getattr(self, name)))
        object.__setattr__(self, "marks", tuple(_mark(m) for m in self.marks))

    def replace(self, **changes) -> "AppState":
        """A new state with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    def read(self, name: str):
        """An app field (``probe``, ``glyphs``...) or a scene part / ``part.field`` (see :meth:`Scene.read`)."""
        if name in APP_FIELDS:
            return getattr(self, name)
        return self.scene.read(name)

    def key(self, reads) -> tuple:
        """The values of everything named in ``reads``: the key of a layer or quantity that reads them."""
        return tuple(self.read(name) for name in reads)

    def with_scene(self, **changes) -> "AppState":
        """A new state whose scene has some fields changed."""
        return self.replace(scene=self.scene.replace(**changes))

    def with_camera(self, eye, target, up, ortho_height: float | None = None) -> "AppState":
        """The 3D view's camera as the scene's look-at (both views then show it).

        An orthographic view (the ``top`` preset, or an ``ortho_height`` look-at) stays
        orthographic, with ``ortho_height`` if given (a zoom) or its own height; a
        perspective view stays perspective and ignores it.
        """
        from ..render.context import scene_camera

        cam = scene_camera(self.scene)
        ortho = {"ortho_height": cam.ortho_height if ortho_height is None else float(ortho_height)} \
            if cam.orthographic else {}
        return self.with_scene(look_at=(tuple(eye), tuple(target), tuple(up)), **ortho)

    # ------------------------------------------------------------ light as the sliders see it
    @property
    def light_angles(self) -> tuple[float, float]:
        """(azimuth, elevation) in degrees of the direction towards the light, seen from the surface centre."""
        return light_angles(self.scene.light, surface_centre(self.scene.surface))

    def with_light_angles(self, azimuth: float | None = None, elevation: float | None = None) -> "AppState":
        """A directional light at the given angles (the one not given is kept)."""
        az, el = self.light_angles
        az = az if azimuth is None else float(azimuth)
        el = el if elevation is None else float(elevation)
        if not (math.isfinite(az) and math.isfinite(el)):
            raise ValueError("light angles must be finite")
        az = (az + 180.0) % 360.0 - 180.0
        el = min(max(el, -90.0), 90.0)
        return self.with_scene(light=Light.from_angles(az, el, colour=self.scene.light.colour))

    def with_light_direction(self, direction) -> "AppState":
        """A directional light towards ``direction`` (any non-zero length)."""
        d = np.asarray(direction, dtype=np.float64)
        if d.shape != (3,) or not np.all(np.isfinite(d)) or not np.any(d != 0):
            raise ValueError(f"light direction must be 3 finite numbers, not all zero, got {direction!r}")
        return self.with_scene(light=Light("directional", tuple(d / np.linalg.norm(d)), self.scene.light.colour))

    # ------------------------------------------------------------ choices that reset related fields
    def with_surface(self, name: str) -> "AppState":
        """Another surface: its preset camera, default amplitude and default probe."""
        if name not in SURFACES:
            raise ValueError(f"unknown surface {name!r}; choose one of {', '.join(SURFACES)}")
        s = self.scene.replace(surface=name, look_at=None, amplitude=None)
        return self.replace(scene=s, probe=DEFAULT_PROBE[name])

    def with_height(self, name: str) -> "AppState":
        """Another height field, at its default amplitude and frequency."""
        return self.with_scene(height=name, amplitude=None, k=None)

    @property
    def amplitude_range(self) -> tuple[float, float]:
        """The amplitude slider's range for this surface and height."""
        return (0.0, AMPLITUDE_SPAN * self.scene.replace(amplitude=None).effective_amplitude)


def _mark(mark) -> tuple:
    """One of :attr:`AppState.marks` as plain, hashable numbers (one clear error if it is not one)."""
    try:
        label, origin, vector, rgb = mark
        out = (None if label is None else str(label), tuple(float(x) for x in origin),
               tuple(float(x) for x in vector), tuple(int(c) for c in rgb))
    except (TypeError, ValueError):
        raise ValueError(f"a mark is (label, origin, vector, (r, g, b)), got {mark!r}") from None
    if len(out[1]) != 3 or len(out[2]) != 3 or len(out[3]) != 3 or not all(map(math.isfinite, out[1] + out[2])):
        raise ValueError(f"a mark needs a finite 3D origin and vector and an RGB colour, got {mark!r}")
    return out


def surface_centre(surface: str) -> tuple[float, float, float]:
    """The point the light angles are measured from (and the light handle circles)."""
    return make_surface(surface).centre


def surface_scale(surface: str) -> float:
    """The radius of a sphere around the centre that holds the surface."""
    return make_surface(surface).scale


def light_angles(light: Light, centre=(0.0, 0.0, 0.0)) -> tuple[float, float]:
    """Azimuth (from +x towards +y) and elevation of the direction towards ``light``, degrees."""
    v = np.asarray(light.vector, dtype=np.float64)
    if light.kind == "point":
        v = v - np.asarray(centre)
    n = float(np.linalg.norm(v))
    if n == 0:
        return (0.0, 90.0)
    az = math.degrees(math.atan2(v[1], v[0])) if abs(v[0]) + abs(v[1]) > 1e-15 * n else 0.0
    el = math.degrees(math.asin(max(-1.0, min(1.0, v[2] / n))))
    return (az, el)


def is_finite_state(state: AppState) -> bool:
    """No NaN or inf anywhere in the state's numbers (the random-event test checks this)."""
    s = state.scene
    nums = [*state.probe, *s.light.vector, s.effective_amplitude, *state.light_angles]
    if s.look_at is not None:
        nums += [x for triple in s.look_at for x in triple]
    return all(math.isfinite(x) for x in nums)


CHOICES = {
    "technique": TECHNIQUE_NAMES,
    "surface": SURFACE_NAMES,
    "height": HEIGHT_CHOICES,
    "texture": TEXTURES,
    "renorm": RENORM_MODES,
}
