"""The technique registry: every list of techniques is read from it, and one new module is a new technique."""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap

import pytest

from explorer.render.techniques import TECHNIQUE_NAMES, TECHNIQUES, _registry
from explorer.render.techniques.base import Technique

# A technique from outside the package: the unbumped normal, as ``none`` shades it, under another name.
PLUGIN = '''
"""Smooth shading once more (slide "Basic Idea"), registered from outside the package."""

from explorer.render.techniques.base import Technique, light_world


def shade(ctx):
    """N.L and (N.H)^s with the surface's own unit normal n."""
    return light_world(ctx, ctx.geometry.n)


TECHNIQUE = Technique("smooth-again", "Basic Idea", "the unbumped normal, from outside", shade,
                      formula="N′ = n  (once more)", colour="#123456")
'''

# Run with the plugin's folder on the path: what the command line, the app and the trade list, and the pictures.
PROBE = '''
import contextlib, io, json, sys, tempfile
from pathlib import Path
import numpy as np
from PIL import Image
from explorer.cli import main
from explorer.app.widget_specs import SLIDERS
from explorer.app.formulas import FORMULAS
from explorer.bench.report import COLOURS
from explorer.bench.trade import QUICK, build_configs
from explorer.scene import TECHNIQUE_NAMES

out = Path(sys.argv[1])
help_text = io.StringIO()
with contextlib.redirect_stdout(help_text), contextlib.suppress(SystemExit):
    main(["render", "--help"])
codes = [main(["render", "--technique", t, "--size", "40", "-o", str(out / f"{t}.png")])
         for t in ("smooth-again", "none")]
images = [np.asarray(Image.open(out / f"{t}.png")) for t in ("smooth-again", "none")]
bench_error = io.StringIO()
with contextlib.redirect_stderr(bench_error):
    bench = main(["bench", "render", "--techniques", "smooth-again", "--sizes", "16"])
print(json.dumps({
    "names": list(TECHNIQUE_NAMES), "help": " ".join(help_text.getvalue().split()), "codes": codes,
    "same_picture": bool(np.array_equal(*images)), "lit": float(images[0].std()),
    "selector": list(SLIDERS["technique"].choices), "formula": FORMULAS.get("smooth-again"),
    "colour": COLOURS.get("smooth-again"),
    "trade": sorted({c.scene.technique for c in build_configs(QUICK, out)}),
    "bench": [bench, bench_error.getvalue()],
}))
'''


def _plugin_folder(root):
    """A folder with a package holding the plugin module, and the metadata of a distribution naming the module in
    the entry point group."""
    package = root / "more_techniques"
    package.mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "smooth_again.py").write_text(textwrap.dedent(PLUGIN), encoding="utf-8")
    info = root / "more_techniques-0.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: more-techniques\nVersion: 0\n")
    (info / "entry_points.txt").write_text("[bump_explorer.techniques]\nsmooth-again = more_techniques.smooth_again\n")
    return root


def test_a_technique_from_one_new_module_appears_everywhere(tmp_path):
    import json

    folder = _plugin_folder(tmp_path / "plugin")
    out = tmp_path / "out"
    out.mkdir()
    env = {**os.environ, "PYTHONPATH": os.pathsep.join(filter(None, (str(folder), os.environ.get("PYTHONPATH"))))}
    proc = subprocess.run([sys.executable, "-c", PROBE, str(out)], capture_output=True, text=True, encoding="utf-8",
                          env=env, timeout=600)
    assert proc.returncode == 0, proc.stderr
    seen = json.loads(proc.stdout.strip().splitlines()[-1])
    assert seen["names"] == list(TECHNIQUE_NAMES) + ["smooth-again"]  # after the lecture's own (default order)
    assert "smooth-again" in seen["help"] and all(t in seen["help"] for t in TECHNIQUE_NAMES)
    assert seen["codes"] == [0, 0]
    assert seen["same_picture"] and seen["lit"] > 5  # shaded as `none` shades: the very same picture
    assert seen["selector"] == seen["names"]
    assert seen["formula"] == "N′ = n  (once more)" and seen["colour"] == "#123456"
    assert "smooth-again" in seen["trade"] and set(TECHNIQUE_NAMES) <= set(seen["trade"])
    # bench render measures a re-shade's memory floor from the arrays a technique names; this one names none
    assert seen["bench"] == [2, "bump-explorer: error: technique 'smooth-again' names no re-shade inputs; choose from "
                             + ", ".join(TECHNIQUE_NAMES) + "\n"]


def test_without_the_plugin_the_lists_are_the_packages_own():
    from explorer.app.widget_specs import SLIDERS
    from explorer.app.formulas import FORMULAS, MISTAKE_TECHNIQUES
    from explorer.bench.report import COLOURS
    from explorer.scene import TECHNIQUE_NAMES as SCENE_NAMES

    assert TECHNIQUE_NAMES == ("none", "blinn", "offset-map", "normal-map", "rotation", "emboss", "displacement")
    assert SCENE_NAMES == TECHNIQUE_NAMES == tuple(SLIDERS["technique"].choices)
    assert list(FORMULAS) == list(COLOURS) == list(TECHNIQUE_NAMES)
    assert MISTAKE_TECHNIQUES == ("blinn", "offset-map", "normal-map", "rotation")  # Blinn's N', baked or not


def test_every_technique_names_its_slide_formula_and_own_colour():
    for name, t in TECHNIQUES.items():
        assert t.slide and t.formula and t.summary, name
        assert t.colour.startswith("#") and len(t.colour) == 7, name
        assert sys.modules[t.shade.__module__].__doc__, name  # the module's docstring: its slide text
    colours = [t.colour for t in TECHNIQUES.values()]
    assert len(set(colours)) == len(colours)


def test_a_name_registered_twice_is_refused(monkeypatch):
    import explorer.render.techniques as registry

    twin = type(sys)("twin")
    twin.TECHNIQUE = Technique("blinn", "Bump Mapping", "a second blinn", TECHNIQUES["blinn"].shade)
    monkeypatch.setattr(registry, "_modules", lambda: iter([sys.modules["explorer.render.techniques.blinn"], twin]))
    with pytest.raises(ValueError, match="'blinn' is registered twice"):
        _registry()
