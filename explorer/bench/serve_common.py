"""What the serve benches share (:mod:`explorer.bench.serve`, :mod:`explorer.bench.churn`): a student's
orbit of the 3D view, and their closing lines."""

from __future__ import annotations

import os

import numpy as np


def orbit_camera(k: int, n: int) -> dict:
    """Student k's n-th camera of a drag around the sphere (3.5 degrees a step, a phase of its own)."""
    a = np.radians(3.5 * n + 37.0 * k)
    return {"position": [4.4 * np.cos(a), 4.4 * np.sin(a), 2.4], "focalPoint": [0.0, 0.0, 0.0], "viewUp": [0, 0, 1]}


def print_tail(errors: list[str]) -> None:
    """The first errors, one line each, and the machine's load average (the closing lines of a serve bench)."""
    for e in errors[:5]:
        print(f"    {e}")
    try:
        print("  load average (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))
    except OSError:
        pass
