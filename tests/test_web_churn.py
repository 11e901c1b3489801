"""Pages coming and going on ``bump-explorer serve``: a freed session gives back its threads and memory.

The server runs as the command a teacher types (a subprocess, so that its /proc figures are
its own), with a one-second ``--grace`` so that a closed page's session is freed at once.
Pages are used through the page's own protocol (explorer.bench.churn: picture, slider,
a drag of the 3D view, close). Skipped without the ``[web]`` extra or /proc.
"""

import asyncio
import os

import pytest

pytest.importorskip("trame")
pytest.importorskip("trame_vtk")
pytest.importorskip("trame_vuetify")
pytestmark = pytest.mark.skipif(not os.path.exists("/proc/self/status"), reason="needs /proc")

from explorer.bench.churn import CHURN_GRACE, churn, proc_status, settle  # noqa: E402
from explorer.web.client import spawn_server, stop_server  # noqa: E402
from explorer.web.server import REAP_SECONDS  # noqa: E402


def test_twenty_pages_opened_used_and_closed_leave_no_threads_and_little_memory():
    env = dict(os.environ, VTK_DEFAULT_OPENGL_WINDOW="vtkEGLRenderWindow")
    proc, base = spawn_server("--size", "128", "--grace", str(CHURN_GRACE), env=env)
    freed = CHURN_GRACE + 2 * REAP_SECONDS
    try:
        assert not asyncio.run(churn(base, 1, hold=0.0))  # the first page starts the render worker, once
        rss0, threads0 = settle(proc.pid, freed)
        errors = []

        async def pages():
            task = asyncio.create_task(churn(base, 20, at_once=4, hold=0.5))
            peak = 0
            while not task.done():
                peak = max(peak, proc_status(proc.pid)[1])
                await asyncio.wait({task}, timeout=0.5)
            errors.extend(task.result())
            return peak

        peak_threads = asyncio.run(pages())
        rss1, threads1 = settle(proc.pid, freed)
    finally:
        stop_server(proc)
    assert errors == []
    assert peak_threads >= threads0 + 4  # open pages do hold threads: the measure can see them
    assert threads1 <= threads0 + 1, f"threads {threads0} -> {threads1} after 20 freed pages"
    assert rss1 - rss0 < 40.0, f"resident memory {rss0:.0f} -> {rss1:.0f} MB after 20 freed pages"
