"""The compiled rasterizer equals the numpy reference: same pixels, same triangles, same numbers.

``rasterize`` (numba, explorer.render.fast.raster_kernels) must give exactly the covered
pixel set and the triangle per pixel of ``rasterize_reference`` (numpy), with
barycentrics, (u, v) and depth to 1e-9 -- on every built-in surface and the pebble
mesh, perspective and orthographic, with triangles crossing the image border or
behind the eye, with pixel centres exactly on shared edges (where the tie rules
decide), at tiny and odd sizes, and on empty and degenerate input.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from explorer.render.camera import Camera, preset_camera
from explorer.render.mesh import TriMesh, load_mesh, tessellate
from explorer.render.raster import Raster, rasterize, rasterize_reference
from explorer.render.fast import raster_kernels
from explorer.render.fast.raster_kernels import project, rasterize_fast
from explorer.surfaces import make_surface

TESSELLATION = {"plane": (32, 32), "sphere": (96, 48), "torus": (96, 48), "cylinder": (96, 24)}


def _mesh(name):
    if name == "pebble":
        return load_mesh("assets/pebble.obj")
    return tessellate(make_surface(name), *TESSELLATION[name])


MESHES = {name: _mesh(name) for name in (*TESSELLATION, "pebble")}


def _cameras(surface_name: str) -> dict[str, Camera]:
    """Presets, plus views where triangles cross the image border or lie behind the eye."""
    preset = "sphere" if surface_name == "pebble" else surface_name
    d = preset_camera("default", preset)
    top = preset_camera("top", preset)
    r, u, _ = d.basis()
    shift = np.linalg.norm(np.subtract(d.target, d.eye)) * 0.12
    cams = {name: preset_camera(name, preset) for name in ("default", "top", "front")}
    cams["zoomed"] = Camera(eye=d.eye, target=d.target, up=d.up, fov_deg=d.fov_deg / 4)
    cams["off-screen"] = Camera(eye=tuple(np.add(d.eye, shift * r + 0.5 * shift * u)),
                                target=tuple(np.add(d.target, shift * r + 0.5 * shift * u)), up=d.up, fov_deg=d.fov_deg)
    cams["ortho-zoomed"] = Camera(eye=tuple(np.add(top.eye, (0.31, -0.17 - 0.4 * np.linalg.norm(top.eye), 0.0))),
                                  target=tuple(np.add(top.target, (0.31, -0.17, 0.0))), up=top.up, orthographic=True,
                                  ortho_height=top.ortho_height / 3.7)
    if surface_name == "cylinder":  # exactly along the axis: the open tube's wall is edge-on
        cams["axis"] = Camera(eye=(0.0, 0.0, 5.0), target=(0.0, 0.0, 0.0), up=(0, 1, 0), orthographic=True,
                              ortho_height=2.3)
    # Eye just above the surface, looking along it: corners behind the eye, huge screen coordinates.
    t = np.asarray(d.target)
    if surface_name == "plane":
        cams["grazing"] = Camera(eye=(0.5, 0.3, 0.02), target=(0.5, 1.0, 0.0), up=(0, 0, 1), fov_deg=80)
    else:
        cams["inside"] = Camera(eye=tuple(t + (0.05, 0.02, 0.1)), target=tuple(t + (1.0, 0.3, 0.2)), up=(0, 0, 1),
                                fov_deg=100)
    return cams


CASES = [(m, c) for m in MESHES for c in _cameras(m)]


def assert_same_raster(fast: Raster, ref: Raster):
    """Identical pixel set and triangles; barycentrics, uv and depth to 1e-9."""
    assert fast.index.dtype == np.int64 and fast.tri.dtype == np.int64
    assert fast.bary.dtype == np.float64 and fast.depth.dtype == np.float64
    assert fast.bary.shape == (len(fast.index), 3) and fast.depth.shape == fast.index.shape
    assert np.all(np.diff(fast.index) > 0), "pixels must be in ascending row-major order"
    assert np.array_equal(fast.index, ref.index), "covered pixel sets differ"
    assert np.array_equal(fast.tri, ref.tri), "triangle per pixel differs"
    if len(ref.index):
        assert np.abs(fast.bary - ref.bary).max() <= 1e-9
        assert np.abs(fast.uv - ref.uv).max() <= 1e-9
        assert np.all(np.abs(fast.depth - ref.depth) <= 1e-9 * np.abs(ref.depth))
    assert np.array_equal(fast.mask, ref.mask)


@pytest.mark.parametrize("mesh_name,camera_name", CASES, ids=[f"{m}-{c}" for m, c in CASES])
def test_compiled_equals_reference(mesh_name, camera_name):
    mesh = MESHES[mesh_name]
    cam = _cameras(mesh_name)[camera_name]
    w, h = 161, 120  # odd, non-square
    fast, ref = rasterize(mesh, cam, w, h), rasterize_reference(mesh, cam, w, h)
    # The open cylinder seen exactly along its axis shows only edge-on triangles, which are dropped.
    assert (len(ref.index) > 0) != (mesh_name == "cylinder" and camera_name == "axis")
    assert_same_raster(fast, ref)


@pytest.mark.parametrize("mesh_name,camera_name", CASES, ids=[f"{m}-{c}" for m, c in CASES])
def test_compiled_equals_reference_culling_back_faces(mesh_name, camera_name):
    """With back faces culled (a closed surface seen from outside) the two still give one record, in which
    every pixel sees a triangle wound counter-clockwise from the eye."""
    mesh = MESHES[mesh_name]
    cam = _cameras(mesh_name)[camera_name]
    w, h = 161, 120
    fast, ref = rasterize(mesh, cam, w, h, cull_back=True), rasterize_reference(mesh, cam, w, h, cull_back=True)
    assert_same_raster(fast, ref)
    px, py, _ = cam.project(mesh.positions, w, h)
    f = mesh.faces[ref.tri]
    area = (px[f[:, 1]] - px[f[:, 0]]) * (py[f[:, 2]] - py[f[:, 0]]) - (px[f[:, 2]] - px[f[:, 0]]) * (py[f[:, 1]] - py[f[:, 0]])
    assert np.all(area < 0)


@pytest.mark.parametrize("mesh_name", ["sphere", "torus", "pebble"])
def test_culling_the_backs_of_a_closed_surface_seen_from_outside_changes_nothing(mesh_name):
    """Seen from outside, a closed mesh shows its fronts only: the record without the backs is the record
    with them (both windings kept), pixel for pixel; the backs are about half the triangles."""
    mesh = MESHES[mesh_name]
    for camera_name in ("default", "top", "front", "zoomed", "off-screen", "ortho-zoomed"):
        cam = _cameras(mesh_name)[camera_name]
        assert_same_raster(rasterize(mesh, cam, 203, 157, cull_back=True), rasterize(mesh, cam, 203, 157))
    px, py, _ = _cameras(mesh_name)["default"].project(mesh.positions, 203, 157)
    f = mesh.faces
    area = (px[f[:, 1]] - px[f[:, 0]]) * (py[f[:, 2]] - py[f[:, 0]]) - (px[f[:, 2]] - px[f[:, 0]]) * (py[f[:, 1]] - py[f[:, 0]])
    assert 0.3 < (area > 0).mean() < 0.7


def test_a_mesh_bounds_a_solid_only_when_closed_and_wound_outwards():
    """The pebble closes up (its uv seams split vertices at one position, merged for the test); a tetrahedron
    wound counter-clockwise from outside does, its mirror winding does not, nor does anything with a hole,
    an open grid, or a tessellation whose poles fold triangles onto an edge (the sphere's own closure is
    its Surface's)."""
    from explorer.render.mesh import bounds_a_solid

    pebble = MESHES["pebble"]
    assert pebble.closed and bounds_a_solid(pebble.positions, pebble.faces)
    assert not bounds_a_solid(pebble.positions, pebble.faces[1:])  # a hole
    assert not bounds_a_solid(pebble.positions, pebble.faces[:, ::-1])  # fronts inside
    tet = np.array([[0.0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]])
    faces = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    assert bounds_a_solid(tet, faces) and not bounds_a_solid(tet, faces[:, ::-1])
    assert not bounds_a_solid(tet, np.vstack([faces[:3], faces[3, ::-1]]))  # one face flipped
    assert not MESHES["plane"].closed and not MESHES["sphere"].closed and not bounds_a_solid(tet, faces[:0])
    c, r = np.asarray(pebble.centre), pebble.scale
    assert np.all(np.linalg.norm(pebble.positions - c, axis=1) <= r * (1 + 1e-12))


def test_culling_leaves_the_plane_seen_from_below_empty():
    """A back is dropped whatever it would show: under the plane every triangle turns its back."""
    cam = Camera(eye=(0.5, -0.6, -1.4), target=(0.5, 0.5, 0.0), up=(0, 0, 1))
    assert len(rasterize(MESHES["plane"], cam, 64, 48).index) > 0
    for fn in (rasterize, rasterize_reference):
        assert len(fn(MESHES["plane"], cam, 64, 48, cull_back=True).index) == 0


def test_views_cross_the_image_border_and_the_eye():
    """The edge cases are real: triangles cut by the border, and corners behind the eye."""
    for mesh_name, cam_name in (("sphere", "zoomed"), ("torus", "off-screen"), ("plane", "ortho-zoomed"),
                                ("plane", "zoomed")):
        mesh, cam = MESHES[mesh_name], _cameras(mesh_name)[cam_name]
        px, py, _ = cam.project(mesh.positions, 161, 120)
        x, y = px[mesh.faces], py[mesh.faces]
        inside = (x >= 0) & (x <= 161) & (y >= 0) & (y <= 120)
        assert np.any(inside.any(1) & ~inside.all(1)), (mesh_name, cam_name)
    for mesh_name, cam_name in (("plane", "grazing"), ("sphere", "inside")):
        mesh, cam = MESHES[mesh_name], _cameras(mesh_name)[cam_name]
        z = cam.project(mesh.positions, 64, 64)[2][mesh.faces]
        assert np.any((z <= 1e-6).any(1) & (z > 1e-6).any(1)), (mesh_name, cam_name)


def test_pixel_centres_exactly_on_shared_edges():
    """Orthographic top view of the 32x32 plane at 64^2 placed so that every grid line and every
    cell diagonal runs exactly through pixel centres: shared-edge pixels pass the inside test for
    two (or six) triangles, and the depth and index tie rules pick the winner."""
    mesh = MESHES["plane"]
    c = 0.5 - 1 / 128
    cam = Camera(eye=(c, c, 3.0), target=(c, c, 0.0), up=(0, 1, 0), orthographic=True, ortho_height=1.0)
    px, py, _ = cam.project(mesh.positions, 64, 64)
    assert np.all(px - np.floor(px) == 0.5) and np.all(py - np.floor(py) == 0.5)  # vertices at pixel centres
    fast, ref = rasterize(mesh, cam, 64, 64), rasterize_reference(mesh, cam, 64, 64)
    assert_same_raster(fast, ref)
    # Many pixels are on an edge: a barycentric is (within rounding) zero there.
    on_edge = (np.abs(ref.bary) < 1e-12).any(1)
    assert on_edge.sum() > 1000
    assert fast.mask.all()  # the square spans pixel centres 0.5 .. 64.5: every centre is on or inside it
    # Same view in perspective, aligned up to the projection's rounding.
    pcam = Camera(eye=(c, c, 3.0), target=(c, c, 0.0), up=(0, 1, 0), fov_deg=2 * np.degrees(np.arctan(1 / 6)))
    assert_same_raster(rasterize(mesh, pcam, 64, 64), rasterize_reference(mesh, pcam, 64, 64))


def test_equal_depth_goes_to_the_lowest_triangle_index():
    """A farther triangle, then the same triangle twice: the first copy wins every pixel the copies
    cover (bit-equal depths tie, the lower index wins). A copy with its corners rotated computes
    its barycentrics in another order, so rounding -- exactly as in the reference -- decides."""
    pos = np.array([[0.1, 0.1, 0.0], [0.9, 0.1, 0.0], [0.5, 0.9, 0.0], [0.0, 0.0, -0.5], [1.0, 0.0, -0.5],
                    [0.5, 1.0, -0.5]])
    faces = np.array([[3, 4, 5], [0, 1, 2], [0, 1, 2], [2, 0, 1]])
    mesh = _raw_mesh(pos, faces)
    for cam in (Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), orthographic=True, ortho_height=1.0),
                Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), fov_deg=30)):
        fast, ref = rasterize(mesh, cam, 37, 37), rasterize_reference(mesh, cam, 37, 37)
        assert_same_raster(fast, ref)
        assert 2 not in fast.tri
        assert np.sum(fast.tri == 1) > 100
        first_two = rasterize(_raw_mesh(pos, faces[:3]), cam, 37, 37)
        assert 1 in first_two.tri and 2 not in first_two.tri


def test_ties_go_to_the_lowest_index_whichever_side_is_drawn_first():
    """The kernel draws a band's triangles of one screen winding first (the side facing the camera) and
    the others after, culling those surely hidden: a tie between a copy of either winding still goes to
    the lower index, and a hidden triangle of the second pass changes nothing."""
    pos = np.array([[0.1, 0.1, 0.0], [0.9, 0.1, 0.0], [0.5, 0.9, 0.0], [0.0, 0.0, -0.5], [1.0, 0.0, -0.5],
                    [0.5, 1.0, -0.5]])
    cams = (Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), orthographic=True, ortho_height=1.0),
            Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), fov_deg=30))
    # the flipped copy (1, 0, 2) has the same depths with the other winding; several of the near winding
    # make it the first pass's side, the far triangles behind them are culled in the second
    near = [[0, 1, 2], [0, 2, 1], [1, 0, 2], [0, 1, 2]]
    for faces in ([[3, 4, 5], [1, 0, 2], *near], [[0, 1, 2], [1, 0, 2], [3, 5, 4], [4, 3, 5]], [[1, 0, 2], [0, 1, 2]]):
        mesh = _raw_mesh(pos, np.array(faces))
        for cam in cams:
            fast, ref = rasterize(mesh, cam, 37, 37), rasterize_reference(mesh, cam, 37, 37)
            assert_same_raster(fast, ref)
            lowest_near = min(i for i, f in enumerate(faces) if max(f) <= 2)
            assert np.sum(fast.tri == lowest_near) > 100


def test_a_triangle_of_the_second_pass_just_in_front_is_drawn():
    """The culling of the second pass is conservative: a triangle of the other winding 1% nearer than what
    the first pass drew over its tiles is drawn, not culled."""
    pos = np.array([[-1.0, -1.0, 0.0], [3.0, -1.0, 0.0], [-1.0, 3.0, 0.0],  # A: far, the whole view
                    [1.0, 1.0, 1.5], [0.2, 1.0, 1.5], [1.0, 0.2, 1.5],  # C: near, same winding (makes it the first)
                    [0.3, 0.3, 0.03], [0.5, 0.7, 0.03], [0.7, 0.3, 0.03]])  # B: the other winding, 1% nearer than A
    mesh = _raw_mesh(pos, np.array([[0, 1, 2], [3, 4, 5], [6, 7, 8]]))
    for cam in (Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), orthographic=True, ortho_height=1.0),
                Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), fov_deg=30)):
        fast, ref = rasterize(mesh, cam, 64, 64), rasterize_reference(mesh, cam, 64, 64)
        assert_same_raster(fast, ref)
        assert np.sum(fast.tri == 2) > 100 and np.sum(fast.tri == 1) > 50


def _raw_mesh(pos, faces):
    pos = np.asarray(pos, dtype=np.float64)
    n = len(pos)
    z3 = np.zeros((n, 3))
    return TriMesh(pos, pos[:, :2].copy(), np.asarray(faces, dtype=np.int64), z3, z3, z3 + (0, 0, 1), "raw")


@pytest.mark.parametrize("size", [(1, 1), (3, 2), (2, 3), (7, 5), (5, 7), (33, 17), (1, 40), (40, 1)])
@pytest.mark.parametrize("mesh_name", ["sphere", "plane"])
@pytest.mark.parametrize("camera_name", ["default", "top"])
def test_small_and_odd_sizes(size, mesh_name, camera_name):
    mesh = MESHES[mesh_name]
    cam = _cameras(mesh_name)[camera_name]
    assert_same_raster(rasterize(mesh, cam, *size), rasterize_reference(mesh, cam, *size))


def test_camera_looking_away_gives_an_empty_raster():
    mesh = MESHES["sphere"]
    cam = Camera(eye=(0.0, 0.0, 5.0), target=(0.0, 0.0, 10.0), up=(0, 1, 0))
    fast, ref = rasterize(mesh, cam, 64, 48), rasterize_reference(mesh, cam, 64, 48)
    assert len(ref.index) == 0
    assert_same_raster(fast, ref)
    assert fast.bary.shape == (0, 3) and not fast.mask.any()


@pytest.mark.filterwarnings("ignore:invalid value encountered in cast:RuntimeWarning")  # the reference, on NaN
def test_degenerate_mesh():
    """Repeated corners, collinear corners, a sliver, a corner behind the eye, a NaN corner, plus a
    sound triangle (and its mirror image): only what the reference keeps is kept."""
    pos = np.array([
        [0.2, 0.2, 0.0], [0.8, 0.2, 0.0], [0.5, 0.8, 0.0],  # 0-2: a sound triangle
        [0.1, 0.5, 0.0], [0.5, 0.5, 0.0], [0.9, 0.5, 0.0],  # 3-5: collinear
        [0.1, 0.9, 0.0], [0.9, 0.9, 0.0], [0.5, 0.9 + 3e-14, 0.0],  # 6-8: a sliver of ~1e-10 pixel^2
        [0.5, 0.5, 5.0],  # 9: behind the eye (eye at z = 3, looking down)
        [np.nan, 0.5, 0.0],  # 10
    ])
    faces = np.array([[0, 0, 1], [1, 1, 1], [3, 4, 5], [6, 7, 8], [0, 1, 9], [10, 1, 2], [0, 1, 2], [2, 1, 0]])
    mesh = _raw_mesh(pos, faces)
    for cam in (Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), fov_deg=30),
                Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0), orthographic=True, ortho_height=1.0)):
        fast, ref = rasterize(mesh, cam, 48, 40), rasterize_reference(mesh, cam, 48, 40)
        assert_same_raster(fast, ref)
        assert 6 in fast.tri and set(np.unique(fast.tri)) <= {3, 6, 7}
    empty = _raw_mesh(pos, np.zeros((0, 3), dtype=np.int64))
    cam = Camera(eye=(0.5, 0.5, 3.0), target=(0.5, 0.5, 0.0), up=(0, 1, 0))
    assert_same_raster(rasterize(empty, cam, 16, 16), rasterize_reference(empty, cam, 16, 16))


def test_parallel_and_serial_kernels_agree():
    """The banded parallel path visits each pixel's triangles in the same ascending order."""
    for mesh_name, cam_name in (("torus", "default"), ("plane", "top"), ("pebble", "zoomed")):
        mesh, cam = MESHES[mesh_name], _cameras(mesh_name)[cam_name]
        px, py, pz = cam.project(mesh.positions, 203, 157)
        a = rasterize_fast(px, py, pz, mesh.faces, 203, 157, cam.orthographic, parallel=False)
        b = rasterize_fast(px, py, pz, mesh.faces, 203, 157, cam.orthographic, parallel=True)
        for x, y in zip(a, b):
            assert np.array_equal(x, y)


def test_chunked_setup_and_binning_do_not_depend_on_the_chunks():
    """A fine grid (the default displacement tessellation) is set up and binned in several chunks on the
    parallel path and in one on the serial path: the same record, and the reference's."""
    mesh = tessellate(make_surface("sphere"), 384, 192)
    cam = _cameras("sphere")["default"]
    px, py, pz = cam.project(mesh.positions, 256, 256)
    assert len(mesh.faces) >= raster_kernels.PARALLEL_TRIANGLES and len(mesh.faces) // 4096 > 2  # several chunks
    a = rasterize_fast(px, py, pz, mesh.faces, 256, 256, False, parallel=False)
    b = rasterize_fast(px, py, pz, mesh.faces, 256, 256, False, parallel=True)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    assert_same_raster(rasterize(mesh, cam, 256, 256), rasterize_reference(mesh, cam, 256, 256))


def test_stage_times_split_the_call_and_change_nothing():
    """``stages`` gets the setup, scan and gather seconds, which fit in the call's own time, and the record
    is the one a call without it gives."""
    mesh = MESHES["torus"]
    cam = _cameras("torus")["default"]
    px, py, pz = cam.project(mesh.positions, 97, 61)
    plain = rasterize_fast(px, py, pz, mesh.faces, 97, 61, cam.orthographic, cull_back=True)
    stages = {}
    t = time.perf_counter()
    timed = rasterize_fast(px, py, pz, mesh.faces, 97, 61, cam.orthographic, cull_back=True, stages=stages)
    wall = time.perf_counter() - t
    assert sorted(stages) == ["gather", "scan", "setup"]
    assert all(s >= 0.0 for s in stages.values()) and sum(stages.values()) <= wall
    for x, y in zip(plain, timed):
        assert np.array_equal(x, y)


@pytest.mark.parametrize("orthographic", [False, True])
@pytest.mark.parametrize("n", [7, raster_kernels.PARALLEL_VERTICES + 3])
def test_compiled_projection_is_camera_project_bit_for_bit(orthographic, n):
    """raster_kernels.project (serial below PARALLEL_VERTICES, parallel above) gives Camera.project's doubles,
    points behind the eye and on its plane included."""
    rng = np.random.default_rng(n)
    cam = Camera(eye=(2.4, -3.6, 2.2), target=(0.1, 0.2, -0.3), up=(0, 0, 1), fov_deg=37.0,
                 orthographic=orthographic, ortho_height=2.7)
    points = rng.normal(0, 3, (n, 3))
    points[0] = cam.eye
    points[1] = np.add(cam.eye, cam.basis()[0])  # depth exactly 0
    for w, h in ((512, 512), (203, 157)):
        for x, y in zip(project(cam, points, w, h), cam.project(points, w, h)):
            assert np.array_equal(x, y)


def test_compiled_matches_reference_bit_for_bit_on_the_default_view():
    """Stronger than required: the kernel evaluates the reference's expressions in the same order,
    so barycentrics and depth are the very same doubles."""
    mesh = MESHES["sphere"]
    for cam_name in ("default", "top"):
        cam = _cameras("sphere")[cam_name]
        fast, ref = rasterize(mesh, cam, 256, 256), rasterize_reference(mesh, cam, 256, 256)
        assert np.array_equal(fast.bary, ref.bary) and np.array_equal(fast.depth, ref.depth)


@pytest.mark.parametrize("seed", range(6))
def test_random_soups(seed):
    """Seeded random triangle soups: overlapping, interpenetrating and coplanar triangles (depths that
    tie up to rounding), huge and tiny ones, corners behind the eye; random cameras and sizes."""
    rng = np.random.default_rng(seed)
    n = 300
    centres = rng.uniform(-1, 1, (n, 1, 3))
    scales = 10.0 ** rng.uniform(-2.5, 0.5, (n, 1, 1))
    pos = centres + scales * rng.normal(size=(n, 3, 3))
    # Coplanar copies: the same plane z = c, different corners, so depths differ by rounding only.
    flat = rng.uniform(-1, 1, (60, 3, 3))
    flat[:, :, 2] = 0.25
    pos = np.concatenate((pos, flat)).reshape(-1, 3)
    faces = np.arange(len(pos)).reshape(-1, 3)
    faces = np.concatenate((faces, faces[rng.permutation(len(faces))[:40]][:, [1, 2, 0]]))  # rotated repeats
    mesh = _raw_mesh(pos, faces)
    for k in range(4):
        eye = rng.normal(size=3)
        eye *= rng.uniform(0.3, 4.0) / np.linalg.norm(eye)
        cam = Camera(eye=tuple(eye), target=tuple(rng.uniform(-0.5, 0.5, 3)), up=(0, 0, 1),
                     fov_deg=float(rng.uniform(10, 120)), orthographic=bool(k == 3),
                     ortho_height=float(rng.uniform(0.5, 3)))
        w, h = (int(v) for v in rng.integers(1, 90, 2))
        assert_same_raster(rasterize(mesh, cam, w, h), rasterize_reference(mesh, cam, w, h))
