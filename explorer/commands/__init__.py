"""Command modules of the ``bump-explorer`` CLI: each has ``configure(parser)`` and ``run(args)``."""
