"""The classroom edges of the command line: bundled assets by name, --ortho, --albedo, output folders,
the closed pebble, legible slides, and the packaging that ships the assets."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from explorer.cli import main
from explorer.lesson import draw
from explorer.render import Renderer
from explorer.render.mesh import load_mesh
from explorer.resources import assets_dir, bundled_meshes, bundled_presets, resolve_mesh, resolve_preset
from explorer.scene import Scene

ROOT = Path(__file__).resolve().parent.parent


def _png(path):
    return np.asarray(Image.open(path).convert("RGB")).astype(int)


def test_bundled_names_resolve_anywhere(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert resolve_mesh("pebble") == assets_dir() / "pebble.obj" == resolve_mesh("pebble.obj")
    assert {"classroom", "pebble", "dot3-coarse"} <= set(bundled_presets())
    assert bundled_meshes() == ["pebble"]
    assert resolve_preset("classroom").name == "classroom.toml"
    (tmp_path / "pebble.obj").write_text("a local file wins")
    assert resolve_mesh("pebble.obj") == Path("pebble.obj")
    with pytest.raises(ValueError, match="bundled meshes by name: pebble"):
        resolve_mesh("rock")


def test_every_package_is_listed_and_the_assets_ship(tmp_path):
    conf = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    listed = set(conf["packages"])
    found = {".".join(p.parent.relative_to(ROOT).parts) for p in (ROOT / "explorer").rglob("__init__.py")}
    assert found <= listed, f"packages missing from pyproject.toml: {sorted(found - listed)}"
    assert conf["package-dir"] == {"explorer._assets": "assets", "explorer._lessons": "lessons"}
    patterns = conf["package-data"]["explorer._assets"]
    for f in ("pebble.obj", "presets/classroom.toml", "trade/trade.csv"):
        assert any(Path(f).match(p) for p in patterns), f
    assert assets_dir().resolve() == (ROOT / "assets").resolve()  # the editable install maps the checkout


def test_render_by_name_from_an_empty_folder(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["render", "--mesh", "pebble", "--height", "gravel", "--size", "48", "-o", "p.png"]) == 0
    assert main(["render", "--preset", "pebble", "--size", "48", "-o", "q.png"]) == 0
    assert np.array_equal(_png("p.png"), _png("q.png"))  # the preset names the same mesh and height
    assert main(["render", "--preset", "nope", "-o", "r.png"]) == 2
    assert "bundled presets by name" in capsys.readouterr().err and not Path("r.png").exists()


def test_ortho_look_at_reproduces_the_top_preset(tmp_path):
    a, b = tmp_path / "a.png", tmp_path / "b.png"
    assert main(["render", "--camera", "top", "--size", "64", "-o", str(a)]) == 0
    assert main(["render", "--eye", "0,0,5", "--up", "0,1,0", "--ortho", "2.3", "--size", "64", "-o", str(b)]) == 0
    assert np.array_equal(_png(a), _png(b))
    c = tmp_path / "c.png"
    assert main(["render", "--eye", "0,0,5", "--up", "0,1,0", "--size", "64", "-o", str(c)]) == 0  # perspective
    assert not np.array_equal(_png(a), _png(c))
    assert main(["render", "--ortho", "-1", "--eye", "0,0,5", "--up", "0,1,0", "-o", str(tmp_path / "d.png")]) == 2
    assert main(["render", "--ortho", "2", "-o", str(tmp_path / "e.png")]) == 2  # needs --eye


def test_albedo_scales_the_diffuse_channels(tmp_path):
    out = tmp_path / "a.png"
    assert main(["render", "--albedo", "0.2,0.4,0.8", "--specular", "0", "--size", "48", "-o", str(out)]) == 0
    img = _png(out).astype(float)
    lit = img[..., 2] > 40
    assert lit.sum() > 100
    assert np.allclose(img[lit, 1] / img[lit, 0], 2.0, atol=0.25)  # linear: no gamma bends the ratio
    assert np.allclose(img[lit, 2] / img[lit, 0], 4.0, atol=0.5)
    assert main(["render", "--albedo", "1.5,0,0", "-o", str(tmp_path / "b.png")]) == 2


def test_missing_output_folders_are_created_only_on_success(tmp_path):
    out = tmp_path / "a" / "b" / "x.png"
    assert main(["render", "--size", "24", "-o", str(out)]) == 0 and out.is_file()
    bad = tmp_path / "c" / "d" / "y.png"
    assert main(["render", "--technique", "emboss", "--error-map", "--size", "24", "-o", str(bad)]) == 2
    assert not (tmp_path / "c").exists()  # a failed command leaves no empty folder
    (tmp_path / "f").write_text("a file")
    assert main(["render", "--size", "24", "-o", str(tmp_path / "f" / "z.png")]) == 2


def test_the_pebble_is_closed_and_its_pole_is_covered():
    mesh = load_mesh(resolve_mesh("pebble"))
    _, weld = np.unique(np.round(mesh.positions, 9), axis=0, return_inverse=True)
    f = weld.ravel()[mesh.faces]
    edges = np.sort(np.concatenate((f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]])), axis=1)
    edges = edges[edges[:, 0] != edges[:, 1]]
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert np.all(counts == 2), "every edge of a closed surface has two triangles"
    frame = Renderer(compiled=False).render(Scene(surface="mesh", mesh_path=str(resolve_mesh("pebble")),
                                                  height="gravel", camera="top", size=(64, 64)))
    assert frame.mask[30:34, 30:34].all()  # the top pole, seen from above, is surface (it was a hole)
    normals = mesh.normals
    seam = np.isclose(mesh.uv[:, 0], 0) & (np.abs(mesh.positions[:, 2]) < 0.01)
    twin = np.isclose(mesh.uv[:, 0], 1) & (np.abs(mesh.positions[:, 2]) < 0.01)
    assert np.allclose(normals[seam], normals[twin])  # no crease along the u seam


@pytest.mark.parametrize("size", [(640, 360), (320, 180)])
def test_slide_text_is_never_below_the_minimum(size, monkeypatch):
    from explorer.lesson.views import Views
    from lessons_util import one_step

    sizes = []
    real = draw.font.__wrapped__

    def spy(s, mono=False, bold=False):
        f = real(s, mono, bold)
        sizes.append(f.size)
        return f

    monkeypatch.setattr(draw, "font", spy)
    lesson, step = one_step("choosing", "table")
    Views().render_step(lesson, step, 1, 3, *size)
    assert sizes and min(sizes) >= draw.MIN_TEXT_PX
    assert 0.85 * draw.Layout(*size, 3).unit >= draw.MIN_TEXT_PX
