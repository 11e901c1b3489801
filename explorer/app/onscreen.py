"""Keeping the arrows at the probe and their labels on screen (pure; no VTK).

Two rules of the 3D view, computed with the scene's own camera
(:class:`explorer.render.camera.Camera`, the camera both views use):

* :func:`fit_scale`: the arrows are drawn to scale, but at a large amplitude N' and D
  grow past the edge of the view. The largest factor k <= 1 for which every arrow's
  tip (and room for its label) stays inside the viewport is found by a batched
  bisection (a grid of scales projected at once, three times); the
  arrows are drawn k times their lecture length and the legend says so. The camera is
  never moved for the arrows (the CPU image renders exactly the scene's camera). k
  never goes below a ``floor`` (the 3D view's: N at least :data:`READABLE_LABELS`
  label heights long on screen): where even that does not fit (a probe panned to
  the edge or out of the view) the arrows leave the view and the legend says so
  (:func:`tips_inside`).
* :func:`place_labels`: each label goes near its arrow's tip, at the first of a ring
  of candidate spots where its box overlaps no label placed before it (labels are
  placed in a fixed order of importance), touches no drawn arrow (shaft or head,
  :func:`box_hits_segment`) and stays inside the viewport; with no such spot it takes
  the one that costs least.

Positions are in *picture pixels* (x right, y down from the picture's top-left, the
convention of :meth:`Camera.project`); the viewport may extend beyond the picture
(``bounds``), as it does when the views take the free height of the window.
"""

from __future__ import annotations

import numpy as np

Box = tuple[float, float, float, float]  # x0, y0, x1, y1 in picture pixels (y down)

MIN_SCALE = 0.05
READABLE_LABELS = 2.0  # the shortest N the 3D view draws, in label heights on screen (fit_scale's floor there)
LABEL_ORDER = ("N'", "N", "D", "exact", "L", "Ou", "Ov")


def project(camera, points, picture: tuple[float, float]) -> np.ndarray:
    """World points (K, 3) -> (K, 2) picture pixels of a ``picture`` = (width, height) view of ``camera``."""
    x, y, _ = camera.project(np.asarray(points, dtype=np.float64), picture[0], picture[1])
    return np.stack((np.asarray(x, dtype=np.float64), np.asarray(y, dtype=np.float64)), axis=-1)


def _tips_inside(camera, starts: dict, vectors: dict, picture, bounds: Box, margin: float):
    """ks (m,) -> (m,) whether every arrow's tip and start at scale k is inside ``bounds`` less ``margin``
    (all arrows scaled about ``starts["N"]``, or the first start given, as :func:`fit_scale` says)."""
    names = list(vectors)
    origin = np.asarray(starts.get("N", starts[names[0]]), dtype=np.float64)
    rel_start = np.array([np.asarray(starts[n], dtype=np.float64) - origin for n in names])
    vec = np.array([np.asarray(vectors[n], dtype=np.float64) for n in names])
    x0, y0, x1, y1 = bounds
    x0, y0, x1, y1 = x0 + margin, y0 + margin, x1 - margin, y1 - margin

    def fits(ks):
        ks = np.asarray(ks, dtype=np.float64)[:, None, None]
        points = np.concatenate((origin + ks * (rel_start + vec), origin + ks * rel_start), axis=1)
        p = project(camera, points.reshape(-1, 3), picture).reshape(len(ks), -1, 2)
        return np.all((p[..., 0] >= x0) & (p[..., 0] <= x1) & (p[..., 1] >= y0) & (p[..., 1] <= y1), axis=1)

    return fits


def tips_inside(camera, starts: dict, vectors: dict, picture: tuple[float, float], bounds: Box, k: float,
                margin: float = 0.0) -> bool:
    """Whether the arrows drawn k times their length (as :func:`fit_scale` scales them) stay inside ``bounds``."""
    return not vectors or bool(_tips_inside(camera, starts, vectors, picture, bounds, margin)([k])[0])


def fit_scale(camera, starts: dict, vectors: dict, picture: tuple[float, float], bounds: Box,
              margin: float = 0.0, rounds: int = 3, grid: int = 32, floor: float = MIN_SCALE) -> float:
    """The largest k in [``floor``, 1] with every ``starts[n] + k * vectors[n]`` inside ``bounds``
    (``floor`` when none is: the arrows then leave the view, see :func:`tips_inside`).

    Parameters
    ----------
    camera : Camera
    starts, vectors : dict
        Arrow name -> (3,) world start and (3,) world vector at scale 1. A start that
        depends on another arrow (D starts at N's tip) is given at scale 1 and scaled
        about the first arrow's start with it: all arrows of one probe share the origin
        ``starts["N"]`` (or the first start given) as the centre of the scaling.
    picture : (width, height)
        Size in pixels of the picture the camera frames.
    bounds : Box
        The viewport in picture pixels (it may extend beyond the picture).
    margin : float
        Pixels kept free inside ``bounds`` (room for a label beside a tip).
    rounds, grid : int
        The search: ``rounds`` times, ``grid`` scales evenly between the last that fits
        and the first that does not, all projected at once (a bisection ``rounds``
        log2(grid + 1) steps deep, in ``rounds`` numpy calls: k to 3e-5).
    floor : float
        The smallest k returned (at most 1): below it the arrows would be too short to read.
    """
    if not vectors:
        return 1.0
    floor = min(1.0, max(MIN_SCALE, float(floor)))
    fits = _tips_inside(camera, starts, vectors, picture, bounds, margin)  # (m,) scales -> (m,) all inside
    ends = fits([1.0, floor])
    if ends[0]:
        return 1.0
    if not ends[1]:
        return floor
    lo, hi = floor, 1.0  # fits at lo, not at hi
    for _ in range(rounds):
        ks = np.linspace(lo, hi, grid + 2)[1:-1]
        ok = fits(ks)
        first = int(np.argmin(ok)) if not ok.all() else grid  # the first that does not fit
        lo, hi = (ks[first - 1] if first else lo), (ks[first] if first < grid else hi)
    return float(lo)


def _overlap(a: Box, b: Box) -> float:
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return w * h if w > 0 and h > 0 else 0.0


def _outside(box: Box, bounds: Box) -> float:
    inner = _overlap(box, bounds)
    return (box[2] - box[0]) * (box[3] - box[1]) - inner


def place_labels(anchors: dict, directions: dict, sizes: dict, bounds: Box, avoid=(), segments=None) -> dict:
    """Label boxes that do not overlap each other nor cover an arrow: name -> Box (picture pixels).

    Parameters
    ----------
    anchors : dict
        Name -> (x, y): the arrow's tip on screen (D: its middle).
    directions : dict
        Name -> (dx, dy): the arrow's direction on screen (the first candidate spot lies
        beyond the tip along it).
    sizes : dict
        Name -> (width, height) of the label's box in pixels.
    bounds : Box
        The viewport; boxes stay inside it where they can.
    avoid : sequence of Box
        Boxes no label may cover (the probe's dot).
    segments : dict or None
        Arrow name -> a :data:`Segment` or a list of them (shaft and head): what is drawn
        of every arrow, which no label may touch (:func:`box_hits_segment`). A candidate
        spot that touches one costs as much as covering a whole label.
    """
    placed: dict = {}
    taken = list(avoid)
    drawn = [seg for v in (segments or {}).values() for seg in _segments(v)]
    order = [n for n in LABEL_ORDER if n in anchors] + [n for n in anchors if n not in LABEL_ORDER]
    for name in order:
        ax, ay = (float(c) for c in anchors[name])
        w, h = sizes[name]
        d = np.asarray(directions.get(name, (0.0, -1.0)), dtype=np.float64)
        n = float(np.hypot(*d))
        d = d / n if n > 1e-9 else np.array([0.0, -1.0])
        reach = 0.5 * np.hypot(w, h) + 0.15 * h
        angles = np.arctan2(d[1], d[0]) + np.radians([0, 35, -35, 70, -70, 110, -110, 145, -145, 180])
        best, best_cost = None, np.inf
        for r in (reach, 1.6 * reach, 2.3 * reach, 3.2 * reach, 4.4 * reach):
            for a in angles:
                cx, cy = ax + r * np.cos(a), ay + r * np.sin(a)
                box = (cx - w / 2, cy - h / 2, cx + w / 2, cy + h / 2)
                cost = sum(_overlap(box, t) for t in taken) + 2.0 * _outside(box, bounds)
                cost += w * h * sum(box_hits_segment(box, seg) for seg in drawn)
                if cost < best_cost - 1e-9:
                    best, best_cost = box, cost
                if cost == 0:
                    break
            if best_cost == 0:
                break
        placed[name] = best
        taken.append(best)
    return placed


def boxes_overlap(boxes) -> list[tuple[str, str]]:
    """Pairs of names whose boxes overlap (for tests and checks)."""
    items = list(boxes.items())
    return [(a, b) for i, (a, ba) in enumerate(items) for b, bb in items[i + 1:] if _overlap(ba, bb) > 0]


Segment = tuple[tuple[float, float], tuple[float, float], float]  # start (x, y), tip (x, y), half width, pixels


def box_hits_segment(box: Box, segment: Segment) -> bool:
    """Whether ``box`` touches a drawn arrow: the segment start-tip thickened by its half width.

    The box is grown by the half width and the segment clipped against it (Liang-Barsky):
    the two meet exactly when some point of the segment lies within that distance of the
    box, measured per axis.
    """
    (sx, sy), (tx, ty), half = segment
    x0, y0, x1, y1 = box[0] - half, box[1] - half, box[2] + half, box[3] + half
    dx, dy = tx - sx, ty - sy
    lo, hi = 0.0, 1.0
    for p, q in ((-dx, sx - x0), (dx, x1 - sx), (-dy, sy - y0), (dy, y1 - sy)):
        if abs(p) < 1e-12:
            if q < 0:
                return False
            continue
        r = q / p
        if p < 0:
            lo = max(lo, r)
        else:
            hi = min(hi, r)
        if lo > hi:
            return False
    return True


def _segments(value) -> list:
    """A :data:`Segment` or a list of them -> a list of them."""
    return list(value) if isinstance(value, list) else [value]


def label_arrow_hits(boxes: dict, arrows: dict) -> list[tuple[str, str]]:
    """(label, arrow) pairs where a label's box covers an arrow's shaft or head.

    Parameters
    ----------
    boxes : dict
        Label name -> Box, in the same pixels as the arrows.
    arrows : dict
        Arrow name -> Segment: its start and tip on screen and the half width of what is
        drawn there (the head's half width covers the shaft's too); or a list of
        Segments (the shaft with its half width, the head with its own).
    """
    return [(label, arrow) for label, box in boxes.items() for arrow, segs in arrows.items()
            if any(box_hits_segment(box, seg) for seg in _segments(segs))]
