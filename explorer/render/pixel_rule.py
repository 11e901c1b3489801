"""The pixel rule: which pixels a triangle covers, and which triangle a pixel keeps.

Pixel (column i, row j) has its centre at (i + :data:`CENTRE`, j + :data:`CENTRE`) in screen units.
A triangle's candidate pixels are those whose centres fall in its screen box,
``ceil(min - CENTRE) .. floor(max - CENTRE)``. A centre is inside where each of its three
barycentrics (edge functions over the signed doubled area, ``b2 = 1 - b0 - b1``) is at least
:data:`INSIDE`, so a centre on a shared edge is covered by both triangles. A triangle with
``|area| <=`` :data:`MIN_AREA`, or with a corner at a view depth ``<=`` :data:`MIN_DEPTH`, is dropped.
Of the triangles covering a pixel the nearest wins, and on equal depth the lowest triangle index.

:func:`explorer.render.raster.rasterize_reference` is this rule in numpy; the compiled rasterizer
(:mod:`explorer.render.fast.raster_kernels`) takes the same decisions with the same constants.
"""

CENTRE = 0.5
"""Offset of a pixel's centre from its corner, in pixels."""

INSIDE = -1e-9
"""Least barycentric of a covered centre (slightly negative: a centre on an edge is inside)."""

MIN_AREA = 1e-12
"""Triangles whose signed doubled screen area is at most this in magnitude are dropped."""

MIN_DEPTH = 1e-6
"""Triangles with a corner at or nearer than this view depth are dropped."""
