"""What the panel says, for the window and the web page alike: one model, no VTK.

State in, words out. :func:`panel_model` takes the app state, the probe's vectors
(:data:`explorer.app.layers.probe_vectors`), the CPU picture on screen and the probe's
marker on it, and returns the legend, the readout, the arrows' label texts and the
marker (:class:`PanelModel`); :class:`explorer.app.window.Explorer` draws it with VTK
text, :class:`explorer.web.view.PageView` sends it to the browser.

Two kinds of numbers, and the readout keeps them apart:

* **the picture**, read from the CPU image's own per-pixel buffers at the probe's pixel
  (:func:`pixel_reading`): the technique's own shading normal N' (what the image lit),
  its angle to the unbumped unit normal n and to the exact displaced normal, and the
  N'.L it was lit with. ``none`` gives N' = n; an 8-bit map, DirectX green, the light's
  renormalization, the cube map and the mistake each move it, as they move the picture.
  These are the numbers of :meth:`explorer.render.renderer.Frame.buffers` at that pixel.
* **the arrows**, Blinn's construction N + D = N' at the probe's (u, v)
  (:func:`explorer.bump.bump_vectors`): Bu, Bv, a, |D| and the angle between N and N',
  whatever the technique shading the picture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..bump import angle_between, bump_vectors, sample_surface
from ..render.pixel import shading_at
from .formulas import FORMULAS, MISTAKE_FORMULAS, MISTAKE_TECHNIQUES, legend_lines
from .typeset import font_file
from .view2d import marker_position, pixel_index


@dataclass(frozen=True)
class PixelReading:
    """The CPU image's own values at one covered pixel.

    Attributes
    ----------
    col, row : int
        The pixel (column, row from the top) of the picture it was read from.
    normal : (3,) ndarray or None
        The technique's unit world-space shading normal there (``buffers()["N_prime"]``);
        None for emboss, which shades without one.
    n_dot_l : float
        N'.L as the picture was lit (``buffers()["n_dot_l"]``: by -N' on a back, in tangent
        space with the interpolated light for the normal map, with emboss's shift added).
    base_angle : float or None
        Degrees between the unbumped unit normal n at the pixel's (u, v) and ``normal``.
    error_deg : float or None
        Degrees between ``normal`` and the exact displaced normal (``buffers()["error_deg"]``);
        None for emboss and for loaded meshes.
    back : bool
        The pixel sees its triangle's back (lit by -N').
    """

    col: int
    row: int
    normal: np.ndarray | None
    n_dot_l: float
    base_angle: float | None
    error_deg: float | None
    back: bool


@dataclass(frozen=True)
class PanelModel:
    """What the panel shows.

    Attributes
    ----------
    legend : list of (text, colour)
    readout : list of str
    labels : dict
        Arrow name -> the text of its label in the 3D view (the legend's spelling: n under the mistake).
    marker : (x, y, seen) or None
        The probe on the picture, in the picture's pixels (:func:`explorer.app.view2d.marker_position`).
    reading : PixelReading or None
        The picture's values at the probe's pixel (None: no picture, the probe off it or hidden).
    """

    legend: list
    readout: list
    labels: dict
    marker: tuple | None
    reading: PixelReading | None


def pixel_reading(frame, col: int, row: int) -> PixelReading | None:
    """The picture ``frame``'s own values at pixel (col, row), or None where it sees nothing.

    Runs the technique's numpy reference (what the compiled path wrote the picture from) at that
    pixel alone (:func:`explorer.render.pixel.shading_at`); the exact normal is evaluated at the
    pixel's (u, v) alone,
    as :meth:`~explorer.render.context.ShadeContext.exact_error` does for every pixel (a
    box-filtered frame's error is its buffer's mean over the pixel's samples).
    """
    raster = frame.raster
    k = pixel_index(raster, col, row)
    if k is None:
        return None
    shading, sign = shading_at(frame, k)
    ctx = frame.context
    normal = None if shading.normal is None else np.asarray(shading.normal[0], dtype=np.float64)
    uv = np.asarray(raster.uv[k:k + 1], dtype=np.float64)
    base_angle = error = None
    if normal is not None:
        if raster is ctx.raster:
            n = np.asarray(ctx.geometry.n[k], dtype=np.float64)
        elif ctx.surface is not None:
            n = sample_surface(ctx.surface, uv).n[0]
        else:
            n = None
        base_angle = None if n is None else float(angle_between(n, normal))
        if getattr(frame, "fine", None) is not None:  # a box-filtered frame: its error is a mean over samples
            e = frame.error_deg
            error = None if e is None else float(e[k])
        elif ctx.surface is not None:
            exact = bump_vectors(ctx.surface, ctx.height, ctx.amplitude, uv).n_exact[0]
            error = float(angle_between(normal, exact))
    return PixelReading(col, row, normal, float(np.ravel(shading.n_dot_l)[0]), base_angle, error, sign < 0)


def reading_at_marker(frame, marker, size) -> PixelReading | None:
    """:func:`pixel_reading` at the probe's marker (x, y, seen) on a ``size`` picture; None when the marker is
    off the picture or hidden there. ``frame`` may be a preview of fewer pixels (:mod:`explorer.app.preview`):
    its pixel under the marker is read, as :func:`~explorer.app.view2d.marker_position` does."""
    if frame is None or marker is None or not marker[2]:
        return None
    w, h = size
    r = frame.raster
    col, row = (int(marker[0]), int(marker[1])) if (r.width, r.height) == (w, h) else \
        (int(marker[0] * r.width / w), int(marker[1] * r.height / h))
    return pixel_reading(frame, col, row)


def _fmt(x: float, digits: int = 3) -> str:
    x = float(x)
    if not math.isfinite(x):
        return "nan"
    if x != 0 and (abs(x) >= 1e4 or abs(x) < 10 ** -digits):
        return f"{x:.{digits - 1}e}"
    return f"{x:.{digits}f}"


def label_texts(mistake: bool, unicode_ok: bool | None = None) -> dict:
    """Arrow name -> its label in the 3D view, spelled as the legend spells it (n for N under the mistake)."""
    if unicode_ok is None:
        unicode_ok = font_file() is not None
    prime = "N\u2032" if unicode_ok else "N'"
    return {"Ou": "Ou", "Ov": "Ov", "N": "n" if mistake else "N", "D": "D", "N'": prime, "L": "L",
            "exact": "exact"}


def panel_legend(state, glyph_scale: float = 1.0, outside: bool = False) -> list[tuple[str, tuple]]:
    """The legend of ``state``: each arrow shown with its formula, and how far the arrows were scaled to fit
    the view (``glyph_scale``) or that they leave it (``outside``): :func:`explorer.app.formulas.legend_lines`."""
    return legend_lines(state.scene.mistake, state.displaced, state.glyphs, state.field, glyph_scale, outside)


def readout_lines(state, vectors: dict, seen: bool | None, reading: PixelReading | None,
                  slide: bool = False) -> list[str]:
    """The readout: the probe, the technique and its formula, the picture's N' at the probe's pixel, then Blinn's
    arrows there.

    Parameters
    ----------
    state : AppState
    vectors : dict
        The probe's vectors (:data:`explorer.app.layers.probe_vectors`).
    seen : bool or None
        Whether the picture sees the probe (None: no picture shown).
    reading : PixelReading or None
        The picture at the probe's pixel (:func:`pixel_reading`).
    slide : bool
        The compact readout of a slide: its formula strip names the technique, and where the picture's
        own angles are shown, the arrows' heading and angles are left out (Bu, Bv, a and D stay).
    """
    scene = state.scene
    u, v = state.probe
    formula = MISTAKE_FORMULAS[scene.technique] if scene.mistake and scene.technique in MISTAKE_TECHNIQUES \
        else FORMULAS[scene.technique]
    lines = [f"u = {u:.3f}   v = {v:.3f}"]
    if not slide:
        lines += [f"technique: {scene.technique}", f"  {formula}"]
    if reading is not None:
        if reading.normal is None:
            lines.append(f"in the picture: N\u00b7L + shift = {reading.n_dot_l:.3f}  (no normal)")
        else:
            lines.append(f"in the picture: N\u2032\u00b7L = {reading.n_dot_l:.3f}")
            if reading.base_angle is not None:
                lines.append(f"\u2220(n, N\u2032) = {reading.base_angle:.2f}\u00b0")
            if reading.error_deg is not None:
                lines.append(f"\u2220(N\u2032, exact) = {reading.error_deg:.2f}\u00b0")
        if reading.back:
            lines.append("(the back is seen here: lit by \u2212N\u2032)")
    elif seen is False:
        lines.append("(the probe is hidden in the image)")
    base = "n" if scene.mistake else "N"
    arrows = [
        f"Bu = {_fmt(vectors['bu'], 2)}   Bv = {_fmt(vectors['bv'], 2)}",
        f"a = {_fmt(scene.effective_amplitude, 4)}   \u2016D\u2016 = {_fmt(np.linalg.norm(vectors['D']))}",
    ]
    if slide and reading is not None and reading.normal is not None:
        lines += arrows
    else:
        lines += [
            f"Blinn's arrows: {base} + D = N\u2032", *arrows,
            f"\u2220({base}, N\u2032) = {vectors['angle']:.2f}\u00b0",
            f"\u2220(N\u2032, exact) = {vectors['error']:.2f}\u00b0",
        ]
    if scene.mistake and scene.technique not in MISTAKE_TECHNIQUES:
        lines.append(f"(the mistake moves the arrows only: {scene.technique} has no N = Ou \u00d7 Ov to mistake)")
    return lines


def panel_model(state, vectors: dict, frame, marker, glyph_scale: float = 1.0, size=None,
                unicode_ok: bool | None = None, outside: bool = False, slide: bool = False) -> PanelModel:
    """The panel of ``state``: legend, readout, label texts and marker.

    Parameters
    ----------
    state : AppState
    vectors : dict
        The probe's vectors.
    frame : Frame or None
        The CPU picture shown (None: no picture).
    marker : (x, y, seen), None or "place"
        The probe's marker on a ``size`` picture; ``"place"`` computes it
        (:func:`~explorer.app.view2d.marker_position`) from the scene's camera and ``frame``.
    glyph_scale : float
        How much the arrows were scaled to fit the view (the legend says so).
    outside : bool
        Whether even the shortest readable arrows leave the view (the legend says so).
    slide : bool
        The compact readout of a slide (:func:`readout_lines`).
    size : (W, H), optional
        The picture the marker is placed in (default: the scene's size).
    """
    s = state.scene
    size = tuple(size or s.size)
    if isinstance(marker, str) and marker == "place":
        marker = None
        if frame is not None:
            from ..render.context import scene_camera

            point = vectors["displaced"] if s.technique == "displacement" else vectors["point"]
            marker = marker_position(scene_camera(s), point, size, frame.raster, state.probe)
    seen = None if frame is None else (marker is not None and bool(marker[2]))
    reading = reading_at_marker(frame, marker, size)
    legend = panel_legend(state, glyph_scale, outside)
    return PanelModel(legend, readout_lines(state, vectors, seen, reading, slide), label_texts(s.mistake, unicode_ok),
                      marker, reading)
