"""The scene state: small frozen parts, one frozen :class:`Scene`, shared by every view.

Both the CPU image and the VTK scene are functions of a :class:`Scene`; widgets,
the command line, presets and lessons only ever build new scenes with
:meth:`Scene.replace`. Validation happens here, once per part, with one clear
message per problem (the command line turns it into one line on stderr and exit
status 2).

A scene is made of *parts*, each a small frozen value that a derived quantity
either reads or does not:

=============  ====================================================================
part           fields
=============  ====================================================================
``shape``      surface, mesh_path, tessellation, tangent_step, displace_tessellation
``bump``       height, k, amplitude, mistake, gradient, blur
``maps``       map_size, normal_bits, green, mip
``dot3``       renorm, cube_size, vertex_8bit
``emboss``     emboss_shift
``light``      a :class:`~explorer.lighting.Light`
``material``   a :class:`~explorer.lighting.Material`
``view``       camera, look_at, size, ortho_height, samples
``technique``  the technique's name
``float32``    shade in float32
=============  ====================================================================

A derived quantity declares what it reads as part names (``"light"``) or single
fields of a part (``"shape.surface"``); :meth:`Scene.key` turns such a
declaration into the cache key, and :class:`ScopedScene` lets the computation
read nothing else (see :mod:`explorer.derive`). Every field is also readable
flat (``scene.amplitude``) and settable flat (``scene.replace(amplitude=0.01)``).
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from .heights import HEIGHT_NAMES, IMAGE_SUFFIXES, PROCEDURAL, check_gradient
from .lighting import Light, Material
from .limits import check_scene_range
from .representations import NORMAL_CONVENTIONS
from .surfaces import SURFACES

RENORM_MODES = ("none", "normalize", "cube")
MAX_PIXELS = 4096 * 4096  # memory budget of one render: about 3 GiB of float64 buffers at most
MAX_SAMPLES = 8  # samples per pixel along each axis (N x N per pixel)
DEFAULT_TESSELLATION = {"plane": (32, 32), "sphere": (96, 48), "torus": (96, 48), "cylinder": (96, 24), "mesh": (0, 0)}
DEFAULT_LIGHT_ANGLES = (-60.0, 35.0)  # azimuth, elevation in degrees: the one default light


@functools.cache
def technique_names() -> tuple[str, ...]:
    """The registered techniques' names in the lecture's order (:mod:`explorer.render.techniques`).

    Read from the registry when first asked for: its modules import this one.
    """
    from .render.techniques import TECHNIQUE_NAMES

    return TECHNIQUE_NAMES


def __getattr__(name: str):
    """``TECHNIQUE_NAMES``: :func:`technique_names`."""
    if name == "TECHNIQUE_NAMES":
        return technique_names()
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


# Amplitude a, in world units, that gives a clearly visible but still small bump.
# Image heights span [0, 1] and vary by ~0.1 per texel edge; procedural ones span [-1, 1].
# Curved surfaces (and meshes) are about three times the unit plane across.
_DEFAULT_AMPLITUDE = {"image": 0.004, "procedural": 0.01}
_AMPLITUDE_SIZE = {"plane": 1.0}  # every other surface: 3.0


def default_light() -> Light:
    """The light every scene starts with (:data:`DEFAULT_LIGHT_ANGLES`)."""
    return Light.from_angles(*DEFAULT_LIGHT_ANGLES)


def _choice(value, choices, what):
    if value not in choices:
        raise ValueError(f"unknown {what} {value!r}; choose one of {', '.join(choices)}")


@dataclass(frozen=True)
class Shape:
    """What surface is drawn and how finely (part ``shape``).

    Attributes
    ----------
    surface : str
        ``plane``, ``sphere``, ``torus``, ``cylinder``, or ``mesh`` (with ``mesh_path``).
    mesh_path : str or None
    tessellation : (int, int) or None
        Grid cells (nu, nv) of the rasterized surface; None for the surface default.
    tangent_step : float or None
        None: analytic Ou, Ov; h > 0: central differences with step h.
    displace_tessellation : (int, int) or None
        Grid of the truly displaced reference; None: 4x the surface default.
    """

    surface: str = "sphere"
    mesh_path: str | None = None
    tessellation: tuple[int, int] | None = None
    tangent_step: float | None = None
    displace_tessellation: tuple[int, int] | None = None

    def __post_init__(self):
        _choice(self.surface, (*SURFACES, "mesh"), "surface")
        if self.surface == "mesh" and not self.mesh_path:
            raise ValueError("surface 'mesh' needs a mesh file")
        if self.tangent_step is not None and not (np.isfinite(self.tangent_step) and self.tangent_step > 0):
            raise ValueError(f"tangent step must be positive, got {self.tangent_step}")

    @property
    def effective_tessellation(self) -> tuple[int, int]:
        return effective_tessellation(self.tessellation, self.surface)

    @property
    def effective_displace_tessellation(self) -> tuple[int, int]:
        return effective_displace_tessellation(self.displace_tessellation, self.surface)


def effective_tessellation(tessellation, surface: str) -> tuple[int, int]:
    """The grid in use: ``tessellation`` itself, or the surface's default."""
    return tessellation or DEFAULT_TESSELLATION[surface]


def effective_displace_tessellation(tessellation, surface: str) -> tuple[int, int]:
    """The truly displaced reference's grid: ``tessellation`` itself, or 4x the surface default."""
    if tessellation:
        return tessellation
    nu, nv = DEFAULT_TESSELLATION[surface]
    return (max(4 * nu, 256), max(4 * nv, 128))


@dataclass(frozen=True)
class Bump:
    """The bump: which height field, how strong, and whether Blinn's N' makes the classic mistake (part ``bump``).

    Attributes
    ----------
    height : str
        A height name (brick, gravel, grass, waves, ripples, dimples, constant) or an image path.
    k : int or None
        Frequency of procedural heights (None: the field's default).
    amplitude : float or None
        a in O' = O + a B n, world units. None picks a visible default for the height.
    mistake : bool
        Use the classic unit-n + D instead of Blinn's (Ou x Ov) + D, in every technique
        that builds N' from D (``blinn``, ``offset-map`` and the baked maps).
    gradient : str
        How Bu, Bv are estimated from an *image* height: ``central`` (the lecture's),
        ``sobel``, ``scharr`` or ``prewitt``, all scaled to the same dB/du
        (:class:`explorer.heights.ImageHeight`). Analytic heights keep their exact
        derivatives whatever this says.
    blur : float
        Gaussian blur of an image height before its gradient, in texels (0: none);
        ignored by analytic heights.
    """

    height: str = "brick"
    k: int | None = None
    amplitude: float | None = None
    mistake: bool = False
    gradient: str = "central"
    blur: float = 0.0

    def __post_init__(self):
        if self.height not in HEIGHT_NAMES and not self.height.lower().endswith(IMAGE_SUFFIXES):
            raise ValueError(f"unknown height {self.height!r}; choose one of {', '.join(HEIGHT_NAMES)}, or give an image file")
        if self.amplitude is not None and not np.isfinite(self.amplitude):
            raise ValueError(f"amplitude must be finite, got {self.amplitude}")
        check_gradient(self.gradient, self.blur)
        object.__setattr__(self, "blur", float(self.blur))

    @property
    def is_image_height(self) -> bool:
        return self.height not in PROCEDURAL


@dataclass(frozen=True)
class Maps:
    """How baked maps are stored (part ``maps``).

    Attributes
    ----------
    map_size : int
        Resolution of baked maps (offset, normal, rotation) for procedural heights;
        image heights use their own resolution.
    normal_bits : int
        8 for an 8-bit RGB normal map, 32 for float.
    green : str
        Convention used to *decode* the normal map (maps are encoded OpenGL), so
        ``directx`` shows the wrong-green-channel mistake.
    mip : bool
        Read an image height's (Bu, Bv) in ``blinn`` trilinearly from a mip pyramid of its
        derivative maps, the level chosen from each pixel's footprint in (u, v), as GPUs
        filter textures (:meth:`explorer.heights.ImageHeight.gradient_lod`); False: the
        full-resolution lookup at the pixel's (u, v). Analytic heights and the baked maps
        ignore it.
    """

    map_size: int = 512
    normal_bits: int = 32
    green: str = "opengl"
    mip: bool = False

    def __post_init__(self):
        if not (1 <= self.map_size <= 8192):
            raise ValueError(f"map size must be in 1..8192, got {self.map_size}")
        if self.normal_bits not in (8, 32):
            raise ValueError(f"normal map bits must be 8 or 32, got {self.normal_bits}")
        if self.green not in NORMAL_CONVENTIONS:
            raise ValueError(f"unknown green convention {self.green!r}; choose opengl or directx")


@dataclass(frozen=True)
class Dot3:
    """The hardware side of Dot3 (part ``dot3``).

    Attributes
    ----------
    renorm : str
        Renormalization of the interpolated light: none, normalize, cube.
    cube_size : int
        Edge of the normalization cube map, texels.
    vertex_8bit : bool
        Pass the per-vertex vectors range-compressed as 8-bit colours.
    """

    renorm: str = "normalize"
    cube_size: int = 16
    vertex_8bit: bool = False

    def __post_init__(self):
        if self.renorm not in RENORM_MODES:
            raise ValueError(f"unknown renormalization {self.renorm!r}; choose one of {', '.join(RENORM_MODES)}")
        if not (1 <= self.cube_size <= 4096):
            raise ValueError(f"cube map size must be in 1..4096, got {self.cube_size}")


@dataclass(frozen=True)
class Emboss:
    """Emboss settings (part ``emboss``): ``emboss_shift`` in texels (the lecture's 1/r is 1 texel)."""

    emboss_shift: float = 1.0

    def __post_init__(self):
        if not (np.isfinite(self.emboss_shift) and self.emboss_shift > 0):
            raise ValueError(f"emboss shift must be positive and finite, got {self.emboss_shift}")


@dataclass(frozen=True)
class View:
    """Where the picture is seen from, and its size (part ``view``).

    Attributes
    ----------
    camera : str
        A camera preset (``default``, ``top``, ``front``); ``look_at`` overrides it.
    look_at : tuple or None
        (eye, target, up) triples for a custom camera.
    size : (int, int)
        Image width and height in pixels.
    ortho_height : float or None
        With ``look_at``: an orthographic camera showing this many world units from the
        image's top to its bottom; None: perspective (30 degrees vertical field of view).
        Without ``look_at`` the preset camera applies and this is not read.
    samples : int
        N: every pixel is shaded at N x N stratified sample points (the centres of an
        N x N grid of sub-pixels) and their colours box-averaged; 1 shades the pixel
        centre only (see :meth:`explorer.render.Renderer.render`). In 1..MAX_SAMPLES;
        the size times N^2 must fit the memory budget MAX_PIXELS.
    """

    camera: str = "default"
    look_at: tuple | None = None
    size: tuple[int, int] = (512, 512)
    ortho_height: float | None = None
    samples: int = 1

    def __post_init__(self):
        w, h = self.size
        if not (isinstance(w, (int, np.integer)) and isinstance(h, (int, np.integer)) and w > 0 and h > 0):
            raise ValueError(f"image size must be two positive integers, got {self.size}")
        if w * h > MAX_PIXELS:
            raise ValueError(f"image size {w}x{h} exceeds the memory budget of {MAX_PIXELS} pixels (4096x4096)")
        n = self.samples
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 1 <= n <= MAX_SAMPLES:
            raise ValueError(f"samples per pixel must be an integer in 1..{MAX_SAMPLES}, got {n}")
        if w * h * n * n > MAX_PIXELS:
            raise ValueError(f"image size {w}x{h} at {n}x{n} samples per pixel exceeds the memory budget of "
                             f"{MAX_PIXELS} samples (4096x4096)")
        object.__setattr__(self, "size", (int(w), int(h)))
        if self.ortho_height is not None and not (np.isfinite(self.ortho_height) and self.ortho_height > 0):
            raise ValueError(f"orthographic height must be positive and finite, got {self.ortho_height}")
        object.__setattr__(self, "samples", int(n))


# part name -> the part's class (None: the part is a plain value, not a group of fields)
PARTS: dict[str, type | None] = {
    "shape": Shape, "bump": Bump, "maps": Maps, "dot3": Dot3, "emboss": Emboss,
    "light": None, "material": None, "view": View, "technique": None, "float32": None,
}
# flat field name -> the part that holds it
FIELD_PART: dict[str, str] = {
    f.name: part for part, cls in PARTS.items() if cls is not None for f in dataclasses.fields(cls)
}


@dataclass(frozen=True, init=False)
class Scene:
    """Everything that determines a picture, as frozen parts (see the module table).

    ``Scene(surface="plane", amplitude=0.01)`` takes flat fields or whole parts
    (``Scene(bump=Bump(...))``); every field reads flat too (``scene.amplitude``).
    """

    shape: Shape
    bump: Bump
    maps: Maps
    dot3: Dot3
    emboss: Emboss
    light: Light
    material: Material
    view: View
    technique: str
    float32: bool

    def __init__(self, **values):
        parts = {"shape": Shape(), "bump": Bump(), "maps": Maps(), "dot3": Dot3(), "emboss": Emboss(),
                 "light": default_light(), "material": Material(), "view": View(), "technique": "blinn",
                 "float32": False}
        flat: dict[str, dict] = {}
        for name, value in values.items():
            if name in PARTS:
                parts[name] = value
            elif name in FIELD_PART:
                flat.setdefault(FIELD_PART[name], {})[name] = value
            else:
                raise TypeError(f"Scene has no field {name!r}")
        for part, changes in flat.items():
            parts[part] = dataclasses.replace(parts[part], **changes)
        for name, value in parts.items():
            object.__setattr__(self, name, value)
        self.__post_init__()

    def __post_init__(self):
        for part, cls in PARTS.items():
            if cls is not None and not isinstance(getattr(self, part), cls):
                raise ValueError(f"scene part {part!r} must be a {cls.__name__}")
        if not isinstance(self.light, Light) or not isinstance(self.material, Material):
            raise ValueError("scene light and material must be a Light and a Material")
        _choice(self.technique, technique_names(), "technique")
        object.__setattr__(self, "float32", bool(self.float32))
        # The supported numeric range (explorer/limits.py): emboss shift, a * max|B| against the surface size.
        check_scene_range(self.effective_amplitude, self.surface, self.height, self.emboss_shift, self.float32)

    def replace(self, **changes) -> "Scene":
        """A new scene with some parts or flat fields changed (validated again)."""
        return Scene(**{**{p: getattr(self, p) for p in PARTS}, **changes})

    # ------------------------------------------------------------ what derived quantities read
    def read(self, name: str):
        """The value of a part (``"light"``) or of one field of a part (``"shape.surface"``)."""
        part, _, fld = name.partition(".")
        if part not in PARTS:
            raise KeyError(f"unknown scene part {part!r}")
        value = getattr(self, part)
        return getattr(value, fld) if fld else value

    def key(self, reads) -> tuple:
        """The cache key of a quantity that reads exactly ``reads`` (part or ``part.field`` names)."""
        return tuple(self.read(name) for name in reads)

    def scoped(self, reads) -> "ScopedScene":
        """This scene seen through a quantity's declaration ``reads``: nothing else can be read."""
        return ScopedScene(self, reads)

    # ------------------------------------------------------------ derived settings
    @property
    def is_image_height(self) -> bool:
        return self.bump.is_image_height

    @property
    def effective_amplitude(self) -> float:
        """The amplitude in use: the explicit one, or the default for this kind of height, times the surface size."""
        return effective_amplitude(self.amplitude, self.height, self.surface)

    @property
    def effective_tessellation(self) -> tuple[int, int]:
        return self.shape.effective_tessellation

    @property
    def effective_displace_tessellation(self) -> tuple[int, int]:
        return self.shape.effective_displace_tessellation


def effective_amplitude(amplitude: float | None, height: str, surface: str) -> float:
    """The amplitude in use: ``amplitude`` itself, or the default for this kind of height on this surface."""
    if amplitude is not None:
        return float(amplitude)
    base = _DEFAULT_AMPLITUDE["procedural" if height in PROCEDURAL else "image"]
    return base * _AMPLITUDE_SIZE.get(surface, 3.0)


def _flat_property(name: str, part: str):
    return property(lambda self: getattr(getattr(self, part), name), doc=f"``{part}.{name}``")


for _name, _part in FIELD_PART.items():
    setattr(Scene, _name, _flat_property(_name, _part))


class ScopedScene:
    """A scene seen through a declaration: only the declared parts and fields can be read.

    A derived quantity computes from a ``ScopedScene``; reading anything it did not
    declare raises, so its cache key (:meth:`Scene.key` of the same declaration)
    can neither miss an input nor name one it does not use.
    """

    __slots__ = ("_scene", "_reads", "touched")

    def __init__(self, scene: Scene, reads):
        self._scene = scene
        self._reads = frozenset(reads)
        self.touched: set[str] = set()  # the declarations actually used (tests check none is idle)

    def __getattr__(self, name):
        if name in PARTS:
            if name in self._reads:
                self.touched.add(name)
                return getattr(self._scene, name)
        elif name in FIELD_PART:
            part = FIELD_PART[name]
            for declared in (part, f"{part}.{name}"):
                if declared in self._reads:
                    self.touched.add(declared)
                    return getattr(self._scene, name)
        raise AttributeError(f"reading scene {name!r} that was not declared (declared: {', '.join(sorted(self._reads))})")

    # The same derived settings as the scene's, each reading only the fields it names.
    effective_amplitude = property(lambda self: effective_amplitude(self.amplitude, self.height, self.surface))
    effective_tessellation = property(lambda self: effective_tessellation(self.tessellation, self.surface))
    effective_displace_tessellation = property(
        lambda self: effective_displace_tessellation(self.displace_tessellation, self.surface))
