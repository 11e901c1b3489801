"""The right view: the CPU image on a numpy buffer, updated in place, with the probe marked.

A ``vtkImageActor`` shows a ``vtkImageData`` whose scalars *are* a numpy uint8 buffer
(no copy). An update writes the new picture into the buffer, rows flipped (VTK's
image row 0 is the bottom, the renderer's is the top), and marks the data modified;
no actor or mesh is re-added per frame. The buffer is re-allocated only when the
picture's size changes. The error map's colour bar is a second, small image actor
laid over the picture's right edge: turning the error map on neither moves nor
shrinks the picture (nor the probe marker on it).

Image pixel (column i, row j from the top) sits at world (i, H - 1 - j); the
camera is orthographic and frames the whole picture in the viewport.
"""

from __future__ import annotations

import numpy as np

from ..render.camera import Camera

MARKER_ON = (0.2, 0.95, 0.95)
MARKER_HIDDEN = (0.55, 0.55, 0.6)


BAR_BACKING = 4  # pixels of the colour bar's backing around its ink
BAR_BACKING_ALPHA = 230


def _backing(ink: np.ndarray, r: int) -> np.ndarray:
    """Boxes behind ``ink`` (H, W): each band of rows holding ink, grown by ``r`` pixels, filled from its
    leftmost to its rightmost ink column (grown by ``r`` too): one box a line of text, one for the bar."""
    h, w = ink.shape
    rows = np.flatnonzero(ink.any(axis=1))
    out = np.zeros_like(ink)
    if len(rows) == 0:
        return out
    breaks = np.flatnonzero(np.diff(rows) > 2 * r) + 1  # bands of rows closer than 2 r join
    for band in np.split(rows, breaks):
        cols = np.flatnonzero(ink[band[0]:band[-1] + 1].any(axis=0))
        out[max(band[0] - r, 0):band[-1] + r + 1, max(cols[0] - r, 0):cols[-1] + r + 1] = True
    return out


def _image_data(width: int, height: int):
    """A (height, width, 4) uint8 RGBA buffer, opaque, and the vtkImageData whose scalars it is (no copy).

    RGBA rather than RGB: Mesa uploads four channels a texel without converting them, a
    quarter less time for a 512 x 512 picture (the image actor is told it is opaque, so
    the alpha channel costs no blending pass).
    """
    import vtk
    from vtkmodules.util.numpy_support import numpy_to_vtk

    pixels = np.zeros((height, width, 4), dtype=np.uint8)
    pixels[..., 3] = 255
    image = vtk.vtkImageData()
    image.SetDimensions(width, height, 1)
    scalars = numpy_to_vtk(pixels.reshape(-1, 4), deep=False)
    scalars.SetName("rgba")
    image.GetPointData().SetScalars(scalars)
    return pixels, image, scalars


class ImageView:
    """The image actor, its buffer and the probe marker."""

    def __init__(self, renderer):
        import vtk

        self.renderer = renderer
        self.actor = vtk.vtkImageActor()
        self.actor.InterpolateOn()
        self.actor.ForceOpaqueOn()  # RGBA pixels, all opaque
        self.actor.SetPickable(False)
        renderer.AddActor(self.actor)
        self._pixels: np.ndarray | None = None  # (H, W, 4) RGBA, the image data's scalars
        self.buffer: np.ndarray | None = None  # its (H, W, 3) RGB view, rows from the bottom
        self._image = None
        self._scratch = None
        self._preview = None  # (buffer, image data, scalars, k) of the last preview's size
        self.image_size = (0, 0)  # (W, H) of the picture content (without the colour bar)
        self.uploads = 0
        self.bar = vtk.vtkImageActor()
        self.bar.InterpolateOn()
        self.bar.SetPickable(False)
        self.bar.ForceTranslucentOn()
        self.bar.VisibilityOff()
        renderer.AddActor(self.bar)

        pts = vtk.vtkPoints()
        lines = vtk.vtkCellArray()
        ring = 24
        for k in range(ring):
            a = 2 * np.pi * k / ring
            pts.InsertNextPoint(np.cos(a), np.sin(a), 0.0)
        poly_ring = vtk.vtkPolyLine()
        poly_ring.GetPointIds().SetNumberOfIds(ring + 1)
        for k in range(ring + 1):
            poly_ring.GetPointIds().SetId(k, k % ring)
        lines.InsertNextCell(poly_ring)
        for (x0, y0), (x1, y1) in (((-2.2, 0), (-1.2, 0)), ((1.2, 0), (2.2, 0)), ((0, -2.2), (0, -1.2)), ((0, 1.2), (0, 2.2))):
            i0 = pts.InsertNextPoint(x0, y0, 0.0)
            i1 = pts.InsertNextPoint(x1, y1, 0.0)
            lines.InsertNextCell(2, [i0, i1])
        marker = vtk.vtkPolyData()
        marker.SetPoints(pts)
        marker.SetLines(lines)
        m = vtk.vtkPolyDataMapper()
        m.SetInputData(marker)
        self.marker = vtk.vtkActor()
        self.marker.SetMapper(m)
        self.marker.GetProperty().SetLineWidth(2.0)
        self.marker.GetProperty().SetLighting(False)
        self.marker.GetProperty().SetColor(*MARKER_ON)
        self.marker.SetPickable(False)
        self.marker.VisibilityOff()
        renderer.AddActor(self.marker)
        self.marker_pixel: tuple[float, float] | None = None
        self.marker_visible = False
        self._marker_key = None  # what the marker was last placed from

        self.message = vtk.vtkTextActor()  # words where the picture will be (see :meth:`say`)
        self.message.GetPositionCoordinate().SetCoordinateSystemToNormalizedViewport()
        self.message.SetPosition(0.5, 0.5)
        self.message.SetPickable(False)
        self.message.VisibilityOff()
        renderer.AddViewProp(self.message)

    def say(self, text: str | None, font_px: int = 16) -> None:
        """Show ``text`` centred where the picture goes, over the background (None: hide it)."""
        from .colours import TEXT
        from .typeset import style_text

        self.actor.SetVisibility(text is None)  # no picture under the words (nor an image without data)
        if text is None:
            self.message.VisibilityOff()
            return
        tp = self.message.GetTextProperty()
        style_text(tp, font_px, TEXT)
        tp.SetJustificationToCentered()
        tp.SetVerticalJustificationToCentered()
        tp.SetLineSpacing(1.3)
        self.message.SetInput(text)
        self.message.VisibilityOn()

    def _ensure_buffer(self, height: int, width: int) -> None:
        if self.buffer is not None and self.buffer.shape[:2] == (height, width):
            return
        self._pixels, self._image, self._scalars = _image_data(width, height)
        self.buffer = self._pixels[..., :3]
        self._scratch = np.empty((height, width, 3), dtype=np.float32)
        self._preview = None
        self.actor.GetMapper().SetInputData(self._image)
        self.fit_camera()

    def show(self, rgb, content_size: tuple[int, int], enlarge: int = 1) -> None:
        """Write an (H, W, 3) picture, float in [0, 1] or uint8, into the buffer (rows flipped).

        Columns beyond ``content_size`` (the error map's colour bar) go to the bar actor
        over the picture's right edge; the picture keeps its place and size. ``enlarge``
        = k > 1: ``rgb`` is a preview with k times fewer pixels a side (no bar, float32;
        :mod:`explorer.app.preview`), shown in the same place by an image of its own size
        whose pixels are k apart: 1/k^2 of the copy and of the texture upload.
        """
        a = np.asarray(rgb)
        cw = int(content_size[0])
        if enlarge > 1:
            self._ensure_buffer(int(content_size[1]), cw)
            self._show_bar(None, cw)
            self._show_preview(np.ascontiguousarray(a[..., :3], dtype=np.float32), int(enlarge), int(content_size[1]))
            self.image_size = content_size
            self.uploads += 1
            return
        self._show_bar(a[:, cw:] if a.shape[1] > cw else None, cw)
        a = a[:, :cw]
        self._ensure_buffer(*a.shape[:2])
        if a.dtype == np.uint8:
            self.buffer[...] = a[::-1, :, :3]
        elif a.dtype == np.float32 and a.shape[2] == 3:
            from ..render.fast import kernels

            kernels.to_rgb8(a, self._pixels)  # the numpy lines below in one compiled pass (alpha kept)
        else:
            np.multiply(a[::-1, :, :3], 255.0, out=self._scratch, casting="unsafe")
            np.add(self._scratch, 0.5, out=self._scratch)
            np.clip(self._scratch, 0, 255, out=self._scratch)
            self.buffer[...] = self._scratch  # truncation after +0.5: rounding
        if self.actor.GetMapper().GetInput() is not self._image:
            self.actor.GetMapper().SetInputData(self._image)
        self.image_size = content_size
        self._scalars.Modified()
        self._image.Modified()
        self.uploads += 1

    def _show_preview(self, a, k: int, full_height: int) -> None:
        """A 1/k preview (h, w, 3) over the full picture: its pixel (i, j from the top) covers the full
        picture's pixels k i .. k i + k - 1 (columns) and k j .. k j + k - 1 (rows), so it sits at their
        centre, world ((k - 1) / 2 + k i, H - 1 - (k - 1) / 2 - k j)."""
        h, w = a.shape[:2]
        if self._preview is None or self._preview[0].shape[:2] != (h, w) or self._preview[3] != k:
            buffer, image, scalars = _image_data(w, h)
            image.SetSpacing(k, k, 1.0)
            image.SetOrigin((k - 1) / 2, full_height - 1 - (k - 1) / 2 - k * (h - 1), 0.0)
            self._preview = (buffer, image, scalars, k)
        buffer, image, scalars, _ = self._preview
        from ..render.fast import kernels

        kernels.to_rgb8(a, buffer)  # RGB of the RGBA buffer (alpha kept)
        scalars.Modified()
        image.Modified()
        if self.actor.GetMapper().GetInput() is not image:
            self.actor.GetMapper().SetInputData(image)

    @property
    def preview_buffer(self) -> np.ndarray | None:
        """The (h, w, 3) uint8 RGB of the last preview shown (rows from the bottom), or None."""
        return None if self._preview is None else self._preview[0][..., :3]

    def _show_bar(self, bar, content_w: int) -> None:
        if bar is None or bar.shape[1] == 0:
            self.bar.VisibilityOff()
            return
        import vtk
        from vtkmodules.util.numpy_support import numpy_to_vtk

        b = np.asarray(bar)
        if b.dtype != np.uint8:
            b = np.rint(np.clip(b[..., :3], 0, 1) * 255).astype(np.uint8)
        b = np.ascontiguousarray(b[::-1, :, :3])
        h, w = b.shape[:2]
        # the bar's own background is see-through, except for a backing around the bar and its numbers
        # (BAR_BACKING pixels wide, BAR_BACKING_ALPHA opaque): they read over a bright lit picture too
        bg = b[0, 0]
        ink = ~np.all(b == bg, axis=-1)
        alpha = np.where(ink, 255, np.where(_backing(ink, BAR_BACKING), BAR_BACKING_ALPHA, 0)).astype(np.uint8)
        rgba = np.concatenate((b, alpha[..., None]), axis=-1)
        data = vtk.vtkImageData()
        data.SetDimensions(w, h, 1)
        data.GetPointData().SetScalars(numpy_to_vtk(rgba.reshape(-1, 4), deep=True))
        self.bar.GetMapper().SetInputData(data)
        self.bar.SetPosition(content_w - w, 0.0, 0.5)
        self.bar.VisibilityOn()

    def fit_camera(self) -> None:
        """An orthographic camera framing the whole buffer in the viewport."""
        if self.buffer is None:
            return
        h, w = self.buffer.shape[:2]
        cam = self.renderer.GetActiveCamera()
        cam.ParallelProjectionOn()
        cx, cy = (w - 1) / 2, (h - 1) / 2
        cam.SetFocalPoint(cx, cy, 0.0)
        cam.SetPosition(cx, cy, 1000.0)
        cam.SetViewUp(0, 1, 0)
        vp = self.renderer.GetViewport()
        win = self.renderer.GetRenderWindow().GetSize() if self.renderer.GetRenderWindow() else (1, 1)
        vw = max(1e-9, (vp[2] - vp[0]) * win[0])
        vh = max(1e-9, (vp[3] - vp[1]) * win[1])
        cam.SetParallelScale(max(h / 2, (w / 2) * vh / vw))
        self.renderer.ResetCameraClippingRange()

    def update_marker(self, camera: Camera, point, size: tuple[int, int], raster, probe) -> None:
        """Put the probe marker at ``point`` projected by ``camera`` into a ``size`` picture.

        The marker is bright where the pixel under it sees the probe's (u, v), grey where
        something else covers it (or it falls off the picture); see :func:`marker_position`.
        """
        key = (camera, tuple(float(x) for x in np.ravel(point)), tuple(size), tuple(probe))
        if self._marker_key is not None and self._marker_key[0] is raster and self._marker_key[1] == key:
            return  # the same camera, point, picture and pixels (a light or amplitude step): where it was
        self._marker_key = (raster, key)
        w, h = size
        where = marker_position(camera, point, size, raster, probe)
        self.marker_pixel = None if where is None else where[:2]
        if where is None:
            self.marker.VisibilityOff()
            self.marker_visible = False
            return
        x, y, seen = where
        self.marker_visible = seen
        r = max(4.0, 0.018 * h)
        self.marker.SetScale(r, r, 1.0)
        self.marker.SetPosition(x - 0.5, h - y - 0.5, 1.0)
        self.marker.GetProperty().SetColor(*(MARKER_ON if seen else MARKER_HIDDEN))
        self.marker.VisibilityOn()

    def hide_marker(self) -> None:
        self.marker.VisibilityOff()
        self._marker_key = None

    def display_to_pixel(self, x: float, y: float) -> tuple[int, int] | None:
        """Display coordinates -> (column, row from the top) of the picture content, or None outside it."""
        if self.buffer is None:
            return None
        r = self.renderer
        r.SetDisplayPoint(x, y, 0.0)
        r.DisplayToWorld()
        wx, wy, _, wh = r.GetWorldPoint()
        if wh:
            wx, wy = wx / wh, wy / wh
        h = self.buffer.shape[0]
        col, row = int(round(wx)), int(round(h - 1 - wy))
        cw, ch = self.image_size
        if 0 <= col < cw and 0 <= row < ch:
            return col, row
        return None

    def pixel_to_display(self, col: float, row: float) -> tuple[float, float]:
        """(column, row from the top) of the picture -> display coordinates (for tests and drivers)."""
        r = self.renderer
        h = self.buffer.shape[0]
        r.SetWorldPoint(col, h - 1 - row, 0.0, 1.0)
        r.WorldToDisplay()
        x, y, _ = r.GetDisplayPoint()
        return x, y


def marker_position(camera: Camera, point, size: tuple[int, int], raster, probe):
    """Where the probe marker goes on a ``size`` picture: (x, y, seen), or None off the picture.

    (x, y) is ``point`` projected by ``camera`` in pixels (column, row from the top); ``seen``
    says whether the pixel there sees the probe's (u, v) (within 0.02, the seam wrapped), i.e.
    nothing else covers it. Pure: the window's marker and the web page's are drawn from it.
    """
    w, h = size
    x, y, depth = camera.project(np.asarray(point, dtype=np.float64), w, h)
    x, y = float(x), float(y)
    if not (0 <= x < w and 0 <= y < h and float(depth) > 0):
        return None
    seen = False
    col, row = (int(x), int(y)) if (raster.width, raster.height) == (w, h) else \
        (int(x * raster.width / w), int(y * raster.height / h))  # a preview's raster (explorer.app.preview)
    uv = pixel_uv(raster, col, row)
    if uv is not None:
        du = abs(uv[0] - probe[0])
        du = min(du, 1 - du)
        seen = du < 0.02 and abs(uv[1] - probe[1]) < 0.02
    return x, y, seen


def pixel_uv(raster, col: int, row: int) -> tuple[float, float] | None:
    """(u, v) the raster sees at pixel (col, row), or None where it sees nothing."""
    k = pixel_index(raster, col, row)
    if k is None:
        return None
    uv = raster.mesh.interpolate(raster.mesh.uv, raster.tri[k:k + 1], raster.bary[k:k + 1])[0]
    return float(uv[0]), float(uv[1])


def pixel_value(raster, values, col: int, row: int):
    """values[k] for the covered pixel (col, row), or None."""
    k = None if values is None else pixel_index(raster, col, row)
    return None if k is None else np.asarray(values)[k]


def pixel_index(raster, col: int, row: int) -> int | None:
    """The index among ``raster``'s covered pixels of pixel (col, row), or None where it sees nothing."""
    if not (0 <= col < raster.width and 0 <= row < raster.height):
        return None
    flat = row * raster.width + col
    k = int(np.searchsorted(raster.index, flat))
    if k >= len(raster.index) or raster.index[k] != flat:
        return None
    return k


def frame_picture(frame, error_map: bool) -> np.ndarray:
    """What the image view shows of ``frame``: its colours, or the angle-error heat map (with its colour
    bar on the right) while ``error_map`` is on and the technique has an error."""
    if error_map and frame.error_deg is not None:
        from ..render.image import error_heatmap

        return error_heatmap(frame.raster.scatter(frame.error_deg), frame.mask)
    return frame.rgb


def probe_pixel_error(frame, error_map: bool, marker) -> float | None:
    """The technique's angle error at the probe's pixel, only while the error map is shown.

    ``marker`` is :func:`marker_position`'s (x, y, seen), or None. (The error needs the
    technique's per-pixel normal, which the renderer's fast path does not keep; the heat
    map computes it anyway, so reading it here costs nothing.)
    """
    if not error_map or frame is None or marker is None or not marker[2] or frame.error_deg is None:
        return None
    err = pixel_value(frame.raster, frame.error_deg, int(marker[0]), int(marker[1]))
    return None if err is None else float(err)
