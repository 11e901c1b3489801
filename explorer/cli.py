"""The ``bump-explorer`` command line.

Each command lives in a module of :mod:`explorer.commands` with two functions:
``configure(parser)`` declares its options and ``run(args) -> int`` does the work.
Modules import VTK, PyVista or numba only inside ``run``, so ``--help`` and the CPU
commands stay quick. Bad input raises :class:`~explorer.options.UsageError` or
``ValueError`` and is reported here as one line on stderr with exit status 2.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

from .interrupts import Terminated
from .options import UsageError

# command name -> (module under explorer.commands, one-line help)
COMMANDS = {
    "render": ("render", "render one scene on the CPU to a PNG"),
    "explore": ("explore", "open the interactive explorer (or --screenshot it headless)"),
    "lesson": ("lesson", "list or run the scripted lessons"),
    "serve": ("serve", "serve the explorer to a class: one page per student, in any browser"),
    "bench": ("bench", "benchmarks that print measured figures"),
}


class OneLineParser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line on stderr (and exit status 2), without the usage dump.

    A value in exponent notation (``--amplitude -1e-3``) is a negative number, as ``-0.001`` is, not an
    unknown option (argparse's own pattern knows only ``-1`` and ``-.5``).
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = re.compile(r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$")

    def error(self, message):
        self.exit(2, f"bump-explorer: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
        prog="bump-explorer",
        description="An interactive, classroom-grade explorer of bump mapping. "
        "With no command it opens the explorer window (or explains how to render headless).",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (module, help_) in COMMANDS.items():
        mod = importlib.import_module(f"explorer.commands.{module}")
        p = sub.add_parser(name, help=help_, description=(mod.__doc__ or help_).strip().splitlines()[0])
        mod.configure(p)
        p.set_defaults(_module=mod)
    return parser


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit status (0 ok, 2 bad input)."""
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser()
    args = parser.parse_args(argv)  # argparse itself exits 2 with one usage line on bad syntax
    mod = getattr(args, "_module", None)
    if mod is None:
        from .commands import explore

        mod = explore
        args = parser.parse_args(["explore"])
    try:
        return int(mod.run(args) or 0)
    except (UsageError, ValueError, OSError) as exc:
        msg = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        print(f"bump-explorer: error: {msg}", file=sys.stderr)
        return 2
    except Terminated:  # SIGTERM, where a command asked to clean up on it (explorer.interrupts)
        return 143
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
