"""Open the interactive explorer window (placeholder being written)."""


def configure(p):
    from ..options import add_scene_options

    add_scene_options(p)
    p.add_argument("--screenshot", metavar="FILE.png")


def run(args):
    raise ValueError("the explorer app is not available yet")
