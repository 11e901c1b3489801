"""List or run the scripted lessons (one per idea of the lecture), headless to screenshots.

Examples::

    bump-explorer lesson list
    bump-explorer lesson run all --out slides/            # 1280x720 PNGs and slides/index.md
    bump-explorer lesson run all --out slides/ --deck pdf --deck html   # and slides/deck.pdf, slides/deck.html
    bump-explorer lesson run new-normal emboss --out handout --size 640 --index html
    bump-explorer lesson show emboss                      # live in the app: n next step, b back
    bump-explorer lesson show emboss --step 3 --screenshot emboss3.png   # headless

Each lesson writes ``DIR/NN-name/KK-step.png``; the index lists every screenshot with
its caption and formula. The same lessons can be stepped through live in the app
(n: next step, b: previous), with the caption on screen.
"""

from __future__ import annotations

import argparse
import sys

from ..interrupts import deferred_interrupts, terminate_as_interrupt
from ..options import UsageError, _size, check_output, require_display, window_size


def configure(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.description = __doc__
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    sub.add_parser("list", help="list the lessons in the lecture's order")
    r = sub.add_parser("run", help="render lessons headless to PNG screenshots with an index")
    r.add_argument("names", nargs="+", metavar="NAME|all", help="lesson names or numbers, or all")
    r.add_argument("--out", required=True, metavar="DIR", help="output folder (created if missing)")
    r.add_argument("--size", type=_size, metavar="W|WxH",
                   help="screenshot size (default 1280, i.e. 1280x720; W alone gives 16:9)")
    r.add_argument("--index", choices=("md", "html"), default="md", help="index format: Markdown (default) or HTML")
    r.add_argument("--deck", choices=("pdf", "html"), action="append", default=[],
                   help="also write a slide deck: DIR/deck.pdf (a page per snapshot) or DIR/deck.html "
                        "(arrow keys step; works offline); give it twice for both")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    s = sub.add_parser("show", help="step through a lesson live in the app (n: next, b: back)")
    s.add_argument("name", metavar="NAME", help="lesson name or number")
    s.add_argument("--step", type=int, default=1, help="start at this step (1-based)")
    s.add_argument("--screenshot", metavar="FILE.png", help="render that step off screen to a PNG and exit")
    s.add_argument("--window-size", "--window", dest="window", type=window_size, default=(1400, 860), metavar="WxH",
                   help="window size, 200x150 to 8192x8192 (default 1400x860; --window is the same)")
    s.add_argument("--projector", action="store_true",
                   help="every text and the arrows 1.3x their desk size, for a room (the widgets take more rows)")


def run(args: argparse.Namespace) -> int:
    from ..lesson import discover, run_lessons
    from ..lesson.runner import select

    if args.action == "list":
        for c in discover():
            n = len(c().steps())
            print(f"{c.number:2d}  {c.name:<16} {c.title}  ({n} snapshots; slide: {c.slide})")
        return 0
    if args.action == "show":
        return show(args)
    classes = select(args.names)
    with terminate_as_interrupt():  # SIGTERM like Ctrl-C: run_lessons removes its temporary folder on both
        shots = run_lessons(classes, args.out, size=args.size, index=args.index, progress=not args.quiet,
                            deck=args.deck)
    if not shots:
        raise UsageError("no snapshots were rendered")
    out = args.out.rstrip("/") or "/"
    decks = "".join(f", {out}/deck.{fmt}" for fmt in dict.fromkeys(args.deck))
    print(f"wrote {len(shots)} screenshots of {len(classes)} lesson(s) and {out}/index.{args.index}{decks}",
          file=sys.stdout)
    return 0


def show(args: argparse.Namespace) -> int:
    from ..app.window import has_display
    from ..lesson import find
    from ..lesson.live import open_lesson

    cls = find(args.name)  # an unknown name fails here, before any window opens
    n = len(cls().steps())
    if not 1 <= args.step <= n:
        raise UsageError(f"lesson {cls.name!r} has steps 1..{n}, got --step {args.step}")
    if args.screenshot:
        check_output(args.screenshot, (".png",), "screenshot")
    elif not has_display():
        raise UsageError("no display to open a window on; use --screenshot FILE.png to render headless")
    else:
        require_display()
    if args.screenshot:
        from ..render.image import write_png

        with terminate_as_interrupt():
            with deferred_interrupts():  # the off-screen frame finishes, then a signal acts, before anything is written
                ex, stepper = open_lesson(cls.name, window_size=args.window, off_screen=True, step=args.step,
                                          projector=args.projector)
                try:
                    image = ex.screenshot()
                finally:
                    ex.close()
            write_png(args.screenshot, image)
        print(f"wrote {args.screenshot} ({cls.name}, step {stepper.index + 1}/{len(stepper.steps)}: "
              f"{stepper.current.name})")
        return 0
    ex, stepper = open_lesson(cls.name, window_size=args.window, off_screen=False, step=args.step,
                                  projector=args.projector)
    try:
        print(f"{cls.number}. {cls.title}: n next step, b previous step, r the first, q quits ({n} steps)")
        ex.show()
    finally:
        ex.close()
    return 0
