"""Lesson 7: the perturbation as a rotation of the normal: matrix, quaternion, Euler angles.

Slides "Bump Mapping Representation" (the rotation axis is N x N'; store matrices,
quaternions or Euler angles, in tangent space).
"""

import numpy as np

from explorer.heights import make_height
from explorer.lesson import Lesson, cpu, equations, error, pixels, table, vtk
from explorer.representations import matrix_to_euler, quat_rotate, quat_to_matrix, rotation_between, tangent_normals
from explorer.surfaces import make_surface
from explorer.vecmath import normalize

FORMULAS = [
    r"$k = \frac{n \times N'}{\Vert n \times N' \Vert}, \quad \theta = \angle(n, N')$",
    r"$R = I + \sin\theta\,[k]_\times + (1 - \cos\theta)\,[k]_\times^2$",
    r"$q = (\cos\frac{\theta}{2},\ k \sin\frac{\theta}{2})$",
    r"$R = R_z(\mathrm{yaw})\,R_y(\mathrm{pitch})\,R_x(\mathrm{roll})$",
    r"$N' = R\,n = q\,n\,q^{*}$",
]


def vec(v, fmt="{:+.3f}"):
    return "(" + ", ".join(fmt.format(float(x)) for x in v) + ")"


def rotation_at(scene, probe):
    """The rotation taking n to N' at the probe, in tangent space (t, b, n): N', q, R, Euler (deg), axis, angle
    (deg) and the larger residual of R n and q n q* against N'."""
    s = make_surface(scene.surface)
    a = scene.effective_amplitude
    n_ts = tangent_normals(s, make_height(scene.height, scene.k), a, np.asarray(probe))
    z = np.array([0.0, 0.0, 1.0])
    q = rotation_between(z, n_ts)
    m = quat_to_matrix(q)
    e = np.degrees(matrix_to_euler(m))
    axis = normalize(np.cross(z, n_ts))
    angle = np.degrees(2 * np.arctan2(np.linalg.norm(q[1:]), q[0]))
    residual = max(np.abs(m @ z - n_ts).max(), np.abs(quat_rotate(q, z) - n_ts).max())
    return n_ts, q, m, e, axis, angle, residual


def live_numbers(scene, probe):
    """The numeric panel in three lines, for the live app's caption (at the live probe)."""
    n_ts, q, m, e, axis, angle, _ = rotation_at(scene, probe)
    rows = "; ".join(" ".join(f"{x:+.3f}" for x in row) for row in m)
    return [f"at (u, v) = ({probe[0]:.3f}, {probe[1]:.3f}): N' = {vec(n_ts)} in (t, b, n), axis k = {vec(axis)}, "
            f"angle {angle:.2f} deg",
            f"matrix R (9 numbers) = [{rows}]",
            f"quaternion q (4) = {vec(q, '{:+.4f}')};   Euler (roll, pitch, yaw) (3) = {vec(e, '{:+.2f}')} deg"]


def rotation_numbers(scene, probe):
    """Rows of the numeric panel: the rotation taking n to N' at the probe, in tangent space (t, b, n)."""
    a = scene.effective_amplitude
    z = np.array([0.0, 0.0, 1.0])
    n_ts, q, m, e, axis, angle, residual = rotation_at(scene, probe)
    return [
        f"tangent space (t, b, n), a = {a:g}:",
        f"  n  = {vec(z)}",
        f"  N' = {vec(n_ts)}",
        f"axis k = {vec(axis)}",
        f"angle = {angle:.2f} deg",
        "matrix R, 9 numbers:",
        *(f"  [{' '.join(f'{x:+.3f}' for x in row)}]" for row in m),
        "quaternion (w, x, y, z), 4 numbers:",
        f"  {vec(q, '{:+.4f}')}",
        "Euler (roll, pitch, yaw), 3 numbers:",
        f"  {vec(e, '{:+.2f}')} deg",
        f"check: |R n - N'|, |q n q* - N'| <= {residual:.1g}",
    ]


def axis_mark(scene, probe):
    """The rotation axis k = n x N' through the probe, as a dashed line over the 3D view."""
    from explorer.bump import bump_vectors

    bv = bump_vectors(make_surface(scene.surface), make_height(scene.height, scene.k), scene.effective_amplitude,
                      np.asarray(probe))
    k = normalize(np.cross(bv.geometry.n, bv.n_blinn))
    ell = 0.8 * make_surface(scene.surface).scale  # its labelled end past the glyphs' tips, the label clear of them
    o = bv.geometry.point
    return [(None, o, k * ell, (250, 250, 250)), ("k = n x N'", o, -k * ell, (250, 250, 250))]


def axis_colour(frame):
    """The rotation axis in the tangent plane as a colour (red = +t, green = +b), faded where the angle is small."""
    ts = frame.context.frame.tangent_from_world(frame.shading.normal)
    ax = normalize(np.stack((-ts[:, 1], ts[:, 0], np.zeros(len(ts))), axis=1), fallback=(0.0, 0.0, 0.0))
    angle = np.degrees(np.arccos(np.clip(ts[:, 2], -1, 1)))
    w = np.clip(angle / 12.0, 0, 1)[:, None]
    return 0.5 + 0.5 * ax * w


def rotation_angle(frame):
    ts = frame.context.frame.tangent_from_world(frame.shading.normal)
    return np.degrees(np.arccos(np.clip(ts[:, 2], -1, 1)))


class Rotation(Lesson):
    name = "rotation"
    title = "The perturbation as a rotation: matrix, quaternion, Euler angles"
    slide = "Bump Mapping Representation"

    def story(self):
        self.set(surface="sphere", height="brick", technique="rotation", amplitude=0.03, probe=(0.769, 0.63))
        self.snap("axis", vtk(panes="both", marks=axis_mark),
                  formula=r"$\mathrm{axis} = N \times N', \quad "
                          r"\theta = \mathrm{atan2}(\Vert N \times N' \Vert,\ N \cdot N')$",
                  caption="Instead of adding D, turn n into N': a rotation about the axis k = n x N' (dashed; it lies in "
                          "the tangent plane, perpendicular to D) by the angle between n and N'.")
        self.snap("numbers", table(rotation_numbers(self.scene, self.probe)), equations(FORMULAS), key=True,
                  numbers=live_numbers,
                  formula=r"$\mathrm{store\ in\ tangent\ space:\ 9\ (matrix),\ 4\ (quaternion)\ or\ 3\ (Euler)\ numbers}$",
                  caption="The same rotation at the probe three ways, computed by the core; each takes the tangent-space "
                          "z axis exactly onto the stored N'. Euler angles are the most compact, the quaternion blends "
                          "best between texels.")
        self.snap("field", pixels(axis_colour, label="axis k: red = +t, green = +b"),
                  pixels(rotation_angle, label="angle theta", title="deg", vmax=20),
                  cpu(label="shaded: N' = R n"),
                  formula=r"$N'(u,v) = R(u,v)\,n$",
                  caption="Over the sphere the axis follows the brick edges (it is perpendicular to the slope) and the "
                          "angle is the tilt of the bump; shading with n rotated by a stored quaternion map ...")
        self.set(amplitude=None)
        self.snap("same-picture", cpu(label="rotation map (quaternions)"), cpu(label="Blinn: N + D", technique="blinn"),
                  error(label="rotation map: error", vmax=0.5),
                  formula=r"$q_{\mathrm{texel}}\ \mathrm{blended\ bilinearly,\ then\ renormalized\ (nlerp)}$",
                  caption="... gives Blinn's picture: a stored rotation is one more representation of the same normal. "
                          "Blended quaternions must be renormalized before they rotate anything.")
