"""Shared helpers for the math-core tests (not a test module)."""

from __future__ import annotations

import numpy as np
from hypothesis import settings
from hypothesis import strategies as st

from explorer.surfaces import Cylinder, Plane, Sphere, Torus

ALL_SURFACES = [Plane(), Sphere(), Torus(), Cylinder()]
SURFACE_IDS = [s.name for s in ALL_SURFACES]
CURVED = [Sphere(), Torus(), Cylinder()]

# Modest example counts so the whole core suite stays fast.
FAST = settings(max_examples=50, deadline=None)

unit_interval = st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False)
# Away from the sphere's poles (tested separately), where Ou x Ov vanishes.
interior = st.floats(0.02, 0.98, allow_nan=False, allow_infinity=False)


def uv_grid(n=9, lo=0.0, hi=1.0, dtype=np.float64):
    """An (n, n, 2) grid of (u, v) including the borders."""
    t = np.linspace(lo, hi, n)
    uu, vv = np.meshgrid(t, t)
    return np.stack((uu, vv), axis=-1).astype(dtype)


def random_uv(n, seed=0, lo=0.05, hi=0.95):
    rng = np.random.default_rng(seed)
    return rng.uniform(lo, hi, size=(n, 2))


def random_unit(n, seed=0):
    rng = np.random.default_rng(seed)
    v = rng.normal(size=(n, 3))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def fit_slope(xs, ys):
    """Least-squares slope of log(ys) against log(xs)."""
    return float(np.polyfit(np.log(xs), np.log(ys), 1)[0])


def angle_deg(a, b):
    """Angle between (..., 3) vectors in degrees, computed independently of the core."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    c = np.cross(a, b)
    return np.degrees(np.arctan2(np.linalg.norm(c, axis=-1), np.sum(a * b, axis=-1)))


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def vec3(draw_unit=True):
    """Strategy for unit 3-vectors (normalised non-degenerate draws)."""
    comp = st.floats(-1.0, 1.0, allow_nan=False, allow_infinity=False)
    return (
        st.tuples(comp, comp, comp)
        .filter(lambda t: sum(x * x for x in t) > 1e-6)
        .map(lambda t: tuple(np.asarray(t) / np.linalg.norm(t)))
    )


def assert_no_vtk_after(code: str, timeout: float = 300) -> None:
    """Run ``code`` in a fresh interpreter and assert that it imported no VTK or PyVista module."""
    import subprocess
    import sys

    check = ("\nimport sys as _sys\n"
             "_bad = sorted(m for m in _sys.modules if m.split('.')[0] in ('vtk', 'vtkmodules', 'pyvista'))\n"
             "assert not _bad, _bad\n")
    r = subprocess.run([sys.executable, "-c", code + check], capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stderr
