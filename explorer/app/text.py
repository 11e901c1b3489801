"""The techniques' formulas by their older module name: :mod:`explorer.app.formulas` defines them."""

from __future__ import annotations

from .formulas import FORMULAS, MISTAKE_FORMULA, MISTAKE_TECHNIQUES

__all__ = ["FORMULAS", "MISTAKE_FORMULA", "MISTAKE_TECHNIQUES"]
