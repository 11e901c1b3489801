"""What each interaction costs the CPU image: a camera step, a light step, an amplitude step, a switch.

Every figure is the median time of a full :meth:`Renderer.render` of the changed
scene on a warm cache, that is what the app pays for the CPU picture after the
change (the 3D view is VTK's). Switches are timed with both choices already
cached once, as in the app after the first visit.
"""

from __future__ import annotations

import itertools
import math
import statistics
import time

INTERACTIONS = ("camera", "light", "amplitude", "technique", "height")
SWITCH_TECHNIQUE = {"blinn": "normal-map"}  # the technique switched to (and back); others switch with blinn
SWITCH_HEIGHT = {"brick": "gravel"}  # likewise for heights; others switch with brick


def median_ms(fn, repeats: int) -> float:
    """Median wall time of ``fn()`` over ``repeats`` runs, milliseconds."""
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return 1e3 * statistics.median(times)


def orbit_camera(scene, step: int):
    """The scene's preset camera turned ``step`` degrees about the vertical through its target (a look-at)."""
    from ..render.context import scene_camera

    cam = scene_camera(scene)
    ex, ey, ez = (e - t for e, t in zip(cam.eye, cam.target))
    a = math.radians(step)
    eye = (cam.target[0] + ex * math.cos(a) - ey * math.sin(a), cam.target[1] + ex * math.sin(a) + ey * math.cos(a),
           cam.target[2] + ez)
    return scene.replace(look_at=(eye, tuple(cam.target), tuple(cam.up)))


def interaction_costs(renderer, scene, repeats: int) -> dict[str, float]:
    """Milliseconds of a render after each kind of change of ``scene`` (see :data:`INTERACTIONS`)."""
    from ..lighting import Light
    from ..scene import DEFAULT_LIGHT_ANGLES

    renderer.render(scene)
    az, el = DEFAULT_LIGHT_ANGLES
    counter = itertools.count(1)
    a0 = scene.effective_amplitude
    other_t = SWITCH_TECHNIQUE.get(scene.technique, "blinn")
    other_h = SWITCH_HEIGHT.get(scene.height, "brick")
    pair_t = itertools.cycle([scene.replace(technique=other_t), scene])
    pair_h = itertools.cycle([scene.replace(height=other_h, amplitude=a0), scene.replace(amplitude=a0)])
    for s in (next(pair_t), next(pair_t), next(pair_h), next(pair_h)):  # each choice cached once
        renderer.render(s)
    changes = {
        "camera": lambda: renderer.render(orbit_camera(scene, next(counter))),
        "light": lambda: renderer.render(scene.replace(light=Light.from_angles(az + next(counter) % 7, el))),
        # a new amplitude every step: a repeated one would be a cache hit (baked maps are keyed on it)
        "amplitude": lambda: renderer.render(scene.replace(amplitude=a0 * (1.0 + 0.001 * next(counter)))),
        "technique": lambda: renderer.render(next(pair_t)),
        "height": lambda: renderer.render(next(pair_h)),
    }
    for fn in changes.values():  # first steps of a kind pay the allocator's and the threads' warm-up
        for _ in range(3):
            fn()
    return {name: median_ms(fn, repeats) for name, fn in changes.items()}


def startup_seconds(repeats: int = 5) -> tuple[float, float]:
    """Median wall seconds of ``bump-explorer render --size 256`` and of ``python -c "import pyvista"``, fresh processes."""
    import subprocess
    import sys
    import tempfile

    def run(args) -> float:
        t = time.perf_counter()
        subprocess.run(args, check=True, capture_output=True)
        return time.perf_counter() - t

    with tempfile.TemporaryDirectory() as tmp:
        render = [sys.executable, "-m", "explorer.cli", "render", "--size", "256", "-o", f"{tmp}/startup.png"]
        ours = [run(render) for _ in range(repeats)]
        pyvista = [run([sys.executable, "-c", "import pyvista"]) for _ in range(repeats)]
    return statistics.median(ours), statistics.median(pyvista)
