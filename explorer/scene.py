"""The scene state: one small, frozen, hashable description shared by every view.

Both the CPU image and the VTK scene are functions of a :class:`Scene`; widgets,
the command line, presets and lessons only ever build new scenes with
:meth:`Scene.replace`. Validation happens here, once, with one clear message per
problem (the command line turns it into one line on stderr and exit status 2).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from .heights import HEIGHT_NAMES
from .lighting import Light, Material
from .surfaces import SURFACES

TECHNIQUE_NAMES = ("none", "blinn", "offset-map", "normal-map", "rotation", "emboss", "displacement")
RENORM_MODES = ("none", "normalize", "cube")
MAX_PIXELS = 4096 * 4096  # memory budget of one render: about 3 GiB of float64 buffers at most
DEFAULT_TESSELLATION = {"plane": (32, 32), "sphere": (96, 48), "torus": (96, 48), "cylinder": (96, 24), "mesh": (0, 0)}

# Amplitude a, in world units, that gives a clearly visible but still small bump.
# Image heights span [0, 1] and vary by ~0.1 per texel edge; procedural ones span [-1, 1].
_DEFAULT_AMPLITUDE = {"image": 0.004, "procedural": 0.01}


@dataclass(frozen=True)
class Scene:
    """Everything that determines a picture.

    Attributes
    ----------
    surface : str
        ``plane``, ``sphere``, ``torus``, ``cylinder``, or ``mesh`` (with ``mesh_path``).
    height : str
        A height name (brick, gravel, grass, waves, ripples, dimples, constant) or an image path.
    k : int or None
        Frequency of procedural heights (None: the field's default).
    amplitude : float or None
        a in O' = O + a B n, world units. None picks a visible default for the height.
    technique : str
        One of :data:`TECHNIQUE_NAMES`.
    light : Light
    camera : str
        A camera preset (``default``, ``top``, ``front``); ``look_at`` overrides it.
    look_at : tuple or None
        (eye, target, up) triples, perspective, for a custom camera.
    size : (int, int)
        Image width and height in pixels.
    material : Material
    tessellation : (int, int) or None
        Grid cells (nu, nv) of the rasterized surface; None for the surface default.
    renorm : str
        Dot3 renormalization of the interpolated light: none, normalize, cube.
    cube_size : int
        Edge of the normalization cube map, texels.
    vertex_8bit : bool
        Pass Dot3's per-vertex vectors range-compressed as 8-bit colours.
    map_size : int
        Resolution of baked maps (offset, normal, rotation) for procedural heights;
        image heights use their own resolution.
    normal_bits : int
        8 for an 8-bit RGB normal map, 32 for float.
    green : str
        Convention used to *decode* the normal map (maps are encoded OpenGL), so
        ``directx`` shows the wrong-green-channel mistake.
    emboss_shift : float
        Emboss shift in texels (the lecture's 1/r is 1 texel).
    mistake : bool
        Use the classic unit-n + D instead of Blinn's (Ou x Ov) + D.
    tangent_step : float or None
        None: analytic Ou, Ov; h > 0: central differences with step h.
    displace_tessellation : (int, int) or None
        Grid of the truly displaced reference; None: 4x the surface default.
    float32 : bool
        Shade in float32 instead of float64.
    mesh_path : str or None
    """

    surface: str = "sphere"
    height: str = "brick"
    k: int | None = None
    amplitude: float | None = None
    technique: str = "blinn"
    light: Light = field(default_factory=lambda: Light.from_angles(-60.0, 35.0))
    camera: str = "default"
    look_at: tuple | None = None
    size: tuple[int, int] = (512, 512)
    material: Material = field(default_factory=Material)
    tessellation: tuple[int, int] | None = None
    renorm: str = "normalize"
    cube_size: int = 16
    vertex_8bit: bool = False
    map_size: int = 512
    normal_bits: int = 32
    green: str = "opengl"
    emboss_shift: float = 1.0
    mistake: bool = False
    tangent_step: float | None = None
    displace_tessellation: tuple[int, int] | None = None
    float32: bool = False
    mesh_path: str | None = None

    def __post_init__(self):
        if self.surface not in (*SURFACES, "mesh"):
            raise ValueError(f"unknown surface {self.surface!r}; choose one of {', '.join((*SURFACES, 'mesh'))}")
        if self.surface == "mesh" and not self.mesh_path:
            raise ValueError("surface 'mesh' needs a mesh file")
        if self.technique not in TECHNIQUE_NAMES:
            raise ValueError(f"unknown technique {self.technique!r}; choose one of {', '.join(TECHNIQUE_NAMES)}")
        if self.renorm not in RENORM_MODES:
            raise ValueError(f"unknown renormalization {self.renorm!r}; choose one of {', '.join(RENORM_MODES)}")
        if self.height not in HEIGHT_NAMES and not any(
            self.height.lower().endswith(e) for e in (".png", ".tif", ".tiff", ".jpg", ".jpeg", ".bmp")
        ):
            raise ValueError(f"unknown height {self.height!r}; choose one of {', '.join(HEIGHT_NAMES)}, or give an image file")
        if self.amplitude is not None and not np.isfinite(self.amplitude):
            raise ValueError(f"amplitude must be finite, got {self.amplitude}")
        w, h = self.size
        if not (isinstance(w, (int, np.integer)) and isinstance(h, (int, np.integer)) and w > 0 and h > 0):
            raise ValueError(f"image size must be two positive integers, got {self.size}")
        if w * h > MAX_PIXELS:
            raise ValueError(f"image size {w}x{h} exceeds the memory budget of {MAX_PIXELS} pixels (4096x4096)")
        if not (1 <= self.cube_size <= 4096):
            raise ValueError(f"cube map size must be in 1..4096, got {self.cube_size}")
        if not (1 <= self.map_size <= 8192):
            raise ValueError(f"map size must be in 1..8192, got {self.map_size}")
        if self.normal_bits not in (8, 32):
            raise ValueError(f"normal map bits must be 8 or 32, got {self.normal_bits}")
        if self.green not in ("opengl", "directx"):
            raise ValueError(f"unknown green convention {self.green!r}; choose opengl or directx")
        if not (np.isfinite(self.emboss_shift) and self.emboss_shift > 0):
            raise ValueError(f"emboss shift must be positive and finite, got {self.emboss_shift}")
        if self.tangent_step is not None and not (np.isfinite(self.tangent_step) and self.tangent_step > 0):
            raise ValueError(f"tangent step must be positive, got {self.tangent_step}")
        object.__setattr__(self, "size", (int(w), int(h)))
        # The supported numeric range, stated in explorer/limits.py: emboss shift, a * max|B| against the surface size.
        from .limits import check_scene_range

        check_scene_range(self.effective_amplitude, self.surface, self.height, self.emboss_shift, self.float32)

    def replace(self, **changes) -> "Scene":
        """A new scene with some fields changed (validated again)."""
        return dataclasses.replace(self, **changes)

    @property
    def is_image_height(self) -> bool:
        return self.height not in ("waves", "ripples", "dimples", "constant")

    @property
    def effective_amplitude(self) -> float:
        """The amplitude in use: the explicit one, or the default for this kind of height, times the surface scale."""
        if self.amplitude is not None:
            return float(self.amplitude)
        base = _DEFAULT_AMPLITUDE["image" if self.is_image_height else "procedural"]
        return base * (1.0 if self.surface == "plane" else 3.0)

    @property
    def effective_tessellation(self) -> tuple[int, int]:
        return self.tessellation or DEFAULT_TESSELLATION[self.surface]

    @property
    def effective_displace_tessellation(self) -> tuple[int, int]:
        if self.displace_tessellation:
            return self.displace_tessellation
        nu, nv = DEFAULT_TESSELLATION[self.surface]
        return (max(4 * nu, 256), max(4 * nv, 128))
