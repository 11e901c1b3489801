"""Keyboard shortcuts: key -> a pure change of the app state (no VTK).

VTK's own character shortcuts (3 stereo, w/s wireframe/surface, e/q exit, r reset
camera, f fly-to, p pick, j/t/c/a style, u user) and PyVista's (v isometric, Up/Down
zoom, q close) are switched off by the window, so a stray key can never turn on
stereo or wireframe in front of a class. Four of those letters are the app's own
window actions (:data:`WINDOW_KEYS`: quit, save a PNG, full screen, reset), which act
on the window rather than on the state; Up/Down are the light elevation (the mouse
wheel still zooms). ``n`` and ``b`` are reserved for lessons (next / back, see
:meth:`explorer.app.window.Explorer.on_step`).
"""

from __future__ import annotations

from typing import Callable

from ..scene import RENORM_MODES, TECHNIQUE_NAMES
from .state import SURFACE_NAMES, HEIGHT_CHOICES, TEXTURES, AppState

RESERVED = ("n", "b")  # lessons: next, back
# keysym -> (label for the help, description, the window's action)
WINDOW_KEYS = {
    "q": ("q  or  Esc", "quit", "quit"),
    "Escape": ("", "", "quit"),
    "s": ("s", "save the window as a PNG (its name is shown)", "save"),
    "f": ("f", "full screen on / off", "fullscreen"),
    "r": ("r", "reset everything to the start", "reset"),
}
VTK_DEFAULT_KEYS = ("3", "w", "s", "e", "q", "r", "f", "p", "j", "t", "c", "a", "u", "m", "v", "b", "C")


def _cycle(seq, current, step=1):
    i = seq.index(current) if current in seq else 0
    return seq[(i + step) % len(seq)]


def _amp(state: AppState, factor: float) -> AppState:
    lo, hi = state.amplitude_range
    a = state.scene.effective_amplitude * factor
    if a <= 0:
        a = hi / 40
    return state.with_scene(amplitude=float(min(max(a, lo), hi)))


def _tech(step):
    return lambda s: s.with_scene(technique=_cycle(TECHNIQUE_NAMES, s.scene.technique, step))


# keysym -> (label for the help, description, state -> state)
KEYMAP: dict[str, tuple[str, str, Callable[[AppState], AppState]]] = {
    "h": ("h  or  ?", "show / hide this help", lambda s: s.replace(help=not s.help)),
    "question": ("", "", lambda s: s.replace(help=not s.help)),
    "Left": ("\u2190  \u2192", "light azimuth \u2212/+ 10\u00b0", lambda s: s.with_light_angles(azimuth=s.light_angles[0] - 10)),
    "Right": ("", "", lambda s: s.with_light_angles(azimuth=s.light_angles[0] + 10)),
    "Up": ("\u2191  \u2193", "light elevation +/\u2212 5\u00b0",
           lambda s: s.with_light_angles(elevation=min(90.0, s.light_angles[1] + 5))),
    "Down": ("", "", lambda s: s.with_light_angles(elevation=max(-10.0, s.light_angles[1] - 5))),
    "bracketright": ("[  ]", "bump amplitude \u00f7/\u00d7 1.25", lambda s: _amp(s, 1.25)),
    "bracketleft": ("", "", lambda s: _amp(s, 1 / 1.25)),
    "period": (",  .", "previous / next technique", _tech(1)),
    "comma": ("", "", _tech(-1)),
    "o": ("o", "next surface", lambda s: s.with_surface(_cycle(SURFACE_NAMES, s.scene.surface))),
    "i": ("i", "next height map", lambda s: s.with_height(_cycle(HEIGHT_CHOICES, s.scene.height))),
    "l": ("l", "texture on the 3D surface: none / height / normal map",
          lambda s: s.replace(texture=_cycle(TEXTURES, s.texture))),
    "z": ("z", "Dot3 renormalization: none / normalize / cube map",
          lambda s: s.with_scene(renorm=_cycle(RENORM_MODES, s.scene.renorm))),
    "g": ("g", "arrows at the probe on / off", lambda s: s.replace(glyphs=not s.glyphs)),
    "y": ("y", "field of N\u2032 arrows on / off", lambda s: s.replace(field=not s.field)),
    "d": ("d", "true displacement of the 3D surface on / off", lambda s: s.replace(displaced=not s.displaced)),
    "x": ("x", "error heat map instead of the image", lambda s: s.replace(error_map=not s.error_map)),
    "k": ("k", "the classic mistake n + D on / off", lambda s: s.with_scene(mistake=not s.scene.mistake)),
    "P": ("P", "point-sampled heights on / off",
          lambda s: s.with_scene(mip=not s.scene.mip)),
    "G": ("G", "decode the normal map with DirectX green (mistake)",
          lambda s: s.with_scene(green="opengl" if s.scene.green == "directx" else "directx")),
    "Home": ("Home", "back to the preset camera", lambda s: s.with_scene(look_at=None, ortho_height=None)),
}

MOUSE_HELP = (
    ("click", "on the surface or the image: move the probe"),
    ("drag", "on the image: drag the probe;  on the 3D view: turn the camera"),
    ("wheel", "on the 3D view: zoom"),
    ("middle-drag", "on the 3D view: pan"),
    ("right-drag", "on the 3D view: zoom"),
    ("sphere", "drag the small sphere to move the light"),
)
NO_LESSON = "n, b: no lesson is open"
"""The notice for ``n`` / ``b`` in a window that shows no lesson."""


def help_lines() -> list[tuple[str, str]]:
    """(keys, what they do) rows for the help overlay."""
    rows = [(label, text) for label, text, _ in KEYMAP.values() if label]
    rows.append(("n  b", "next / back (in lessons)"))
    rows += [(label, text) for label, text, _ in WINDOW_KEYS.values() if label]
    return rows + list(MOUSE_HELP)


def apply_key(state: AppState, keysym: str) -> AppState | None:
    """The state after pressing ``keysym``, or None if the key does nothing here."""
    entry = KEYMAP.get(keysym)
    return None if entry is None else entry[2](state)
