"""Coarser CPU pictures while the camera moves, when the full one would lag VTK's own frame.

VTK redraws the 3D view of every step of an orbit, pan or wheel zoom; the CPU image
follows in the same frame (:mod:`explorer.app.events`). A full re-render after a
camera change re-rasterizes and recomputes every per-pixel input, which on a slow
machine costs more than VTK's whole frame (``bench interaction`` measures both). Then, only while the camera is being moved, the picture is rendered with k times
fewer pixels in each direction, the same camera and scene otherwise, and shown
enlarged k times (interpolated linearly, as the full picture is); the release, or a
pause after the last wheel step, brings the full picture back. This is interactive
level of detail as VTK's LOD actors and ParaView's interactive image reduction do it;
the policy is pure so the window and the tests share it.

k is the smallest whole factor that brings the measured full cost within the budget,
assuming cost proportional to pixels (it is not quite: rasterization has a per-triangle
part), at most :data:`MAX_FACTOR`, and never below :data:`MIN_PIXELS` pixels a side.
The budget is what VTK's frame leaves the picture: the median of VTK's recent frames in
this window (the time from the end of the camera sync to the end of the redraw) less
the median of the camera steps' other work on the CPU (the 3D layers, the panel, the
copy into the image: the window's update without the renderer's), so that a whole camera
step costs the CPU no more than VTK's own drawing. A machine whose GPU draws quickly
gets previews sooner, and one whose CPU renders within the frame never sees them.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass, field
from statistics import median

MAX_FACTOR = 4
MIN_PIXELS = 64
FRAMES_KEPT = 9


@dataclass
class PreviewPolicy:
    """When and how coarse the CPU image is while the camera moves.

    Attributes
    ----------
    enabled : bool
        False: always the full picture (``bench app`` times both).
    full_cost : float
        Seconds of the last full-resolution re-render after a camera change (0: none yet).
    vtk_frames : deque of float
        Seconds of VTK's recent redraws, without the CPU image's share.
    step_extras : deque of float
        Seconds of the recent camera steps' CPU work besides the renderer's.
    """

    enabled: bool = True
    full_cost: float = 0.0
    vtk_frames: deque = field(default_factory=lambda: deque(maxlen=FRAMES_KEPT))
    step_extras: deque = field(default_factory=lambda: deque(maxlen=FRAMES_KEPT))
    cost_of: tuple | None = None

    def measured(self, scene, seconds: float) -> None:
        """A full re-render of ``scene`` after a camera change took ``seconds``."""
        self.full_cost, self.cost_of = seconds, cost_key(scene)

    def step_measured(self, seconds: float, rendering: float) -> None:
        """A camera step's CPU side took ``seconds``, of which ``rendering`` the CPU renderer's."""
        self.step_extras.append(max(0.0, seconds - rendering))

    def budget(self) -> float | None:
        """What VTK's frame leaves the picture (s): the median of its recent frames less the median of the
        camera steps' other CPU work; None before any frame."""
        if not self.vtk_frames:
            return None
        return median(self.vtk_frames) - (median(self.step_extras) if self.step_extras else 0.0)

    def factor(self, moving: bool, scene, error_map: bool = False) -> int:
        """1 for the full picture, or k > 1: render 1/k of the pixels of ``scene`` in each direction.

        Only while the camera is ``moving`` and the full cost was measured on a scene like
        this one (:func:`cost_key`; else the full picture, which measures it); never for the
        error map (its colour bar and numbers are read, not glanced at) nor below
        :data:`MIN_PIXELS` pixels a side.
        """
        budget = self.budget()
        if not (self.enabled and moving) or error_map or budget is None or self.full_cost <= budget \
                or self.cost_of != cost_key(scene):
            return 1
        size = scene.size
        k = math.ceil(math.sqrt(self.full_cost / budget)) if budget > 0 else MAX_FACTOR  # nothing left: coarsest
        return max(1, min(MAX_FACTOR, k, min(size) // MIN_PIXELS))


def cost_key(scene) -> tuple:
    """What a camera step's cost depends on besides the camera (the light and the amplitude hardly matter)."""
    return (scene.technique, scene.surface, scene.mesh_path, scene.size, scene.samples, scene.height,
            scene.tessellation, scene.displace_tessellation)


def preview_size(size: tuple[int, int], k: int) -> tuple[int, int]:
    """The picture size of a 1/k preview: each side rounded up (enlarged k times it covers the full one)."""
    w, h = size
    return -(-int(w) // k), -(-int(h) // k)
