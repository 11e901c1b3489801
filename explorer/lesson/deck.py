"""Slide decks of a lesson run: one PDF, or one HTML file stepping through the PNGs beside it.

Both decks hold, in lesson order: a title page (the lessons of the run), then for each
lesson a title page (number, title, the lecture's slide) followed by its snapshots,
exactly the PNGs of the run (captions and formulas are drawn on them).

* **PDF** (:func:`pdf_deck`): matplotlib's ``PdfPages``, already a dependency (the
  lessons' plots), so no new package; every snapshot page is the PNG at its own pixel
  size (72 px per inch: one pixel a point), embedded losslessly, and the title pages
  are vector text. The file has no creation date, so one run gives the same bytes.
* **HTML** (:func:`html_deck`): ``deck.html`` beside the run's ``NN-name/`` folders; no
  network, no library: a few lines of inline script step with the arrow keys (also
  Page Up/Down, space, Home, End); ``deck.html#N`` opens at slide N (1-based), and
  the address follows the slide shown, so a reload stays put.
"""

from __future__ import annotations

import html
import io
from pathlib import Path

import numpy as np

from . import draw

DECK_FORMATS = ("pdf", "html")
DECK_NAMES = {"pdf": "deck.pdf", "html": "deck.html"}


def _hex(rgb) -> str:
    return "#%02x%02x%02x" % tuple(rgb)


def lesson_groups(shots) -> list[tuple[type, list]]:
    """The run's shots grouped by lesson, in order: [(lesson class, [shot, ...]), ...]."""
    groups: list[tuple[type, list]] = []
    for s in shots:
        if not groups or groups[-1][0] is not s.lesson:
            groups.append((s.lesson, []))
        groups[-1][1].append(s)
    return sorted(groups, key=lambda g: g[0].number)  # the lecture's order, whatever order they were named in


def deck_pages(shots) -> int:
    """Pages (slides) of either deck of ``shots``: the title, each lesson's title and its snapshots."""
    return 1 + len(lesson_groups(shots)) + len(shots)


def _title_page(pdf, size, lines, sizes, colours) -> None:
    from matplotlib.figure import Figure

    w, h = size
    fig = Figure(figsize=(w / 72, h / 72), dpi=72, facecolor=np.array(draw.BG) / 255)
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    renderer = FigureCanvasAgg(fig).get_renderer()
    y = 0.62 if len(lines) < 4 else 0.88
    for text, pt, colour in zip(lines, sizes, colours):
        t = fig.text(0.5 if len(lines) < 4 else 0.08, y, text, ha="center" if len(lines) < 4 else "left", va="top",
                     fontsize=pt, color=np.array(colour) / 255, family="DejaVu Sans")
        wide = t.get_window_extent(renderer).width
        if wide > 0.84 * w:  # a long line shrinks to stay on the page
            t.set_fontsize(pt * 0.84 * w / wide)
        y -= pt * 1.6 / h
    pdf.savefig(fig)


def pdf_deck(root: Path, shots, size) -> bytes:
    """The PDF deck of ``shots`` (PNG files under ``root``) as bytes: title page, lesson pages, snapshots.

    Parameters
    ----------
    root : Path
        The folder holding the shots' PNG files (their ``relpath``).
    shots : list of Shot
        In lesson order.
    size : (int, int)
        The snapshots' size in pixels; every page has this size in points.
    """
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_pdf import PdfPages
    from matplotlib.figure import Figure
    from PIL import Image

    w, h = size
    unit = max(h / 24, 14)  # text size of the title pages, points (= pixels at 72 dpi): the smallest is 11
    groups = lesson_groups(shots)
    buf = io.BytesIO()
    with PdfPages(buf, metadata={"Title": "bump-explorer lessons", "Creator": "bump-explorer", "CreationDate": None,
                                 "Producer": "bump-explorer (matplotlib)"}) as pdf:
        rows = [f"{c.number:2d}. {c.title}   ({len(g)} snapshots)" for c, g in groups]
        _title_page(pdf, size, ["bump-explorer lessons", deck_summary(shots), *rows],
                    [unit * 1.8, unit * 0.9, *[unit * 0.8] * len(rows)],
                    [draw.TEXT, draw.DIM, *[draw.TEXT] * len(rows)])
        for cls, group in groups:
            _title_page(pdf, size, [f"{cls.number}. {cls.title}", f"slide: {cls.slide}", f"{len(group)} snapshots"],
                        [unit * 1.6, unit * 0.9, unit * 0.8], [draw.ACCENT, draw.DIM, draw.DIM])
            for shot in group:
                image = np.asarray(Image.open(root / shot.relpath).convert("RGB"))
                fig = Figure(figsize=(w / 72, h / 72), dpi=72)
                fig.figimage(image, 0, 0, resize=False)  # one pixel a point: no resampling
                pdf.savefig(fig, dpi=72)
    return buf.getvalue()


_SCRIPT = """
const slides = Array.from(document.querySelectorAll('section'));
let current = 0;
function show(i) {
  current = Math.max(0, Math.min(slides.length - 1, i));
  slides.forEach((s, k) => { s.hidden = k !== current; });
  const counter = document.getElementById('counter');  // the snapshots number themselves
  counter.textContent = (current + 1) + ' / ' + slides.length;
  counter.hidden = slides[current].classList.contains('shot');
  if (location.hash !== '#' + (current + 1)) history.replaceState(null, '', '#' + (current + 1));
}
document.addEventListener('keydown', (e) => {
  const next = ['ArrowRight', 'ArrowDown', 'PageDown', ' '], back = ['ArrowLeft', 'ArrowUp', 'PageUp'];
  if (next.includes(e.key)) show(current + 1);
  else if (back.includes(e.key)) show(current - 1);
  else if (e.key === 'Home') show(0);
  else if (e.key === 'End') show(slides.length - 1);
  else return;
  e.preventDefault();
});
document.addEventListener('click', (e) => show(current + (e.clientX > innerWidth / 2 ? 1 : -1)));
show((parseInt(location.hash.slice(1), 10) || 1) - 1);
"""


def deck_summary(shots) -> str:
    """The title page's count, in both decks: its slides as the counter counts them, and what they are."""
    n = len(lesson_groups(shots))
    return (f"{deck_pages(shots)} slides: {len(shots)} snapshots of {n} lesson{'s' if n != 1 else ''} "
            f"and {n + 1} title slides")


def html_deck(shots, size) -> str:
    """The HTML deck of ``shots``: one self-contained page (inline style and script) showing the PNGs beside it.

    Slide 1 is the title, then each lesson's title slide and its snapshots; an image
    fills the window (scaled to fit, aspect kept) and, shown at its own size, is the
    PNG pixel for pixel.
    """
    e = html.escape
    w, h = size
    bg, text, dim, accent = (_hex(c) for c in (draw.BG, draw.TEXT, draw.DIM, draw.ACCENT))
    groups = lesson_groups(shots)
    style = (f"html,body{{margin:0;height:100%;background:{bg};color:{text};font-family:'DejaVu Sans',sans-serif;"
             f"overflow:hidden}}section{{position:absolute;inset:0;display:flex;flex-direction:column;"
             f"align-items:center;justify-content:center}}section[hidden]{{display:none}}"
             f"img{{max-width:100vw;max-height:100vh;width:auto;height:auto;display:block}}"
             f"h1{{font-size:max(28px,5vh);margin:0 0 .4em}}h2{{font-size:max(22px,4vh);color:{accent};margin:0 0 .3em}}"
             f"p,li{{font-size:max(14px,2.4vh);color:{dim}}}ul{{text-align:left;list-style:none;padding:0;margin:0}}"
             f"#counter[hidden]{{display:none}}#counter{{position:fixed;right:.6em;bottom:.4em;font-size:12px;color:{dim};opacity:.6}}")
    parts = ["<!doctype html>", "<html lang='en'><head><meta charset='utf-8'>",
             "<meta name='viewport' content='width=device-width,initial-scale=1'>",
             "<title>bump-explorer lessons</title>", f"<style>{style}</style></head><body>"]
    items = "".join(f"<li>{c.number}. {e(c.title)} ({len(g)} snapshots)</li>" for c, g in groups)
    parts.append(f"<section><h1>bump-explorer lessons</h1><p>{e(deck_summary(shots))}; arrow keys to step</p>"
                 f"<ul>{items}</ul></section>")
    for cls, group in groups:
        parts.append(f"<section><h2>{cls.number}. {e(cls.title)}</h2><p>slide: {e(cls.slide)}</p>"
                     f"<p>{len(group)} snapshots</p></section>")
        for s in group:
            alt = f"{cls.number}.{s.index} {s.step.name}: {s.step.caption}"
            parts.append(f"<section class='shot'><img src='{e(s.relpath)}' width='{w}' height='{h}' alt='{e(alt)}'></section>")
    parts += ["<div id='counter'></div>", f"<script>{_SCRIPT}</script>", "</body></html>"]
    return "\n".join(parts) + "\n"


def slide_number(shots, shot) -> int:
    """The 1-based slide number of ``shot`` in the HTML deck (after the title and the lesson title slides)."""
    n = 1
    for cls, group in lesson_groups(shots):
        n += 1
        for s in group:
            n += 1
            if s is shot:
                return n
    raise ValueError("shot is not in the deck")
