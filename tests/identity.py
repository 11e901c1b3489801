"""Bit-identity of the renderer across a code change: digests of every technique x surface x option.

``python tests/identity.py record FILE`` renders every case (small, both the compiled and the numpy
path) and writes one line per picture and buffer: its name and the SHA-256 of its bytes, dtype and
shape. ``python tests/identity.py compare FILE`` renders them again and lists every line that differs;
exit status 1 when any does. A restructuring of the code that changes no result compares equal.
"""

from __future__ import annotations

import hashlib
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
SIZE = (48, 40)  # small and not square, so a swapped width and height shows
SURFACES = ("plane", "sphere", "torus", "cylinder", "mesh")

# Each option set changes one part of the default scene; every technique on every surface gets each.
OPTIONS: dict[str, dict] = {
    "default": {},
    "gravel": {"height": "gravel"},
    "dimples": {"height": "dimples", "k": 3},
    "8bit": {"normal_bits": 8},
    "directx": {"green": "directx"},
    "renorm-none": {"renorm": "none"},
    "renorm-cube": {"renorm": "cube", "cube_size": 8},
    "vertex-8bit": {"vertex_8bit": True},
    "mistake": {"mistake": True},
    "mip": {"height": "gravel", "mip": True},
    "samples": {"samples": 2},
    "float32": {"float32": True},
    "tangent-step": {"tangent_step": 1e-3},
    "sobel": {"height": "brick", "gradient": "sobel", "blur": 0.7},
    "map-size": {"map_size": 32},
    "top": {"camera": "top"},
    "below": {"look_at": ((0.3, -1.5, -2.5), (0.5, 0.5, 0.0), (0.0, 0.0, 1.0))},  # the plane's back
}


def scenes():
    """(name, Scene) of every case."""
    from explorer.render.techniques import TECHNIQUES
    from explorer.scene import Scene

    for technique in TECHNIQUES:
        for surface in SURFACES:
            shape = {"surface": surface}
            if surface == "mesh":
                shape["mesh_path"] = str(ROOT / "assets" / "pebble.obj")
            for option, fields in OPTIONS.items():
                try:
                    scene = Scene(**{"technique": technique, "size": SIZE, "map_size": 64, **shape, **fields})
                except ValueError:  # an option this surface or camera does not take
                    continue
                yield f"{technique}/{surface}/{option}", scene


def digest(a) -> str:
    a = np.ascontiguousarray(a)
    h = hashlib.sha256(a.tobytes())
    h.update(f"{a.dtype.str}{a.shape}".encode())
    return h.hexdigest()[:20]


def digests(compiled: bool, only=None):
    """{name: digest} of every picture, error map and saved buffer of every case."""
    from explorer.memo import Memo
    from explorer.render.renderer import Renderer

    renderer = Renderer(Memo(), compiled=compiled)
    path = "compiled" if compiled else "numpy"
    out = {}
    for name, scene in scenes():
        if only is not None and not only(name):
            continue
        frame = renderer.render(scene)
        out[f"{path}/{name}/rgb"] = digest(frame.rgb)
        error = frame.error_deg
        out[f"{path}/{name}/error"] = "none" if error is None else digest(error)
        for key, value in sorted(frame.buffers().items()):
            out[f"{path}/{name}/buffer/{key}"] = digest(value)
    return out


def record_all(only=None) -> dict:
    return {**digests(True, only), **digests(False, only)}


def main(argv) -> int:
    if len(argv) != 2 or argv[0] not in ("record", "compare"):
        print("usage: python tests/identity.py record|compare FILE", file=sys.stderr)
        return 2
    command, file = argv
    now = record_all()
    if command == "record":
        Path(file).write_text("".join(f"{k} {v}\n" for k, v in now.items()))
        print(f"recorded {len(now)} digests to {file}")
        return 0
    before = dict(line.split(" ", 1) for line in Path(file).read_text().splitlines())
    before = {k: v.strip() for k, v in before.items()}
    changed = sorted(k for k in before.keys() | now.keys() if before.get(k) != now.get(k))
    for k in changed:
        print(f"differs: {k} {before.get(k, 'absent')} -> {now.get(k, 'absent')}")
    print(f"{len(now)} digests, {len(changed)} differ")
    return 1 if changed else 0


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    sys.exit(main(sys.argv[1:]))
