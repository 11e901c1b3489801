"""Open the interactive explorer: the VTK scene with its vectors beside the live CPU image.

Examples::

    bump-explorer                                        # the window, default scene
    bump-explorer explore --surface torus --height waves --technique normal-map
    bump-explorer explore --screenshot out.png           # the same window, off screen, as a PNG
    bump-explorer explore --screenshot err.png --error-map --window-size 1600x900

Without a display (no DISPLAY or WAYLAND_DISPLAY on Linux) the window cannot open:
the command renders the same window off screen to ``bump-explorer.png`` in the current
folder instead (the headless main job) and says so in one line that points to
``--screenshot`` for another file or scene. ``--force-window`` tries the window anyway; where no X
display answers, the command says so in one line and exits with status 2.
VTK and PyVista are imported only inside :func:`run`.
"""

from __future__ import annotations

import argparse
import sys

from ..options import UsageError, add_scene_options, check_output, require_display, scene_from_args, window_size

HEADLESS_FILE = "bump-explorer.png"
NO_DISPLAY = (f"bump-explorer: no display to open a window on, so it was rendered off screen to {HEADLESS_FILE}; "
              "for another file or scene: bump-explorer explore --screenshot out.png [options]")


def _probe(text: str) -> tuple[float, float]:
    try:
        u, v = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"probe must be U,V, got {text!r}") from None
    if not (0 <= u <= 1 and 0 <= v <= 1):
        raise argparse.ArgumentTypeError(f"probe u and v must be in [0, 1], got {text!r}")
    return u, v


def configure(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.description = __doc__
    add_scene_options(p)
    g = p.add_argument_group("window")
    g.add_argument("--screenshot", metavar="FILE.png", help="render the window off screen to this PNG and exit")
    g.add_argument("--window-size", "--window", type=window_size, metavar="WxH",
                   help="window size in pixels, 200x150 to 8192x8192 (default 1280x680; --window is the same)")
    g.add_argument("--force-window", action="store_true", help="open the window even where no display is detected")
    g.add_argument("--projector", action="store_true",
                   help="every text and the arrows 1.3x their desk size, for a room (the widgets take more rows)")
    g = p.add_argument_group("view")
    g.add_argument("--probe", type=_probe, metavar="U,V", help="where the arrows stand (default: a point on a mortar line)")
    g.add_argument("--no-glyphs", action="store_true", help="hide the arrows at the probe")
    g.add_argument("--field", action="store_true", help="show a field of N' arrows over the surface")
    g.add_argument("--displaced", action="store_true", help="show the surface truly displaced in the 3D view")
    g.add_argument("--texture", choices=("none", "height", "normal"), help="texture on the 3D surface")
    g.add_argument("--error-map", action="store_true", help="show the angle error map instead of the shaded image")
    g.add_argument("--help-overlay", action="store_true", help="show the keyboard help overlay")


def _state(args):
    from ..app.state import AppState, app_scene

    scene = scene_from_args(args, base=app_scene())
    kw = dict(glyphs=not args.no_glyphs, field=args.field, displaced=args.displaced, error_map=args.error_map,
              help=args.help_overlay)
    if args.texture:
        kw["texture"] = args.texture
    if args.probe:
        kw["probe"] = args.probe
    try:
        return AppState(scene=scene, **kw)
    except ValueError as exc:
        raise UsageError(str(exc)) from None


def run(args: argparse.Namespace) -> int:
    from ..app.window import DEFAULT_WINDOW, has_display

    state = _state(args)
    size = args.window_size or DEFAULT_WINDOW
    from ..render.fast.jit import announce_first_compile, first_run

    headless = not args.screenshot and not has_display() and not args.force_window
    if not args.screenshot and not headless:
        require_display()
    announce_first_compile()  # a first run compiles for 20 s before the first picture
    if headless:
        args.screenshot = HEADLESS_FILE
    if args.screenshot:
        out = check_output(args.screenshot, (".png",), "screenshot")
        from ..app.window import Explorer
        from ..interrupts import deferred_interrupts, terminate_as_interrupt

        from ..render.image import write_png

        with terminate_as_interrupt():
            with deferred_interrupts():  # the off-screen frame finishes, then a signal acts, before anything is written
                ex = Explorer(state, window_size=size, off_screen=True, projector=args.projector)
                try:
                    if ex.errors:
                        raise UsageError(ex.errors[0])
                    image = ex.screenshot()
                finally:
                    ex.close()
            write_png(out, image)
        s = state.scene
        if headless:
            print(NO_DISPLAY, file=sys.stderr)
        else:
            print(f"wrote {out} ({size[0]}x{size[1]} window, {s.surface}, {s.height}, {s.technique}, "
                  f"probe u={state.probe[0]:.3f} v={state.probe[1]:.3f})")
        return 0
    from ..app.window import Explorer

    ex = Explorer(state, window_size=size, off_screen=False, projector=args.projector, defer_picture=first_run())
    try:
        ex.show()
    finally:
        ex.close()
    return 0
