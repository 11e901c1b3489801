"""The bit-identity harness (tests/identity.py) itself: its digests are reproducible and see a change, and the
compiled path it records agrees with the numpy reference on every option set."""

import numpy as np
import pytest

import identity
from explorer.memo import Memo
from explorer.render.renderer import Renderer


def _subset(name):
    technique, surface, option = name.split("/")
    return surface == "sphere" and option in ("default", "8bit", "renorm-cube", "samples")


def test_digests_are_reproducible_by_a_fresh_renderer():
    a, b = identity.digests(False, _subset), identity.digests(False, _subset)
    assert a == b and len(a) > 7 * 4 * 5


def test_a_changed_scene_changes_the_digest_of_its_picture():
    from explorer.scene import Scene

    s = Scene(technique="blinn", size=identity.SIZE)
    r = Renderer(Memo(), compiled=False)
    assert identity.digest(r.render(s).rgb) != identity.digest(r.render(s.replace(amplitude=0.02)).rgb)
    assert identity.digest(np.zeros((2, 3))) != identity.digest(np.zeros((3, 2)))  # the shape is in the digest


@pytest.mark.parametrize("technique", ["blinn", "normal-map", "rotation", "emboss", "displacement"])
def test_every_option_set_renders_alike_by_the_compiled_kernels_and_by_numpy(technique):
    fast, ref = Renderer(Memo()), Renderer(Memo(), compiled=False)
    cases = [(n, s) for n, s in identity.scenes() if n.startswith(f"{technique}/sphere/")]
    assert len(cases) == len(identity.OPTIONS)
    for name, scene in cases:
        a, b = fast.render(scene), ref.render(scene)
        np.testing.assert_array_equal(a.mask, b.mask, err_msg=name)
        tol = 1e-4 if scene.float32 else 2e-6
        assert np.abs(a.rgb - b.rgb).max() < tol, name
