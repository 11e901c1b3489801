"""Issue 12: every bad input clean, no output touched on failure, interruptions leave nothing, huge values finite.

Through the command line, each bad or extreme input is one line on stderr with exit
status 2 and no traceback, writes nothing and leaves an existing output untouched.
The module runs with RuntimeWarnings as errors (``pytestmark``), so a numpy warning
on any of these paths fails the test; the subprocess runs pass ``-W
error::RuntimeWarning`` to Python for the same reason.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from explorer import limits
from explorer.cli import main
from explorer.interrupts import Terminated, deferred_interrupts, terminate_as_interrupt
from explorer.scene import Scene

pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")

OLD = b"an existing output, which a failed command must leave as it is"


def run_cli(argv) -> int:
    """Exit status of the CLI, whether it returns or argparse exits."""
    try:
        return main(argv)
    except SystemExit as exc:
        return exc.code


def one_error_line(capsys, needle: str) -> str:
    """The single stderr line of a failed command, checked for ``needle`` and for no traceback."""
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith("bump-explorer: error:") and "Traceback" not in err[0], err
    assert needle.lower() in err[0].lower(), err
    return err[0]


def test_runtime_warnings_are_errors_in_this_module():
    """The warnings-as-errors setting is in force here (else every 'no warning' below would be vacuous)."""
    with pytest.raises(RuntimeWarning):
        np.float64(1e308) * np.float64(10.0)


# ------------------------------------------------------------------ no pixel covered


@pytest.mark.parametrize("args", [["--tessellation", "1x1", "--size", "8"],
                                  ["--size", "100000x1", "--tessellation", "4x2"]])
def test_no_covered_pixel_is_a_valid_image_with_a_summary_that_says_so(args, tmp_path, capsys):
    out = tmp_path / "existing.png"
    out.write_bytes(OLD)
    assert run_cli(["render", *args, "-o", str(out)]) == 0
    captured = capsys.readouterr()
    assert captured.err == ""
    lines = captured.out.strip().splitlines()
    assert len(lines) == 1 and "no pixel covered" in lines[0] and "error mean" not in lines[0]
    img = np.asarray(Image.open(out))  # replaced by a real PNG of the background, not a NaN image
    assert img.ndim == 3 and img.shape[2] == 3 and (img == img[0, 0]).all()  # one flat background colour


def test_a_boolean_preset_size_is_refused_not_read_as_1x1(tmp_path, capsys):
    preset = tmp_path / "p.toml"
    preset.write_text("tessellation = true\nsize = 8\n")
    out = tmp_path / "out.png"
    out.write_bytes(OLD)
    assert run_cli(["render", "--preset", str(preset), "-o", str(out)]) == 2
    one_error_line(capsys, "preset setting tessellation must be an integer or [W, H], got true")
    assert out.read_bytes() == OLD


def test_a_non_finite_preset_number_is_refused(tmp_path, capsys):
    preset = tmp_path / "p.toml"
    preset.write_text("elevation = inf\n")
    assert run_cli(["render", "--preset", str(preset), "--size", "8", "-o", str(tmp_path / "o.png")]) == 2
    one_error_line(capsys, "elevation must be a finite number")
    assert not (tmp_path / "o.png").exists()


# ------------------------------------------------------------------ outputs: all checked first, all or none written


def _extra_output_cases(tmp_path):
    (tmp_path / "DIR.npz").mkdir()
    (tmp_path / "DIR.obj").mkdir()
    (tmp_path / "d.mtl").mkdir()
    return {
        "buffers path is a folder": (["--save-buffers", str(tmp_path / "DIR.npz")], "is a folder"),
        "mesh path is a folder": (["--export-mesh", str(tmp_path / "DIR.obj")], "is a folder"),
        "mesh companion is a folder": (["--export-mesh", str(tmp_path / "d.obj")], "d.mtl' is a folder"),
        "buffers in /proc": (["--save-buffers", "/proc/b.npz"], "cannot write buffer file"),
        "mesh in /proc": (["--export-mesh", "/proc/m.obj"], "cannot write mesh file"),
        "one file named twice": (["--export-normal-map", "{out}"], "named twice"),
    }


@pytest.mark.parametrize("case", ["buffers path is a folder", "mesh path is a folder", "mesh companion is a folder",
                                  "buffers in /proc", "mesh in /proc", "one file named twice"])
@pytest.mark.parametrize("existing", [False, True], ids=["new", "existing"])
def test_a_bad_second_output_writes_no_output_at_all(case, existing, tmp_path, capsys):
    args, needle = _extra_output_cases(tmp_path)[case]
    out = tmp_path / "new.png"
    if existing:
        out.write_bytes(OLD)
    before = sorted(p.name for p in tmp_path.iterdir())
    args = [a.format(out=out) for a in args]
    assert run_cli(["render", "--size", "8", "-o", str(out), *args]) == 2
    one_error_line(capsys, needle)
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing new, no temporary file left
    if existing:
        assert out.read_bytes() == OLD


def test_a_failure_while_writing_leaves_every_output_as_it_was(tmp_path, capsys, monkeypatch):
    """The third file cannot be staged: the first two targets are untouched and no temporary file is left."""
    import explorer.outputs as outputs

    out, buf, nmap = tmp_path / "a.png", tmp_path / "b.npz", tmp_path / "n.png"
    out.write_bytes(OLD)
    real, calls = outputs.tempfile.mkstemp, []

    def flaky(*a, **k):
        calls.append(k.get("dir"))
        if len(calls) == 3:
            raise OSError(28, "No space left on device")
        return real(*a, **k)

    monkeypatch.setattr(outputs.tempfile, "mkstemp", flaky)
    assert run_cli(["render", "--size", "8", "--map-size", "8", "-o", str(out), "--save-buffers", str(buf),
                    "--export-normal-map", str(nmap)]) == 2
    one_error_line(capsys, "No space left on device")
    assert len(calls) == 3
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.png"] and out.read_bytes() == OLD


def test_mesh_export_writes_its_companion_beside_it_and_names_every_file(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sub = tmp_path / "sub"
    sub.mkdir()
    assert run_cli(["render", "--size", "8", "-o", "sub/img.png", "--export-mesh", "sub/d.obj"]) == 0
    line = capsys.readouterr().out.strip()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["sub"]  # nothing in the current folder
    assert sorted(p.name for p in sub.iterdir()) == ["d.mtl", "d.obj", "img.png"]
    for name in ("sub/img.png", "sub/d.obj", "sub/d.mtl"):
        assert name in line, line
    obj = (sub / "d.obj").read_text()
    assert "mtllib d.mtl" in obj and "\nvt " in obj and "\nf " in obj
    assert "map_" not in (sub / "d.mtl").read_text()  # no texture image is referenced (none is written)


def test_ply_export_is_one_file(tmp_path, capsys):
    assert run_cli(["render", "--size", "8", "-o", str(tmp_path / "i.png"), "--export-mesh", str(tmp_path / "m.ply")]) == 0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["i.png", "m.ply"]
    assert "m.ply" in capsys.readouterr().out


# ------------------------------------------------------------------ window sizes: one parser


@pytest.mark.parametrize("argv", [["lesson", "show", "emboss", "--window", "100000x100000", "--screenshot", "{s}"],
                                  ["explore", "--window-size", "100000x100000", "--screenshot", "{s}"],
                                  ["bench", "app", "--window-size", "100000x100000"],
                                  ["lesson", "show", "emboss", "--window", "10x10", "--screenshot", "{s}"]])
def test_every_window_size_is_bounded_by_the_one_parser(argv, tmp_path, capsys):
    shot = tmp_path / "s.png"
    assert run_cli([a.format(s=shot) for a in argv]) == 2
    one_error_line(capsys, "window size must be between 200x150 and 8192x8192")
    assert not shot.exists()


def test_the_three_window_options_share_one_parser():
    from explorer.cli import build_parser
    from explorer.options import window_size

    parser = build_parser()
    found = []

    def walk(p):
        for action in p._actions:
            if action.dest in ("window", "window_size"):
                found.append(action.type)
            for sub in getattr(action, "choices", None) or {}:
                if isinstance(action.choices, dict):
                    walk(action.choices[sub])

    walk(parser)
    assert len(found) == 3 and all(t is window_size for t in found)


def test_bench_app_refuses_a_negative_msaa(capsys):
    assert run_cli(["bench", "app", "--msaa", "-1"]) == 2
    one_error_line(capsys, "--msaa")


# ------------------------------------------------------------------ numbers: refused up front, one line, no warning


@pytest.mark.parametrize("args, needle", [
    (["--elevation", "inf"], "light elevation must be finite"),
    (["--azimuth=-inf"], "light azimuth must be finite"),
    (["--amplitude", "1e308"], "beyond the supported displacement"),
    (["--amplitude", "1e308", "--error-map"], "beyond the supported displacement"),
    (["--amplitude=-1e308"], "beyond the supported displacement"),
    (["--float32", "--amplitude", "3000"], "in float32"),
    (["--technique", "emboss", "--emboss-shift", "1e308"], "emboss shift must be in"),
    (["--eye", "3,0,0", "--up", "0,0,0"], "up vector has zero length"),
    (["--eye", "3,0,0", "--up", "1,0,0"], "parallel"),
    (["--eye=-1e308,0,0", "--target", "1e308,0,0"], "too far apart"),
])
def test_extreme_numbers_are_one_line_and_exit_2(args, needle, tmp_path, capsys):
    out = tmp_path / "o.png"
    out.write_bytes(OLD)
    assert run_cli(["render", "--size", "8", "-o", str(out), *args]) == 2
    one_error_line(capsys, needle)
    assert out.read_bytes() == OLD


@pytest.mark.parametrize("args", [["--amplitude", "1e6"], ["--float32", "--amplitude", "1000"],
                                  ["--technique", "emboss", "--emboss-shift", "1e6"], ["--eye", "1e200,1e200,1e200"],
                                  ["--light", "1e308,1e308,1e308"], ["--up", "1e308,1e308,0", "--eye", "3,0,0"]])
def test_extremes_inside_the_range_render_without_a_warning(args, tmp_path, capsys):
    out = tmp_path / "o.png"
    assert run_cli(["render", "--size", "8", "-o", str(out), *args]) == 0
    assert capsys.readouterr().err == ""
    assert np.asarray(Image.open(out)).shape == (8, 8, 3)


def _tiff(path, values):
    import tifffile

    tifffile.imwrite(str(path), np.asarray(values, dtype=np.float32))
    return path


def test_a_height_image_beyond_the_height_bound_is_refused(tmp_path, capsys):
    tif = _tiff(tmp_path / "huge.tif", np.random.default_rng(1).uniform(0, 1e38, (16, 16)))
    out = tmp_path / "o.png"
    assert run_cli(["render", "--size", "8", "--height", str(tif), "-o", str(out)]) == 2
    one_error_line(capsys, "huge.tif has heights up to")
    assert not out.exists()


def test_a_height_image_is_checked_with_its_real_maximum(tmp_path, capsys):
    """|B| up to 1e5 is a supported height; a times its real max |B| must stay in the range."""
    tif = _tiff(tmp_path / "tall.tif", np.random.default_rng(2).uniform(0, 1e5, (16, 16)))
    base = ["render", "--size", "8", "-o", str(tmp_path / "o.png")]
    assert run_cli([*base, "--height", str(tif)]) == 0  # default a = 0.012: a B = 1.2e3
    assert capsys.readouterr().err == ""
    assert run_cli([*base, "--height", str(tif), "--amplitude", "1e3"]) == 2  # 1e8 > 6.7e7
    one_error_line(capsys, "tall.tif")
    assert run_cli([*base, "--height", str(tif), "--float32", "--amplitude", "0.1"]) == 2  # 1e4 > 2.9e3
    one_error_line(capsys, "in float32")
    assert run_cli([*base, "--float32", "--amplitude", "0.1"]) == 0  # the same a on an 8-bit image is fine
    assert capsys.readouterr().err == ""


# ------------------------------------------------------------------ the limits module


def test_the_supported_displacement_scales_with_surface_size_and_precision():
    assert limits.max_displacement(1.0) == pytest.approx(1 / np.sqrt(np.finfo(np.float64).eps))
    assert limits.max_displacement(2.0, float32=True) == pytest.approx(2 / np.sqrt(np.finfo(np.float32).eps))
    limits.check_displacement(6e7, 1.0, 1.0)
    with pytest.raises(ValueError, match="supported displacement"):
        limits.check_displacement(7e7, 1.0, 1.0)
    with pytest.raises(ValueError, match="float32"):
        limits.check_displacement(3e3, 1.0, 1.0, float32=True)
    with pytest.raises(ValueError, match="supported displacement"):
        limits.check_displacement(1e308, 1e300, 1.0)  # the product overflows: still one clear refusal


def test_scene_refuses_displacement_beyond_the_range_and_keeps_the_sweep_extremes():
    Scene(amplitude=1e6)  # the stability sweep's largest amplitude stays supported
    Scene(amplitude=-1e6, surface="torus")
    Scene(amplitude=1e3, float32=True)
    with pytest.raises(ValueError, match="supported displacement"):
        Scene(amplitude=1e308)
    with pytest.raises(ValueError, match="float32"):
        Scene(amplitude=1e4, float32=True)
    with pytest.raises(ValueError, match="emboss shift"):
        Scene(emboss_shift=1e308)


def test_check_bump_refuses_the_issue_heights_called_from_python():
    """The two direct-call cases of the issue, as check_bump sees their samples.

    ImageHeight([[1e300], [0]]) at v = 0.5 samples B = 5e299 and Bv = -1e300 (float64);
    Constant(1e300) at float32 (u, v) fills B with inf (1e300 does not fit a float32).
    """
    with pytest.raises(ValueError, match="would overflow"):
        limits.check_bump(8e-4, np.array([5e299]), np.array([0.0]), np.array([-1e300]))
    f32 = np.zeros(1, np.float32)
    with pytest.raises(ValueError, match="not finite in float32"):
        limits.check_bump(0.01, np.full(1, np.inf, np.float32), f32, f32)
    limits.check_bump(0.01, np.full(3, 0.5), np.zeros(3), np.ones(3))  # ordinary heights pass
    # the stability sweep's glyph extreme: a = 1e6 on waves k = 4096 in float32 stays callable
    limits.check_bump(1e6, np.ones(3, np.float32), np.full(3, 2.6e4, np.float32), np.zeros(3, np.float32))


def test_check_heights_bounds_values():
    assert limits.check_heights(np.array([[0.0, -3.0]])) == 3.0
    with pytest.raises(ValueError, match="supported range"):
        limits.check_heights(np.array([[2e6]]))
    with pytest.raises(ValueError, match="NaN or infinite"):
        limits.check_heights(np.array([[np.inf]]))


# ------------------------------------------------------------------ interrupts


def test_a_signal_inside_deferred_interrupts_waits_for_the_block_to_finish():
    finished = []
    with pytest.raises(KeyboardInterrupt):
        with deferred_interrupts():
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # the handler has run by now: it only recorded the signal
            finished.append("frame")
    assert finished == ["frame"]
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler  # handlers restored


def test_sigterm_raises_terminated_so_cleanup_runs():
    cleaned = []
    with pytest.raises(Terminated):
        with terminate_as_interrupt():
            try:
                os.kill(os.getpid(), signal.SIGTERM)
                time.sleep(1)
            finally:
                cleaned.append(True)
    assert cleaned == [True] and signal.getsignal(signal.SIGTERM) == signal.SIG_DFL


def test_sigterm_inside_a_deferred_block_under_terminate_as_interrupt():
    done = []
    with pytest.raises(Terminated):
        with terminate_as_interrupt(), deferred_interrupts():
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)
            done.append(1)
    assert done == [1]


def _start_lesson_run(out: Path) -> subprocess.Popen:
    env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow", MPLBACKEND="Agg")
    return subprocess.Popen([sys.executable, "-W", "error::RuntimeWarning", "-m", "explorer.cli", "lesson", "run", "all",
                             "--out", str(out), "--size", "320x180"], stderr=subprocess.PIPE, stdout=subprocess.PIPE,
                            text=True, env=env)


@pytest.mark.parametrize("sig, status", [(signal.SIGTERM, 143), (signal.SIGINT, 130)], ids=["SIGTERM", "SIGINT"])
def test_an_interrupted_lesson_run_leaves_nothing_behind(sig, status, tmp_path):
    out = tmp_path / "slides"
    out.mkdir()
    proc = _start_lesson_run(out)
    try:
        first = proc.stderr.readline()  # the progress line of the first lesson: snapshots are being rendered
        assert first.startswith("["), first
        assert any(out.glob(".lessons-*/*/*.png")), "the run should have partial snapshots in its temporary folder"
        proc.send_signal(sig)
        rest = proc.communicate(timeout=120)[1]
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == status, rest
    assert "Traceback" not in rest and "Warning" not in rest, rest
    assert list(out.iterdir()) == [], "an interrupted run must leave no screenshot, index or temporary folder"


@pytest.mark.parametrize("argv", [["explore", "--screenshot", "{s}", "--window-size", "480x260", "--size", "32"],
                                  ["lesson", "show", "emboss", "--step", "2", "--screenshot", "{s}", "--window", "480x300"]],
                         ids=["explore", "lesson show"])
def test_ctrl_c_during_an_off_screen_frame_lets_it_finish_then_writes_nothing(argv, tmp_path, monkeypatch):
    from explorer.app.window import Explorer

    real, frames = Explorer.screenshot, []

    def interrupted(self, path=None):
        os.kill(os.getpid(), signal.SIGINT)  # Ctrl-C arrives while VTK renders the frame
        time.sleep(0.05)
        image = real(self, path)
        frames.append(image.shape)  # reached: the interrupt waited for the frame
        return image

    monkeypatch.setattr(Explorer, "screenshot", interrupted)
    shot = tmp_path / "s.png"
    assert run_cli([a.format(s=shot) for a in argv]) == 130
    assert len(frames) == 1 and list(tmp_path.iterdir()) == []


def test_displaced_tessellation_refuses_heights_that_would_overflow():
    """tessellate_displaced, called with its own height field: one clear refusal, no inf in the mesh."""
    from explorer.render.mesh import tessellate_displaced
    from explorer.surfaces import make_surface

    class Huge:
        def height(self, uv):
            return np.full(np.shape(uv)[:-1], 1e300)

        def gradient(self, uv):
            return np.zeros(np.shape(uv)[:-1]), np.zeros(np.shape(uv)[:-1])

    with pytest.raises(ValueError, match="would overflow"):
        tessellate_displaced(make_surface("sphere"), Huge(), 8e-4, 8, 4)
