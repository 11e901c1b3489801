"""Scene options shared by every command (``render``, ``explore``, benches) and TOML presets.

:func:`add_scene_options` declares them on an argparse parser; :func:`scene_from_args`
turns parsed arguments (over an optional TOML preset) into a validated
:class:`~explorer.scene.Scene`. Any problem raises :class:`UsageError`, which the
command line prints as one line with exit status 2.
"""

from __future__ import annotations

import argparse
import math
import os
import tempfile
import tomllib
from pathlib import Path

from .heights import HEIGHT_NAMES
from .lighting import Light, Material
from .limits import check_displacement, check_heights, surface_scale
from .render.camera import CAMERA_PRESETS
from .scene import DEFAULT_LIGHT_ANGLES, RENORM_MODES, TECHNIQUE_NAMES, Scene
from .surfaces import SURFACES


class UsageError(Exception):
    """Bad input from the user: reported as one line, exit status 2."""


def require_display() -> None:
    """Raise a one-line :class:`UsageError` when a window cannot open: no X display answers
    (:func:`explorer.app.x11.display_reachable`; elsewhere nothing is checked)."""
    from .app.x11 import display_reachable

    if display_reachable() is False:
        where = os.environ.get("DISPLAY")
        raise UsageError(f"cannot open a window: no X display answers at DISPLAY={where}" if where else
                         "cannot open a window: no display (DISPLAY is not set); use --screenshot FILE.png")


def check_folder(folder, what: str = "output folder") -> Path:
    """An output folder checked before any work: an existing writable folder, or one that can be created.

    Every command creates a missing output folder (and its missing parents) when it
    writes, never before: here only the nearest existing ancestor is checked, by
    creating (and at once removing) a temporary file in it, so a folder that refuses new
    files (``/proc``, a read-only mount) fails up front and a failed command leaves no
    empty folder behind (:func:`explorer.outputs.write_files`).

    Raises
    ------
    UsageError
        One line naming the problem.
    """
    folder = Path(folder) if str(folder) else Path(".")
    if folder.exists() and not folder.is_dir():
        raise UsageError(f"{what} {str(folder)!r} is a file, not a folder")
    base = folder
    while not base.exists():
        if base.is_symlink() or base.parent == base:
            raise UsageError(f"cannot create {what} {str(folder)!r}")
        base = base.parent
    if not base.is_dir():
        raise UsageError(f"cannot create {what} {str(folder)!r}: {str(base)!r} is a file")
    where = f"{what} {str(folder)!r}" if base == folder else f"cannot create {what} {str(folder)!r}: {str(base)!r}"
    if not os.access(base, os.W_OK | os.X_OK):
        raise UsageError(f"{where} is not writable")
    try:
        fd, probe = tempfile.mkstemp(prefix=".bump-explorer-", suffix=".probe", dir=base)
    except OSError as exc:
        raise UsageError(f"{where} is not writable: {exc.strerror or exc}") from None
    os.close(fd)
    os.unlink(probe)
    return folder


def check_output(path, suffixes: tuple[str, ...], what: str) -> Path:
    """An output file path checked before any work is done: its suffix, not a folder, a folder it can go in.

    A missing folder is fine if it can be created (:func:`check_folder`); it is created
    only when the file is written.

    Raises
    ------
    UsageError
        One line naming the problem.
    """
    p = Path(path)
    if p.suffix.lower() not in suffixes:
        raise UsageError(f"{what} {str(path)!r} must end in {' or '.join(suffixes)}")
    if p.is_dir():
        raise UsageError(f"{what} {str(path)!r} is a folder, not a file")
    if p.exists() and not p.is_file():
        raise UsageError(f"{what} {str(path)!r} exists and is not a regular file")
    try:
        check_folder(p.parent if str(p.parent) else Path("."))
    except UsageError as exc:
        raise UsageError(f"cannot write {what} {str(path)!r}: {exc}") from None
    return p


def check_distinct(paths) -> None:
    """Refuse two outputs of one command that name the same file.

    Raises
    ------
    UsageError
        Naming the file given twice.
    """
    seen = {}
    for p in paths:
        key = os.path.normcase(os.path.abspath(p))
        if key in seen:
            raise UsageError(f"{str(p)!r} is named twice as an output")
        seen[key] = p


WINDOW_MIN = (200, 150)  # smallest window that still holds both views and the text column
WINDOW_MAX = 8192  # per side: the largest off-screen framebuffer Mesa allocates reliably here


def window_size(text: str) -> tuple[int, int]:
    """The one parser of window sizes (``--window-size`` of ``explore`` and ``lesson show``, ``bench app``).

    Parameters
    ----------
    text : str
        ``WxH``, between 200x150 and 8192x8192.

    Raises
    ------
    argparse.ArgumentTypeError
        One line, which argparse reports with exit status 2.
    """
    try:
        w, h = (int(x) for x in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"window size must be WxH, got {text!r}") from None
    (w0, h0), top = WINDOW_MIN, WINDOW_MAX
    if not (w0 <= w <= top and h0 <= h <= top):
        raise argparse.ArgumentTypeError(f"window size must be between {w0}x{h0} and {top}x{top}, got {text!r}")
    return w, h


def _size(text: str) -> tuple[int, int]:
    try:
        if "x" in text.lower():
            w, h = text.lower().split("x")
            return int(w), int(h)
        n = int(text)
        return n, n
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be N or WxH, got {text!r}") from None


def _vec3(text: str) -> tuple[float, float, float]:
    try:
        parts = [float(x) for x in text.replace(" ", "").split(",")]
    except ValueError:
        parts = []
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected three comma-separated numbers, got {text!r}")
    return tuple(parts)


def add_scene_options(p: argparse.ArgumentParser) -> None:
    """Declare the scene options (defaults None: the Scene's or preset's default applies)."""
    g = p.add_argument_group("scene")
    g.add_argument("--preset", metavar="FILE.toml|NAME",
                   help="read scene settings from a TOML file, or a bundled preset by name: "
                        "classroom, pebble, dot3-coarse (options given here override it)")
    g.add_argument("--surface", help=f"surface: {', '.join((*SURFACES, 'mesh'))} (default sphere)")
    g.add_argument("--mesh", dest="mesh_path", metavar="FILE|NAME",
                   help="a UV-mapped OBJ/PLY mesh, or a bundled one by name: pebble (implies --surface mesh)")
    g.add_argument("--height", help=f"height field: {', '.join(HEIGHT_NAMES)}, or an image file (default brick)")
    g.add_argument("--k", type=int, help="frequency of waves / ripples / dimples")
    g.add_argument("--amplitude", type=float, help="bump amplitude a (world units); default depends on the height")
    g.add_argument("--technique", help=f"technique: {', '.join(TECHNIQUE_NAMES)} (default blinn)")
    g.add_argument("--mistake", action="store_true", default=None, help="use the classic mistake unit-N + D instead of (Ou x Ov) + D")
    g = p.add_argument_group("light and camera")
    g.add_argument("--azimuth", type=float, help="light azimuth in degrees, from +x towards +y (default -60)")
    g.add_argument("--elevation", type=float, help="light elevation in degrees above the xy plane (default 35)")
    g.add_argument("--light", type=_vec3, metavar="X,Y,Z", help="light direction vector (overrides azimuth/elevation)")
    g.add_argument("--point-light", type=_vec3, metavar="X,Y,Z", help="a point light at this position instead")
    g.add_argument("--camera", help=f"camera preset: {', '.join(CAMERA_PRESETS)} (default: default)")
    g.add_argument("--eye", type=_vec3, metavar="X,Y,Z", help="look-at camera: eye position")
    g.add_argument("--target", type=_vec3, metavar="X,Y,Z", help="look-at camera: target (default origin)")
    g.add_argument("--up", type=_vec3, metavar="X,Y,Z", help="look-at camera: up vector (default +z)")
    g.add_argument("--ortho", type=float, metavar="HEIGHT",
                   help="look-at camera: orthographic, showing HEIGHT world units top to bottom (default: perspective)")
    g.add_argument("--size", type=_size, metavar="N|WxH", help="image size in pixels (default 512)")
    g.add_argument("--samples", type=int, metavar="N",
                   help="N x N stratified samples per pixel, colours box-averaged (1..8, default 1: the pixel centre)")
    g = p.add_argument_group("technique options")
    g.add_argument("--renorm", help=f"Dot3 renormalization of the interpolated light: {', '.join(RENORM_MODES)} (default normalize)")
    g.add_argument("--cube-size", type=int, help="normalization cube map edge in texels (default 16)")
    g.add_argument("--vertex-8bit", action="store_true", default=None, help="pass Dot3's per-vertex light as an 8-bit colour")
    g.add_argument("--normal-bits", type=int, choices=(8, 32), help="normal map storage: 8-bit RGB or float (default 32)")
    g.add_argument("--green", choices=("opengl", "directx"), help="decode the normal map with this green convention (default opengl)")
    g.add_argument("--map-size", type=int, help="baked map resolution for procedural heights (default 512)")
    g.add_argument("--emboss-shift", type=float, help="emboss shift in texels (default 1)")
    g.add_argument("--tessellation", type=_size, metavar="NU[xNV]", help="surface grid cells for rasterization")
    g.add_argument("--gradient", help="Bu, Bv of an image height by the operator: central, sobel, scharr, prewitt "
                                      "(default central; analytic heights ignore it)")
    g.add_argument("--blur", type=float, metavar="SIGMA",
                   help="gaussian blur of an image height before its gradient, in texels (default 0)")
    g.add_argument("--mip", action="store_true", default=None,
                   help="blinn: read an image height's Bu, Bv from mip levels chosen by each pixel's footprint")
    g.add_argument("--tangent-step", type=float, help="central-difference step h for Ou, Ov (default: analytic)")
    g.add_argument("--float32", action="store_true", default=None, help="shade in float32")
    g = p.add_argument_group("lighting")
    g.add_argument("--shininess", type=float, help="specular exponent s in (N.H)^s (default 8)")
    g.add_argument("--ambient", type=float, help="ambient weight (default 0.12)")
    g.add_argument("--diffuse", type=float, help="diffuse weight (default 0.8)")
    g.add_argument("--specular", type=float, help="specular weight (default 0.35)")
    g.add_argument("--albedo", type=_vec3, metavar="R,G,B",
                   help="diffuse colour, each in [0, 1], linear (default 0.93,0.72,0.50; images are not gamma-encoded)")


_SCENE_KEYS = ("surface", "mesh_path", "height", "k", "amplitude", "technique", "mistake", "camera", "size", "renorm",
               "cube_size", "vertex_8bit", "normal_bits", "green", "map_size", "emboss_shift", "tessellation",
               "tangent_step", "float32", "samples", "gradient", "blur", "mip")
_MATERIAL_KEYS = ("shininess", "ambient", "diffuse", "specular")  # numbers; the albedo is a vector
_CAMERA_KEYS = ("eye", "target", "up", "ortho")


def read_preset(path) -> dict:
    """Settings from a TOML preset: the option names with ``_`` or ``-``, flat or under [scene].

    ``path`` is a file or a bundled preset's name (:func:`explorer.resources.resolve_preset`);
    ``mesh`` is accepted for ``mesh_path``, as on the command line.
    """
    from .resources import resolve_preset

    try:
        p = resolve_preset(path)
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    try:
        data = tomllib.loads(p.read_text())
    except FileNotFoundError:
        raise UsageError(f"preset {str(p)!r} does not exist") from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise UsageError(f"cannot read preset {str(p)!r}: {exc}".splitlines()[0]) from None
    data = data.get("scene", data)
    out = {k.replace("-", "_"): v for k, v in data.items()}
    if "mesh" in out:
        out.setdefault("mesh_path", out.pop("mesh"))
    return out


_PRESET_TYPES = {
    **dict.fromkeys(("surface", "mesh_path", "height", "technique", "camera", "renorm", "green", "gradient"), "text"),
    **dict.fromkeys(("k", "cube_size", "normal_bits", "map_size", "samples"), "integer"),
    **dict.fromkeys(("amplitude", "emboss_shift", "tangent_step", "blur", "azimuth", "elevation", "ortho",
                     *_MATERIAL_KEYS), "number"),
    **dict.fromkeys(("mistake", "vertex_8bit", "float32", "mip"), "true or false"),
    **dict.fromkeys(("size", "tessellation"), "size"),
    **dict.fromkeys(("light", "point_light", "eye", "target", "up", "albedo"), "vector"),
}


def check_preset_value(key: str, value) -> None:
    """Refuse a preset value of the wrong kind (TOML has booleans, strings, inf and nan).

    A boolean is not a number here (``tessellation = true`` would otherwise read as 1x1),
    and numbers must be finite.

    Raises
    ------
    UsageError
        One line naming the setting, the kind it needs and the value.
    """
    kind = _PRESET_TYPES.get(key)

    def number(x, integer=False):
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            return False
        return isinstance(x, int) if integer else math.isfinite(x)

    ok = {
        "text": lambda v: isinstance(v, str),
        "integer": lambda v: number(v, True),
        "number": number,
        "true or false": lambda v: isinstance(v, bool),
        "size": lambda v: number(v, True) or (isinstance(v, list) and len(v) == 2 and all(number(x, True) for x in v)),
        "vector": lambda v: isinstance(v, list) and len(v) == 3 and all(number(x) for x in v),
    }
    if kind is not None and not ok[kind](value):
        need = {"size": "an integer or [W, H]", "vector": "three finite numbers [x, y, z]",
                "number": "a finite number", "integer": "an integer", "text": "a string"}.get(kind, kind)
        shown = str(value).lower() if isinstance(value, bool) else repr(value)  # as TOML writes it
        raise UsageError(f"preset setting {key} must be {need}, got {shown}")


def scene_from_args(args: argparse.Namespace, base: Scene | None = None) -> Scene:
    """A validated Scene from options, over ``--preset`` values, over ``base`` (or the defaults)."""
    preset = read_preset(args.preset) if getattr(args, "preset", None) else {}
    known = set(_SCENE_KEYS) | set(_MATERIAL_KEYS) | set(_CAMERA_KEYS) | {"azimuth", "elevation", "light", "point_light",
                                                                         "albedo"}
    unknown = sorted(k for k in preset if k not in known)
    settings = dict(preset)
    for k, v in vars(args).items():
        if v is not None and k in known:
            settings[k] = v
    if unknown:
        raise UsageError(f"unknown preset setting(s): {', '.join(unknown)}")
    for k, v in preset.items():
        check_preset_value(k, v)
    try:
        scene = base or Scene()
        kw = {k: settings[k] for k in _SCENE_KEYS if k in settings}
        for k in ("size", "tessellation"):
            if k in kw:
                kw[k] = tuple(int(x) for x in (kw[k] if isinstance(kw[k], (list, tuple)) else (kw[k], kw[k])))
        if settings.get("mesh_path"):
            from .resources import resolve_mesh

            kw["surface"] = "mesh"
            kw["mesh_path"] = str(resolve_mesh(settings["mesh_path"]))
        if any(k in settings for k in (*_MATERIAL_KEYS, "albedo")):
            changes = {k: float(settings[k]) for k in _MATERIAL_KEYS if k in settings}
            if "albedo" in settings:
                changes["albedo"] = tuple(float(x) for x in settings["albedo"])
            kw["material"] = Material(**{**scene.material.__dict__, **changes})
        kw["light"] = _light(settings, scene.light)
        if any(k in settings for k in _CAMERA_KEYS):
            if "eye" not in settings:
                raise UsageError("a look-at camera (--target, --up, --ortho) needs --eye")
            kw["look_at"] = (tuple(settings["eye"]), tuple(settings.get("target", (0, 0, 0))), tuple(settings.get("up", (0, 0, 1))))
            kw["ortho_height"] = float(settings["ortho"]) if "ortho" in settings else None
        scene = scene.replace(**kw)
        check_height_file(scene)
        return check_frequency(scene, given=getattr(args, "k", None) is not None)
    except UsageError:
        raise
    except (ValueError, TypeError) as exc:
        raise UsageError(str(exc).splitlines()[0]) from None


def check_frequency(scene: Scene, given: bool) -> Scene:
    """``scene`` without a ``k`` its height has no use for (an image, ``constant``).

    A ``--k`` given on the command line for such a height is a mistake, not silently
    nothing; a preset's ``k`` is dropped when the command line chose another height.
    """
    from .heights import PROCEDURAL, has_frequency

    if scene.k is None or has_frequency(scene.height):
        return scene
    if given:
        with_k = ", ".join(n for n in PROCEDURAL if has_frequency(n))
        raise UsageError(f"--k sets the frequency of {with_k}; the height {scene.height!r} has none")
    return scene.replace(k=None)


def check_height_file(scene: Scene) -> None:
    """The supported range for a height *file*: its values, and a * max|B| with its real max |B|.

    :class:`~explorer.scene.Scene` checks a * max|B| with the nominal max |B| = 1 of the
    named heights (and of 8- and 16-bit images); a float image (TIFF) can hold anything, so
    the command line reads it once here, before any work (see :mod:`explorer.limits`).

    Raises
    ------
    ValueError
        If the file cannot be read, or its heights or the displacement are out of range.
    """
    if not scene.is_image_height or scene.height in HEIGHT_NAMES:
        return
    from .heights import load_image_height

    values = load_image_height(scene.height).values
    what = f"height image {Path(scene.height).name}"
    top = check_heights(values, what)
    check_displacement(scene.effective_amplitude, top, surface_scale(scene.surface), scene.float32, what)


def _light(settings: dict, current: Light) -> Light:
    if settings.get("point_light") is not None:
        return Light("point", tuple(settings["point_light"]))
    if settings.get("light") is not None:
        return Light("directional", tuple(settings["light"]))
    if "azimuth" in settings or "elevation" in settings:
        az, el = DEFAULT_LIGHT_ANGLES
        return Light.from_angles(float(settings.get("azimuth", az)), float(settings.get("elevation", el)))
    return current
