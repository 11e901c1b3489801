"""Writing all the output files of one command together: every one of them, or none.

A command computes each file's bytes in memory first, then :func:`write_files`
creates any missing folder, stages the files as temporary files beside their
targets and renames them into place only when every one has been staged. A failure while staging (a full disk, a
folder that refuses files) removes the staged files and the folders it created and
leaves every target as it was; an interrupt (Ctrl-C, SIGTERM) is held back while the files are renamed.
Pure Python: no numpy, no VTK.
"""

from __future__ import annotations

import io
import os
import tempfile
from pathlib import Path

from .interrupts import deferred_interrupts


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_files(files: dict) -> list[Path]:
    """Write ``{path: bytes}`` atomically as a set (temporary files, then renames).

    Parameters
    ----------
    files : dict of path-like to bytes
        Every output of the command, in the order they should be named.

    Returns
    -------
    list of Path
        The paths written, in the given order.

    Raises
    ------
    OSError
        From the first file that cannot be staged; no target has been touched then.
    """
    staged: list[tuple[str, Path]] = []
    created: list[Path] = []
    mode = 0o666 & ~_umask()  # mkstemp makes 0600; give the files ordinary permissions
    done = False
    try:
        for path, data in files.items():
            path = Path(path)
            parent = path.parent if str(path.parent) else Path(".")
            created += make_folders(parent)
            fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=parent)
            staged.append((tmp, path))
            with os.fdopen(fd, "wb") as f:
                f.write(data)
            os.chmod(tmp, mode)
        with deferred_interrupts():
            while staged:
                tmp, path = staged[0]
                os.replace(tmp, path)
                staged.pop(0)
        done = True
    finally:
        for tmp, _ in staged:
            Path(tmp).unlink(missing_ok=True)
        if not done:
            remove_folders(created)
    return [Path(p) for p in files]


def make_folders(folder) -> list[Path]:
    """Create ``folder`` and its missing parents; returns the folders created, outermost first.

    Raises
    ------
    OSError
        If one cannot be created (those created before it are removed again).
    """
    missing = []
    folder = Path(folder)
    while not folder.exists():
        missing.append(folder)
        if folder.parent == folder:
            break
        folder = folder.parent
    created: list[Path] = []
    try:
        for f in reversed(missing):
            f.mkdir()
            created.append(f)
    except OSError:
        remove_folders(created)
        raise
    return created


def remove_folders(created) -> None:
    """Remove folders made by :func:`make_folders` (innermost first), where they are still empty."""
    for f in reversed(list(created)):
        try:
            Path(f).rmdir()
        except OSError:
            pass


def npz_bytes(**arrays) -> bytes:
    """The bytes of a compressed ``.npz`` file holding ``arrays`` (as :func:`numpy.savez_compressed`)."""
    import numpy as np

    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()
