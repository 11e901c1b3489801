"""The same-machine speed peer: VTK's own normal mapping, one frame with the light moved.

Every speed figure of the benchmarks is also printed as a ratio to this frame,
measured in the same process and run: these machines are shared and noisy, and
only ratios measured side by side mean anything. The peer is what a GPU path would
do for the same picture: a UV sphere of 128 x 64 quads with a 2048 x 1024
tangent-space normal texture (``vtkProperty`` normal texture, tangents from
``vtkPolyDataTangents``, the active normals set again after it), 512 x 512, off
screen, the light moved every frame, ``Render()`` timed until the GPU is done.
Under Mesa's llvmpipe that is software rasterization on the same cores as ours.

The frame asks for 8 samples a pixel (:data:`PEER_MULTI_SAMPLES`), as PyVista's default
theme does and as the benchmarks' peer always has (Mesa's llvmpipe gives 4); under
llvmpipe that multisampling makes the frame several times dearer (``bench render`` prints
both). Our CPU image takes one sample a pixel and the app's window draws
without multisampling, so ``bench render`` also times the frame with one sample
(``multi_samples=0``), the like-for-like peer, and prints the goals' figures against both.
"""

from __future__ import annotations

import statistics
import time

import numpy as np

PEER_MULTI_SAMPLES = 8
"""Samples a pixel of the peer frame: PyVista's default theme (set explicitly, so a theme change moves no ratio)."""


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


def offscreen_plotter(size: int, multi_samples: int, **kwargs):
    """An off-screen ``size`` x ``size`` PyVista plotter drawing with ``multi_samples`` samples a pixel (0: one),
    whatever the theme says."""
    import os

    os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    import pyvista as pv

    plotter = pv.Plotter(off_screen=True, window_size=[size, size], **kwargs)
    plotter.render_window.SetMultiSamples(int(multi_samples))  # before the first render makes the framebuffer
    return plotter


def peer_frame(size: int = 512, frames: int = 30, multi_samples: int = PEER_MULTI_SAMPLES) -> tuple[float, int]:
    """Median milliseconds of one normal-mapped VTK frame with the light moved (see the module docs),
    ``multi_samples`` samples a pixel asked (0: one), and the samples the OpenGL gave (it may give fewer)."""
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

    plotter = offscreen_plotter(size, multi_samples, lighting="none")
    actor = plotter.add_mesh(mesh, color=(0.93, 0.72, 0.50), smooth_shading=True)
    actor.GetProperty().SetNormalTexture(texture)
    light = pv.Light(light_type="scene light")
    plotter.add_light(light)

    def move_light(i):
        a = np.radians(-60.0 + 7.0 * i)
        light.position = (3 * np.cos(a), 3 * np.sin(a), 2.0)

    return _median_frame(plotter, move_light, frames)


def peer_frame_ms(size: int = 512, frames: int = 30, multi_samples: int = PEER_MULTI_SAMPLES) -> float:
    """Milliseconds of :func:`peer_frame`."""
    return peer_frame(size, frames, multi_samples)[0]


def mesh_frame_ms(positions, faces, camera, size: int = 512, frames: int = 15, multi_samples: int = 0) -> float:
    """Median milliseconds of VTK drawing ``faces`` over ``positions`` seen by ``camera`` (our look-at), the
    camera turned a little every frame, back faces culled, lit flat: what it costs VTK to rasterize
    the triangles the CPU rasterizer takes (the same mesh, camera and image size, one sample a pixel by
    default, as ours), under the same OpenGL."""
    import pyvista as pv

    mesh = pv.PolyData.from_regular_faces(np.asarray(positions, dtype=np.float64), np.asarray(faces, dtype=np.int64))
    plotter = offscreen_plotter(size, multi_samples)
    actor = plotter.add_mesh(mesh, color=(0.93, 0.72, 0.50))
    actor.GetProperty().BackfaceCullingOn()
    cam = plotter.camera
    cam.focal_point, cam.up, cam.view_angle = camera.target, camera.up, camera.fov_deg
    eye, target = np.asarray(camera.eye), np.asarray(camera.target)

    def orbit(i):  # an orbit step about the vertical through the target
        a = np.radians(0.5 * i)
        ex, ey, ez = eye - target
        cam.position = tuple(target + (ex * np.cos(a) - ey * np.sin(a), ex * np.sin(a) + ey * np.cos(a), ez))
        plotter.renderer.ResetCameraClippingRange()

    return _median_frame(plotter, orbit, frames)[0]


def _median_frame(plotter, change, frames: int) -> tuple[float, int]:
    """Median milliseconds of ``frames`` redraws of ``plotter``, each after ``change(i)``, timed until the GPU is
    done (three frames first, untimed: they compile shaders and upload the data), and the samples a pixel
    the window drew with. Closes the plotter."""
    plotter.show(auto_close=False)
    window = plotter.render_window
    times = []
    try:
        for i in range(frames + 3):
            change(i)
            t = time.perf_counter()
            window.Render()
            window.WaitForCompletion()
            if i >= 3:
                times.append(time.perf_counter() - t)
        samples = window.GetMultiSamples()
    finally:
        plotter.close()
    return 1e3 * statistics.median(times), samples
