"""Benchmarks that print measured figures (medians and ratios from one run).

Each benchmark is a module of :mod:`explorer.bench` with ``configure(parser)`` and ``run(args)``.
"""

from __future__ import annotations

import argparse
import importlib

BENCHES = {
    "render": "rasterization and re-shading per technique against the memory floor",
    "app": "slider change to both viewports redrawn, against VTK's bare redraw",
    "trade": "speed/accuracy trade of every technique and option, with tables and a plot",
    "sweep": "stability sweep: every parameter at its extremes, counting NaN/inf failures",
    "serve": "simulated students on the classroom server: event to updated image, CPU, memory, errors",
}


def configure(p: argparse.ArgumentParser) -> None:
    sub = p.add_subparsers(dest="bench", metavar="BENCH", required=True)
    for name, help_ in BENCHES.items():
        mod = importlib.import_module(f"explorer.bench.{name}")
        q = sub.add_parser(name, help=help_, description=help_)
        mod.configure(q)
        q.set_defaults(_bench=mod)


def run(args: argparse.Namespace) -> int:
    return args._bench.run(args)
