"""What the widget strip holds: which sliders, selectors and toggles there are and what each changes (no VTK).

What each widget is (its name, title, range or choices) and what it changes are
declared once, here, as pure data over :class:`~explorer.app.state.AppState`
(:data:`SLIDERS`, :data:`TOGGLE_CHANGES`, :func:`widget_values`); the window's VTK
widgets (:mod:`explorer.app.vtk_widgets`) and the web page's controls
(:mod:`explorer.web.page`) are two views of it. The light sliders and the amplitude
slider stream while dragged (every technique re-shades live; only a surface or camera
change re-rasterizes); the selectors apply on release.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

from ..scene import TECHNIQUE_NAMES
from .state import CHOICES, ELEVATION_RANGE, AppState


@dataclass(frozen=True)
class SliderSpec:
    """One slider or selector of the strip.

    Attributes
    ----------
    title : callable
        (value, degree sign) -> the text shown above it.
    change : callable
        (state, value) -> the new AppState.
    rng : (float, float) or None
        A continuous slider's range (None for the amplitude, whose range is the state's
        :attr:`~explorer.app.state.AppState.amplitude_range`, and for selectors).
    choices : tuple of str or None
        A selector's options.
    stream : bool
        Fires while dragged, not only on release.
    """

    title: Callable
    change: Callable
    rng: tuple | None = None
    choices: tuple | None = None
    stream: bool = False


SLIDERS: dict[str, SliderSpec] = {
    "azimuth": SliderSpec(lambda v, deg: f"light azimuth  {v:.0f}{deg}", lambda s, v: s.with_light_angles(azimuth=v),
                          rng=(-180.0, 180.0), stream=True),
    "elevation": SliderSpec(lambda v, deg: f"light elevation  {v:.0f}{deg}",
                            lambda s, v: s.with_light_angles(elevation=v), rng=ELEVATION_RANGE, stream=True),
    "amplitude": SliderSpec(lambda v, deg: f"bump amplitude a  {float(v):.4g}",
                            lambda s, v: s.with_scene(amplitude=float(v)), stream=True),
    "technique": SliderSpec(lambda c, deg: f"technique:  {c}", lambda s, c: s.with_scene(technique=c),
                            choices=TECHNIQUE_NAMES),
    "surface": SliderSpec(lambda c, deg: f"surface:  {c}", lambda s, c: s.with_surface(c), choices=CHOICES["surface"]),
    "height": SliderSpec(lambda c, deg: f"height map:  {c}", lambda s, c: s.with_height(c), choices=CHOICES["height"]),
    "texture": SliderSpec(lambda c, deg: f"3D texture:  {c}", lambda s, c: s.replace(texture=c),
                          choices=CHOICES["texture"]),
    "renorm": SliderSpec(lambda c, deg: f"renormalize:  {c}", lambda s, c: s.with_scene(renorm=c),
                         choices=CHOICES["renorm"]),
}

# toggle -> (state, on) -> the new AppState (labels: explorer.app.layout.TOGGLE_LABELS)
TOGGLE_CHANGES: dict[str, Callable] = {
    "glyphs": lambda s, on: s.replace(glyphs=on),
    "field": lambda s, on: s.replace(field=on),
    "displaced": lambda s, on: s.replace(displaced=on),
    "error_map": lambda s, on: s.replace(error_map=on),
    "mistake": lambda s, on: s.with_scene(mistake=on),
    "directx": lambda s, on: s.with_scene(green="directx" if on else "opengl"),
    "normal8": lambda s, on: s.with_scene(normal_bits=8 if on else 32),
    "point": lambda s, on: s.with_scene(mip=not on),
}


def widget_values(state: AppState) -> tuple[dict, dict]:
    """What every widget shows for ``state``: (slider and selector values, toggle values)."""
    s = state.scene
    az, el = state.light_angles
    values = {"azimuth": az, "elevation": min(max(el, ELEVATION_RANGE[0]), ELEVATION_RANGE[1]),
              "amplitude": s.effective_amplitude, "technique": s.technique, "surface": s.surface,
              "height": s.height if s.height in CHOICES["height"] else CHOICES["height"][0],
              "texture": state.texture, "renorm": s.renorm}
    flags = {"glyphs": state.glyphs, "field": state.field, "displaced": state.displaced,
             "error_map": state.error_map, "mistake": s.mistake, "directx": s.green == "directx",
             "normal8": s.normal_bits == 8, "point": not s.mip}
    return values, flags
