"""Label boxes against drawn arrows (explorer.app.onscreen.box_hits_segment): closed cases and a brute-force check."""

import numpy as np

from explorer.app.onscreen import box_hits_segment, label_arrow_hits


def test_a_segment_through_crossing_or_beside_a_box():
    box = (10.0, 10.0, 20.0, 20.0)
    assert box_hits_segment(box, ((0, 15), (30, 15), 0.0))  # straight through
    assert box_hits_segment(box, ((12, 12), (13, 13), 0.0))  # wholly inside
    assert not box_hits_segment(box, ((0, 0), (5, 30), 0.0))  # beside it
    assert not box_hits_segment(box, ((0, 25), (30, 25), 2.0))  # 5 px below, half width 2
    assert box_hits_segment(box, ((0, 25), (30, 25), 5.5))  # the same shaft, drawn 11 px wide
    assert not box_hits_segment(box, ((0, 0), (9, 40), 0.0))  # vertical, left of it
    assert box_hits_segment(box, ((15, 0), (15, 5), 5.0))  # a stub whose head reaches the box


def test_agrees_with_dense_sampling_of_the_segment():
    rng = np.random.default_rng(3)
    for _ in range(400):
        x0, x1 = np.sort(rng.uniform(0, 50, 2))
        y0, y1 = np.sort(rng.uniform(0, 50, 2))
        box = (x0, y0, x1, y1)
        s, t, half = rng.uniform(-10, 60, 2), rng.uniform(-10, 60, 2), rng.uniform(0, 4)
        p = s + np.linspace(0, 1, 20001)[:, None] * (t - s)
        gap = np.maximum(np.maximum(x0 - p[:, 0], p[:, 0] - x1), np.maximum(y0 - p[:, 1], p[:, 1] - y1))
        d = gap.min()
        if abs(d - half) < 0.01:  # too close to call by sampling
            continue
        assert box_hits_segment(box, (tuple(s), tuple(t), half)) == (d <= half)


def test_label_arrow_hits_names_each_pair():
    boxes = {"L": (0, 0, 10, 10), "N": (100, 100, 110, 110)}
    arrows = {"N'": ((5, -20), (5, 40), 1.0), "Ou": ((200, 0), (300, 0), 1.0)}
    assert label_arrow_hits(boxes, arrows) == [("L", "N'")]
