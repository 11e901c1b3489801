"""The left view: the surface in VTK, with the lecture's vectors as arrows at the probe.

Every vector drawn comes from :func:`explorer.bump.bump_vectors` at the probe's
(u, v), whose N' is :func:`explorer.bump.blinn_terms`, as in every technique of the
CPU image; the surface mesh, the displaced mesh, the height field and the normal
map are the CPU renderer's own quantities, from its cache (see
:mod:`explorer.app.layers`). Nothing here is a second implementation of the math.

Arrows are drawn to scale within two groups: the tangents Ou, Ov share one scale;
N, D and N' share another, and D starts at the tip of N, so N + D = N' closes
the lecture's triangle on screen. Where the triangle would leave the view (a large
amplitude, a probe near the edge) every arrow is drawn k < 1 times its length
(:func:`explorer.app.onscreen.fit_scale`; the legend states k), but never so short
that N is unreadable: past that the arrows leave the view and the legend says so.
Labels are 2D text placed so that they overlap neither each other nor any drawn
arrow, shaft or head (:func:`explorer.app.onscreen.place_labels`), and hidden when
the probe is on the far side; N's says n with the mistake, as the legend does. Arrows are fixed VTK actors moved by a 4x4
matrix: updating them re-adds nothing.
"""

from __future__ import annotations

import numpy as np

from ..lighting import ALBEDO
from ..memo import Memo
from ..render.mesh import TriMesh
from ..vecmath import normalize
from ..render.context import scene_camera, sees_only_fronts
from .sizes import DESK, Sizes
from .layers import AppContext
from .onscreen import READABLE_LABELS, fit_scale, place_labels, project, tips_inside
from .panel_model import label_texts
from .state import AppState, surface_centre, surface_scale
from .formulas import ARROWS
from .typeset import font_file, style_text, text_width


ARROW_AMBIENT = 0.8  # of an arrow's colour shown unlit: the rest is its diffuse shading


def arrow_matrix(start, vector, width_cap: float) -> np.ndarray | None:
    """4x4 matrix taking VTK's unit arrow along +x to ``start`` + ``vector``; None for a zero vector.

    The cross-section scales with the length up to ``width_cap`` (so short arrows stay arrow-shaped).
    """
    v = np.asarray(vector, dtype=np.float64)
    length = float(np.linalg.norm(v))
    if not np.isfinite(length) or length < 1e-9:
        return None
    x = v / length
    # y = x cross a helper axis (z, or x when nearly along z), z = x cross y; written out (np.cross is slow on (3,))
    if abs(x[2]) < 0.9:
        y = np.array([x[1], -x[0], 0.0])
    else:
        y = np.array([0.0, x[2], -x[1]])
    y /= np.linalg.norm(y)
    z = np.array([x[1] * y[2] - x[2] * y[1], x[2] * y[0] - x[0] * y[2], x[0] * y[1] - x[1] * y[0]])
    w = min(length, width_cap)
    m = np.eye(4)
    m[:3, 0] = x * length
    m[:3, 1] = y * w
    m[:3, 2] = z * w
    m[:3, 3] = start
    return m


def polydata_from_mesh(mesh: TriMesh):
    """A PyVista PolyData with the mesh's positions, faces, unit normals and (u, v) texture coordinates.

    The triangles go in as offsets and connectivity (``from_regular_faces``), not as VTK's legacy
    cell list, which VTK reads cell by cell: the 3D view builds this at every amplitude step while
    it shows the true displacement, on a grid of many triangles.
    """
    import pyvista as pv

    from vtk.util.numpy_support import numpy_to_vtk

    poly = pv.PolyData.from_regular_faces(np.array(mesh.positions), mesh.faces)
    normals = numpy_to_vtk(np.ascontiguousarray(mesh.normals, dtype=np.float64), deep=True)
    normals.SetName("Normals")
    poly.GetPointData().SetNormals(normals)  # not point_data[...]: PyVista makes that the scalars too, which
    # trame-vtk sends to vtk.js as scalars, not normals (a browser's surface shaded facet by facet)
    poly.active_texture_coordinates = np.array(mesh.uv)
    return poly


def surface_mapper(poly):
    """The surface's mapper for ``poly``: lit by its normals, no scalar colouring."""
    import vtk

    mapper = vtk.vtkPolyDataMapper()
    mapper.SetInputData(poly)
    mapper.ScalarVisibilityOff()
    return mapper


class SceneView:
    """The 3D view's actors and their updates, one method per layer.

    Parameters
    ----------
    renderer : vtkRenderer
        The left viewport.
    memo : Memo
        The explorer's cache for VTK objects (poly data, textures, glyphs).
    derive : callable
        state -> its :class:`~explorer.app.layers.AppContext` (meshes, maps, probe
        vectors and the N' field, shared with the CPU renderer's cache).
    """

    def __init__(self, renderer, memo: Memo, derive, sizes: Sizes = DESK):
        import pyvista as pv
        import vtk

        self.renderer = renderer
        self.memo = memo
        self._derive = derive
        self.mesh: TriMesh | None = None
        self.glyph_vectors: dict[str, np.ndarray] = {}  # the core's vectors at the probe, as drawn
        self.glyph_starts: dict[str, np.ndarray] = {}
        self.field_vectors: np.ndarray | None = None
        self.glyph_scale = 1.0  # k: arrows drawn k times their length to stay in view
        self.label_boxes: dict = {}  # name -> display box (x0, y0, x1, y1) of each label shown
        self.arrow_segments: dict = {}  # name -> [shaft, head] segments on screen, display pixels, as drawn
        self.glyphs_outside = False  # the arrows, at the shortest readable scale, still leave the view
        self._marks: list = []  # (dashed line actor, label actor) per mark of the state
        self._mark_ends: list = []  # (label, end, vector) per mark: where fit places its label
        self._draws: dict = {}  # name -> (start, vector, width cap) at k = 1
        self._normal = None
        self._label_px = 18
        self._thickness = sizes.arrow  # the arrows' and the probe's thickness (1 on a desk)
        self._fitted = None  # (what the last fit read, its k): the arrows and labels already stand there
        self._surface = None  # the parametric surface shown (None: a loaded mesh) and the camera last put on
        self._camera = None  # the renderer: together they decide the back-face culling

        renderer.RemoveAllLights()
        self.lamp = vtk.vtkLight()
        self.lamp.SetLightTypeToSceneLight()
        self.lamp.SetPositional(False)
        self.lamp.SetIntensity(1.0)
        renderer.AddLight(self.lamp)

        self.surface_actor = vtk.vtkActor()
        self.surface_actor.SetMapper(surface_mapper(pv.PolyData()))
        prop = self.surface_actor.GetProperty()
        prop.SetInterpolationToPhong()
        prop.SetColor(*ALBEDO)
        prop.SetAmbient(0.15)
        prop.SetDiffuse(0.8)
        prop.SetSpecular(0.25)
        prop.SetSpecularPower(16)
        renderer.AddActor(self.surface_actor)

        source = vtk.vtkArrowSource()
        source.SetTipLength(0.22)
        source.SetTipRadius(min(0.2, 0.09 * sizes.arrow))
        source.SetShaftRadius(min(0.08, 0.035 * sizes.arrow))
        source.SetTipResolution(24)
        source.SetShaftResolution(16)
        source.Update()
        self._arrow_source = source
        self.arrows = {}
        self.labels = {}
        # Mappers read fixed data, not a source's port: trame-vtk's serializer (the web page) re-runs a
        # connected source every time it syncs the scene, and so sees new geometry at every picture.
        for name, (colour, _) in ARROWS.items():
            m = vtk.vtkPolyDataMapper()
            m.SetInputData(source.GetOutput())
            a = vtk.vtkActor()
            a.SetMapper(m)
            # Mostly ambient: an arrow shows its label's colour from every side, L too, whose sides face
            # away from the lamp it points at (with 0.35 ambient it read grey-khaki beside its pale label)
            a.GetProperty().SetColor(*colour)
            a.GetProperty().SetAmbient(ARROW_AMBIENT)
            a.GetProperty().SetDiffuse(1.0 - ARROW_AMBIENT)
            a.GetProperty().SetSpecular(0.15)
            a.SetPickable(False)
            a.VisibilityOff()
            renderer.AddActor(a)
            self.arrows[name] = a
            # A 2D text anchored at a world point: much cheaper under llvmpipe than a billboard
            # text actor, and never hidden behind the surface.
            # A text mapper under a 2D actor, not a vtkTextActor: that one renders its text again
            # whenever it moves; the mapper only when the text changes.
            text = vtk.vtkTextMapper()
            text.SetInput({"N'": "N\u2032", "exact": "exact"}.get(name, name) if font_file() else name)
            label = vtk.vtkActor2D()
            label.SetMapper(text)
            label.GetPositionCoordinate().SetCoordinateSystemToDisplay()
            tp = text.GetTextProperty()
            style_text(tp, 18, colour, bold=True)
            tp.SetShadow(True)
            tp.SetJustificationToCentered()
            tp.SetVerticalJustificationToCentered()
            label.SetPickable(False)
            label.VisibilityOff()
            renderer.AddViewProp(label)
            self.labels[name] = label

        ps = vtk.vtkSphereSource()
        ps.SetThetaResolution(20)
        ps.SetPhiResolution(12)
        ps.SetRadius(1.0)
        ps.Update()
        pm = vtk.vtkPolyDataMapper()
        pm.SetInputData(ps.GetOutput())
        self.probe_actor = vtk.vtkActor()
        self.probe_actor.SetMapper(pm)
        self.probe_actor.GetProperty().SetColor(0.2, 0.95, 0.95)
        self.probe_actor.SetPickable(False)
        renderer.AddActor(self.probe_actor)

        self.field_poly = pv.PolyData()
        fm = vtk.vtkPolyDataMapper()
        fm.SetInputData(self.field_poly)
        fm.ScalarVisibilityOff()
        self.field_actor = vtk.vtkActor()
        self.field_actor.SetMapper(fm)
        self.field_actor.GetProperty().SetColor(*ARROWS["N'"][0])
        self.field_actor.SetPickable(False)
        self.field_actor.VisibilityOff()
        renderer.AddActor(self.field_actor)

        ray = vtk.vtkLineSource()
        ray.Update()
        self.ray = ray.GetOutput()  # two points, one line: update_light moves the points
        rm = vtk.vtkPolyDataMapper()
        rm.SetInputData(self.ray)
        self.ray_actor = vtk.vtkActor()
        self.ray_actor.SetMapper(rm)
        self.ray_actor.GetProperty().SetColor(*ARROWS["L"][0])
        self.ray_actor.GetProperty().SetLineStipplePattern(0xF0F0)
        self.ray_actor.GetProperty().SetLineWidth(1.5)
        self.ray_actor.GetProperty().SetLighting(False)
        self.ray_actor.SetPickable(False)
        renderer.AddActor(self.ray_actor)

        self.picker = vtk.vtkCellPicker()
        self.picker.SetTolerance(0.0005)
        self.picker.PickFromListOn()
        self.picker.AddPickList(self.surface_actor)
        self.light_handle = None  # a vtkSphereWidget, made by the window (it needs the interactor)
        self.light_handle_centre = (0.0, 0.0, 0.0)

    # ------------------------------------------------------------ sizes
    @staticmethod
    def reference_length(state: AppState) -> float:
        """Display length of N (world units): a fraction of the surface's size."""
        return 0.3 if state.scene.surface == "plane" else 0.6 * surface_scale(state.scene.surface)

    @staticmethod
    def handle_radius(state: AppState) -> float:
        """Distance of the light handle from the surface centre."""
        return 0.85 if state.scene.surface == "plane" else 1.55 * surface_scale(state.scene.surface)

    # ------------------------------------------------------------ layers
    def apply_layers(self, state: AppState, changed, probe, place_handle: bool = True) -> None:
        """Update the layers named in ``changed`` (see :func:`~explorer.app.layers.layer_keys`) to ``state``.

        ``probe`` is a callable returning the probe's vectors (computed only if a layer needs
        them). The window and the web page's 3D view both update through here.
        """
        if "surface" in changed:
            self.update_surface(state)
        if "texture" in changed or "surface" in changed:
            self.update_texture(state)
        if "glyphs" in changed:
            self.update_glyphs(state, probe() if state.glyphs else None)
        if "light" in changed:
            self.update_light(state, probe() if state.glyphs else None, place_handle=place_handle)
        if "field" in changed:
            self.update_field(state)
        if "marks" in changed:
            self.update_marks(state)

    def update_surface(self, state: AppState) -> None:
        ctx: AppContext = self._derive(state)
        mesh = ctx.displaced_mesh if state.displaced else ctx.mesh
        self.mesh = mesh
        self._surface = ctx.surface
        self._update_culling()
        # a mapper per mesh: it keeps its buffers on the GPU, so a switch back to a mesh shown before builds and
        # uploads none (the redraw after a switch costs less)
        self.surface_actor.SetMapper(self.memo.get("surface_mapper", (mesh.key,),
                                                   lambda: surface_mapper(polydata_from_mesh(mesh))))

    @property
    def surface_poly(self):
        """The poly data the surface actor draws (a PyVista PolyData)."""
        import pyvista as pv

        return pv.wrap(self.surface_actor.GetMapper().GetInput())

    def update_texture(self, state: AppState) -> None:
        import pyvista as pv

        if state.texture == "none":
            self.surface_actor.SetTexture(None)
            self.surface_actor.GetProperty().SetColor(*ALBEDO)
            return
        ctx: AppContext = self._derive(state)
        name = f"{state.texture}_texture"  # height_texture or normal_texture
        image = getattr(ctx, name)
        tex = self.memo.get("vtk_texture", (name, ctx.key_of(name)), lambda: pv.Texture(np.ascontiguousarray(image)))
        tex.InterpolateOn()
        self.surface_actor.SetTexture(tex)
        self.surface_actor.GetProperty().SetColor(1.0, 1.0, 1.0)

    def update_glyphs(self, state: AppState, vectors: dict | None) -> None:
        """Arrows at the probe (``vectors`` from :func:`probe_vectors`); None hides them."""
        self._fitted = None  # arrows placed at k = 1 again: the next fit places them
        if vectors is None:
            for name in ARROWS:
                if name != "L":
                    self.arrows[name].VisibilityOff()
                    self.labels[name].VisibilityOff()
            self.probe_actor.VisibilityOff()
            for k in ("Ou", "Ov", "N", "D", "N'", "exact"):
                self.glyph_vectors.pop(k, None)
                self._draws.pop(k, None)
            return
        ref = self.reference_length(state)
        origin = vectors["displaced"] if state.displaced else vectors["point"]
        ou, ov, base, d, n_p = (vectors[k] for k in ("Ou", "Ov", "N", "D", "N'"))
        t_scale = 0.8 * ref / max(np.linalg.norm(ou), np.linalg.norm(ov), 1e-12)
        base_len = float(np.linalg.norm(base))
        n_scale = ref / base_len if base_len > 1e-12 else ref
        cap = 0.7 * ref
        draws = {
            "Ou": (origin, t_scale * ou),
            "Ov": (origin, t_scale * ov),
            "N": (origin, n_scale * base),
            "D": (origin + n_scale * base, n_scale * d),
            "N'": (origin, n_scale * n_p),
        }
        if state.displaced:
            e = vectors["exact"]
            draws["exact"] = (origin, normalize(e) * n_scale * float(np.linalg.norm(n_p)))
        self._normal = np.asarray(vectors["n"], dtype=np.float64)
        for name in ("Ou", "Ov", "N", "D", "N'", "exact"):
            if name in draws:
                self._draws[name] = (np.asarray(draws[name][0], dtype=np.float64), draws[name][1], cap)
                self._place_arrow(name, *draws[name], cap)
            else:
                self._draws.pop(name, None)
                self.arrows[name].VisibilityOff()
                self.labels[name].VisibilityOff()
        # N and N' end close together when D is short: one label "N, N'" then; D's label only when D is long
        ratio = np.linalg.norm(d) / base_len if base_len > 1e-12 else 0.0
        texts = label_texts(state.scene.mistake, font_file() is not None)  # the legend's spellings
        self.labels["N"].GetMapper().SetInput(texts["N"])
        base, prime = texts["N"], texts["N'"]
        self.labels["N'"].GetMapper().SetInput(f"{base}, {prime}" if ratio < 0.15 else prime)
        self._merged = {"N": ratio < 0.15, "D": ratio < 0.3}  # labels not drawn: N inside "N, N'", D too short
        for name, key in (("Ou", "Ou"), ("Ov", "Ov"), ("N", "N"), ("D", "D"), ("N'", "N'"), ("exact", "exact")):
            if name in draws:
                self.glyph_vectors[name] = vectors[key]
                self.glyph_starts[name] = np.asarray(draws[name][0], dtype=np.float64)
            else:
                self.glyph_vectors.pop(name, None)
        r = 0.035 * ref / 0.5 * self._thickness  # as thick as the arrows, so their bases never hide it
        self._probe_r = r
        self.probe_actor.SetScale(r, r, r)
        self.probe_actor.SetPosition(*origin)
        self.probe_actor.VisibilityOn()

    def update_light(self, state: AppState, vectors: dict | None, place_handle: bool = True) -> None:
        """The lamp of the 3D view, the light handle and the light arrow at the probe."""
        self._fitted = None
        s = state.scene
        centre = np.asarray(surface_centre(s.surface))
        direction = np.asarray(s.light.direction_to(centre), dtype=np.float64)
        self.lamp.SetFocalPoint(*centre)
        self.lamp.SetPosition(*(centre + direction))
        handle = centre + self.handle_radius(state) * direction
        if s.light.kind == "point":
            handle = np.asarray(s.light.vector)
        self.light_handle_centre = tuple(handle)
        if self.light_handle is not None and place_handle:
            self.light_handle.SetCenter(*handle)
            self.light_handle.SetRadius(0.06 * surface_scale(s.surface) if s.surface != "plane" else 0.04)
        points = self.ray.GetPoints()
        points.SetPoint(0, *centre)
        points.SetPoint(1, *handle)
        points.Modified()
        self.ray.Modified()
        if vectors is None:
            self.arrows["L"].VisibilityOff()
            self.labels["L"].VisibilityOff()
            self.glyph_vectors.pop("L", None)
            self._draws.pop("L", None)
            return
        origin = vectors["displaced"] if state.displaced else vectors["point"]
        l_dir = np.asarray(s.light.direction_to(origin), dtype=np.float64)
        ref = self.reference_length(state)
        self._draws["L"] = (np.asarray(origin, dtype=np.float64), 0.9 * ref * l_dir, 0.7 * ref)
        self._place_arrow("L", origin, 0.9 * ref * l_dir, 0.7 * ref)
        self.glyph_vectors["L"] = l_dir
        self.glyph_starts["L"] = np.asarray(origin, dtype=np.float64)

    def update_field(self, state: AppState) -> None:
        """A sparse field of unit N' arrows (hidden: computes nothing)."""
        if not state.field:
            self.field_actor.VisibilityOff()
            self.field_vectors = None
            return
        ctx: AppContext = self._derive(state)
        points, vectors = ctx.normal_field
        poly = self.memo.get("field_glyphs", ctx.key_of("normal_field"), lambda: self._field_glyphs(state, points, vectors))
        self.field_poly.ShallowCopy(poly)
        self.field_poly.Modified()
        self.field_vectors = vectors
        self.field_actor.VisibilityOn()

    MARK_DASHES = 7  # a mark is drawn as this many dashes, gaps between, over the scene

    def update_marks(self, state: AppState) -> None:
        """The dashed marks of ``state.marks`` (a lesson's rotation axis), each with its label at its end."""
        import vtk

        marks = self._marks
        for line, label in marks:
            self.renderer.RemoveActor(line)
            self.renderer.RemoveViewProp(label)
        marks.clear()
        for text, origin, vector, rgb in state.marks:
            o, v = np.asarray(origin), np.asarray(vector)
            n = 2 * self.MARK_DASHES
            points = vtk.vtkPoints()
            cells = vtk.vtkCellArray()
            for i in range(0, n, 2):
                cells.InsertNextCell(2)
                for t in (i / (n - 1), (i + 1) / (n - 1)):
                    cells.InsertCellPoint(points.InsertNextPoint(*(o + t * v)))
            poly = vtk.vtkPolyData()
            poly.SetPoints(points)
            poly.SetLines(cells)
            mapper = vtk.vtkPolyDataMapper()
            mapper.SetInputData(poly)
            line = vtk.vtkActor()
            line.SetMapper(mapper)
            colour = tuple(c / 255.0 for c in rgb)
            line.GetProperty().SetColor(*colour)
            line.GetProperty().SetLineWidth(3.0)
            line.GetProperty().SetLighting(False)
            line.SetPickable(False)
            self.renderer.AddActor(line)
            label = vtk.vtkActor2D()  # placed by fit, with the arrows' labels, off every arrow
            mapper2 = vtk.vtkTextMapper()
            mapper2.SetInput(text or "")
            tp = mapper2.GetTextProperty()
            style_text(tp, self._label_px, colour, bold=True)
            tp.SetShadow(True)
            tp.SetJustificationToCentered()
            tp.SetVerticalJustificationToCentered()
            label.SetMapper(mapper2)
            label.GetPositionCoordinate().SetCoordinateSystemToDisplay()
            label.VisibilityOff()
            label.SetPickable(False)
            self.renderer.AddViewProp(label)
            marks.append((line, label))
        self._mark_ends = [(text, np.asarray(o) + np.asarray(v), np.asarray(v)) for text, o, v, _ in state.marks]
        self._fitted = None

    @property
    def mark_actors(self) -> list:
        """(dashed line actor, label actor) of each mark shown."""
        return list(self._marks)

    @staticmethod
    def _field_glyphs(state: AppState, points, vectors):
        import pyvista as pv

        cloud = pv.PolyData(points)
        cloud["vectors"] = vectors
        length = 0.09 * surface_scale(state.scene.surface)
        return cloud.glyph(orient="vectors", scale=False, factor=length,
                           geom=pv.Arrow(tip_length=0.3, tip_radius=0.12, shaft_radius=0.04))

    # ------------------------------------------------------------ helpers
    def _place_arrow(self, name: str, start, vector, cap: float) -> None:
        """Move arrow ``name`` to ``start`` + ``vector`` (its label is placed by :meth:`fit`)."""
        import vtk

        m = arrow_matrix(np.asarray(start, dtype=np.float64), vector, cap)
        actor = self.arrows[name]
        if m is None:
            actor.VisibilityOff()
            self.labels[name].VisibilityOff()
            return
        vm = vtk.vtkMatrix4x4()
        vm.DeepCopy([float(x) for x in np.asarray(m, dtype=np.float64).ravel()])  # row-major, one call
        actor.SetUserMatrix(vm)
        actor.VisibilityOn()

    def fit(self, state: AppState, picture, view, seen: bool | None = None) -> float:
        """Scale the arrows to stay inside the viewport and place their labels; returns k.

        Parameters
        ----------
        picture, view : Rect
            The picture's and the viewport's rectangles in display pixels (y up).
        seen : bool or None
            Whether the probe is seen (the CPU image's verdict); None: judged from the
            normal facing the camera. Labels of a probe not seen are hidden (the arrows
            themselves are hidden by the surface's depth).
        """
        draws = dict(self._draws)
        if not draws:
            self.glyph_scale = 1.0
            self.label_boxes, self.arrow_segments, self.glyphs_outside = {}, {}, False
            return 1.0
        cam = scene_camera(state.scene)
        key = (cam, tuple(picture), tuple(view), seen, self._label_px, state.marks)
        if self._fitted is not None and self._fitted[0] == key:  # nothing moved since (a new picture, same camera)
            return self._fitted[1]
        k = self._fit(cam, picture, view, seen, draws)
        self._fitted = (key, k)
        return k

    def _fit(self, cam, picture, view, seen, draws) -> float:
        """:meth:`fit` itself: arrows scaled by the k found, labels placed off every arrow."""
        px0, py0, px1, py1 = picture
        pw, ph = max(1.0, px1 - px0), max(1.0, py1 - py0)
        bounds = (view[0] - px0, py1 - view[3], view[2] - px0, py1 - view[1])  # the viewport, picture pixels
        f = self._label_px
        starts = {n: d[0] for n, d in draws.items()}
        vectors = {n: d[1] for n, d in draws.items()}
        origin = starts.get("N", next(iter(starts.values())))
        right = cam.basis()[0]
        ref = float(np.linalg.norm(vectors["N"])) if "N" in vectors else 0.0
        o2, r2 = project(cam, np.array([origin, origin + ref * right]), (pw, ph))
        n_px = float(np.hypot(*(r2 - o2)))  # N's length on screen at k = 1, seen side-on
        floor = READABLE_LABELS * 1.25 * f / n_px if n_px > 1e-9 else 1.0
        k = fit_scale(cam, starts, vectors, (pw, ph), bounds, margin=1.2 * f, floor=floor)
        self.glyphs_outside = not tips_inside(cam, starts, vectors, (pw, ph), bounds, k)
        for name, (start, vector, cap) in draws.items():
            self._place_arrow(name, origin + k * (start - origin), k * np.asarray(vector), k * cap)
        self.glyph_scale = k
        r = getattr(self, "_probe_r", None)
        if r is not None:
            self.probe_actor.SetScale(*(r * k,) * 3)
        segments = self._arrow_segments(cam, (pw, ph), origin, k, draws, bounds)
        self.arrow_segments = {n: [((px0 + a[0], py1 - a[1]), (px0 + b[0], py1 - b[1]), hw) for a, b, hw in segs]
                               for n, segs in segments.items()}  # display pixels (y up), as label_boxes
        # labels
        if seen is None:
            p = np.asarray(origin)
            facing = self._normal is None or float(np.dot(self._normal, cam.view_vectors(p[None])[0])) > 0
            seen = facing
        merged = getattr(self, "_merged", {})
        n_ = self._normal

        def dives(n):  # an arrow into the surface: its 2D label would float over the surface in front of it
            v = np.asarray(draws[n][1])
            return n_ is not None and float(np.dot(v, n_)) < -0.05 * float(np.linalg.norm(v))

        names = [n for n in draws if not merged.get(n, False) and not dives(n)]
        marks = [(i, text, end, vec) for i, (text, end, vec) in enumerate(self._mark_ends) if text]
        for _, label in self.mark_actors:
            label.VisibilityOff()
        if not seen:
            for n in self.labels:
                self.labels[n].VisibilityOff()
            self.label_boxes = {}
            return k
        tips, mids = {}, {}
        for n in names:
            start, vector, _ = draws[n]
            s0 = origin + k * (start - origin)
            tips[n] = s0 + k * np.asarray(vector)
            mids[n] = s0
        pts = project(cam, np.array([tips[n] for n in names] + [mids[n] for n in names] + [origin]), (pw, ph))
        m = len(names)
        anchors, dirs, sizes = {}, {}, {}
        for i, n in enumerate(names):
            tip, base = pts[i], pts[m + i]
            anchor = 0.5 * (tip + base) if n == "D" else tip
            if not (bounds[0] <= anchor[0] <= bounds[2] and bounds[1] <= anchor[1] <= bounds[3]):
                continue  # an arrow that leaves the view: no label floating at the edge
            anchors[n] = anchor
            dirs[n] = tip - base
            if n == "D":
                dirs[n] = np.array([-(tip - base)[1], (tip - base)[0]])  # beside D, not along it
            text = self.labels[n].GetMapper().GetInput() or n
            sizes[n] = (text_width(text, f) + 0.4 * f, 1.25 * f)
        o = pts[-1]
        if marks:  # a lesson's dashed marks: their labels beyond their ends, placed with the arrows' ones
            ends = project(cam, np.array([p for _, _, end, vec in marks for p in (end, end - 0.1 * vec)]), (pw, ph))
            for j, (i, text, _, _) in enumerate(marks):
                tip, base = ends[2 * j], ends[2 * j + 1]
                if bounds[0] <= tip[0] <= bounds[2] and bounds[1] <= tip[1] <= bounds[3]:
                    anchors[f"mark{i}"], dirs[f"mark{i}"] = tip, tip - base
                    sizes[f"mark{i}"] = (text_width(text, f) + 0.4 * f, 1.25 * f)
        dot = 0.6 * f
        boxes = place_labels(anchors, dirs, sizes, bounds, avoid=[(o[0] - dot, o[1] - dot, o[0] + dot, o[1] + dot)],
                             segments=segments)
        self.label_boxes = {}
        shown = dict(self.labels)
        shown.update({f"mark{i}": label for i, (_, label) in enumerate(self.mark_actors)})
        for n, label in shown.items():
            if n not in boxes:
                label.VisibilityOff()
                continue
            b = boxes[n]
            cx, cy = 0.5 * (b[0] + b[2]), 0.5 * (b[1] + b[3])
            label.GetPositionCoordinate().SetValue(px0 + cx, py1 - cy)
            label.VisibilityOn()
            self.label_boxes[n] = (px0 + b[0], py1 - b[3], px0 + b[2], py1 - b[1])
        return k

    def _arrow_segments(self, cam, picture, origin, k, draws, bounds) -> dict:
        """Arrow name -> [shaft, head] :data:`~explorer.app.onscreen.Segment` in picture pixels: what
        :func:`arrow_matrix` draws of each arrow at scale k inside the view (the source's shaft and tip
        radii times the arrow's width; the head its last tip-length fraction). Each part is sampled
        along its length: the samples in front of the eye and inside ``bounds`` give the part's seen
        ends, and the widest of their on-screen half widths (plus a pixel of edge) its half width, so
        an arrow running out of the view, or past the eye, counts only where it is drawn."""
        src = self._arrow_source
        shaft_r, tip_r, tip_len = src.GetShaftRadius(), src.GetTipRadius(), src.GetTipLength()
        right = cam.basis()[0]
        x0, y0, x1, y1 = bounds
        out = {}
        for name, (start, vector, cap) in draws.items():
            v = k * np.asarray(vector, dtype=np.float64)
            length = float(np.linalg.norm(v))
            if not np.isfinite(length) or length < 1e-9 or not self.arrows[name].GetVisibility():
                continue
            s0 = origin + k * (np.asarray(start, dtype=np.float64) - origin)
            w = min(length, k * cap)
            parts = []
            for (t0, t1), radius in (((0.0, 1.0 - tip_len), shaft_r), ((1.0 - tip_len, 1.0), tip_r)):
                t = np.linspace(t0, t1, 33)
                pts = s0 + t[:, None] * v
                x, y, depth = cam.project(np.concatenate((pts, pts + w * right)), *picture)
                x, y, depth = (np.asarray(a, dtype=np.float64).reshape(2, -1) for a in (x, y, depth))
                half = radius * np.hypot(x[1] - x[0], y[1] - y[0]) + 1.0
                seen = (depth[0] > 1e-9) & (x[0] >= x0 - half) & (x[0] <= x1 + half) & (y[0] >= y0 - half) \
                    & (y[0] <= y1 + half)
                idx = np.flatnonzero(seen)
                if len(idx):
                    a, b = idx[0], idx[-1]
                    parts.append(((float(x[0, a]), float(y[0, a])), (float(x[0, b]), float(y[0, b])),
                                  float(half[a:b + 1].max())))
            if parts:
                out[name] = parts
        return out

    def label_marks(self, picture) -> list[dict]:
        """The labels :meth:`fit` placed, for a page that draws them itself (vtk.js has no 2D text):
        per label its text ``t``, centre ``x``, ``y`` and font size ``s`` as fractions of the
        ``picture`` rectangle (x from the left, y from the top) and its colour ``c`` (RGB in [0, 1])."""
        px0, py0, px1, py1 = picture
        pw, ph = max(1.0, px1 - px0), max(1.0, py1 - py0)
        return [{"t": self.labels[name].GetMapper().GetInput(), "x": float((0.5 * (x0 + x1) - px0) / pw),
                 "y": float((py1 - 0.5 * (y0 + y1)) / ph), "s": self._label_px / pw, "c": ARROWS[name][0]}
                for name, (x0, y0, x1, y1) in self.label_boxes.items() if name in self.labels]

    def glyph_screen_boxes(self) -> dict:
        """Display-space boxes (x0, y0, x1, y1) of every visible arrow: its mesh's points moved by the
        arrow's matrix and projected through the renderer (what the user sees of it)."""
        from vtkmodules.util.numpy_support import vtk_to_numpy

        pts = vtk_to_numpy(self._arrow_source.GetOutput().GetPoints().GetData()).astype(np.float64)
        homo = np.hstack((pts, np.ones((len(pts), 1))))
        r = self.renderer
        out = {}
        for name, actor in self.arrows.items():
            if not actor.GetVisibility():
                continue
            m = actor.GetUserMatrix()
            mat = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
            world = homo @ mat.T
            disp = []
            for w in world:
                r.SetWorldPoint(*w[:3], 1.0)
                r.WorldToDisplay()
                disp.append(r.GetDisplayPoint()[:2])
            d = np.asarray(disp)
            out[name] = (*d.min(axis=0), *d.max(axis=0))
        return out

    def pick_uv(self, x: float, y: float) -> tuple[float, float] | None:
        """(u, v) of the surface under display position (x, y), or None."""
        if self.mesh is None or not self.picker.Pick(x, y, 0, self.renderer):
            return None
        cell = self.picker.GetCellId()
        if cell < 0 or cell >= len(self.mesh.faces):
            return None
        r, s_, _ = self.picker.GetPCoords()
        w = np.array([1.0 - r - s_, r, s_])
        uv = w @ self.mesh.uv[self.mesh.faces[cell]]
        return (float(np.clip(uv[0], 0, 1)), float(np.clip(uv[1], 0, 1)))

    def apply_camera(self, cam, view=None, picture=None) -> None:
        """Put ``cam`` (a :class:`~explorer.render.camera.Camera`) on the renderer so that it frames the
        ``picture`` rectangle of the ``view`` viewport exactly as the CPU image frames itself.

        A viewport taller than the picture (the views take the free height of the window)
        keeps the picture's horizontal field of view (VTK's horizontal view angle), or for
        an orthographic camera a proportionally larger parallel scale: the picture is the
        viewport's middle band and the rest shows more of the scene above and below.
        """
        import math

        stretch, aspect = 1.0, 1.0
        if view is not None and picture is not None:
            stretch = (view[3] - view[1]) / max(1e-9, picture[3] - picture[1])
            aspect = (picture[2] - picture[0]) / max(1e-9, picture[3] - picture[1])
        c = self.renderer.GetActiveCamera()
        c.SetPosition(*cam.eye)
        c.SetFocalPoint(*cam.target)
        c.SetViewUp(*cam.up)
        if stretch > 1 + 1e-9:
            c.SetUseHorizontalViewAngle(True)
            c.SetViewAngle(math.degrees(2 * math.atan(math.tan(math.radians(cam.fov_deg) / 2) * aspect)))
        else:
            c.SetUseHorizontalViewAngle(False)
            c.SetViewAngle(cam.fov_deg)
        c.SetParallelProjection(bool(cam.orthographic))
        c.SetParallelScale(cam.ortho_height / 2 * max(1.0, stretch))
        c.OrthogonalizeViewUp()
        self.renderer.ResetCameraClippingRange()
        self._camera = cam
        self._update_culling()

    def _update_culling(self) -> None:
        """Cull the back faces where no pixel can see one (a closed surface seen from outside, the test the
        CPU image makes: :func:`~explorer.render.context.sees_only_fronts`): that halves llvmpipe's
        fragment work. The plane, the open cylinder and an eye inside the
        sphere or torus keep both sides, lit from the side they face, as the CPU image lights them."""
        cull = self._camera is not None and sees_only_fronts(self._surface, self._camera)
        prop = self.surface_actor.GetProperty()
        if bool(prop.GetBackfaceCulling()) != cull:
            prop.SetBackfaceCulling(cull)

    def set_label_size(self, px: int) -> None:
        self._label_px = int(px)
        for label in self.labels.values():
            label.GetMapper().GetTextProperty().SetFontSize(int(px))
