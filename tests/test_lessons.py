"""The scripted lessons: every lesson renders at a small size, deterministically, against stored references.

* Every lesson of ``lessons/`` runs at CI size (320 x 180); all its snapshots are
  well-formed pictures.
* Determinism: a second run of ``bump-explorer lesson run all`` in another process
  writes byte-identical PNGs for every snapshot (those marked ``measured`` show
  timings and are only required to keep their size).
* References: each lesson's key snapshot is compared with
  ``tests/reference/lessons/<name>.png``. Tolerance: mean absolute difference at most
  1.0 (of 255) and at most 0.5 % of the values off by more than 32, which absorbs
  anti-aliasing changes of another FreeType or Mesa version but not a changed picture.
  A missing reference fails; only ``pytest --update-references`` rewrites them.
* Bad input (unknown lesson, missing or unwritable output folder) is one line on
  stderr and exit status 2, with nothing written.
"""

from __future__ import annotations

import io
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from _core_util import assert_no_vtk_after
from explorer.cli import main
from explorer.lesson import Lesson, Stepper, cpu, discover, render_lesson
from explorer.lesson.base import plain_formula
from explorer.lesson.runner import run_lessons
from explorer.lesson.views import Views
from explorer.options import UsageError

CI_SIZE = (320, 180)  # too small for the slides' text: what is cut or shrunk to fit there is not checked here
pytestmark = [pytest.mark.filterwarnings("ignore::explorer.lesson.draw.TextClipped"),
              pytest.mark.filterwarnings("ignore::explorer.lesson.draw.TextShrunk")]
REFERENCES = Path(__file__).parent / "reference" / "lessons"
MEAN_TOL = 1.0  # mean |difference|, in 1/255
OUTLIER_LEVEL, OUTLIER_SHARE = 32, 0.005

LESSON_NAMES = ["bumps", "parametrization", "original-normal", "displacement", "new-normal", "representations",
                "rotation", "dot3", "emboss", "choosing", "filtering"]


@pytest.fixture(scope="session")
def rendered():
    """Every snapshot of every lesson at CI size, rendered once in this process: {name: [(step, image)]}."""
    views = Views()
    return {cls.name: render_lesson(cls, CI_SIZE, views) for cls in discover()}


@pytest.fixture(scope="session")
def cli_run(tmp_path_factory):
    """``bump-explorer lesson run all --size 320x180`` in a separate process: (output folder, stderr)."""
    out = tmp_path_factory.mktemp("lessons")
    env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow")
    r = subprocess.run([sys.executable, "-W", "error::RuntimeWarning", "-m", "explorer.cli", "lesson", "run", "all",
                        "--out", str(out), "--size", "320x180"], capture_output=True, text=True, env=env, timeout=600)
    assert r.returncode == 0, r.stderr
    return out, r.stderr


def png_bytes(image) -> bytes:
    from explorer.render.image import write_png

    import tempfile

    with tempfile.TemporaryDirectory() as d:
        p = write_png(Path(d) / "x.png", image)
        return p.read_bytes()


def read_png(path) -> np.ndarray:
    from PIL import Image

    return np.asarray(Image.open(path).convert("RGB"))


# ------------------------------------------------------------------ discovery and structure


def test_every_idea_of_the_lecture_has_a_lesson_in_order():
    classes = discover()
    assert [c.name for c in classes] == LESSON_NAMES
    assert [c.number for c in classes] == list(range(1, 12))
    for c in classes:
        assert c.title and c.slide, c.name
        steps = c().steps()
        assert len(steps) >= 3, c.name
        assert sum(s.key for s in steps) == 1, c.name
        assert len({s.name for s in steps}) == len(steps), c.name
        assert all(s.caption for s in steps), c.name


def test_pitfall_lessons_show_the_mistake_next_to_the_right_picture():
    """Unit-N + D, no renormalization, the wrong green channel and emboss with the light overhead."""
    wanted = {"new-normal": {"mistake": True}, "dot3": {"renorm": "none"}, "representations": {"green": "directx"},
              "emboss": {"elevation": 90}, "filtering": {"samples": 1}}
    for cls in discover():
        if cls.name not in wanted:
            continue
        pairs = [s for s in cls().steps() if {"wrong", "right"} <= {p.verdict for p in s.panels}]
        assert pairs, f"{cls.name} shows no wrong/right pair"
        (field_, value), = wanted[cls.name].items()
        wrongs = [p for s in pairs for p in s.panels if p.verdict == "wrong"]
        if field_ == "elevation":
            assert any(p.scene.light.vector[2] > 0.999 and p.scene.technique == "emboss" for p in wrongs)
        else:
            assert any(getattr(p.scene, field_) == value for p in wrongs), cls.name


def test_lesson_api_rejects_bad_snapshots():
    class Bad(Lesson):
        name = "bad"

        def story(self):
            self.snap("one", cpu(), caption="x")
            self.snap("one", cpu(), caption="y")

    with pytest.raises(ValueError, match="two snapshots"):
        Bad().steps()

    class Slug(Lesson):
        name = "slug"

        def story(self):
            self.snap("Not A Slug", caption="x")

    with pytest.raises(ValueError, match="lower-case"):
        Slug().steps()


def test_the_lesson_framework_and_stories_import_no_vtk():
    assert_no_vtk_after("from explorer.lesson import discover\n[c().steps() for c in discover()]\n")


def test_choosing_reads_the_benchmark_table(tmp_path):
    mod = sys.modules[next(c for c in discover() if c.name == "choosing").__module__]
    cols = "group,surface,height,amp_rel,technique,full_ms,reshade_ms,err_mean_deg,err_p99_deg"
    rows = [f"scenes,sphere,brick,{a},{t},10,{1 + i},{0.01 * (i + 1)},0.1"
            for a in (0.001, 0.01, 0.1) for i, t in enumerate(("none", "blinn", "emboss"))]
    rows += ["renorm,sphere,waves,0.01,normal-map,1,1,1,1", "scenes,torus,brick,0.01,blinn,1,1,1,1"]
    path = tmp_path / "trade.csv"
    path.write_text("\n".join([cols, *rows]) + "\n")
    data = mod.from_benchmark(path)
    assert list(data) == ["none", "blinn", "emboss"] and data["blinn"][1:3] == (2.0, 0.02)
    assert mod.from_benchmark(tmp_path / "missing.csv") is None


def test_plain_formula_reads_as_text():
    assert plain_formula(r"$N' = O_u \times O_v + D$") == "N' = Ou × Ov + D"
    assert plain_formula(r"$\Vert O_u \times O_v \Vert = 2\pi^2 r^2$") == "‖Ou × Ov‖ = 2π² r²"
    assert plain_formula(r"$n = \frac{N}{\Vert N \Vert}$") == "n = N/(‖N‖)"
    assert plain_formula("") == ""


# ------------------------------------------------------------------ rendering


@pytest.mark.parametrize("name", LESSON_NAMES)
def test_lesson_renders_at_ci_size(rendered, name):
    shots = rendered[name]
    assert shots
    for step, image in shots:
        assert image.shape == (CI_SIZE[1], CI_SIZE[0], 3) and image.dtype == np.uint8, step.name
        assert image.std() > 10, f"{name}/{step.name} is nearly blank"
        # The panel area (below the title bar, above the formula) is not empty.
        body = image[12:120]
        assert np.abs(body.astype(int) - body.mean((0, 1))).max() > 40, f"{name}/{step.name} has an empty body"


def test_a_second_run_in_another_process_gives_identical_bytes(rendered, cli_run):
    out, _ = cli_run
    checked = 0
    for cls in discover():
        for i, (step, image) in enumerate(rendered[cls.name], 1):
            path = out / cls.slug() / f"{i:02d}-{step.name}.png"
            assert path.is_file(), path
            if step.measured:  # timings differ from run to run; the layout does not
                assert read_png(path).shape == image.shape
                continue
            assert path.read_bytes() == png_bytes(image), f"{cls.name}/{step.name} differs between runs"
            checked += 1
    assert checked >= 30


@pytest.mark.parametrize("name", LESSON_NAMES)
def test_key_snapshot_matches_its_reference(rendered, name, match_reference):
    step, image = next((s, im) for s, im in rendered[name] if s.key)
    assert not step.measured
    match_reference(image, REFERENCES / f"{name}.png", mean_tol=MEAN_TOL, outlier_level=OUTLIER_LEVEL,
                    outlier_share=OUTLIER_SHARE)


# ------------------------------------------------------------------ the command


def test_run_writes_an_index_with_every_screenshot_and_a_progress_bar(cli_run):
    out, stderr = cli_run
    index = (out / "index.md").read_text()
    pngs = sorted(out.glob("*/*.png"))
    assert len(pngs) == sum(len(c().steps()) for c in discover())
    for p in pngs:
        assert f"]({p.parent.name}/{p.name})" in index
    assert "The classic mistake" in index  # captions are in the index
    assert "[####" in stderr and "rendered" in stderr
    assert not list(out.glob(".lessons-*")), "temporary folder left behind"
    assert all((p.stat().st_mode & 0o044) == 0o044 for p in pngs), "screenshots should be readable by others"


def test_html_index(tmp_path):
    shots = run_lessons(discover()[:1], tmp_path, size=CI_SIZE, index="html", progress=False)
    html = (tmp_path / "index.html").read_text()
    assert html.startswith("<!doctype html>") and html.count("<img ") == len(shots)


def test_list_prints_the_lessons(capsys):
    assert main(["lesson", "list"]) == 0
    out = capsys.readouterr().out.splitlines()
    assert len(out) == 11 and out[0].split()[:2] == ["1", "bumps"] and "emboss" in out[8] and "filtering" in out[10]


def run_cli(argv):
    err = io.StringIO()
    old, sys.stderr = sys.stderr, err
    try:
        code = main(argv)
    finally:
        sys.stderr = old
    return code, err.getvalue()


def test_unknown_lesson_is_one_line_and_status_2(tmp_path):
    code, err = run_cli(["lesson", "run", "no-such-lesson", "--out", str(tmp_path)])
    assert code == 2 and err.count("\n") == 1 and "unknown lesson 'no-such-lesson'" in err
    assert list(tmp_path.iterdir()) == []


def test_output_folder_that_cannot_be_created_is_one_line_and_status_2(tmp_path):
    (tmp_path / "file").write_text("not a folder")
    code, err = run_cli(["lesson", "run", "bumps", "--out", str(tmp_path / "file" / "nope")])
    assert code == 2 and err.count("\n") == 1 and "cannot create output folder" in err


def test_a_missing_output_folder_is_created_and_removed_again_on_failure(tmp_path, monkeypatch):
    import explorer.lesson.views as views

    def boom(*a, **k):
        raise UsageError("a snapshot failed")

    monkeypatch.setattr(views.Views, "render_step", boom)
    code, err = run_cli(["lesson", "run", "bumps", "--out", str(tmp_path / "new" / "slides")])
    assert code == 2 and "a snapshot failed" in err
    assert list(tmp_path.iterdir()) == []  # the folders it created are gone again


def test_unwritable_output_folder_is_one_line_and_status_2(tmp_path, monkeypatch):
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, mode, **kw: False if Path(p) == tmp_path else real(p, mode, **kw))
    code, err = run_cli(["lesson", "run", "bumps", "--out", str(tmp_path)])
    assert code == 2 and err.count("\n") == 1 and "not writable" in err
    assert list(tmp_path.iterdir()) == []


def test_a_failing_lesson_leaves_nothing_half_written(tmp_path, monkeypatch):
    lessons = tmp_path / "lessons"
    lessons.mkdir()
    (lessons / "l01_good.py").write_text(
        "from explorer.lesson import Lesson, cpu\n"
        "class Good(Lesson):\n    name = 'good'\n    title = 'good'\n"
        "    def story(self):\n        self.set(surface='plane', camera='top', height='waves')\n"
        "        self.snap('one', cpu(), caption='fine')\n")
    (lessons / "l02_broken.py").write_text(
        "from explorer.lesson import Lesson, picture\n"
        "def boom(w, h):\n    raise ValueError('this panel cannot be drawn')\n"
        "class Broken(Lesson):\n    name = 'broken'\n    title = 'broken'\n"
        "    def story(self):\n        self.snap('two', picture(boom), caption='never')\n")
    monkeypatch.setenv("BUMP_EXPLORER_LESSONS", str(lessons))
    out = tmp_path / "out"
    out.mkdir()
    code, err = run_cli(["lesson", "run", "all", "--out", str(out), "--size", "320", "--quiet"])
    assert code == 2 and "this panel cannot be drawn" in err
    assert list(out.iterdir()) == [], "a failed run must not leave screenshots, an index or temporary files"


def test_output_path_that_is_a_file_is_a_usage_error(tmp_path):
    f = tmp_path / "file.png"
    f.write_bytes(b"x")
    code, err = run_cli(["lesson", "run", "bumps", "--out", str(f)])
    assert code == 2 and "is a file" in err


def test_bad_size_is_a_usage_error(tmp_path):
    with pytest.raises(UsageError, match="snapshot size"):
        run_lessons(discover()[:1], tmp_path, size=(20, 10), progress=False)


# ------------------------------------------------------------------ live in the app


def test_stepping_forward_and_back():
    st = Stepper("emboss")
    assert st.index == 0 and st.previous().name == st.steps[0].name
    names = [st.next().name for _ in range(len(st.steps) + 2)]
    assert names[-1] == st.steps[-1].name  # stays on the last step
    assert "Emboss" in st.caption() and f"{len(st.steps)}/{len(st.steps)}" in st.caption()


def test_live_lesson_in_the_app_follows_the_n_and_b_keys():
    from explorer.lesson.live import open_lesson

    ex, st = open_lesson("dot3", window_size=(900, 560), off_screen=True)
    try:
        assert ex.state.scene == st.steps[0].shown.scene and "1/3" in ex.state.caption
        for key, index in (("n", 1), ("n", 2), ("b", 1)):
            ex.interactor.SetKeySym(key)
            ex.interactor.InvokeEvent("KeyPressEvent")
            assert st.index == index
            assert ex.state.scene == st.steps[index].shown.scene and ex.state.probe == st.steps[index].probe
            assert f"{index + 1}/3 {st.steps[index].name}" in ex.state.caption
        assert not ex.errors
        img = ex.screenshot()
        assert img.shape == (560, 900, 3) and img.std() > 10
    finally:
        ex.close()


def test_show_writes_a_screenshot_of_a_step(tmp_path):
    out = tmp_path / "step.png"
    assert main(["lesson", "show", "emboss", "--step", "3", "--screenshot", str(out), "--window", "640x400"]) == 0
    assert read_png(out).shape == (400, 640, 3)
    code, err = run_cli(["lesson", "show", "emboss", "--step", "99", "--screenshot", str(out)])
    assert code == 2 and "steps 1..5" in err
