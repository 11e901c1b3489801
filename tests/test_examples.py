"""Every example of the README and of every ``--help`` runs as written, from an empty folder.

The examples are extracted, not copied: each ``bump-explorer ...`` line of the README's
code blocks and of the ``Examples::`` of ``bump-explorer CMD --help``. Each runs in a fresh
empty temporary folder, in a subprocess, with no display, and must exit 0 and write the
files it names (``-o``, ``--screenshot``, ``--out``, ``--save-buffers``, ...).

Substitutions, so the file runs in CI time: ``lesson run`` examples get ``--size 320``
(in place of their size, or added), so ``lesson run all`` renders 320x180 slides. Skipped,
with the reason: ``lesson show`` without ``--screenshot`` (it opens a window: it needs a
display) and the README's install lines (``python3 -m venv ...``: CI runs them itself).
``bump-explorer`` and ``bump-explorer explore ...`` without ``--screenshot`` run: with no
display they render the window off screen to ``bump-explorer.png``, which is checked.
"""

from __future__ import annotations

import contextlib
import io
import os
import re
import shlex
import subprocess
import sys
from pathlib import Path

import pytest

from explorer.cli import COMMANDS, main

ROOT = Path(__file__).resolve().parent.parent
OUTPUT_OPTIONS = ("-o", "--output", "--screenshot", "--save-buffers", "--export-mesh", "--export-normal-map", "--out")


def readme_examples() -> list[str]:
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```[a-z]*\n(.*?)```", text, flags=re.S)
    return [line.strip() for b in blocks for line in b.splitlines() if line.strip().startswith("bump-explorer")]


def help_examples() -> list[str]:
    out = []
    for name in COMMANDS:
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf), pytest.raises(SystemExit):
            main([name, "--help"])
        out += [line.strip() for line in buf.getvalue().splitlines() if line.strip().startswith("bump-explorer")]
    return out


def _cases():
    seen, cases = set(), []
    for where, lines in (("README", readme_examples()), ("--help", help_examples())):
        for line in lines:
            argv = shlex.split(line, comments=True)
            key = tuple(argv)
            if key in seen:
                continue
            seen.add(key)
            cases.append(pytest.param(argv, id=f"{where}: {' '.join(argv[1:]) or '(no arguments)'}"[:90]))
    return cases


def _prepare(argv: list[str]) -> list[str]:
    """The example's arguments with the stated substitutions; skips the ones that need a display."""
    args = argv[1:]
    if args[:2] == ["lesson", "show"] and "--screenshot" not in args:
        pytest.skip("lesson show without --screenshot opens a window: needs a display")
    if args[:2] == ["lesson", "run"]:
        if "--size" in args:
            args[args.index("--size") + 1] = "320"
        else:
            args += ["--size", "320"]
        args += ["--quiet"]
    return args


def _expected_files(args: list[str]) -> list[str]:
    files = [args[i + 1] for i, a in enumerate(args[:-1]) if a in OUTPUT_OPTIONS]
    if args[:1] == ["render"] and not any(a in ("-o", "--output") for a in args):
        files.append("bump.png")
    if (not args or args[0] == "explore") and "--screenshot" not in args:
        files.append("bump-explorer.png")  # no display: the window is rendered off screen
    return files


def test_the_examples_are_found():
    lines = readme_examples() + help_examples()
    assert len(lines) >= 20
    assert any("--mesh pebble" in line for line in lines) and any("--preset classroom" in line for line in lines)
    assert any("--deck" in line for line in lines)


@pytest.mark.parametrize("argv", _cases())
def test_example_runs_from_an_empty_folder(argv, tmp_path):
    args = _prepare(argv)
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env["VTK_DEFAULT_OPENGL_WINDOW"] = "vtkEGLRenderWindow"
    r = subprocess.run([sys.executable, "-m", "explorer.cli", *args], cwd=tmp_path, env=env, capture_output=True,
                       text=True, timeout=600)
    assert r.returncode == 0, f"{' '.join(argv)}\n{r.stderr}"
    for f in _expected_files(args):
        assert (tmp_path / f).exists(), f"{' '.join(argv)} did not write {f}"
