"""Lesson 4: displacement O' = O + B N, with N the unit normal (slide "The New Normal")."""

import numpy as np

from explorer.heights import make_height
from explorer.lesson import Lesson, cpu, picture, right, wrong
from explorer.lighting import BACKGROUND, combine, diffuse_specular, half_vector
from explorer.render.context import scene_camera
from explorer.render.mesh import grid_faces, grid_uv, TriMesh
from explorer.render.raster import rasterize
from explorer.surfaces import make_surface
from explorer.vecmath import cross, norm, normalize


def displaced_mesh_image(scene, s, raw):
    """Render O + a B n (raw=False) or the mistake O + a B (Ou x Ov) / max|Ou x Ov| (raw=True).

    Both meshes get the same treatment (vertex normals from their own faces), so the
    pictures differ only by the direction of the displacement.
    """
    surface = make_surface(scene.surface)
    nu, nv = scene.effective_displace_tessellation
    uv = grid_uv(nu, nv).reshape(-1, 2)
    ou, ov = surface.tangents(uv)
    direction = cross(ou, ov)
    if raw:
        direction = direction / norm(direction).max()  # the unit normal at the equator, shorter elsewhere
    else:
        direction = surface.unit_normal(uv)
    b = make_height(scene.height, scene.k).height(uv)
    pos = surface.point(uv) + scene.effective_amplitude * b[:, None] * direction
    faces = grid_faces(nu, nv)
    # Vertex normals of the displaced mesh: area-weighted face normals.
    p0, p1, p2 = (pos[faces[:, i]] for i in range(3))
    fn = cross(p1 - p0, p2 - p0)
    vn = np.zeros_like(pos)
    for i in range(3):
        np.add.at(vn, faces[:, i], fn)
    vn = normalize(vn, fallback=surface.unit_normal(uv))
    mesh = TriMesh(pos, uv, faces, ou, ov, vn, label="raw-N displacement")
    cam = scene_camera(scene)
    r = rasterize(mesh, cam, s, s)
    n = normalize(mesh.interpolate(mesh.normals, r.tri, r.bary))
    pts = mesh.interpolate(mesh.positions, r.tri, r.bary)
    l = scene.light.direction_to(pts)
    d, sp = diffuse_specular(n, l, half_vector(l, cam.view_vectors(pts)), scene.material.shininess)
    img = r.scatter(combine(d, sp, scene.material, scene.light), 0.0)
    img[~r.mask] = BACKGROUND
    return img


class Displacement(Lesson):
    name = "displacement"
    title = "Displacement: O' = O + B N"
    slide = "Surface Displacement; The New Normal"

    def story(self):
        self.set(surface="sphere", height="brick", technique="displacement")
        a = self.scene.effective_amplitude
        nu, nv = self.scene.effective_displace_tessellation
        self.snap("amplitude", cpu(label=f"a = {a / 2:g}", amplitude=a / 2), cpu(label=f"a = {a:g}"),
                  cpu(label=f"a = {4 * a:g}", amplitude=4 * a),
                  formula=r"$O'(u,v) = O(u,v) + a\,B(u,v)\,n$",
                  caption=f"Every vertex of a {nu} x {nv} grid moves along the unit normal by a B(u, v); the "
                          "amplitude a (world units) turns the dimensionless height into a length.")
        self.set(amplitude=3 * a)
        self.snap("unit-normal", wrong(self.mesh_panel(raw=True), "O + a B N / max|N|"),
                  right(self.mesh_panel(raw=False), "O + a B n, n = N / |N|"), key=True,
                  formula=r"$O' = O + B\,\frac{N}{\Vert N \Vert} \quad \mathrm{not} \quad O + B\,N$",
                  caption="The slide insists on N = N/|N|. Displacing along the raw Ou x Ov (even scaled to match at "
                          "the equator) makes the bumps fade towards the pole, where |N| goes to 0 (a = "
                          f"{3 * a:g}, both meshes lit with normals from their own faces).")
        self.set(amplitude=None)
        self.snap("tessellation", cpu(label="displaced, 48 x 24 grid", displace_tessellation=(48, 24)),
                  cpu(label=f"displaced, {nu} x {nv} grid"), cpu(label="bump mapped, 96 x 48", technique="blinn"),
                  formula=r"$\mathrm{triangles:}\ 2\,n_u n_v$",
                  caption=f"Real displacement is only as fine as its mesh: 2,304 triangles blur the bricks, "
                          f"{2 * nu * nv:,} resolve them. Bump mapping gets the detail per pixel from 9,216.")

    def mesh_panel(self, raw):
        scene = self.scene
        return picture(lambda w, h: displaced_mesh_image(scene, max(16, min(w, h)), raw))
