"""The widget strip: which sliders, selectors and toggles there are, what each changes, and keeping them in step.

:class:`Controls` builds the widgets of :mod:`explorer.app.widgets` in the control
strip's renderer, each bound to a pure ``value -> AppState`` change that it hands to
``apply``; :meth:`Controls.sync` moves them to a state without firing them (after
every change, whatever its source: key, pick, lesson step); :meth:`Controls.place`
puts them where the :class:`~explorer.app.layout.Layout` says. The light sliders and
the amplitude slider stream while dragged (every technique re-shades live; only a
surface or camera change re-rasterizes); the selectors apply on release.
"""

from __future__ import annotations

from typing import Callable

from ..scene import TECHNIQUE_NAMES
from .layout import TOGGLE_LABELS, TOGGLES
from .state import CHOICES, ELEVATION_RANGE, AppState
from .text import font_file, plain


class Controls:
    """Sliders and toggles of the strip.

    Parameters
    ----------
    interactor, renderer
        The window's interactor and the strip's renderer.
    state : callable
        () -> the current AppState.
    apply : callable
        A new AppState -> None (the explorer's guarded apply).
    """

    def __init__(self, interactor, renderer, state: Callable[[], AppState], apply: Callable[[AppState], None]):
        from .widgets import Slider, Toggle

        self._state = state
        deg = "\u00b0" if font_file() else " deg"

        def to(make):
            return lambda value: apply(make(value))

        st = state
        self.sliders = {
            "azimuth": Slider("azimuth", interactor, renderer, to(lambda v: st().with_light_angles(azimuth=v)),
                              lambda v: f"light azimuth  {v:.0f}{deg}", rng=(-180.0, 180.0), stream=True),
            "elevation": Slider("elevation", interactor, renderer, to(lambda v: st().with_light_angles(elevation=v)),
                                lambda v: f"light elevation  {v:.0f}{deg}", rng=ELEVATION_RANGE, stream=True),
            "amplitude": Slider("amplitude", interactor, renderer, to(lambda v: st().with_scene(amplitude=float(v))),
                                lambda v: f"bump amplitude a  {float(v):.4g}", rng=(0.0, 1.0), stream=True),
            "technique": Slider("technique", interactor, renderer, to(lambda c: st().with_scene(technique=c)),
                                lambda c: f"technique:  {c}", choices=TECHNIQUE_NAMES),
            "surface": Slider("surface", interactor, renderer, to(lambda c: st().with_surface(c)),
                              lambda c: f"surface:  {c}", choices=CHOICES["surface"]),
            "height": Slider("height", interactor, renderer, to(lambda c: st().with_height(c)),
                             lambda c: f"height map:  {c}", choices=CHOICES["height"]),
            "texture": Slider("texture", interactor, renderer, to(lambda c: st().replace(texture=c)),
                              lambda c: f"3D texture:  {c}", choices=CHOICES["texture"]),
            "renorm": Slider("renorm", interactor, renderer, to(lambda c: st().with_scene(renorm=c)),
                             lambda c: f"renormalize:  {c}", choices=CHOICES["renorm"]),
        }
        change = {
            "glyphs": lambda on: st().replace(glyphs=on),
            "field": lambda on: st().replace(field=on),
            "displaced": lambda on: st().replace(displaced=on),
            "error_map": lambda on: st().replace(error_map=on),
            "mistake": lambda on: st().with_scene(mistake=on),
            "directx": lambda on: st().with_scene(green="directx" if on else "opengl"),
            "normal8": lambda on: st().with_scene(normal_bits=8 if on else 32),
        }
        unicode_ok = font_file() is not None
        self.toggles = {name: Toggle(name, interactor, renderer, to(change[name]), plain(TOGGLE_LABELS[name], unicode_ok))
                        for name in TOGGLES}
        self._amplitude_range = None
        for wdg in self.widgets():
            wdg.enable()

    def widgets(self):
        return (*self.sliders.values(), *self.toggles.values())

    def place(self, lay) -> None:
        """Put every widget where ``lay`` says (titles and labels at the layout's control font)."""
        strip = (lay.controls[2] - lay.controls[0], lay.controls[3] - lay.controls[1]) if lay.controls else (1, 1)
        for name, (title_xy, (p0, p1)) in lay.sliders.items():
            self.sliders[name].place(title_xy, p0, p1, lay.control_font, strip, knob=lay.font)
        for name, (rect, label_xy) in lay.toggles.items():
            self.toggles[name].place(rect, label_xy, lay.control_font)

    def sync(self, state: AppState) -> None:
        """Move every widget to ``state`` without firing it (only those that differ: each change costs a redraw)."""
        s = state.scene
        az, el = state.light_angles
        sl = self.sliders
        rng = state.amplitude_range
        if rng != self._amplitude_range:
            sl["amplitude"].set_range(*rng)
            self._amplitude_range = rng
        values = {"azimuth": az, "elevation": min(max(el, ELEVATION_RANGE[0]), ELEVATION_RANGE[1]),
                  "amplitude": s.effective_amplitude, "technique": s.technique, "surface": s.surface,
                  "height": s.height if s.height in CHOICES["height"] else CHOICES["height"][0],
                  "texture": state.texture, "renorm": s.renorm}
        for name, v in values.items():
            if sl[name].shown != v:
                sl[name].set(v)
        flags = {"glyphs": state.glyphs, "field": state.field, "displaced": state.displaced,
                 "error_map": state.error_map, "mistake": s.mistake, "directx": s.green == "directx",
                 "normal8": s.normal_bits == 8}
        for name, on in flags.items():
            if self.toggles[name].value != on:
                self.toggles[name].set(on)

    def off(self) -> None:
        for wdg in self.widgets():
            wdg.widget.Off()
