"""Slide decks of a lesson run: the PDF's pages and the HTML deck, opened in a real browser.

The HTML test runs Debian's ``chromium`` headless (``--screenshot``) on ``deck.html#3``, the
first snapshot's slide, at the snapshots' size, and requires the screenshot to be that PNG
(mean difference under 1/255); it is skipped where chromium is not installed.
"""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest
from PIL import Image

from explorer.lesson import discover
from explorer.lesson.deck import html_deck, lesson_groups, slide_number
from explorer.lesson.runner import run_lessons

SIZE = (320, 180)


@pytest.fixture(scope="module")
def deck_run(tmp_path_factory):
    """Two lessons named out of order, both decks: (folder, shots)."""
    out = tmp_path_factory.mktemp("deck") / "new" / "slides"  # missing folders are created
    by_name = {c.name: c for c in discover()}
    shots = run_lessons([by_name["emboss"], by_name["original-normal"]], out, size=SIZE, progress=False,
                        deck=("pdf", "html"))
    return out, shots


def test_pdf_has_title_lesson_and_snapshot_pages_in_lesson_order(deck_run):
    out, shots = deck_run
    data = (out / "deck.pdf").read_bytes()
    assert data.startswith(b"%PDF")
    pages = len(re.findall(rb"/Type\s*/Page[^s]", data))
    assert pages == 1 + 2 + len(shots)
    assert [c.name for c, _ in lesson_groups(shots)] == ["original-normal", "emboss"]  # lecture order
    assert b"CreationDate" not in data  # the same run gives the same bytes


@pytest.mark.skipif(shutil.which("pdfimages") is None, reason="poppler-utils (pdfimages) not installed")
def test_pdf_embeds_every_snapshot_losslessly(deck_run, tmp_path):
    out, shots = deck_run
    first = lesson_groups(shots)[0][1][0]
    page = 3  # title page, the lesson's title page, then its first snapshot
    subprocess.run(["pdfimages", "-f", str(page), "-l", str(page), "-png", str(out / "deck.pdf"), str(tmp_path / "im")],
                   check=True, timeout=60)
    got = np.asarray(Image.open(tmp_path / "im-000.png").convert("RGB"))
    want = np.asarray(Image.open(out / first.relpath).convert("RGB"))
    assert np.array_equal(got, want)


def test_html_deck_lists_every_slide_and_is_offline(deck_run):
    out, shots = deck_run
    text = (out / "deck.html").read_text()
    assert text.count("<section") == 1 + 2 + len(shots)
    for s in shots:
        assert f"src='{s.relpath}'" in text and (out / s.relpath).is_file()
    assert "http://" not in text and "https://" not in text  # nothing fetched from the network
    assert "ArrowRight" in text and "ArrowLeft" in text
    assert text == html_deck(shots, SIZE)


@pytest.mark.skipif(shutil.which("chromium") is None, reason="chromium not installed (apt-get install chromium)")
def test_html_deck_in_chromium_shows_the_first_snapshot(deck_run, tmp_path):
    out, shots = deck_run
    first = lesson_groups(shots)[0][1][0]
    n = slide_number(shots, first)
    shot = tmp_path / "shot.png"
    w, h = SIZE
    subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    f"--window-size={w},{h}", "--virtual-time-budget=3000", f"--screenshot={shot}",
                    f"file://{out / 'deck.html'}#{n}"], capture_output=True, timeout=120, check=True)
    got = np.asarray(Image.open(shot).convert("RGB")).astype(int)
    want = np.asarray(Image.open(out / first.relpath).convert("RGB")).astype(int)
    assert got.shape == want.shape
    assert np.abs(got - want).mean() < 1.0
    title = tmp_path / "title.png"  # slide 1, the title: not the snapshot
    subprocess.run(["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                    f"--window-size={w},{h}", "--virtual-time-budget=3000", f"--screenshot={title}",
                    f"file://{out / 'deck.html'}"], capture_output=True, timeout=120, check=True)
    assert np.abs(np.asarray(Image.open(title).convert("RGB")).astype(int) - want).mean() > 5
