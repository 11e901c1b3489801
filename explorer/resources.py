"""The bundled assets by name: ``--mesh pebble``, ``--preset classroom``, wherever the command runs.

The assets live in the checkout's top-level ``assets/`` folder, which ``pyproject.toml``
maps into the installed package as ``explorer._assets`` (a package-dir mapping, so the
same files serve an editable and a normal install; no copies, no symlinks). This
module is the one place that knows where they are. A name is resolved as:

1. an existing file, as given (relative to the current folder);
2. otherwise a bundled asset of that kind: ``pebble`` (or ``pebble.obj``) is
   ``assets/pebble.obj``, ``classroom`` (or ``classroom.toml``) is
   ``assets/presets/classroom.toml``.

Anything else is one clear error naming the bundled choices. Pure Python: no numpy, no VTK.
"""

from __future__ import annotations

import importlib.resources
from pathlib import Path

MESH_SUFFIXES = (".obj", ".ply")


def assets_dir() -> Path:
    """The folder of the bundled assets (the checkout's ``assets/`` or its installed copy)."""
    return Path(str(importlib.resources.files("explorer._assets")))


def asset(relpath: str) -> Path:
    """The path of a bundled file, ``relpath`` relative to the assets folder (it may not exist)."""
    return assets_dir() / relpath


def bundled_meshes() -> list[str]:
    """Names of the bundled meshes (``pebble``), sorted."""
    return sorted(p.stem for p in assets_dir().iterdir() if p.suffix.lower() in MESH_SUFFIXES)


def bundled_presets() -> list[str]:
    """Names of the bundled presets (``classroom``, ...), sorted."""
    folder = assets_dir() / "presets"
    return sorted(p.stem for p in folder.glob("*.toml")) if folder.is_dir() else []


def _resolve(text, folder: Path, suffixes: tuple[str, ...], names: list[str], what: str, plural: str) -> Path:
    given = Path(str(text)).expanduser()
    if given.is_file():
        return given
    if given.parent == Path(".") or str(given.parent) == "":
        stem = given.stem if given.suffix.lower() in suffixes else given.name
        for suffix in suffixes:
            candidate = folder / f"{stem}{suffix}"
            if candidate.is_file():
                return candidate
    choices = ", ".join(names) or "none"
    raise ValueError(f"{what} {str(text)!r} does not exist (bundled {plural} by name: {choices})")


def resolve_mesh(text) -> Path:
    """A mesh file: ``text`` itself if it exists, else the bundled mesh of that name.

    Raises
    ------
    ValueError
        Neither exists; the message lists the bundled meshes.
    """
    return _resolve(text, assets_dir(), MESH_SUFFIXES, bundled_meshes(), "mesh", "meshes")


def resolve_preset(text) -> Path:
    """A TOML preset: ``text`` itself if it exists, else the bundled preset of that name.

    Raises
    ------
    ValueError
        Neither exists; the message lists the bundled presets.
    """
    return _resolve(text, assets_dir() / "presets", (".toml",), bundled_presets(), "preset", "presets")
