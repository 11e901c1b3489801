"""The compiled engine (explorer.render.fast) against the numpy reference it accelerates.

Every twin is registered against a reference that exists; every quantity with a twin gives the
reference's numbers; and the product renders, by numpy, where the fast package cannot be imported.
"""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from explorer.memo import Memo
from explorer.render import twins
from explorer.render.renderer import Renderer
from explorer.render.techniques import TECHNIQUES
from explorer.scene import Scene

ROOT = Path(__file__).resolve().parent.parent
PEBBLE = str(ROOT / "assets" / "pebble.obj")


def test_every_twin_is_registered_against_a_reference_and_every_marked_reference_has_one():
    registered = twins.twins()
    references = twins.accelerated_references()
    techniques = {f"technique.{name}" for name in TECHNIQUES}
    assert set(registered) == set(references) | techniques
    assert {name for name in TECHNIQUES if TECHNIQUES[name].fast is not None} == set(TECHNIQUES)


def test_no_twin_runs_when_the_reference_path_is_asked_for():
    assert twins.twin("context.uv", compiled=False) is None and twins.twin("context.uv") is not None
    assert twins.twin("context.no_such_quantity") is None


def _arrays(value):
    """The arrays a quantity's value is made of (samples, frames, terms, maps, meshes, tuples)."""
    if value is None:
        return []
    if isinstance(value, np.ndarray):
        return [value]
    if isinstance(value, tuple):
        return [a for v in value for a in _arrays(v)]
    for fields in (("texels",), ("positions", "normals"), ("base", "n", "g"), ("t", "b", "n"), ("point", "ou", "ov", "n")):
        if all(hasattr(value, f) for f in fields):
            return [np.asarray(getattr(value, f)) for f in fields]
    raise TypeError(f"no arrays known for {type(value).__name__}")


QUANTITIES = ("uv", "geometry", "frame", "heights", "gradient", "blinn", "view_dirs", "facing", "offset_map",
              "offset_blinn", "texel_terms", "normal_map", "map_normal_tangent", "rotation_map", "rotated_normal",
              "displaced_mesh")


@pytest.mark.parametrize("where", ["sphere", "plane-gravel", "torus-sobel", "mesh", "float32", "below"])
def test_each_quantity_with_a_twin_is_the_references(where):
    scene = Scene(size=(40, 32), map_size=32, technique="displacement")
    scene = {
        "sphere": scene.replace(surface="sphere"),
        "plane-gravel": scene.replace(height="gravel", normal_bits=8),
        "torus-sobel": scene.replace(surface="torus", height="brick", gradient="sobel", blur=0.7),
        "mesh": scene.replace(surface="mesh", mesh_path=PEBBLE),
        "float32": scene.replace(surface="cylinder", float32=True),
        "below": scene.replace(look_at=((0.3, -1.5, -2.5), (0.5, 0.5, 0.0), (0.0, 0.0, 1.0))),
    }[where]
    fast, ref = Renderer(Memo()).context(scene), Renderer(Memo(), compiled=False).context(scene)
    for name in QUANTITIES:
        a, b = _arrays(getattr(fast, name)), _arrays(getattr(ref, name))
        assert len(a) == len(b), name
        for x, y in zip(a, b):
            assert x.shape == y.shape and x.dtype == y.dtype, (name, x.shape, y.shape, x.dtype, y.dtype)
            tol = 1e-5 if x.dtype == np.float32 else 1e-12
            np.testing.assert_allclose(x, y, rtol=0, atol=tol, err_msg=name)


BLOCKED = """
import sys
class Blocked:
    def find_spec(self, name, path=None, target=None):
        if name == "explorer.render.fast" or name.startswith("explorer.render.fast."):
            raise ImportError("the fast package is not there")
sys.meta_path.insert(0, Blocked())
import hashlib
from explorer.render.renderer import Renderer
from explorer.render.techniques import TECHNIQUES
from explorer.scene import Scene
for t in TECHNIQUES:
    f = Renderer().render(Scene(technique=t, size=(40, 32), map_size=32))
    print(t, hashlib.sha256(f.rgb.tobytes()).hexdigest())
print("numba" in sys.modules, any(m.startswith("explorer.render.fast") for m in sys.modules))
"""


def test_the_product_renders_by_numpy_without_the_fast_package():
    import hashlib

    out = subprocess.run([sys.executable, "-c", BLOCKED], cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.split("\n")
    assert lines[len(TECHNIQUES)] == "False False"  # neither numba nor any of the fast package was loaded
    ref = Renderer(Memo(), compiled=False)
    for line, t in zip(lines, TECHNIQUES):
        rgb = ref.render(Scene(technique=t, size=(40, 32), map_size=32)).rgb
        assert line == f"{t} {hashlib.sha256(rgb.tobytes()).hexdigest()}"
