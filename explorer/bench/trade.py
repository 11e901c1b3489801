"""Placeholder: this benchmark is being written."""


def configure(p):
    pass


def run(args):
    raise ValueError("this benchmark is not available yet")
