"""Render one scene on the CPU to a PNG (every technique of the lecture).

Examples::

    bump-explorer render                                   # a good-looking default picture
    bump-explorer render --surface plane --camera top --height waves --k 4 --technique normal-map -o nm.png
    bump-explorer render --technique emboss --elevation 80 --error-map -o emboss.png
"""

from __future__ import annotations

import argparse
import numpy as np

from ..options import UsageError, add_scene_options, check_output, scene_from_args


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


def run(args: argparse.Namespace) -> int:
    from ..render import Renderer
    from ..render.image import error_heatmap, write_png

    scene = scene_from_args(args)
    out = check_output(args.output, (".png",), "output")
    extras = []
    if args.save_buffers:
        extras.append(check_output(args.save_buffers, (".npz",), "buffer file"))
    if args.export_mesh:
        extras.append(check_output(args.export_mesh, (".obj", ".ply"), "mesh file"))
    if args.export_normal_map:
        extras.append(check_output(args.export_normal_map, (".png",), "normal map"))

    frame = Renderer().render(scene)  # every input error surfaces here, before anything is written
    if args.error_map:
        if frame.error_deg is None:
            why = "a mesh has no exact displaced normal" if scene.surface == "mesh" else f"technique {scene.technique!r} has no normal"
            raise UsageError(f"no error map: {why}")
        image = error_heatmap(frame.raster.scatter(frame.error_deg), frame.mask)
    else:
        image = frame.rgb
    if not np.all(np.isfinite(image)):
        raise UsageError("the render produced non-finite values")  # never write a NaN image
    write_png(out, image)
    if args.save_buffers:
        np.savez_compressed(args.save_buffers, **frame.buffers())
    if args.export_mesh:
        from ..render.mesh import export_mesh

        export_mesh(frame.context.displaced_mesh, args.export_mesh)
    if args.export_normal_map:
        from ..representations import encode_rgb8

        write_png(args.export_normal_map, encode_rgb8(frame.context.normal_map.texels, "opengl"))
    err = "" if frame.error_deg is None else f", error mean {frame.error_deg.mean():.3f} deg, max {frame.error_deg.max():.2f} deg"
    print(f"wrote {out} ({scene.size[0]}x{scene.size[1]}, {scene.surface}, {scene.height}, {scene.technique}, "
          f"a={scene.effective_amplitude:g}{err})")
    return 0
