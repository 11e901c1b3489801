"""The same-machine speed peer: VTK's own normal mapping, one frame with the light moved.

Every speed figure of the benchmarks is also printed as a ratio to this frame,
measured in the same process and run: these machines are shared and noisy, and
only ratios measured side by side mean anything. The peer is what a GPU path would
do for the same picture: a UV sphere of 128 x 64 quads with a 2048 x 1024
tangent-space normal texture (``vtkProperty`` normal texture, tangents from
``vtkPolyDataTangents``, the active normals set again after it), 512 x 512, off
screen, the light moved every frame, ``Render()`` timed until the GPU is done.
Under Mesa's llvmpipe that is software rasterization on the same cores as ours.
"""

from __future__ import annotations

import statistics
import time

import numpy as np


def _normal_texture(width: int = 2048, height: int = 1024) -> np.ndarray:
    """An 8-bit OpenGL tangent-space normal map of a waves height field (what the peer samples)."""
    from ..heights import Waves
    from ..representations import encode_rgb8
    from ..texture import texel_centres
    from ..vecmath import normalize

    uv = texel_centres(width, height)
    bu, bv = Waves(k=8).gradient(uv)
    a = 0.004
    n = normalize(np.stack((-a * bu, -a * bv, np.ones_like(bu)), axis=-1))
    return encode_rgb8(n, "opengl")


def peer_frame_ms(size: int = 512, frames: int = 30) -> float:
    """Median milliseconds of one normal-mapped VTK frame with the light moved (see the module docs)."""
    import os

    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv
    import vtk

    sphere = pv.Sphere(radius=1.0, theta_resolution=128, phi_resolution=64)
    sphere.texture_map_to_sphere(inplace=True)
    tangents = vtk.vtkPolyDataTangents()
    tangents.SetInputData(sphere)
    tangents.Update()
    mesh = pv.wrap(tangents.GetOutput())
    mesh.point_data.active_normals_name = "Normals"  # vtkPolyDataTangents drops the active normals
    texture = pv.Texture(np.ascontiguousarray(_normal_texture()))

    plotter = pv.Plotter(off_screen=True, window_size=[size, size], lighting="none")
    actor = plotter.add_mesh(mesh, color=(0.93, 0.72, 0.50), smooth_shading=True)
    actor.GetProperty().SetNormalTexture(texture)
    light = pv.Light(light_type="scene light")
    plotter.add_light(light)
    plotter.show(auto_close=False)
    window = plotter.render_window
    times = []
    try:
        for i in range(frames + 3):
            a = np.radians(-60.0 + 7.0 * i)
            light.position = (3 * np.cos(a), 3 * np.sin(a), 2.0)
            t = time.perf_counter()
            window.Render()
            window.WaitForCompletion()
            if i >= 3:  # the first frames compile shaders and upload the texture
                times.append(time.perf_counter() - t)
    finally:
        plotter.close()
    return 1e3 * statistics.median(times)
