"""`bump-explorer render`: good input writes a PNG; bad input is one line, exit 2, no file, no traceback."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from explorer.cli import main
from explorer.render import Renderer
from explorer.scene import Scene

# The CLI tests run with RuntimeWarnings as errors: a numpy warning on any command path fails them (issue 12).
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

REFERENCES = Path(__file__).parent / "reference" / "render"

# Small stored images, compared with a stated tolerance: mean |diff| < 0.5/255 and max |diff| < 24/255
# (libm and numba's fast paths may differ in the last bits; an edge pixel may flip between triangles).
REFERENCE_SCENES = {
    "sphere-brick-blinn": Scene(size=(96, 96)),
    "plane-waves-normal-map": Scene(surface="plane", height="waves", k=3, technique="normal-map", size=(96, 96)),
    "torus-dimples-emboss": Scene(surface="torus", height="dimples", technique="emboss", size=(112, 80)),
    "cylinder-ripples-displacement": Scene(surface="cylinder", height="ripples", technique="displacement",
                                           amplitude=0.03, size=(80, 96)),
}


@pytest.mark.parametrize("name", sorted(REFERENCE_SCENES))
def test_reference_images(name, match_reference):
    img = Renderer().render(REFERENCE_SCENES[name]).to_uint8()
    match_reference(img, REFERENCES / f"{name}.png", mean_tol=0.5, outlier_level=23)


def test_default_render_writes_a_png(tmp_path, capsys):
    out = tmp_path / "default.png"
    assert main(["render", "--size", "64", "-o", str(out)]) == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (64, 64, 3) and img.std() > 10  # a picture, not a flat colour
    assert "wrote" in capsys.readouterr().out


def test_save_buffers_exports_and_error_map(tmp_path):
    out, buf = tmp_path / "e.png", tmp_path / "b.npz"
    mesh, nmap = tmp_path / "d.obj", tmp_path / "n.png"
    assert main(["render", "--size", "48", "--error-map", "-o", str(out), "--save-buffers", str(buf),
                 "--export-mesh", str(mesh), "--export-normal-map", str(nmap), "--map-size", "32", "--height", "waves"]) == 0
    data = np.load(buf)
    for key in ("u", "v", "N", "N_prime", "n_dot_l", "mask"):
        assert key in data.files
    m = data["mask"]
    assert np.all(np.isfinite(data["N_prime"][m])) and np.allclose(np.linalg.norm(data["N_prime"][m], axis=-1), 1)
    assert np.asarray(Image.open(out)).shape[1] > 48  # heat map plus colour bar
    assert mesh.stat().st_size > 1000
    nm = np.asarray(Image.open(nmap))
    assert nm.shape == (32, 32, 3) and abs(nm[..., 2].mean() - 255) < 40  # mostly +z: blue


def test_toml_preset(tmp_path):
    preset = tmp_path / "scene.toml"
    preset.write_text('[scene]\nsurface = "torus"\nheight = "waves"\nk = 3\ntechnique = "normal-map"\nsize = [40, 30]\n')
    out = tmp_path / "p.png"
    assert main(["render", "--preset", str(preset), "-o", str(out)]) == 0
    assert np.asarray(Image.open(out)).shape == (30, 40, 3)


def test_a_negative_value_in_exponent_notation_is_a_value_not_an_option(tmp_path, capsys):
    out = tmp_path / "neg.png"
    assert main(["render", "--size", "24", "--amplitude", "-1e-2", "-o", str(out)]) == 0 and out.exists()
    assert "a=-0.01" in capsys.readouterr().out
    # an absurd one is refused by the amplitude check (one line, exit 2), not taken for an option by argparse
    assert main(["render", "--size", "24", "--amplitude", "-1e308", "-o", str(tmp_path / "no.png")]) == 2
    err = capsys.readouterr().err
    assert "beyond the supported displacement" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "no.png").exists()


def test_a_presets_frequency_goes_with_its_height(tmp_path):
    """--height brick over a preset with waves at k = 3 renders the brick (a brick has no k); --k over it is an error."""
    from explorer.commands.render import configure
    from explorer.options import UsageError, scene_from_args
    import argparse

    preset = tmp_path / "scene.toml"
    preset.write_text('[scene]\nheight = "waves"\nk = 3\n')
    p = argparse.ArgumentParser()
    configure(p)
    assert scene_from_args(p.parse_args(["--preset", str(preset)])).k == 3
    scene = scene_from_args(p.parse_args(["--preset", str(preset), "--height", "brick"]))
    assert scene.height == "brick" and scene.k is None
    with pytest.raises(UsageError, match="has none"):
        scene_from_args(p.parse_args(["--preset", str(preset), "--height", "brick", "--k", "5"]))


BAD = {
    "unknown surface": (["--surface", "klein"], "unknown surface"),
    "unknown height": (["--height", "lava"], "unknown height"),
    "unknown technique": (["--technique", "parallax"], "unknown technique"),
    "missing image": (["--height", "/nonexistent/h.png"], "does not exist"),
    "corrupt image": (["--height", "{corrupt}"], "cannot read"),
    "nan image": (["--height", "{nan}"], "NaN"),
    "size zero": (["--size", "0"], "size"),
    "size negative": (["--size", "-5x10"], "size"),
    "size huge": (["--size", "100000"], "memory budget"),
    "nan amplitude": (["--amplitude", "nan"], "amplitude"),
    "inf amplitude": (["--amplitude", "inf"], "amplitude"),
    "zero light": (["--light", "0,0,0"], "zero length"),
    "missing preset": (["--preset", "/nonexistent.toml"], "preset"),
    "unreadable preset": (["--preset", "{badtoml}"], "preset"),
    "unknown renorm": (["--renorm", "magic"], "renormalization"),
    "emboss error map": (["--technique", "emboss", "--error-map"], "no error map"),
    "frequency of an image": (["--height", "brick", "--k", "3"], "has none"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_is_one_line_exit_2_and_no_file(case, tmp_path, capsys):
    args, needle = BAD[case]
    corrupt = tmp_path / "corrupt.png"
    corrupt.write_bytes(b"\x89PNG\r\n\x1a\n not really a png")
    nan_tif = tmp_path / "nan.tif"
    from skimage import io

    a = np.ones((8, 8), np.float32)
    a[3, 3] = np.nan
    io.imsave(str(nan_tif), a, check_contrast=False)
    bad_toml = tmp_path / "bad.toml"
    bad_toml.write_text("surface = [unclosed\n")
    args = [x.format(corrupt=corrupt, nan=nan_tif, badtoml=bad_toml) for x in args]
    out = tmp_path / "out.png"
    size = [] if case.startswith("size") else ["--size", "32"]
    assert run_cli(["render", *size, *args, "-o", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "Traceback" not in err[0] and needle.lower() in err[0].lower(), err
    assert not out.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bad.toml", "corrupt.png", "nan.tif"]  # nothing half-written


def run_cli(argv) -> int:
    """Exit status of the CLI, whether it returns or argparse exits."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def test_output_folder_that_cannot_be_created_is_exit_2(tmp_path, capsys):
    (tmp_path / "file").write_text("not a folder")
    assert main(["render", "--size", "16", "-o", str(tmp_path / "file" / "dir" / "x.png")]) == 2
    assert "cannot create output folder" in capsys.readouterr().err
