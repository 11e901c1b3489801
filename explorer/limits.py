"""The supported numeric range, stated and checked in one place (pure numpy, no VTK).

Every check raises :class:`ValueError` with one line naming the value and the range,
which the command line reports as one line with exit status 2. The checks refuse
input up front, so that no numpy warning and no NaN or inf reaches an output.

The supported range
-------------------
With L the size of the surface (``Surface.scale``, the radius of a sphere around it:
1 for the unit sphere and the unit plane, 1.4 for the torus, 0.9 for the cylinder; 1
is assumed for a loaded mesh) and eps the machine epsilon of the working precision
(float64: 2.2e-16; float32 with ``--float32``: 1.2e-7):

* **displacement**: ``|a| * max|B| <= L / sqrt(eps)``, that is about 6.7e7 L in
  float64 and 2.9e3 L in float32. Beyond it the surface point O (size L) keeps fewer
  than half of its significant digits in O' = O + a B n, and products of two
  displaced tangents (size a B) approach the overflow of the working precision.
  See :func:`max_displacement` and :func:`check_displacement`.
* **heights**: every height value finite and ``|B| <= 1e6`` (:data:`MAX_HEIGHT`):
  a height map is a shape scaled by the amplitude; with this bound the one-texel
  differences Bu, Bv of a map up to 8192 texels wide (at most ~8e9) and their
  products stay finite even in float32. See :func:`check_heights`.
* **direct calls of the math core** (:func:`check_bump`, on the arrays themselves):
  ``|a| * max|B|, |a| * max|Bu|, |a| * max|Bv| <= sqrt(max) * 1e-3`` of the working
  precision (1.3e151 in float64, 1.8e16 in float32), so the displaced tangents and
  their cross product cannot overflow. Wider than the displacement bound above,
  which is about accuracy; a Scene always keeps the narrower one.
* **emboss shift**: ``0 < shift <= 1e6`` texels (:data:`MAX_EMBOSS_SHIFT`): the shifted
  texel coordinate stays far inside the range of the integer texel index (1e308 made
  the cast invalid) and keeps 1/16 texel of precision even in float32.
* **angles, vectors and preset numbers**: finite (:func:`check_finite`).

Where it is enforced:

* ``Scene.__post_init__`` (:mod:`explorer.scene`, through :func:`check_scene_range`):
  the emboss shift, and the displacement with the nominal max |B| = 1 of the named
  heights and of 8- and 16-bit images. Every scene, from the CLI, the app or a lesson.
* ``explorer.options.check_height_file`` (called by ``scene_from_args``, so by
  ``render`` and ``explore``): a height *file*'s values and the displacement with its
  real max |B| (a float TIFF can hold anything); ``check_preset_value``: preset
  numbers finite and of the right kind.
* ``explorer.lighting.direction_from_angles``: finite azimuth and elevation;
  ``explorer.render.camera.Camera``: a non-zero up, an eye-to-target difference that
  does not overflow.
* :func:`check_bump`, for callers that pass their own height fields: in
  ``explorer.render.mesh.tessellate_displaced`` and ``displace_mesh``; ``bump_vectors``
  (``explorer/bump.py``) is to call it too (the note on issue 12 has the one-line change).
"""

from __future__ import annotations

import math

import numpy as np

MAX_HEIGHT = 1e6  # |B| of any height value
MAX_EMBOSS_SHIFT = 1e6  # texels
NOMINAL_HEIGHT = 1.0  # max |B| of the named heights: procedural in [-1, 1], images in [0, 1]


def working_dtype(float32: bool) -> np.dtype:
    """The working precision: float32 if asked, float64 otherwise."""
    return np.dtype(np.float32 if float32 else np.float64)


def max_displacement(scale: float, float32: bool = False) -> float:
    """The largest supported |a| * max|B|: ``scale / sqrt(eps)`` of the working precision.

    Parameters
    ----------
    scale : float
        The surface size L (``Surface.scale``), world units.
    float32 : bool
        Whether the scene shades in float32.

    Returns
    -------
    float
        World units (about 6.7e7 L in float64, 2.9e3 L in float32).
    """
    eps = float(np.finfo(working_dtype(float32)).eps)
    return float(scale) / math.sqrt(eps)


def max_slope(dtype) -> float:
    """The largest supported |a| * max(|Bu|, |Bv|): ``sqrt(max) * 1e-3`` of ``dtype``."""
    return math.sqrt(float(np.finfo(dtype).max)) * 1e-3


def check_finite(name: str, value) -> float:
    """``value`` as a float, or ValueError if it is not a finite number.

    Examples
    --------
    >>> check_finite("elevation", 35)
    35.0
    """
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(x):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return x


def check_displacement(amplitude: float, max_abs_height: float, scale: float, float32: bool = False,
                       what: str = "height") -> None:
    """Refuse |a| * max|B| beyond :func:`max_displacement` (the supported range).

    Parameters
    ----------
    amplitude : float
        a, world units per height unit.
    max_abs_height : float
        max |B| of the height field (1 for the named heights).
    scale : float
        Surface size L.
    float32 : bool
        Working precision.
    what : str
        The height's name, for the message.

    Raises
    ------
    ValueError
        One line with the product, the bound and the precision.
    """
    a = check_finite("amplitude", amplitude)
    b = check_finite("max |height|", max_abs_height)
    limit = max_displacement(scale, float32)
    d = abs(a) * b  # finite: both factors are finite and at most ~1.8e308 each, but the product may overflow
    if not math.isfinite(d) or d > limit:
        prec = "float32" if float32 else "float64"
        raise ValueError(f"amplitude {a:g} times max |B| {b:g} of {what} is beyond the supported displacement "
                         f"{limit:.3g} ({scale:g} surface size / sqrt(eps) in {prec})")


def check_heights(values, what: str = "height map") -> float:
    """Refuse a height map with a non-finite value or a value beyond ``|B| <= MAX_HEIGHT``.

    Returns
    -------
    float
        max |B| of the map (for :func:`check_displacement`).
    """
    a = np.asarray(values)
    if a.size == 0:
        raise ValueError(f"{what} is empty")
    if a.dtype.kind in "fc" and not np.all(np.isfinite(a)):
        raise ValueError(f"{what} contains NaN or infinite values")
    top = float(np.max(np.abs(a)))
    if top > MAX_HEIGHT:
        raise ValueError(f"{what} has heights up to {top:.3g}; the supported range is |B| <= {MAX_HEIGHT:g} "
                         "(scale it with the amplitude instead)")
    return top


def check_emboss_shift(shift: float) -> float:
    """Refuse an emboss shift outside ``(0, MAX_EMBOSS_SHIFT]`` texels; returns it as a float."""
    s = check_finite("emboss shift", shift)
    if not (0 < s <= MAX_EMBOSS_SHIFT):
        raise ValueError(f"emboss shift must be in (0, {MAX_EMBOSS_SHIFT:g}] texels, got {shift!r}")
    return s


def check_bump(amplitude: float, b, bu, bv) -> None:
    """Refuse height samples whose bump vectors would overflow in their own precision.

    For callers of the math core that bring their own height fields and points
    (``bump_vectors``, ``tessellate_displaced``): every sample finite in its dtype, and
    |a| * max|B|, |a| * max|Bu|, |a| * max|Bv| within :func:`max_slope` (1.3e151 in
    float64, 1.8e16 in float32), so that the displaced tangents Ou + a Bu n + a B dn/du
    and their cross product stay finite. This is the overflow bound, wider than the
    accuracy bound :func:`max_displacement` that every :class:`~explorer.scene.Scene`
    keeps (the stability sweep probes the core beyond it, e.g. a = 1e6 in float32).

    Parameters
    ----------
    amplitude : float
    b, bu, bv : ndarray, (...)
        Height and its derivatives at the sample points, in the working precision.

    Raises
    ------
    ValueError
        One line naming the first value out of range.
    """
    a = abs(check_finite("amplitude", amplitude))
    arrays = [np.asarray(x) for x in (b, bu, bv)]
    dtype = np.result_type(*(x.dtype if x.dtype.kind == "f" else np.float64 for x in arrays))
    limit = max_slope(dtype)
    for name, x in zip(("B", "Bu", "Bv"), arrays):
        if not x.size:
            continue
        if not np.all(np.isfinite(x)):
            raise ValueError(f"height {name} is not finite in {dtype.name} (heights must satisfy |B| <= {MAX_HEIGHT:g})")
        top = float(np.max(np.abs(x)))
        if a * top > limit:  # Python floats: an overflowing product is inf, still > limit, and warns nothing
            raise ValueError(f"amplitude {a:g} times max |{name}| {top:g} is beyond the supported {limit:.3g} "
                             f"in {dtype.name} (the bump vectors would overflow)")


def surface_scale(surface: str) -> float:
    """The size L of a named surface (``Surface.scale``); 1 for a loaded mesh."""
    if surface == "mesh":
        return 1.0
    from .surfaces import make_surface

    return float(make_surface(surface).scale)


def check_scene_range(amplitude: float, surface: str, height: str, emboss_shift: float, float32: bool) -> None:
    """The range checks of a scene: its emboss shift, and a * max|B| with the nominal max |B| of 1.

    Called at the end of :meth:`explorer.scene.Scene.__post_init__`; a height image file's real
    max |B| is checked where the file is read (:func:`explorer.options.scene_from_args`).
    """
    check_emboss_shift(emboss_shift)
    check_displacement(amplitude, NOMINAL_HEIGHT, surface_scale(surface), float32, repr(height))
