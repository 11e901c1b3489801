"""One page's views: the 3D scene for vtk.js, the CPU image, legend and readout, from an AppState.

:class:`PageView` is the web page's counterpart of :class:`explorer.app.window.Explorer`:
another view over the same :class:`~explorer.app.state.AppState`. It keeps the desktop
app's 3D scene (:class:`explorer.app.view3d.SceneView`: the very surface, arrows at the
probe, lamp and light ray) in a VTK render window that is *never rendered* on the server:
trame-vtk serializes it and the browser draws it with vtk.js. The CPU image is the
desktop's renderer's picture (one :class:`~explorer.render.Renderer` shared by every
page, whose cache is keyed on the scene alone, so sharing it shares no state), sent as a
JPEG data URL. Which parts to recompute is decided as in the window, by one rule over the
:func:`~explorer.app.layers.layer_keys` of the new state and those last shown
(:func:`~explorer.app.layers.layers_to_update`).

Picking: a click on the picture maps to the raster's (u, v) under that pixel
(:func:`explorer.app.view2d.pixel_uv`), a click in the 3D view to the surface hit by the
click's ray (:func:`ray_uv`).
"""

from __future__ import annotations

import base64
import functools
import io
import time

import numpy as np

from ..app.layers import AppContext, layer_keys, layers_to_update
from ..app.preview import preview_size
from ..app.state import AppState
from ..app.panel_model import panel_legend, panel_model
from ..app.view2d import frame_picture, marker_position, pixel_uv
from ..memo import Memo
from ..render.context import scene_camera

JPEG_QUALITY = 90
DRAG_PREVIEW = 2
"""During a page's own camera drag the CPU image is drawn with this many times fewer pixels a side
(:func:`explorer.app.preview.preview_size`, a quarter of the work for a server many pages share) and
shown enlarged by the browser; the drag's end brings the full picture."""
SCENE_LAYERS = ("camera", "surface", "texture", "glyphs", "light", "field", "labels")
LIGHT_COLOUR = (1.0, 1.0, 0.75)


def css(colour) -> str:
    """An RGB triple in [0, 1] as a CSS hex colour."""
    r, g, b = (int(round(255 * min(max(float(c), 0.0), 1.0))) for c in colour[:3])
    return f"#{r:02x}{g:02x}{b:02x}"


def encode_jpeg(rgb, fmt: str = "JPEG") -> str:
    """An (H, W, 3) picture, float in [0, 1] or uint8, as a ``data:image/jpeg;base64,...`` URL
    (``fmt="PNG"``: ``data:image/png``, every pixel as it is)."""
    from PIL import Image

    a = np.asarray(rgb)
    if a.dtype != np.uint8:
        a = np.rint(np.clip(a[..., :3], 0, 1) * 255).astype(np.uint8)
    buf = io.BytesIO()
    options = {"quality": JPEG_QUALITY} if fmt == "JPEG" else {}
    Image.fromarray(np.ascontiguousarray(a[..., :3])).save(buf, fmt, **options)
    return f"data:image/{fmt.lower()};base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def ray_uv(mesh, origin, direction) -> tuple[float, float] | None:
    """(u, v) where the ray ``origin + t direction`` (t > 0) first meets ``mesh``, or None.

    Möller-Trumbore over every triangle at once; (u, v) is interpolated with the hit's
    barycentrics, as the window's VTK picker does.
    """
    o = np.asarray(origin, dtype=np.float64)
    d = np.asarray(direction, dtype=np.float64)
    if o.shape != (3,) or d.shape != (3,) or not (np.all(np.isfinite(o)) and np.all(np.isfinite(d))) \
            or not np.any(d):
        return None
    p = np.asarray(mesh.positions, dtype=np.float64)
    f = np.asarray(mesh.faces)
    a, e1, e2 = p[f[:, 0]], p[f[:, 1]] - p[f[:, 0]], p[f[:, 2]] - p[f[:, 0]]
    h = np.cross(d, e2)
    det = np.einsum("ij,ij->i", e1, h)
    ok = np.abs(det) > 1e-14
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = o - a
    bu = inv * np.einsum("ij,ij->i", s, h)
    q = np.cross(s, e1)
    bv = inv * (q @ d)
    t = inv * np.einsum("ij,ij->i", e2, q)
    hit = ok & (bu >= -1e-9) & (bv >= -1e-9) & (bu + bv <= 1 + 1e-9) & (t > 1e-9)
    if not np.any(hit):
        return None
    k = int(np.flatnonzero(hit)[np.argmin(t[hit])])
    w = np.array([1.0 - bu[k] - bv[k], bu[k], bv[k]])
    uv = w @ np.asarray(mesh.uv, dtype=np.float64)[f[k]]
    return float(np.clip(uv[0], 0, 1)), float(np.clip(uv[1], 0, 1))


def _fractions(fx, fy) -> tuple[float, float] | None:
    """A point of a view as two finite floats (a page sends them), or None."""
    try:
        fx, fy = float(fx), float(fy)
    except (TypeError, ValueError):
        return None
    return (fx, fy) if np.isfinite(fx) and np.isfinite(fy) else None


class PageView:
    """The views of one page.

    Parameters
    ----------
    renderer : explorer.render.Renderer
        The CPU renderer (shared by the pages of a server).
    drag_renderer : explorer.render.Renderer, optional
        The one that draws the previews of a drag (default ``renderer``). Each step of a drag is
        a new camera, whose raster and per-pixel inputs would push the other pages' cached
        ones out of a shared cache; with a cache of their own, they push out only each other.

    Attributes
    ----------
    render_window : vtkRenderWindow
        What the page's vtk.js view shows (serialized, never rendered here).
    frame : explorer.render.renderer.Frame or None
        The last CPU picture.
    updates : collections.Counter
        How many times each layer was updated (tests).
    """

    def __init__(self, renderer, drag_renderer=None):
        import vtk
        from collections import Counter

        from ..app.view3d import SceneView
        from ..lighting import BACKGROUND

        self.renderer = renderer
        self.drag_renderer = renderer if drag_renderer is None else drag_renderer
        self.memo = Memo(capacity=3)
        self.render_window = vtk.vtkRenderWindow()
        self.render_window.SetOffScreenRendering(1)
        self.vtk_renderer = vtk.vtkRenderer()
        self.vtk_renderer.SetBackground(*BACKGROUND)
        self.render_window.AddRenderer(self.vtk_renderer)
        self.scene_view = SceneView(self.vtk_renderer, self.memo, self.derived)
        for label in self.scene_view.labels.values():  # 2D text has no vtk.js counterpart: the page draws the labels
            self.vtk_renderer.RemoveViewProp(label)
        ball = vtk.vtkSphereSource()
        ball.SetThetaResolution(20)
        ball.SetPhiResolution(12)
        mapper = vtk.vtkPolyDataMapper()
        mapper.SetInputConnection(ball.GetOutputPort())
        self.lamp_actor = vtk.vtkActor()  # the light, drawn where the window's light handle is
        self.lamp_actor.SetMapper(mapper)
        self.lamp_actor.GetProperty().SetColor(*LIGHT_COLOUR)
        self.lamp_actor.GetProperty().SetAmbient(0.6)
        self.vtk_renderer.AddActor(self.lamp_actor)
        self.state: AppState | None = None
        self.frame = None
        self.marker = None  # (x, y, seen) on the picture, or None
        self.glyph_scale = 1.0
        self.updates: Counter = Counter()
        self.spent: Counter = Counter()  # seconds in rendering and encoding the picture (taken by the server)
        self._keys: dict = {}
        self.vtk_camera = None  # the camera on the VTK view (what the page's vtk.js view is sent)
        self.preview_shown = False  # the picture shown is a drag's preview (DRAG_PREVIEW)
        self._lamp_sent = None

    def release(self) -> None:
        """Free the render window's graphics resources (an OpenGL context and its threads, if it got one)."""
        self.render_window.Finalize()

    def derived(self, state: AppState) -> AppContext:
        return AppContext(state, self.memo, self.renderer)

    def update(self, state: AppState, camera_moving: bool = False) -> tuple[dict, bool]:
        """Bring the views to ``state``.

        ``camera_moving``: the camera comes from this page's own drag, still going on. The CPU
        image (a 1/:data:`DRAG_PREVIEW` preview) and the marker follow it; the VTK view keeps
        its camera (sent to the page, a camera one round trip old would pull the drag back) and
        its arrows (refitted to the view, they would change the scene every step: its
        serialization is the dearest part of a picture). It takes the camera, the arrows' fit
        and the picture its full size at the next update that is not moving (the drag's end).

        Returns
        -------
        page : dict
            The page's values that changed: ``image`` (data URL), ``image_size`` ([W, H]
            of the picture content), ``marker`` ({x, y, seen} as fractions of the picture,
            or None), ``labels`` (the arrows' labels, :meth:`SceneView.label_marks
            <explorer.app.view3d.SceneView.label_marks>`; none while the page's own camera
            turns), ``readout`` (lines), ``legend`` ([text, css colour] rows), ``camera3d``
            (vtk.js's camera properties, when the VTK view took a new camera).
        scene_changed : bool
            The 3D scene changed (the page's vtk.js view needs the new scene).
        """
        keys = layer_keys(state)
        page: dict = {}
        changed = set(layers_to_update(self._keys, keys, full_picture=self.preview_shown and not camera_moving))
        self.state = state
        probe = functools.cache(lambda: self.derived(state).probe_vectors)  # computed once, if a layer needs it

        sv, s = self.scene_view, state.scene
        camera = scene_camera(s)
        camera_applied = not camera_moving and camera != self.vtk_camera
        if camera_applied:
            sv.apply_camera(camera)
            self.vtk_camera = camera
            page["camera3d"] = self._camera_for_page()
        sv.apply_layers(state, changed, probe)
        if "light" in changed:
            self.lamp_actor.SetPosition(*sv.light_handle_centre)
            r = 0.04 if s.surface == "plane" else 0.06 * sv.handle_radius(state) / 1.55
            self.lamp_actor.SetScale(r, r, r)
        if "image" in changed:
            self.preview_shown = camera_moving
            shown = s.replace(size=preview_size(s.size, DRAG_PREVIEW)) if camera_moving else s
            t0 = time.perf_counter()
            self.frame = (self.drag_renderer if camera_moving else self.renderer).render(shown)
            t1 = time.perf_counter()
            page["image"] = encode_jpeg(frame_picture(self.frame, state.error_map))  # colour bar on the right
            self.spent["render"] += t1 - t0
            self.spent["encode"] += time.perf_counter() - t1
            page["image_size"] = list(s.size)
        if changed & {"marker", "image"}:
            point = probe()["displaced"] if s.technique == "displacement" else probe()["point"]
            w, h = self.frame.scene.size  # the picture's own pixels (a preview's during a drag)
            self.marker = marker_position(camera, point, (w, h), self.frame.raster, state.probe)
            page["marker"] = None if self.marker is None else {
                "x": self.marker[0] / w, "y": self.marker[1] / h, "seen": bool(self.marker[2])}
        turned = "camera" in changed
        if camera_moving:
            changed -= {"camera", "labels"}  # the 3D scene as it was: the arrows are fitted to the end's camera
        if state.glyphs and changed & {"labels", "glyphs", "light", "camera", "marker", "image"} and not camera_moving:
            w, h = s.size
            seen = None if self.marker is None else bool(self.marker[2])
            self.glyph_scale = sv.fit(state, (0, 0, w, h), (0, 0, w, h), seen)
            page["labels"] = [dict(m, c=css(m["c"])) for m in sv.label_marks((0, 0, w, h))]
        elif not state.glyphs:
            self.glyph_scale = 1.0
            page["labels"] = []
        elif turned:  # the page's own view turns: labels placed for the last camera would float off their arrows
            page["labels"] = []
        lamp = None if camera_moving and turned else self.lamp_at(state)  # where the page's light grip goes
        if lamp != self._lamp_sent:
            page["lamp"] = self._lamp_sent = lamp
        if changed & {"readout", "marker", "image"}:
            page["readout"] = self._readout(state, probe())
        page["legend"] = self._legend(state)
        self._keys = keys
        self.updates.update(changed)
        return page, camera_applied or bool(changed & set(SCENE_LAYERS))

    # ------------------------------------------------------------ pieces
    def _camera_for_page(self) -> dict:
        """The VTK view's camera as vtk.js's camera properties (what the page's view is set to)."""
        c = self.vtk_renderer.GetActiveCamera()
        return {"position": list(c.GetPosition()), "focalPoint": list(c.GetFocalPoint()), "viewUp": list(c.GetViewUp()),
                "viewAngle": c.GetViewAngle(), "parallelProjection": bool(c.GetParallelProjection()),
                "parallelScale": c.GetParallelScale()}

    def _readout(self, state: AppState, vectors: dict) -> list[str]:
        size = None if self.frame is None else self.frame.scene.size  # the marker is in the picture's own pixels
        return panel_model(state, vectors, self.frame, self.marker, self.glyph_scale, size).readout

    def _legend(self, state: AppState) -> list[list[str]]:
        lines = panel_legend(state, self.glyph_scale, self.scene_view.glyphs_outside)
        return [[text, css(colour)] for text, colour in lines]

    # ------------------------------------------------------------ the light, dragged as the window's handle is
    def lamp_at(self, state: AppState) -> dict | None:
        """The lamp's centre in the 3D view as fractions {x, y} (from the top left), or None if it is behind
        the eye (the page's view is square and shows the scene's camera, as the picture does)."""
        w, h = state.scene.size
        x, y, depth = scene_camera(state.scene).project(np.asarray(self.scene_view.light_handle_centre), w, h)
        if not float(depth) > 0:
            return None
        return {"x": round(float(x) / w, 5), "y": round(float(y) / h, 5)}

    def light_towards(self, state: AppState, fx, fy) -> AppState | None:
        """``state`` with the light where the lamp goes under the view point (fx, fy) (fractions), or None.

        The point's ray meets the sphere the lamp moves on (radius
        :meth:`~explorer.app.view3d.SceneView.handle_radius` about the surface centre) at its near
        side, or passes closest to it; the light shines from the centre towards there, as the
        window's handle dragged there does (:meth:`explorer.app.events.Input._handle_moved`).
        """
        from ..app.state import surface_centre

        if _fractions(fx, fy) is None:
            return None
        fx, fy = _fractions(fx, fy)
        cam = scene_camera(state.scene)
        right, up, forward = cam.basis()
        sx, sy = cam.screen_scale(*state.scene.size)
        nx, ny = 2 * fx - 1, 1 - 2 * fy
        eye = np.asarray(cam.eye)
        if cam.orthographic:
            origin, d = eye + nx * sx * right + ny * sy * up, forward
        else:
            origin, d = eye, forward + nx * sx * right + ny * sy * up
        d = d / np.linalg.norm(d)
        c = np.asarray(surface_centre(state.scene.surface))
        radius = self.scene_view.handle_radius(state)
        t_mid = float(np.dot(c - origin, d))
        miss2 = float(np.sum((origin + t_mid * d - c) ** 2))
        t = t_mid - np.sqrt(radius * radius - miss2) if miss2 <= radius * radius else t_mid
        direction = origin + t * d - c
        if not np.all(np.isfinite(direction)) or not np.any(direction):
            return None
        return state.with_light_direction(direction)

    # ------------------------------------------------------------ picking
    def probe_at_pixel(self, fx: float, fy: float) -> tuple[float, float] | None:
        """(u, v) under the picture point at fractions (fx, fy) of its width and height, or None."""
        if self.frame is None or self.state is None or _fractions(fx, fy) is None:
            return None
        fx, fy = _fractions(fx, fy)
        w, h = self.frame.scene.size  # the picture shown (a drag's preview has fewer pixels)
        col, row = int(fx * w), int(fy * h)
        return pixel_uv(self.frame.raster, col, row) if 0 <= col < w and 0 <= row < h else None

    def probe_on_ray(self, near, far) -> tuple[float, float] | None:
        """(u, v) of the surface hit by the ray from ``near`` through ``far`` (world points), or None."""
        mesh = self.scene_view.mesh
        try:
            a, b = np.asarray(near, dtype=np.float64), np.asarray(far, dtype=np.float64)
        except (TypeError, ValueError):
            return None
        if mesh is None or a.shape != (3,) or b.shape != (3,):
            return None
        return ray_uv(mesh, a, b - a)
