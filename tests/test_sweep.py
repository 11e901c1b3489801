"""``bench sweep``: every parameter at its extremes gives no NaN or inf, and the sweep would notice if one did."""

from __future__ import annotations

import re

import numpy as np
import pytest

from explorer.bench import sweep
from explorer.cli import main


def test_sweep_runs_every_case_and_none_fails(capsys):
    assert main(["bench", "sweep", "--size", "12"]) == 0
    out = capsys.readouterr().out
    m = re.search(r"bench sweep: (\d+) cases \((\d+) renders at 12², (\d+) of them with covered pixels; (\d+) glyph", out)
    assert m, out
    cases, renders, covered, glyphs = map(int, m.groups())
    # 4 surfaces x 7 techniques x ~80 extremes, and 4 surfaces x 12 heights x 7 amplitudes x 2 dtypes of glyphs.
    assert renders > 2000 and glyphs > 500 and cases == renders + glyphs
    assert covered > 0.9 * renders  # the renders are not empty pictures
    assert "; 0 failed" in out and "FAIL" not in out


def test_help_states_the_exit_status(capsys):
    with pytest.raises(SystemExit):
        main(["bench", "sweep", "--help"])
    assert "status 1 if any" in capsys.readouterr().out


def _nan_tangents(surface, uv, h=1e-4):
    uv = np.asarray(uv)
    nan = np.full(uv.shape[:-1] + (3,), np.nan, dtype=uv.dtype)
    return nan, nan.copy()


def test_a_nan_fails_the_case_and_the_exit_status(monkeypatch, capsys):
    """Negative control: put a NaN in the pixel geometry and the sweep must report it and exit 1."""
    import explorer.bump

    monkeypatch.setattr(explorer.bump, "central_tangents", _nan_tangents)
    monkeypatch.setattr(sweep, "render_variants", lambda size, files: [("tangent step 1e-3", {"tangent_step": 1e-3})])
    monkeypatch.setattr(sweep, "glyph_cases", lambda files: iter(()))
    assert main(["bench", "sweep", "--size", "8"]) == 1
    out = capsys.readouterr().out
    # Every surface and technique but displacement (which shades its own displaced mesh, no tangents).
    assert "; 24 failed" in out and "FAIL render sphere, blinn, tangent step 1e-3: Ou: " in out


def test_glyph_check_sees_a_nan_height():
    from explorer.heights import Waves
    from explorer.surfaces import Sphere

    class Broken(Waves):
        def gradient(self, uv):
            bu, bv = super().gradient(uv)
            return bu * np.nan, bv

    with pytest.raises(ValueError, match="height Bu is not finite"):  # bump_vectors refuses it (explorer/limits.py)
        sweep.check_glyph(Sphere(), Broken(), 0.1, sweep.probe_points())


@pytest.mark.parametrize("dtype, h", [(np.float32, 1e-300), (np.float32, 1e-45), (np.float32, 1e39), (np.float64, 1e308),
                                      (np.float64, 1e-300)])
def test_central_tangents_at_steps_the_precision_cannot_take(dtype, h):
    """The bug the sweep found: h underflowing (0/0) or overflowing (inf/inf) in the working precision gave NaN tangents."""
    from explorer.surfaces import Plane, Sphere, Torus, central_tangents

    uv = np.array([[0.0, 0.0], [0.3, 0.5], [1.0, 1.0], [0.7, 0.2]], dtype=dtype)
    for surface in (Plane(), Sphere(), Torus()):
        with np.errstate(over="raise", invalid="raise", divide="raise"):  # and quietly: no warning escapes
            ou, ov = central_tangents(surface, uv, h)
        assert ou.dtype == dtype and ov.dtype == dtype
        assert np.all(np.isfinite(ou)) and np.all(np.isfinite(ov))


def test_central_tangents_unchanged_for_ordinary_steps():
    from explorer.surfaces import Sphere, central_tangents

    uv = np.array([[0.3, 0.4], [0.8, 0.9]])
    ou, ov = central_tangents(Sphere(), uv, 1e-5)
    ao, av = Sphere().tangents(uv)
    np.testing.assert_allclose(ou, ao, rtol=1e-8)
    np.testing.assert_allclose(ov, av, rtol=1e-8)
