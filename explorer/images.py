"""Height images from files and from scikit-image's bundled photographs.

Slide "Bump Mapping Representation": "another way is to represent the bump as a
height field", stored as an image. Reading one is this module's only job: decode
the file (through scikit-image), turn colour into one height per texel, check it,
and hand back the array (:mod:`explorer.heights` makes the height field of it).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .limits import check_heights
from .texture import check_map


def to_gray(img) -> np.ndarray:
    """Heights in [0, 1] from an image: grayscale as is, RGB(A) by luminance.

    8- and 16-bit integers are scaled by their maximum (255, 65535); floats are
    taken as they are. The luminance weights are Rec. 709 (scikit-image's rgb2gray).
    """
    a = np.asarray(img)
    if a.dtype == np.uint8:
        a = a.astype(np.float64) / 255.0
    elif a.dtype == np.uint16:
        a = a.astype(np.float64) / 65535.0
    elif a.dtype.kind in "iu":
        a = a.astype(np.float64) / float(np.iinfo(a.dtype).max)
    elif a.dtype.kind == "b":
        a = a.astype(np.float64)
    elif a.dtype.kind != "f":
        raise ValueError(f"unsupported image dtype {a.dtype}")
    if a.ndim == 3:
        if a.shape[2] == 4:
            a = a[..., :3]  # alpha is not height
        if a.shape[2] == 3:
            a = a[..., 0] * 0.2125 + a[..., 1] * 0.7154 + a[..., 2] * 0.0721
        elif a.shape[2] == 1:
            a = a[..., 0]
        elif a.shape[2] == 2:  # gray + alpha
            a = a[..., 0]
        else:
            raise ValueError(f"unsupported image shape {a.shape}")
    if a.ndim != 2:
        raise ValueError(f"an image must be 2D or 2D with channels, got shape {a.shape}")
    return a


def read_heights(path) -> np.ndarray:
    """Read a PNG or TIFF (through scikit-image) as heights in [0, 1], one per texel (row 0 the image's top).

    Raises
    ------
    ValueError
        If the file is missing, unreadable, empty or holds NaN/inf.
    """
    p = Path(path)
    if not p.is_file():
        raise ValueError(f"height image {str(p)!r} does not exist")
    try:
        from skimage import io

        img = io.imread(str(p))
    except Exception as exc:  # corrupt or unknown format: one clear line, not a traceback
        raise ValueError(f"cannot read height image {str(p)!r}: {type(exc).__name__}: {exc}".splitlines()[0]) from None
    if img is None or np.asarray(img).size == 0:
        raise ValueError(f"height image {str(p)!r} is empty")
    gray = to_gray(img)
    check_map(gray, what=f"height image {p.name}")
    check_heights(gray, what=f"height image {p.name}")
    return gray


# Bundled photographs whose luminance reads the wrong way round as height: the brick
# photo's mortar is light, so its luminance is inverted to set the bricks proud of it.
_INVERTED = ("brick",)


def bundled_heights(name: str) -> np.ndarray:
    """One of scikit-image's bundled textures (brick, gravel, grass) as heights in [0, 1].

    Heights are the photo's luminance, inverted for brick (see ``_INVERTED``).
    """
    gray = to_gray(_bundled_pixels(name))
    return 1.0 - gray if name in _INVERTED else gray


def _bundled_pixels(name: str) -> np.ndarray:
    """The photo's pixels, read straight from scikit-image's data folder with Pillow.

    The same array as ``skimage.data.<name>()`` (a test holds them equal), without
    importing ``skimage.io``, which is slow to import (every command's start-up would pay it); through
    ``skimage.data`` where the file is not in the package.
    """
    from importlib.util import find_spec

    spec = find_spec("skimage")
    path = Path(spec.submodule_search_locations[0]) / "data" / f"{name}.png" if spec else None
    if path is not None and path.is_file():
        from PIL import Image

        with Image.open(path) as img:
            return np.asarray(img)
    from skimage import data

    return getattr(data, name)()
