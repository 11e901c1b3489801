"""List or run the scripted lessons (placeholder being written)."""


def configure(p):
    pass


def run(args):
    raise ValueError("lessons are not available yet")
