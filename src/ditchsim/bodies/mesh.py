"""A rigid 3D body from a closed triangulated surface (STL or OBJ, ``body.shape = 'mesh'``, ``body.file``).

The file is read, and points are tested inside or outside it, by trimesh (a well-kept mesh library: its
readers, its watertightness check and its ray-based ``contains``); distances to the surface come from its
proximity queries (with rtree). Axes as every case: x forward, y up, z along the span; ``body.scale`` turns
the file's units into metres (0.001 for millimetres).

The body is filled on the water's lattice, so that water and body never overlap:

* body particles: the lattice points inside the surface no deeper than ``n_layers`` spacings (a shell
  that fills the kernel support of the water outside; a body thinner than that is filled through);
* water removed: the lattice points inside the surface, or outside it closer than half a spacing (the 2D
  layout's clearance).

For the parts of the solver that think in the body's section (the tank's size, the depth, the c0 rule's keel
angle and the probes), the body is represented by the convex hull of its x-y projection (:func:`section`).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ditchsim.bodies.geometry import Polygon
from ditchsim.errors import InputError

CLEARANCE = 0.5 * 0.99  # x dx: as the 2D layout


def load(path: str | Path, scale: float = 1.0):
    """The closed surface of ``body.file`` scaled to metres; one-line InputErrors naming the file and the fault
    (missing, unreadable, empty, not closed)."""
    import trimesh

    p = Path(path)
    key = f"body.file = {str(path)!r}"
    try:
        exists = p.is_file()
    except (OSError, ValueError):  # a name the file system cannot take (a NUL byte, too long)
        exists = False
    if not exists:
        what = "a directory, not a file" if p.is_dir() else "no such file"
        raise InputError(f"{key}: {what} (allowed: an STL or OBJ file)")
    if p.suffix.lower() not in (".stl", ".obj"):
        raise InputError(f"{key}: not an STL or OBJ file (allowed: .stl, .obj)")
    try:
        mesh = trimesh.load(p, force="mesh")
    except Exception as exc:  # a reader's error, whatever its type: the file is not a surface we can read
        raise InputError(f"{key}: cannot be read as a triangulated surface ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else 'no detail'})") from None
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise InputError(f"{key}: holds no triangles")
    if not mesh.is_watertight:
        open_edges = int(len(mesh.edges) - 2 * len(mesh.edges_unique)) if len(mesh.edges) else 0
        raise InputError(f"{key}: the surface is not closed ({abs(open_edges)} unmatched edges; allowed: a "
                         f"closed, watertight surface)")
    mesh = mesh.copy()
    mesh.metadata["ditchsim_key"] = key  # the messages of fill() name the file too
    mesh.apply_scale(float(scale))
    if not mesh.is_volume or mesh.volume <= 0.0:
        mesh.fix_normals()
    return mesh


def section(mesh) -> Polygon:
    """The convex hull of the body's x-y projection, counter-clockwise: the body's section for the tank size,
    the depth, the keel angle of the c0 rule and the probes."""
    from scipy.spatial import ConvexHull

    xy = np.asarray(mesh.vertices[:, :2], dtype=float)
    hull = ConvexHull(xy)
    return Polygon.from_points(xy[hull.vertices])


def lattice_box(mesh, origin: np.ndarray, dx: float) -> np.ndarray:
    """The points origin + (i + 1/2) dx of the water's lattice within the body's bounding box (plus a spacing)."""
    lo, hi = mesh.bounds
    axes = [origin[k] + (np.arange(np.floor((lo[k] - dx - origin[k]) / dx), np.ceil((hi[k] + dx - origin[k]) / dx))
                         + 0.5) * dx for k in range(3)]
    g = np.meshgrid(*axes, indexing="ij")
    return np.column_stack([a.ravel() for a in g])


def fill(mesh, water: np.ndarray, origin: np.ndarray, dx: float, n_layers: int) -> tuple[np.ndarray, np.ndarray]:
    """(body particles on the lattice of ``origin``, mask of the ``water`` points the body displaces) of the
    placed ``mesh``: module docstring. InputError when the body is thinner than the spacing (no lattice point
    inside it)."""
    import trimesh

    key = mesh.metadata.get("ditchsim_key", "body.file")
    pts = lattice_box(mesh, origin, dx)
    sd = trimesh.proximity.signed_distance(mesh, pts)  # > 0 inside (trimesh's sign)
    inside = sd > 0.0
    if not np.any(inside):
        raise InputError(f"{key}: the body is thinner than numerics.dx = {dx:g} m: no particle fits inside it "
                         f"(allowed: a body at least dx thick, or a finer dx)")
    body = pts[inside & (sd <= n_layers * dx)]
    lo, hi = mesh.bounds
    near = np.flatnonzero(np.all((water > lo - dx) & (water < hi + dx), axis=1))
    gone = np.zeros(len(water), dtype=bool)
    if near.size:
        gone[near[trimesh.proximity.signed_distance(mesh, water[near]) > -CLEARANCE * dx]] = True
    return body, gone
