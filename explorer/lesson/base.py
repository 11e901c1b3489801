"""The lesson base class and the panels a snapshot is made of.

A lesson is a small class whose :meth:`Lesson.story` tells one idea of the lecture
step by step, manim-style: it changes the scene with :meth:`Lesson.set` and takes
named snapshots with :meth:`Lesson.snap`. Nothing is rendered while the story runs:
each snapshot is recorded as a :class:`Step` (the scene at that moment, the probe,
the caption, the formula and the panels to draw), so the same story serves the
headless runner (which renders every step to a PNG) and the app (which steps
through the recorded scenes live with the n / b keys and shows the caption).

Panels are lazy descriptions, bound to the lesson's scene when the snapshot is
taken::

    cpu(technique="emboss")      # the CPU image of the current scene with one change
    error(amplitude=0.1)         # the angle error against the exact displaced normal
    vtk(panes="scene")           # the VTK scene with the Ou, Ov, N, D, N' glyphs at the probe
    plot(draw)                   # a matplotlib figure drawn by draw(ax) (numbers from the core)
    table(rows)                  # a numeric panel (monospace text)
    picture(array_or_function)   # any image: a height map, a normal map...
    pixels(fn, title="|N|")      # a per-pixel quantity of the CPU frame, as a heat map
    equations([...])             # lines of mathtext (a derivation)

and :func:`wrong` / :func:`right` label a panel as the mistake or the right picture.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from typing import Any, Callable


from ..lighting import Light
from ..scene import Scene

_SLUG = re.compile(r"^[a-z0-9][a-z0-9-]*$")


def _light_angles(light: Light) -> tuple[float, float]:
    x, y, z = light.vector
    r = math.sqrt(x * x + y * y + z * z)
    return math.degrees(math.atan2(y, x)), math.degrees(math.asin(max(-1.0, min(1.0, z / r))))


def apply_changes(scene: Scene, changes: dict) -> Scene:
    """``scene.replace(**changes)``, where ``azimuth`` / ``elevation`` (degrees) set a directional light."""
    changes = dict(changes)
    az, el = changes.pop("azimuth", None), changes.pop("elevation", None)
    if az is not None or el is not None:
        az0, el0 = _light_angles(scene.light)
        changes["light"] = Light.from_angles(az0 if az is None else az, el0 if el is None else el)
    return scene.replace(**changes) if changes else scene


@dataclass(frozen=True)
class Panel:
    """One picture of a snapshot, before rendering.

    Attributes
    ----------
    kind : str
        ``cpu``, ``error``, ``pixels``, ``vtk``, ``plot``, ``equations``, ``table`` or ``picture``.
    changes : dict
        Scene changes relative to the lesson's scene at snapshot time.
    label : str
        Drawn above the panel.
    verdict : str or None
        ``wrong`` (red, crossed), ``right`` (green, ticked) or None.
    options : dict
        Kind-specific: ``vmax`` (error), ``panes`` (vtk), ``mark_probe`` (cpu), ...
    payload : any
        ``plot``: a function draw(ax) or draw(fig); ``table``: rows of strings;
        ``picture``: an image array or a function (w, h) -> image.
    scene, probe :
        Filled in by :meth:`Lesson.snap`.
    """

    kind: str
    changes: dict = field(default_factory=dict)
    label: str = ""
    verdict: str | None = None
    options: dict = field(default_factory=dict)
    payload: Any = None
    scene: Scene | None = None
    probe: tuple[float, float] | None = None

    def bind(self, scene: Scene, probe) -> "Panel":
        """The panel with its scene resolved against the lesson's current scene."""
        if self.kind in ("cpu", "error", "pixels", "vtk"):
            return dataclasses.replace(self, scene=apply_changes(scene, self.changes), probe=probe)
        return dataclasses.replace(self, probe=probe)


def cpu(label: str = "", mark_probe: bool = False, crop=None, multiple: int = 1, **changes) -> Panel:
    """The CPU image of the lesson's scene with ``changes`` (Scene fields, or azimuth / elevation).

    ``crop`` = (x0, y0, x1, y1), fractions of the image: a close-up of the image rendered at
    the panel's size, each of its pixels enlarged by a whole factor (the pixels themselves, not
    a finer render), for a detail that is too small to see at slide size. ``multiple``: the
    image's side is a multiple of it (beside a :func:`picture` of that many texels, which is
    enlarged by a whole factor, both come out the same size).
    """
    return Panel("cpu", changes, label, options={"mark_probe": mark_probe, "crop": crop, "multiple": multiple})


def error(label: str = "", vmax: float | None = None, top: float | None = None, **changes) -> Panel:
    """Heat map of the angle between the technique's N' and the exact displaced normal (degrees).

    ``vmax`` fixes the top of the colour scale (give the same one to panels that are compared).
    ``top``: the largest error the bar prints (default the largest of its pixels), for a
    measurement over the whole surface that the caption quotes too, formatted by
    :func:`explorer.render.image.deg_text` in both.
    """
    return Panel("error", changes, label, options={"vmax": vmax, "top": top})


def pixels(fn: Callable, label: str = "", title: str = "", vmax: float | None = None, vmin: float = 0.0,
           **changes) -> Panel:
    """A per-pixel quantity of the CPU frame of the scene with ``changes``.

    ``fn(frame)`` returns values over the covered pixels: (P,) scalars, drawn as a heat
    map from ``vmin`` to ``vmax`` (default: the 99th percentile) with a colour bar
    titled ``title``, or (P, 3) colours in [0, 1].
    """
    return Panel("pixels", changes, label, options={"title": title, "vmax": vmax, "vmin": vmin}, payload=fn)


def equations(lines, label: str = "", **options) -> Panel:
    """Lines of mathtext (``$...$``) or text, one under the other: a derivation."""
    return Panel("equations", {}, label, options=options, payload=[str(x) for x in lines])


APP_TOGGLES = ("glyphs", "field", "displaced", "texture", "error_map", "side")


def vtk(label: str = "", panes: str = "scene", marks: Callable | None = None, **changes) -> Panel:
    """The app's VTK view: the surface with the Ou, Ov, N, D, N' and L glyphs at the probe.

    ``panes``: ``scene`` (the 3D view), ``both`` (3D view and CPU image) or ``image``.
    Besides scene changes, the app's toggles are accepted: ``side=True`` adds its text
    column (legend and probe readout), ``texture="height"`` or ``"normal"`` paints the
    surface, ``displaced=True`` shows the true displacement, ``field=True`` a field of N'.
    ``marks(scene, probe)`` may return extra world-space segments to draw, dashed, over
    the 3D view: (label or None, origin, vector, (r, g, b)) tuples, projected with the
    scene's camera (the app's 3D view uses the same one).
    """
    if panes not in ("scene", "image", "both"):
        raise ValueError(f"vtk panes must be scene, image or both, got {panes!r}")
    toggles = {k: changes.pop(k) for k in APP_TOGGLES if k in changes}
    return Panel("vtk", changes, label, options={"panes": panes, "toggles": toggles, "marks": marks})


def plot(draw: Callable, label: str = "", **options) -> Panel:
    """A matplotlib plot: ``draw(ax)`` fills one dark-themed axes (``draw(fig)`` with ``figure=True``)."""
    return Panel("plot", {}, label, options=options, payload=draw)


def table(rows, label: str = "", **options) -> Panel:
    """A numeric panel: rows of text drawn in a monospace font; ``rows`` may be a function called at render time."""
    return Panel("table", {}, label, options=options, payload=rows if callable(rows) else [str(r) for r in rows])


def picture(image, label: str = "", **options) -> Panel:
    """Any image: an array (H, W[, 3]) in [0, 1] or uint8, or a function (w, h) -> such an array."""
    return Panel("picture", {}, label, options=options, payload=image)


def wrong(panel: Panel, label: str | None = None) -> Panel:
    """Mark a panel as the mistake (red label with a cross)."""
    return dataclasses.replace(panel, verdict="wrong", label=panel.label if label is None else label)


def right(panel: Panel, label: str | None = None) -> Panel:
    """Mark a panel as the right picture (green label with a tick)."""
    return dataclasses.replace(panel, verdict="right", label=panel.label if label is None else label)


# scene field (or "error": an error map beside a picture) -> how the live app switches it
SWITCHES = (("mistake", "the mistake with k"), ("error", "the error map with x"), ("green", "the green channel with G"),
            ("normal_bits", "8-bit maps with the toggle"), ("renorm", "the renormalization with z"),
            ("technique", "the technique with , and ."))
LIVE_KINDS = ("vtk", "cpu", "error")  # what the live app can show of a slide: its 3D view, CPU image, error map


@dataclass(frozen=True)
class LiveView:
    """What the live app shows for a step: one of its slide's pictures, as the app's own toggles.

    The app has one CPU image beside the 3D view, so a slide of several pictures is shown
    live by one: the panel named by ``snap(..., shows=i)``, else the first ``vtk`` panel,
    else the first picture marked :func:`wrong` (the mistake the caption is about), else
    the first CPU image or error map; none of those (a plot, a table): the step's scene.

    Attributes
    ----------
    scene : Scene
        The shown panel's scene (the step's scene with the panel's changes).
    toggles : dict
        The app's toggles it sets (AppState fields): ``error_map`` for an error map, a
        vtk panel's ``displaced``, ``texture``, ``field``, ``glyphs``.
    label, verdict : str, str or None
        The shown panel's label and verdict ("" and None for the step's own scene).
    marks : callable or None
        A vtk panel's ``marks(scene, probe)``: dashed segments over the 3D view.
    numbers : callable or None
        ``numbers(scene, probe)`` -> lines the live caption shows (the slide's table, live).
    """

    scene: Scene
    toggles: dict = field(default_factory=dict)
    label: str = ""
    verdict: str | None = None
    marks: Callable | None = None
    numbers: Callable | None = None


def live_view(scene: Scene, panels, shows: int | None = None, numbers: Callable | None = None) -> LiveView:
    """The :class:`LiveView` of a step of ``scene`` made of ``panels`` (the rule in its docstring)."""
    if shows is not None:
        if not (0 <= shows < len(panels)) or panels[shows].kind not in LIVE_KINDS:
            raise ValueError(f"shows={shows} must name a {', '.join(LIVE_KINDS)} panel of the step")
        panel = panels[shows]
    else:
        live = [p for p in panels if p.kind in LIVE_KINDS]
        panel = next((p for p in live if p.kind == "vtk"), None) or next(
            (p for p in live if p.verdict == "wrong"), None) or next(iter(live), None)
    if panel is None:
        return LiveView(scene, numbers=numbers)
    toggles = {"error_map": True} if panel.kind == "error" else {}
    if panel.kind == "vtk":
        toggles = {k: v for k, v in panel.options.get("toggles", {}).items() if k != "side"}
    return LiveView(panel.scene, toggles, panel.label, panel.verdict, panel.options.get("marks"), numbers)


@dataclass(frozen=True)
class Step:
    """One recorded snapshot of a lesson.

    Attributes
    ----------
    name : str
        Slug, unique within the lesson (used in the file name).
    caption : str
        What the picture shows, in a sentence or two.
    formula : str
        A matplotlib mathtext formula (``$...$``) or plain text; may be empty.
    scene : Scene
        The lesson's scene when the snapshot was taken (what the app shows live).
    probe : (u, v)
        The glyph probe.
    panels : tuple of Panel
    key : bool
        The snapshot compared against the stored reference image.
    measured : bool
        Shows measured timings, so its pixels differ from run to run.
    columns : int or None
        Panels per row (None: all in one row).
    live : str
        The caption for the live app, where only the step's scene is on screen (one CPU
        image and the 3D view, not the slide's panels); empty: see :attr:`live_caption`.
    view : LiveView or None
        What the live app shows (:func:`live_view`; None: the step's scene).
    """

    name: str
    caption: str
    formula: str
    scene: Scene
    probe: tuple[float, float]
    panels: tuple[Panel, ...]
    key: bool = False
    measured: bool = False
    columns: int | None = None
    live: str = ""
    view: LiveView | None = None

    @property
    def shown(self) -> LiveView:
        """What the live app shows (:attr:`view`, or the step's scene)."""
        return self.view if self.view is not None else LiveView(self.scene)

    @property
    def live_caption(self) -> str:
        """What the live view's caption says: :attr:`live`, or the slide's caption when the slide shows
        one picture of the step's scene, or the slide's caption with a line saying which of its panels
        the live view shows and how to reach the others."""
        if self.live:
            return self.live
        pictures = [p for p in self.panels if p.kind in ("cpu", "error", "pixels", "vtk", "picture", "plot")]
        if len(pictures) <= 1:
            return self.caption
        labels = [p.label or p.kind for p in pictures]
        v = self.shown
        what = v.label or "this step's scene"
        extras = [v.scene.technique] + (["the error map"] if v.toggles.get("error_map") else [])
        changed = {k for p in pictures for k in p.changes}
        keys = [hint for name, hint in SWITCHES if name in changed or (name == "error" and any(
            p.kind == "error" for p in pictures) and any(p.kind != "error" for p in pictures))]
        return (f"{self.caption}\nLive: {what} ({', '.join(extras)}); the slide compares "
                f"{'; '.join(labels)}. Switch {', '.join(keys) or 'the technique with , and . or the selector'}.")

    @property
    def plain_formula(self) -> str:
        """The formula as plain Unicode text (for the app's caption and the index)."""
        return plain_formula(self.formula)

    @property
    def text(self) -> str:
        """Caption and formula as one plain string (for the app's on-screen caption)."""
        f = self.plain_formula
        return f"{self.caption}\n{f}" if f else self.caption


_TEX = {
    r"\times": "\u00d7", r"\cdot": "\u00b7", r"\Rightarrow": "\u21d2", r"\to": "\u2192", r"\approx": "\u2248",
    r"\neq": "\u2260", r"\propto": "\u221d", r"\partial": "\u2202", r"\nabla": "\u2207", r"\Vert": "\u2016",
    r"\Delta": "\u0394", r"\theta": "\u03b8", r"\pi": "\u03c0", r"\in": "\u2208", r"\angle": "\u2220",
    r"\quad": "   ", r"\qquad": "    ", r"\,": " ", r"\ ": " ", r"\max": "max", r"\sin": "sin", r"\cos": "cos",
    r"\mathrm": "", r"\mathbb": "", r"\lambda": "\u03bb", r"\infty": "\u221e",
}


def plain_formula(tex: str) -> str:
    """Turn a mathtext formula into readable plain text: Greek and operators as Unicode, no $, braces or _."""
    if not tex:
        return ""
    t = tex.replace("$", "")
    def frac(m):
        a, b = (x if re.fullmatch(r"[\w'\\]+", x) else f"({x})" for x in (m.group(1).strip(), m.group(2).strip()))
        return f"{a}/{b}"

    t = re.sub(r"\\frac\{([^{}]*)\}\{([^{}]*)\}", frac, t)
    for k in sorted(_TEX, key=len, reverse=True):
        tail = r"(?![A-Za-z])" if k[-1].isalpha() else ""
        t = re.sub(re.escape(k) + tail, lambda m, v=_TEX[k]: v, t)
    parts = t.split("\u2016")  # norms come in pairs: no space inside the bars
    for i in range(1, len(parts)):
        if i % 2:
            parts[i] = parts[i].lstrip()
        else:
            parts[i - 1] = parts[i - 1].rstrip()
    t = "\u2016".join(parts)
    t = t.replace("^{*}", "*").replace("^2", "\u00b2").replace("_{", "").replace("^{", "^")
    t = t.replace("{", "").replace("}", "").replace("_", "").replace("\\", "")
    return re.sub(r" {2,}", "  ", t).strip()


class Lesson:
    """Base class of a lesson. Subclasses set the class attributes and write :meth:`story`.

    Attributes
    ----------
    name : str
        Command-line name (a slug), e.g. ``new-normal``.
    title : str
        One line, shown on every screenshot.
    slide : str
        The lecture slide(s) the lesson follows.
    number : int
        Its place in the lecture (set by the runner from the file name ``lNN_*.py``).
    scene : Scene
        The current state; change it with :meth:`set`.
    probe : (u, v)
        Where the glyphs and numeric panels look.
    """

    name: str = ""
    title: str = ""
    slide: str = ""
    number: int = 0

    def __init__(self):
        self.scene = Scene()
        self.probe = (0.30, 0.62)
        self._steps: list[Step] = []

    # ------------------------------------------------------------ the story API
    def story(self) -> None:  # pragma: no cover - every lesson overrides it
        raise NotImplementedError

    def set(self, probe=None, **changes) -> Scene:
        """Change the scene (Scene fields, or ``azimuth`` / ``elevation`` of the light) and/or the probe."""
        if probe is not None:
            u, v = (float(x) for x in probe)
            self.probe = (u, v)
        self.scene = apply_changes(self.scene, changes)
        return self.scene

    def snap(self, name: str, *panels: Panel, caption: str, formula: str = "", key: bool = False,
             measured: bool = False, columns: int | None = None, live: str = "", shows: int | None = None,
             numbers: Callable | None = None) -> Step:
        """Take a named snapshot made of ``panels`` (the current CPU image if none are given).

        ``live`` is the caption for the live app, written for what it shows (one CPU image
        of the current scene beside the 3D view) when the slide's caption talks about
        panels the app does not show. ``shows`` names the panel the live app shows and
        ``numbers(scene, probe)`` the lines its caption adds (see :class:`LiveView`).
        """
        if not _SLUG.match(name):
            raise ValueError(f"snapshot name {name!r} must be lower-case letters, digits and dashes")
        if any(s.name == name for s in self._steps):
            raise ValueError(f"lesson {self.name!r} has two snapshots named {name!r}")
        panels = panels or (cpu(),)
        bound = tuple(p.bind(self.scene, self.probe) for p in panels)
        step = Step(name, caption, formula, self.scene, self.probe, bound, key, measured, columns, live,
                    live_view(self.scene, bound, shows, numbers))
        self._steps.append(step)
        return step

    # ------------------------------------------------------------ for the runner and the app
    def steps(self) -> list[Step]:
        """Run the story (once) and return its snapshots; exactly one is the key snapshot."""
        if not self._steps:
            self.story()
            if not self._steps:
                raise ValueError(f"lesson {self.name!r} takes no snapshot")
            if not any(s.key for s in self._steps):
                self._steps[0] = dataclasses.replace(self._steps[0], key=True)
        return list(self._steps)

    @property
    def key_step(self) -> Step:
        return next(s for s in self.steps() if s.key)

    @classmethod
    def slug(cls) -> str:
        """``NN-name``: the folder of its screenshots."""
        return f"{cls.number:02d}-{cls.name}"
