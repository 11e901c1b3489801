"""``bump-explorer`` / ``bump-explorer explore`` / ``bump-explorer bench app`` from the command line."""

import os
import subprocess
import sys

import numpy as np
import pytest

from explorer.cli import main

# The CLI tests run with RuntimeWarnings as errors, here and in the subprocesses (python -W, below) (issue 12).
pytestmark = pytest.mark.filterwarnings("error::RuntimeWarning")


def _run(args, cwd=None, env_drop=("DISPLAY", "WAYLAND_DISPLAY")):
    env = {k: v for k, v in os.environ.items() if k not in env_drop}
    return subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m", "explorer.cli", *args],
                          capture_output=True, text=True, env=env, timeout=300, cwd=cwd)


def test_no_display_renders_headless_and_says_so_in_one_line(tmp_path):
    """The main job without a display: the window off screen to bump-explorer.png, one line pointing to --screenshot."""
    from PIL import Image

    r = _run([], cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "bump-explorer explore --screenshot out.png" in lines[0] and "no display" in lines[0]
    assert r.stdout == ""
    img = np.asarray(Image.open(tmp_path / "bump-explorer.png"))
    assert img.ndim == 3 and img.shape[1] > img.shape[0] and img.std() > 10


def test_explore_without_display_also_renders_headless(tmp_path):
    r = _run(["explore", "--surface", "torus", "--size", "64"], cwd=tmp_path)
    assert r.returncode == 0 and "--screenshot" in r.stderr and len(r.stderr.strip().splitlines()) == 1
    assert (tmp_path / "bump-explorer.png").stat().st_size > 1000


def test_explore_screenshot_renders_the_window_at_the_chosen_size(tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "win.png"
    rc = main(["explore", "--screenshot", str(out), "--window-size", "480x260", "--size", "64",
               "--surface", "plane", "--error-map", "--field", "--texture", "height"])
    assert rc == 0
    img = np.asarray(Image.open(out))
    assert img.shape == (260, 480, 3) and img.std() > 10
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize("args, message", [
    (["--window-size", "12x5"], "window size"),
    (["--screenshot", "out.jpg"], ".png"),
    (["--screenshot", "/proc/no/such/dir/out.png"], "cannot create output folder"),
    (["--probe", "2,0"], "probe"),
    (["--mesh", "x.obj", "--screenshot", "x.png"], ""),
])
def test_explore_bad_input_is_one_line_and_status_2(args, message, capsys):
    try:
        rc = main(["explore", *args])
    except SystemExit as e:  # argparse's own errors
        rc = e.code
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err and message in err[-1]


def test_bench_app_prints_both_figures():
    r = _run(["bench", "app", "--window-size", "480x260", "--size", "64", "--repeats", "2"])
    assert r.returncode == 0, r.stderr
    out = r.stdout
    assert "VTK redraw, nothing changed" in out and "light azimuth slider" in out
    assert "anti-aliasing off (multi_samples=0)" in out and "never re-rasterizes" in out
    # each row's CPU side against VTK's drawing of the same step: a positive ratio, and the verdict on it
    row = next(line for line in out.splitlines() if line.strip().startswith("orbit step (3D drag) "))
    assert row.rstrip().endswith("x") and float(row.split()[-1].rstrip("x")) > 0
    assert "the CPU side of every step costing no more than VTK's drawing of it: " in out


@pytest.mark.parametrize("display", [None, ":1999"])
def test_force_window_without_a_display_is_one_line_and_status_2(tmp_path, display):
    """``explore --force-window`` where no X display answers (none set, or a dead one): one clear line on
    stderr, status 2, no VTK warning and no picture written."""
    env_drop = ("DISPLAY", "WAYLAND_DISPLAY") if display is None else ("WAYLAND_DISPLAY",)
    env = {k: v for k, v in os.environ.items() if k not in env_drop}
    env.pop("VTK_DEFAULT_OPENGL_WINDOW", None)
    if display is not None:
        env["DISPLAY"] = display
    r = subprocess.run([sys.executable, "-m", "explorer.cli", "explore", "--force-window"], capture_output=True,
                       text=True, env=env, timeout=120, cwd=tmp_path)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and len(lines) == 1, r.stderr
    assert "cannot open a window" in lines[0] and "WARN" not in r.stderr and not list(tmp_path.iterdir())


def test_one_window_size_option_for_explore_and_lesson_show(tmp_path):
    """``--window-size`` names the window's size in both commands; ``--window`` is kept as its alias."""
    from PIL import Image

    explore, show = ["explore", "--size", "64"], ["lesson", "show", "emboss"]
    for i, (cmd, flag) in enumerate([(explore, "--window-size"), (explore, "--window"), (show, "--window-size"),
                                     (show, "--window")]):
        out = tmp_path / f"w{i}.png"
        assert main([*cmd, "--screenshot", str(out), flag, "420x250"]) == 0
        assert np.asarray(Image.open(out)).shape == (250, 420, 3), (cmd, flag)
