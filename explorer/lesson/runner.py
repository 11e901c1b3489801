"""Finding lessons and rendering them headless to screenshots with an index.

Lessons live in the top-level ``lessons/`` folder next to the ``explorer`` package
(or the folder named by ``BUMP_EXPLORER_LESSONS``), one numbered file per lesson,
``lNN_name.py``, each defining one :class:`~explorer.lesson.base.Lesson` subclass.

:func:`run_lessons` renders into a temporary folder inside the output folder and
moves the files into place only when every snapshot has rendered, index last; on
any error or interrupt (Ctrl-C, and SIGTERM under
:func:`explorer.interrupts.terminate_as_interrupt`, as ``lesson run`` installs it) the
temporary folder is removed, so nothing is half-written.
"""

from __future__ import annotations

import html
import importlib.util
import os
import re
import shutil
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..interrupts import deferred_interrupts
from ..options import UsageError, check_folder
from ..outputs import make_folders, remove_folders
from .base import Lesson
from .draw import TextClipped, TextShrunk

ENV_FOLDER = "BUMP_EXPLORER_LESSONS"
_FILE = re.compile(r"^l(\d\d)_[a-z0-9_]+\.py$")
DEFAULT_WIDTH = 1280


def lessons_dir() -> Path:
    """The lessons folder: ``$BUMP_EXPLORER_LESSONS``, or the bundled ``lessons/`` (installed as ``explorer._lessons``)."""
    env = os.environ.get(ENV_FOLDER)
    if env:
        return Path(env)
    import importlib.resources

    return Path(str(importlib.resources.files("explorer._lessons")))


def _load_file(path: Path) -> type[Lesson]:
    mod_name = f"bump_explorer_lessons.{path.stem}"
    spec = importlib.util.spec_from_file_location(mod_name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[mod_name] = module
    try:
        spec.loader.exec_module(module)
    except Exception as exc:
        sys.modules.pop(mod_name, None)
        msg = f"lesson file {path.name} does not load: {type(exc).__name__}: {exc}"
        raise UsageError(msg.splitlines()[0]) from None
    found = [v for v in vars(module).values()
             if isinstance(v, type) and issubclass(v, Lesson) and v is not Lesson and v.__module__ == mod_name]
    if len(found) != 1:
        raise UsageError(f"lesson file {path.name} must define exactly one Lesson subclass, found {len(found)}")
    cls = found[0]
    cls.number = int(_FILE.match(path.name).group(1))
    if not cls.name or not re.match(r"^[a-z0-9][a-z0-9-]*$", cls.name):
        raise UsageError(f"lesson in {path.name} needs a name of lower-case letters, digits and dashes")
    return cls


def discover(folder: Path | None = None) -> list[type[Lesson]]:
    """Every lesson class, in the lecture's order (by file number)."""
    folder = Path(folder) if folder else lessons_dir()
    if not folder.is_dir():
        raise UsageError(f"lessons folder {str(folder)!r} does not exist (set {ENV_FOLDER})")
    classes = [_load_file(p) for p in sorted(folder.iterdir()) if _FILE.match(p.name)]
    names = [c.name for c in classes]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise UsageError(f"two lessons are named {dup[0]!r}")
    return classes


def find(name: str, classes: list[type[Lesson]] | None = None) -> type[Lesson]:
    """A lesson by name (``new-normal``), number (``5``, ``05``) or slug (``05-new-normal``)."""
    classes = discover() if classes is None else classes
    for c in classes:
        if name in (c.name, c.slug(), str(c.number), f"{c.number:02d}"):
            return c
    raise UsageError(f"unknown lesson {name!r}; choose one of {', '.join(c.name for c in classes)}, or all")


def select(names: list[str]) -> list[type[Lesson]]:
    classes = discover()
    if not names or names == ["all"] or "all" in names:
        return classes
    chosen = []
    for n in names:
        c = find(n, classes)
        if c not in chosen:
            chosen.append(c)
    return chosen


# ------------------------------------------------------------------ progress


class Progress:
    """A one-line progress bar on a stream (redrawn in place on a terminal, one line per lesson otherwise)."""

    def __init__(self, total: int, stream=None, enabled: bool = True):
        self.total, self.done = total, 0
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.perf_counter()
        self._last_lesson = None

    def update(self, lesson: str, step: str) -> None:
        self.done += 1
        if not self.enabled:
            return
        n = 28
        filled = int(n * self.done / max(self.total, 1))
        bar = "#" * filled + "-" * (n - filled)
        line = f"[{bar}] {self.done}/{self.total} {lesson}: {step}"
        if self.tty:
            self.stream.write("\r" + line[:100].ljust(100))
        elif lesson != self._last_lesson or self.done == self.total:
            self.stream.write(line + "\n")
        self._last_lesson = lesson
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            if self.tty:
                self.stream.write("\n")
            self.stream.write(f"rendered {self.done} snapshots in {time.perf_counter() - self.t0:.1f} s\n")
            self.stream.flush()


# ------------------------------------------------------------------ running


@dataclass(frozen=True)
class Shot:
    """A written screenshot: its lesson, step and path relative to the output folder."""

    lesson: type[Lesson]
    step: object
    index: int
    count: int
    relpath: str


def snapshot_size(size) -> tuple[int, int]:
    """(W, H) from None (1280 x 720), N (N x 9N/16) or (W, H)."""
    if size is None:
        size = DEFAULT_WIDTH
    if isinstance(size, (tuple, list)):
        w, h = (int(x) for x in size)
        if w == h:  # "--size N" parses as (N, N): keep 16:9
            h = int(round(w * 9 / 16))
    else:
        w = int(size)
        h = int(round(w * 9 / 16))
    if not (160 <= w <= 8192 and 90 <= h <= 8192):
        raise UsageError(f"snapshot size must be between 160x90 and 8192x8192, got {w}x{h}")
    return w, h


def render_lesson(cls: type[Lesson], size=None, views=None, only_key: bool = False):
    """Render one lesson's snapshots in memory: a list of (step, image) pairs (the key one only if asked)."""
    from .views import Views

    w, h = snapshot_size(size)
    views = views or Views()
    lesson = cls()
    steps = lesson.steps()
    out = []
    for i, step in enumerate(steps, 1):
        if only_key and not step.key:
            continue
        out.append((step, views.render_step(lesson, step, i, len(steps), w, h)))
    return out


def check_out_dir(out) -> Path:
    """The output folder, checked up front: existing and writable, or creatable (:func:`~explorer.options.check_folder`)."""
    return check_folder(out)


def run_lessons(classes: list[type[Lesson]], out, size=None, index: str = "md", progress: bool = True,
                stream=None, deck=()) -> list[Shot]:
    """Render ``classes`` into ``out/NN-name/KK-step.png`` and write ``out/index.md`` (or ``index.html``).

    ``deck`` names slide decks to write beside them (:mod:`explorer.lesson.deck`):
    ``"pdf"`` gives ``out/deck.pdf``, ``"html"`` gives ``out/deck.html``. A missing
    ``out`` is created (and removed again if the run fails).
    """
    from ..render.image import write_png
    from .deck import DECK_FORMATS, DECK_NAMES, html_deck, pdf_deck
    from .views import Views

    out = check_out_dir(out)
    if index not in ("md", "html"):
        raise UsageError(f"index format must be md or html, got {index!r}")
    deck = tuple(dict.fromkeys(deck))
    for fmt in deck:
        if fmt not in DECK_FORMATS:
            raise UsageError(f"deck format must be pdf or html, got {fmt!r}")
    w, h = snapshot_size(size)
    shots: list[Shot] = []
    tmp = None
    created: list[Path] = []
    done = False
    try:
        try:
            created = make_folders(out)  # a missing --out is created, and removed again if the run fails
            tmp = Path(tempfile.mkdtemp(prefix=".lessons-", dir=out))
        except OSError as exc:
            raise UsageError(f"output folder {str(out)!r} is not writable: {exc.strerror or exc}") from None
        # Each snapshot is one unit that an interrupt cannot cut in half (a snapshot takes at most
        # a second or two): Ctrl-C or SIGTERM lands between snapshots, never inside VTK, numba or an
        # image reader, and the finally below removes the temporary folder.
        with deferred_interrupts():
            lessons = [c() for c in classes]
            plans = [(lesson, lesson.steps()) for lesson in lessons]
        bar = Progress(sum(len(s) for _, s in plans), stream, progress)
        cut: list[str] = []
        views = Views()
        for lesson, steps in plans:
            folder = tmp / lesson.slug()
            folder.mkdir()
            for i, step in enumerate(steps, 1):
                with deferred_interrupts():
                    with warnings.catch_warnings(record=True) as caught:
                        warnings.simplefilter("always", TextClipped)
                        warnings.simplefilter("always", TextShrunk)
                        image = views.render_step(lesson, step, i, len(steps), w, h)
                    for c in caught:  # text cut or shrunk to fit: one line for the run, below; others as they were
                        if issubclass(c.category, (TextClipped, TextShrunk)):
                            cut.append(f"{lesson.slug()}/{step.name}")
                        else:
                            warnings.warn_explicit(c.message, c.category, c.filename, c.lineno)
                    if not np.all(np.isfinite(image)):  # pragma: no cover - uint8 is always finite
                        raise UsageError(f"lesson {lesson.name}: snapshot {step.name} is not finite")
                    rel = f"{lesson.slug()}/{i:02d}-{step.name}.png"
                    write_png(tmp / rel, image)
                    shots.append(Shot(type(lesson), step, i, len(steps), rel))
                bar.update(lesson.name, step.name)
        write_index = index_html if index == "html" else index_markdown
        text = write_index(shots, (w, h), views.vtk_source)
        (tmp / f"index.{index}").write_text(text, encoding="utf-8")
        for fmt in deck:
            with deferred_interrupts():
                data = pdf_deck(tmp, shots, (w, h)) if fmt == "pdf" else html_deck(shots, (w, h)).encode("utf-8")
            (tmp / DECK_NAMES[fmt]).write_bytes(data)
        # Commit: move every file into place, the index last; an interrupt waits until it is done.
        with deferred_interrupts():
            for lesson, _ in plans:
                (out / lesson.slug()).mkdir(exist_ok=True)
            for shot in shots:
                os.replace(tmp / shot.relpath, out / shot.relpath)
            for fmt in deck:
                os.replace(tmp / DECK_NAMES[fmt], out / DECK_NAMES[fmt])
            os.replace(tmp / f"index.{index}", out / f"index.{index}")
        bar.close()
        if cut:
            pages = list(dict.fromkeys(cut))
            named = ", ".join(pages[:6]) + (", ..." if len(pages) > 6 else "")
            print(f"note: at {w}x{h} text was cut or shrunk to fit on {len(pages)} page(s) (the lessons are "
                  f"checked at 640x360 and 1280x720): {named}", file=stream or sys.stderr)
        done = True
    finally:
        if tmp is not None:
            shutil.rmtree(tmp, ignore_errors=True)
        if not done:
            remove_folders(created)
    return shots


# ------------------------------------------------------------------ index


def index_markdown(shots: list[Shot], size, vtk_source=None) -> str:
    w, h = size
    lines = ["# bump-explorer lessons", "",
             f"Screenshots {w}x{h} rendered by `bump-explorer lesson run`"
             + (f"; VTK scene by the {vtk_source}" if vtk_source else "") + ".", ""]
    current = None
    for s in shots:
        if s.lesson is not current:
            current = s.lesson
            lines += [f"## {current.number}. {current.title}", "", f"*Slide: {current.slide}*", ""]
        lines += [f"### {s.index}. {s.step.name}", "", f"![{s.step.name}]({s.relpath})", "", s.step.caption, ""]
        if s.step.formula:
            lines += [f"Formula: {s.step.plain_formula}", ""]
        if s.step.measured:
            lines += ["(Measured timings: this picture changes from run to run.)", ""]
    return "\n".join(lines)


def index_html(shots: list[Shot], size, vtk_source=None) -> str:
    w, h = size
    e = html.escape
    parts = ["<!doctype html>", "<html><head><meta charset='utf-8'><title>bump-explorer lessons</title>",
             "<style>body{font-family:sans-serif;background:#14161b;color:#eee;max-width:1300px;margin:auto}"
             "img{max-width:100%}figure{margin:1em 0 2em}figcaption{color:#ccc}code{color:#fc6}</style>",
             "</head><body>", "<h1>bump-explorer lessons</h1>",
             f"<p>Screenshots {w}x{h} rendered by <code>bump-explorer lesson run</code>"
             + (f"; VTK scene by the {e(vtk_source)}" if vtk_source else "") + ".</p>"]
    current = None
    for s in shots:
        if s.lesson is not current:
            current = s.lesson
            parts += [f"<h2>{current.number}. {e(current.title)}</h2>", f"<p><em>Slide: {e(current.slide)}</em></p>"]
        cap = e(s.step.caption)
        if s.step.formula:
            cap += f"<br><code>{e(s.step.plain_formula)}</code>"
        if s.step.measured:
            cap += "<br>(Measured timings: this picture changes from run to run.)"
        parts.append(f"<figure><img src='{e(s.relpath)}' alt='{e(s.step.name)}' width='{w}'>"
                     f"<figcaption><b>{s.index}. {e(s.step.name)}</b>: {cap}</figcaption></figure>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"
