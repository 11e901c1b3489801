"""List or run the scripted lessons (one per idea of the lecture), headless to screenshots.

Examples::

    bump-explorer lesson list
    bump-explorer lesson run all --out slides/            # 1280x720 PNGs and slides/index.md
    bump-explorer lesson run new-normal emboss --out /tmp/l --size 640 --index html

Each lesson writes ``DIR/NN-name/KK-step.png``; the index lists every screenshot with
its caption and formula. The same lessons can be stepped through live in the app
(n: next step, b: previous), with the caption on screen.
"""

from __future__ import annotations

import argparse
import sys

from ..options import UsageError, _size


def configure(p: argparse.ArgumentParser) -> None:
    p.formatter_class = argparse.RawDescriptionHelpFormatter
    p.description = __doc__
    sub = p.add_subparsers(dest="action", metavar="ACTION", required=True)
    sub.add_parser("list", help="list the lessons in the lecture's order")
    r = sub.add_parser("run", help="render lessons headless to PNG screenshots with an index")
    r.add_argument("names", nargs="+", metavar="NAME|all", help="lesson names or numbers, or all")
    r.add_argument("--out", required=True, metavar="DIR", help="output folder (must exist and be writable)")
    r.add_argument("--size", type=_size, metavar="W|WxH", help="screenshot size (default 1280, i.e. 1280x720; W alone gives 16:9)")
    r.add_argument("--index", choices=("md", "html"), default="md", help="index format: Markdown (default) or HTML")
    r.add_argument("--quiet", action="store_true", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    from ..lesson import discover, run_lessons
    from ..lesson.runner import select

    if args.action == "list":
        for c in discover():
            n = len(c().steps())
            print(f"{c.number:2d}  {c.name:<16} {c.title}  ({n} snapshots; slide: {c.slide})")
        return 0
    classes = select(args.names)
    shots = run_lessons(classes, args.out, size=args.size, index=args.index, progress=not args.quiet)
    if not shots:
        raise UsageError("no snapshots were rendered")
    print(f"wrote {len(shots)} screenshots of {len(classes)} lesson(s) and {args.out.rstrip('/')}/index.{args.index}",
          file=sys.stdout)
    return 0
