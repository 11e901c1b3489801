"""Triangle meshes for the rasterizer: tessellated parametric surfaces and UV-mapped OBJ files.

A :class:`TriMesh` carries, per vertex, the position, (u, v), the tangents Ou, Ov and
the unit normal. For a parametric surface they are the analytic values at the vertex;
for a loaded mesh the tangents come from each triangle's edge and uv differences,

    [e1 e2] = [Ou Ov] [du1 du2; dv1 dv2]   =>   [Ou Ov] = [e1 e2] [du1 du2; dv1 dv2]^-1,

averaged over the triangles around each vertex (area-weighted through the
unnormalized edge vectors), the usual construction for normal mapping.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np

from ..bump import SurfaceSample, displace, exact_displaced_normal, perturb_blinn
from ..frame import handedness
from ..heights import HeightField
from ..limits import check_bump
from ..memo import ContentKeyed, array_key
from ..surfaces import Surface
from ..vecmath import cross, normalize
from .twins import accelerated

MAX_TESSELLATION = 2048


@dataclass(frozen=True, eq=False)
class TriMesh(ContentKeyed):
    """Per-vertex arrays (V, 3) / (V, 2) and faces (F, 3), all read-only."""

    positions: np.ndarray
    uv: np.ndarray
    faces: np.ndarray
    ou: np.ndarray
    ov: np.ndarray
    normals: np.ndarray
    label: str = "mesh"

    def __post_init__(self):
        for name in ("positions", "uv", "faces", "ou", "ov", "normals"):
            a = np.ascontiguousarray(getattr(self, name))
            a.setflags(write=False)
            object.__setattr__(self, name, a)

    def _content(self) -> tuple:
        return (self.label, array_key(self.positions), self.faces_key)

    @cached_property
    def faces_key(self) -> tuple:
        """The faces' part of :attr:`key`; a displaced copy, which shares the faces, is given it
        (so the displacement grid's faces are hashed once, not at every amplitude)."""
        return array_key(self.faces)

    @cached_property
    def closed(self) -> bool:
        """Whether the triangles bound a solid with their fronts outside (:func:`bounds_a_solid`), so that
        seen from outside :attr:`scale` around :attr:`centre` only fronts show, as for a closed
        :class:`~explorer.surfaces.Surface` (read by :func:`explorer.render.context.sees_only_fronts`)."""
        return bounds_a_solid(self.positions, self.faces)

    @cached_property
    def centre(self) -> tuple[float, float, float]:
        """The middle of the vertices' bounding box."""
        lo, hi = self.positions.min(axis=0), self.positions.max(axis=0)
        return tuple(float(c) for c in 0.5 * (lo + hi))

    @cached_property
    def scale(self) -> float:
        """The radius of a sphere around :attr:`centre` that holds every vertex."""
        return float(np.sqrt(((self.positions - np.asarray(self.centre)) ** 2).sum(axis=1).max()))

    def interpolate(self, values, tri, bary) -> np.ndarray:
        """Barycentric blend of a per-vertex array at pixels: values (V, ...) -> (P, ...)."""
        values = np.asarray(values)
        f = self.faces[tri]
        shape = (-1,) + (1,) * (values.ndim - 1)
        out = values[f[:, 0]] * bary[:, 0].reshape(shape)
        out += values[f[:, 1]] * bary[:, 1].reshape(shape)
        out += values[f[:, 2]] * bary[:, 2].reshape(shape)
        return out


def bounds_a_solid(positions, faces) -> bool:
    """Whether triangles (F, 3) over (V, 3) positions close up around a solid, wound counter-clockwise seen
    from outside: vertices at the same position are one (a uv seam splits them in a file), every edge
    is shared by exactly two triangles that run along it in opposite directions, and the enclosed signed
    volume is positive. Then a ray from outside always meets a front first. (The same positions as
    :func:`weld_seams` welds, to 1e-9.)"""
    if len(faces) == 0:
        return False
    same = _position_groups(positions)
    f = same[np.asarray(faces)]
    if np.any((f[:, 0] == f[:, 1]) | (f[:, 1] == f[:, 2]) | (f[:, 2] == f[:, 0])):
        return False  # a triangle folded onto an edge (a pole's fan): no clean closure to argue from
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    n = int(same.max()) + 1
    code = np.sort(directed[:, 0] * n + directed[:, 1])
    if np.any(code[1:] == code[:-1]):
        return False  # an edge run twice the same way: inconsistent winding, or more than two sheets
    # the edges run the other way, as a set, are the edges themselves (codes distinct, reversal one to one)
    if not np.array_equal(code, np.sort(directed[:, 1] * n + directed[:, 0])):
        return False  # an edge with no partner running the other way: a hole or a flipped neighbour
    p = np.asarray(positions, dtype=np.float64)[np.asarray(faces)]
    volume = np.einsum("ij,ij->i", p[:, 0], np.cross(p[:, 1], p[:, 2])).sum() / 6.0
    return bool(volume > 0.0)


def grid_uv(nu: int, nv: int) -> np.ndarray:
    """(nv+1, nu+1, 2) vertex (u, v) of a grid; the seam column u = 1 is duplicated."""
    u = np.linspace(0.0, 1.0, nu + 1)
    v = np.linspace(0.0, 1.0, nv + 1)
    uu, vv = np.meshgrid(u, v)
    return np.stack((uu, vv), axis=-1)


def grid_faces(nu: int, nv: int) -> np.ndarray:
    """Two counter-clockwise (seen from the Ou x Ov side) triangles per grid cell, (2 nu nv, 3)."""
    idx = np.arange((nu + 1) * (nv + 1)).reshape(nv + 1, nu + 1)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()
    c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()
    return np.concatenate((np.stack((a, b, c), 1), np.stack((a, c, d), 1))).astype(np.int64)


def check_tessellation(nu: int, nv: int) -> None:
    if not (1 <= nu <= MAX_TESSELLATION and 1 <= nv <= MAX_TESSELLATION):
        raise ValueError(f"tessellation must be between 1 and {MAX_TESSELLATION} per direction, got {nu}x{nv}")


def tessellate(surface: Surface, nu: int, nv: int) -> TriMesh:
    """A (nu x nv)-cell grid over the surface with analytic per-vertex frames."""
    check_tessellation(nu, nv)
    uv = grid_uv(nu, nv).reshape(-1, 2)
    ou, ov = surface.tangents(uv)
    return TriMesh(surface.point(uv), uv, grid_faces(nu, nv), ou, ov, surface.unit_normal(uv),
                   label=f"{surface.name}@{nu}x{nv}")


@dataclass(frozen=True)
class DisplacementSamples:
    """What truly displacing a mesh reads at its vertices, amplitude-free (slide "Surface Displacement").

    O, Ou, Ov, n, B, Bu, Bv (and dn/du, dn/dv on a parametric surface) at every vertex:
    :meth:`displace` turns them into the displaced mesh for any amplitude with a few
    multiply-adds, so the amplitude slider re-samples neither the surface nor the height.
    """

    uv: np.ndarray
    points: np.ndarray
    ou: np.ndarray
    ov: np.ndarray
    n: np.ndarray
    b: np.ndarray
    bu: np.ndarray
    bv: np.ndarray
    faces: np.ndarray
    label: str
    dn_du: np.ndarray | None = None  # None for a loaded mesh: it carries no curvature
    dn_dv: np.ndarray | None = None

    def displace(self, amplitude: float, compiled: bool = False) -> TriMesh:
        """O' = O + a B n, with the exact displaced normals per vertex (Blinn's N' on a loaded mesh).

        ``compiled``: by the compiled twin of :meth:`displaced_vertices` where it applies, the
        amplitude slider's step with ``displacement``.
        """
        check_bump(amplitude, *self._extremes)  # a height field from Python may be beyond the range
        points, normal = self.displaced_vertices(amplitude, compiled)
        out = TriMesh(points, self.uv, self.faces, self.ou, self.ov, normal, label=f"{self.label}+{amplitude:g}")
        out.__dict__["faces_key"] = self.faces_key  # the same faces at every amplitude: their key hashed once
        return out

    @accelerated
    def displaced_vertices(self, amplitude: float, compiled: bool = False) -> tuple[np.ndarray, np.ndarray]:
        """O' = O + a B n and the unit displaced normals at the vertices (the exact ones on a parametric
        surface, Blinn's on a loaded mesh)."""
        points = displace(self.points, self.n, self.b, amplitude)
        if self.dn_du is None:
            normal = perturb_blinn(self.ou, self.ov, self.n, self.bu, self.bv, amplitude)
        else:
            normal = exact_displaced_normal(self.ou, self.ov, self.n, self.dn_du, self.dn_dv, self.b, self.bu,
                                            self.bv, amplitude)
        return points, normalize(normal, fallback=self.n)

    @cached_property
    def faces_key(self) -> tuple:
        """:attr:`TriMesh.faces_key` of every displaced mesh made from these samples."""
        return array_key(self.faces)

    @cached_property
    def _extremes(self) -> tuple:
        """max |B|, max |Bu|, max |Bv| (NaN or inf where a value is), each as a one-element array of its
        dtype: all that :func:`explorer.limits.check_bump` reads of them, found once per sample set."""
        return tuple(np.abs(x).max(keepdims=True).ravel() if np.size(x) else np.asarray(x)
                     for x in (self.b, self.bu, self.bv))

    @cached_property
    def handedness(self) -> np.ndarray:
        """The bitangent sign w per vertex (:func:`explorer.frame.handedness`): amplitude-free, computed once."""
        return np.ascontiguousarray(handedness(self.ou, self.ov, self.n), dtype=np.float64)

    @cached_property
    def _float64(self) -> bool:
        """Every per-vertex array float64 and C-contiguous, as the compiled displacement reads them."""
        arrays = (self.points, self.ou, self.ov, self.n, self.dn_du, self.dn_dv, self.b, self.bu, self.bv)
        return all(x.dtype == np.float64 and x.flags.c_contiguous for x in arrays)


def displacement_grid(surface: Surface, height: HeightField, nu: int, nv: int) -> DisplacementSamples:
    """The amplitude-free samples of a (nu x nv)-cell grid over the surface, for :meth:`DisplacementSamples.displace`."""
    check_tessellation(nu, nv)
    uv = grid_uv(nu, nv).reshape(-1, 2)
    ou, ov = surface.tangents(uv)
    bu, bv = height.gradient(uv)
    dn_du, dn_dv = surface.normal_derivatives(uv)
    return DisplacementSamples(uv, surface.point(uv), ou, ov, surface.unit_normal(uv), height.height(uv), bu, bv,
                               grid_faces(nu, nv), f"{surface.name}@{nu}x{nv}", dn_du, dn_dv)


def displacement_at_vertices(mesh: TriMesh, height: HeightField) -> DisplacementSamples:
    """The amplitude-free samples of a loaded mesh at its own vertices (it is not subdivided).

    Approximation: the copies of a vertex that a uv seam or pole splits (one position, several
    (u, v)) take the mean of their heights, as their normals are welded (:func:`weld_seams`), so
    they move together and the displaced mesh stays closed. Each copy's own height would tear a
    crack wherever the height image does not match across the seam; its gradient Bu, Bv stays its
    own (it is taken in that copy's tangent frame).
    """
    bu, bv = height.gradient(mesh.uv)
    b = _mean_per_position(mesh.positions, height.height(mesh.uv)[:, None])[:, 0]
    return DisplacementSamples(mesh.uv, mesh.positions, mesh.ou, mesh.ov, mesh.normals, b, bu, bv,
                               mesh.faces, mesh.label)


def tessellate_displaced(surface: Surface, height: HeightField, amplitude: float, nu: int, nv: int) -> TriMesh:
    """The surface truly displaced, O' = O + a B n, with the exact displaced normals per vertex."""
    return displacement_grid(surface, height, nu, nv).displace(amplitude)


def displace_mesh(mesh: TriMesh, height: HeightField, amplitude: float) -> TriMesh:
    """A loaded mesh truly displaced at its own vertices, O' = O + a B n.

    A mesh carries no curvature, so the vertex normals are Blinn's N' from the vertex
    tangents (the a B dn terms are unknown and dropped). The mesh is not subdivided:
    bumps finer than its triangles cannot show (the point of lesson 4).
    """
    return displacement_at_vertices(mesh, height).displace(amplitude)


def uv_tangents(positions, uv, faces) -> tuple[np.ndarray, np.ndarray]:
    """Per-vertex Ou, Ov from triangle edges and uv differences, summed over adjacent faces."""
    p0, p1, p2 = (positions[faces[:, i]] for i in range(3))
    t0, t1, t2 = (uv[faces[:, i]] for i in range(3))
    e1, e2 = p1 - p0, p2 - p0
    d1, d2 = t1 - t0, t2 - t0
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    ok = np.abs(det) > 1e-14
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)[:, None]
    # Weight by triangle area so that small slivers do not dominate: scale by |e1 x e2|.
    area = np.linalg.norm(cross(e1, e2), axis=1)[:, None]
    fu = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inv
    fv = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inv
    ou = np.zeros_like(positions)
    ov = np.zeros_like(positions)
    for i in range(3):  # three scatter-adds, one per corner, not a loop over points
        np.add.at(ou, faces[:, i], fu * area)
        np.add.at(ov, faces[:, i], fv * area)
    count = np.zeros(len(positions))
    for i in range(3):
        np.add.at(count, faces[:, i], area[:, 0])
    count = np.where(count > 0, count, 1.0)[:, None]
    return ou / count, ov / count


def load_mesh(path) -> TriMesh:
    """Load a UV-mapped triangle mesh (OBJ, PLY, ...) through trimesh, with the file's own vertex normals
    where it has them.

    Raises
    ------
    ValueError
        If the file is missing, unreadable, has no faces or no texture coordinates.
    """
    import trimesh

    p = Path(path)
    if not p.is_file():
        raise ValueError(f"mesh file {str(p)!r} does not exist")
    try:
        # Not force="mesh": that path drops the file's own vertex normals (trimesh 4.x); a file
        # of several parts comes back as a Scene and is joined here instead.
        m = trimesh.load(str(p), process=False)
        if isinstance(m, trimesh.Scene):
            m = m.to_mesh() if len(m.geometry) else None
    except Exception as exc:
        raise ValueError(f"cannot read mesh {str(p)!r}: {type(exc).__name__}: {exc}".splitlines()[0]) from None
    if not hasattr(m, "faces") or len(m.faces) == 0:
        raise ValueError(f"mesh {str(p)!r} has no triangles")
    uv = getattr(getattr(m, "visual", None), "uv", None)
    if uv is None or len(uv) != len(m.vertices):
        raise ValueError(f"mesh {str(p)!r} has no per-vertex texture coordinates")
    pos = np.asarray(m.vertices, dtype=np.float64)
    faces = np.asarray(m.faces, dtype=np.int64)
    uv = np.asarray(uv, dtype=np.float64)
    if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(uv))):
        raise ValueError(f"mesh {str(p)!r} has non-finite vertices or uv")
    normals = np.asarray(m.vertex_normals, dtype=np.float64)  # the file's (OBJ vn), else trimesh's area-weighted
    if normals.shape != pos.shape or not np.all(np.isfinite(normals)):
        raise ValueError(f"mesh {str(p)!r} has non-finite vertex normals")
    normals = normalize(normals)
    ou, ov = uv_tangents(pos, uv, faces)
    normals, ou, ov = weld_seams(pos, normals, ou, ov)
    return TriMesh(pos, uv, faces, ou, ov, normals, label=p.name)


def weld_seams(positions, normals, ou, ov):
    """Average the frames of vertices that share a position (a uv seam splits them), so no crease shows there.

    Each vertex of a seam (or a pole) sees only the triangles on its side; the normal
    is averaged over every vertex at the same position (the surface is taken to be
    smooth, as bump mapping assumes). A tangent is averaged only with the copies that
    point the same way (cosine to the group's mean > 0.5): across a mirrored uv seam or
    at a pole, where the copies' Ou point apart, each keeps its own.
    """
    out = []
    for vec, always in ((normals, True), (ou, False), (ov, False)):
        mean = _mean_per_position(positions, vec)
        if always:
            out.append(normalize(mean, fallback=vec))
            continue
        cos = np.sum(vec * mean, axis=1) / np.maximum(np.linalg.norm(vec, axis=1) * np.linalg.norm(mean, axis=1), 1e-300)
        out.append(np.where((cos > 0.5)[:, None], mean, vec))
    return tuple(out)


def _position_groups(positions) -> np.ndarray:
    """Per vertex, the number of its position among the distinct positions (to 1e-9): (V,) int."""
    _, group = np.unique(np.round(np.asarray(positions, dtype=np.float64), 9), axis=0, return_inverse=True)
    return group.ravel()


def _mean_per_position(positions, values) -> np.ndarray:
    """Per vertex, the mean of (V, C) ``values`` over every vertex at its position (:func:`_position_groups`)."""
    group = _position_groups(positions)
    total = np.zeros((group.max() + 1, values.shape[1]))
    np.add.at(total, group, values)
    return total[group] / np.bincount(group)[group][:, None]


def mesh_geometry(mesh: TriMesh, tri, bary) -> SurfaceSample:
    """Per-pixel geometry of a mesh: interpolated position, tangents and renormalized normal."""
    n = normalize(mesh.interpolate(mesh.normals, tri, bary))
    ou = mesh.interpolate(mesh.ou, tri, bary)
    ov = mesh.interpolate(mesh.ov, tri, bary)
    # Mirrored uv islands (Ou x Ov against n) are handled by the bitangent sign (explorer.frame.handedness).
    return SurfaceSample(mesh.interpolate(mesh.uv, tri, bary), mesh.interpolate(mesh.positions, tri, bary), ou, ov, n)


def companion_paths(path) -> list[Path]:
    """The files written beside a mesh file: ``NAME.mtl`` next to ``NAME.obj`` (its material); none for PLY."""
    p = Path(path)
    return [p.with_suffix(".mtl")] if p.suffix.lower() == ".obj" else []


def mesh_files(mesh: TriMesh, path) -> dict[Path, bytes]:
    """The bytes of a mesh file and its companions, ``{path: bytes}``, nothing written yet.

    OBJ keeps the texture coordinates (``vt``) and names its material file
    ``NAME.mtl`` beside it (``mtllib`` relative, so the pair can move together). The
    material has no texture image: the displaced surface has none of its own (trimesh
    would otherwise write a 2x2 grey placeholder ``material_0.png`` into the current folder).
    PLY is one file.
    """
    import trimesh
    from trimesh.exchange.obj import export_obj

    p = Path(path)
    tm = trimesh.Trimesh(vertices=np.asarray(mesh.positions), faces=np.asarray(mesh.faces),
                         vertex_normals=np.asarray(mesh.normals), process=False)
    tm.visual = trimesh.visual.TextureVisuals(uv=np.asarray(mesh.uv))
    if p.suffix.lower() != ".obj":
        return {p: bytes(tm.export(file_type=p.suffix.lower().lstrip(".")))}
    (mtl,) = companion_paths(p)
    text, extras = export_obj(tm, return_texture=True, mtl_name=mtl.name)
    material = extras[mtl.name].decode("utf-8")
    material = "\n".join(line for line in material.splitlines() if not line.startswith("map_")) + "\n"
    return {p: text.encode("utf-8"), mtl: material.encode("utf-8")}


def export_mesh(mesh: TriMesh, path) -> list[Path]:
    """Write a mesh (for example the displaced surface) as OBJ (with its ``.mtl``) or PLY, atomically.

    Returns
    -------
    list of Path
        Every file written.
    """
    from ..outputs import write_files

    return write_files(mesh_files(mesh, path))
