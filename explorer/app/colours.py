"""Colours of the window's text: body text, dimmed text, accents, the lesson caption and notices.

The arrows' colours go with their formulas (:data:`explorer.app.formulas.ARROWS`).
"""

from __future__ import annotations

TEXT = (0.93, 0.93, 0.95)
DIM = (0.62, 0.64, 0.70)
ACCENT = (0.30, 0.72, 1.00)
CAPTION = (1.0, 0.93, 0.75)
NOTICE = (1.0, 0.85, 0.35)
