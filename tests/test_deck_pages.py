"""Every deck page checked as a reader checks it, at the default size (1280 x 720) and at 640 x 360.

Each lesson step is rendered once per size in this module (the ``pages`` fixture) and read
for what a class would notice:

* no text cut or dropped to fit (:class:`explorer.lesson.draw.TextClipped`, warned wherever
  a label, caption, table, colour bar, probe readout or mark label is cut, loses lines or
  runs outside its panel), no formula shrunk to an unreadable size
  (:class:`~explorer.lesson.draw.TextShrunk`), and no panel carrying text larger than its slot
  (the slide would scale it, and its text, down);
* a number the caption quotes from a panel is the panel's own, written the same way: every
  ``max N`` of a caption whose panels print maxima (the error maps' colour bars) is one of them;
* no picture blown out: at most 25 % of its pixels at a luminance of 245 or more, and its
  mean luminance between 20 and 215 (of 255);
* the labels of the marks drawn over a 3D view overlap none of the drawn marks
  (:func:`explorer.app.onscreen.label_arrow_hits`) and none of the glyphs' pixels (arrows
  and their labels: what the view changes when its glyphs are drawn);
* the PDF and HTML decks of those pages: the HTML title's slide count, its slides (what the
  counter counts) and the PDF's pages agree, and each lesson has one page per step; in
  chromium the counter reads 1 / the title's count and the title slide's lines are centred.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import warnings

import numpy as np
import pytest

from explorer.app.onscreen import label_arrow_hits
from explorer.lesson import discover
from explorer.lesson.deck import html_deck, pdf_deck
from explorer.lesson.draw import MIN_TEXT_PX, Layout, TextClipped, TextShrunk
from explorer.lesson.runner import Shot
from explorer.lesson.views import Views

SIZES = {"1280": (1280, 720), "640": (640, 360)}
PICTURES = ("cpu", "vtk", "picture")  # panels that are pictures of the scene or its maps
TEXT_PANELS = ("error", "pixels", "plot", "table", "equations")  # panels that carry text of their own
BRIGHT, MAX_BRIGHT_SHARE = 245, 0.25
MEAN_RANGE = (20.0, 215.0)
_MAX = re.compile(r"\bmax\s+(\d+(?:\.\d+)?)")


@pytest.fixture(scope="module", params=list(SIZES))
def pages(request, tmp_path_factory):
    """Every step of every lesson at one size: a list of dicts (lesson, step, image, panel images,
    printed text, mark boxes, clipped-text warnings), and the folder holding the PNGs."""
    from explorer.render.image import write_png

    w, h = SIZES[request.param]
    root = tmp_path_factory.mktemp(f"deck{request.param}")
    views, out = Views(), []
    for cls in discover():
        lesson = cls()
        steps = lesson.steps()
        for i, step in enumerate(steps, 1):
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", TextClipped)
                warnings.simplefilter("always", TextShrunk)
                image = views.render_step(lesson, step, i, len(steps), w, h)
            rel = f"{cls.slug()}/{i:02d}-{step.name}.png"
            write_png(root / rel, image)
            out.append({"lesson": cls, "step": step, "page": f"{cls.slug()}/{step.name} at {w}",
                        "shot": Shot(cls, step, i, len(steps), rel), "panels": list(views.panel_images),
                        "printed": list(views.printed), "marks": list(views.mark_boxes),
                        "clipped": [str(c.message) for c in caught if issubclass(c.category, TextClipped)],
                        "text_px": list(views.text_px), "unit": Layout(w, h, len(step.panels), step.columns).unit,
                        "shrunk": [str(c.message) for c in caught if issubclass(c.category, TextShrunk)],
                        "slot": Layout(w, h, len(step.panels), step.columns).slot})
    return out, root, (w, h)


def test_no_text_is_cut_or_runs_outside_its_panel(pages):
    bad = [f"{p['page']}: {m}" for p in pages[0] for m in p["clipped"]]
    assert not bad, "\n".join(bad)


def test_formulas_and_panel_text_keep_a_readable_size(pages):
    """No formula shrunk below FORMULA_MIN_SCALE of its strip's type size; no panel that carries text
    (colour bars, tables, plots, equations) larger than its slot (the slide would shrink it, and its text);
    colour-bar text no smaller than the slide's smallest (0.85 unit, at least MIN_TEXT_PX)."""
    bad = [f"{p['page']}: {m}" for p in pages[0] for m in p["shrunk"]]
    for p in pages[0]:
        sw, sh = p["slot"]
        for k, (panel, image) in enumerate(zip(p["step"].panels, p["panels"]), 1):
            h, w = np.asarray(image).shape[:2]
            if panel.kind in TEXT_PANELS and (w > sw or h > sh):
                bad.append(f"{p['page']} panel {k} ({panel.label or panel.kind}): {w}x{h} shrunk into {sw}x{sh}")
        small = max(MIN_TEXT_PX, int(0.85 * p["unit"]))  # the slide's smallest text: legends, colour bars
        bad += [f"{p['page']}: colour-bar text of {px} px, under the slide's {small}" for px in p["text_px"] if px < small]
    assert not bad, "\n".join(bad)


def maxima(text: str) -> list[str]:
    """The numbers written as ``max N`` (how an error map prints its largest value, and a caption quotes it)."""
    return _MAX.findall(text)


def test_a_number_quoted_from_a_panel_reads_as_the_panel_prints_it(pages):
    checked, bad = 0, []
    for p in pages[0]:
        shown = {m for text in p["printed"] for m in maxima(text)}
        if not shown:
            continue
        for c in maxima(p["step"].caption):
            checked += 1
            if c not in shown:
                bad.append(f"{p['page']}: the caption says max {c}, its panels print max {', '.join(sorted(shown))}")
    assert checked, "no caption quotes a panel's maximum"
    assert not bad, "\n".join(bad)


def luminance(image) -> np.ndarray:
    return np.asarray(image[..., :3], dtype=np.float64) @ np.array([0.299, 0.587, 0.114])


def test_no_picture_is_blown_out(pages):
    bad = []
    for p in pages[0]:
        for k, (panel, image) in enumerate(zip(p["step"].panels, p["panels"]), 1):
            if panel.kind not in PICTURES:
                continue
            y = luminance(np.asarray(image))
            share, mean = float((y >= BRIGHT).mean()), float(y.mean())
            if share > MAX_BRIGHT_SHARE or not MEAN_RANGE[0] <= mean <= MEAN_RANGE[1]:
                bad.append(f"{p['page']} panel {k} ({panel.label or panel.kind}): {share:.0%} of its pixels at "
                           f"{BRIGHT}+, mean {mean:.0f}")
    assert not bad, "\n".join(bad)


def test_mark_labels_cover_no_drawn_arrow(pages):
    """A mark's label covers neither a mark (as segments) nor a glyph arrow or its label (the pixels the 3D view
    changes when its glyphs are drawn, against the same view without them)."""
    views = Views()
    checked, bad = 0, []
    for p in pages[0]:
        if not p["marks"]:
            continue
        vtk_panels = [(panel, image) for panel, image in zip(p["step"].panels, p["panels"]) if panel.kind == "vtk"
                      and panel.options.get("marks") is not None]
        for (boxes, segments), (panel, image) in zip(p["marks"], vtk_panels):
            checked += len(boxes)
            bad += [f"{p['page']}: the label {a!r} covers the mark {b!r}" for a, b in label_arrow_hits(boxes, segments)]
            h, w = image.shape[:2]
            toggles = dict(panel.options.get("toggles", {}), glyphs=False)
            bare = views.vtk_image(panel.scene, panel.probe, w, h, panel.options.get("panes", "scene"), toggles)
            assert bare.shape == image.shape
            glyphs = np.abs(views.vtk_image(panel.scene, panel.probe, w, h, panel.options.get("panes", "scene"),
                                            panel.options.get("toggles", {})).astype(int) - bare).max(axis=2) > 40
            assert glyphs.any(), "the glyphs draw nothing"
            for label, (x0, y0, x1, y1) in boxes.items():
                covered = int(glyphs[max(0, int(y0)):int(y1) + 1, max(0, int(x0)):int(x1) + 1].sum())
                if covered > 2:
                    bad.append(f"{p['page']}: the label {label!r} covers {covered} pixels of the glyphs")
    assert checked, "no lesson draws a labelled mark"
    assert not bad, "\n".join(bad)


def test_the_decks_title_counter_and_pages_agree_with_the_steps(pages):
    shots = [p["shot"] for p in pages[0]]
    root, size = pages[1], pages[2]
    lessons = discover()
    expected = 1 + len(lessons) + sum(len(c().steps()) for c in lessons)
    page = html_deck(shots, size)
    slides = page.count("<section")
    title = re.search(r"<h1>[^<]*</h1><p>(\d+) slides", page)
    assert title and int(title.group(1)) == slides == expected  # the counter shows (k + 1) / slides.length
    listed = [int(n) for n in re.findall(r"<li>[^<]*\((\d+) snapshots\)</li>", page)]
    assert listed == [len(c().steps()) for c in lessons]
    pdf = pdf_deck(root, shots, size)
    assert len(re.findall(rb"/Type\s*/Page(?![s\w])", pdf)) == expected


def chromium(*args, timeout=120) -> subprocess.CompletedProcess:
    return subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                           "--virtual-time-budget=3000", *args], capture_output=True, text=True, timeout=timeout,
                          check=True)


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium not installed (apt-get install chromium)")
def test_the_html_title_slide_in_chromium_counts_as_its_counter_and_centres_its_lines(pages, tmp_path):
    """One lesson's deck, opened in chromium: the counter the script writes reads 1 / (the title's count),
    and every line of the title slide (title, count, the lesson's line) is centred on the page."""
    from PIL import Image

    records, root, size = pages
    shots = [p["shot"] for p in records if p["lesson"].name == "new-normal"]
    deck = root / "one.html"
    deck.write_text(html_deck(shots, size), encoding="utf-8")
    dom = chromium("--dump-dom", f"file://{deck}").stdout
    said = int(re.search(r"<h1>[^<]*</h1><p>(\d+) slides", dom).group(1))
    counter = re.search(r"<div id=\"counter\"[^>]*>\s*(\d+) / (\d+)\s*</div>", dom)
    assert counter and (int(counter.group(1)), int(counter.group(2))) == (1, said) == (1, 2 + len(shots))
    w, h = 1280, 800
    shot = tmp_path / "title.png"
    chromium(f"--window-size={w},{h}", f"--screenshot={shot}", f"file://{deck}")
    y = luminance(np.asarray(Image.open(shot).convert("RGB")))
    ink = y > y[0, 0] + 60
    ink[h - 40:] = False  # the counter, bottom right
    rows = ink.any(axis=1)
    edges = np.flatnonzero(np.diff(np.r_[0, rows.astype(int), 0]))
    lines = list(zip(edges[::2], edges[1::2]))
    assert len(lines) >= 3, "the title slide shows a title, its count and the lesson"
    for top, bottom in lines:
        xs = np.flatnonzero(ink[top:bottom].any(axis=0))
        centre = (xs[0] + xs[-1]) / 2
        assert abs(centre - w / 2) <= 4, f"the line at y = {top} is centred at x = {centre:.0f}, not {w / 2:.0f}"
