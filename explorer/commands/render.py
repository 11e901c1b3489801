"""Render one scene on the CPU to a PNG (every technique of the lecture).

Examples::

    bump-explorer render                                   # a good-looking default picture
    bump-explorer render --surface plane --camera top --height waves --k 4 --technique normal-map -o nm.png
    bump-explorer render --technique emboss --elevation 80 -o emboss.png
    bump-explorer render --technique normal-map --error-map -o nm-error.png   # angle error, bar up to p99
    bump-explorer render --mesh pebble --height gravel -o pebble.png          # the bundled mesh, by name
    bump-explorer render --preset classroom -o classroom.png                  # a bundled preset, by name
"""

from __future__ import annotations

import argparse

import numpy as np

from ..options import UsageError, add_scene_options, check_distinct, check_output, scene_from_args


def configure(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.description = __doc__
    add_scene_options(p)
    g = p.add_argument_group("output")
    g.add_argument("-o", "--output", default="bump.png", metavar="FILE.png", help="output PNG (default bump.png)")
    g.add_argument("--error-map", action="store_true", help="write the angle error against the exact displaced normal as a heat map instead")
    g.add_argument("--save-buffers", metavar="FILE.npz", help="also save per-pixel u, v, N, N', N.L and mask")
    g.add_argument("--export-mesh", metavar="FILE.obj|ply", help="also export the truly displaced surface as a mesh")
    g.add_argument("--export-normal-map", metavar="FILE.png", help="also export the baked tangent-space normal map (OpenGL, +Y green)")


def _check_outputs(args) -> list:
    """Every output path checked before any work, companions included: (kind, path) pairs."""
    from ..render.mesh import companion_paths

    outputs = [("image", check_output(args.output, (".png",), "output"))]
    if args.save_buffers:
        outputs.append(("buffers", check_output(args.save_buffers, (".npz",), "buffer file")))
    if args.export_mesh:
        outputs.append(("mesh", check_output(args.export_mesh, (".obj", ".ply"), "mesh file")))
        outputs += [("companion", check_output(c, (c.suffix,), "mesh material file"))
                    for c in companion_paths(args.export_mesh)]
    if args.export_normal_map:
        outputs.append(("normal map", check_output(args.export_normal_map, (".png",), "normal map")))
    check_distinct(p for _, p in outputs)
    return outputs


def _summary(scene, frame) -> str:
    """The confirmation's scene part: size, surface, height, technique, amplitude and the error (or no coverage)."""
    err = frame.error_deg
    if not len(frame.raster.index):
        tail = ", no pixel covered: the surface is outside the view or falls between pixel centres"
    elif err is None or not np.size(err):
        tail = ""
    else:
        tail = f", error mean {float(np.mean(err)):.3f} deg, max {float(np.max(err)):.2f} deg"
    spp = f", {scene.samples}x{scene.samples} samples" if scene.samples > 1 else ""
    return (f"{scene.size[0]}x{scene.size[1]}{spp}, {scene.surface}, {scene.height}, {scene.technique}, "
            f"a={scene.effective_amplitude:g}{tail}")


def _file_bytes(outputs, frame, image) -> dict:
    """Every output file's bytes, in memory, in the order of ``outputs`` (the mesh followed by its companions)."""
    from ..outputs import npz_bytes
    from ..render.image import png_bytes

    files = {}
    for kind, path in outputs:
        if kind == "image":
            files[path] = png_bytes(image)
        elif kind == "buffers":
            files[path] = npz_bytes(**frame.buffers())
        elif kind == "mesh":
            from ..render.mesh import mesh_files

            files.update(mesh_files(frame.context.displaced_mesh, path))
        elif kind == "normal map":
            from ..representations import encode_rgb8

            files[path] = png_bytes(encode_rgb8(frame.context.normal_map.texels, "opengl"))
    return files


def run(args: argparse.Namespace) -> int:
    from ..interrupts import terminate_as_interrupt
    from ..outputs import write_files
    from ..render import Renderer
    from ..render.context import ONE_SHOT_PIXELS
    from ..render.image import error_heatmap

    scene = scene_from_args(args)
    outputs = _check_outputs(args)
    with terminate_as_interrupt():
        # One picture: below ONE_SHOT_PIXELS numpy draws it sooner than numba starts up.
        compiled = scene.size[0] * scene.size[1] * scene.samples ** 2 > ONE_SHOT_PIXELS  # samples are pixels
        frame = Renderer(compiled=compiled).render(scene)  # every input error surfaces here, before anything is written
        if args.error_map:
            if frame.error_deg is None:
                why = "a mesh has no exact displaced normal" if scene.surface == "mesh" else f"technique {scene.technique!r} has no normal"
                raise UsageError(f"no error map: {why}")
            image = error_heatmap(frame.raster.scatter(frame.error_deg), frame.mask)
        else:
            image = frame.rgb
        if not np.all(np.isfinite(image)):
            raise UsageError("the render produced non-finite values")  # never write a NaN image
        written = write_files(_file_bytes(outputs, frame, image))  # all together, or none
    also = f"; also wrote {', '.join(str(p) for p in written[1:])}" if len(written) > 1 else ""
    print(f"wrote {written[0]} ({_summary(scene, frame)}){also}")
    return 0
